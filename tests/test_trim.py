"""Trim: the equilibria found make every acceleration of the body equations vanish."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import AirfoilError
from airfoil_model.dynamics import RigidBody2D
from airfoil_model.quasi_steady import QuasiSteadyAero, simulate_quasi_steady
from airfoil_model.trim import flap_for_zero_moment, trim_alpha_delta, trim_cg_speed
from tests.factories import paper_flight


@pytest.fixture(scope="module")
def flight():
    return paper_flight(100)


def test_cg_and_speed_trim_closed_form(flight):
    """The paper's way: x_cg = 0.25 - CM_c/4 / CN and V from L = W leave no residual acceleration."""
    airfoil, params, _, _ = flight
    t = trim_cg_speed(airfoil, params, alpha=math.radians(2.0))
    assert 0.3 < t.x_ref < 0.6  # behind the quarter chord: a cambered section's moment is nose down
    assert_allclose(0.5 * params.rho * t.speed**2 * params.area * t.cl, params.mass * params.g, rtol=1e-12)
    assert_allclose(t.residual, 0.0, atol=1e-9)
    assert abs(t.cm) < 1e-12


def test_alpha_and_flap_trim(flight):
    """Given speed and c.g., Newton finds alpha and delta with lift = weight and zero moment."""
    airfoil, params, _, speed = flight
    t = trim_alpha_delta(airfoil, params, speed, x_ref=0.25)
    assert_allclose(t.residual, 0.0, atol=1e-9)
    assert 0 < t.alpha < math.radians(10) and 0 < t.delta < math.radians(15)


def test_trimmed_flight_stays_trimmed(flight):
    """Flying the trimmed state with the quasi-steady loads, the state does not move in 20 s."""
    airfoil, params, _, speed = flight
    t = trim_alpha_delta(airfoil, params, speed, x_ref=0.25)
    aero = QuasiSteadyAero(airfoil, 0.75, 0.25)
    body = RigidBody2D(params, u0=t.u, w0=t.w, theta0=t.theta, h0=1000.0)
    r = simulate_quasi_steady(aero, body, 20.0, 0.01, delta=t.delta)
    assert np.ptp(r["theta"]) < 1e-8 and np.ptp(r["V"]) < 1e-7 and np.ptp(r["h"]) < 1e-6


def test_zero_moment_flap(flight):
    """The in-band deflection of the bang-bang controller cancels the moment about the c.g."""
    airfoil, _, aero, _ = flight
    d = flap_for_zero_moment(airfoil, 0.0, x_ref=0.25)
    exact = QuasiSteadyAero(airfoil, 0.75, 0.25)
    assert abs(exact.coefficients(0.0, d)[2]) < 1e-10
    assert math.radians(5) < d < math.radians(15)


def test_impossible_trim_is_reported(flight):
    """A speed far too low for level flight is reported, not returned."""
    airfoil, params, _, _ = flight
    with pytest.raises(AirfoilError, match="no level-flight trim"):
        trim_alpha_delta(airfoil, params, 10.0)
