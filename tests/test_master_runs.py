"""The master on the FMUs: equal to a direct loop, orchestrations, adaptive steps, failures."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, UnsteadyPanelSolver
from airfoil_model.dynamics import BodyParameters, RigidBody2D
from orchestrator.master import Master, RunError
from orchestrator.system import Signal
from tests.factories import scenario_system


def test_master_equals_a_direct_loop(built_fmus):
    """Scenario D through the FMUs (Gauss-Seidel) equals the same loop over the library objects."""
    system, _ = scenario_system("D", built_fmus, stop=1.0)
    result = Master(system).run()
    p = {k: v for k, v in system.components[1].parameters.items()}
    body = RigidBody2D(BodyParameters(p["m"], p["I"], p["rho"], p["chord"], p["span"], p["g"]),
                       p["u0"], p["w0"], p["q0"], p["theta0"], p["x0"], p["h0"])
    aero = UnsteadyPanelSolver(Airfoil.naca("4415", 100), hinge_x=0.75, x_ref=0.25, chord=1.0, rho=1.0)
    o = body.outputs()
    r = aero.initialize(o["u"], o["w"], o["q"], o["theta"], 0.0)
    theta, cl = [o["theta"]], [r.cl]
    for _ in range(100):
        o = dict(zip(("u", "w", "q", "theta", "x", "z"), body.step(0.01, r.cl, 0.0, r.cm)))  # no drag
        r = aero.step(0.01, o["u"], o["w"], o["q"], o["theta"], 0.0)
        theta.append(o["theta"])
        cl.append(r.cl)
    np.testing.assert_allclose(result.column("body.theta"), theta, rtol=0, atol=1e-13)
    np.testing.assert_allclose(result.column("aero.CL"), cl, rtol=0, atol=1e-12)


def test_gauss_seidel_and_jacobi_converge_to_each_other(built_fmus):
    """The two orchestrations differ less and less as the step shrinks (4x less over an 8x smaller step)."""
    diffs = []
    for h in (0.04, 0.02, 0.01, 0.005):
        ends = []
        for algorithm in ("gauss-seidel", "jacobi"):
            system, _ = scenario_system("D", built_fmus, stop=1.0, step=h, algorithm=algorithm)
            ends.append(Master(system).run().column("body.q")[-1])
        diffs.append(abs(ends[0] - ends[1]))
    assert np.all(np.diff(diffs) < 0) and diffs[0] > 4 * diffs[-1]


def test_adaptive_step_meets_its_tolerance_and_rolls_back(built_fmus):
    """From a 0.2 s first step the adaptive master rejects, shrinks, and tracks a fine reference."""
    fine, _ = scenario_system("D", built_fmus, stop=1.0, step=0.0025)
    ref = Master(fine).run()
    system, _ = scenario_system("D", built_fmus, stop=1.0, step=0.2, algorithm="adaptive",
                                tolerance=1e-5)
    result = Master(system).run()
    st = result.stats
    assert st["rejected"] >= 1 and st["min_step"] < 0.2 and result.times[-1] == pytest.approx(1.0)
    q_ref = np.interp(result.times, ref.times, ref.column("body.q"))
    assert np.abs(result.column("body.q") - q_ref).max() < 2e-3 * np.abs(q_ref).max()


def test_failing_fmu_keeps_the_results_so_far(built_fmus):
    """An FMU error at t = 0.3 s stops the run, names the FMU, time and status, keeps the results."""
    system, _ = scenario_system("A", built_fmus, stop=1.0)
    system.components[0].parameters.pop("delta")
    system.signals[("aero", "delta")] = Signal("step", {"time": 0.3, "value": 0.0, "after": math.radians(40)})
    with pytest.raises(RunError) as info:
        Master(system).run()
    message = str(info.value)
    assert "FMU aero" in message and "error" in message and "t = 0.29" in message and "delta" in message
    result = info.value.result
    assert result.failure and 0.28 < result.times[-1] < 0.31 and len(result.rows) == len(result.times)
    # The signal's values up to the failure are in the table: 0 before t = 0.3 s.
    np.testing.assert_array_equal(result.column("aero.delta"), 0.0)


def test_asking_for_a_variable_not_recorded_names_what_was(built_fmus):
    """Result.column of an unrecorded name is a KeyError listing the recorded ones."""
    system, _ = scenario_system("A", built_fmus, stop=0.02)
    result = Master(system).run()
    with pytest.raises(KeyError, match="aero.Gamma was not recorded .*aero.CL"):
        result.column("aero.Gamma")


def test_cli_failure_writes_results_and_exits_non_zero(built_fmus, tmp_path, capsys):
    """The CLI writes what it has, says where and why in one line, and exits 1."""
    from orchestrator.cli import main
    from tests.factories import write
    text = (f"stop = 1.0\nstep = 0.01\n[components.aero]\nfmu = {str(built_fmus['Aerodynamics'])!r}\n"
            "parameters = { u = 10.0, w = 0.0, q = 0.0, theta = 0.0 }\n"
            "[signals.'aero.delta']\nkind = 'step'\ntime = 0.5\nvalue = 0.0\nafter_deg = 40.0\n")
    path = write(tmp_path, "fail.toml", text)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "stopped" in err and "aero" in err
    csv = (tmp_path / "out" / "fail.csv").read_text().splitlines()
    assert csv[0].startswith('"time",') and 45 < len(csv) < 55


@pytest.mark.slow
def test_ctrl_c_writes_the_results_so_far(built_fmus, tmp_path):
    """SIGINT during a long run: the CLI writes the results so far, says so in one line, exits 1."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path
    fmu_dir = Path(built_fmus["Aerodynamics"]).parent
    import psutil  # distributed's dependency
    # E1 in 300,000 steps of 2 ms (some 30 s): interrupted once the child has spent 4 s of CPU time,
    # well past its start-up (about 1.5 s: imports, loading, initialization), however slow the machine.
    proc = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "run", "E1", "--step", "0.002", "--fmu-dir",
                             str(fmu_dir), "--out", str(tmp_path / "out")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=Path(__file__).resolve().parents[1])
    child, deadline = psutil.Process(proc.pid), time.monotonic() + 120
    while child.cpu_times().user < 4.0 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert proc.poll() is None, "the run ended before it was interrupted"
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    assert "interrupted" in err and err.strip().count("\n") == 0
    rows = (tmp_path / "out" / "E1.csv").read_text().splitlines()
    assert 10 < len(rows) < 300001


def test_a_failure_reports_the_failing_fmus_own_message(built_fmus):
    """The first FMU loaded fails (an unknown airfoil) while others were loaded after it: the
    error names that FMU and carries its own logged reason (each instance has its own log)."""
    system, _ = scenario_system("E2", built_fmus, stop=0.1)
    aero = next(c for c in system.components if c.name == "aero")
    assert system.components[0] is aero  # loaded first: its log is not the last one opened
    aero.parameters = dict(aero.parameters, airfoil="NACA99999")
    with pytest.raises(RunError) as info:
        Master(system).run()
    assert "aero" in str(info.value) and "NACA99999" in str(info.value), str(info.value)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi", "adaptive"])
def test_a_discard_names_the_fmu_that_discarded(built_fmus, algorithm):
    """The Aerodynamics FMU discards once its airspeed falls to zero, while the body steps on:
    every algorithm stops naming the aerodynamics, the discard and its reason."""
    system, _ = scenario_system("E1", built_fmus, stop=0.3, algorithm=algorithm)
    system.connections = [c for c in system.connections if c.dst != ("aero", "u")]
    system.signals[("aero", "u")] = Signal("step", {"time": 0.1, "value": 56.0, "after": 0.0})
    system.connections = [c for c in system.connections if c.dst != ("aero", "w")]
    system.signals[("aero", "w")] = Signal("step", {"time": 0.1, "value": 5.9, "after": 0.0})
    with pytest.raises(RunError) as info:
        Master(system).run()
    message = str(info.value)
    assert message.startswith("FMU aero: doStep returned discard"), message
    assert "airspeed is zero" in message
