"""One FMU instance driven through fmpy's low-level FMI 2.0 API (FMU2Slave).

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


def _optional_inputs(path: str) -> frozenset[str]:
    """Inputs annotated ``<Tool name="airfoil-cosim"><Input optional="true"/>`` in the
    modelDescription of an .fmu file or an extracted folder (fmpy does not read annotations),
    read once per file version."""
    try:
        return _annotated(os.path.abspath(path), os.path.getmtime(path))
    except OSError:
        return frozenset()


@functools.lru_cache(maxsize=64)
def _annotated(path: str, mtime: float) -> frozenset[str]:
    try:
        if os.path.isdir(path):
            text = open(os.path.join(path, "modelDescription.xml"), "rb").read()
        else:
            with zipfile.ZipFile(path) as z:
                text = z.read("modelDescription.xml")
        root = ET.fromstring(text)
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return frozenset()
    return frozenset(sv.get("name") for sv in root.iter("ScalarVariable")
                     if sv.find(f"Annotations/Tool[@name='{TOOL}']/Input[@optional='true']") is not None)


def _variables(md, path: str) -> dict[str, Variable]:
    optional = _optional_inputs(path)
    return {v.name: Variable(v.name, v.valueReference, v.type, v.causality, v.variability,
                             getattr(v, "unit", None) or (v.declaredType.unit if v.declaredType else None),
                             v.start, _limit(v.min), _limit(v.max), v.name in optional) for v in md.modelVariables}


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
    callbacks = callbacks_for(inst.messages)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    inst.slave = slave
    _KEEP.append(slave)
    try:
        slave.instantiate(callbacks=callbacks)
    except Exception:  # noqa: BLE001 - fmpy raises a bare Exception here
        raise FMUCallError(name, "instantiate", 3, None, [m for _, m in inst.messages]) from None
    return inst
