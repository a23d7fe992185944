"""Steady Hess–Smith solver against exact conformal-map and circle solutions."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import SteadyPanelSolver
from tests.factories import circle, kt_airfoil, kt_section
from tests.reference.karman_trefftz import KarmanTrefftz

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


# The family of exact sections: trailing-edge angle x circle offset (thickness) x camber.
FAMILY_TE_DEG = (0.0, 5.0, 10.0, 15.0)
FAMILY_MU = [complex(re, im) for re in (-0.045, -0.09, -0.14) for im in (0.0, 0.07, 0.14)]
FAMILY_ALPHAS = np.array([-5.0, -2.0, 0.0, 4.0, 8.0, 12.0])


@pytest.mark.parametrize("te_angle", FAMILY_TE_DEG)
def test_family_within_goal_at_200_panels(te_angle):
    """Exact sections 6-21 % thick, camber 0-6.7 %, alpha -5..12 deg, 200 panels: CL within 0.15 %, CM within 0.002."""
    thickness, camber = [], []
    for mu in FAMILY_MU:
        kt = KarmanTrefftz(mu, te_angle)
        af = kt_airfoil(200, kt)
        thickness.append(max(af.thickness_at(x) for x in np.linspace(0.05, 0.95, 91)))
        camber.append(max(af.camber_at(x) for x in np.linspace(0.05, 0.95, 91)))
        polar = SteadyPanelSolver(af).polar(FAMILY_ALPHAS)
        cl = np.array([kt.cl(a) for a in np.radians(FAMILY_ALPHAS)])
        cm = np.array([kt.cm(a) for a in np.radians(FAMILY_ALPHAS)])
        assert np.all(np.abs(polar["cl"] - cl) <= 1.5e-3 * np.maximum(np.abs(cl), 0.4)), (mu, polar["cl"] - cl)
        assert np.all(np.abs(polar["cm"] - cm) <= 2e-3), (mu, polar["cm"] - cm)
    assert min(camber) < 1e-9 and max(camber) > 0.057
    assert min(thickness) < 0.113 and max(thickness) > 0.159
    if te_angle == 0.0:
        assert min(thickness) < 0.06


def test_hess_smith_loads_are_first_order(kt, solvers):
    """The plain Hess-Smith far-field loads (cl_panels) fall about 2x per doubling of panels: first order."""
    a = np.radians(5.0)
    err = [abs(solvers[n].solve(5.0).cl_panels - kt.cl(a)) for n in (100, 200, 400)]
    assert 2.0 < err[0] / err[1] < 3.5 and 2.0 < err[1] / err[2] < 3.5


def test_cusped_edge_extrapolated_converges():
    """Cusped (Joukowski) section: extrapolated CL within 0.05 % from 100 panels; the uniform sheet 2 % off at 200."""
    kt = KarmanTrefftz(complex(-0.1, 0.05), 0.0)
    a = np.radians(6.0)
    sols = [SteadyPanelSolver(kt_airfoil(n, kt)).solve(6.0) for n in (100, 200, 400)]
    err = [abs(s.cl - kt.cl(a)) for s in sols]
    err_panels = [abs(s.cl_panels - kt.cl(a)) for s in sols]
    assert max(err) < 5e-4 * kt.cl(a) and err[0] > err[1] > 2 * err[2]
    assert err_panels[0] / err_panels[1] < 1.8 and err_panels[1] / kt.cl(a) > 0.02


def test_far_field_beats_pressure_integration(kt, solvers):
    """The extrapolated loads beat the Hess-Smith far-field loads 4-fold; the pressure integrals, extrapolated
    alike, converge faster than first order and beat the given panels' own sheet (its Kutta-Joukowski lift) 5-fold."""
    a = np.radians(5.0)
    sol = solvers[200].solve(5.0)
    assert abs(sol.cl - kt.cl(a)) * 4 < abs(sol.cl_panels - kt.cl(a))
    assert abs(sol.cm - kt.cm(a)) * 4 < abs(sol.cm_panels - kt.cm(a))
    err = []
    for n in (100, 200, 400):
        s = solvers[n].solve(5.0)
        err.append(abs(s.cl_pressure - kt.cl(a)))
        assert err[-1] * 5 < abs(2 * s.gamma * solvers[n].sheet_circulation - kt.cl(a))
        assert abs(s.cm_pressure - kt.cm(a)) < 2e-4 and abs(s.cd) < 5e-5
    assert err[0] / err[1] > 3 and err[1] / err[2] > 3


def test_few_panels_are_not_extrapolated():
    """Below 64 panels (a coarsest level under 16) cl and cm are the Hess-Smith loads; from 64 they are extrapolated."""
    for n, extrapolated in ((40, False), (63, False), (64, True)):
        sol = SteadyPanelSolver(kt_airfoil(n)).solve(5.0)
        assert (sol.cl != sol.cl_panels) == extrapolated
        assert (sol.cm != sol.cm_panels) == extrapolated


def test_odd_panel_counts_extrapolate_alike(kt):
    """An odd panel count (one unmerged panel at the leading edge) is as accurate as its even neighbours."""
    a = np.radians(5.0)
    errs = [abs(SteadyPanelSolver(kt_airfoil(n)).solve(5.0).cl / kt.cl(a) - 1) for n in (199, 200, 201)]
    assert max(errs) < 5e-4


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
    """cp = 1 - vt^2 of the surface solution, which is the trailing-edge sheet's from 64 panels on (its
    steady lift on these panels equals the unsteady solver's given-panel level) and the Hess-Smith one
    below, whose circulation is gamma times the perimeter and half of cl_panels."""
    for n in (120, 48):
        solver = SteadyPanelSolver(kt_airfoil(n))
        sol = solver.solve(3.0)
        assert_allclose(sol.cp, 1 - sol.vt**2, atol=1e-15)
        assert (solver.sheet is None) == (n < 64)
        if solver.sheet is None:
            assert_allclose(sol.circulation, sol.gamma * solver.perimeter, rtol=1e-14)
        else:
            assert_allclose(solver.sheet_circulation, solver.sheet @ solver.length, rtol=1e-15)
        assert_allclose(sol.cl_panels, 2 * sol.circulation, rtol=1e-15)
        assert sol.sigma.shape == (n,) and sol.alpha_deg == pytest.approx(3.0)


def test_polar_matches_single_solves():
    """The vectorised polar equals one solve per angle."""
    solver = SteadyPanelSolver(kt_airfoil(100))
    polar = solver.polar([-2.0, 1.0, 7.5], x_ref=0.3)
    for k, a in enumerate([-2.0, 1.0, 7.5]):
        sol = solver.solve(a, x_ref=0.3)
        for name in ("cl", "cm", "cd", "cl_panels", "cm_panels", "cl_pressure", "cm_pressure"):
            assert_allclose(polar[name][k], getattr(sol, name), rtol=1e-12, atol=1e-15)


def test_radian_input():
    """alpha_rad gives the same answer as alpha_deg; giving both or neither is an error."""
    from airfoil_model import AirfoilError
    solver = SteadyPanelSolver(kt_airfoil(60))
    assert solver.solve(alpha_rad=np.radians(4.0)).cl == pytest.approx(solver.solve(4.0).cl, rel=1e-14)
    with pytest.raises(AirfoilError):
        solver.solve()
    with pytest.raises(AirfoilError):
        solver.solve(float("nan"))
