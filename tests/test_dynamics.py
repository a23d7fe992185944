"""Rigid-body equations of motion and RK4 against analytic solutions."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import AirfoilError
from airfoil_model.dynamics import (
    G0,
    BodyParameters,
    RigidBody2D,
    aero_to_body,
    body_to_earth,
    derivatives,
    earth_to_body,
    load_factor,
)


def body(g=9.81, **state):
    return RigidBody2D(BodyParameters(mass=84.57, inertia=6.38, rho=1.0, chord=1.0, g=g),
                       max_substep=0.01, **state)


def test_ballistic_parabola_whatever_the_rotation():
    """With no aerodynamic load the c.g. follows the exact parabola while the body spins."""
    b = body(u0=30.0, w0=-4.0, q0=2.5, theta0=0.3, x0=5.0, h0=100.0)
    vx0, vz0 = body_to_earth(30.0, -4.0, 0.3)
    for _ in range(200):
        b.step(0.01, 0.0, 0.0, 0.0)
    t = 2.0
    # RK4's truncation error of the body-frame rotation (q dt = 0.025) is ~1e-8.
    assert_allclose(b.state[4], 5.0 + vx0 * t, rtol=1e-7)
    assert_allclose(b.state[5], -100.0 + vz0 * t + 0.5 * 9.81 * t**2, rtol=1e-7)
    assert_allclose(b.state[3], 0.3 + 2.5 * t, rtol=1e-13)
    vx, vz = body_to_earth(b.state[0], b.state[1], b.state[3])
    assert_allclose([vx, vz], [vx0, vz0 + 9.81 * t], rtol=1e-7)


def test_constant_moment_gives_exact_quadratic_pitch():
    """A constant CM at constant airspeed (g = 0) gives theta = theta0 + q0 t + M t^2 / 2I."""
    b = body(g=0.0, u0=40.0, q0=0.1)
    cm = -0.002
    moment = 0.5 * 1.0 * 40.0**2 * 1.0 * 1.0 * cm
    for _ in range(150):
        b.step(0.02, 0.0, 0.0, cm)
    t = 3.0
    assert_allclose(b.airspeed, 40.0, rtol=1e-10)
    assert_allclose(b.state[2], 0.1 + moment / 6.38 * t, rtol=1e-10)
    assert_allclose(b.state[3], 0.1 * t + 0.5 * moment / 6.38 * t**2, rtol=1e-10)


def test_rk4_is_fourth_order():
    """Steady rotation: errors in (u, w) fall 16x per halving of the step."""
    exact = lambda t: (20 * math.cos(1.5 * t) - 5 * math.sin(1.5 * t),
                       5 * math.cos(1.5 * t) + 20 * math.sin(1.5 * t))
    errs = []
    for dt in (0.2, 0.1, 0.05):
        b = RigidBody2D(BodyParameters(1.0, 1.0, 1.0, 1.0, g=0.0), u0=20.0, w0=5.0, q0=1.5,
                        max_substep=dt)
        b.step(4.0, 0.0, 0.0, 0.0)
        errs.append(np.hypot(*(np.array(b.state[:2]) - exact(4.0))))
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 14) & (ratios < 18))


def test_substeps_are_equal_and_time_advances():
    """A call longer than max_substep is split into equal RK4 substeps."""
    a, b = body(u0=30.0), body(u0=30.0)
    a.step(0.05, 0.3, 0.0, -0.1)
    for _ in range(5):
        b.step(0.01, 0.3, 0.0, -0.1)
    assert_allclose(a.state, b.state, rtol=1e-13)
    assert a.time == pytest.approx(0.05)


def test_frame_transforms_round_trip():
    """Body -> earth -> body is the identity; lift at alpha = 0 is -Z, drag is -X."""
    for theta in (-2.0, -0.3, 0.0, 0.7, 3.0):
        assert_allclose(earth_to_body(*body_to_earth(3.0, -1.5, theta), theta), (3.0, -1.5), atol=1e-14)
    assert_allclose(aero_to_body(10.0, 2.0, 0.0), (-2.0, -10.0), atol=1e-15)
    x, z = aero_to_body(10.0, 0.0, 0.2)  # lift tilts forward at positive alpha
    assert x > 0 and z < 0 and math.hypot(x, z) == pytest.approx(10.0)


def test_level_flight_equilibrium_is_zero_derivative():
    """Lift equal to weight at theta = alpha, no drag and no moment: all accelerations vanish."""
    p = BodyParameters(84.57, 6.38e4, 1.0, 1.0)
    alpha, v = 0.1, 50.0
    cl = p.mass * p.g / (0.5 * p.rho * v**2 * p.area)
    d = derivatives(np.array([v * math.cos(alpha), v * math.sin(alpha), 0.0, alpha, 0, 0]), cl, 0.0, 0.0, p)
    assert_allclose(d[:4], 0.0, atol=1e-12)
    assert_allclose(d[4:], [v, 0.0], atol=1e-12)


def test_load_factor_is_the_normal_force_over_the_weight():
    """n_z = -Z / (m g) with Z the body-axis force of lift and drag at alpha = atan2(w, u): 1 when
    lift equals weight at zero incidence, any incidence and sign of w, G0 where g = 0."""
    p = BodyParameters(84.57, 6.38e4, 1.1, 0.8, span=2.5)
    rng = np.random.default_rng(3)
    for g in (9.81, 0.0):
        q = BodyParameters(p.mass, p.inertia, p.rho, p.chord, p.span, g)
        for u, w, cl, cd in rng.uniform([1.0, -30.0, -1.5, 0.0], [80.0, 30.0, 1.5, 0.2], size=(20, 4)):
            lift, drag = (0.5 * q.rho * (u * u + w * w) * q.area * c for c in (cl, cd))
            _, z = aero_to_body(lift, drag, math.atan2(w, u))
            assert load_factor((u, w), cl, cd, q) == pytest.approx(-z / (q.mass * (g or G0)), rel=1e-13)
    v = 50.0
    cl = p.mass * p.g / (0.5 * p.rho * v**2 * p.area)
    assert load_factor((v, 0.0), cl, 0.0, p) == pytest.approx(1.0, rel=1e-14)


def test_outputs_and_state_round_trip():
    """Outputs follow the conventions (h = -z, h_dot) and get/set state resumes exactly."""
    b = body(u0=30.0, w0=2.0, theta0=0.1, h0=50.0)
    o = b.outputs()
    assert o["h"] == -o["z"] == 50.0 and o["alpha"] == pytest.approx(math.atan2(2, 30))
    assert o["h_dot"] == pytest.approx(30 * math.sin(0.1) - 2 * math.cos(0.1))
    saved = b.get_state()
    first = b.step(0.1, 0.4, 0.01, -0.05).copy()
    b.set_state(saved)
    assert np.array_equal(b.step(0.1, 0.4, 0.01, -0.05), first)


@pytest.mark.parametrize("kwargs, match", [
    (dict(mass=0.0, inertia=1.0), "mass"), (dict(mass=1.0, inertia=-1.0), "inertia"),
    (dict(mass=1.0, inertia=1.0, rho=float("nan")), "rho"), (dict(mass=1.0, inertia=1.0, g=-1.0), "g")])
def test_bad_parameters(kwargs, match):
    """Non-physical parameters are refused by name."""
    with pytest.raises(AirfoilError, match=match):
        BodyParameters(**kwargs)


def test_bad_inputs():
    """Non-finite loads and steps are refused by name."""
    b = body(u0=10.0)
    with pytest.raises(AirfoilError, match="CM"):
        b.step(0.01, 0.0, 0.0, float("nan"))
    with pytest.raises(AirfoilError, match="dt"):
        b.step(0.0, 0.0, 0.0, 0.0)
