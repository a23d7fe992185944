"""The master's compiled fixed-step loop against its Python loop: the same steps, values and failures."""
import ctypes
import math

import pytest

from orchestrator import fixed_steps
from orchestrator.master import Master, RunError
from orchestrator.system import ScenarioError, Signal
from tests.factories import scenario_system

needs_compiled = pytest.mark.skipif(fixed_steps.library() is None,
                                    reason=f"compiled master loop not built: {fixed_steps.why_not()}")


def _both(system):
    """The run through each loop: (result or the RunError's result, message or None) per loop."""
    out = {}
    for loop in ("python", "compiled"):
        try:
            out[loop] = (Master(system, loop=loop).run(), None)
        except RunError as exc:
            out[loop] = (exc.result, str(exc))
    return out


def _assert_same(out):
    (a, msg_a), (b, msg_b) = out["python"], out["compiled"]
    assert msg_a == msg_b
    assert a.names == b.names and a.columns == b.columns
    assert list(a.times) == list(b.times)  # the same steps, to the last bit
    assert a.values.tobytes() == b.values.tobytes()  # every recorded value bit-identical
    for key in ("accepted", "min_step", "max_step"):
        assert a.stats[key] == b.stats[key], key
    assert (a.stats.get("loop"), b.stats.get("loop")) == ("python", "compiled"), msg_a


@needs_compiled
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_compiled_loop_takes_the_python_loops_steps(built_fmus, algorithm):
    """E2 (three FMUs, a controller) over 300 steps (two chunks and part of a third), step 0.013 s
    not dividing the stop: bit-identical values and times, the last step shortened alike."""
    system, _ = scenario_system("E2", built_fmus, stop=3.9, step=0.013, algorithm=algorithm)
    out = _both(system)
    _assert_same(out)
    result = out["compiled"][0]
    assert len(result.times) == 301 and result.times[-1] == pytest.approx(3.9, abs=1e-12)


@needs_compiled
def test_compiled_loop_feeds_signals_at_the_python_loops_times(built_fmus):
    """B1's prescribed airspeed and incidence (signals into a feedthrough input, read at t + h) and
    the aerodynamics' wake count (an Integer, read on its own): the same inputs, loads and counts."""
    system, _ = scenario_system("B1", built_fmus, stop=0.8)
    assert system.signals and any(c == "aero" and v == "n_wake" for c, v in system.record)
    _assert_same(_both(system))


@needs_compiled
def test_compiled_loop_stops_at_the_same_discard(built_fmus):
    """The aerodynamics discards the step from t = 0.1 s, where its airspeed steps to zero, inside
    a chunk: the same message and the same results up to that step's start."""
    system, _ = scenario_system("E1", built_fmus, stop=0.3)
    system.connections = [c for c in system.connections if c.dst not in (("aero", "u"), ("aero", "w"))]
    system.signals[("aero", "u")] = Signal("step", {"time": 0.1, "value": 56.0, "after": 0.0})
    system.signals[("aero", "w")] = Signal("step", {"time": 0.1, "value": 5.9, "after": 0.0})
    out = _both(system)
    _assert_same(out)
    result, message = out["compiled"]
    assert message.startswith("FMU aero: doStep returned discard at t = 0.1 s") and "airspeed is zero" in message
    assert result.failure and result.times[-1] == pytest.approx(0.1)


@needs_compiled
def test_compiled_loop_stops_at_the_same_error(built_fmus):
    """A flap step to 40 degrees at t = 0.3 s is an FMU error: the same message (instance, call,
    time, the FMU's reason) and the same results so far."""
    system, _ = scenario_system("A", built_fmus, stop=1.0)
    system.components[0].parameters.pop("delta")
    system.signals[("aero", "delta")] = Signal("step", {"time": 0.3, "value": 0.0, "after": math.radians(40)})
    out = _both(system)
    _assert_same(out)
    assert "FMU aero: doStep returned error at t = 0.29" in out["compiled"][1]


@needs_compiled
def test_compiled_loop_stops_when_interrupted(built_fmus):
    """The stop flag (what the CLI's SIGINT handler sets) ends the run after the current step."""
    system, _ = scenario_system("E1", built_fmus, stop=1.0)
    for loop in ("python", "compiled"):
        master = Master(system, loop=loop)
        master.interrupted = True
        with pytest.raises(RunError, match="interrupted at t = 0.01 s") as info:
            master.run()
        assert len(info.value.result.times) == 2


@needs_compiled
def test_a_failing_signal_raises_after_the_steps_before_it(built_fmus):
    """A signal that raises at t = 0.05 s: the same exception from both loops, once the steps
    before it were taken (the FMUs are where the Python loop leaves them)."""
    def flap(t):
        if t >= 0.05:
            raise ZeroDivisionError("flap schedule")
        return 0.0

    system, _ = scenario_system("A", built_fmus, stop=1.0)
    system.components[0].parameters.pop("delta")
    system.signals[("aero", "delta")] = flap
    for loop in ("python", "compiled"):
        with pytest.raises(ZeroDivisionError, match="flap schedule"):
            Master(system, loop=loop).run()


@needs_compiled
def test_adaptive_and_iterative_step_from_python(built_fmus):
    """The algorithms that roll back run in the Python loop under "auto"; asking for the compiled
    loop there is a clear error naming the algorithm."""
    system, _ = scenario_system("D", built_fmus, stop=0.1, algorithm="adaptive", tolerance=1e-4)
    assert Master(system).run().stats["loop"] == "python"
    with pytest.raises(RunError, match="compiled master loop cannot run this system: the adaptive algorithm"):
        Master(system, loop="compiled").run()


def test_without_the_library_the_python_loop_runs(built_fmus, monkeypatch):
    """No compiled loop (e.g. no C compiler at install): "auto" runs the Python loop, "compiled"
    says why it cannot, an unknown loop is refused by name."""
    monkeypatch.setattr(fixed_steps, "_LOADED", (None, "no _fixed_steps.so compiled from this fixed_steps.c"))
    system, _ = scenario_system("E1", built_fmus, stop=0.05)
    assert Master(system).run().stats["loop"] == "python"
    with pytest.raises(RunError, match="no _fixed_steps.so compiled from this fixed_steps.c"):
        Master(system, loop="compiled").run()
    with pytest.raises(ScenarioError, match="master loop 'fast'"):
        Master(system, loop="fast")
    monkeypatch.setenv("AFC_MASTER_LOOP", "python")
    assert Master(system).loop == "python"


def test_a_library_of_another_source_is_refused(tmp_path, monkeypatch):
    """A compiled loop whose digest is not this fixed_steps.c's (a stale build) is not loaded."""
    from airfoil_model.kernel_build import compile_kernels
    stale = tmp_path / "fixed_steps.c"
    stale.write_text(fixed_steps.SOURCE.read_text() + "\n/* an older revision */\n")
    try:
        lib = compile_kernels(tmp_path / fixed_steps.LIBRARY, stale)
    except RuntimeError as exc:
        pytest.skip(str(exc))
    monkeypatch.setattr(fixed_steps, "_candidates", lambda: iter([lib]))
    loaded, why = fixed_steps._load()
    assert loaded is None and "was compiled from another fixed_steps.c" in why


def test_the_install_compiled_the_loop():
    """The project's install compiled the loop from this source (the tests above run both loops)."""
    assert fixed_steps.library() is not None, fixed_steps.why_not()


@needs_compiled
def test_the_structures_match_the_library():
    """The ctypes structures have the sizes the library was compiled with (checked at load too)."""
    lib = fixed_steps.library()
    assert lib.afx_port_size() == ctypes.sizeof(fixed_steps.Port)
    assert lib.afx_read_size() == ctypes.sizeof(fixed_steps.Read)


@needs_compiled
def test_a_native_fmu_logging_from_its_own_thread_runs_in_both_loops(built_fmus, tmp_path):
    """A third-party FMU in plain C (a first-order lag, stepped exactly, logging from a worker
    thread at every step) feeding the body's lift: no deadlock, every message kept, the lag
    equal to u (1 - exp(-(t - t_u) / tau)) to rounding, both loops bit-identical."""
    import numpy as np

    from orchestrator.system import Component, Connection, System
    from tests.fmu_helpers import native_lag_fmu
    try:
        lag = native_lag_fmu(tmp_path)
    except RuntimeError as exc:
        pytest.skip(str(exc))
    tau, t_u, u = 0.05, 0.105, 0.4
    e1, _ = scenario_system("E1", built_fmus)
    body = next(c for c in e1.components if c.name == "body")
    body = Component("body", body.fmu, dict(body.parameters, CD=0.0, CM=0.0))
    system = System(components=[Component("lag", str(lag), {"tau": tau}), body],
                    connections=[Connection(("lag", "y"), ("body", "CL"))],
                    signals={("lag", "u"): Signal("step", {"time": t_u, "value": 0.0, "after": u})},
                    stop=3.0, step=0.01, record=[("lag", "steps"), ("body", "q")])
    out = _both(system)
    _assert_same(out)
    result = out["compiled"][0]
    t, y = np.array(result.times), result.column("lag.y")
    # The lag's input has no feedthrough: it is set at each step's start, so u acts from the
    # first step starting at or after t_u.
    t_on = t[np.searchsorted(t, t_u)]
    expected = np.where(t >= t_on, u * (1.0 - np.exp(-(t - t_on) / tau)), 0.0)
    np.testing.assert_allclose(y, expected, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(result.column("lag.steps"), np.arange(len(t)))
    master = Master(system, loop="compiled")
    master.run()
    logged = [m for _, m in master.instances["lag"].messages if "from a worker thread" in m]
    assert len(logged) == 300


@needs_compiled
def test_a_refused_input_stops_both_loops_alike(built_fmus):
    """A signal turning NaN at t = 0.05 s: the FMU refuses the value in fmi2SetReal; both loops
    stop there with the same message (instance, call, the FMU's reason) and results."""
    system, _ = scenario_system("A", built_fmus, stop=1.0)
    system.components[0].parameters.pop("delta")
    system.signals[("aero", "delta")] = lambda t: math.nan if t >= 0.05 else 0.0
    out = _both(system)
    _assert_same(out)
    result, message = out["compiled"]
    assert message.startswith("FMU aero: setReal returned error"), message
    assert result.times[-1] == pytest.approx(0.04)
