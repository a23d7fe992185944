"""Steady solver on thin sections against thin-airfoil theory (Glauert integrals)."""
import numpy as np
import pytest

from airfoil_model import Airfoil, SteadyPanelSolver
from tests.reference import thin_airfoil as ta

# 2 % thick sections: thickness raises the lift slope by about 1 + 0.8 t/c,
# so 3 % bands leave room for that and nothing else.
THIN = [("2402", 0.02, 0.4), ("4402", 0.04, 0.4), ("6302", 0.06, 0.3)]


@pytest.fixture(scope="module", params=THIN, ids=[t[0] for t in THIN])
def cambered(request):
    designation, m, p = request.param
    solver = SteadyPanelSolver(Airfoil.naca(designation, 300))
    return solver, ta.naca4_slope(m, p), p


def test_lift_slope_is_two_pi():
    """dCl/dalpha of a 2 % thick symmetric section is 2 pi within its thickness correction."""
    polar = SteadyPanelSolver(Airfoil.naca("0002", 300)).polar([-2.0, 2.0])
    slope = np.diff(polar["cl"])[0] / np.radians(4.0)
    assert 1.0 < slope / (2 * np.pi) < 1.03


def test_zero_lift_angle(cambered):
    """The zero-lift angle of a cambered thin section matches Glauert's integral within 0.05 deg."""
    solver, slope, p = cambered
    polar = solver.polar([-1.0, 1.0])
    dcl = np.diff(polar["cl"])[0] / np.radians(2.0)
    alpha_l0 = np.radians(-1.0) - polar["cl"][0] / dcl
    assert abs(np.degrees(alpha_l0 - ta.zero_lift_angle(slope, [p]))) < 0.05


def test_quarter_chord_moment(cambered):
    """Cm_c/4 of a cambered thin section matches (pi/4)(A2 - A1) within 3 % and barely moves with alpha."""
    solver, slope, p = cambered
    exact = ta.cm_quarter(slope, [p])
    polar = solver.polar([-2.0, 0.0, 4.0])
    assert np.all(np.abs(polar["cm"] / exact - 1) < 0.03)


@pytest.mark.parametrize("hinge_x", [0.6, 0.7, 0.8, 0.9])
def test_flap_effectiveness(hinge_x):
    """dCl/ddelta = -(2(pi - th) + 2 sin th) and dCm/ddelta of a plain flap, within 3 %."""
    base = Airfoil.naca("0002", 400)
    sols = [SteadyPanelSolver(base.with_flap(hinge_x, d)).solve(0.0) for d in (-1.0, 1.0)]
    dcl = (sols[1].cl - sols[0].cl) / np.radians(2.0)
    dcm = (sols[1].cm - sols[0].cm) / np.radians(2.0)
    assert 1.0 < dcl / ta.flap_lift_slope(hinge_x) < 1.03
    assert 0.99 < dcm / ta.flap_moment_slope(hinge_x) < 1.03
