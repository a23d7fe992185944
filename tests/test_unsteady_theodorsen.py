"""Harmonic pitch and plunge against Theodorsen's lift and moment; plunge thrust against Garrick."""
import math

import numpy as np
import pytest

from tests.factories import fit_sine, harmonic_run
from tests.reference.unsteady_theory import cl_pitch, cl_plunge, cm_pitch, cm_plunge, garrick_plunge_thrust

AMP_TOL, PHASE_TOL = 0.05, 5.0  # 5 % and 5 deg
CM_TOL = 2e-3  # complex CM amplitude per degree of pitch or 0.05 b of plunge: 7-15 % of the pitch moment


def last_cycle(t, omega, cycles=4):
    return t > (cycles - 1) * 2 * math.pi / omega + 1e-9


def compare(measured: complex, exact: complex):
    return abs(measured) / abs(exact), math.degrees(np.angle(measured / exact))


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
def test_pitch_about_quarter_chord(k):
    """CL and CM_c/4 of small harmonic pitch about c/4 (NACA 0004) have Theodorsen's amplitude and phase."""
    t, loads, omega = harmonic_run(k=k, mode="pitch", amplitude=math.radians(1.0))
    last = last_cycle(t, omega)
    for name in ("cl", "cl_pressure"):  # the far-field lift and the pressure lift
        ratio, phase = compare(fit_sine(t[last], loads[name][last], omega), cl_pitch(k) * math.radians(1.0))
        assert abs(ratio - 1) < AMP_TOL and abs(phase) < PHASE_TOL, name
    cm = fit_sine(t[last], loads["cm"][last], omega)
    assert abs(cm - cm_pitch(k) * math.radians(1.0)) < CM_TOL


@pytest.mark.parametrize(("k", "x_ref"), [(0.5, 0.0), (0.5, 0.5), (1.0, 0.0), (1.0, 0.5)])
def test_pitch_about_other_axes(k, x_ref):
    """Pitch about the leading edge and mid-chord: CL and CM about the axis as Theodorsen's (a = -1, 0)."""
    a = (x_ref - 0.5) / 0.5
    t, loads, omega = harmonic_run(k=k, mode="pitch", amplitude=math.radians(1.0), x_ref=x_ref)
    last = last_cycle(t, omega)
    ratio, phase = compare(fit_sine(t[last], loads["cl"][last], omega), cl_pitch(k, a) * math.radians(1.0))
    assert abs(ratio - 1) < AMP_TOL and abs(phase) < PHASE_TOL
    cm = fit_sine(t[last], loads["cm"][last], omega)
    assert abs(cm - cm_pitch(k, a) * math.radians(1.0)) < CM_TOL


@pytest.mark.parametrize("k", [0.1, 0.5, 1.0])
def test_pure_plunge(k):
    """CL and CM_c/4 of small harmonic plunge (h0 = 0.05 b) have Theodorsen's amplitude and phase."""
    t, loads, omega = harmonic_run(k=k, mode="plunge", amplitude=0.05)
    last = last_cycle(t, omega)
    for name in ("cl", "cl_pressure"):
        ratio, phase = compare(fit_sine(t[last], loads[name][last], omega), cl_plunge(k) * 0.05)
        assert abs(ratio - 1) < AMP_TOL and abs(phase) < PHASE_TOL, name
    cm = fit_sine(t[last], loads["cm"][last], omega)
    assert abs(cm - cm_plunge(k) * 0.05) < CM_TOL


def test_garrick_plunge_thrust():
    """Mean thrust of plunge at k = 0.5, h0 = 0.2 b: Garrick's within 3 % (pressure) and 16 % (far field).

    The far-field thrust, a small difference of large impulse rates, carries a bias that neither more panels
    nor more steps remove (+14 % here, +6 % with the Hess-Smith method; 13-15 % from 80 to 320 panels)."""
    t, loads, omega = harmonic_run(k=0.5, mode="plunge", amplitude=0.2)
    last = last_cycle(t, omega)
    alpha = loads["alpha"]
    for cl, cd, tol in ((loads["cl_pressure"], loads["cd_pressure"], 0.03), (loads["cl"], loads["cd"], 0.16)):
        thrust = (-cd * np.cos(alpha) + cl * np.sin(alpha))[last].mean()  # along the flight path
        assert thrust == pytest.approx(garrick_plunge_thrust(0.5, 0.2), rel=tol)
