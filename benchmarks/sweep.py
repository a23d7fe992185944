"""Sweep benchmark: 8 variants of E2 (30 s, 3000 coupled steps each) on 1 and 2 local workers.

Run: ``python benchmarks/sweep.py [--variants 8] [--stop 30] [--repeats 1]``. Prints, per repeat, the cluster
start time, the sweep's wall time on 1 and 2 workers (without the start), the speed-up, and the
overhead per variant beyond the run itself: the 1-worker sweep time per variant minus the median
time of a run as the worker measured it (each run's own FMU loading and instantiation count as
the run); and, against the same runs made in this process by the master alone just before, the
ratio of a run's time on the worker to its time here (this shared machine drifts by 10-20 %
between minutes, so that ratio is noisy).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmus.build import ensure_built
from orchestrator.cli import SCENARIO_DIR
from orchestrator.master import Master
from orchestrator.scenario import load
from orchestrator.sweep import Engine, apply, resolve, sweep

FMU_DIR = Path(__file__).resolve().parents[1] / "build" / "fmus"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", type=int, default=8)
    ap.add_argument("--stop", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    ensure_built(FMU_DIR)
    system = load(SCENARIO_DIR / "E2_bang_bang.toml", lambda name, base: FMU_DIR / f"{name}.fmu")[0]
    system.stop = args.stop
    variants = [{"ctrl.delta_pos_deg": 12.0 + 0.5 * k} for k in range(args.variants)]
    varied = resolve(system, ["ctrl.delta_pos_deg"])

    speedups, overheads, ratios = [], [], []
    for rep in range(args.repeats):
        direct = []
        for v in variants:
            t0 = time.perf_counter()
            Master(apply(system, v, varied)).run()
            direct.append(time.perf_counter() - t0)
        run_s = statistics.median(direct)
        wall, start, inside = {}, {}, {}
        for n in (1, 2):
            t0 = time.perf_counter()
            engine = Engine.start(n)
            start[n] = time.perf_counter() - t0
            with engine:
                t0 = time.perf_counter()
                rows = sweep(system, variants, client=engine.client)
                wall[n] = time.perf_counter() - t0
            assert all(r["status"] == "ok" for r in rows), [r["message"] for r in rows]
            inside[n] = statistics.median(r["wall_s"] for r in rows)
        speedups.append(wall[1] / wall[2])
        overheads.append(wall[1] / args.variants - inside[1])
        ratios.append(inside[1] / run_s)
        print(f"repeat {rep + 1}: direct run median {run_s:.3f} s; 1 worker: start {start[1]:.2f} s, sweep "
              f"{wall[1]:.2f} s, a run on the worker {inside[1]:.3f} s; 2 workers: start {start[2]:.2f} s, sweep "
              f"{wall[2]:.2f} s, a run {inside[2]:.3f} s; speed-up {speedups[-1]:.2f}x, overhead per variant "
              f"{overheads[-1]:+.3f} s, with the start {(wall[1] + start[1]) / args.variants - inside[1]:+.3f} s")
    print(f"E2 to t = {args.stop:g} s, {args.variants} variants, {args.repeats} repeat(s), medians:")
    print(f"  speed-up 2 vs 1 worker: {statistics.median(speedups):.2f}x (range {min(speedups):.2f}-"
          f"{max(speedups):.2f}; goal >= 1.8x)")
    print(f"  overhead per variant beyond the run: {statistics.median(overheads):+.3f} s (range "
          f"{min(overheads):+.3f} to {max(overheads):+.3f}; goal <= 0.2 s)")
    print(f"  a run on a worker / the same run in this process: {statistics.median(ratios):.2f} (range "
          f"{min(ratios):.2f}-{max(ratios):.2f})")

if __name__ == "__main__":
    main()
