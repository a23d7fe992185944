"""Cost of going through FMI: the Aerodynamics FMU against the library, step for step.

Run: ``python benchmarks/fmu_overhead.py``. Builds the FMUs into a temporary
folder, then runs the same 2,000 steps (NACA 4415, 100 panels, pitch
oscillation, free wake) through fmpy's FMU2Slave and directly on
UnsteadyPanelSolver; prints the build time, FMU sizes, medians per step and
their ratio.
"""
from __future__ import annotations

import math
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import Airfoil, UnsteadyPanelSolver
from fmus.build import build_fmus
from tests.fmu_helpers import OpenFMU

STEPS, DT, V = 2000, 0.01, 55.7


def kinematics(k):
    th = math.radians(2.0) * math.sin(5.57 * k * DT)
    return V * math.cos(th), V * math.sin(th), math.radians(2.0) * 5.57 * math.cos(5.57 * k * DT), th


def run_library():
    lib = UnsteadyPanelSolver(Airfoil.naca("4415", 100), chord=1.0)
    lib.initialize(V, 0.0)
    times = []
    for k in range(1, STEPS + 1):
        t = time.perf_counter()
        lib.step(DT, *kinematics(k), 0.0)
        times.append(time.perf_counter() - t)
    return times


def main() -> None:
    t_lib = run_library()  # before and after the FMU run: the machine is shared and noisy
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        paths = {p.stem: p for p in build_fmus(tmp)}
        build = time.perf_counter() - t0
        sizes = {m: p.stat().st_size / 1024 for m, p in paths.items()}
        f = OpenFMU(paths["Aerodynamics"]).initialize(airfoil="NACA4415", n_panels=100, u=V)
        vr = [f.vr[n] for n in ("u", "w", "q", "theta")]
        out = [f.vr[n] for n in ("CL", "CD", "CM")]
        t_fmu = []
        for k in range(1, STEPS + 1):
            t = time.perf_counter()
            f.fmu.setReal(vr, list(kinematics(k)))
            f.fmu.doStep((k - 1) * DT, DT)
            f.fmu.getReal(out)
            t_fmu.append(time.perf_counter() - t)
        f.close()
    t_lib += run_library()
    med = lambda xs: sorted(xs)[len(xs) // 2]
    print(f"build of the three FMUs: {build:.2f} s; sizes " +
          ", ".join(f"{m} {s:.0f} KiB" for m, s in sizes.items()))
    print(f"Aerodynamics through fmpy: {med(t_fmu) * 1e3:.3f} ms/step (median of {STEPS}); "
          f"library directly: {med(t_lib) * 1e3:.3f} ms/step; ratio {med(t_fmu) / med(t_lib):.3f}")


if __name__ == "__main__":
    main()
