"""Harmonic pitch and plunge against Theodorsen's function; plunge thrust against Garrick."""
import math

import numpy as np
import pytest

from tests.factories import fit_sine, harmonic_run
from tests.reference.unsteady_theory import cl_pitch, cl_plunge, garrick_plunge_thrust

AMP_TOL, PHASE_TOL = 0.05, 5.0  # 5 % and 5 deg


def last_cycle(t, omega, cycles=4):
    return t > (cycles - 1) * 2 * math.pi / omega + 1e-9


def compare(measured: complex, exact: complex):
    return abs(measured) / abs(exact), math.degrees(np.angle(measured / exact))


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
def test_pitch_about_quarter_chord(k):
    """CL of small harmonic pitch about c/4 (NACA 0004) has Theodorsen's amplitude and phase."""
    t, cl, _, _, cli, omega = harmonic_run(k=k, mode="pitch", amplitude=math.radians(1.0))
    last = last_cycle(t, omega)
    ratio, phase = compare(fit_sine(t[last], cl[last], omega), cl_pitch(k) * math.radians(1.0))
    assert abs(ratio - 1) < AMP_TOL and abs(phase) < PHASE_TOL
    # The vortex-impulse lift, computed independently of the pressure, agrees too.
    ratio_i, phase_i = compare(fit_sine(t[last], cli[last], omega), cl_pitch(k) * math.radians(1.0))
    assert abs(ratio_i - 1) < AMP_TOL and abs(phase_i) < PHASE_TOL


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
def test_pure_plunge(k):
    """CL of small harmonic plunge (h0 = 0.05 b) has Theodorsen's amplitude and phase."""
    t, cl, _, _, _, omega = harmonic_run(k=k, mode="plunge", amplitude=0.05)
    last = last_cycle(t, omega)
    ratio, phase = compare(fit_sine(t[last], cl[last], omega), cl_plunge(k) * 0.05)
    assert abs(ratio - 1) < AMP_TOL and abs(phase) < PHASE_TOL


def test_garrick_plunge_thrust():
    """Mean thrust of plunge at k = 0.5, h0 = 0.2 b is Garrick's within 5 %."""
    t, cl, cd, alpha, _, omega = harmonic_run(k=0.5, mode="plunge", amplitude=0.2)
    last = last_cycle(t, omega)
    thrust = (-cd * np.cos(alpha) + cl * np.sin(alpha))[last].mean()  # along the flight path
    assert thrust == pytest.approx(garrick_plunge_thrust(0.5, 0.2), rel=0.05)
