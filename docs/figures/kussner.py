"""A sharp-edged gust: the lift as the front crosses the chord and after, against Küssner's
function (computed from the Sears function).

Run: ``python docs/figures/kussner.py`` (NACA 0002, 320 panels, Δs = 0.05, prescribed planar
wake; a gust of 1 % of the airspeed).
"""
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))
import matplotlib.pyplot as plt
import numpy as np

from airfoil_model import Airfoil, UnsteadyPanelSolver
from tests.reference.unsteady_theory import kussner

SPEED, CHORD, DS, S_END, PANELS = 1.0, 1.0, 0.05, 20.0, 320
W_GUST = 0.01 * SPEED
section = Airfoil.naca("0002", PANELS)
steady = UnsteadyPanelSolver(section, chord=CHORD, wake="prescribed").initialize(SPEED, 0.0, w_gust=W_GUST)
solver = UnsteadyPanelSolver(section, chord=CHORD, wake="prescribed")
solver.initialize(SPEED, 0.0)
dt = DS * CHORD / (2 * SPEED)
steps = [solver.step(dt, SPEED, 0.0, 0.0, 0.0, 0.0, W_GUST) for _ in range(round(S_END / DS))]
s = (np.arange(1, len(steps) + 1) - 0.5) * DS      # the front's centre passes the leading edge half a step in
far = np.array([r.cl for r in steps]) / steady.cl
pressure = np.array([r.cl_pressure for r in steps]) / steady.cl_pressure
exact = np.array([kussner(x) for x in s])
window = s >= 1.0

fig, ax = plt.subplots()
ax.plot(s, exact, color="k", lw=2.0, label="Küssner (from the Sears function)")
worst = np.abs(far - exact)[window].max()
ax.plot(s, far, label=f"panel method, far-field lift (largest error for s = 1…20: {worst:.3f})")
ax.plot(s, pressure, "--", label=f"panel method, pressure lift ({np.abs(pressure - exact)[window].max():.3f})")
ax.set_xlim(0, S_END)
ax.set_xlabel("reduced time s = 2Vt/c since the front reached the leading edge")
ax.set_ylabel("CL / CL steady in the gust")
ax.set_title(f"Sharp-edged gust on NACA 0002, {PANELS} panels", fontsize=10)
ax.legend(loc="lower right", fontsize=8)
ax.grid(True, alpha=0.3)
plt.show()
