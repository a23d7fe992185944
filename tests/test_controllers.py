"""Flap controllers: switching table, PID closed loop against analytic solutions, limits, state."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import AirfoilError
from airfoil_model.control import AltitudeHoldController, BangBangController, PIDController
from airfoil_model.dynamics import rk4_step

D = math.radians


TOLERANCE = math.radians(1.0)


def bang_bang(tol=TOLERANCE):
    return BangBangController(theta_ref=D(2.0), tolerance=tol, delta_pos=D(12.0),
                              delta_neg=D(0.0), delta_band=D(8.8), sample_time=0.01)


@pytest.mark.parametrize("theta_deg, expected_deg", [
    (-10.0, 12.0), (0.999, 12.0), (1.0, 8.8), (1.5, 8.8), (2.0, 8.8), (2.5, 8.8), (3.0, 8.8),
    (3.001, 0.0), (40.0, 0.0)])
def test_bang_bang_switching_table(theta_deg, expected_deg):
    """Below the band: delta_pos; inside it (edges included): delta_band; above it: delta_neg."""
    assert bang_bang().update(D(theta_deg)) == pytest.approx(D(expected_deg), abs=1e-15)


def test_bang_bang_with_zero_tolerance():
    """The paper's zero-tolerance case: only theta = theta_ref exactly gets the band deflection."""
    c = bang_bang(tol=0.0)
    assert [c.update(D(t)) for t in (1.9999, 2.0, 2.0001)] == [D(12.0), D(8.8), D(0.0)]


def double_integrator_loop(controller, gain, steps, r, substeps=4):
    """Plant x'' = gain * u under the sampled controller, integrated with RK4 (exact here)."""
    x = np.array([0.0, 0.0])
    ts = controller.sample_time
    out = [x[0]]
    for _ in range(steps):
        u = controller.update(x[0], x[1])
        for _ in range(substeps):
            x = rk4_step(lambda y, u=u: np.array([y[1], gain * u]), x, ts / substeps)
        out.append(x[0])
    return np.array(out)


def test_pid_matches_exact_discrete_closed_loop():
    """PID on a double integrator equals the closed-form discrete closed loop (ZOH plant) to round-off."""
    kp, ki, kd, gain, ts, r = 4.0, 1.5, 2.0, 1.3, 0.05, 0.2
    c = PIDController(theta_ref=r, kp=kp, ki=ki, kd=kd, delta_min=-1e9, delta_max=1e9, sample_time=ts)
    sim = double_integrator_loop(c, gain, 200, r)
    # z = [x, v, I]; I_k = I_{k-1} + ts (r - x_k); u_k = kp e_k + ki I_k - kd v_k.
    a = np.array([[1.0, ts], [0.0, 1.0]])
    b = np.array([0.5 * gain * ts**2, gain * ts])
    z, integral, ref = np.zeros(2), 0.0, [0.0]
    for _ in range(200):
        e = r - z[0]
        integral += ts * e
        u = kp * e + ki * integral - kd * z[1]
        z = a @ z + b * u
        ref.append(z[0])
    assert_allclose(sim, ref, atol=1e-13)


def test_pd_approaches_continuous_second_order_response():
    """With a fast sample, PD on a double integrator follows the analytic second-order step response."""
    kp, kd, gain, ts, r = 4.0, 2.0, 1.0, 0.001, 1.0
    c = PIDController(theta_ref=r, kp=kp, kd=kd, delta_min=-1e9, delta_max=1e9, sample_time=ts)
    sim = double_integrator_loop(c, gain, 6000, r, substeps=1)
    t = np.arange(6001) * ts
    wn = math.sqrt(gain * kp)
    zeta = gain * kd / (2 * wn)
    wd = wn * math.sqrt(1 - zeta**2)
    exact = r * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)))
    assert np.abs(sim - exact).max() < 3e-3


def test_output_limits_and_anti_windup():
    """The output stays within its limits, and without windup it leaves saturation at once."""
    def run(anti_windup):
        c = PIDController(kp=1.0, ki=5.0, delta_min=-0.2, delta_max=0.2, sample_time=0.01,
                          anti_windup=anti_windup)
        outs = [c.update(-1.0) for _ in range(300)]  # large positive error: saturate high
        outs += [c.update(+0.05) for _ in range(100)]  # small negative error
        return np.array(outs)
    good, wound = run(True), run(False)
    assert good.max() <= 0.2 + 1e-15 and good.min() >= -0.2 - 1e-15
    first_below = lambda o: int(np.argmax(o[300:] < 0.2))
    assert first_below(good) <= 1
    assert first_below(wound) > 50 or np.all(wound[300:] >= 0.2)


def test_rate_limit():
    """Consecutive outputs never differ by more than rate_limit * sample_time."""
    c = PIDController(kp=10.0, rate_limit=D(30.0), sample_time=0.02)
    outs = np.array([c.update(th) for th in np.r_[np.full(50, -0.5), np.full(50, 0.5)]])
    assert np.abs(np.diff(outs)).max() <= D(30.0) * 0.02 + 1e-15


def test_altitude_hold_commands_pitch_within_limits():
    """Below the reference the outer loop asks for nose up, clipped at theta_trim + theta_limit."""
    c = AltitudeHoldController(h_ref=1000.0, kh=0.01, theta_trim=D(6.0), theta_limit=D(5.0))
    c.update(D(6.0), 0.0, 500.0, 0.0)
    assert c.theta_ref == pytest.approx(D(11.0))
    c.update(D(6.0), 0.0, 1000.0, 0.0)
    assert c.theta_ref == pytest.approx(D(6.0))


@pytest.mark.parametrize("make", [
    lambda: bang_bang(),
    lambda: PIDController(kp=2.0, ki=3.0, kd=1.0, rate_limit=1.0),
    lambda: AltitudeHoldController(h_ref=10.0, ki_h=0.01),
])
def test_state_save_and_restore(make):
    """Restoring a saved state reproduces the subsequent outputs bit for bit."""
    c = make()
    rng = np.random.default_rng(1)
    meas = rng.normal(size=(40, 4))
    for m in meas[:20]:
        c.update(*m)
    saved = c.get_state()
    first = [c.update(*m) for m in meas[20:]]
    c.set_state(saved)
    assert [c.update(*m) for m in meas[20:]] == first


def test_sampling_clock():
    """sample_due is true at multiples of the sample time only."""
    c = PIDController(sample_time=0.1)
    assert c.sample_due(0.0)
    c.update(0.0)
    assert not c.sample_due(0.05) and c.sample_due(0.1)


@pytest.mark.parametrize("make, match", [
    (lambda: BangBangController(tolerance=-1.0), "tolerance"),
    (lambda: PIDController(sample_time=0.0), "sample_time"),
    (lambda: PIDController(delta_min=0.3, delta_max=0.1), "delta_min"),
    (lambda: PIDController(kp=float("nan")), "kp"),
    (lambda: PIDController(rate_limit=0.0), "rate_limit"),
])
def test_bad_parameters(make, match):
    """Bad controller parameters are refused by name."""
    with pytest.raises(AirfoilError, match=match):
        make()


def test_bad_measurement():
    """A NaN measurement is refused by name."""
    with pytest.raises(AirfoilError, match="theta"):
        PIDController().update(float("nan"))
