"""Harmonic pitch about the quarter chord against Theodorsen: the lift's amplitude and phase
over the reduced frequency.

Run: ``python docs/figures/theodorsen.py`` (NACA 0004, 160 panels, 1° amplitude, 80 steps per
cycle, prescribed planar wake; the last of four cycles fitted).
"""
import math
import sys
from pathlib import Path

# the checkout (for tests/reference): sys.argv[0] is this file, also under the docs' plot directive
sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))
import matplotlib.pyplot as plt
import numpy as np

from tests.factories import fit_sine, harmonic_run
from tests.reference.unsteady_theory import cl_pitch

AMPLITUDE = math.radians(1.0)
ks = [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0]
fine = np.geomspace(0.03, 1.2, 200)
measured = {"cl": [], "cl_pressure": []}
for k in ks:
    t, loads, omega = harmonic_run(k=k, mode="pitch", amplitude=AMPLITUDE)
    last = t > 3 * 2 * math.pi / omega + 1e-9
    for name in measured:
        measured[name].append(fit_sine(t[last], loads[name][last], omega) / AMPLITUDE)
theory = np.array([cl_pitch(k) for k in fine])

fig, (ax_amp, ax_phase) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.6))
ax_amp.plot(fine, np.abs(theory), color="k", label="Theodorsen")
ax_phase.plot(fine, np.degrees(np.angle(theory)), color="k")
for values, marker, label in zip(measured.values(), ("o", "s"), ("far-field lift", "pressure lift")):
    values = np.array(values)
    exact = np.array([cl_pitch(k) for k in ks])
    worst = np.abs(np.abs(values) / np.abs(exact) - 1).max()
    ax_amp.plot(ks, np.abs(values), marker, mfc="none", label=f"panel method, {label} (amplitude within {worst:.1%})")
    ax_phase.plot(ks, np.degrees(np.angle(values)), marker, mfc="none")
ax_amp.set_ylabel("|CL| per radian")
ax_amp.legend(fontsize=8)
ax_phase.set_ylabel("phase of CL [deg]")
ax_phase.set_xlabel("reduced frequency k = ωc/2V")
ax_phase.set_xscale("log")
for ax in (ax_amp, ax_phase):
    ax.grid(True, which="both", alpha=0.3)
ax_amp.set_title("Pitch about c/4, NACA 0004, 160 panels", fontsize=10)
plt.show()
