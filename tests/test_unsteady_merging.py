"""Far-wake merging: conservation, bounded cost, and results equal to the unmerged wake."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import Airfoil
from airfoil_model.panel_unsteady import UnsteadyPanelSolver
from airfoil_model.wake import MergeSettings, merge_pass
from tests.factories import fit_sine, harmonic_run
from tests.test_unsteady_paper import sudden_change


def test_merge_pass_conserves_circulation_and_first_moment():
    """Merging same-sign neighbours keeps sum G and sum G r exactly."""
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.uniform(0.05, 0.1, 200)) + 5.0
    y = rng.normal(0, 0.05, 200)
    g = rng.uniform(0.1, 1.0, 200) * np.where(np.arange(200) % 50 < 25, 1, -1)
    settings = MergeSettings(near=4.0, spacing=0.5, far=1e9)
    mx, my, mg, src, merged = merge_pass(x, y, g, (0.0, 0.0), 1.0, settings, 0)
    assert mx.size < x.size and merged.any()
    assert mg.sum() == pytest.approx(g.sum(), abs=1e-12)
    assert (mg * mx).sum() == pytest.approx((g * x).sum(), rel=1e-13)
    assert (mg * my).sum() == pytest.approx((g * y).sum(), abs=1e-12)


def test_near_wake_is_never_merged():
    """Vortices within `near` chords of the trailing edge stay as they are."""
    x = np.linspace(0.1, 3.9, 50)
    out = merge_pass(x, np.zeros(50), np.ones(50), (0.0, 0.0), 1.0, MergeSettings(), 0)
    assert out[0].size == 50


@pytest.mark.slow
def test_wake_size_stays_bounded_on_long_runs():
    """2000 steps at the paper's step (V dt = 0.56 c): the merged wake stays small, the raw one grows."""
    def run(enabled):
        s = UnsteadyPanelSolver(Airfoil.naca("4415", 60), chord=1.0, wake="prescribed",
                                merge=MergeSettings(enabled=enabled))
        s.initialize(55.7, 0.0)
        for i in range(1, 2001):
            th = math.radians(2) * math.sin(5.57 * i * 0.01)
            r = s.step(0.01, 55.7 * math.cos(th), 55.7 * math.sin(th), 0.0, th)
        return r.n_wake, s.total_circulation
    merged, raw = run(True), run(False)
    assert merged[0] < 80 and raw[0] > 1900
    assert merged[1] == pytest.approx(raw[1], abs=1e-9)


def test_merged_equals_unmerged_on_theodorsen_case():
    """Harmonic pitch at k = 0.5: merged and unmerged CL and CM amplitudes agree within 1 %."""
    amps = []
    for enabled in (True, False):
        t, loads, omega = harmonic_run(k=0.5, cycles=6, merge=MergeSettings(enabled=enabled), wake="free")
        last = t > 5 * 2 * math.pi / omega
        amps.append([abs(fit_sine(t[last], loads[name][last], omega)) for name in ("cl", "cm")])
    assert_allclose(amps[0], amps[1], rtol=0.01)


@pytest.mark.slow
def test_merged_equals_unmerged_on_sudden_change():
    """The sudden angle change gives the same CL history within 1 % with and without merging."""
    af = Airfoil.naca("4415", 100)
    _, merged = sudden_change(af, MergeSettings(enabled=True), steps=600)
    _, raw = sudden_change(af, MergeSettings(enabled=False), steps=600)
    assert np.abs(merged / raw - 1).max() < 0.01
