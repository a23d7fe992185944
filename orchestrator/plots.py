"""The paper's figure set as PNG files (optional: needs matplotlib)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

FIGURES = [
    ("coefficients", "Aerodynamic response", [("aero.CL", "CL [1]", 1.0), ("aero.CM", "CM [1]", 1.0)]),
    ("states", "Dynamic variables", [("body.u", "u [m/s]", 1.0), ("body.w", "w [m/s]", 1.0),
                                     ("body.q", "q [deg/s]", 180 / np.pi), ("body.theta", "theta [deg]", 180 / np.pi)]),
    ("trajectory", "Altitude and displacement", [("body.h", "h [m]", 1.0), ("body.x", "x [m]", 1.0)]),
    ("control", "Control action", [("ctrl.delta", "delta [deg]", 180 / np.pi)]),
]


def plot_result(result, out_dir, stem: str) -> list[Path]:
    """Write the figures whose variables the result has; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    written = []
    t = result.time
    for key, title, panels in FIGURES:
        panels = [p for p in panels if p[0] in result.names]
        if not panels:
            continue
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), sharex=True, squeeze=False)
        for ax, (name, label, scale) in zip(axes[:, 0], panels):
            ax.plot(t, result.column(name) * scale)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[-1, 0].set_xlabel("t [s]")
        fig.suptitle(f"{stem}: {title}")
        fig.tight_layout()
        path = Path(out_dir) / f"{stem}_{key}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written
