"""FMI 2.0 Initialization Mode: outputs computed from the values set so far; rest before the flow."""
import math

import pytest
from fmpy import read_model_description

from airfoil_model import Airfoil, UnsteadyPanelSolver
from tests.fmu_helpers import OpenFMU

AERO = dict(airfoil="NACA0012", n_panels=60, chord=1.0, rho=1.0, x_cg=0.25)
LOADS = ("CL", "CD", "CM", "CL_pressure", "CD_pressure", "CM_pressure", "alpha", "V", "L", "D", "M", "Gamma")


def enter(f, **values):
    f.fmu.setupExperiment(startTime=0.0)
    f.fmu.enterInitializationMode()
    f.set(**values)
    return f


def test_controller_output_follows_its_inputs_in_initialization_mode(controller):
    """A PID's delta read in Initialization Mode is kp * error of the inputs set so far (3 deg for
    theta = -1 deg), follows a new input, and equals what the FMU reports after exiting."""
    enter(controller, mode="pid", theta=-math.radians(1.0))
    assert controller.get("delta") == pytest.approx(3 * math.radians(1.0), rel=1e-12)
    controller.set(theta=-math.radians(2.0))
    before = controller.get("delta")
    assert before == pytest.approx(6 * math.radians(1.0), rel=1e-12)
    controller.fmu.exitInitializationMode()
    assert controller.get("delta") == before


def test_aerodynamics_outputs_in_initialization_mode_are_the_steady_start(aero):
    """Every load read in Initialization Mode equals the steady solution of the library at the
    kinematics set so far, changes when delta is set again, and equals the values after exit."""
    enter(aero, **AERO, u=20.0, w=1.0, q=0.1)
    first = aero.get(*LOADS)
    aero.set(delta=math.radians(3.0))
    second = aero.get(*LOADS)
    assert second[0] < first[0] - 0.05  # trailing edge up: less lift
    solver = UnsteadyPanelSolver(Airfoil.naca("0012", 60), chord=1.0, rho=1.0, x_ref=0.25)
    ref = solver.initialize(20.0, 1.0, 0.1, 0.0, math.radians(3.0))
    got = dict(zip(LOADS, second))
    assert (got["CL"], got["CM"], got["CL_pressure"], got["CM_pressure"], got["Gamma"]) == \
        (ref.cl, ref.cm, ref.cl_pressure, ref.cm_pressure, ref.gamma_bound)
    assert got["alpha"] == pytest.approx(math.atan2(1.0, 20.0), rel=1e-15)
    aero.fmu.exitInitializationMode()
    assert aero.get(*LOADS) == second


def test_body_outputs_in_initialization_mode_are_the_initial_state(body):
    """The body's outputs read in Initialization Mode are its initial state from the parameters."""
    enter(body, u0=50.0, w0=2.0, theta0=0.1, h0=500.0)
    u, w, theta, h, alpha = body.get("u", "w", "theta", "h", "alpha")
    assert (u, w, theta, h) == (50.0, 2.0, 0.1, 500.0)
    assert alpha == pytest.approx(math.atan2(2.0, 50.0), rel=1e-15)
    body.fmu.exitInitializationMode()
    assert body.get("u", "w", "theta", "h", "alpha") == [u, w, theta, h, alpha]


def test_initial_unknowns_list_their_real_dependencies(flavour_fmus):
    """ModelStructure/InitialUnknowns: alpha depends on u and w only, the loads on u, w, q, delta
    and the parameters; the body's state on its initial-state parameters only."""
    def deps(model):
        md = read_model_description(str(flavour_fmus[model]))
        return {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    aero, body, ctrl = deps("Aerodynamics"), deps("BodyDynamics"), deps("Controller")
    assert aero["alpha"] == aero["V"] == {"u", "w"}
    assert {"u", "w", "q", "delta", "airfoil", "n_panels", "x_cg"} <= aero["CL"]
    assert "theta" not in aero["CL"]
    assert body["u"] == {"u0"} and body["h_dot"] == {"u0", "w0", "theta0"}
    assert {"theta", "q", "h", "h_dot", "mode", "kp"} <= ctrl["delta"]


def test_bad_parameters_are_reported_when_outputs_are_read(aero):
    """An output read in Initialization Mode with an impossible parameter is fmi2Error naming it;
    a corrected parameter then gives the outputs."""
    from fmpy.fmi1 import FMICallException
    enter(aero, **dict(AERO, rho=-1.0), u=10.0)
    with pytest.raises(FMICallException):
        aero.get("CL")
    assert any("rho" in m for m in aero.errors())
    aero.set(rho=1.0)
    assert aero.get("CL") == pytest.approx(0.0, abs=1e-9)  # symmetric section at zero incidence


# -------------------------------------------------- rest before the flow starts
@pytest.mark.parametrize("start", ["steady", "impulsive"])
def test_zero_airspeed_before_the_start_is_rest(flavour_fmus, start):
    """Fed zeros first (as masters that exchange late do), the Aerodynamics FMU reports zero loads
    at initialization and in steps, then starts its flow where the airspeed first becomes
    positive: the loads equal those of an FMU started there."""
    kin = dict(u=15.0, w=1.2, q=0.0, theta=0.0)
    f = OpenFMU(flavour_fmus["Aerodynamics"]).initialize(**AERO, start_mode=start, u=0.0, w=0.0)
    ref = OpenFMU(flavour_fmus["Aerodynamics"]).initialize(**AERO, start_mode=start, **kin)
    try:
        assert f.get(*LOADS) == [0.0] * len(LOADS)
        for n in range(3):
            f.fmu.doStep(n * 0.01, 0.01)
            assert f.get("CL", "V", "n_wake") == [0.0, 0.0, 0]
        f.set(**kin)
        f.fmu.doStep(0.03, 0.01)
        if start == "steady":  # the steady flow at the new kinematics
            assert f.get(*LOADS) == ref.get(*LOADS)
        else:  # an impulsive start over the step
            ref.fmu.doStep(0.0, 0.01)
            assert f.get(*LOADS) == ref.get(*LOADS)
        for n in range(3):
            f.fmu.doStep(0.04 + n * 0.01, 0.01)
            ref.fmu.doStep(0.01 * (n + (0 if start == "steady" else 1)), 0.01)
            assert f.get(*LOADS) == ref.get(*LOADS)
    finally:
        f.close()
        ref.close()


def test_reversed_flow_is_refused(aero):
    """u < 0 (relative wind from behind) is fmi2Error naming the velocity, at initialization."""
    from fmpy.fmi1 import FMICallException
    enter(aero, **AERO, u=-5.0)
    with pytest.raises(FMICallException):
        aero.fmu.exitInitializationMode()
    assert any("reversed flow" in m and "u = -5.0" in m for m in aero.errors())
