"""NACA 4- and 5-digit sections against their published definitions."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import Airfoil, AirfoilError
from airfoil_model.contour import signed_area


def test_naca0012_thickness_matches_abbott_table():
    """NACA 0012 half-thickness at x = 0.3 is 6.002 % chord (Abbott & von Doenhoff, App. I)."""
    af = Airfoil.naca("0012", n_panels=400, closed_te=False)
    assert_allclose(0.5 * af.thickness_at(0.3), 0.06002, atol=2e-5)


def test_naca4415_max_thickness_and_camber():
    """NACA 4415: 15 % thick near 30 % chord, 4 % camber at 40 % chord."""
    af = Airfoil.naca("4415", n_panels=400)
    xs = np.linspace(0.1, 0.6, 501)
    t = np.array([af.thickness_at(x) for x in xs])
    assert abs(t.max() - 0.15) < 1.5e-3
    assert abs(xs[t.argmax()] - 0.30) < 0.02
    assert_allclose(af.camber_at(0.4), 0.04, atol=2e-4)


def test_naca23012_max_camber_position():
    """NACA 23012: the mean line peaks at 15 % chord with 1.84 % camber (Abbott & von Doenhoff)."""
    af = Airfoil.naca("NACA23012", n_panels=600)
    xs = np.linspace(0.05, 0.4, 351)
    c = np.array([af.camber_at(x) for x in xs])
    assert abs(xs[c.argmax()] - 0.15) < 0.01
    assert abs(c.max() - 0.0184) < 4e-4


@pytest.mark.parametrize("designation", ["22112", "23112", "24112", "25112"])
def test_reflexed_five_digit_has_nearly_zero_moment(designation):
    """Reflexed 5-digit mean lines are designed for Cm_c/4 = 0 (Abbott & von Doenhoff 6.4)."""
    from airfoil_model import SteadyPanelSolver

    plain = SteadyPanelSolver(Airfoil.naca("23012", 300)).solve(2.0).cm
    reflex = SteadyPanelSolver(Airfoil.naca(designation, 300)).solve(2.0).cm
    assert abs(reflex) < 0.003 < abs(plain)


def test_closed_and_open_trailing_edge():
    """-0.1036 x^4 closes the trailing edge; the classic -0.1015 leaves a 0.021 t gap."""
    closed = Airfoil.naca("4415", 200)
    blunt = Airfoil.naca("4415", 200, closed_te=False)
    assert closed.te_gap == 0.0
    assert_allclose(blunt.te_gap, 0.021 * 0.15, rtol=0.02)


def test_orientation_and_layout():
    """Nodes run clockwise from the TE over the lower surface; LE at (0, 0), TE at (1, 0)."""
    af = Airfoil.naca("4415", 160)
    assert af.n_panels == 160 and af.x.size == 161
    assert signed_area(af.x, af.y) < 0
    assert af.y[1] < 0 < af.y[-2]
    assert_allclose((af.x[af.le_index], af.y[af.le_index]), (0.0, 0.0), atol=1e-15)
    assert_allclose((af.x[0], af.y[0]), (1.0, 0.0), atol=1e-15)


def test_cosine_spacing_clusters_at_both_ends():
    """Panels are shortest at the leading and trailing edges."""
    af = Airfoil.naca("0012", 200)
    ds = np.hypot(np.diff(af.x), np.diff(af.y))
    assert ds[0] < ds[50] / 10 and ds[99] < ds[50] / 5


@pytest.mark.parametrize("bad", ["4", "NACA 12", "NACA 46012", "NACA 2A015", "NACA 0000",
                                 "NACA 26012", "NACA 03012", "foil"])
def test_unknown_designation_is_rejected(bad):
    """An unknown NACA designation raises AirfoilError naming it."""
    with pytest.raises(AirfoilError, match="NACA designation"):
        Airfoil.naca(bad)


@pytest.mark.parametrize("n", [0, 7, 12.5, True, -10])
def test_bad_panel_count_is_rejected(n):
    """n_panels must be an integer of at least 8; the message names it."""
    with pytest.raises(AirfoilError, match="n_panels"):
        Airfoil.naca("0012", n_panels=n)
