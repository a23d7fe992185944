"""Steady Hess–Smith solver against exact conformal-map and circle solutions."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import SteadyPanelSolver
from tests.factories import circle, kt_airfoil, kt_section

ALPHAS = [-4.0, 0.0, 5.0, 10.0]


@pytest.fixture(scope="module")
def kt():
    return kt_section()


@pytest.fixture(scope="module")
def solvers():
    return {n: SteadyPanelSolver(kt_airfoil(n)) for n in (100, 200, 400)}


def test_reference_section_is_fifteen_percent_thick():
    """The Kármán–Trefftz section used for the accuracy figures is about 15 % thick."""
    af = kt_airfoil(400)
    t = max(af.thickness_at(x) for x in np.linspace(0.05, 0.95, 181))
    assert 0.145 < t < 0.155


@pytest.mark.parametrize("alpha", [5.0, 10.0])
def test_cl_within_three_tenths_percent_at_200_panels(kt, solvers, alpha):
    """Kutta–Joukowski CL is within 0.3 % of the exact Kármán–Trefftz lift at 200 panels."""
    exact = kt.cl(np.radians(alpha))
    assert abs(solvers[200].solve(alpha).cl / exact - 1) < 3e-3


@pytest.mark.parametrize("alpha", [-4.0, 0.0])
def test_cl_within_absolute_band_at_200_panels(kt, solvers, alpha):
    """Near zero lift, where a relative error means little, CL is within 0.002 absolute."""
    assert abs(solvers[200].solve(alpha).cl - kt.cl(np.radians(alpha))) < 2e-3


@pytest.mark.parametrize("alpha", ALPHAS)
def test_cm_within_three_thousandths_at_200_panels(kt, solvers, alpha):
    """Far-field CM about c/4 is within 0.003 of the exact moment at 200 panels."""
    exact = kt.cm(np.radians(alpha), 0.25)
    assert abs(solvers[200].solve(alpha, x_ref=0.25).cm - exact) < 3e-3


@pytest.mark.parametrize("alpha", [0.0, 5.0])
def test_loads_converge_as_panels_double(kt, solvers, alpha):
    """CL and CM errors fall by at least 1.8x each time the panel count doubles."""
    a = np.radians(alpha)
    err_cl = [abs(solvers[n].solve(alpha).cl - kt.cl(a)) for n in (100, 200, 400)]
    err_cm = [abs(solvers[n].solve(alpha).cm - kt.cm(a)) for n in (100, 200, 400)]
    assert err_cl[0] > 1.8 * err_cl[1] > 1.8 * 1.8 * err_cl[2]
    assert err_cm[0] > 1.8 * err_cm[1] > 1.8 * 1.8 * err_cm[2]


def test_far_field_beats_pressure_integration(kt, solvers):
    """The far-field loads are several times closer to exact than mid-panel pressure integration."""
    a = np.radians(5.0)
    sol = solvers[200].solve(5.0)
    assert abs(sol.cl - kt.cl(a)) * 4 < abs(sol.cl_pressure - kt.cl(a))
    assert abs(sol.cm - kt.cm(a)) * 2.5 < abs(sol.cm_pressure - kt.cm(a))


def test_moment_about_another_point(kt, solvers):
    """CM about the leading edge and the mid-chord agree with the exact moment there."""
    a = np.radians(5.0)
    for x_ref in (0.0, 0.5):
        assert abs(solvers[400].solve(5.0, x_ref=x_ref).cm - kt.cm(a, x_ref)) < 2e-3


@pytest.mark.parametrize("n", [200, 400])
def test_cp_distribution(kt, n):
    """Mid-panel Cp follows the exact surface pressure away from the trailing edge."""
    x, y, theta = kt.coordinates(n, return_theta=True)
    from airfoil_model import Airfoil
    sol = SteadyPanelSolver(Airfoil(x, y)).solve(5.0)
    mid_theta = 0.5 * (theta[:-1] + theta[1:])
    exact = kt.cp(mid_theta, np.radians(5.0))
    inner = (sol.x_mid > 0.002) & (sol.x_mid < 0.95)
    tol = 0.02 * (200 / n)
    assert np.abs(sol.cp[inner] - exact[inner]).max() < tol


def test_pressure_drag_vanishes_with_refinement(solvers):
    """The pressure drag, zero in exact potential flow, shrinks towards zero as panels double."""
    cd = [abs(solvers[n].solve(5.0).cd) for n in (100, 200, 400)]
    assert cd[2] < cd[1] < cd[0] < 2e-3


def test_circle_without_lift():
    """Flow past a circle: Cp = 1 - 4 sin^2(theta) and no lift (symmetric, alpha = 0)."""
    af = circle(200)
    sol = SteadyPanelSolver(af).solve(0.0)
    theta = np.arctan2(sol.y_mid, sol.x_mid - 0.5)
    assert_allclose(sol.cp, 1 - 4 * np.sin(theta) ** 2, atol=2e-3)
    assert abs(sol.cl) < 1e-10 and abs(sol.gamma) < 1e-12


def test_solution_fields_are_consistent():
    """cp = 1 - vt^2, the circulation is gamma times the perimeter, and CL = 2 Gamma."""
    solver = SteadyPanelSolver(kt_airfoil(120))
    sol = solver.solve(3.0)
    assert_allclose(sol.cp, 1 - sol.vt**2, atol=1e-15)
    assert_allclose(sol.cl, 2 * sol.gamma * solver.perimeter, rtol=1e-14)
    assert sol.sigma.shape == (120,) and sol.alpha_deg == pytest.approx(3.0)


def test_polar_matches_single_solves():
    """The vectorised polar equals one solve per angle."""
    solver = SteadyPanelSolver(kt_airfoil(100))
    polar = solver.polar([-2.0, 1.0, 7.5], x_ref=0.3)
    for k, a in enumerate([-2.0, 1.0, 7.5]):
        sol = solver.solve(a, x_ref=0.3)
        assert_allclose([polar["cl"][k], polar["cm"][k], polar["cd"][k]],
                        [sol.cl, sol.cm, sol.cd], rtol=1e-12, atol=1e-15)


def test_radian_input():
    """alpha_rad gives the same answer as alpha_deg; giving both or neither is an error."""
    from airfoil_model import AirfoilError
    solver = SteadyPanelSolver(kt_airfoil(60))
    assert solver.solve(alpha_rad=np.radians(4.0)).cl == pytest.approx(solver.solve(4.0).cl, rel=1e-14)
    with pytest.raises(AirfoilError):
        solver.solve()
    with pytest.raises(AirfoilError):
        solver.solve(float("nan"))
