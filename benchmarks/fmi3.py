"""The FMI 3.0 FMUs against the FMI 2.0 standalone ones, measured in the same run.

Run: ``python benchmarks/fmi3.py [--repeats N]``. Builds both versions (linux64, and win64 where
mingw-w64 is installed; timed), then prints medians over N interleaved repeats (default 5):

- E1 (600 s, 60,000 steps) with our master through each version, and their ratio;
- reading the Aerodynamics FMU's arrays (cp, x_nodes, y_nodes at 100 panels; wake_x, wake_y,
  wake_gamma at the default wake_capacity) with one fmi3GetFloat64 call through ctypes after each
  step of a free-wake run (the incidence varying), per step, against the step itself;
- E2 with ``aero.cp`` recorded (100 more columns) against E2 as it is;
- the FMUs' sizes.
"""
from __future__ import annotations

import argparse
import ctypes
import math
import os
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from fmpy import read_model_description
from fmpy.fmi3 import FMU3Slave

from fmus.build import build_fmus
from orchestrator.master import Master
from tests.factories import scenario_system


def run(fmus: dict, name: str, record=()) -> float:
    """The stepping time [s] of a scenario through ``fmus`` with our master."""
    system, _ = scenario_system(name, fmus)
    system.record = [*system.record, *record]
    result = Master(system).run()
    assert result.failure is None, result.failure
    return result.stats["step_time"]


def array_reads(path: Path, folder: Path, steps: int = 400) -> tuple[float, float]:
    """Per step of a free-wake run (the incidence varying): the step [us] and one read of all six
    arrays [us]."""
    with zipfile.ZipFile(path) as z:
        z.extractall(folder)
    md = read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    sizes = {v.name: v.shape[0] for v in md.modelVariables if v.shape}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=str(folder), modelIdentifier="Aerodynamics", instanceName="b")
    fmu.instantiate()
    fmu.enterInitializationMode(startTime=0.0)
    fmu.setFloat64([vr["u"], vr["w"]], [30.0, 2.0])
    fmu.exitInitializationMode()
    names = ("cp", "x_nodes", "y_nodes", "wake_x", "wake_y", "wake_gamma")
    refs = (ctypes.c_uint * 6)(*(vr[n] for n in names))
    total = sum(sizes[n] for n in names)
    out = (ctypes.c_double * total)()
    get, c = fmu.dll.fmi3GetFloat64, ctypes.c_void_p(fmu.component)
    step_times, read_times = [], []
    for k in range(steps):
        fmu.setFloat64([vr["w"]], [2.0 + 0.5 * math.sin(0.05 * k)])  # a wake that sheds, one body
        t0 = time.perf_counter()
        fmu.doStep(0.01 * k, 0.01)
        t1 = time.perf_counter()
        assert get(c, refs, ctypes.c_size_t(6), out, ctypes.c_size_t(total)) == 0
        t2 = time.perf_counter()
        step_times.append(t1 - t0)
        read_times.append(t2 - t1)
    fmu.terminate()
    fmu.freeInstance()
    late = slice(steps // 2, None)
    return statistics.median(step_times[late]) * 1e6, statistics.median(read_times[late]) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        t0 = time.perf_counter()
        paths = build_fmus(tmp / "fmus", standalone=True, fmi=(2, 3))
        build = time.perf_counter() - t0
        two = {p.stem: p for p in paths if p.parent.name != "fmi3"}
        three = {p.stem: p for p in paths if p.parent.name == "fmi3"}
        e1 = {"2": [], "3": []}
        e2 = {"plain": [], "cp": []}
        reads = []
        for k in range(args.repeats):
            for version, fmus in (("2", two), ("3", three)):
                e1[version].append(run(fmus, "E1"))
            e2["plain"].append(run(three, "E2"))
            e2["cp"].append(run(three, "E2", [("aero", "cp")]))
            reads.append(array_reads(three["Aerodynamics"], tmp / f"reads{k}"))
        med = statistics.median
        ratios = [b / a for a, b in zip(e1["2"], e1["3"])]
        print(f"build of both versions (4 models, {len({p.parent for p in paths})} folders): {build:.1f} s")
        print(f"E1, 60,000 steps, our master: FMI 2.0 {med(e1['2']):.2f} s, FMI 3.0 {med(e1['3']):.2f} s; "
              f"FMI 3.0 / FMI 2.0 = {med(ratios):.3f} (repeats {min(ratios):.3f}-{max(ratios):.3f})")
        step, read = med([r[0] for r in reads]), med([r[1] for r in reads])
        print(f"Aerodynamics FMU, free wake shedding: step {step:.1f} us; reading all six arrays "
              f"(100 + 2 x 101 + 3 x 1024 values) {read:.1f} us per step")
        print(f"E2 (3,000 steps) through the FMI 3.0 FMUs: {med(e2['plain']):.3f} s; recording aero.cp as well: "
              f"{med(e2['cp']):.3f} s")
        for version, fmus in (("2.0", two), ("3.0", three)):
            print(f"sizes FMI {version}: " + ", ".join(f"{m} {p.stat().st_size / 1024:.0f} KiB"
                                                     for m, p in sorted(fmus.items())))


if __name__ == "__main__":
    main()
