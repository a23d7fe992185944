"""The paper's unsteady cases (section III.B-C) on NACA 4415 with the unsteady solver."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, SteadyPanelSolver
from airfoil_model.panel_unsteady import UnsteadyPanelSolver

V, C = 20.0, 1.0


@pytest.fixture(scope="module")
def naca4415():
    return Airfoil.naca("4415", 100)


def sudden_change(airfoil, merge=None, steps=1000, ds=0.2):
    """Steady at 3 deg, then the wind turns to 5 deg at t = 0: (s, CL)."""
    kw = {} if merge is None else {"merge": merge}
    s = UnsteadyPanelSolver(airfoil, chord=C, **kw)
    a0, a1 = math.radians(3.0), math.radians(5.0)
    s.initialize(V * math.cos(a0), V * math.sin(a0))
    dt = ds * C / (2 * V)
    rows = [s.step(dt, V * math.cos(a1), V * math.sin(a1), 0.0, 0.0) for _ in range(steps)]
    return np.array([2 * V * r.time / C for r in rows]), np.array([r.cl for r in rows])


def test_sudden_angle_change_settles_on_new_steady_value(naca4415):
    """After a sudden 3 -> 5 deg change CL rises monotonically to the steady 5 deg value (paper Fig. 8).

    The first instants carry the impulsive added-mass load of the sudden change
    (Wagner's delta function); from s = 1 on the lift is circulatory.
    """
    s, cl = sudden_change(naca4415)
    steady = SteadyPanelSolver(naca4415).solve(5.0).cl  # the steady lift of these panels (the solver's default method)
    start = SteadyPanelSolver(naca4415).solve(3.0).cl
    k1 = int(np.argmin(np.abs(s - 1.0)))
    assert start < cl[k1] < steady
    assert np.all(np.diff(cl[k1:]) > -1e-4)  # far-wake mergers nudge it by ~5e-5
    assert (cl[-1] - start) / (steady - start) == pytest.approx(1.0, abs=0.02)


def test_circular_flapping_is_bounded_by_steady_extremes(naca4415):
    """Circular motion while flying: CL is sinusoidal between the steady CL at the extreme angles."""
    radius, k = 0.1 * C, 0.1
    omega = 2 * V * k / C
    s = UnsteadyPanelSolver(naca4415, chord=C)
    s.initialize(V, 0.0)
    dt = 2 * math.pi / omega / 100
    t, cl, alpha = [], [], []
    for i in range(1, 401):
        ti = i * dt
        # Earth-frame velocity of the centre: forward V plus the circle's (forward, down).
        vx, vz = V - radius * omega * math.sin(omega * ti), -radius * omega * math.cos(omega * ti)
        r = s.step(dt, vx, vz, 0.0, 0.0)
        t.append(ti), cl.append(r.cl), alpha.append(r.alpha)
    t, cl, alpha = map(np.array, (t, cl, alpha))
    last = t > 2 * 2 * math.pi / omega
    steady = SteadyPanelSolver(naca4415)
    lo = steady.solve(alpha_rad=alpha[last].min()).cl
    hi = steady.solve(alpha_rad=alpha[last].max()).cl
    assert lo - 1e-3 < cl[last].min() and cl[last].max() < hi + 1e-3
    a = np.column_stack([np.sin(omega * t[last]), np.cos(omega * t[last]), np.ones(last.sum())])
    coef, *_ = np.linalg.lstsq(a, cl[last], rcond=None)
    resid = cl[last] - a @ coef
    assert np.abs(resid).max() < 0.03 * math.hypot(coef[0], coef[1])


def test_flap_sweep_is_linear_in_delta(naca4415):
    """Over delta in [-10, 10] deg, dCL/ddelta is constant at every alpha (paper Fig. 11)."""
    deltas = np.arange(-10.0, 10.5, 2.5)
    s = UnsteadyPanelSolver(naca4415, chord=C)
    for alpha in (-4.0, 0.0, 4.0, 8.0):
        a = math.radians(alpha)
        cl = np.array([s.initialize(V * math.cos(a), V * math.sin(a), 0.0, 0.0, math.radians(d)).cl
                       for d in deltas])
        slope = np.diff(cl) / 2.5
        assert np.all((slope > -0.09) & (slope < -0.06))
        fit = np.polyval(np.polyfit(deltas, cl, 1), deltas)
        assert np.abs(cl - fit).max() < 0.01 * np.ptp(cl)


def test_moving_flap_reaches_the_steady_deflected_value(naca4415):
    """A flap ramped from 0 to 5 deg settles on the steady CL of the 5 deg shape."""
    s = UnsteadyPanelSolver(naca4415, chord=C)
    s.initialize(V, 0.0)
    dt = 0.1 * C / (2 * V)
    for i in range(1, 1201):
        d = math.radians(5.0) * min(1.0, i / 100)
        r = s.step(dt, V, 0.0, 0.0, 0.0, d)
    steady = SteadyPanelSolver(naca4415.with_flap(0.75, 5.0)).solve(0.0).cl
    start = SteadyPanelSolver(naca4415).solve(0.0).cl
    # s = 120 after the ramp: Wagner's function is within 2 % of 1 there.
    assert (r.cl - start) / (steady - start) == pytest.approx(1.0, abs=0.02)
    assert s.cached_bodies == s.cache_size  # 101 shapes seen, the cache stays bounded


def test_flap_rate_enters_the_boundary_condition(naca4415):
    """While the flap moves, the loads differ from a flap jumping between the same shapes slowly."""
    fast = UnsteadyPanelSolver(naca4415, chord=C)
    fast.initialize(V, 0.0)
    dt = 0.002
    r_fast = [fast.step(dt, V, 0.0, 0.0, 0.0, math.radians(0.5) * i) for i in range(1, 6)][-1]
    # The same shapes reached ten times more slowly: smaller flap-rate (added-mass) loads.
    slow = UnsteadyPanelSolver(naca4415, chord=C)
    slow.initialize(V, 0.0)
    r_slow = [slow.step(dt * 10, V, 0.0, 0.0, 0.0, math.radians(0.5) * i) for i in range(1, 6)][-1]
    assert abs(r_fast.cm - r_slow.cm) > 1e-3
