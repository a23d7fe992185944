"""The master's fixed-step loop compiled (``fixed_steps.c``): its contract and its loader.

``afx_run`` takes macro steps of Gauss–Seidel or Jacobi for a list of instances: per step
the same FMI calls in the same order as :meth:`Master.step_all
<orchestrator.master.Master.step_all>` (fmi2SetReal of the inputs from the cached outputs
and the signals, fmi2DoStep, fmi2GetReal of the outputs), then the raw row that
``Master._record`` appends. The caller gives the steps (start times and sizes, chosen as
the Python loop chooses them) and the signals' values at each step; the call stops after
a step that fails (naming the instance, the call and its status) or during which the stop
flag was set. :class:`FixedSteps` binds a master's ports to it.

The FMU calls run with the GIL released (ctypes), as they do from the Python loop: an FMU
that enters Python, or logs from a thread of its own, takes the GIL itself.

Where it comes from: the library is compiled when the project is installed (``setup.py``);
it is used only if it was compiled from exactly the ``fixed_steps.c`` beside this module
(the digest it carries). Without it the master runs its Python loop, with the same results;
``AFC_MASTER_LOOP=python`` in the environment makes that loop the default.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
from array import array
from pathlib import Path

SOURCE = Path(__file__).with_name("fixed_steps.c")
LIBRARY = "_fixed_steps.so"
CALLS = ("setReal", "doStep", "getReal", "get")  # the outcome's call, by its code in fixed_steps.c
CHUNK = 256  # the most steps per call (its rows are preallocated)
CHUNK_SECONDS = 0.05  # fewer where steps are slow: the progress report (and Ctrl-C) is seen this often
_P = ctypes.c_void_p


class Port(ctypes.Structure):
    """``afx_port``: one instance's FMI functions, value arrays and input sources."""

    _fields_ = [("component", _P), ("set", _P), ("step", _P), ("get", _P),
                ("in_vr", _P), ("inp", _P), ("n_in", ctypes.c_size_t),
                ("out_vr", _P), ("out", _P), ("n_out", ctypes.c_size_t),
                ("n_copies", ctypes.c_size_t), ("copy_to", _P), ("copy_from", _P), ("copy_at", _P),
                ("n_signals", ctypes.c_size_t), ("signal_to", _P), ("signal_slot", ctypes.c_size_t),
                ("wall", ctypes.c_double), ("fmi3", ctypes.c_int)]


class Outcome(ctypes.Structure):
    """``afx_outcome``: the failed step's instance (-1: none), call and status."""

    _fields_ = [("port", ctypes.c_long), ("call", ctypes.c_int), ("status", ctypes.c_int)]


class Read(ctypes.Structure):
    """``afx_read``: a recorded value read on its own, with fmi2GetReal or (if set) fmi2GetInteger."""

    _fields_ = [("component", _P), ("get_real", _P), ("get_integer", _P), ("vr", ctypes.c_uint),
                ("port", ctypes.c_long), ("fmi3", ctypes.c_int), ("count", ctypes.c_size_t)]


def _digest(source: Path) -> str:
    """The digest the build writes into the library (airfoil_model.kernel_build.source_digest)."""
    return hashlib.sha256(source.read_bytes()).hexdigest()[:16]


def _candidates():
    """Beside this module (an installed package); for a checkout, in the installed distribution."""
    yield Path(__file__).with_name(LIBRARY)
    from importlib.metadata import distributions
    for dist in distributions(name="airfoil-cosim"):
        yield Path(dist.locate_file(f"orchestrator/{LIBRARY}"))


def _load():
    """The library compiled from this very source, or None (and why not)."""
    if not SOURCE.is_file():
        return None, f"{SOURCE.name} is not beside {Path(__file__).name}"
    digest = _digest(SOURCE).encode()
    reason = f"no {LIBRARY} compiled from this {SOURCE.name}"
    for path in _candidates():
        if not path.is_file():
            continue
        try:
            lib = ctypes.CDLL(str(path))
        except OSError as exc:
            reason = f"{path}: {exc}"
            continue
        lib.afx_source_digest.restype = ctypes.c_char_p
        lib.afx_port_size.restype = lib.afx_outcome_size.restype = lib.afx_read_size.restype = ctypes.c_size_t
        if lib.afx_source_digest() != digest:
            reason = f"{path} was compiled from another {SOURCE.name}"
            continue
        if (lib.afx_port_size(), lib.afx_outcome_size(), lib.afx_read_size()) != tuple(
                ctypes.sizeof(s) for s in (Port, Outcome, Read)):
            reason = f"{path}: its layout differs from {Path(__file__).name}'s"
            continue
        lib.afx_run.restype = ctypes.c_size_t
        lib.afx_run.argtypes = [_P, ctypes.c_size_t, ctypes.c_int, ctypes.c_int, ctypes.c_size_t, _P, _P, _P,
                                ctypes.c_size_t, ctypes.c_size_t, _P, _P, _P, ctypes.c_size_t, _P,
                                ctypes.c_size_t, _P, _P]
        return lib, ""
    return None, reason


_LOADED: tuple | None = None  # (library or None, why not), on first use


def library():
    """The loaded library, or None."""
    global _LOADED
    if _LOADED is None:
        _LOADED = _load()
    return _LOADED[0]


def why_not() -> str:
    """Why the library did not load ('' if it did)."""
    library()
    return _LOADED[1]


def default_loop() -> str:
    """The master's loop unless asked otherwise: ``AFC_MASTER_LOOP`` (auto | compiled | python)."""
    return os.environ.get("AFC_MASTER_LOOP", "auto")


def _array(ctype, values):
    return (ctype * max(1, len(values)))(*values)


class FixedSteps:
    """A master's ports (in stepping order) bound to ``afx_run``.

    Parameters
    ----------
    ports : list of orchestrator.master._Port
        The instances in stepping order, with their FMI functions, arrays, copies and signals.
    recorded : list of ctypes arrays
        The arrays whose values make a recorded row, in order (the wiring's layout).
    reads : list of (int, orchestrator.fmu slave, int, bool, int)
        The values then read one by one: the port's position in ``ports``, its instance, the
        value reference, whether it is an Integer (else a Real), and its values (an FMI 3.0
        array's length, else 1).
    jacobi : bool
        Every instance's inputs are set before any steps (else each just before it steps).
    no_set_prior : int
        fmi2DoStep's noSetFMUStatePriorToCurrentPoint.
    stop : ctypes.c_int
        Nonzero: stop after the current step.
    """

    def __init__(self, ports, recorded, reads, jacobi: bool, no_set_prior: int, stop: ctypes.c_int):
        self._lib = library()
        self._keep = []  # the arrays the structures point into
        self.ports = list(ports)
        self._structs = (Port * len(self.ports))()
        self.signals = []  # (signal, evaluated at the step's end) per slot, in slot order
        for s, port in zip(self._structs, self.ports):
            s.component, (s.set, s.step, s.get), s.fmi3 = port.c.value, port.functions, port.fmi3
            s.in_vr, s.inp, s.n_in = ctypes.addressof(port.in_vr), ctypes.addressof(port.inp), port.n_in
            s.out_vr, s.out, s.n_out = ctypes.addressof(port.out_vr), ctypes.addressof(port.out), port.n_out
            copy_to = _array(ctypes.c_size_t, [k for k, _, _ in port.copies])
            copy_from = _array(_P, [ctypes.addressof(src) for _, src, _ in port.copies])
            copy_at = _array(ctypes.c_size_t, [j for _, _, j in port.copies])
            signal_to = _array(ctypes.c_size_t, [k for k, _, _ in port.signals])
            self._keep += [copy_to, copy_from, copy_at, signal_to]
            s.n_copies, s.copy_to, s.copy_from, s.copy_at = (len(port.copies), ctypes.addressof(copy_to),
                                                             ctypes.addressof(copy_from), ctypes.addressof(copy_at))
            s.n_signals, s.signal_to, s.signal_slot = len(port.signals), ctypes.addressof(signal_to), len(self.signals)
            self.signals += [(signal, ft and not jacobi) for _, signal, ft in port.signals]
        self._rec_from = _array(_P, [ctypes.addressof(a) for a in recorded])
        self._rec_size = _array(ctypes.c_size_t, [len(a) for a in recorded])
        self._reads = (Read * max(1, len(reads)))()
        for r, (position, slave, vr, integer, count) in zip(self._reads, reads):
            r.component, r.vr, r.port, r.count = slave.component, vr, position, count
            r.fmi3 = int(getattr(slave, "fmi3", False))
            get_real, get_integer = ("fmi3GetFloat64", "fmi3GetInt32") if r.fmi3 else ("fmi2GetReal", "fmi2GetInteger")
            r.get_real = ctypes.cast(getattr(slave.dll, get_real), _P).value
            r.get_integer = ctypes.cast(getattr(slave.dll, get_integer), _P).value if integer else None
        self.width = sum(len(a) for a in recorded) + sum(count for *_, count in reads)
        self._n_rec, self._n_reads = len(recorded), len(reads)
        self._rows = (ctypes.c_double * max(1, CHUNK * self.width))()
        self._jacobi, self._no_prior = int(jacobi), no_set_prior
        self._stop = stop
        self._outcome = Outcome()
        self._no_signals = array("d", [0.0])  # never a null pointer, even when nothing is read from it

    def signal_values(self, starts, sizes) -> tuple[array, Exception | None]:
        """Every slot's value at each step (at its start, or its end where the signal feeds a
        direct feedthrough in Gauss–Seidel), and the error of the first that raised, or None
        (``starts`` and ``sizes`` are then shortened to the steps before it)."""
        values = array("d")
        if not self.signals:
            return values, None
        for k, (t, h) in enumerate(zip(starts, sizes)):
            try:
                row = [signal(t + h if at_end else t) for signal, at_end in self.signals]
                values.extend(row)
            except Exception as exc:  # noqa: BLE001 - the steps before it run, then it is raised
                del starts[k:], sizes[k:]
                return values, exc
        return values, None

    def run(self, starts: array, sizes: array, signal_values: array) -> tuple[int, tuple | None, memoryview]:
        """Take the steps (``starts``, ``sizes`` [s], arrays of doubles); returns the steps taken,
        the failure (the port, the call's name, its status) or None, and the raw rows of the steps taken."""
        if not starts:
            return 0, None, memoryview(b"")
        o = self._outcome
        done = self._lib.afx_run(self._structs, len(self.ports), self._jacobi, self._no_prior, len(starts),
                                 starts.buffer_info()[0], sizes.buffer_info()[0],
                                 (signal_values or self._no_signals).buffer_info()[0], len(self.signals),
                                 self._n_rec, self._rec_from, self._rec_size, self._reads, self._n_reads, self._rows,
                                 self.width, ctypes.byref(self._stop), ctypes.byref(o))
        for port, s in zip(self.ports, self._structs):
            port.wall += s.wall
            s.wall = 0.0
        failure = None if o.port < 0 else (self.ports[o.port], CALLS[o.call], o.status)
        return done, failure, memoryview(self._rows).cast("B")[: done * self.width * 8]
