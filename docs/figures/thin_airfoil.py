"""Flap effectiveness on a thin section against thin-airfoil theory: the lift and quarter-chord
moment per radian of flap deflection over the hinge position.

Run: ``python docs/figures/thin_airfoil.py`` (NACA 0002, 200 panels, δ = ±1° at α = 0; δ
positive trailing edge up, the project's convention).
"""
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))
import matplotlib.pyplot as plt
import numpy as np

from airfoil_model import Airfoil, SteadyPanelSolver
from tests.reference import thin_airfoil as theory

base = Airfoil.naca("0002", 200)
hinges = np.array([0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95])
lift, moment = [], []
for hinge in hinges:
    low, high = (SteadyPanelSolver(base.with_flap(float(hinge), d)).solve(0.0) for d in (-1.0, 1.0))
    lift.append((high.cl - low.cl) / np.radians(2.0))
    moment.append((high.cm - low.cm) / np.radians(2.0))
fine = np.linspace(0.45, 0.97, 200)

fig, (ax_l, ax_m) = plt.subplots(1, 2, figsize=(9.0, 3.6))
ax_l.plot(fine, [theory.flap_lift_slope(h) for h in fine], color="k", label="thin-airfoil theory")
ax_l.plot(hinges, lift, "o", mfc="none", label="panel method")
ax_l.set_ylabel("dCL/dδ [1/rad]")
worst = np.abs(np.array(lift) / [theory.flap_lift_slope(h) for h in hinges] - 1).max()
ax_l.set_title(f"lift: within {worst:.1%} of the theory (2 % thickness)", fontsize=10)
ax_m.plot(fine, [theory.flap_moment_slope(h) for h in fine], color="k", label="thin-airfoil theory")
ax_m.plot(hinges, moment, "o", mfc="none", label="panel method")
ax_m.set_ylabel("dCM_c/4/dδ [1/rad]")
worst = np.abs(np.array(moment) / [theory.flap_moment_slope(h) for h in hinges] - 1).max()
ax_m.set_title(f"moment: within {worst:.1%}", fontsize=10)
for ax in (ax_l, ax_m):
    ax.set_xlabel("hinge position x_h / c")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
fig.tight_layout()
plt.show()
