"""Accuracy of the steady solver against the exact Kármán–Trefftz solution.

Run: ``python benchmarks/accuracy_steady.py``. Prints the table of the README:
errors of the far-field loads (Kutta–Joukowski CL, Blasius CM) and of plain
mid-panel pressure integration, at 100/200/400/800 panels.
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import SteadyPanelSolver
from tests.factories import kt_airfoil, kt_section


def main() -> None:
    kt = kt_section()
    af = kt_airfoil(800)
    t = max(af.thickness_at(x) for x in np.linspace(0.05, 0.95, 181))
    print(f"Karman-Trefftz section: t/c = {t:.4f}, TE angle {kt.te_angle_deg:g} deg, "
          f"camber {af.camber_at(0.45):.4f}")
    print(f"{'alpha':>5} {'panels':>6} {'CL exact':>9} {'CL err %':>9} {'CL_p err %':>10} "
          f"{'CM exact':>9} {'CM err':>9} {'CM_p err':>9}")
    for alpha in (0.0, 5.0, 10.0):
        a = np.radians(alpha)
        for n in (100, 200, 400, 800):
            sol = SteadyPanelSolver(kt_airfoil(n, kt)).solve(alpha)
            cl, cm = kt.cl(a), kt.cm(a)
            print(f"{alpha:5.1f} {n:6d} {cl:9.5f} {100 * (sol.cl / cl - 1):9.3f} "
                  f"{100 * (sol.cl_pressure / cl - 1):10.3f} {cm:9.5f} {sol.cm - cm:9.5f} "
                  f"{sol.cm_pressure - cm:9.5f}")


if __name__ == "__main__":
    main()
