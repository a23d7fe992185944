"""Unsteady solver: Kelvin's theorem, steady fixed point, state round trip, bad input."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, AirfoilError, SteadyPanelSolver
from airfoil_model.panel_unsteady import ShedPanelConvergenceError, UnsteadyPanelSolver

V = 20.0


def solver(**kw):
    opts = dict(chord=1.0, x_ref=0.25)
    opts.update(kw)
    return UnsteadyPanelSolver(Airfoil.naca("4415", 80), **opts)


def flapping(s, steps, dt=0.01, t0=0.0):
    """Pitch-plunge-flap motion that sheds vorticity of both signs."""
    out = []
    for i in range(1, steps + 1):
        t = t0 + i * dt
        th = 0.05 * math.sin(3.0 * t)
        out.append(s.step(dt, V * math.cos(th), V * math.sin(th) + 0.5 * math.sin(5.0 * t),
                          0.15 * math.cos(3.0 * t), th, math.radians(2.0) * math.sin(4.0 * t)))
    return out


@pytest.mark.parametrize("wake", ["free", "prescribed"])
def test_kelvin_circulation_is_conserved_every_step(wake):
    """Bound + shed + wake circulation stays at its initial value to round-off at every step."""
    s = solver(wake=wake)
    s.initialize(V, 0.0, 0.0, 0.05)
    g0 = s.total_circulation
    for i in range(300):
        flapping(s, 1, t0=i * 0.01)
        assert abs(s.total_circulation - g0) < 1e-12 * max(1.0, abs(g0))


def test_impulsive_start_has_zero_total_circulation():
    """From rest the shed vorticity cancels the bound circulation exactly."""
    s = solver(start="impulsive")
    for _ in range(50):
        s.step(0.005, V, 1.0, 0.0, 0.0)
    assert abs(s.total_circulation) < 1e-13 and abs(s.last.gamma_bound) > 0.1


@pytest.mark.slow
def test_steady_start_keeps_constant_conditions_constant():
    """Started from the steady solution, 10,000 steps at constant conditions keep the far-field CL to 1e-6."""
    s = solver()
    a = math.radians(3.0)
    first = s.initialize(V * math.cos(a), V * math.sin(a), 0.0, 0.0)
    cl = [s.step(0.01, V * math.cos(a), V * math.sin(a), 0.0, 0.0).cl for _ in range(10000)]
    assert np.abs(np.array(cl) - first.cl).max() < 1e-6
    steady = SteadyPanelSolver(Airfoil.naca("4415", 80)).solve(3.0)
    assert first.cl == pytest.approx(steady.cl, rel=1e-12)
    assert first.cl_pressure == pytest.approx(steady.cl_pressure, rel=1e-12)


def test_state_round_trip_is_bit_identical():
    """get_state / set_state then the same inputs give bit-identical outputs (wake included)."""
    s = solver()
    s.initialize(V, 0.0, 0.0, 0.0)
    flapping(s, 120)
    saved = s.get_state()
    first = flapping(s, 60, t0=1.2)
    s.set_state(saved)
    again = flapping(s, 60, t0=1.2)
    assert [r.cl for r in first] == [r.cl for r in again]
    assert [r.cm for r in first] == [r.cm for r in again]
    assert np.array_equal(first[-1].cp, again[-1].cp)


def test_variable_time_steps():
    """Unequal steps work and agree with uniform steps on a smooth motion."""
    a, b = solver(), solver()
    a.initialize(V, 0.0, 0.0, 0.0)
    b.initialize(V, 0.0, 0.0, 0.0)
    t = 0.0
    for dt in [0.004, 0.006] * 25:
        t += dt
        ra = a.step(dt, V, 1.0 * math.sin(4 * t), 0.0, 0.0)
    for i in range(1, 51):
        rb = b.step(0.005, V, 1.0 * math.sin(4 * 0.005 * i), 0.0, 0.0)
    assert ra.cl == pytest.approx(rb.cl, abs=2e-3)


def test_flap_matrices_are_cached_per_deflection():
    """A bang-bang flap with three values factors three geometries only."""
    s = solver()
    for d in [0.0, 5.0, -5.0] * 10:
        s.step(0.01, V, 0.0, 0.0, 0.0, math.radians(d))
    assert s.cached_bodies == 3


@pytest.mark.parametrize("args, match", [
    ((0.01, float("nan"), 0.0, 0.0, 0.0, 0.0), "input u"),
    ((0.01, V, float("inf"), 0.0, 0.0, 0.0), "input w"),
    ((0.01, 0.0, 0.0, 0.0, 0.0, 0.0), "airspeed is zero"),
    ((0.01, V, 0.0, 0.0, 0.0, math.radians(40.0)), "delta"),
    ((0.0, V, 0.0, 0.0, 0.0, 0.0), "dt"),
    ((0.01, V, 0.0, "0.1", 0.0, 0.0), "input q"),
    ((0.01, V, 0.0, 0.0, np.array([0.1, 0.2]), 0.0), "input theta"),
    ((0.01, V, 0.0, 0.0, 0.0, 0.0, -math.inf), "input w_gust"),
    ((0.01, V, 0.0, 0.0, 0.0, 0.0, 1.0 + 1.0j), "input w_gust"),
])
def test_bad_input_is_refused_and_loses_nothing(args, match):
    """Bad input raises AirfoilError naming it, and the solver's state is unchanged."""
    s = solver()
    s.step(0.01, V, 0.0, 0.0, 0.0)
    before = s.get_state()
    with pytest.raises(AirfoilError, match=match):
        s.step(*args)
    after = s.get_state()
    if s.kernels == "compiled":  # the core's state: its bytes
        assert after == before
    else:
        assert after["time"] == before["time"] and np.array_equal(after["phi"], before["phi"])


def test_large_finite_inputs_are_not_taken_for_infinite_ones():
    """Inputs each finite whose sum overflows (and numpy floats, plain ints) are accepted."""
    s = solver()
    s.step(0.01, V, 0.0, 0.0, 0.0)
    s.step(0.01, np.float64(V), 0, 0.0, 0.0, 0.0, 0)
    with pytest.raises(AirfoilError, match="delta"):  # the range check, not the finite one
        s.step(0.01, V, 0.0, 0.0, 1e308, 1e308)


def test_shed_panel_non_convergence_is_a_specific_error():
    """With fewer iterations allowed than a jump needs, ShedPanelConvergenceError, and the state stays."""
    s = solver(max_iter=8)
    s.step(0.01, V, 0.0, 0.0, 0.0)  # the start takes eight iterations; the jump below nine
    with pytest.raises(ShedPanelConvergenceError, match="did not converge"):
        s.step(0.01, V, 3.0, 0.5, 0.1)
    assert s.time == pytest.approx(0.01)


@pytest.mark.parametrize("kw, match", [(dict(start="rolling"), "start"), (dict(wake="frozen"), "wake"),
                                       (dict(chord=0.0), "chord"), (dict(core_model="x"), "core_model"),
                                       (dict(max_iter=0), "max_iter")])
def test_bad_settings(kw, match):
    """Bad solver settings are refused by name."""
    with pytest.raises(AirfoilError, match=match):
        solver(**kw)
