"""The FMI glue shared by the four FMUs: declared variables, status, state, errors.

An adapter subclasses :class:`ModelSlave`, lists its variables in
``VARIABLES`` and implements ``build()`` (make the model from the
parameters and inputs set so far and publish its initial outputs) and
``advance(t, h)`` (one communication step). No physics here: that is
``airfoil_model``.

Initialization Mode follows FMI 2.0: the binary calls ``initial_outputs()``
when a master reads an output after values were set, so every output read
there is the value computed from the parameters and inputs set so far (the
same the FMU reports after fmi2ExitInitializationMode).

The FMU's binary (``fmus/guard/fmi2_front.c``) enforces the FMI 2.0 state
machine and keeps the Real values, which this slave reads and writes in
place (``inputs()``, ``publish()``, ``values``); the Python bridge
(``fmus/guard/python_bridge.c``) calls the slave's methods. Model errors are
logged with the variable and value, and the Integer ``fmu_status`` (value
reference 0) is set: 1 for fmi2Discard (the step can be retried, e.g.
smaller), 2 for fmi2Error; the bridge reads it after every call. An
exception that escapes anyway becomes fmi2Error with its traceback logged.
"""
from __future__ import annotations

import functools
import math
import operator
import struct
from array import array
from dataclasses import dataclass

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Status
from pythonfmu.variables import Boolean, Integer, Real, String

from . import state_format

OK, DISCARD, ERROR = 0, 1, 2


def _reraise(exc):
    raise exc


class StepDiscard(Exception):
    """Raised by an adapter when a step should be reported as fmi2Discard."""


PARAMETERS = "parameters"  # in Var.initial_depends: every parameter of the FMU


@dataclass(frozen=True)
class Var:
    """One FMU variable: the only declaration of it.

    The modelDescription.xml (with its units, ranges and ModelStructure), the
    binary's variable table and the slave's accessors are all made from it.

    Parameters
    ----------
    name : str
        FMI name.
    vr : int
        Value reference (>= 1; 0 is ``fmu_status``): written here once and never reused, so a
        reordered declaration cannot change a system's wiring.
    kind : {"fixed", "input", "output"}
        Fixed parameter, input or output.
    type : {"Real", "Integer", "String", "Boolean"}
    start : object
        Start value (parameters and inputs) or value before initialization.
    unit, display_unit : str, optional
        SI unit and display unit (``deg`` for angles in ``rad``).
    description : str
    min, max : float, optional
        Physical range, written into modelDescription.xml (an Integer's is enforced).
    depends : tuple of str
        Outputs: the inputs this output depends on within a step (direct
        feedthrough: ModelStructure/Outputs); empty for none.
    initial_depends : tuple of str, optional
        Outputs: the inputs and parameters it is computed from in Initialization
        Mode (ModelStructure/InitialUnknowns); ``PARAMETERS`` stands for all
        parameters; None (default) for every input and parameter.
    optional : bool
        Inputs: leaving it at its start value is a meaningful use (still air for a gust),
        so a master need not connect it (an annotation of the ScalarVariable).
    structural : bool
        Integer parameters that size the FMI 3.0 FMU's arrays: there a structural parameter
        (``UInt64``, set in Configuration Mode); in FMI 2.0 a plain Integer parameter.
    dims : tuple of str
        FMI 3.0 array outputs (declared in an adapter's ``FMI3_VARIABLES``): the structural
        parameter giving the array's length (one dimension).
    follows : (str, int), optional
        A structural parameter that must equal another plus an offset (the FMU checks it); an
        annotation tells our master to set it so.
    """

    name: str
    vr: int
    kind: str
    type: str = "Real"
    start: object = 0.0
    unit: str | None = None
    display_unit: str | None = None
    description: str = ""
    min: float | None = None
    max: float | None = None
    depends: tuple[str, ...] = ()
    initial_depends: tuple[str, ...] | None = None
    optional: bool = False
    structural: bool = False
    dims: tuple[str, ...] = ()
    follows: tuple[str, int] | None = None

    def __post_init__(self):
        if isinstance(self.vr, bool) or not isinstance(self.vr, int) or not 1 <= self.vr < 100000:
            raise ValueError(f"variable {self.name}: value reference {self.vr!r} is not an integer in [1, 100000)")
        if self.kind not in ("fixed", "input", "output"):
            raise ValueError(f"variable {self.name}: kind {self.kind!r} is not fixed, input or output")
        if self.type not in ("Real", "Integer", "String", "Boolean"):
            raise ValueError(f"variable {self.name}: type {self.type!r} is not Real, Integer, String or Boolean")
        if self.kind != "output" and (self.depends or self.initial_depends is not None):
            raise ValueError(f"variable {self.name}: only outputs have dependencies")
        if self.optional and self.kind != "input":
            raise ValueError(f"variable {self.name}: only inputs are optional")
        if self.structural and (self.kind != "fixed" or self.type != "Integer"):
            raise ValueError(f"variable {self.name}: only Integer parameters are structural")
        if self.dims and (self.kind != "output" or self.type != "Real" or len(self.dims) != 1):
            raise ValueError(f"variable {self.name}: only Real outputs are arrays, of one dimension")

    @property
    def causality(self) -> str:
        """FMI causality: parameter, input or output."""
        return "parameter" if self.kind == "fixed" else self.kind

    @property
    def causality3(self) -> str:
        """FMI 3.0 causality: structuralParameter for the arrays' sizes, else as in FMI 2.0."""
        return "structuralParameter" if self.structural else self.causality

    @property
    def type3(self) -> str:
        """FMI 3.0 type: Float64, Int32 (UInt64 for a structural parameter), Boolean, String."""
        return "UInt64" if self.structural else {"Real": "Float64", "Integer": "Int32"}.get(self.type, self.type)

    @property
    def variability(self) -> str:
        """FMI variability: fixed for parameters, continuous for Real signals, else discrete."""
        return "fixed" if self.kind == "fixed" else "continuous" if self.type == "Real" else "discrete"

    @property
    def initial(self) -> str | None:
        """FMI initial: exact for parameters, calculated for outputs, none for inputs."""
        return {"fixed": "exact", "output": "calculated"}.get(self.kind)


def check_declarations(variables) -> None:
    """Refuse a declaration list with a name or value reference twice (ValueError naming it)."""
    seen_names, seen_vrs = {}, {}
    for v in variables:
        if v.name in seen_names or v.name == "fmu_status":
            raise ValueError(f"variable name {v.name!r} is declared twice")
        if v.vr in seen_vrs:
            raise ValueError(f"value reference {v.vr} is declared for both {seen_vrs[v.vr]} and {v.name}")
        seen_names[v.name], seen_vrs[v.vr] = v, v.name


def real_buffer_size(variables) -> int:
    """The Real values' buffer length: the largest value reference + 1 (0 is fmu_status)."""
    return max((v.vr for v in variables), default=0) + 1


def initial_dependencies(variables, v: Var) -> list[str]:
    """The names an output is computed from in Initialization Mode (see Var.initial_depends)."""
    params = [x.name for x in variables if x.kind == "fixed"]
    if v.initial_depends is None:
        return [x.name for x in variables if x.kind == "input"] + params
    out = []
    for name in v.initial_depends:
        out.extend(params if name == PARAMETERS else [name])
    return out


_TYPES = {"Real": Real, "Integer": Integer, "String": String, "Boolean": Boolean}
_CONVERT = {"Real": float, "Integer": int, "String": str, "Boolean": bool}


class Values:
    """Every variable's value by name: Reals in the shared buffer, the others in a dict."""

    __slots__ = ("real", "index", "other")

    def __init__(self, real, index: dict[str, int], other: dict):
        self.real, self.index, self.other = real, index, other

    def __getitem__(self, name):
        i = self.index.get(name)
        return self.other[name] if i is None else self.real[i]

    def __setitem__(self, name, value):
        i = self.index.get(name)
        if i is None:
            self.other[name] = value
        else:
            self.real[i] = value

    def __contains__(self, name):
        return name in self.index or name in self.other

    def update(self, values=(), **more):
        for name, value in dict(values, **more).items():
            self[name] = value


def _block(refs: list[int]) -> tuple[struct.Struct, int] | None:
    """Where the value references follow each other: their block of doubles and its byte offset
    in the Real buffer (one pack or unpack reads or writes them all); else None."""
    if refs and refs == list(range(refs[0], refs[0] + len(refs))):
        return struct.Struct(f"={len(refs)}d"), 8 * refs[0]
    return None


def _values_at(refs: list[int]):
    """A function of a buffer returning its values at ``refs`` (a tuple, however many)."""
    if len(refs) == 1:
        return lambda buffer: (buffer[refs[0]],)
    return operator.itemgetter(*refs) if refs else (lambda buffer: ())


def _reader(real, refs: list[int]):
    """A function of no arguments returning the values of ``refs`` in the Real buffer ``real`` (a tuple)."""
    block = _block(refs)
    if block:
        return functools.partial(block[0].unpack_from, real, block[1])
    refs = tuple(refs)
    return lambda: tuple(real[vr] for vr in refs)


def _writer(real, refs: list[int]):
    """A function setting the values of ``refs`` in the Real buffer ``real`` to its arguments, in order."""
    block = _block(refs)
    if block:
        return functools.partial(block[0].pack_into, real, block[1])
    refs = tuple(refs)

    def write(*values):
        for vr, value in zip(refs, values, strict=True):
            real[vr] = value
    return write


class ModelSlave(Fmi2Slave):
    """Base of the adapters (see the module docstring).

    The Real values live in ``real_buffer``, a writable memoryview of
    doubles indexed by value reference over memory that Python owns and the
    FMU binary shares (its fmi2GetReal/fmi2SetReal read and write it without
    entering Python); a slave made in Python without one gets its own.
    ``guid`` is the FMU's GUID, written into and checked in serialized states.
    ``inputs()`` returns the Real inputs in declaration order (SI units, a tuple).
    """

    VARIABLES: tuple[Var, ...] = ()
    FMI3_VARIABLES: tuple[Var, ...] = ()  # the FMI 3.0 FMU's own (its arrays and their sizes), after VARIABLES
    author = "airfoil-cosim"
    license = "MIT"

    def __init__(self, **kwargs):
        buffer = kwargs.pop("real_buffer", None)
        self.fmu_guid = str(kwargs.pop("guid", "") or "")  # names the FMU in serialized states
        super().__init__(**kwargs)
        check_declarations(self.VARIABLES)
        n = real_buffer_size(self.VARIABLES)
        if buffer is None:
            buffer = memoryview(array("d", bytes(8 * n)))
        if buffer.format != "d" or len(buffer) != n:
            raise ValueError(f"real_buffer holds {len(buffer)} values of format {buffer.format!r}, "
                             f"expected {n} doubles")
        self.fmu_status = OK
        self._real = buffer
        index = {v.name: v.vr for v in self.VARIABLES if v.type == "Real"}
        self.values = Values(buffer, index,
                             {v.name: _CONVERT[v.type](v.start) for v in self.VARIABLES if v.type != "Real"})
        for v in self.VARIABLES:
            if v.type == "Real":
                self.values[v.name] = float(v.start)
        self.model = None
        self.time = 0.0
        self.register_variable(Integer("fmu_status", causality=Fmi2Causality.local,
                                       variability=Fmi2Variability.discrete,
                                       description="0 ok, 1 last call discarded, 2 last call failed",
                                       getter=lambda: self.fmu_status, setter=None))
        for v in self.VARIABLES:
            self.register_variable(self._make(v))
        # The hot path: inputs() -> the Real inputs in declaration order (SI units, a tuple), one
        # read of the buffer; the outputs' positions by name (publish, output_writer).
        self.inputs = _reader(buffer, [v.vr for v in self.VARIABLES if v.type == "Real" and v.kind == "input"])
        self._out = {v.name: v.vr for v in self.VARIABLES if v.type == "Real" and v.kind == "output"}
        self._by_vr = {v.vr: v for v in self.VARIABLES}
        # What a state's values are compared with and checked against (_same_parameters, _check_values).
        fixed = [v.vr for v in self.VARIABLES if v.kind == "fixed" and v.type == "Real"]
        self._fixed = (_values_at(fixed), struct.Struct(f"<{len(fixed)}d").pack,
                       [v.name for v in self.VARIABLES if v.kind == "fixed" and v.type != "Real"])
        reals = {v.name: v.vr for v in self.VARIABLES if v.type == "Real"}
        self._checked = (reals, _values_at(list(reals.values())), [v for v in self.VARIABLES if v.type == "Integer"])

    def publish(self, **values: float) -> None:
        """Set Real outputs by name (SI units)."""
        real, out = self._real, self._out
        for name, value in values.items():
            real[out[name]] = value

    def output_writer(self, names):
        """A function setting the Real outputs ``names`` to its arguments, in order (SI units):
        the hot path's :meth:`publish`."""
        return _writer(self._real, [self._out[name] for name in names])

    def _make(self, v: Var):
        """The pythonfmu variable of a declaration, with its accessors."""
        name = v.name
        getter = lambda: self.values[name]
        setter = None if v.kind == "output" else (lambda value: self._set(name, v.type, value))
        return _TYPES[v.type](name, causality=Fmi2Causality[v.causality],
                              variability=Fmi2Variability[v.variability],
                              initial=Fmi2Initial[v.initial] if v.initial else None,
                              description=v.description or None, start=v.start, getter=getter, setter=setter)

    def _set(self, name, type_, value):
        self.values[name] = _CONVERT[type_](value)

    # The status flag speaks of the call that set it only: every call clears it.
    # Reals: the FMU binary reads and writes the buffer itself; these serve Python callers.
    def get_real(self, vrs):
        real, known = self._real, self.values.index.values()
        bad = [vr for vr in vrs if vr not in known]
        if bad:
            raise TypeError(f"value references {bad} are not Real variables")
        return [real[vr] for vr in vrs]

    def set_real(self, vrs, values):
        self.fmu_status = OK
        super().set_real(vrs, values)

    def set_integer(self, vrs, values):
        self.fmu_status = OK
        for vr, value in zip(vrs, values):  # an Integer sizes arrays and loops: its range is enforced
            v = self._by_vr.get(vr)
            if v is not None and ((v.min is not None and value < v.min) or (v.max is not None and value > v.max)):
                self.fail(f"parameter {v.name} = {value} is outside [{v.min}, {v.max}]")
                return
        super().set_integer(vrs, values)

    def set_boolean(self, vrs, values):
        self.fmu_status = OK
        super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        self.fmu_status = OK
        super().set_string(vrs, values)

    def enter_initialization_mode(self):
        self.fmu_status = OK

    def initial_outputs(self):
        """Make the model from the values set so far and publish its outputs (called by
        the binary in Initialization Mode, when an output is read after a change)."""
        self.model = None
        self._guarded("initialization", self._build_checked)

    def _build_checked(self):
        """build(), then the declared ranges (a model that fails them is dropped)."""
        self.build()
        try:
            self.check_ranges()
        except ValueError:
            self.model = None
            raise

    def check_ranges(self) -> None:
        """The declared range of every fixed Real parameter, checked after the model's own checks
        (they name a physical reason first): ValueError naming the first outside it."""
        for v in self.VARIABLES:
            if v.kind == "fixed" and v.type == "Real":
                x = self.values[v.name]
                if v.min is not None and x < v.min:
                    raise ValueError(f"parameter {v.name} = {x!r} is below its minimum {float(v.min)!r}")
                if v.max is not None and x > v.max:
                    raise ValueError(f"parameter {v.name} = {x!r} is above its maximum {float(v.max)!r}")

    # ----------------------------------------------------------- reporting
    def fail(self, message: str, status: int = ERROR) -> None:
        """Log a reason and set the status the binary will return."""
        self.fmu_status = max(self.fmu_status, status)
        self.log(message, Fmi2Status.error if status == ERROR else Fmi2Status.discard)

    def _guarded(self, what, fn, *args):
        """Run fn(*args); on failure log ``what`` and the reason, and set the status."""
        self.fmu_status = OK
        try:
            return fn(*args)
        except StepDiscard as exc:
            self.fail(f"{what}: {exc}", DISCARD)
        except (ValueError, ArithmeticError) as exc:  # AirfoilError is a ValueError
            self.fail(f"{what}: {exc}")
        except Exception as exc:  # noqa: BLE001 - a model bug: still a logged fmi2Error
            self.fail(f"{what}: internal error {type(exc).__name__}: {exc}")
        return None

    # ------------------------------------------------------------- FMI
    def setup_experiment(self, start_time, stop_time, tolerance):
        self.fmu_status = OK
        self.time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        if self.model is None:  # the binary refreshes first; this covers Python callers
            self.initial_outputs()

    def do_step(self, current_time, step_size):
        if self.model is None:
            self.fmu_status = ERROR
            self.log("doStep without a model: initialization failed", Fmi2Status.error)
            return False
        self.fmu_status = OK
        try:  # _guarded inlined: this is the hot path
            self.advance(current_time, step_size)
        except Exception as exc:  # noqa: BLE001 - sorted into discard or error there
            self._guarded(f"step at t = {current_time:g} s", _reraise, exc)
        if self.fmu_status == OK:
            self.time = current_time + step_size
            return True
        return False  # the binary reads fmu_status to tell discard from error

    # ---------------------------------------------------------- state
    def _get_fmu_state(self):
        return {"real": self._real.tobytes(), "other": dict(self.values.other), "time": self.time,
                "model": None if self.model is None else self.save_model()}

    def _set_fmu_state(self, state):
        self.fmu_status = OK
        self._guarded("set FMU state", self._adopt, state, True)

    def _adopt(self, state, apply: bool) -> None:
        """The state applied (``apply``) or only checked: every value passes the checks of a value
        set (finite Reals, Integers in their range); a model state with this instance's own
        parameters (a rollback) is restored into its model, else the state's parameters build a
        model first, as at initialization, with every parameter check, and its model state is
        restored into that. On any failure (raised) nothing of the instance has changed, nor when
        the state is only checked."""
        self._check_values(state)
        model = state["model"]
        if apply and model is not None and self.model is not None and self._same_parameters(state):
            self.restore_model(model)  # a rollback: the model's restore checks all before it changes anything
            self._take_values(state)
            return
        before = (self._real.tobytes(), dict(self.values.other), self.time, dict(self.__dict__),
                  None if self.model is None else (self.save_model(),))  # a build may reuse (and change) it
        try:
            self._take_values(state)
            self.model = None
            if model is not None:
                self._build_checked()
                self._real[:] = memoryview(state["real"]).cast("d")  # build published its own outputs
                self.restore_model(model)
        except BaseException:
            self._revert(before)
            raise
        if not apply:
            self._revert(before)

    def _take_values(self, state) -> None:
        self._real[:] = memoryview(state["real"]).cast("d")
        self.values.other.update(state["other"])
        self.time = state["time"]

    def _revert(self, before) -> None:
        real, other, time, attributes, saved = before
        self._real[:] = memoryview(real).cast("d")
        self.values.other.clear()
        self.values.other.update(other)
        self.time = time
        self.__dict__.clear()
        self.__dict__.update(attributes)
        if saved is not None:
            self.restore_model(saved[0])

    def _same_parameters(self, state) -> bool:
        """Whether the state's fixed parameters are this instance's (the Reals bit for bit)."""
        fixed_reals, pack, fixed_others = self._fixed
        if pack(*fixed_reals(memoryview(state["real"]).cast("d"))) != pack(*fixed_reals(self._real)):
            return False
        other, own = state["other"], self.values.other
        return all(other[name] == own[name] for name in fixed_others)

    def _check_values(self, state) -> None:
        """A state's values pass the checks of values set: Reals finite, Integers in their range."""
        real = memoryview(state["real"]).cast("d")
        reals, read, integers = self._checked
        if not all(map(math.isfinite, read(real))):
            name = next(n for n, vr in reals.items() if not math.isfinite(real[vr]))
            raise ValueError(f"the state's {name} = {real[reals[name]]!r} is not finite")
        for v in integers:
            x = state["other"][v.name]
            if not -2**31 <= x < 2**31 or (v.min is not None and x < v.min) or (v.max is not None and x > v.max):
                if v.min is not None and v.max is not None:
                    raise ValueError(f"the state's {v.name} = {x} is outside [{v.min:.0f}, {v.max:.0f}]")
                raise ValueError(f"the state's {v.name} = {x} is not a valid value")

    def _fmu_state_to_bytes(self, state) -> bytes:
        return state_format.dumps(state, self.fmu_guid)

    def _fmu_state_from_bytes(self, data: bytes):
        """A state read back from bytes, or None with the reason logged (see state_format): its
        format, then its values and model state as :meth:`_adopt` checks them (nothing changes)."""
        self.fmu_status = OK
        try:
            state = self._state_from_bytes(data)
            self._adopt(state, apply=False)
            return state
        except (ValueError, ArithmeticError) as exc:  # StateFormatError and AirfoilError are ValueErrors
            self.fail(f"deserialize FMU state: {exc}")
            return None

    def _state_from_bytes(self, data: bytes):
        """Only data of this FMU's own shape is a state."""
        state = state_format.loads(data, self.fmu_guid)
        if not isinstance(state, dict) or set(state) != {"real", "other", "time", "model"}:
            raise state_format.StateFormatError("the state does not hold real, other, time and model")
        real, other = state["real"], state["other"]
        if not isinstance(real, bytes) or len(real) != len(self._real) * 8:
            raise state_format.StateFormatError(
                f"the state holds {len(real) if isinstance(real, bytes) else '?'} bytes of Real values, "
                f"this FMU has {len(self._real) * 8}")
        if not isinstance(other, dict) or set(other) != set(self.values.other):
            raise state_format.StateFormatError("the state's non-Real variables are not this FMU's")
        for name, value in other.items():
            if type(value) is not type(self.values.other[name]):
                raise state_format.StateFormatError(
                    f"the state's {name} is {type(value).__name__}, not {type(self.values.other[name]).__name__}")
        if not isinstance(state["time"], float) or not math.isfinite(state["time"]):
            raise state_format.StateFormatError(f"the state's time {state['time']!r} is not a finite float")
        return state

    # ------------------------------------------------- for the adapters
    def build(self) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def advance(self, t: float, h: float) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def save_model(self):
        """A deep copy of the model's evolving state."""
        return self.model.get_state()

    def restore_model(self, saved) -> None:
        self.model.set_state(saved)

    def param(self, name: str, low: float | None = None, high: float | None = None,
              positive: bool = False) -> float:
        """A Real parameter, checked: finite, > 0 if asked, within [low, high]."""
        value = self.values[name]
        if not math.isfinite(value) or (positive and value <= 0) or \
                (low is not None and value < low) or (high is not None and value > high):
            rng = "> 0" if positive else f"in [{low}, {high}]"
            raise ValueError(f"parameter {name} = {value!r} must be finite and {rng}")
        return float(value)
