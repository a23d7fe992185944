"""Controller FMU alone: the bang-bang switching table, the PID closed loop, sampling, state."""
import math

import numpy as np
import pytest

D = math.radians



@pytest.mark.parametrize("theta_deg, expected_deg", [(-5.0, 12.0), (0.999, 12.0), (1.0, 8.8),
                                                     (3.0, 8.8), (3.001, 0.0), (9.0, 0.0)])
def test_bang_bang_switching_table(controller, theta_deg, expected_deg):
    """Below the band delta_pos, inside it (edges included) delta_band, above it delta_neg."""
    controller.initialize(mode="bangbang", theta_ref=D(2.0), tolerance=D(1.0), delta_pos=D(12.0),
                          delta_neg=0.0, delta_band=D(8.8), theta=D(theta_deg))
    assert controller.get("delta") == pytest.approx(D(expected_deg), abs=1e-15)


def test_samples_at_its_own_period(controller):
    """With a 0.05 s sample time and 0.01 s steps, the output changes only every fifth step."""
    controller.initialize(mode="bangbang", sample_time=0.05, delta_pos=D(5.0), delta_neg=D(-5.0),
                          delta_band=0.0, theta=D(-1.0))
    outputs = []
    for k in range(20):
        controller.set(theta=D(1.0) if k % 2 else D(-1.0))
        controller.fmu.doStep(k * 0.01, 0.01)
        outputs.append(controller.get("delta"))
    changes = np.nonzero(np.diff(outputs))[0] + 1  # step k samples at t = k * 0.01
    assert len(changes) and set(changes % 5) == {0}


def test_pid_closes_the_loop_on_a_double_integrator(controller):
    """PID through FMI on an exact ZOH double-integrator plant equals the closed-form recursion."""
    kp, ki, kd, gain, ts, r = 4.0, 1.5, 2.0, 1.3, 0.05, 0.2
    controller.initialize(mode="pid", theta_ref=r, kp=kp, ki=ki, kd=kd, delta_min=-1e6,
                          delta_max=1e6, rate_limit=1e9, sample_time=ts)
    x = np.zeros(2)
    a = np.array([[1.0, ts], [0.0, 1.0]])
    b = np.array([0.5 * gain * ts**2, gain * ts])
    z, integral = np.zeros(2), 0.0
    for k in range(100):
        # Gauss-Seidel: the controller samples x(t_k), then the plant advances with it.
        controller.set(theta=x[0], q=x[1])
        controller.fmu.doStep(k * ts, ts)
        u = controller.get("delta")
        x = a @ x + b * u
        # Reference: e_k, I_k, u_k of the exact discrete closed loop.
        e = r - z[0]
        integral += ts * e
        z = a @ z + b * (kp * e + ki * integral - kd * z[1])
    assert x == pytest.approx(z, abs=1e-12)


def test_altitude_mode_commands_nose_up_below_reference(controller):
    """In altitude mode, flying below h_ref asks for more nose-up flap than at h_ref."""
    controller.initialize(mode="altitude", h_ref=1000.0, h=900.0, theta=0.0, delta_trim=D(9.7))
    low = controller.get("delta")
    assert low > D(9.7)


def test_rollback_and_replay_is_bit_identical(controller):
    """The controller's memory (integrator, last output) is part of the FMU state."""
    controller.initialize(mode="pid", kp=2.0, ki=3.0, kd=1.0, theta=0.1)
    for k in range(10):
        controller.set(theta=0.1 * math.cos(k))
        controller.fmu.doStep(k * 0.01, 0.01)
    state = controller.fmu.getFMUstate()

    def run():
        out = []
        for k in range(10, 20):
            controller.set(theta=0.1 * math.cos(k))
            controller.fmu.doStep(k * 0.01, 0.01)
            out.append(controller.get("delta"))
        return out

    first = run()
    controller.fmu.setFMUstate(state)
    assert run() == first


def test_simulate_fmu_with_an_input_table(flavour_fmus):
    """fmpy.simulate_fmu with a pitch ramp: the bang-bang output switches where the table says."""
    from fmpy import simulate_fmu
    rows = [(0.0, D(-3.0)), (1.0, D(7.0))]
    signals = np.array([r + (0.0, 0.0, 0.0) for r in rows],
                       dtype=[(n, np.float64) for n in ("time", "theta", "q", "h", "h_dot")])
    result = simulate_fmu(str(flavour_fmus["Controller"]), stop_time=1.0, output_interval=0.01,
                          input=signals, output=["delta"],
                          start_values={"mode": "bangbang", "theta_ref": D(2.0), "tolerance": D(1.0),
                                        "delta_pos": D(12.0), "delta_neg": 0.0, "delta_band": D(8.8)})
    theta = np.interp(result["time"] - 0.01, [0.0, 1.0], [-3.0, 7.0])  # sampled one step earlier
    expected = np.where(theta < 1.0, 12.0, np.where(theta > 3.0, 0.0, 8.8))
    inner = (np.abs(theta - 1.0) > 0.2) & (np.abs(theta - 3.0) > 0.2) & (result["time"] > 0.02)
    np.testing.assert_allclose(np.degrees(result["delta"][inner]), expected[inner], atol=1e-9)
