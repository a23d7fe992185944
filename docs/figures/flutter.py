"""Flutter of the typical section (scenario G1): the pitch response after a 1° release at speeds
around the flutter speed, and its logarithmic decrement against Theodorsen's flutter speed
(the k-method).

Run: ``python docs/figures/flutter.py`` (the TypicalSection and Aerodynamics FMUs, standalone,
built into ``build/fmus-standalone`` when missing; NACA 0004, 160 panels, dt 0.002 s, 3 s).
"""
import copy
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
ROOT = Path(sys.argv[0]).resolve().parents[2]
sys.path.insert(0, str(ROOT))
import matplotlib.pyplot as plt
import numpy as np

from fmus.build import ensure_built, fmu_path
from orchestrator.cli import scenario_path
from orchestrator.master import Master
from orchestrator.scenario import load
from orchestrator.sweep import Metric, metrics_of
from tests.reference.flutter import flutter_k_method

A, X_ALPHA, R2, SIGMA, MU, OMEGA_ALPHA, B = -0.2, 0.1, 6 / 25, 0.4, 20.0, 50.0, 0.5   # G1's section
FOLDER = ROOT / "build" / "fmus-standalone"
ensure_built(FOLDER, standalone=True)
base, _ = load(scenario_path("G1"), lambda name, where: fmu_path(FOLDER, name, 2))
base.stop = 3.0
u_f, w_f = flutter_k_method(A, X_ALPHA, R2, SIGMA, MU)
u_f, w_f = u_f * B * OMEGA_ALPHA, w_f * OMEGA_ALPHA
metrics = [Metric("dec", "sec.pitch", "decrement", (1.0, 3.0)), Metric("freq", "sec.pitch", "frequency", (1.0, 3.0))]
fractions = (0.94, 0.97, 1.0, 1.03)
speeds, dec, freq, runs = [u_f * f for f in fractions], [], [], []
for speed in speeds:
    system = copy.deepcopy(base)
    next(c for c in system.components if c.name == "sec").parameters["V"] = speed
    result = Master(system).run()
    m = metrics_of(result, metrics)
    dec.append(m["dec"])
    freq.append(m["freq"])
    runs.append((result.time, np.degrees(result.column("sec.pitch"))))
k = next(i for i in range(len(dec) - 1) if dec[i] > 0 >= dec[i + 1])
frac = dec[k] / (dec[k] - dec[k + 1])
speed_f = speeds[k] + frac * (speeds[k + 1] - speeds[k])
omega_f = freq[k] + frac * (freq[k + 1] - freq[k])

fig, (ax_t, ax_d) = plt.subplots(1, 2, figsize=(9.5, 3.8), gridspec_kw={"width_ratios": [1.5, 1.0]})
for (t, pitch), f in zip(runs, fractions):
    ax_t.plot(t, pitch, lw=0.9, label=f"V = {f:.2f} U_F")
ax_t.set_xlabel("t [s]")
ax_t.set_ylabel("pitch [deg]")
ax_t.legend(fontsize=8, ncol=2)
ax_t.grid(True, alpha=0.3)
ax_t.set_title("pitch after a 1° release", fontsize=10)
ax_d.plot(speeds, dec, "o-", label="panel method + typical section")
ax_d.axhline(0.0, color="gray", lw=0.8)
ax_d.axvline(u_f, color="k", ls="--", label=f"Theodorsen, U_F = {u_f:.2f} m/s")
ax_d.set_xlabel("V [m/s]")
ax_d.set_ylabel("logarithmic decrement of pitch")
ax_d.set_title(f"zero at {speed_f:.2f} m/s ({speed_f / u_f - 1:+.1%}), {omega_f:.2f} rad/s "
               f"({omega_f / w_f - 1:+.1%})", fontsize=10)
ax_d.legend(fontsize=8)
ax_d.grid(True, alpha=0.3)
fig.tight_layout()
plt.show()
