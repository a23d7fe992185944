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
from orchestrator.master import Master
from orchestrator.ssp import export_ssp
from tests.factories import scenario_system
from tests.test_ssp_export import RECORD, coupled_scenarios

_KEEP = []  # destroying a libcosim execution here can crash (see tests/test_fmu_libcosim.py)


def compare(name, fmus, folder):
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    system, info = scenario_system(name, fmus, algorithm="jacobi")
    record = [(c, v) for c, v in RECORD if c in {comp.name for comp in system.components}]
    system.record = record
    t0 = time.perf_counter()
    ours = Master(system).run()
    t1 = time.perf_counter()
    ex = CosimExecution.from_ssp_file(str(export_ssp(system, os.path.join(folder, f"{name}.ssp"), info["name"])))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    fmu_of = {c.name: c.fmu for c in system.components}
    vr = {(c, v): next(x.valueReference for x in read_model_description(str(fmu_of[c])).modelVariables
                       if x.name == v) for c, v in record}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    _KEEP.append((ex, obs))
    theirs = []
    for _ in range(len(ours.times) - 1):
        ex.step()
        theirs.append([obs.last_real_values(index[c], [vr[(c, v)]])[0] for c, v in record])
    t2 = time.perf_counter()
    theirs = np.array(theirs)
    mine = np.column_stack([ours.column(f"{c}.{v}") for c, v in record])[1:]
    scale = np.maximum(np.abs(mine).max(axis=0), 1e-6)
    worst = (np.abs(theirs - mine) / scale).max(axis=0)
    diffs = ", ".join(f"{c}.{v} {d:.1e}" for (c, v), d in zip(record, worst))
    print(f"{name}: {len(theirs)} steps; master {t1 - t0:.1f} s, libcosim {t2 - t1:.1f} s; largest relative "
          f"difference {diffs}", flush=True)


def main() -> None:
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    names = sys.argv[1:] or coupled_scenarios()
    with tempfile.TemporaryDirectory() as tmp:
        fmus = {p.stem: p for p in build_fmus(os.path.join(tmp, "fmus"))}
        for name in names:
            compare(name, fmus, tmp)
    sys.stdout.flush()
    os._exit(0)  # see _KEEP


if __name__ == "__main__":
    main()
