"""Wagner's problem: the lift after a sudden change of incidence, against the exact indicial
function (the Fourier integral of Theodorsen's C(k)) and R. T. Jones' approximation.

Run: ``python docs/figures/wagner.py`` (NACA 0002, 160 panels, a sudden 1°, prescribed planar
wake, Δs = 0.05 semi-chords).
"""
import math
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))
import matplotlib.pyplot as plt
import numpy as np

from airfoil_model import Airfoil, SteadyPanelSolver, UnsteadyPanelSolver
from tests.reference.unsteady_theory import jones_wagner, wagner

SPEED, CHORD, DS, S_END = 10.0, 1.0, 0.05, 20.0
section = Airfoil.naca("0002", 160)
alpha = math.radians(1.0)
solver = UnsteadyPanelSolver(section, chord=CHORD, x_ref=0.25, start="impulsive", wake="prescribed")
dt = DS * CHORD / (2 * SPEED)
steps = [solver.step(dt, SPEED * math.cos(alpha), SPEED * math.sin(alpha), 0.0, 0.0)
         for _ in range(round(S_END / DS))]
s = np.array([2 * SPEED * r.time / CHORD for r in steps])
cl_steady = SteadyPanelSolver(section).solve(1.0).cl
far, pressure = (np.array([getattr(r, name) for r in steps]) / cl_steady for name in ("cl", "cl_pressure"))
exact = np.array([wagner(x) for x in s])
window = s >= 1.0 - 1e-9

fig, ax = plt.subplots()
ax.plot(s, exact, color="k", lw=2.0, label="Wagner, exact")
ax.plot(s, [jones_wagner(x) for x in s], ":", color="gray", label="R. T. Jones' approximation")
ax.plot(s, far, label=f"panel method, far-field lift (largest error {np.abs(far - exact)[window].max():.3f})")
ax.plot(s, pressure, "--", label=f"panel method, pressure lift ({np.abs(pressure - exact)[window].max():.3f})")
ax.set_xlim(0, S_END)
ax.set_ylim(0.4, 1.05)
ax.set_xlabel("reduced time s = 2Vt/c [semi-chords]")
ax.set_ylabel("CL / CL steady")
ax.set_title("Sudden 1° on NACA 0002, 160 panels; errors for s = 1…20", fontsize=10)
ax.legend(loc="lower right", fontsize=8)
ax.grid(True, alpha=0.3)
plt.show()
