"""libcosim against our Jacobi master on the whole run of every coupled scenario.

Run: ``python benchmarks/libcosim_equality.py [SCENARIO ...]`` (default: every coupled
scenario). Builds the FMUs into a temporary folder, exports each scenario with
``export_ssp`` and runs it in libcosim (``CosimExecution.from_ssp_file`` with the step
size read from the archive) and in our master (Jacobi, the same step); prints, per
scenario, the steps, both wall times and the largest difference of each recorded
variable over the run, relative to its largest magnitude (at least 1e-6 in SI units).
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import numpy as np

from fmus.build import build_fmus
from tests.factories import scenario_system
from tests.fmi_hosts import libcosim_and_master
from tests.test_ssp_export import coupled_scenarios


def compare(name, fmus, folder):
    system, info = scenario_system(name, fmus)
    t0 = time.perf_counter()
    record, theirs, mine = libcosim_and_master(system, info["name"], os.path.join(folder, f"{name}.ssp"))
    wall = time.perf_counter() - t0
    scale = np.maximum(np.abs(mine).max(axis=0), 1e-6)
    worst = (np.abs(theirs - mine) / scale).max(axis=0)
    diffs = ", ".join(f"{c}.{v} {d:.1e}" for (c, v), d in zip(record, worst))
    print(f"{name}: {len(theirs)} steps; both runs {wall:.1f} s; largest relative difference {diffs}", flush=True)


def main() -> None:
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    names = sys.argv[1:] or coupled_scenarios()
    with tempfile.TemporaryDirectory() as tmp:
        fmus = {p.stem: p for p in build_fmus(os.path.join(tmp, "fmus"))}
        for name in names:
            compare(name, fmus, tmp)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
