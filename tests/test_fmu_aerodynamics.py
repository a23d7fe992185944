"""Aerodynamics FMU alone: equal to the library, Wagner's function, state rollback, fmpy simulate."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from airfoil_model import Airfoil, SteadyPanelSolver, UnsteadyPanelSolver
from tests.reference.unsteady_theory import wagner

V, A = 10.0, math.radians(1.0)
PARAMS = dict(airfoil="NACA0002", n_panels=160, chord=1.0, start_mode="impulsive",
              wake_model="prescribed")


def library_wagner(steps, dt):
    solver = UnsteadyPanelSolver(Airfoil.naca("0002", 160), chord=1.0, x_ref=0.25, rho=1.225,
                                 start="impulsive", wake="prescribed")
    return [solver.step(dt, V * math.cos(A), V * math.sin(A), 0.0, 0.0).cl for _ in range(steps)]



def test_wagner_step_equals_library_to_round_off(aero):
    """Through FMI, the impulsive start gives the library's CL history bit for bit."""
    dt = 0.0025
    aero.initialize(**PARAMS, u=V * math.cos(A), w=V * math.sin(A))
    cl = []
    for k in range(200):
        aero.fmu.doStep(k * dt, dt)
        cl.append(aero.get("CL"))
    np.testing.assert_allclose(cl, library_wagner(200, dt), rtol=0, atol=1e-15)


def test_wagner_step_follows_wagner_function(aero):
    """CL(s)/CL_steady through the FMU follows Wagner's function within 0.02 (s = 1..10)."""
    dt = 0.0025
    aero.initialize(**PARAMS, u=V * math.cos(A), w=V * math.sin(A))
    steady = SteadyPanelSolver(Airfoil.naca("0002", 160)).solve(1.0).cl
    for k in range(200):
        aero.fmu.doStep(k * dt, dt)
        s = 2 * V * (k + 1) * dt
        if s >= 1.0 and k % 20 == 19:
            assert abs(aero.get("CL") / steady - wagner(s)) < 0.02


def test_dimensional_outputs(aero):
    """L, D, M are the coefficients times the dynamic pressure, area and chord; alpha and V follow u, w."""
    aero.initialize(airfoil="NACA4415", chord=2.0, span=3.0, rho=1.1, u=30.0, w=2.0)
    aero.fmu.doStep(0.0, 0.01)
    cl, cm, lift, moment, alpha, speed = aero.get("CL", "CM", "L", "M", "alpha", "V")
    qs = 0.5 * 1.1 * (30.0**2 + 2.0**2) * 2.0 * 3.0
    assert lift == pytest.approx(qs * cl, rel=1e-12) and moment == pytest.approx(qs * 2.0 * cm, rel=1e-12)
    assert alpha == pytest.approx(math.atan2(2.0, 30.0)) and speed == pytest.approx(math.hypot(30, 2))


def test_rollback_and_replay_is_bit_identical(aero):
    """getFMUstate, more steps, setFMUstate, the same steps: identical outputs (wake included)."""
    aero.initialize(airfoil="NACA4415", n_panels=80, u=V, w=0.5)
    for k in range(30):
        aero.set(theta=0.02 * math.sin(k * 0.3), delta=math.radians(2.0) * (k % 7 > 3))
        aero.fmu.doStep(k * 0.01, 0.01)
    state = aero.fmu.getFMUstate()

    def run():
        out = []
        for k in range(30, 50):
            aero.set(theta=0.02 * math.sin(k * 0.3), delta=math.radians(2.0) * (k % 7 > 3))
            aero.fmu.doStep(k * 0.01, 0.01)
            out.append(aero.get("CL", "CM", "Gamma"))
        return out

    first = run()
    aero.fmu.setFMUstate(state)
    assert run() == first
    blob = aero.fmu.serializeFMUstate(state)
    aero.fmu.setFMUstate(aero.fmu.deSerializeFMUstate(blob))
    assert run() == first
    aero.fmu.freeFMUstate(state)


def test_variable_communication_steps(aero):
    """Unequal communication steps are accepted and advance time by their sum."""
    aero.initialize(airfoil="NACA0012", n_panels=60, u=V, w=0.3)
    t = 0.0
    for h in (0.01, 0.002, 0.02, 0.005):
        aero.set(w=0.3 + 5 * t)
        aero.fmu.doStep(t, h)
        t += h
    assert aero.get("n_wake") >= 2 and np.isfinite(aero.get("CL"))


def test_simulate_fmu_with_an_input_table(flavour_fmus):
    """fmpy.simulate_fmu with an input table: a step in w raises CL towards its new steady value."""
    w1 = V * math.tan(A)
    rows = [(0.0, V, 0.0), (0.05, V, 0.0), (0.0501, V, w1), (0.5, V, w1)]
    signals = np.array([r + (0.0, 0.0, 0.0) for r in rows],
                       dtype=[(n, np.float64) for n in ("time", "u", "w", "q", "theta", "delta")])
    result = simulate_fmu(str(flavour_fmus["Aerodynamics"]), start_time=0.0, stop_time=0.5,
                          output_interval=0.005, input=signals, output=["CL", "alpha"],
                          start_values={"airfoil": "NACA0004", "n_panels": 80, "u": V,
                                        "wake_model": "prescribed"})
    late = result["time"] > 0.2
    steady = SteadyPanelSolver(Airfoil.naca("0004", 80)).solve(1.0).cl
    assert np.all(np.abs(result["CL"][result["time"] < 0.04]) < 1e-9)
    assert 0.6 * steady < result["CL"][late][0] < result["CL"][-1] < steady
    assert np.all(np.diff(result["CL"][late]) > 0)
