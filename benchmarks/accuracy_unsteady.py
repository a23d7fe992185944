"""Accuracy of the unsteady solver against Wagner, Theodorsen and Garrick (the README table).

Run: ``python benchmarks/accuracy_unsteady.py``. Same configurations as the tests.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from tests.factories import fit_sine, harmonic_run
from tests.reference.unsteady_theory import cl_pitch, cl_plunge, garrick_plunge_thrust, wagner
from tests.test_unsteady_wagner import wagner_run


def main() -> None:
    s, ratio, imp = wagner_run()
    err = [abs(ratio[np.argmin(np.abs(s - v))] - wagner(v)) for v in np.arange(1.0, 20.01, 0.5)]
    k1 = int(np.argmin(np.abs(s - 1.0)))
    print(f"Wagner, NACA 0002, 160 panels, ds = 0.05: max |error| for s = 1..20: {max(err):.4f}; "
          f"s = 1: {ratio[k1]:.4f} vs {wagner(1.0):.4f}; s = 20: {ratio[-1]:.4f} vs {wagner(20.0):.4f}")
    for mode, ref in (("pitch", lambda k: cl_pitch(k) * math.radians(1.0)),
                      ("plunge", lambda k: cl_plunge(k) * 0.05)):
        for k in (0.1, 0.5, 1.0):
            amp = math.radians(1.0) if mode == "pitch" else 0.05
            t, cl, _, _, cli, omega = harmonic_run(k=k, mode=mode, amplitude=amp)
            last = t > 3 * 2 * math.pi / omega + 1e-9
            x, xi = fit_sine(t[last], cl[last], omega), fit_sine(t[last], cli[last], omega)
            print(f"Theodorsen {mode:6s} k = {k:3.1f}: amplitude ratio {abs(x / ref(k)):.4f}, phase "
                  f"{math.degrees(np.angle(x / ref(k))):+.2f} deg; impulse lift {abs(xi / ref(k)):.4f}, "
                  f"{math.degrees(np.angle(xi / ref(k))):+.2f} deg")
    t, cl, cd, alpha, _, omega = harmonic_run(k=0.5, mode="plunge", amplitude=0.2)
    last = t > 3 * 2 * math.pi / omega + 1e-9
    thrust = (-cd * np.cos(alpha) + cl * np.sin(alpha))[last].mean()
    exact = garrick_plunge_thrust(0.5, 0.2)
    print(f"Garrick plunge thrust k = 0.5, h0 = 0.2 b: {thrust:.5f} vs {exact:.5f} "
          f"({100 * (thrust / exact - 1):+.2f} %)")


if __name__ == "__main__":
    main()
