"""SSP export: the archive runs in libcosim and agrees with our master in the same orchestration."""
import zipfile

import numpy as np
import pytest

from orchestrator.master import Master
from orchestrator.ssp import export_ssp
from orchestrator.system import ScenarioError
from tests.factories import scenario_system

_KEEP = []  # libcosim executions stay alive (see tests/test_fmu_libcosim.py)


def test_archive_layout(built_fmus, tmp_path):
    """The archive holds SystemStructure.ssd and the FMUs; parameters are bound inline."""
    system, info = scenario_system("E2", built_fmus)
    path = export_ssp(system, tmp_path / "e2.ssp", info["name"])
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        ssd = z.read("SystemStructure.ssd").decode()
    assert "SystemStructure.ssd" in names
    assert {"resources/Aerodynamics.fmu", "resources/BodyDynamics.fmu", "resources/Controller.fmu"} <= set(names)
    assert 'name="delta_band"' in ssd and 'stepSize="0.01"' in ssd and ssd.count("<ssd:Connection ") == 11


def test_signals_are_refused(built_fmus, tmp_path):
    """A prescribed-motion scenario has no SSP form: refused by name."""
    system, _ = scenario_system("B1", built_fmus)
    with pytest.raises(ScenarioError, match="signals"):
        export_ssp(system, tmp_path / "b1.ssp")


def test_libcosim_runs_the_archive_like_our_jacobi_master(built_fmus, tmp_path):
    """libcosim's fixed-step (Jacobi) run of scenario D equals our Jacobi master to 1e-9 relative."""
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from fmpy import read_model_description
    log_output_level(CosimLogLevel.ERROR)
    system, info = scenario_system("D", built_fmus, stop=1.0, algorithm="jacobi")
    ours = Master(system).run()
    path = export_ssp(system, tmp_path / "d.ssp", info["name"])
    ex = CosimExecution.from_ssp_file(str(path), step_size=int(round(system.step * 1e9)))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    vr = {v.name: v.valueReference for v in read_model_description(str(built_fmus["BodyDynamics"])).modelVariables}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    _KEEP.append((ex, obs))
    theirs = []
    for _ in range(len(ours.times) - 1):
        ex.step()
        theirs.append(obs.last_real_values(index["body"], [vr["theta"], vr["q"]]))
    theirs = np.array(theirs)
    mine = np.column_stack([ours.column("body.theta"), ours.column("body.q")])[1:]
    scale = np.abs(mine).max(axis=0)
    np.testing.assert_allclose(theirs / scale, mine / scale, rtol=0, atol=1e-9)
