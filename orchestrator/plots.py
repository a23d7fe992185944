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
# Drawn when a gust input is recorded and non-zero, over the gust and what follows it.
GUST_FIGURE = ("gust", "Gust response", [("aero.w_gust", "w_gust [m/s]", 1.0), ("body.n_z", "n_z [1]", 1.0),
                                         ("body.theta", "theta [deg]", 180 / np.pi), ("body.h", "h [m]", 1.0),
                                         ("sec.pitch", "pitch [deg]", 180 / np.pi), ("aero.CL", "CL [1]", 1.0)])
GUST_AFTER = 10.0  # seconds shown after the gust ends


def plot_result(result, out_dir, stem: str) -> list[Path]:
    """Write the figures whose variables the result has; returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    written = []
    t = result.time
    figures = [(key, title, panels, slice(None)) for key, title, panels in FIGURES]
    if "aero.w_gust" in result.names and np.any(result.column("aero.w_gust")):
        on = np.flatnonzero(result.column("aero.w_gust"))
        t0, t1 = t[max(on[0] - 1, 0)], t[on[-1]] + GUST_AFTER
        figures.append((*GUST_FIGURE, (t >= t0) & (t <= t1)))
    for key, title, panels, window in figures:
        panels = [p for p in panels if p[0] in result.names]
        if not panels:
            continue
        fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels)), sharex=True, squeeze=False)
        for ax, (name, label, scale) in zip(axes[:, 0], panels):
            ax.plot(t[window], result.column(name)[window] * scale)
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


def plot_sweep(rows: list[dict], varied: list[str], metrics: list[str], out_dir, grid: bool) -> list[Path]:
    """Metric maps of a sweep: for a one-name grid a line plot, for a two-name grid a heat map
    with the varied names on the axes, for a design (or more names) a scatter plot against each
    varied name; one PNG per metric (failed variants left out); returns their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if r.get("status") == "ok"]
    written = []
    folder = Path(out_dir)
    for metric in metrics:
        values = np.array([float(r.get(metric, np.nan)) for r in ok], dtype=float)
        if grid and len(varied) == 1:
            x = np.array([float(r[varied[0]]) for r in ok])
            order = np.argsort(x)
            fig, ax = plt.subplots(figsize=(6, 3.6))
            ax.plot(x[order], values[order], "o-")
            ax.set_xlabel(varied[0])
            ax.set_ylabel(metric)
            ax.grid(True, alpha=0.3)
        elif grid and len(varied) == 2:
            xs = sorted({float(r[varied[0]]) for r in ok})
            ys = sorted({float(r[varied[1]]) for r in ok})
            z = np.full((len(ys), len(xs)), np.nan)
            for r, v in zip(ok, values):
                z[ys.index(float(r[varied[1]])), xs.index(float(r[varied[0]]))] = v
            fig, ax = plt.subplots(figsize=(6.4, 4.8))
            mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(z), shading="flat")
            fig.colorbar(mesh, ax=ax, label=metric)
            ax.set_xlabel(varied[0])
            ax.set_ylabel(varied[1])
        else:
            fig, axes = plt.subplots(1, len(varied), figsize=(3.6 * len(varied), 3.4), squeeze=False, sharey=True)
            for ax, name in zip(axes[0], varied):
                ax.scatter([float(r[name]) for r in ok], values, s=12)
                ax.set_xlabel(name)
                ax.grid(True, alpha=0.3)
            axes[0, 0].set_ylabel(metric)
            fig = axes[0, 0].figure
        fig.suptitle(metric, fontsize=10)
        fig.tight_layout()
        path = folder / f"sweep_{metric.replace('/', '_')}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written


def _edges(centres: list[float]) -> np.ndarray:
    """Cell edges around sorted centres (half-way between neighbours)."""
    c = np.asarray(centres, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


FLOW_FRAMES = 401  # evenly spaced instants of the run searched for the extreme deflections


def flow_instants(flow) -> tuple[list[int], list[int]]:
    """The frames drawn by :func:`plot_flow`: (the contours' frames: the smallest and the largest
    flap angle, or the first alone if it never moves; the three cp frames: the start and those
    two, or the start, middle and end when the flap stays put), frame indices into ``flow``."""
    delta = flow.loads[:, 2]
    low, high = int(np.argmin(delta)), int(np.argmax(delta))
    last = len(flow.times) - 1
    if np.ptp(delta) <= 1e-9:
        return [0], [0, last // 2, last]
    cp = [0, *sorted({low, high} - {0})]
    if len(cp) < 3:                         # one extreme at the start: add the end
        cp.append(last if last not in cp else last // 2)
    return sorted({low, high}), sorted(cp)


def plot_flow(flow, out_dir, stem: str) -> Path:
    """The airfoil with its flap at the run's extreme deflections and the surface cp at three
    instants (``flow``: :class:`orchestrator.animate.Flow`, its frames evenly spaced in the run);
    writes ``<stem>_flow.png`` into ``out_dir`` and returns its path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    contours, instants = flow_instants(flow)
    fig, (ax_geo, ax_cp) = plt.subplots(2, 1, figsize=(7, 6.4), gridspec_kw={"height_ratios": [1.0, 1.3]})
    chord = flow.chord
    for k, style in zip(contours, ("-", "--")):
        ax_geo.plot(flow.x[k] / chord, flow.y[k] / chord, style, color="k", lw=1.1,
                    label=f"δ = {np.degrees(flow.loads[k, 2]):.2f}° (t = {flow.times[k]:.2f} s)")
    ax_geo.set_aspect("equal", adjustable="datalim")
    ax_geo.set_xlabel("x / c")
    ax_geo.set_ylabel("y / c")
    ax_geo.legend(fontsize=8, loc="upper right")
    title = "flap at the extreme deflections" if len(contours) > 1 else "the airfoil (flap fixed)"
    ax_geo.set_title(title, fontsize=10)
    ax_geo.grid(True, alpha=0.3)
    xm = 0.5 * (flow.x[:, 1:] + flow.x[:, :-1]) / chord
    for k in instants:
        cl, _, delta = flow.loads[k]
        ax_cp.plot(xm[k], flow.cp[k], lw=1.0,
                   label=f"t = {flow.times[k]:.2f} s: CL = {cl:.3f}, δ = {np.degrees(delta):.2f}°")
    ax_cp.invert_yaxis()
    ax_cp.set_xlabel("x / c")
    ax_cp.set_ylabel("cp (suction up)")
    ax_cp.set_title("surface pressure at three instants", fontsize=10)
    ax_cp.legend(fontsize=8)
    ax_cp.grid(True, alpha=0.3)
    fig.suptitle(f"{stem}: the airfoil and its surface pressure")
    fig.tight_layout()
    path = Path(out_dir) / f"{stem}_flow.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
