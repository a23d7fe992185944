"""TypicalSection FMU alone: coupled free vibration, damping, static deflection, rollback, bad parameters."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from numpy.testing import assert_allclose
from scipy.linalg import eigh

# A section with the c.g. aft of the elastic axis (S > 0): plunge and pitch are coupled.
SECTION = dict(V=40.0, m=12.0, S=0.9, I=0.8, k_h=6.0e3, k_alpha=1.5e3)


def _modal_response(p, x0, t):
    """Exact undamped response of M x'' + K x = 0 from rest at x0 (modal superposition)."""
    mass = np.array([[p["m"], p["S"]], [p["S"], p["I"]]])
    stiff = np.diag([p["k_h"], p["k_alpha"]])
    w2, modes = eigh(stiff, mass)  # mass-normalised modes
    q0 = modes.T @ mass @ np.asarray(x0)
    return (modes * q0) @ np.cos(np.outer(np.sqrt(w2), t))


def test_free_vibration_is_the_two_mode_solution(flavour_fmus):
    """Released from 1 deg of pitch without air loads, h and alpha follow the exact two-mode solution."""
    alpha0 = math.radians(1.0)
    r = simulate_fmu(str(flavour_fmus["TypicalSection"]), stop_time=1.0, output_interval=0.002,
                     start_values=dict(SECTION, alpha0=alpha0, max_substep=5e-4), output=["plunge", "pitch"])
    exact = _modal_response(SECTION, [0.0, alpha0], r["time"])
    assert_allclose(r["plunge"], exact[0], atol=1e-7 * alpha0)  # RK4 at w h <= 0.03
    assert_allclose(r["pitch"], exact[1], atol=1e-7 * alpha0)  # RK4 at w h <= 0.03
    assert np.ptp(r["plunge"]) > 0.05 * SECTION["S"] / SECTION["m"] * alpha0  # the coupling acts


def test_damped_plunge_decays_at_the_analytic_rate(flavour_fmus):
    """With S = 0, plunge alone is a damped oscillator: h(t) = h0 e^(-z w t)(cos wd t + z w/wd sin wd t)."""
    p = dict(SECTION, S=0.0, c_h=30.0)
    r = simulate_fmu(str(flavour_fmus["TypicalSection"]), stop_time=1.0, output_interval=0.002,
                     start_values=dict(p, h0=0.01, max_substep=5e-4), output=["plunge", "pitch"])
    w = math.sqrt(p["k_h"] / p["m"])
    z = p["c_h"] / (2 * math.sqrt(p["k_h"] * p["m"]))
    wd = w * math.sqrt(1 - z * z)
    t = r["time"]
    exact = 0.01 * np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    assert_allclose(r["plunge"], exact, atol=1e-10)
    assert np.all(r["pitch"] == 0.0)


def test_held_loads_give_the_static_deflection(section):
    """Constant lift and moment, with damping, settle at h = -L V/|v| / k_h and alpha = M / k_alpha."""
    section.initialize(**SECTION, c_h=400.0, c_alpha=60.0)
    section.set(L=120.0, M=15.0)
    for k in range(3000):
        section.fmu.doStep(k * 0.002, 0.002)
    h, alpha, u, w, theta = section.get("plunge", "pitch", "u", "w", "theta")
    assert h == pytest.approx(-120.0 / SECTION["k_h"], rel=1e-6)  # lift up: plunge negative (up)
    assert alpha == pytest.approx(15.0 / SECTION["k_alpha"], rel=1e-6) and theta == alpha
    # At rest the relative wind is the flight speed, seen in body axes pitched by alpha.
    assert (u, w) == pytest.approx((40.0 * math.cos(alpha), 40.0 * math.sin(alpha)), rel=1e-9)


def test_kinematic_outputs_are_the_flight_velocity_in_body_axes(section):
    """u, w are (V, h') rotated into body axes: a plunge down raises the incidence like an upward wind."""
    section.initialize(**SECTION, h_dot0=2.0, alpha0=0.05, alpha_dot0=0.3)
    u, w, q = section.get("u", "w", "q")
    c, s = math.cos(0.05), math.sin(0.05)
    assert (u, w, q) == pytest.approx((40.0 * c - 2.0 * s, 40.0 * s + 2.0 * c, 0.3), rel=1e-12)


def test_rollback_and_replay_is_bit_identical(section):
    """Saving, stepping, restoring (also through serialized bytes) and stepping again gives identical outputs."""
    section.initialize(**SECTION, alpha0=0.02)
    section.set(L=50.0, M=-3.0)
    section.fmu.doStep(0.0, 0.01)
    state = section.fmu.getFMUstate()
    data = section.fmu.serializeFMUstate(state)
    section.fmu.doStep(0.01, 0.01)
    first = section.get("plunge", "pitch", "plunge_rate", "pitch_rate", "u", "w")
    section.fmu.setFMUstate(state)
    section.fmu.doStep(0.01, 0.01)
    assert section.get("plunge", "pitch", "plunge_rate", "pitch_rate", "u", "w") == first
    section.fmu.setFMUstate(section.fmu.deSerializeFMUstate(data))
    section.fmu.doStep(0.01, 0.01)
    assert section.get("plunge", "pitch", "plunge_rate", "pitch_rate", "u", "w") == first


@pytest.mark.parametrize("bad, needle", [
    (dict(m=0.0), "m"), (dict(I=-1.0), "I"), (dict(k_h=0.0), "k_h"), (dict(k_alpha=-5.0), "k_alpha"),
    (dict(S=4.0), "S^2"), (dict(c_alpha=-1.0), "c_alpha"), (dict(V=0.0), "V")])
def test_bad_parameters_are_refused_by_name(flavour_fmus, bad, needle):
    """Non-positive mass, inertia, stiffness or speed, negative damping and S^2 >= m I are fmi2Error naming them."""
    from fmpy.fmi1 import FMICallException

    from tests.fmu_helpers import OpenFMU
    f = OpenFMU(flavour_fmus["TypicalSection"])
    try:
        with pytest.raises(FMICallException):
            f.initialize(**dict(SECTION, **bad))
        assert any(needle in m for m in f.errors()), f.errors()
    finally:
        f.close()
