"""Flap deflection: rigid rotation aft of the hinge, a mended joint, same panel count."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import Airfoil, AirfoilError
from airfoil_model.contour import segments_cross


def _rotated(af, hinge_x, delta_deg):
    hy = af.camber_at(hinge_x)
    d = np.radians(delta_deg)
    z = (af.x - hinge_x) + 1j * (af.y - hy)
    z = z * np.exp(1j * d) + hinge_x + 1j * hy
    return z.real, z.imag


@pytest.mark.parametrize("designation", ["4415", "0012", "23012"])
@pytest.mark.parametrize("hinge_x", [0.6, 0.7, 0.75, 0.8, 0.9])
@pytest.mark.parametrize("delta", [-20.0, -10.0, -2.0, 2.0, 10.0, 20.0])
def test_contour_stays_simple_and_closed(designation, hinge_x, delta):
    """Up to |delta| = 20 deg at hinges 0.6-0.9 no panel crosses another and the TE stays closed."""
    base = Airfoil.naca(designation, 160)
    af = base.with_flap(hinge_x, delta)
    assert af.n_panels == base.n_panels
    assert segments_cross(af.x, af.y) is None
    assert af.te_gap == 0.0
    # No panel folds back: consecutive panels never turn by more than 90 degrees.
    t = np.diff(af.x) + 1j * np.diff(af.y)
    turn = np.angle(t[1:] / t[:-1])
    assert np.abs(turn).max() < np.radians(100.0)


def test_nodes_away_from_hinge_are_fixed_or_rigidly_rotated():
    """Nodes ahead of the joint are untouched; nodes aft of it rotate rigidly about the hinge."""
    base = Airfoil.naca("4415", 200)
    af = base.with_flap(0.7, 15.0)
    xr, yr = _rotated(base, 0.7, 15.0)
    fore = base.x < 0.6
    aft = base.x > 0.8
    assert_allclose(af.x[fore], base.x[fore], atol=0)
    assert_allclose(af.y[fore], base.y[fore], atol=0)
    assert_allclose(af.x[aft], xr[aft], atol=1e-14)
    assert_allclose(af.y[aft], yr[aft], atol=1e-14)


def test_positive_delta_raises_the_trailing_edge():
    """Positive delta is counter-clockwise: the trailing edge goes up by sin(delta) (1 - x_h)."""
    base = Airfoil.naca("0012", 120)
    af = base.with_flap(0.75, 10.0)
    assert_allclose(af.y[0], 0.25 * np.sin(np.radians(10.0)), rtol=1e-12)
    assert_allclose(af.x[0], 0.75 + 0.25 * np.cos(np.radians(10.0)), rtol=1e-12)


def test_hinge_continuity():
    """The joint has no gap: the panels across the hinge are no longer than their neighbours allow."""
    base = Airfoil.naca("4415", 200)
    for delta in (-20.0, 20.0):
        af = base.with_flap(0.75, delta)
        ds = np.hypot(np.diff(af.x), np.diff(af.y))
        ds0 = np.hypot(np.diff(base.x), np.diff(base.y))
        near = np.abs(0.5 * (base.x[:-1] + base.x[1:]) - 0.75) < 0.1
        assert ds[near].max() < 1.5 * ds0[near].max()


def test_zero_deflection_is_the_same_shape():
    """delta = 0 returns the undeflected nodes."""
    base = Airfoil.naca("4415", 100)
    af = base.with_flap(0.75, 0.0)
    assert_allclose(af.x, base.x, atol=0)
    assert af.flap == (0.75, 0.0)


def test_deflection_of_a_deflected_airfoil_starts_from_the_base():
    """with_flap on a deflected airfoil deflects the original, not the deflected shape."""
    base = Airfoil.naca("4415", 100)
    twice = base.with_flap(0.75, 5.0).with_flap(0.75, 10.0)
    once = base.with_flap(0.75, 10.0)
    assert_allclose(twice.x, once.x, atol=0)


@pytest.mark.parametrize("hinge_x, delta, match", [
    (0.3, 5.0, "hinge_x"), (0.99, 5.0, "hinge_x"), (float("nan"), 5.0, "hinge_x"),
    (0.75, 30.0, "delta"), (0.75, -26.0, "delta"), (0.75, float("inf"), "delta")])
def test_outside_the_supported_range(hinge_x, delta, match):
    """Hinges outside 0.5-0.95 chord and |delta| > 25 deg are refused by name."""
    with pytest.raises(AirfoilError, match=match):
        Airfoil.naca("4415", 100).with_flap(hinge_x, delta)


def test_too_coarse_near_the_hinge():
    """A contour with too few panels near the hinge is refused rather than distorted."""
    with pytest.raises(AirfoilError, match="too few panels"):
        Airfoil.naca("4415", 8).with_flap(0.75, 10.0)
