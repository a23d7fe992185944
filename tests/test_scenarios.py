"""Every built-in scenario runs, and the paper's findings (and ours) come out."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, SteadyPanelSolver
from orchestrator.cli import SCENARIO_DIR

H0 = 1000.0


@pytest.fixture(scope="module")
def runs(scenario_runs):
    """A built-in scenario's whole run through the Python FMUs (shared with the flavours'
    equality test: every output recorded)."""
    return scenario_runs


def test_the_built_in_set():
    """The scenario set is the paper's section III, F1 and F2 beyond it, and the plug-in models G1-G3."""
    names = sorted(p.stem.split("_")[0] for p in SCENARIO_DIR.glob("*.toml"))
    assert names == ["A", "B1", "B2", "C", "D", "E1", "E2", "F1", "F2", "G1", "G2", "G3"]


def test_A_steady_flow_stays_constant(runs):
    """(A) NACA 4415 at 3 deg from the steady solution: CL and CM constant, equal to the steady solver."""
    r = runs("A")
    steady = SteadyPanelSolver(Airfoil.naca("4415", 100)).solve(3.0)
    assert np.ptp(r.column("aero.CL")) < 1e-12 and np.ptp(r.column("aero.CM")) < 1e-12
    assert r.column("aero.CL")[0] == pytest.approx(steady.cl, rel=1e-12)
    assert r.column("aero.CM")[0] == pytest.approx(steady.cm, rel=1e-12)
    assert r.column("aero.CL_pressure")[0] == pytest.approx(steady.cl_pressure, rel=1e-12)


def test_B1_sudden_change_rises_to_the_new_value(runs):
    """(B1) After the 3 -> 5 deg change CL rises monotonically (from s = 1) towards the 5 deg value."""
    r = runs("B1")
    t, cl = r.time, r.column("aero.CL")
    solver = SteadyPanelSolver(Airfoil.naca("4415", 100))
    lo, hi = solver.solve(3.0).cl, solver.solve(5.0).cl
    after = t > 0.05 + 0.05 + 1e-9  # s > 1 after the change
    assert np.all(np.diff(cl[after]) > -1e-4)
    assert 0.95 < (cl[-1] - lo) / (hi - lo) < 1.0


def test_B2_circular_flapping_between_steady_extremes(runs):
    """(B2) Circular motion: CL stays between the steady values at the extreme angles of attack."""
    r = runs("B2")
    last = r.time > 2 * math.pi
    alpha, cl = r.column("aero.alpha")[last], r.column("aero.CL")[last]
    solver = SteadyPanelSolver(Airfoil.naca("4415", 100))
    lo, hi = (solver.solve(alpha_rad=a).cl for a in (alpha.min(), alpha.max()))
    assert lo - 1e-3 < cl.min() and cl.max() < hi + 1e-3
    assert cl.max() - cl.min() > 0.7 * (hi - lo)  # |C(0.1)| and the circle's phases


def test_C_flap_sweep_is_linear(built_fmus):
    """(C) At every alpha, CL falls linearly with delta (-0.06 to -0.09 per deg) and CM rises."""
    from orchestrator.cli import scenario_path
    from orchestrator.fmu_polar import run_polar_sweep
    from orchestrator.scenario import load
    system, info = load(scenario_path("C"), lambda fmu, base: built_fmus[fmu])
    r = run_polar_sweep(system, info["sweep"])
    alpha, delta, cl, cm = (r.column(n) for n in r.names)
    for a in np.unique(alpha):
        k = alpha == a
        slope, intercept = np.polyfit(delta[k], cl[k], 1)
        assert -0.09 < slope < -0.06
        assert np.abs(cl[k] - (slope * delta[k] + intercept)).max() < 0.01 * np.ptp(cl[k])
        assert np.all(np.diff(cm[k]) > 0)


def test_D_uncontrolled_diverges_in_pitch(runs):
    """(D) Without control pitch and pitch rate fall monotonically over the 3 s."""
    r = runs("D")
    theta, q = r.column("body.theta"), r.column("body.q")
    assert np.all(np.diff(theta[1:]) < 0) and np.all(np.diff(q[1:]) < 0)
    assert theta[-1] < math.radians(-0.5)


@pytest.mark.slow
def test_E1_trimmed_flight_holds_for_60000_steps(runs):
    """(E1) Trimmed flight, 600 s in 60,000 steps: state drift below 1e-6 (relative; rad for angles)."""
    r = runs("E1")
    assert len(r.times) == 60001
    speed = r.column("body.V")
    assert np.ptp(speed) / speed[0] < 1e-6
    assert np.ptp(r.column("body.theta")) < 1e-6 and np.ptp(r.column("body.q")) < 1e-6
    assert np.ptp(r.column("body.h")) / H0 < 1e-6


@pytest.mark.slow
def test_E2_bang_bang_holds_pitch_and_loses_altitude(runs):
    """(E2) The paper's controller keeps pitch near 0 deg while the airfoil falls (paper Figs 17-20)."""
    r = runs("E2")
    assert np.abs(r.column("body.theta")).max() < math.radians(0.05)
    h = r.column("body.h")
    assert h[-1] < H0 - 100 and np.all(np.diff(h[100:]) < 0)
    assert set(np.round(np.degrees(r.column("ctrl.delta")), 3)) <= {0.0, 8.770, 13.770}


@pytest.mark.slow
def test_F1_pid_holds_pitch_but_sinks(runs):
    """(F1) The PID holds 0 deg pitch within 0.1 deg after 30 s, and still sinks like E2."""
    r = runs("F1")
    late = r.time > 30
    assert np.abs(r.column("body.theta")[late]).max() < math.radians(0.1)
    assert r.column("body.h")[-1] < H0 - 200


@pytest.mark.slow
def test_F2_altitude_hold_holds_altitude(runs):
    """(F2) The altitude hold dips at most 65 m in the pull-up, then stays within 1.5 m of 1000 m."""
    r = runs("F2")
    h = r.column("body.h")
    assert h.min() > H0 - 65
    late = r.time > 80
    assert np.abs(h[late] - H0).max() < 1.5


def test_trim_values_in_the_scenario_files_follow_from_the_library():
    """The start states written in the scenario files are the library's trims (the extrapolated steady loads the
    Aerodynamics FMU reports with its default method), not numbers pasted from elsewhere: the level start of D, E2,
    F1, F2 (lift = weight at alpha = delta = 0) and E1's trimmed alpha, delta at that speed."""
    from airfoil_model import Airfoil
    from airfoil_model.trim import flap_for_zero_moment, trim_alpha_delta, trim_cg_speed
    from orchestrator.cli import scenario_path
    from orchestrator.scenario import load
    from tests.factories import paper_body_parameters
    airfoil, params = Airfoil.naca("4415", 100), paper_body_parameters()
    level = trim_cg_speed(airfoil, params)
    trimmed = trim_alpha_delta(airfoil, params, speed=level.speed, x_ref=0.25)
    for name in ("D", "E2", "F1", "F2", "E1"):
        system, _ = load(scenario_path(name), lambda fmu, base: fmu)
        body = next(c for c in system.components if c.name == "body").parameters
        aero = next(c for c in system.components if c.name == "aero").parameters
        ref = trimmed if name == "E1" else level
        expected = {"u0": ref.u, "w0": ref.w, "theta0": ref.theta}
        for key, value in expected.items():
            assert body[key] == pytest.approx(value, rel=1e-12, abs=1e-15), (name, key)
        if name == "E1":
            assert aero["delta"] == pytest.approx(trimmed.delta, rel=1e-12)
    # The controllers' trims and E2's zero-moment band follow from the same loads.
    band = flap_for_zero_moment(airfoil, 0.0, 0.25)
    for name in ("E2", "F1", "F2", "G3"):
        system, _ = load(scenario_path(name), lambda fmu, base: fmu)
        ctrl = next(c for c in system.components if c.name == "ctrl").parameters
        if name == "E2":
            assert ctrl["delta_band"] == pytest.approx(band, rel=1e-12)
            assert ctrl["delta_pos"] == pytest.approx(band + math.radians(5.0), rel=1e-12)
        else:
            assert ctrl["delta_trim"] == pytest.approx(trimmed.delta, rel=1e-12)
        if name in ("F2", "G3"):
            assert ctrl["theta_trim"] == pytest.approx(trimmed.theta, rel=1e-12)
