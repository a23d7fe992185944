"""NACA 4415 figures of the seed paper (AIAA 2011-3846) as sanity bands."""
import numpy as np
import pytest

from airfoil_model import Airfoil, SteadyPanelSolver


@pytest.fixture(scope="module")
def naca4415():
    return Airfoil.naca("4415", 200)


def test_lift_slope_close_to_thin_airfoil_value(naca4415):
    """Between -8 and 8 deg the CL curve is straight with a slope near 2 pi (paper, Fig. 5)."""
    polar = SteadyPanelSolver(naca4415).polar(np.arange(-8.0, 8.5, 1.0))
    slope = np.polyfit(np.radians(polar["alpha_deg"]), polar["cl"], 1)[0]
    assert 1.0 < slope / (2 * np.pi) < 1.15
    resid = polar["cl"] - np.polyval(np.polyfit(np.radians(polar["alpha_deg"]), polar["cl"], 1),
                                     np.radians(polar["alpha_deg"]))
    assert np.abs(resid).max() < 0.01


def test_moment_nearly_constant_and_nose_down(naca4415):
    """Without deflection CM about c/4 is negative and almost constant, moving 50x less than CL (paper, Fig. 6, 12)."""
    polar = SteadyPanelSolver(naca4415).polar(np.arange(-8.0, 8.5, 2.0))
    assert np.all(polar["cm"] < -0.09) and np.ptp(polar["cm"]) < 0.02 * np.ptp(polar["cl"])


def test_flap_steps_match_paper_magnitudes(naca4415):
    """A 1 deg deflection changes CL by about -0.0734 and CM by a positive amount (paper, III.C)."""
    solve = lambda d: SteadyPanelSolver(naca4415.with_flap(0.75, d)).solve(3.0)
    lo, hi = solve(-1.0), solve(1.0)
    dcl, dcm = (hi.cl - lo.cl) / 2, (hi.cm - lo.cm) / 2
    assert -0.09 < dcl < -0.06
    assert 0.008 < dcm < 0.03


def test_flap_effect_is_linear_across_alpha(naca4415):
    """The CL shift of a deflection is the same at every angle of attack (paper, Fig. 11)."""
    angles = np.arange(-8.0, 8.5, 4.0)
    base = SteadyPanelSolver(naca4415).polar(angles)["cl"]
    shifted = SteadyPanelSolver(naca4415.with_flap(0.75, 5.0)).polar(angles)["cl"]
    assert np.ptp(shifted - base) < 0.02 * np.abs(shifted - base).mean()
