"""Time-step convergence of the unsteady solver: Wagner, Theodorsen at k = 0.5, a flap ramp.

Run: ``python benchmarks/time_convergence.py``. NACA 0004, 160 panels, planar (prescribed) wake,
chord 1 m, V = 1 m/s (s in semi-chords = 2 t), no far-wake merging, a small vortex core (0.002
chord: the default 0.02 sets a limit of its own once V dt is below it, printed last). For steps
of 1.1 (the paper's runs), 0.5, 0.2, 0.1, 0.05 and 0.025 semi-chords it prints each quantity,
its observed order from the three finest steps, the Richardson extrapolation to ds -> 0 from the
two finest with that order, and the error of each step against it:

- Wagner: CL / CL_steady at s = 2 and s = 8 after an impulsive start at 1 deg;
- Theodorsen: the amplitude and phase of CL over the fourth cycle of a 1 deg pitch oscillation
  about the quarter chord at k = 0.5, from a steady start;
- flap ramp: CL at s = 8 after the flap moves 0 -> 5 deg over 2 semi-chords (a cosine blend, so
  the motion is smooth) from a steady start at zero incidence.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from airfoil_model import Airfoil
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from airfoil_model.wake import MergeSettings

AF = Airfoil.naca("0004", 160)
STEPS = (1.1, 0.5, 0.2, 0.1, 0.05, 0.025)
A1 = math.radians(1.0)
SMALL_CORE, DEFAULT_CORE = 0.002, 0.02  # vortex core radius / chord


def solver(start="steady", core=SMALL_CORE):
    # No far-wake merging: its spacing rule depends on the step and would blur the study.
    return UnsteadyPanelSolver(AF, chord=1.0, wake="prescribed", start=start, merge=MergeSettings(enabled=False),
                               core_radius=core)


def at(s_grid, values, s):
    return float(np.interp(s, s_grid, values))


def wagner_case(ds, core=SMALL_CORE):
    steady = solver().initialize(math.cos(A1), math.sin(A1)).cl
    sv = solver("impulsive", core)
    sv.initialize(math.cos(A1), math.sin(A1))
    n = int(math.ceil(8.0 / ds)) + 1
    cl = [sv.step(ds / 2, math.cos(A1), math.sin(A1), 0.0, 0.0).cl / steady for _ in range(n)]
    s = ds * np.arange(1, n + 1)
    return {"Wagner s=2": at(s, cl, 2.0), "Wagner s=8": at(s, cl, 8.0)}


def theodorsen_case(ds, core=SMALL_CORE, k=0.5):
    omega = k * 2.0  # w = k V / b with b = 1/2, V = 1
    sv = solver(core=core)
    sv.initialize(1.0, 0.0, A1 * omega, 0.0)
    dt = ds / 2
    period = 2 * math.pi / omega
    n = int(math.ceil(4 * period / dt))
    t = dt * np.arange(1, n + 1)
    cl = []
    for ti in t:
        th = A1 * math.sin(omega * ti)
        cl.append(sv.step(dt, math.cos(th), math.sin(th), A1 * omega * math.cos(omega * ti), th).cl)
    cl = np.array(cl)
    last = t > 3 * period
    basis = np.stack([np.sin(omega * t[last]), np.cos(omega * t[last]), np.ones(last.sum())], 1)
    a, b, _ = np.linalg.lstsq(basis, cl[last], rcond=None)[0]
    return {"Theodorsen |CL|/deg": math.hypot(a, b) / math.degrees(A1),
            "Theodorsen phase deg": math.degrees(math.atan2(b, a))}


def flap_case(ds, core=SMALL_CORE):
    sv = solver(core=core)
    sv.initialize(1.0, 0.0)
    dt = ds / 2
    n = int(math.ceil(8.0 / ds)) + 1
    cl = []
    for i in range(1, n + 1):
        s = i * ds
        blend = 0.5 * (1 - math.cos(math.pi * min(s / 2.0, 1.0)))
        cl.append(sv.step(dt, 1.0, 0.0, 0.0, 0.0, math.radians(5.0) * blend).cl)
    return {"flap ramp CL s=8": at(ds * np.arange(1, n + 1), cl, 8.0)}


def cases(ds, core=SMALL_CORE):
    return {**wagner_case(ds, core), **theodorsen_case(ds, core), **flap_case(ds, core)}


def main() -> None:
    results = {ds: cases(ds) for ds in STEPS}
    default = {ds: cases(ds, DEFAULT_CORE) for ds in (0.1, 0.025)}
    names = list(results[STEPS[0]])
    limit = []
    print(f"NACA 0004, 160 panels, prescribed wake, vortex core {SMALL_CORE} chord; steps in semi-chords {STEPS}")
    for name in names:
        q = np.array([results[ds][name] for ds in STEPS])
        q1, q2, q3 = q[-3], q[-2], q[-1]  # 0.1, 0.05, 0.025
        ratio = (q1 - q2) / (q2 - q3) if q2 != q3 else float("nan")
        p = math.log2(abs(ratio)) if ratio > 0 else float("nan")
        # An order outside [0.5, 4] means the differences are at rounding level or not yet
        # asymptotic: the finest value is then the limit.
        asymptotic = math.isfinite(p) and 0.5 <= p <= 4.0
        extrapolated = q3 + (q3 - q2) / (2**p - 1) if asymptotic else q3
        errors = "  ".join(f"ds {ds:5.3f}: {v - extrapolated:+.4f}" for ds, v in zip(STEPS, q))
        order = f"{p:4.2f}" if asymptotic else "  — "
        print(f"{name:22s} order {order}  ds->0 {extrapolated:+.5f}  {errors}")
        limit.append((name, extrapolated))
    print(f"with the default core ({DEFAULT_CORE} chord), against that limit: the wake's first vortices "
          "lie inside one another's cores once V dt is below the core")
    for name, extrapolated in limit:
        print(f"{name:22s} " + "  ".join(f"ds {ds:5.3f}: {default[ds][name] - extrapolated:+.4f}" for ds in default))


if __name__ == "__main__":
    main()
