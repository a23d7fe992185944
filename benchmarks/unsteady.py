"""Unsteady solver benchmark: cost per step against step number, up to 60,000 steps.

Run: ``python benchmarks/unsteady.py [--steps N] [--cases]``. ``--cases`` prints only the two
reference cases of the speed work: trimmed flight (NACA 4415, 100 panels, E1's trim, dt 0.01 s,
empty wake) and a fine step with a busy free wake (V 30 m/s, dt 0.002 s, 2 deg pitching at
k = 0.2), each on both routes of the solver (the compiled model core and the numpy stages) and with
both methods (the default extrapolated sheet and the paper's Hess-Smith sheet), interleaved:
medians per step, the time inside the core's step (its own cost, what a C host sees of it), wake
vortices, shed-panel iterations, and the default method's cost over the Hess-Smith sheet's.
Otherwise: default settings (free wake, Lamb–Oseen core, far-wake merging on), NACA 4415 with 100
panels, the paper's stepping (V = 55.7 m/s, dt = 0.01 s: 60,000 steps is its 600 s run), and a 2 deg
pitch oscillation at k = 0.05 so that vorticity is shed all the time (at constant conditions nothing
is shed and the wake stays empty). Prints median per-step times in windows of 500 steps, the mean,
the ratio of late to early cost, peak memory, and the per-step time with merging switched off at
steps 1,000 and 2,000.
"""
from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import Airfoil
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from airfoil_model.wake import MergeSettings

V, DT, K = 55.7, 0.01, 0.05


def run(steps: int, merge: bool, report_at: list[int]):
    solver = UnsteadyPanelSolver(Airfoil.naca("4415", 100), chord=1.0,
                                 merge=MergeSettings(enabled=merge))
    solver.initialize(V, 0.0)
    omega = 2 * V * K
    times, n_wake = [], []
    t_all = time.perf_counter()
    for i in range(1, steps + 1):
        t = i * DT
        th = math.radians(2.0) * math.sin(omega * t)
        t0 = time.perf_counter()
        r = solver.step(DT, V * math.cos(th), V * math.sin(th), math.radians(2.0) * omega * math.cos(omega * t), th)
        times.append(time.perf_counter() - t0)
        n_wake.append(r.n_wake)
    total = time.perf_counter() - t_all
    rows = {}
    for at in report_at:
        if at <= steps:
            window = times[max(0, at - 500):at]
            rows[at] = (statistics.median(window), n_wake[at - 1])
    return total / steps, rows


def _timing_core(solver):
    """Wrap the solver's core step call so that the time spent inside it is summed (in .core_time)."""
    if solver.kernels != "compiled":
        return solver
    core, fn = solver._core, solver._core._step_fn
    solver.core_time = 0.0

    def timed(*args):
        t0 = time.perf_counter()
        out = fn(*args)
        solver.core_time += time.perf_counter() - t0
        return out
    core._step_fn = timed
    return solver


def trimmed_case(kernels: str, method: str = "extrapolated", steps: int = 3000, clock: bool = False):
    """Median step [s] in E1's trimmed flight (the loads it flies on), after 500 warm-up steps."""
    from airfoil_model.trim import trim_alpha_delta, trim_cg_speed
    from tests.factories import paper_body_parameters
    airfoil, params = Airfoil.naca("4415", 100), paper_body_parameters()
    trim = trim_alpha_delta(airfoil, params, trim_cg_speed(airfoil, params).speed, 0.25)
    solver = UnsteadyPanelSolver(airfoil, chord=1.0, rho=1.0, kernels=kernels, method=method)
    inputs = (trim.u, trim.w, 0.0, trim.theta, trim.delta)
    solver.initialize(*inputs)
    if clock:
        _timing_core(solver)
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        r = solver.step(0.01, *inputs)
        times.append(time.perf_counter() - t0)
    return times[500:], r.n_wake, r.iterations, getattr(solver, "core_time", 0.0) / steps


def busy_wake_case(kernels: str, method: str = "extrapolated", steps: int = 2000, speed: float = 30.0,
                   dt: float = 0.002, k: float = 0.2, clock: bool = False):
    """Median step [s] with a fine step and a busy free wake (2 deg pitch at k), after 1000 steps."""
    solver = UnsteadyPanelSolver(Airfoil.naca("4415", 100), chord=1.0, kernels=kernels, method=method)
    solver.initialize(speed, 0.0)
    if clock:
        _timing_core(solver)
    omega = 2 * speed * k
    times, n_wake, iterations = [], [], []
    for i in range(1, steps + 1):
        t = i * dt
        th = math.radians(2.0) * math.sin(omega * t)
        t0 = time.perf_counter()
        q = math.radians(2.0) * omega * math.cos(omega * t)
        r = solver.step(dt, speed * math.cos(th), speed * math.sin(th), q, th)
        times.append(time.perf_counter() - t0)
        n_wake.append(r.n_wake)
        iterations.append(r.iterations)
    late = slice(steps // 2, steps)
    return times[late], statistics.mean(n_wake[late]), statistics.mean(iterations[late]), \
        getattr(solver, "core_time", 0.0) / steps


METHODS = ("extrapolated", "hess-smith")  # the default first


def cases(repeats: int = 3) -> None:
    """Both reference cases on both routes and with both methods, interleaved; the compiled route's
    time inside its core; the default method's cost over the Hess-Smith sheet's."""
    rows = {"trimmed": trimmed_case, "busy": busy_wake_case}
    label = {"trimmed": "trimmed flight (NACA 4415, 100 panels, dt 0.01 s, E1's trim)",
             "busy": "fine step, busy free wake (V 30 m/s, dt 0.002 s, 2 deg pitch, k = 0.2)"}
    goal = {"trimmed": 40, "busy": 250}
    for name, case in rows.items():
        med = {(m, r): [] for m in METHODS for r in ("compiled", "numpy")}
        info = {}
        for _ in range(repeats):
            for method, route in med:
                times, nw, it, _ = case(route, method)
                med[(method, route)].append(statistics.median(times))
                info[method] = (nw, it)
        print(label[name])
        for method in METHODS:
            inside = [case("compiled", method, clock=True)[3] for _ in range(repeats)]  # separate runs: the clock costs
            c, n = statistics.median(med[(method, "compiled")]), statistics.median(med[(method, "numpy")])
            ratios = sorted(a / b for a, b in zip(med[(method, "numpy")], med[(method, "compiled")]))
            nw, it = info[method]
            print(f"  method {method}: {nw:.0f} wake vortices, {it:.1f} shed-panel iterations")
            print(f"    compiled core: median {c * 1e6:.0f} us/step through Python (goal <= {goal[name]}; repeats "
                  f"{min(med[(method, 'compiled')]) * 1e6:.0f}-{max(med[(method, 'compiled')]) * 1e6:.0f}), of which "
                  f"{statistics.median(inside) * 1e6:.0f} us inside the core's step (mean per step, median of repeats)")
            print(f"    numpy stages:  median {n * 1e6:.0f} us/step; numpy / compiled {statistics.median(ratios):.1f}x")
        for route in ("compiled", "numpy"):
            ratio = sorted(a / b for a, b in zip(med[(METHODS[0], route)], med[(METHODS[1], route)]))
            # The goal is the default route's (the compiled core, what the FMUs run); the numpy
            # stages are the readable reference.
            target = "; goal <= 1.5" if route == "compiled" else ""
            print(f"  {route}: {METHODS[0]} / {METHODS[1]} step cost {statistics.median(ratio):.2f} "
                  f"(repeats {ratio[0]:.2f}-{ratio[-1]:.2f}{target})")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=60000)
    parser.add_argument("--cases", action="store_true", help="only the two reference cases")
    parser.add_argument("--repeats", type=int, default=3, help="interleaved repeats of each case (--cases)")
    args = parser.parse_args()
    if args.cases:
        cases(args.repeats)
        return
    marks = [m for m in (1000, 2000, 5000, 10000, 20000, 30000, 40000, 50000, 60000) if m <= args.steps]
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    mean, rows = run(args.steps, True, marks)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    print(f"Unsteady panel method (default), NACA 4415, 100 panels, free wake, merging on, {args.steps} steps")
    print(f"{'step':>7} {'median ms/step (last 500)':>26} {'wake vortices':>14}")
    for at, (med, nw) in rows.items():
        print(f"{at:7d} {med * 1e3:26.3f} {nw:14d}")
    first, last = rows[marks[0]][0], rows[marks[-1]][0]
    print(f"mean over the run: {mean * 1e3:.3f} ms/step (goal <= 1 ms)")
    print(f"cost at step {marks[-1]} / cost at step {marks[0]}: {last / first:.2f} (goal <= 1.5)")
    print(f"peak resident memory: {rss1 / 1024:.0f} MiB (grew by {(rss1 - rss0) / 1024:.1f} MiB during the run)")
    _, raw = run(2000, False, [1000, 2000])
    print("merging off: " + ", ".join(f"step {at}: {med * 1e3:.2f} ms/step ({nw} vortices)"
                                      for at, (med, nw) in raw.items()))


if __name__ == "__main__":
    main()
