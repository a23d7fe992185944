"""The FMUs in a plain C host: no Python in the process, no environment set up."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orchestrator.master import Master
from tests.factories import scenario_system
from tests.fmi_hosts import BARE_ENV, Plan, compile_host, run_host, system_plan
from tests.fmu_helpers import OpenFMU

STEPS = 100
# Each FMU alone: (start values, inputs held over the run, recorded outputs).
ALONE = {
    "Aerodynamics": ({"n_panels": 60, "u": 30.0, "w": 1.5, "delta": 0.02}, ("CL", "CM", "Gamma")),
    "BodyDynamics": ({"CL": 0.4, "CM": -0.01}, ("u", "w", "q", "theta", "h")),
    "Controller": ({"mode": "pid", "theta": -0.01, "q": 0.002}, ("delta",)),
}


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(tmp_path_factory.mktemp("c_host"))


def fmpy_run(path, values, outputs, step=0.01, steps=STEPS):
    """The same run through fmpy in this process: rows of (t, outputs...)."""
    f = OpenFMU(path)
    read = lambda: [f.get(o) for o in outputs]
    try:
        f.initialize(**values)
        rows = [[0.0, *read()]]
        for n in range(steps):
            f.fmu.doStep(n * step, step)
            rows.append([(n + 1) * step, *read()])
        return np.array(rows)
    finally:
        f.close()


@pytest.mark.parametrize("model", list(ALONE))
def test_each_fmu_runs_twice_in_a_bare_c_host(built_fmus, host, tmp_path, model):
    """A C host with an empty environment runs the FMU (instantiate, initialize, 100 steps, free)
    twice in one process; both runs equal the same run through fmpy to the last bit."""
    values, outputs = ALONE[model]
    plan = Plan(tmp_path).fmu("m", built_fmus[model], **values).record("m", *outputs).run(0.0, 0.01, STEPS, 2)
    runs, status, log = run_host(host, plan)
    assert status == 0, log
    assert len(runs) == 2 and len(runs[0]) == STEPS + 1
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(np.array(runs[0]), fmpy_run(built_fmus[model], values, outputs))


def test_three_fmus_in_closed_loop_equal_our_master(built_fmus, host, tmp_path):
    """E2 (bang-bang flight) for 1 s in the bare C host's Jacobi loop equals our Jacobi master."""
    system, _ = scenario_system("E2", built_fmus, stop=1.0, algorithm="jacobi")
    record = [("body", "theta"), ("body", "q"), ("body", "h"), ("ctrl", "delta"), ("aero", "CL"), ("aero", "CM")]
    plan = system_plan(tmp_path, system, record).run(system.start, system.step, round(system.stop / system.step))
    runs, status, log = run_host(host, plan)
    assert status == 0, log
    ours = Master(system).run()
    mine = np.column_stack([ours.column(f"{c}.{v}") for c, v in record])
    theirs = np.array(runs[0])[:, 1:]
    assert theirs.shape == mine.shape
    scale = np.abs(mine).max(axis=0)
    # The far-field loads are rates of the impulses: they amplify last-bit differences ~100x.
    np.testing.assert_allclose(theirs / scale, mine / scale, rtol=0, atol=1e-10)


def controller_plan(built_fmus, tmp_path):
    return Plan(tmp_path).fmu("c", built_fmus["Controller"], mode="pid", theta=-math.radians(1.0)) \
        .record("c", "delta").run(0.0, 0.01, 1)


def test_host_with_libpython_preloaded_starts_the_interpreter(built_fmus, host, tmp_path):
    """With libpython preloaded (a host that links Python but runs none), the FMU starts it:
    a PID step from theta = -1 deg gives delta = kp * 1 deg = 3 deg."""
    from fmus.build import python_runtime
    lib = python_runtime()["library"]
    if not lib:
        pytest.skip("this interpreter has no shared libpython")
    runs, status, log = run_host(host, controller_plan(built_fmus, tmp_path), dict(BARE_ENV, LD_PRELOAD=lib))
    assert status == 0, log
    assert runs[0][-1][1] == pytest.approx(3 * math.radians(1.0), rel=1e-12)


@pytest.mark.parametrize("variable, value, needle", [
    ("AFC_PYTHON_LIBRARY", "/nonexistent/libpython3.11.so", "cannot load the Python runtime "
                                                            "/nonexistent/libpython3.11.so (from AFC_PYTHON_LIBRARY)"),
    ("AFC_PYTHON_EXECUTABLE", "/nonexistent/bin/python", "the Python environment /nonexistent/bin/python "
                                                         "(from AFC_PYTHON_EXECUTABLE) does not exist"),
])
def test_a_missing_runtime_is_one_line_that_says_what_to_set(built_fmus, host, tmp_path, variable, value, needle):
    """A runtime that cannot be found fails fmi2Instantiate with one logged line naming what was
    looked for and the variable that fixes it; the host goes on."""
    runs, status, log = run_host(host, controller_plan(built_fmus, tmp_path), dict(BARE_ENV, **{variable: value}))
    assert status == 3
    lines = [ln for ln in log.splitlines() if ln.startswith("[c 3]")]
    assert any(needle in ln for ln in lines), log
    assert "fmi2Instantiate of c failed" in log


def test_an_environment_without_numpy_is_named(built_fmus, host, tmp_path):
    """An environment whose python has no numpy: the message names the interpreter and the fix."""
    venv = tmp_path / "bare_venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    runs, status, log = run_host(host, controller_plan(built_fmus, tmp_path),
                                 dict(BARE_ENV, AFC_PYTHON_EXECUTABLE=str(python)))
    assert status == 3
    assert f"the Python environment of {python} cannot import numpy" in log, log
    assert f"{python} -m pip install numpy" in log


def test_the_build_records_this_interpreter(built_fmus):
    """The FMU records the libpython and the environment of the interpreter that built it."""
    import zipfile

    from fmus.build import python_runtime
    with zipfile.ZipFile(built_fmus["Aerodynamics"]) as z:
        text = z.read("resources/afc_runtime.txt").decode()
        names = z.namelist()
    record = dict(line.split("=", 1) for line in text.splitlines())
    assert record["executable"] == sys.executable
    assert record["library"] == python_runtime()["library"]
    assert record["version"] == f"{sys.version_info.major}.{sys.version_info.minor}"
    assert {"binaries/linux64/afc_embed.so", "binaries/linux64/afc_python.so"} <= set(names)
    if record["library"]:
        assert Path(record["library"]).is_file()
