"""SSP export: the archive runs in libcosim and agrees with our master in the same orchestration."""
import zipfile

import numpy as np
import pytest

from orchestrator.ssp import export_ssp
from orchestrator.system import ScenarioError
from tests.factories import scenario_system
from tests.fmi_hosts import libcosim_and_master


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


def coupled_scenarios():
    """Every built-in scenario of connected FMUs with no prescribed signal (those have an SSP form)."""
    from orchestrator.cli import SCENARIO_DIR
    from orchestrator.scenario import load
    names = []
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        system, info = load(path, lambda fmu, base: fmu)
        if system.connections and not system.signals:
            names.append(info["name"])
    return names


def test_the_coupled_scenarios_are_the_expected_ones():
    """The parametrization below covers the paper's coupled cases (and any new one)."""
    assert {"D", "E1", "E2", "F1", "F2"} <= set(coupled_scenarios())


WHOLE_RUNS = ("D", "E2")  # the others' whole runs take minutes: benchmarks/libcosim_equality.py


CASES = [pytest.param(name, given, 1.0, id=f"{name}-1s-{'step-given' if given else 'step-from-archive'}")
         for name in coupled_scenarios() for given in (False, True)]
CASES += [pytest.param(name, False, None, id=f"{name}-whole-run", marks=pytest.mark.slow) for name in WHOLE_RUNS]


@pytest.mark.parametrize("name, step_given, stop", CASES)
def test_libcosim_runs_the_archive_like_our_jacobi_master(flavour_fmus, tmp_path, name, step_given, stop):
    """libcosim's fixed-step run of the exported archive (the step size read from the archive, or
    given) equals our Jacobi master at every step to 1e-8 relative: the first second of every
    coupled scenario, the whole run of D and E2 (the whole runs of all are measured by
    benchmarks/libcosim_equality.py), through the Python FMUs and through the standalone ones.

    One exception, measured: a variable held near zero (E1's trimmed moment coefficient and
    pitch rate, E2's pitch held within 4e-6 rad) is a zero of roundoff size, and libcosim steps
    with h = t(n+1) - t(n) computed in floating point (an ulp off 0.01 at some steps), which the
    rates of the far-field loads and the wake amplify there to ~1e-13 absolute while the
    body's state agrees to 1e-15: a variable whose largest magnitude stays below 1e-3 (SI) is
    compared to 1e-7 absolute. The far-field loads are rates of the flow's impulses: over E2's 30 s
    those ulps reach 6e-9 of its largest moment coefficient (the pressure moment: 1e-13)."""
    pytest.importorskip("libcosimpy")
    system, info = scenario_system(name, flavour_fmus)
    system.stop = stop or system.stop
    record, theirs, mine = libcosim_and_master(system, info["name"], tmp_path / f"{name}.ssp", step_given)
    scale = np.maximum(np.abs(mine).max(axis=0), 1e-6)  # a variable that stays ~0 (trim): 1e-6 SI
    exact = [k for k in range(len(record)) if scale[k] >= 1e-3]
    np.testing.assert_allclose(theirs[:, exact] / scale[exact], mine[:, exact] / scale[exact], rtol=0, atol=1e-8)
    assert (np.abs(theirs - mine) <= 1e-7 + 1e-8 * scale).all()


def test_fmpy_ssp_runner_feeding_zeros_first_runs_the_archive(built_fmus, tmp_path):
    """fmpy's SSP runner feeds every connected input 0 at the first step: the Aerodynamics FMU
    rests at zero airspeed (zero loads), starts its flow when the body's speed arrives, and the
    run reaches its end (before, it died at t = 0 with "airspeed is zero")."""
    from fmpy.ssp.simulation import simulate_ssp
    system, info = scenario_system("E2", built_fmus, stop=0.5)
    path = export_ssp(system, tmp_path / "e2.ssp", info["name"])
    out = simulate_ssp(str(path), stop_time=0.5, step_size=0.01)
    assert len(out) == 50 and out["time"][-1] == pytest.approx(0.49, abs=1e-9)
    assert out["aero.CL"][0] == 0.0  # the first step at rest
    assert np.all(out["aero.CL"][1:] != 0.0) and np.all(np.isfinite(out["aero.CL"]))
    assert 990.0 < out["body.h"][-1] < 1001.0


def test_fmpy_ssp_runner_wires_exactly_the_scenarios_connections(built_fmus, tmp_path):
    """The components list only the connectors the system connects or sets, so fmpy's SSP runner
    (which feeds every listed input) wires exactly the scenario's connections and feeds no input
    the scenario leaves at its start value (before, it wired aero.CL -> body.CD)."""
    from fmpy.ssp.ssd import find_connectors, get_connections, read_ssd
    system, info = scenario_system("E2", built_fmus)
    path = export_ssp(system, tmp_path / "e2.ssp", info["name"])
    ssd = read_ssd(str(path))
    wired = {((a.parent.name, a.name), (b.parent.name, b.name)) for a, b in get_connections(ssd.system)}
    assert wired == {(c.src, c.dst) for c in system.connections}
    inputs = {(c.parent.name, c.name) for c in find_connectors(ssd.system) if c.kind == "input"}
    assert inputs == {c.dst for c in system.connections}
