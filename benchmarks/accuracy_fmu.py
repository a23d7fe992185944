"""Accuracy of the Aerodynamics FMU's own steady loads against exact Kármán–Trefftz solutions.

Run: ``python benchmarks/accuracy_fmu.py [--python]``. Over the family of exact sections of
``benchmarks/accuracy_steady.py`` (trailing-edge angle 0-15 deg, 5.6-21 % thick, camber 0-6.7 %,
alpha -5 to 12 deg) it prints, for each method of the FMU (``method`` = extrapolated, the default,
and hess-smith, the paper's) at 100 and 200 panels, the largest errors of CL (relative to
max(|CL|, 1)) and of CM about c/4 after a steady start, with the section given

- as exact nodes (the library's solver on the compiled core, the code the FMU runs), and
- as a .dat file of 600 exact panels that the FMU itself re-panels (the standalone FMU through
  fmpy, or the Python FMU with ``--python``);

then the issue's four sections in detail with the polar's own error beside them, and each
method's time per steady start.
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import SteadyPanelSolver, UnsteadyPanelSolver
from tests.factories import kt_airfoil, selig_text
from tests.fmu_helpers import OpenFMU
from tests.reference.karman_trefftz import KarmanTrefftz
from tests.test_steady_exact import FAMILY_ALPHAS, FAMILY_MU, FAMILY_TE_DEG

METHODS = ("extrapolated", "hess-smith")
PANELS = (100, 200)
FILE_PANELS = 600  # the exact nodes written to the .dat files the FMU re-panels
V = 30.0
ISSUE_SECTIONS = ((complex(-0.05, 0.0), 3.0), (complex(-0.13, 0.02), 14.0), (complex(-0.09, 0.09), 8.0),
                  (complex(-0.08, 0.04), 0.0))


def exact(kt: KarmanTrefftz, alphas_deg) -> tuple[np.ndarray, np.ndarray]:
    """The exact CL and CM about c/4 at the angles [deg]."""
    a = np.radians(alphas_deg)
    return np.array([kt.cl(x) for x in a]), np.array([kt.cm(x) for x in a])


def errors(cl, cm, cl_exact, cm_exact) -> tuple[float, float]:
    """Largest |dCL| / max(|CL|, 1) [1] and |dCM| [1]."""
    return (float(np.max(np.abs(cl - cl_exact) / np.maximum(np.abs(cl_exact), 1.0))),
            float(np.max(np.abs(cm - cm_exact))))


def nodes_loads(kt, n, method, alphas_deg):
    """CL, CM of the library's solver (compiled core) after a steady start on exact nodes."""
    solver = UnsteadyPanelSolver(kt_airfoil(n, kt), method=method)
    rows = [solver.initialize(V * math.cos(a), V * math.sin(a)) for a in np.radians(alphas_deg)]
    return np.array([r.cl for r in rows]), np.array([r.cm for r in rows])


def fmu_loads(fmu_path, dat, n, method, alphas_deg):
    """CL, CM of the Aerodynamics FMU after a steady start (Initialization Mode outputs, then one
    step) on the .dat file ``dat``, re-panelled by the FMU to n panels."""
    cl, cm = [], []
    for a in np.radians(alphas_deg):
        f = OpenFMU(fmu_path)
        try:
            f.initialize(airfoil=str(dat), n_panels=n, method=method, u=V * math.cos(a), w=V * math.sin(a))
            try:
                f.fmu.doStep(0.0, 0.01)
            except Exception:
                raise RuntimeError(f"{dat.name} {n} {method} {a}: {f.messages}") from None
            cl.append(f.get("CL"))
            cm.append(f.get("CM"))
        finally:
            f.close()
    return np.array(cl), np.array(cm)


def build_fmu(python: bool, out: Path) -> Path:
    from fmus.build import build_fmus
    paths = build_fmus(out) if python else build_fmus(out, standalone=True, platforms=("linux64",))
    return next(p for p in paths if p.stem == "Aerodynamics")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", action="store_true", help="the Python FMU instead of the standalone one")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmu = build_fmu(args.python, tmp / "fmus")
        worst = {}
        for te in FAMILY_TE_DEG:
            for j, mu in enumerate(FAMILY_MU):
                kt = KarmanTrefftz(mu, te)
                cl_x, cm_x = exact(kt, FAMILY_ALPHAS)
                dat = tmp / f"kt_{te:g}_{j}.dat"
                dat.write_text(selig_text(kt_airfoil(FILE_PANELS, kt), f"KT mu={mu} te={te}"))
                for method in METHODS:
                    for n in PANELS:
                        for source, loads in (("nodes", nodes_loads(kt, n, method, FAMILY_ALPHAS)),
                                              ("file", fmu_loads(fmu, dat, n, method, FAMILY_ALPHAS))):
                            e = errors(*loads, cl_x, cm_x)
                            for key in ((method, source, n, te), (method, source, n, "all")):
                                w = worst.setdefault(key, [0.0, 0.0])
                                w[0], w[1] = max(w[0], e[0]), max(w[1], e[1])
        print(f"The Aerodynamics FMU's steady loads ({'Python' if args.python else 'standalone'} FMU for the files): "
              f"largest errors over {len(FAMILY_TE_DEG) * len(FAMILY_MU)} exact sections x alpha "
              f"{FAMILY_ALPHAS.min():g}..{FAMILY_ALPHAS.max():g} deg")
        print(f"{'method':>13} {'section':>7} {'TE':>4} " + " ".join(f"{f'CL % ({n})':>10} {f'CM ({n})':>9}"
                                                                   for n in PANELS))
        for method in METHODS:
            for source in ("nodes", "file"):
                for te in (*FAMILY_TE_DEG, "all"):
                    label = "all" if te == "all" else f"{te:g}"
                    print(f"{method:>13} {source:>7} {label:>4} " + " ".join(
                        f"{100 * worst[(method, source, n, te)][0]:10.3f} {worst[(method, source, n, te)][1]:9.5f}"
                        for n in PANELS))
        alphas = np.arange(-4.0, 8.5, 2.0)
        print("\nThe issue's sections (exact nodes, alpha -4..8 deg): largest CL error % (CM error)")
        print(f"{'section':>28} " + " ".join(f"{f'{m} {n}':>22}" for m in METHODS for n in PANELS)
              + f" {'polar 100':>20}")
        for mu, te in ISSUE_SECTIONS:
            kt = KarmanTrefftz(mu, te)
            cl_x, cm_x = exact(kt, alphas)
            cells = []
            for method in METHODS:
                for n in PANELS:
                    e = errors(*nodes_loads(kt, n, method, alphas), cl_x, cm_x)
                    cells.append(f"{100 * e[0]:10.3f} ({e[1]:8.5f})")
            polar = SteadyPanelSolver(kt_airfoil(100, kt)).polar(alphas)
            e = errors(polar["cl"], polar["cm"], cl_x, cm_x)
            print(f"{f'mu = {mu.real:+.2f}{mu.imag:+.2f}i, TE {te:g}':>28} " + " ".join(f"{c:>22}" for c in cells)
                  + f" {f'{100 * e[0]:.3f} ({e[1]:.5f})':>20}")
        print("\nTime of a steady start (solver made, geometry factored, loads), median of 5 [ms]:")
        kt = KarmanTrefftz(FAMILY_MU[4], 10.0)
        for method in METHODS:
            for n in PANELS:
                airfoil, times = kt_airfoil(n, kt), []
                for _ in range(5):
                    t0 = time.perf_counter()
                    UnsteadyPanelSolver(airfoil, method=method).initialize(V, 2.0)
                    times.append(time.perf_counter() - t0)
                print(f"  {method:>13} {n:4d} panels: {1e3 * statistics.median(times):7.2f}")


if __name__ == "__main__":
    main()
