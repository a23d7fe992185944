"""Convected vertical gusts in the unsteady solver: Küssner's function, thickness, Galilean invariance."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import Airfoil
from airfoil_model.gust import Gust
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from tests.reference.unsteady_theory import kussner

V, CHORD = 1.0, 1.0
B = CHORD / 2


def jones_kussner(s):
    """R. T. Jones' three-exponential fit of Küssner's function (comparison only)."""
    return 1 - 0.236 * np.exp(-0.058 * s) - 0.513 * np.exp(-0.364 * s) - 0.171 * np.exp(-2.42 * s)


def gust_response(section, n_panels, ds=0.05, s_end=20.0, wg=0.01 * V):
    """CL / CL_steady after a sharp-edged gust front reaches the leading edge, against s [semi-chords]."""
    af = Airfoil.naca(section, n_panels)
    steady = UnsteadyPanelSolver(af, chord=CHORD, wake="prescribed").initialize(V, 0.0, w_gust=wg).cl
    solver = UnsteadyPanelSolver(af, chord=CHORD, wake="prescribed")
    solver.initialize(V, 0.0)
    dt = ds * B / V
    steps = int(round(s_end / ds))
    cl = np.array([solver.step(dt, V, 0.0, 0.0, 0.0, 0.0, wg).cl for _ in range(steps)])
    # The field is linear between the records at t = 0 (still air) and t = dt: the front's centre
    # passes the leading edge half a step in.
    s = (np.arange(1, steps + 1) - 0.5) * ds
    return s, cl / steady


def test_kussner_reference_matches_the_classical_fits():
    """The Sears-function integral starts at 0, tends to 1 and lies within 0.015 of Jones' fit for s in [1, 20]."""
    s = np.linspace(1.0, 20.0, 39)
    psi = np.array([kussner(x) for x in s])
    assert np.max(np.abs(psi - jones_kussner(s))) < 0.015
    assert kussner(1e-4) < 0.01 and kussner(200.0) > 0.99 and np.all(np.diff(psi) > 0)


@pytest.mark.slow
def test_sharp_edged_gust_follows_kussner_on_a_thin_section():
    """NACA 0002 (640 panels, dt = 0.05 semi-chords): CL/CL_steady within 0.03 of Küssner for s in [1, 20]."""
    s, ratio = gust_response("0002", 640)
    keep = s >= 1.0
    psi = np.array([kussner(x) for x in s[keep]])
    assert np.max(np.abs(ratio[keep] - psi)) < 0.03
    assert ratio[0] < 0.15  # the front has just entered: no sudden incidence change


def test_thickness_slows_the_gust_response():
    """Thicker sections respond more slowly while the front crosses the chord (s in [1, 4])."""
    means = []
    for section in ("0002", "0006", "0012"):
        s, ratio = gust_response(section, 240, ds=0.1, s_end=4.0)
        means.append(np.mean(ratio[s >= 1.0] - np.array([kussner(x) for x in s[s >= 1.0]])))
    assert means[0] > means[1] > means[2] and means[2] < -0.03


def test_a_uniform_gust_is_the_same_flow_as_a_vertical_velocity():
    """Galilean invariance: air rising at wg everywhere gives the pressures and wake of the airfoil sinking at wg."""
    af = Airfoil.naca("4412", 80)
    wg, dt = 0.3, 0.02
    a = UnsteadyPanelSolver(af, chord=CHORD)  # free wake: the gust must carry it
    b = UnsteadyPanelSolver(af, chord=CHORD)
    ra, rb = a.initialize(10.0, 0.0, w_gust=wg), b.initialize(10.0, wg)
    for k in range(60):
        q = 0.5 * math.cos(0.3 * k)  # some pitching, so that vorticity is shed
        ra, rb = a.step(dt, 10.0, 0.0, q, 0.0, 0.0, wg), b.step(dt, 10.0, wg, q, 0.0)
    # The same relative flow: cp q_inf equal (the coefficients use the airfoil's own airspeed).
    assert_allclose(ra.cp * 10.0**2, rb.cp * (10.0**2 + wg**2), rtol=1e-7, atol=1e-9)
    for xa, xb in zip(a.wake("chord"), b.wake("chord")):
        assert_allclose(xa, xb, rtol=1e-8, atol=1e-10)
    assert a.wake()[0].size > 10
    # The far-field loads see the gust's air moving through the vorticity: the same force and moment.
    assert_allclose(chord_force(ra), chord_force(rb), rtol=0, atol=1e-3 * np.abs(chord_force(rb)).max())


def chord_force(r):
    """Chord-frame force and moment per unit span and density [m^3/s^2, m^4/s^2] of a step's loads."""
    q = 0.5 * r.speed**2 * CHORD
    ca, sa = math.cos(r.alpha), math.sin(r.alpha)
    return np.array([q * (r.cd * ca - r.cl * sa), q * (r.cl * ca + r.cd * sa), q * CHORD * r.cm])


def test_the_gust_waits_for_the_front():
    """A gust front that has not reached the airfoil leaves it in its steady flow; once in, the lift rises."""
    af = Airfoil.naca("0012", 80)
    s = UnsteadyPanelSolver(af, chord=CHORD)
    cl0 = s.initialize(V, 0.05).cl
    cls = [s.step(0.02, V, 0.05, 0.0, 0.0, 0.0, 0.0).cl for _ in range(5)]
    assert_allclose(cls, cl0, rtol=1e-12)
    rising = [s.step(0.02, V, 0.05, 0.0, 0.0, 0.0, 0.02).cl for _ in range(5)]
    assert np.all(np.diff([cl0] + rising) > 0)


def test_gust_state_rolls_back_bit_identically():
    """Saving the state inside a 1 - cos gust and stepping again from it gives identical loads and field."""
    af = Airfoil.naca("0012", 60)
    s = UnsteadyPanelSolver(af, chord=CHORD)
    s.initialize(20.0, 0.0)
    gust = lambda k: 0.5 * (1 - math.cos(2 * math.pi * k / 40)) if k < 40 else 0.0
    for k in range(20):
        s.step(0.01, 20.0, 0.0, 0.0, 0.0, 0.0, gust(k))
    saved = s.get_state()
    first = [s.step(0.01, 20.0, 0.0, 0.0, 0.0, 0.0, gust(k)).cl for k in range(20, 80)]
    s.set_state(saved)
    again = [s.step(0.01, 20.0, 0.0, 0.0, 0.0, 0.0, gust(k)).cl for k in range(20, 80)]
    assert first == again


def test_the_field_is_linear_between_records_and_forgets_what_no_one_reaches():
    """The recorded field interpolates linearly, its panel means integrate it exactly, and a passed gust is dropped."""
    g = Gust()
    g.record(-1.0, 0.0, 0.0)
    assert not g.active
    g.record(-1.0, 2.0, 0.0)  # first gust: still air up to x = 0
    g.record(-2.0, 2.0, -1.0)
    assert_allclose(g.at([0.5, 0.0, -0.5, -1.5, -3.0]), [0.0, 0.0, 1.0, 2.0, 2.0])
    assert_allclose(g.mean_over([0.0, -1.0], [-1.0, 0.5]), [1.0, 1.0 / 1.5])  # the ramp integrates to 1
    g.record(-3.0, 0.0, -2.0)
    g.record(-4.0, 0.0, -3.0)
    g.forget_beyond(-3.5)  # everything aft of x = -3.5 has gone past every point
    assert not g.active
