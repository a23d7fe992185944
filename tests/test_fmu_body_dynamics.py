"""BodyDynamics FMU alone: the ballistic solution, trim equilibrium, state rollback."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu


def test_zero_loads_follow_the_ballistic_parabola(body):
    """With CL = CD = CM = 0 the c.g. follows the exact parabola while the body spins."""
    body.initialize(u0=30.0, w0=-4.0, q0=1.5, theta0=0.3, x0=5.0, h0=100.0, g=9.81)
    for k in range(200):
        body.fmu.doStep(k * 0.01, 0.01)
    t = 2.0
    vx0 = 30.0 * math.cos(0.3) + (-4.0) * math.sin(0.3)
    vz0 = -30.0 * math.sin(0.3) + (-4.0) * math.cos(0.3)
    x, z, h, theta = body.get("x", "z", "h", "theta")
    assert x == pytest.approx(5.0 + vx0 * t, rel=1e-7)
    assert z == pytest.approx(-100.0 + vz0 * t + 0.5 * 9.81 * t**2, rel=1e-7)
    assert h == -z and theta == pytest.approx(0.3 + 1.5 * t, rel=1e-12)


def test_initial_outputs_are_the_initial_state(body):
    """After initialization the outputs are the parameters' initial state."""
    body.initialize(u0=50.0, w0=5.0, theta0=0.1, h0=300.0)
    u, w, theta, h, alpha, speed = body.get("u", "w", "theta", "h", "alpha", "V")
    assert (u, w, theta, h) == (50.0, 5.0, 0.1, 300.0)
    assert alpha == pytest.approx(math.atan2(5, 50)) and speed == pytest.approx(math.hypot(50, 5))


def test_rollback_and_replay_is_bit_identical(body):
    """Saving, stepping, restoring and stepping again gives identical outputs."""
    body.initialize(u0=55.7)
    body.set(CL=0.5, CM=-0.01)
    body.fmu.doStep(0.0, 0.05)
    state = body.fmu.getFMUstate()
    body.fmu.doStep(0.05, 0.05)
    first = body.get("u", "w", "q", "theta", "x", "z")
    body.fmu.setFMUstate(state)
    body.fmu.doStep(0.05, 0.05)
    assert body.get("u", "w", "q", "theta", "x", "z") == first


def test_simulate_fmu_constant_moment(flavour_fmus):
    """fmpy.simulate_fmu: a constant CM at g = 0 and constant speed gives the quadratic pitch."""
    result = simulate_fmu(str(flavour_fmus["BodyDynamics"]), stop_time=2.0, output_interval=0.01,
                          start_values={"g": 0.0, "u0": 40.0, "I": 6.38, "CM": -0.002, "rho": 1.0},
                          output=["theta", "V"])
    moment = 0.5 * 1.0 * 40.0**2 * 1.0 * 1.0 * -0.002
    np.testing.assert_allclose(result["theta"], 0.5 * moment / 6.38 * result["time"] ** 2, rtol=1e-8,
                               atol=1e-12)
