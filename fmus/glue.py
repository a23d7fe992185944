"""The FMI glue shared by the three FMUs: declared variables, status, state, errors.

An adapter subclasses :class:`ModelSlave`, lists its variables in
``VARIABLES`` and implements ``build()`` (make the model from the
parameters, at the end of initialization) and ``advance(t, h)`` (one
communication step). No physics here: that is ``airfoil_model``.

Errors never raise into pythonfmu (which would turn them into fmi2Fatal and
destroy the instance). They are logged with the variable and value, and the
Integer variable ``fmu_status`` (value reference 0) is set: 1 for
fmi2Discard (the step can be retried, e.g. smaller), 2 for fmi2Error. The
FMU's binary (``fmus/guard/fmi2_guard.c``) reads it after each call and
returns that status; it also enforces the FMI 2.0 state machine.
"""
from __future__ import annotations

import math
import pickle
from dataclasses import dataclass

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Status
from pythonfmu.variables import Boolean, Integer, Real, String

OK, DISCARD, ERROR = 0, 1, 2


def _text(what) -> str:
    return what() if callable(what) else what


class StepDiscard(Exception):
    """Raised by an adapter when a step should be reported as fmi2Discard."""


@dataclass(frozen=True)
class Var:
    """One FMU variable.

    Parameters
    ----------
    name : str
        FMI name.
    kind : {"fixed", "tunable", "input", "output"}
        Fixed or tunable parameter, input or output.
    type : {"Real", "Integer", "String", "Boolean"}
    start : object
        Start value (parameters and inputs) or value before initialization.
    unit, display_unit : str, optional
        SI unit and display unit (``deg`` for angles in ``rad``).
    description : str
    min, max : float, optional
        Physical range, written into modelDescription.xml.
    """

    name: str
    kind: str
    type: str = "Real"
    start: object = 0.0
    unit: str | None = None
    display_unit: str | None = None
    description: str = ""
    min: float | None = None
    max: float | None = None


_TYPES = {"Real": Real, "Integer": Integer, "String": String, "Boolean": Boolean}
_CONVERT = {"Real": float, "Integer": int, "String": str, "Boolean": bool}


class ModelSlave(Fmi2Slave):
    """Base of the adapters (see the module docstring)."""

    VARIABLES: tuple[Var, ...] = ()
    author = "airfoil-cosim"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fmu_status = OK
        self.values = {v.name: _CONVERT[v.type](v.start) for v in self.VARIABLES}
        self.model = None
        self.time = 0.0
        self.register_variable(Integer("fmu_status", causality=Fmi2Causality.local,
                                       variability=Fmi2Variability.discrete,
                                       description="0 ok, 1 last call discarded, 2 last call failed",
                                       getter=lambda: self.fmu_status, setter=None))
        for v in self.VARIABLES:
            self.register_variable(self._make(v))
        # Fast paths for the hot calls (value reference -> name), Real only.
        self._real_out = {vr + 1: v.name for vr, v in enumerate(self.VARIABLES) if v.type == "Real"}
        self._real_in = {vr + 1: v.name for vr, v in enumerate(self.VARIABLES)
                         if v.type == "Real" and v.kind != "output"}

    def _make(self, v: Var):
        causality = {"fixed": Fmi2Causality.parameter, "tunable": Fmi2Causality.parameter,
                     "input": Fmi2Causality.input, "output": Fmi2Causality.output}[v.kind]
        if v.kind == "fixed":
            variability = Fmi2Variability.fixed
        elif v.kind == "tunable":
            variability = Fmi2Variability.tunable
        elif v.type == "Real":
            variability = Fmi2Variability.continuous
        else:
            variability = Fmi2Variability.discrete
        initial = Fmi2Initial.calculated if v.kind == "output" else Fmi2Initial.exact
        if v.kind == "input":
            initial = None
        name = v.name
        getter = lambda: self.values[name]
        setter = None if v.kind == "output" else (lambda value: self._set(name, v.type, value))
        return _TYPES[v.type](name, causality=causality, variability=variability, initial=initial,
                              description=v.description or None, start=v.start,
                              getter=getter, setter=setter)

    def _set(self, name, type_, value):
        self.values[name] = _CONVERT[type_](value)

    # The status flag speaks of the call that set it only: every call clears it.
    def get_real(self, vrs):
        values, names = self.values, self._real_out
        try:
            return [float(values[names[vr]]) for vr in vrs]
        except KeyError:
            return super().get_real(vrs)  # raises pythonfmu's own TypeError

    def set_real(self, vrs, values):
        self.fmu_status = OK
        names, store = self._real_in, self.values
        for vr, value in zip(vrs, values):
            store[names[vr]] = float(value)
        if self.model is None:
            self._preview()

    def set_integer(self, vrs, values):
        self.fmu_status = OK
        super().set_integer(vrs, values)
        self._preview()

    def set_boolean(self, vrs, values):
        self.fmu_status = OK
        super().set_boolean(vrs, values)
        self._preview()

    def set_string(self, vrs, values):
        self.fmu_status = OK
        super().set_string(vrs, values)
        self._preview()

    def enter_initialization_mode(self):
        self.fmu_status = OK
        self._preview()

    def _preview(self):
        if self.model is None:
            self._guarded("initial outputs", self.preview)

    def preview(self) -> None:
        """Outputs known from the parameters alone, before the model exists (for masters
        that read outputs during initialization); by default none."""

    # ----------------------------------------------------------- reporting
    def fail(self, message: str, status: int = ERROR) -> None:
        """Log a reason and set the status the binary will return."""
        self.fmu_status = max(self.fmu_status, status)
        self.log(message, Fmi2Status.error if status == ERROR else Fmi2Status.discard)

    def _guarded(self, what, fn, *args):
        """Run fn(*args); on failure log ``what`` (a string, or a callable making one) and the reason."""
        self.fmu_status = OK
        try:
            return fn(*args)
        except StepDiscard as exc:
            self.fail(f"{_text(what)}: {exc}", DISCARD)
        except (ValueError, ArithmeticError) as exc:  # AirfoilError is a ValueError
            self.fail(f"{_text(what)}: {exc}")
        except Exception as exc:  # noqa: BLE001 - never let it reach pythonfmu
            self.fail(f"{_text(what)}: internal error {type(exc).__name__}: {exc}")
        return None

    # ------------------------------------------------------------- FMI
    def setup_experiment(self, start_time, stop_time, tolerance):
        self.fmu_status = OK
        self.time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        self._guarded("initialization", self.build)

    def do_step(self, current_time, step_size):
        if self.model is None:
            self.fmu_status = ERROR
            self.log("doStep without a model: initialization failed", Fmi2Status.error)
            return False
        self._guarded(lambda: f"step at t = {current_time:g} s", self.advance, float(current_time),
                      float(step_size))
        if self.fmu_status == OK:
            self.time = current_time + step_size
            return True
        return False  # the binary reads fmu_status to tell discard from error

    # ---------------------------------------------------------- state
    def _get_fmu_state(self):
        return {"values": dict(self.values), "time": self.time,
                "model": None if self.model is None else self.save_model()}

    def _set_fmu_state(self, state):
        self.fmu_status = OK
        self.values = dict(state["values"])
        self.time = state["time"]
        if state["model"] is not None:
            self._guarded("set FMU state", self.restore_model, state["model"])

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)

    @staticmethod
    def _fmu_state_from_bytes(data: bytes):
        return pickle.loads(bytes(data))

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
