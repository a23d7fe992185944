"""Sweep benchmark: 8 variants of E2 (30 s, 3000 coupled steps each) on 1 and 2 local workers.

Run: ``python benchmarks/sweep.py [--variants 8] [--stop 30] [--repeats 1]``. Prints the cluster
start time, the sweep's wall time on 1 and 2 workers (without the start), the speed-up, and the
overhead per variant beyond the run itself: the 1-worker sweep time per variant minus the median
time of the same runs made in this process by the master alone (each run's own FMU loading and
instantiation count as the run).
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

    direct = []
    for v in variants:
        t0 = time.perf_counter()
        Master(apply(system, v, varied)).run()
        direct.append(time.perf_counter() - t0)
    run_s = statistics.median(direct)
    print(f"E2 to t = {args.stop:g} s, {args.variants} variants; direct run in this process: median {run_s:.3f} s "
          f"(min {min(direct):.3f}, max {max(direct):.3f})")

    walls, starts = {}, {}
    for n in (1, 2):
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            engine = Engine.start(n)
            starts.setdefault(n, []).append(time.perf_counter() - t0)
            with engine:
                t0 = time.perf_counter()
                rows = sweep(system, variants, client=engine.client)
                walls.setdefault(n, []).append(time.perf_counter() - t0)
            assert all(r["status"] == "ok" for r in rows), [r["message"] for r in rows]
            inside = statistics.median(r["wall_s"] for r in rows)
        w, s = statistics.median(walls[n]), statistics.median(starts[n])
        print(f"{n} worker(s): cluster start {s:.2f} s, sweep {w:.2f} s ({w / args.variants:.3f} s per variant), "
              f"with the start {w + s:.2f} s; a run on a worker: median {inside:.3f} s")
    w1, w2 = statistics.median(walls[1]), statistics.median(walls[2])
    s1, s2 = statistics.median(starts[1]), statistics.median(starts[2])
    print(f"speed-up 2 vs 1 worker: {w1 / w2:.2f}x (goal >= 1.8x); with the cluster start {(w1 + s1) / (w2 + s2):.2f}x")
    print(f"overhead per variant beyond the run: {w1 / args.variants - run_s:+.3f} s (goal <= 0.2 s); "
          f"with the cluster start spread over the variants {(w1 + s1) / args.variants - run_s:+.3f} s")


if __name__ == "__main__":
    main()
