"""The steady solver against the exact (conformal-map) flow about a Kármán–Trefftz section: the
surface pressure, and the lift error as the panel count grows.

Run: ``python docs/figures/steady_exact.py`` (a 15 % thick, 2.5 % cambered section with a 10°
trailing-edge angle, α = 5°).
"""
import math
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import NullLocator

from airfoil_model import Airfoil, SteadyPanelSolver
from tests.factories import kt_airfoil, kt_section

ALPHA_DEG = 5.0
kt = kt_section()
exact_cl = kt.cl(math.radians(ALPHA_DEG))

fig, (ax_cp, ax_err) = plt.subplots(1, 2, figsize=(9.0, 4.0))
# cp at 100 panels, at the panel midpoints, against the exact cp at the same places of the contour
n = 100
x, y, theta = kt.coordinates(n, return_theta=True)
solution = SteadyPanelSolver(Airfoil(x, y, name="Karman-Trefftz")).solve(ALPHA_DEG)
x_fine, _, theta_fine = kt.coordinates(2000, return_theta=True)
ax_cp.plot(x_fine[1:-1], kt.cp(theta_fine[1:-1], math.radians(ALPHA_DEG)), color="k", lw=1.2, label="exact")
ax_cp.plot(0.5 * (x[1:] + x[:-1]), solution.cp, "o", ms=3, mfc="none", label=f"panel method, {n} panels")
ax_cp.invert_yaxis()
ax_cp.set_xlabel("x / c")
ax_cp.set_ylabel("cp (suction up)")
ax_cp.legend(fontsize=8)
ax_cp.grid(True, alpha=0.3)
ax_cp.set_title(f"cp at α = {ALPHA_DEG:g}°", fontsize=10)

counts = np.array([50, 70, 100, 140, 200, 280, 400])
errors = {"cl (extrapolated, the default)": [], "cl_panels (Hess–Smith far field)": [],
          "cl_pressure (extrapolated pressure)": []}
for count in counts:
    s = SteadyPanelSolver(kt_airfoil(int(count), kt)).solve(ALPHA_DEG)
    for key, value in zip(errors, (s.cl, s.cl_panels, s.cl_pressure)):
        errors[key].append(abs(value / exact_cl - 1))
for (label, values), marker in zip(errors.items(), ("o-", "s--", "^:")):
    ax_err.loglog(counts, values, marker, ms=4, label=label)
ax_err.xaxis.set_minor_locator(NullLocator())
ax_err.set_xticks(counts, [str(c) for c in counts])
ax_err.set_xlabel("panels (below 64 the extrapolated loads are the Hess–Smith ones)")
ax_err.set_ylabel("|CL / CL exact − 1|")
ax_err.legend(fontsize=8)
ax_err.grid(True, which="both", alpha=0.3)
ax_err.set_title(f"lift error (exact CL = {exact_cl:.4f})", fontsize=10)
fig.tight_layout()
plt.show()
