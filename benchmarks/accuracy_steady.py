"""Accuracy of the steady solver against exact Kármán–Trefftz solutions.

Run: ``python benchmarks/accuracy_steady.py``. Prints the tables of docs/physics/validation.md: over a family of exact
sections (trailing-edge angle 0-15 deg, 5.6-21 % thick, camber 0-6.7 %, alpha -5 to 12 deg) the
largest errors of the extrapolated loads (``cl``, ``cm``), of the plain Hess–Smith far-field
loads (``cl_panels``, ``cm_panels``) and of mid-panel pressure integration at 100/200/400 panels,
with the observed order of convergence; then one section in detail.
"""
from __future__ import annotations

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import SteadyPanelSolver
from tests.factories import kt_airfoil, kt_section
from tests.reference.karman_trefftz import KarmanTrefftz
from tests.test_steady_exact import FAMILY_ALPHAS, FAMILY_MU, FAMILY_TE_DEG

PANELS = (100, 200, 400)
LOADS = (("cl", "cm", "extrapolated"), ("cl_panels", "cm_panels", "Hess-Smith"),
         ("cl_pressure", "cm_pressure", "pressure"))


def family_errors():
    """Largest |dCL| / max(|CL|, 0.4) and |dCM_c/4| per panel count, load kind and TE angle."""
    worst = {}
    alphas = np.radians(FAMILY_ALPHAS)
    for te in FAMILY_TE_DEG:
        for mu in FAMILY_MU:
            kt = KarmanTrefftz(mu, te)
            cl = np.array([kt.cl(a) for a in alphas])
            cm = np.array([kt.cm(a) for a in alphas])
            for n in PANELS:
                polar = SteadyPanelSolver(kt_airfoil(n, kt)).polar(FAMILY_ALPHAS)
                for cl_name, cm_name, kind in LOADS:
                    e_cl = np.max(np.abs(polar[cl_name] - cl) / np.maximum(np.abs(cl), 0.4))
                    e_cm = np.max(np.abs(polar[cm_name] - cm))
                    for key in ((kind, n, te), (kind, n, "all")):
                        w = worst.setdefault(key, [0.0, 0.0])
                        w[0], w[1] = max(w[0], e_cl), max(w[1], e_cm)
    return worst


def main() -> None:
    worst = family_errors()
    print("Family of exact Karman-Trefftz sections: largest errors over 36 sections x alpha -5..12 deg")
    print(f"{'loads':>13} {'TE':>4} " + " ".join(f"{'CL %':>7} {'CM':>8}" for _ in PANELS)
          + f"  {'order CL':>8} {'order CM':>8}   (panels {', '.join(map(str, PANELS))})")
    for _, _, kind in LOADS:
        for te in (*FAMILY_TE_DEG, "all"):
            rows = [worst[(kind, n, te)] for n in PANELS]
            order = [math.log2(rows[1][j] / rows[2][j]) for j in (0, 1)]
            label = "all" if te == "all" else f"{te:g}"
            print(f"{kind:>13} {label:>4} " + " ".join(f"{100 * r[0]:7.3f} {r[1]:8.5f}" for r in rows)
                  + f"  {order[0]:8.2f} {order[1]:8.2f}")
    kt = kt_section()
    print("\nOne section (t/c = 0.152, camber 2.6 %, TE angle 10 deg), errors:")
    print(f"{'alpha':>5} {'panels':>6} {'CL exact':>9} {'CL err %':>9} {'panels %':>9} {'press. %':>9} "
          f"{'CM exact':>9} {'CM err':>9} {'panels':>9} {'press.':>9}")
    for alpha in (0.0, 5.0, 10.0):
        a = np.radians(alpha)
        for n in PANELS:
            sol = SteadyPanelSolver(kt_airfoil(n, kt)).solve(alpha)
            cl, cm = kt.cl(a), kt.cm(a)
            print(f"{alpha:5.1f} {n:6d} {cl:9.5f} {100 * (sol.cl / cl - 1):9.3f} {100 * (sol.cl_panels / cl - 1):9.3f} "
                  f"{100 * (sol.cl_pressure / cl - 1):9.3f} {cm:9.5f} {sol.cm - cm:9.5f} {sol.cm_panels - cm:9.5f} "
                  f"{sol.cm_pressure - cm:9.5f}")


if __name__ == "__main__":
    main()
