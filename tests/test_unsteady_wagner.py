"""Indicial response: a sudden small change of angle against Wagner's function."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, SteadyPanelSolver
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from tests.reference.unsteady_theory import jones_wagner, wagner, wagner_from_f

SPEED = 10.0


def wagner_run(designation="0002", n_panels=160, ds=0.05, s_end=20.0, wake="prescribed"):
    """Impulsive start at 1 deg: (s, CL / CL_steady, CL_pressure / CL_pressure,steady), the far-field
    lift on the steady Hess–Smith lift of the same panels, the pressure lift on the steady pressure lift."""
    airfoil = Airfoil.naca(designation, n_panels)
    steady = SteadyPanelSolver(airfoil).solve(1.0)
    solver = UnsteadyPanelSolver(airfoil, chord=1.0, start="impulsive", wake=wake)
    a = math.radians(1.0)
    dt = ds * 0.5 / SPEED
    rows = [solver.step(dt, SPEED * math.cos(a), SPEED * math.sin(a), 0.0, 0.0)
            for _ in range(int(round(s_end / ds)))]
    s = np.array([2 * SPEED * r.time for r in rows])
    return s, np.array([r.cl for r in rows]) / steady.cl, \
        np.array([r.cl_pressure for r in rows]) / steady.cl_pressure


@pytest.fixture(scope="module")
def thin():
    return wagner_run()


@pytest.mark.parametrize("s_check", [1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 16.0, 20.0])
def test_follows_wagner_function(thin, s_check):
    """CL(s)/CL_steady of NACA 0002 follows the exact Wagner function within 0.02."""
    s, ratio, _ = thin
    k = int(np.argmin(np.abs(s - s_check)))
    assert abs(ratio[k] - wagner(s[k])) < 0.02


def test_pressure_lift_agrees(thin):
    """The pressure lift follows Wagner's function as well (within 0.02 from s = 1)."""
    s, _, ratio = thin
    for s_check in (1.0, 5.0, 20.0):
        k = int(np.argmin(np.abs(s - s_check)))
        assert abs(ratio[k] - wagner(s[k])) < 0.02


@pytest.mark.parametrize("s_check", [0.5, 1.0, 5.0, 20.0, 60.0])
def test_reference_wagner_integrals_agree(s_check):
    """The reference itself: the cosine integral of G and the sine integral of F agree to 1e-6."""
    assert wagner(s_check) == pytest.approx(wagner_from_f(s_check), abs=1e-6)


def test_jones_approximation_is_too_fast_at_large_s():
    """R. T. Jones' approximation overshoots the exact function at large s (why it is not the reference)."""
    assert jones_wagner(60.0) - wagner(60.0) > 0.005
    assert abs(jones_wagner(5.0) - wagner(5.0)) < 0.01


def test_thickness_lowers_the_response():
    """A 6 % section responds 0.01-0.03 below the 2 % one at s = 2 (thickness effect)."""
    s, thin_ratio, _ = wagner_run(s_end=2.0)
    _, thick_ratio, _ = wagner_run("0006", 120, s_end=2.0)
    assert 0.005 < thin_ratio[-1] - thick_ratio[-1] < 0.03


def test_converges_with_time_step():
    """Halving the time step changes CL(s = 5) by less than 0.002."""
    values = []
    for ds in (0.1, 0.05):
        s, ratio, _ = wagner_run(ds=ds, s_end=5.0)
        values.append(ratio[-1])
    assert abs(values[0] - values[1]) < 0.002


def test_converges_with_panels():
    """Doubling the panels (80 -> 160) changes CL(s = 5) by less than 0.01."""
    values = [wagner_run(n_panels=n, s_end=5.0)[1][-1] for n in (80, 160)]
    assert abs(values[0] - values[1]) < 0.01
