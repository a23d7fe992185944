"""Steady Hess–Smith benchmark: time per solve and per polar, against XFOIL when installed.

Run: ``python benchmarks/steady.py``. Prints medians (machines here are
shared and noisy) and the ratio to XFOIL's whole inviscid run of the same
201-angle polar (-10 to 10 deg by 0.1 deg). XFOIL is Debian's ``xfoil``
package; its SIGFPE trap is disabled with a one-line LD_PRELOAD shim built
here with gcc (XFOIL 6.99 traps floating-point exceptions in OPER). Debian's XFOIL holds at
most 364 nodes, so it runs with 360, on the same closed-trailing-edge NACA
4415 (a dense coordinate file it re-panels itself) rather than its own
blunt one.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _timing import median_time

from airfoil_model import Airfoil, SteadyPanelSolver

ALPHAS = np.round(np.arange(-100, 101) / 10.0, 10)


def our_polar(n_panels: int, closed_te: bool = True):
    """Geometry, assembly, factorisation and 201 solve() calls, as a user would write it."""
    solver = SteadyPanelSolver(Airfoil.naca("4415", n_panels=n_panels, closed_te=closed_te))
    return [solver.solve(a) for a in ALPHAS]


def xfoil_polar(workdir: str, nodes: int = 360):
    """Run XFOIL's inviscid NACA 4415 polar; return (median seconds, alpha, CL, CM) or None."""
    exe = shutil.which("xfoil")
    gcc = shutil.which("gcc")
    if exe is None or gcc is None:
        return None
    shim_c = os.path.join(workdir, "shim.c")
    shim = os.path.join(workdir, "shim.so")
    with open(shim_c, "w") as fh:
        fh.write("void _gfortran_set_fpe(int x) {}\n")
    subprocess.run([gcc, "-shared", "-fPIC", "-o", shim, shim_c], check=True)
    polar = os.path.join(workdir, "polar.txt")
    # XFOIL's own NACA 4415 has a blunt trailing edge: give it our closed one
    # (a dense Selig file) and let it re-panel to its own node count.
    dat = os.path.join(workdir, "naca4415.dat")
    fine = Airfoil.naca("4415", n_panels=400)  # its buffer holds ~570 points
    with open(dat, "w") as fh:
        fh.write("NACA 4415 closed TE\n")
        fh.writelines(f"{a:.10f} {b:.10f}\n" for a, b in zip(fine.x[::-1], fine.y[::-1]))
    script = (f"PLOP\nG F\n\nLOAD {dat}\nPPAR\nN {nodes}\n\n\nOPER\nPACC\n{polar}\n\n"
              "ASEQ -10 10 0.1\n\nQUIT\n").encode()
    env = dict(os.environ, LD_PRELOAD=shim)

    def once():
        if os.path.exists(polar):
            os.remove(polar)
        subprocess.run([exe], input=script, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, env=env, check=False, cwd=workdir)

    seconds = median_time(once, repeat=15, warmup=1)
    data = []
    with open(polar) as fh:
        for line in fh:
            parts = line.split()
            try:
                data.append([float(parts[0]), float(parts[1]), float(parts[4])])
            except (ValueError, IndexError):
                continue
    data = np.array(data)
    return seconds, data[:, 0], data[:, 1], data[:, 2]


def main() -> None:
    print("Steady Hess-Smith, NACA 4415, medians of 21 runs")
    print(f"{'panels':>7} {'assembly+LU [ms]':>17} {'one solve [us]':>15} {'201-angle polar [ms]':>21}")
    results = {}
    for n in (100, 200, 400):
        af = Airfoil.naca("4415", n_panels=n)
        t_build = median_time(lambda af=af: SteadyPanelSolver(af))
        solver = SteadyPanelSolver(af)
        t_solve = median_time(lambda solver=solver: solver.solve(4.0), repeat=2001)
        t_polar = median_time(lambda n=n: our_polar(n))
        results[n] = t_polar
        print(f"{n:7d} {t_build * 1e3:17.2f} {t_solve * 1e6:15.1f} {t_polar * 1e3:21.2f}")

    with tempfile.TemporaryDirectory() as tmp:
        xf = xfoil_polar(tmp)
    if xf is None:
        print("XFOIL not installed (apt-get install xfoil): no comparison")
    else:
        seconds, alpha, cl_xf, cm_xf = xf
        print(f"XFOIL 6.99 whole run (load, panel, 201 angles), 360 nodes: {seconds * 1e3:.1f} ms "
              "(median of 15)")
        print(f"ratio ours(400 panels) / XFOIL = {results[400] / seconds:.3f}   (goal <= 0.3)")
        ours = SteadyPanelSolver(Airfoil.naca("4415", n_panels=400))
        pick = [np.argmin(np.abs(alpha - a)) for a in (-5.0, 0.0, 5.0, 10.0)]
        for k in pick:
            sol = ours.solve(alpha[k])
            print(f"  alpha {alpha[k]:5.1f}: CL ours {sol.cl:.4f} XFOIL {cl_xf[k]:.4f}   "
                  f"CM ours {sol.cm:.4f} XFOIL {cm_xf[k]:.4f}")

    cli = shutil.which("airfoil-cosim")
    cmd = [cli] if cli else [sys.executable, "-m", "orchestrator.cli"]
    cmd += ["polar", "NACA4415", "--alpha=-10:10:0.1", "--panels", "400", "--format", "csv",
            "--output", os.devnull]
    t_cli = median_time(lambda: subprocess.run(cmd, check=True, capture_output=True), repeat=7, warmup=1)
    print(f"CLI whole process (start-up, import, polar, output): {t_cli * 1e3:.0f} ms (median of 7)")
    t_import = median_time(lambda: subprocess.run([sys.executable, "-c", "import airfoil_model"],
                                                  check=True), repeat=7, warmup=1)
    print(f"  of which Python start-up + import numpy/scipy/airfoil_model: {t_import * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
