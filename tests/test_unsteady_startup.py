"""Starts and jumps in the unsteady solver: the impulse falls in its step, nothing rings after it."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from tests.reference.unsteady_theory import wagner

AF = Airfoil.naca("0012", 100)
ALPHA = math.radians(5.0)


@pytest.mark.parametrize("ds", [1.1, 0.5, 0.1, 0.05])
def test_no_ringing_after_an_impulsive_start(ds):
    """After the start's added-mass impulse (first step), CL rises monotonically like Wagner's function."""
    steady = UnsteadyPanelSolver(AF).initialize(math.cos(ALPHA), math.sin(ALPHA)).cl
    s = UnsteadyPanelSolver(AF, start="impulsive", wake="prescribed")
    s.initialize(math.cos(ALPHA), math.sin(ALPHA))
    dt = ds * 0.5
    ratio = np.array([s.step(dt, math.cos(ALPHA), math.sin(ALPHA), 0.0, 0.0).cl for _ in range(12)]) / steady
    assert ratio[0] > ratio[1]  # the impulse of the start is in the step where it happens
    assert np.all(np.diff(ratio[1:]) > 0) and 0.3 < ratio[1] and ratio[-1] < 1.0
    # Below Wagner's flat plate by the thickness effect only (12 %: about 0.07 near s = 1).
    s_end = 12 * ds
    assert wagner(s_end) - 0.12 < ratio[-1] < wagner(s_end) + 0.01


@pytest.mark.parametrize("ds", [0.5, 0.1])
def test_no_ringing_after_a_flap_step(ds):
    """A flap that jumps in one step gives the start and stop impulses of that motion, then smooth loads."""
    s = UnsteadyPanelSolver(AF, wake="prescribed")
    s.initialize(1.0, 0.0)
    dt = ds * 0.5
    rows = [s.step(dt, 1.0, 0.0, 0.0, 0.0, math.radians(5.0) if k >= 2 else 0.0) for k in range(12)]
    for cl in (np.array([r.cl for r in rows]), np.array([r.cl_pressure for r in rows])):
        # The start and stop impulses of the motion are in steps 2 and 3; the next step (first
        # order) moves by at most 6 % of the impulse, and then the lift loss of the trailing-edge-up
        # flap grows steadily.
        assert abs(cl[5] - cl[4]) < 0.06 * abs(cl[2] - cl[1])
        assert np.all(np.diff(cl[5:]) < 0)


def test_smooth_motion_keeps_the_second_order_difference():
    """A smooth pitch oscillation is never treated as a kink: the loads equal the smooth scheme's."""
    from airfoil_model.panel_unsteady import _motion_step
    def motion(t):
        th = 0.05 * math.sin(0.8 * t)
        return np.array([math.cos(th), math.sin(th), 0.04 * math.cos(0.8 * t), th, 0.0, 0.0])

    s = UnsteadyPanelSolver(AF, kernels="numpy")  # the numpy route's kink test (the core's mirrors it)
    s.initialize(*motion(0.0)[:5])
    kinks = []
    for k in range(1, 200):
        m = motion(0.05 * k)
        smooth, *_ = _motion_step(s._s, m, 0.05, s.chord)
        if not smooth:
            kinks.append(k)
        s.step(0.05, *m[:5])
    assert set(kinks) <= {1}  # at most the start from the steady flow held before t = 0


def test_loads_are_the_steady_far_field_loads_from_the_start():
    """After a steady start in translation, CL and CM are the steady far-field loads from t = 0, constant."""
    from airfoil_model import SteadyPanelSolver
    af = Airfoil.naca("4415", 100)
    a = math.radians(6.0)
    s = UnsteadyPanelSolver(af)
    rows = [s.initialize(55.7 * math.cos(a), 55.7 * math.sin(a))]
    rows += [s.step(0.01, 55.7 * math.cos(a), 55.7 * math.sin(a), 0.0, 0.0) for _ in range(5)]
    steady = SteadyPanelSolver(af).solve(6.0, x_ref=0.25)
    np.testing.assert_allclose([r.cl for r in rows], steady.cl, rtol=1e-9)
    np.testing.assert_allclose([r.cm for r in rows], steady.cm, rtol=1e-9)
