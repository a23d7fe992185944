"""Accuracy of the unsteady solver against Wagner, Theodorsen and Garrick (the table in docs/physics/validation.md).

Run: ``python benchmarks/accuracy_unsteady.py``. Same configurations as the tests: the far-field
loads (CL, CM from the rates of the impulses) and, beside them, the pressure loads.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tests.factories import fit_sine, harmonic_run
from tests.reference.unsteady_theory import cl_pitch, cl_plunge, cm_pitch, cm_plunge, garrick_plunge_thrust, wagner
from tests.test_unsteady_wagner import wagner_run


def main() -> None:
    s, far, pressure = wagner_run()
    k1 = int(np.argmin(np.abs(s - 1.0)))
    for name, ratio in (("far field", far), ("pressure", pressure)):
        err = [abs(ratio[np.argmin(np.abs(s - v))] - wagner(v)) for v in np.arange(1.0, 20.01, 0.5)]
        print(f"Wagner ({name}), NACA 0002, 160 panels, ds = 0.05: max |error| for s = 1..20: {max(err):.4f}; "
              f"s = 1: {ratio[k1]:.4f} vs {wagner(1.0):.4f}; s = 20: {ratio[-1]:.4f} vs {wagner(20.0):.4f}")
    cases = [("pitch", 0.25, k) for k in (0.1, 0.5, 1.0)] + [("pitch", x, 1.0) for x in (0.0, 0.5)] \
        + [("plunge", 0.25, k) for k in (0.1, 0.5, 1.0)]
    for mode, x_ref, k in cases:
        a = (x_ref - 0.5) / 0.5
        amp = math.radians(1.0) if mode == "pitch" else 0.05
        ref_cl = (cl_pitch(k, a) if mode == "pitch" else cl_plunge(k)) * amp
        ref_cm = (cm_pitch(k, a) if mode == "pitch" else cm_plunge(k, a)) * amp
        t, loads, omega = harmonic_run(k=k, mode=mode, amplitude=amp, x_ref=x_ref)
        last = t > 3 * 2 * math.pi / omega + 1e-9
        fit = {n: fit_sine(t[last], loads[n][last], omega) for n in ("cl", "cl_pressure", "cm", "cm_pressure")}
        print(f"Theodorsen {mode:6s} about x/c = {x_ref:4.2f}, k = {k:3.1f}: CL amplitude ratio "
              f"{abs(fit['cl'] / ref_cl):.4f}, phase {math.degrees(np.angle(fit['cl'] / ref_cl)):+.2f} deg "
              f"(pressure {abs(fit['cl_pressure'] / ref_cl):.4f}, "
              f"{math.degrees(np.angle(fit['cl_pressure'] / ref_cl)):+.2f} deg); CM |error| "
              f"{abs(fit['cm'] - ref_cm):.5f} of |CM| {abs(ref_cm):.5f} "
              f"(pressure {abs(fit['cm_pressure'] - ref_cm):.5f})")
    t, loads, omega = harmonic_run(k=0.5, mode="plunge", amplitude=0.2)
    last = t > 3 * 2 * math.pi / omega + 1e-9
    exact = garrick_plunge_thrust(0.5, 0.2)
    for name, cl, cd in (("far field", loads["cl"], loads["cd"]),
                         ("pressure", loads["cl_pressure"], loads["cd_pressure"])):
        thrust = (-cd * np.cos(loads["alpha"]) + cl * np.sin(loads["alpha"]))[last].mean()
        print(f"Garrick plunge thrust ({name}) k = 0.5, h0 = 0.2 b: {thrust:.5f} vs {exact:.5f} "
              f"({100 * (thrust / exact - 1):+.2f} %)")


if __name__ == "__main__":
    main()
