"""Scenario G1: flutter of the typical section (TypicalSection + Aerodynamics FMUs) against Theodorsen."""
import math

import numpy as np
import pytest

from orchestrator.cli import scenario_path
from orchestrator.scenario import load
from orchestrator.sweep import Metric, sweep
from tests.reference.flutter import flutter_k_method

# The scenario's section (see G1_flutter.toml).
A, X_ALPHA, R2, SIGMA, MU, OMEGA_ALPHA, B = -0.2, 0.1, 6 / 25, 0.4, 20.0, 50.0, 0.5


def test_the_scenario_is_the_published_section(built_fmus):
    """G1's dimensional parameters are the nondimensional section: mu, x_alpha, r^2, the frequencies, the EA."""
    system = load(scenario_path("G1"), lambda name, base: built_fmus[name])[0]
    sec = next(c for c in system.components if c.name == "sec").parameters
    aero = next(c for c in system.components if c.name == "aero").parameters
    m = sec["m"]
    assert m / (math.pi * aero["rho"] * B**2) == pytest.approx(MU)
    assert sec["S"] / (m * B) == pytest.approx(X_ALPHA) and sec["I"] / (m * B**2) == pytest.approx(R2)
    assert math.sqrt(sec["k_alpha"] / sec["I"]) == pytest.approx(OMEGA_ALPHA)
    assert math.sqrt(sec["k_h"] / m) / OMEGA_ALPHA == pytest.approx(SIGMA)
    assert aero["x_cg"] == pytest.approx((1 + A) / 2) and aero["chord"] == 2 * B


@pytest.mark.slow
def test_flutter_speed_and_frequency_match_theodorsen(built_fmus):
    """(G1) The pitch decrement crosses zero within 3 % of Theodorsen's flutter speed, at its frequency within 3 %."""
    u_f, w_f = flutter_k_method(A, X_ALPHA, R2, SIGMA, MU)
    u_f, w_f = u_f * B * OMEGA_ALPHA, w_f * OMEGA_ALPHA  # 54.6 m/s, 32.4 rad/s
    system = load(scenario_path("G1"), lambda name, base: built_fmus[name])[0]
    speeds = [u_f * f for f in (0.94, 0.97, 1.0, 1.03)]  # at 1.06 the pitch passes 30 deg in 3 s
    rows = sweep(system, [{"sec.V": v} for v in speeds], workers=2,
                 metrics=[Metric("dec", "sec.pitch", "decrement", (1.0, 3.0)),
                          Metric("freq", "sec.pitch", "frequency", (1.0, 3.0))])
    assert all(r["status"] == "ok" for r in rows), [r["message"] for r in rows]
    dec = np.array([r["dec"] for r in rows])
    freq = np.array([r["freq"] for r in rows])
    assert dec[0] > 0 and dec[-1] < 0  # damped below, growing above
    k = int(np.flatnonzero((dec[:-1] > 0) & (dec[1:] <= 0))[0])
    frac = dec[k] / (dec[k] - dec[k + 1])
    speed = speeds[k] + frac * (speeds[k + 1] - speeds[k])
    omega = freq[k] + frac * (freq[k + 1] - freq[k])
    assert speed == pytest.approx(u_f, rel=0.03)
    assert omega == pytest.approx(w_f, rel=0.03)
