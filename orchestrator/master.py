"""The co-simulation master: fmpy FMU2Slave instances stepped together.

The master loads the FMUs, compiles the system's wiring (``wiring.py``: order, feeds,
recording layout) into the hot FMI calls, initializes, and steps to the end with the
system's algorithm (``algorithms.py``: Gauss–Seidel, Jacobi, adaptive, iterative), recording
every communication point into a :class:`~orchestrator.results.Result`. Fixed steps run in
the compiled loop (``fixed_steps.py``) where it loads, with the Python loop's results.

Signals (prescribed inputs) are evaluated at t + h for components with direct feedthrough
(their inputs are set for the end of the step) and at t for the others.
"""
from __future__ import annotations

import math
import time
from array import array
from ctypes import CFUNCTYPE, byref, c_bool, c_double, c_int, c_size_t, c_void_p, cast

from fmpy.fmi2 import fmi2Real, fmi2ValueReference

from . import fixed_steps
from . import fmu as fmulib
from .algorithms import ALGORITHMS, CouplingError, discarded
from .results import Result
from .system import ScenarioError, System, check
from .wiring import plan


class RunError(RuntimeError):
    """A run that stopped before its end; ``result`` holds what was computed. ``invalid``: the
    system was refused by its checks before anything ran (nothing to keep)."""

    def __init__(self, message: str, result, invalid: bool = False):
        super().__init__(message)
        self.result = result
        self.invalid = invalid


# fmi2GetReal/fmi2SetReal(component, vr[], nvr, value[]) and fmi2DoStep(component, t, h, noSetPrior);
# FMI 3.0's with nValues, and fmi3DoStep with its four results.
_ARRAY_CALL = CFUNCTYPE(c_int, c_void_p, c_void_p, c_size_t, c_void_p)
_STEP_CALL = CFUNCTYPE(c_int, c_void_p, c_double, c_double, c_int)
_ARRAY3_CALL = CFUNCTYPE(c_int, c_void_p, c_void_p, c_size_t, c_void_p, c_size_t)
_STEP3_CALL = CFUNCTYPE(c_int, c_void_p, c_double, c_double, c_bool, c_void_p, c_void_p, c_void_p, c_void_p)


class _Port:
    """One instance's hot FMI calls (fmpy's loaded functions) and preallocated value arrays.

    ``out`` holds the Real outputs read after each step (value references
    ``out_vr``); ``inp`` the inputs set before it.
    """

    def __init__(self, inst: fmulib.Instance, out_vrs: list[int], in_vrs: list[int]):
        dll = inst.slave.dll
        self.inst, self.name = inst, inst.name
        self.wall = 0.0  # seconds in doStep
        # The functions fmpy loaded, called through plain prototypes with prebuilt
        # arguments (about half of the per-call cost of fmpy's checked ones).
        self.c = c_void_p(inst.slave.component)
        self.fmi3 = int(inst.fmi3)
        calls = (dll.fmi3SetFloat64, dll.fmi3DoStep, dll.fmi3GetFloat64) if self.fmi3 else \
            (dll.fmi2SetReal, dll.fmi2DoStep, dll.fmi2GetReal)
        self.functions = tuple(cast(f, c_void_p).value for f in calls)
        if self.fmi3:  # the FMI 2.0 calls' shapes: one value per scalar, the step's results dropped
            set3, get3, step3 = (_ARRAY3_CALL(self.functions[0]), _ARRAY3_CALL(self.functions[2]),
                                 _STEP3_CALL(self.functions[1]))
            self._results = (c_bool(), c_bool(), c_bool(), c_double())
            results = tuple(byref(r) for r in self._results)
            self.set = lambda c, vr, n, v: set3(c, vr, n, v, n)
            self.get = lambda c, vr, n, v: get3(c, vr, n, v, n)
            self.step = lambda c, t, h, no_prior: step3(c, t, h, no_prior, *results)
        else:
            self.set, self.get = _ARRAY_CALL(self.functions[0]), _ARRAY_CALL(self.functions[2])
            self.step = _STEP_CALL(self.functions[1])
        self.n_out, self.n_in = len(out_vrs), len(in_vrs)
        self.out_vr = (fmi2ValueReference * self.n_out)(*out_vrs)
        self.out = (fmi2Real * self.n_out)()
        self.in_vr = (fmi2ValueReference * self.n_in)(*in_vrs)
        self.inp = (fmi2Real * self.n_in)()
        self.copies: list = []  # (input position, source output array, source position)
        self.signals: list = []  # (input position, signal, has feedthrough)


class Master:
    """Run a :class:`~orchestrator.system.System` (FMU paths in ``Component.fmu``).

    Parameters
    ----------
    system : System
        What to run.
    loop : {"auto", "compiled", "python"}, optional
        Who takes fixed macro steps (Gauss–Seidel, Jacobi): the compiled loop
        (:mod:`orchestrator.fixed_steps`; "auto": where it loads) or the Python loop; the
        results are the same. The adaptive and iterative algorithms always step from Python.
        Default: ``AFC_MASTER_LOOP``, else "auto".
    record_interval : float, optional
        Record the start, the first point at or after each multiple of this interval [s] from
        the start, and the last point (0, the default: every communication point); the steps
        are those of the full run.
    """

    LOOPS = ("auto", "compiled", "python")

    def __init__(self, system: System, loop: str | None = None, record_interval: float = 0.0):
        if not (math.isfinite(record_interval) and record_interval >= 0):
            raise ScenarioError(f"record interval {record_interval!r}: must be finite and >= 0 (seconds)")
        self.record_interval = float(record_interval)
        self.system = system
        self.loop = loop or fixed_steps.default_loop()
        if self.loop not in self.LOOPS:
            raise ScenarioError(f"master loop {self.loop!r}: must be one of {', '.join(self.LOOPS)}")
        self.instances: dict[str, fmulib.Instance] = {}
        self._stop = c_int(0)  # read by the compiled loop after every step

    @property
    def interrupted(self) -> bool:
        """Set (e.g. by a SIGINT handler) to stop after the current step."""
        return bool(self._stop.value)

    @interrupted.setter
    def interrupted(self, value: bool) -> None:
        self._stop.value = int(bool(value))

    # ------------------------------------------------------------------ setup
    def _load(self):
        for c in self.system.components:
            if c.name in self.instances:
                raise ScenarioError(f"duplicate component name: {c.name}")
            self.instances[c.name] = fmulib.load(c.fmu, c.name)
        check(self.system, {n: i.variables for n, i in self.instances.items()})
        # FMI 3.0: the structural parameters in Configuration Mode (the arrays' sizes follow)
        self._parameters = {c.name: self.instances[c.name].configure(c.parameters) for c in self.system.components}
        self.wiring = plan(self.system, {n: i.variables for n, i in self.instances.items()},
                           {n: i.feedthrough_inputs for n, i in self.instances.items()})
        self.order, self.record = self.wiring.order, self.wiring.record
        self.algorithm = ALGORITHMS[self.system.algorithm](self)
        # An algorithm that rolls back may set FMU states before the current point.
        self._no_prior = 0 if self.algorithm.rolls_back else 1
        self._make_ports()
        self._make_recording()

    def _make_ports(self):
        """The hot path: per instance one getReal of its Real outputs that are recorded
        or connected into a preallocated array (the cache that feeds and records
        read), one setReal of its connected inputs and signals, and doStep, all
        called through fmpy's loaded functions without per-call allocation."""
        w = self.wiring
        self._ports = {n: _Port(self.instances[n], p.out_vrs, p.in_vrs) for n, p in w.ports.items()}
        for n, port in self._ports.items():
            port.copies = [(k, self._ports[src].out, j) for k, src, j in w.ports[n].copies]
            port.signals = w.ports[n].signals
        self._seq = [self._ports[n] for n in self.order]
        # The coupling variables (connected Real outputs), for the adaptive step's error and
        # the iterative step's fixed point.
        sources = list(dict.fromkeys(c.src for c in self.system.connections))
        self.coupling_names = [f"{comp}.{var}" for comp, var in sources]
        self._coupling = [(self._ports[comp].out, w.ports[comp].out_position(self.instances[comp].variables[var].vr))
                          for comp, var in sources]

    def _make_recording(self):
        """Each point stores the raw bytes of the arrays the wiring's layout names, then any
        value read one by one; the result's columns index that raw row."""
        ports = self._ports
        self._rec_bufs = [memoryview(ports[n].out if kind == "out" else ports[n].inp).cast("B")
                          for kind, n in self.wiring.layout]
        self._reads, self._columns, self._width = self.wiring.reads, self.wiring.columns, self.wiring.width

    def _refresh(self, port: _Port) -> None:
        """Read the port's outputs into its cache array."""
        if port.n_out:
            status = port.get(port.c, port.out_vr, port.n_out, port.out)
            if status > 1:
                self._call_failed(port, "getReal", status)

    def _call_failed(self, port: _Port, call: str, status: int, t: float | None = None):
        raise fmulib.FMUCallError(port.name, call, status, t, [m for _, m in port.inst.messages])

    # -------------------------------------------------------------- exchange
    def _feed(self, port: _Port, t_signal_nf: float, t_signal_ft: float) -> None:
        """Set the port's inputs: connected outputs from the cache, signals at their time."""
        if not port.n_in:
            return
        inp = port.inp
        for k, src, j in port.copies:
            inp[k] = src[j]
        for k, signal, ft in port.signals:
            inp[k] = signal(t_signal_ft if ft else t_signal_nf)
        status = port.set(port.c, port.in_vr, port.n_in, inp)
        if status > 1:
            self._call_failed(port, "setReal", status)

    def _record(self, values: array) -> None:
        """Append the raw row of the current point to ``values``."""
        for buf in self._rec_bufs:
            values.frombytes(buf)
        for comp, v in self._reads:
            inst = self.instances[comp]
            if v.size != 1:  # an FMI 3.0 array: all its values
                values.extend(inst.call("get", inst.slave.getReal, [v.vr], v.size))
                continue
            getter = inst.slave.getReal if v.type == "Real" else inst.slave.getInteger
            values.append(float(inst.call("get", getter, [v.vr])[0]))

    # --------------------------------------------------------------- stepping
    def step_all(self, t: float, h: float, jacobi: bool, signals_at_end: bool = False) -> str | None:
        """One macro step from t of every FMU; the name of the first that discarded, or None.

        ``jacobi``: every input is set from the cached outputs before any FMU steps (signals at
        t, or like Gauss–Seidel with ``signals_at_end``); else each FMU's inputs are set just
        before it steps, from the latest outputs.
        """
        if jacobi:
            for port in self._seq:
                self._feed(port, t, t + h if signals_at_end else t)
        failed = None
        clock = time.perf_counter
        no_prior = self._no_prior
        for port in self._seq:
            if not jacobi:
                self._feed(port, t, t + h)
            t0 = clock()
            status = port.step(port.c, t, h, no_prior)
            port.wall += clock() - t0
            if status > 1:
                if status == 2:
                    failed = failed or port.name
                    continue
                self._call_failed(port, "doStep", status, t)
            self._refresh(port)
        return failed

    def save(self):
        states = {n: i.call("getFMUstate", i.slave.getFMUstate) for n, i in self.instances.items()}
        return states, {n: list(p.out) for n, p in self._ports.items()}

    def restore(self, saved):
        states, cache = saved
        for n, s in states.items():
            inst = self.instances[n]
            inst.call("setFMUstate", inst.slave.setFMUstate, s)
        for n, values in cache.items():
            self._ports[n].out[:] = values

    def free(self, saved):
        for n, s in saved[0].items():
            inst = self.instances[n]
            inst.call("freeFMUstate", inst.slave.freeFMUstate, s)

    def coupling_outputs(self):
        """The coupling variables: the connected outputs (Real), from the cache."""
        return [out[j] for out, j in self._coupling]

    def set_coupling_outputs(self, values) -> None:
        """Overwrite the cached coupling outputs (what the next Jacobi exchange feeds)."""
        for (out, j), value in zip(self._coupling, values):
            out[j] = value

    # -------------------------------------------------------------------- run
    def run(self, progress=None) -> Result:
        """Initialize and step to ``system.stop``; raises RunError (with the partial result)."""
        sysm = self.system
        wall0 = time.perf_counter()
        result = Result(names=[])
        stats = {"accepted": 0, "rejected": 0, "min_step": math.inf, "max_step": 0.0}
        try:
            self._load()
            result.names = list(self.wiring.names)
            self._initialize()
            result.width, result.columns = self._width, self._columns
            self._record(result.values)
            result.times.append(sysm.start)
            t, h = sysm.start, sysm.step
            loop = self._compiled_loop()
            stats["loop"] = "python" if loop is None else "compiled"
            loop0, cpu0 = time.perf_counter(), time.process_time()
            stats["step_time"] = stats["step_cpu_time"] = 0.0
            try:
                if loop is None:
                    self._steps_python(t, h, result, stats, progress)
                else:
                    self._steps_compiled(loop, t, h, result, stats, progress)
            finally:
                stats["step_time"] = time.perf_counter() - loop0  # wall clock [s]
                stats["step_cpu_time"] = time.process_time() - cpu0  # the process's CPU time [s]
                stats["rejected"] = getattr(self.algorithm, "rejected", 0)
                stats.update(self.algorithm.statistics() if hasattr(self.algorithm, "statistics") else {})
        except (fmulib.FMUCallError, ScenarioError, CouplingError) as exc:
            result.failure = str(exc)
            self._finish(result, stats, wall0)
            raise RunError(str(exc), result, isinstance(exc, ScenarioError) and not result.times) from None
        except KeyboardInterrupt:
            result.failure = f"interrupted at t = {result.times[-1] if result.times else sysm.start:g} s"
            self._finish(result, stats, wall0)
            raise RunError(result.failure, result) from None
        self._finish(result, stats, wall0)
        return result

    def _recorded(self, start: float, t_end: float):
        """Whether a point at t (the steps' ends, in order) is recorded (see ``record_interval``)."""
        interval = self.record_interval
        if interval <= 0:
            return lambda t: True
        state = {"next": start + interval}

        def due(t: float) -> bool:
            if t >= t_end or t >= state["next"] - 1e-9 * interval:
                while state["next"] <= t + 1e-9 * interval:
                    state["next"] += interval
                return True
            return False
        return due

    def _t_end(self) -> float:
        """Steps are taken while t is below this (the stop less its rounding) [s]."""
        stop = self.system.stop
        return stop - 1e-12 * max(1.0, abs(stop))

    def _steps_python(self, t, h, result, stats, progress) -> None:
        """Step to the stop with the algorithm, recording every point."""
        stop, t_end = self.system.stop, self._t_end()
        advance, start = self.algorithm.advance, self.system.start
        times, values, record = result.times, result.values, self._record
        due = self._recorded(start, t_end)
        while t < t_end:
            h_taken, h = advance(t, min(h, stop - t))
            t += h_taken
            stats["accepted"] += 1
            if h_taken < stats["min_step"]:
                stats["min_step"] = h_taken
            if h_taken > stats["max_step"]:
                stats["max_step"] = h_taken
            if due(t):
                record(values)
                times.append(t)
            if progress:
                progress(t, start, stop)
            if self.interrupted:
                raise KeyboardInterrupt

    def _compiled_loop(self) -> fixed_steps.FixedSteps | None:
        """The compiled loop for this run, or None where the Python loop steps (see ``loop``)."""
        if self.loop == "python":
            return None
        if not getattr(self.algorithm, "fixed_step", False):
            why = f"the {self.algorithm.name} algorithm does not take fixed steps"
        else:
            why = fixed_steps.why_not()
        if why:
            if self.loop == "compiled":
                raise ScenarioError(f"the compiled master loop cannot run this system: {why}")
            return None
        recorded = [self._ports[n].out if kind == "out" else self._ports[n].inp for kind, n in self.wiring.layout]
        reads = [(self.order.index(c), self.instances[c].slave, v.vr, v.type == "Integer", v.size)
                 for c, v in self._reads]
        return fixed_steps.FixedSteps(self._seq, recorded, reads, self.algorithm.jacobi, self._no_prior, self._stop)

    def _steps_compiled(self, loop: fixed_steps.FixedSteps, t, h, result, stats, progress) -> None:
        """:meth:`_steps_python` for a fixed-step algorithm, many steps per call of the compiled
        loop (as many as take about ``fixed_steps.CHUNK_SECONDS``, at most ``fixed_steps.CHUNK``):
        the same steps, FMI calls, records and errors."""
        stop, t_end, start = self.system.stop, self._t_end(), self.system.start
        times, values, clock = result.times, result.values, time.perf_counter
        due = self._recorded(start, t_end)
        chunk = 1  # the first call measures a step
        while t < t_end:
            starts, sizes, ends = array("d"), array("d"), array("d")
            while t < t_end and len(starts) < chunk:  # the steps _steps_python takes
                h = min(h, stop - t)
                starts.append(t)
                sizes.append(h)
                t += h
                ends.append(t)
            signal_values, signal_error = loop.signal_values(starts, sizes)
            t0 = clock()
            done, failure, rows = loop.run(starts, sizes, signal_values)
            per_step = (clock() - t0) / max(done, 1)
            chunk = max(1, min(fixed_steps.CHUNK, int(fixed_steps.CHUNK_SECONDS / max(per_step, 1e-9))))
            if self.record_interval > 0:  # the chunk's rows at the points recorded
                keep = [k for k in range(done) if due(ends[k])]
                width = len(rows) // max(done, 1)
                values.frombytes(b"".join(rows[k * width:(k + 1) * width] for k in keep))
                times.extend(ends[k] for k in keep)
            else:
                values.frombytes(rows)
                times.extend(ends[:done])
            if done:
                stats["accepted"] += done
                stats["min_step"] = min(stats["min_step"], *sizes[:done])
                stats["max_step"] = max(stats["max_step"], *sizes[:done])
            if failure:
                port, call, status = failure
                if call == "doStep" and status == 2:
                    raise discarded(self, port.name, starts[done])
                self._call_failed(port, call, status, starts[done] if call == "doStep" else None)
            if signal_error:
                raise signal_error
            if progress and done:
                progress(times[-1], start, stop)
            if self.interrupted:
                raise KeyboardInterrupt

    def _finish(self, result, stats, wall0):
        stats["wall_time"] = time.perf_counter() - wall0
        for n, port in getattr(self, "_ports", {}).items():
            self.instances[n].wall_time += port.wall
            port.wall = 0.0
        stats["wall_time_per_fmu"] = {n: i.wall_time for n, i in self.instances.items()}
        if stats["min_step"] == math.inf:
            stats["min_step"] = None
        result.stats = stats
        s = self.system
        result.settings = {"start": s.start, "stop": s.stop, "step": s.step, "algorithm": s.algorithm,
                           "tolerance": s.tolerance, "max_iterations": s.max_iterations,
                           "order": getattr(self, "order", []),
                           "components": {c.name: {"fmu": c.fmu, "parameters": c.parameters}
                                          for c in s.components},
                           "connections": [str(c) for c in s.connections]}
        for inst in self.instances.values():
            try:
                inst.slave.terminate()
            except Exception:  # noqa: BLE001 - already failed: terminate is best effort
                pass
            try:
                inst.slave.freeInstance()
            except Exception:  # noqa: BLE001 - already failed: freeing is best effort
                pass

    def _initialize(self):
        s = self.system
        for c in s.components:
            inst = self.instances[c.name]
            inst.call("setupExperiment", inst.slave.setupExperiment, None, s.start, None)
        for c in s.components:
            inst = self.instances[c.name]
            inst.call("enterInitializationMode", inst.slave.enterInitializationMode)
            if self._parameters[c.name]:
                inst.set_values(self._parameters[c.name])
        # Exit initialization in dependency order, each after its inputs are fed, so the
        # first communication point is consistent; then one full exchange.
        for n in self.order:
            self._refresh(self._ports[n])  # outputs known in initialization mode (e.g. a body's initial state)
        for n in self.order:
            for src in self.wiring.sources[n]:
                self._refresh(self._ports[src])
            self._feed(self._ports[n], s.start, s.start)
            inst = self.instances[n]
            inst.call("exitInitializationMode", inst.slave.exitInitializationMode, time=s.start)
            self._refresh(self._ports[n])
        for n in self.order:
            self._feed(self._ports[n], s.start, s.start)
