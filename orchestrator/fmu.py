"""One FMU instance driven through fmpy's low-level API: FMI 2.0 (FMU2Slave) or FMI 3.0
(FMU3Slave behind :class:`~orchestrator.fmu.Slave3`, which gives it the FMI 2.0 calls' names, so the master steps
both alike; an FMI 3.0 FMU's structural parameters are set in Configuration Mode first).

Extracted FMUs stay extracted, and the callbacks handed to them alive, for
the life of the process (an FMU may call its logger until it is freed).

Messages: fmpy's logger proxy (which formats the variadic message) holds one
Python logger for the whole process, so every instance gets the same logger
and its own ``componentEnvironment``, by which the message is filed under the
instance that logged it.
"""
from __future__ import annotations

import functools
import itertools
import os
import time
import zipfile
from ctypes import byref
from dataclasses import dataclass, field
from xml.etree import ElementTree as ET

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException, calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave
from fmpy.logging import addLoggerProxy

TOOL = "airfoil-cosim"  # the Tool name of the ScalarVariable annotations our FMUs write

STATUS = {0: "ok", 1: "warning", 2: "discard", 3: "error", 4: "fatal", 5: "pending"}
_EXTRACTED: dict[tuple[str, float], tuple] = {}
_KEEP: list = []  # callbacks and instances that must outlive every C caller
_LOGS: dict[int, list] = {}  # componentEnvironment -> that instance's messages
_ENVIRONMENTS = itertools.count(1)


def _file_message(env, instance_name, status, category, message):
    messages = _LOGS.get(env or 0)
    if messages is not None:
        messages.append((status, message.decode("utf-8", "replace")))


_LOGGER = fmi2CallbackLoggerTYPE(_file_message)


def callbacks_for(messages: list) -> fmi2CallbackFunctions:
    """FMI callbacks whose logger appends (status, text) to ``messages`` (kept for the process)."""
    env = next(_ENVIRONMENTS)
    _LOGS[env] = messages
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks.componentEnvironment = env
    addLoggerProxy(byref(callbacks))
    _KEEP.append(callbacks)
    return callbacks


class FMUCallError(RuntimeError):
    """An FMI call returned fmi2Error or worse (or fmi2Discard where a retry is impossible)."""

    def __init__(self, instance: str, call: str, status: int, time: float | None, messages):
        self.instance, self.call, self.status, self.time = instance, call, status, time
        self.messages = list(messages)
        where = "" if time is None else f" at t = {time:.6g} s"
        reason = f": {self.messages[-1]}" if self.messages else ""
        super().__init__(f"FMU {instance}: {call} returned {STATUS.get(status, status)}{where}{reason}")


@dataclass
class Variable:
    name: str
    vr: int
    type: str
    causality: str
    variability: str
    unit: str | None
    start: object
    min: float | None = None  # declared limits, SI (None: none declared)
    max: float | None = None
    optional: bool = False  # an input the FMU allows to stay at its start value
    type3: str | None = None  # an FMI 3.0 FMU's own type name (``type`` is the FMI 2.0 one: Real, Integer, ...)
    dims: tuple = ()  # an FMI 3.0 array: the structural parameter giving its length
    size: int = 1  # values it holds (an array's length once its instance is configured)
    follows: tuple | None = None  # a structural parameter set from another: (its name, the offset)


@dataclass
class Instance:
    """An instantiated FMU with its variables, log and timing."""

    name: str
    path: str
    model_description: object = field(repr=False)
    slave: FMU2Slave = field(repr=False)
    variables: dict[str, Variable] = field(repr=False)
    messages: list = field(default_factory=list, repr=False)
    wall_time: float = 0.0

    @property
    def feedthrough_inputs(self) -> set[str]:
        """Inputs some output depends on directly (ModelStructure/Outputs dependencies)."""
        return _feedthrough(self.model_description)

    def call(self, name: str, fn, *args, time=None):
        t0 = _clock()
        try:
            return fn(*args)
        except FMICallException as exc:
            raise FMUCallError(self.name, name, exc.status, time, [m for _, m in self.messages]) from None
        finally:
            self.wall_time += _clock() - t0

    @property
    def fmi3(self) -> bool:
        """Whether this is an FMI 3.0 FMU."""
        return bool(getattr(self.slave, "fmi3", False))

    def configure(self, parameters: dict) -> dict:
        """FMI 3.0: set the structural parameters among ``parameters`` (and those that follow
        them, as the FMU's annotations say) in Configuration Mode, and size the arrays; returns
        the other parameters (all of them for FMI 2.0)."""
        structural = {n: v for n, v in self.variables.items() if v.causality == "structuralParameter"}
        if not self.fmi3 or not structural:
            return parameters
        values = {n: int(parameters[n]) if n in parameters else int(v.start) for n, v in structural.items()}
        for n, v in structural.items():
            if v.follows and n not in parameters:
                values[n] = values[v.follows[0]] + v.follows[1]
        self.call("enterConfigurationMode", self.slave.enterConfigurationMode)
        self.call("setUInt64", self.slave.setUInt64, [structural[n].vr for n in values], list(values.values()))
        self.call("exitConfigurationMode", self.slave.exitConfigurationMode)
        for v in self.variables.values():
            if v.dims:
                v.size = values[v.dims[0]]
        return {n: x for n, x in parameters.items() if n not in structural}

    def set_values(self, values: dict):
        by_type: dict[str, tuple[list, list]] = {}
        for name, value in values.items():
            v = self.variables[name]
            vrs, vals = by_type.setdefault(v.type, ([], []))
            vrs.append(v.vr)
            vals.append(value)
        setters = {"Real": self.slave.setReal, "Integer": self.slave.setInteger,
                   "Boolean": self.slave.setBoolean, "String": self.slave.setString}
        for type_, (vrs, vals) in by_type.items():
            conv = {"Real": float, "Integer": int, "Boolean": bool, "String": str}[type_]
            self.call(f"set{type_}", setters[type_], vrs, [conv(x) for x in vals])


_clock = time.perf_counter


def _limit(text):
    return None if text in (None, "") else float(text)


def _annotations(path: str) -> tuple[frozenset[str], dict]:
    """Our annotations in the modelDescription of an .fmu file or an extracted folder (fmpy does
    not read annotations), read once per file version: the optional inputs (FMI 2.0
    ``<Tool name="airfoil-cosim"><Input optional="true"/>``, FMI 3.0 the same in an
    ``<Annotation type="airfoil-cosim">``) and the structural parameters that follow another
    (``<Follows variable="..." offset="..."/>``)."""
    try:
        return _annotated(os.path.abspath(path), os.path.getmtime(path))
    except OSError:
        return frozenset(), {}


@functools.lru_cache(maxsize=64)
def _annotated(path: str, mtime: float) -> tuple[frozenset[str], dict]:
    try:
        if os.path.isdir(path):
            text = open(os.path.join(path, "modelDescription.xml"), "rb").read()
        else:
            with zipfile.ZipFile(path) as z:
                text = z.read("modelDescription.xml")
        root = ET.fromstring(text)
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return frozenset(), {}
    variables = root.find("ModelVariables")
    notes = {}
    for v in variables if variables is not None else ():
        note = v.find(f"Annotations/Tool[@name='{TOOL}']")
        if note is None:
            note = v.find(f"Annotations/Annotation[@type='{TOOL}']")
        if note is not None:
            notes[v.get("name")] = note
    optional = frozenset(n for n, note in notes.items() if note.find("Input[@optional='true']") is not None)
    follows = {}
    for n, note in notes.items():
        f = note.find("Follows")
        if f is not None:
            try:
                follows[n] = (f.get("variable"), int(f.get("offset", "0")))
            except ValueError:
                pass  # not ours to trust: the parameter is then set as given
    return optional, follows


TYPES_2 = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "UInt64": "Integer", "Int64": "Integer",
           "UInt32": "Integer", "Int16": "Integer", "UInt16": "Integer", "Int8": "Integer", "UInt8": "Integer"}


def _variables(md, path: str) -> dict[str, Variable]:
    optional, follows = _annotations(path)
    by_vr = {v.valueReference: v for v in md.modelVariables}
    out = {}
    for v in md.modelVariables:
        dims = tuple(by_vr[d.valueReference].name for d in getattr(v, "dimensions", ()) if d.valueReference is not None)
        shape = getattr(v, "shape", ())
        out[v.name] = Variable(v.name, v.valueReference, TYPES_2.get(v.type, v.type), v.causality, v.variability,
                               getattr(v, "unit", None) or (v.declaredType.unit if v.declaredType else None),
                               v.start, _limit(v.min), _limit(v.max), v.name in optional,
                               v.type if md.fmiVersion.startswith("3") else None, dims,
                               int(shape[0]) if shape else 1, follows.get(v.name))
    return out


def _feedthrough(md) -> set[str]:
    out = set()
    for unknown in md.outputs:
        for dep in unknown.dependencies or []:
            if dep.causality == "input":
                out.add(dep.name)
    return out


def describe(path: str | os.PathLike) -> tuple[dict[str, Variable], set[str]]:
    """The variables of an FMU (``.fmu`` file or extracted folder) and its direct-feedthrough
    inputs, from its modelDescription alone (nothing is instantiated)."""
    md = read_model_description(os.fspath(path))
    return _variables(md, os.fspath(path)), _feedthrough(md)


def load(path: str | os.PathLike, name: str) -> Instance:
    """Instantiate an FMU: a ``.fmu`` file (extracted once per file version) or the folder of
    one already extracted."""
    path = os.fspath(path)
    if os.path.isdir(path):
        md, unzipdir = read_model_description(path), path
    else:
        key = (os.path.abspath(path), os.path.getmtime(path))
        if key not in _EXTRACTED:
            _EXTRACTED[key] = (read_model_description(path), extract(path))
        md, unzipdir = _EXTRACTED[key]
    if md.coSimulation is None:
        raise FMUCallError(name, "instantiate", 3, None, [f"{path} has no co-simulation interface"])
    variables = _variables(md, path)
    inst = Instance(name, path, md, None, variables)
    fmi3 = md.fmiVersion.startswith("3")
    kind = FMU3Slave if fmi3 else FMU2Slave
    slave = kind(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                 instanceName=name)
    _KEEP.append(slave)
    try:
        if fmi3:
            messages = inst.messages
            slave.instantiate(logMessage=lambda env, status, category, message: messages.append(
                (status, (message or b"").decode("utf-8", "replace"))))
            slave = Slave3(slave, variables)
        else:
            slave.instantiate(callbacks=callbacks_for(inst.messages))
    except Exception:  # noqa: BLE001 - fmpy raises a bare Exception here
        raise FMUCallError(name, "instantiate", 3, None, [m for _, m in inst.messages]) from None
    inst.slave = slave
    return inst


class Slave3:
    """An FMI 3.0 co-simulation instance (fmpy's FMU3Slave) behind the FMI 2.0 calls' names the
    master uses (``setupExperiment`` keeps the experiment for ``enterInitializationMode``, the
    Real calls are Float64's, the Integer ones Int32's or, for structural parameters, UInt64's);
    everything else is FMU3Slave's own."""

    fmi3 = True

    def __init__(self, slave: FMU3Slave, variables: dict[str, Variable]):
        self._slave = slave
        self._experiment = (None, 0.0, None)
        self._unsigned = {v.vr for v in variables.values() if v.type3 == "UInt64"}
        self.dll, self.component = slave.dll, slave.component

    def __getattr__(self, name):
        return getattr(self._slave, name)

    def setupExperiment(self, tolerance=None, startTime=0.0, stopTime=None):
        self._experiment = (tolerance, startTime, stopTime)

    def enterInitializationMode(self):
        self._slave.enterInitializationMode(*self._experiment)

    def getReal(self, vr, nValues=None):
        return self._slave.getFloat64(vr, nValues)

    def setReal(self, vr, values):
        self._slave.setFloat64(vr, values)

    def getInteger(self, vr):
        return self._slave.getInt32(vr)

    def setInteger(self, vr, values):
        signed = [(r, x) for r, x in zip(vr, values) if r not in self._unsigned]
        unsigned = [(r, x) for r, x in zip(vr, values) if r in self._unsigned]
        if signed:
            self._slave.setInt32([r for r, _ in signed], [x for _, x in signed])
        if unsigned:
            self._slave.setUInt64([r for r, _ in unsigned], [x for _, x in unsigned])

    def getFMUstate(self):
        return self._slave.getFMUState()

    def setFMUstate(self, state):
        self._slave.setFMUState(state)

    def freeFMUstate(self, state):
        self._slave.freeFMUState(state)
