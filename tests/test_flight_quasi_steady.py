"""The paper's flight cases with the quasi-steady loop (before the FMUs): D, E2, and beyond, F1, F2."""
import math

import numpy as np
import pytest

from airfoil_model.control import AltitudeHoldController, BangBangController, PIDController
from airfoil_model.dynamics import RigidBody2D
from airfoil_model.quasi_steady import simulate_quasi_steady
from airfoil_model.trim import flap_for_zero_moment, trim_alpha_delta
from tests.factories import paper_flight

H0 = 1000.0


@pytest.fixture(scope="module")
def flight():
    return paper_flight(100)


def start(flight):
    """Level start of the paper's cases: alpha = theta = 0 at the speed where L = W."""
    _, params, _, speed = flight
    return RigidBody2D(params, u0=speed, h0=H0)


def test_uncontrolled_flight_diverges_in_pitch(flight):
    """(D) Without control the nose-down moment about c/4 makes pitch and pitch rate grow negative."""
    _, _, aero, _ = flight
    r = simulate_quasi_steady(aero, start(flight), 3.0, 0.01)
    assert np.all(np.diff(r["theta"]) < 0) and np.all(np.diff(r["q"]) < 0)
    assert r["theta"][-1] < math.radians(-0.5)
    assert r["CM"][0] < -0.1


def test_bang_bang_holds_pitch_but_loses_altitude(flight):
    """(E2) The paper's bang-bang controller keeps pitch near 0 deg while the airfoil sinks."""
    airfoil, _, aero, _ = flight
    band = flap_for_zero_moment(airfoil, 0.0, 0.25)
    c = BangBangController(0.0, 0.0, delta_pos=band + math.radians(5), delta_neg=0.0,
                           delta_band=band, sample_time=0.01)
    r = simulate_quasi_steady(aero, start(flight), 30.0, 0.01, controller=c)
    assert np.abs(r["theta"]).max() < math.radians(0.05)
    assert r["h"][-1] < H0 - 100 and np.all(np.diff(r["h"][100:]) < 0)


def test_pid_pitch_hold(flight):
    """(F1) The PID holds 0 deg pitch within 0.1 deg after 30 s, and like E2 it still sinks."""
    airfoil, params, aero, speed = flight
    t = trim_alpha_delta(airfoil, params, speed, 0.25)
    c = PIDController(theta_ref=0.0, kp=3.0, kd=20.0, ki=0.2, delta_trim=t.delta,
                      rate_limit=math.radians(60), sample_time=0.01)
    r = simulate_quasi_steady(aero, start(flight), 60.0, 0.01, controller=c)
    late = r["t"] > 30
    assert np.abs(r["theta"][late]).max() < math.radians(0.1)
    assert r["h"][-1] < H0 - 200


def test_altitude_hold_keeps_altitude(flight):
    """(F2) From E2's start the altitude hold dips at most 60 m, then holds within 1 m of 1000 m."""
    airfoil, params, aero, speed = flight
    t = trim_alpha_delta(airfoil, params, speed, 0.25)
    inner = PIDController(kp=3.0, kd=20.0, delta_trim=t.delta, rate_limit=math.radians(60),
                          sample_time=0.01)
    c = AltitudeHoldController(h_ref=H0, theta_trim=t.theta, inner=inner)
    r = simulate_quasi_steady(aero, start(flight), 150.0, 0.01, controller=c)
    assert r["h"].min() > H0 - 60
    late = r["t"] > 80
    assert np.abs(r["h"][late] - H0).max() < 1.0
    assert abs(r["V"][-1] - speed) < 0.5
