"""Fixture factories for the FMU tests: open an FMU through fmpy's low-level API with a log."""
from __future__ import annotations

from ctypes import byref

from fmpy import extract, read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

_EXTRACTED = {}


class OpenFMU:
    """An instantiated FMU, its value references by name, and the messages it logged."""

    def __init__(self, path, instance="inst"):
        path = str(path)
        if path not in _EXTRACTED:
            _EXTRACTED[path] = (read_model_description(path), extract(path))
        self.md, unzipdir = _EXTRACTED[path]
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []

        def logger(env, name, status, category, message):
            self.messages.append((status, message.decode("utf-8", "replace")))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(self._callbacks))
        self._logger = logger
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance)
        try:
            self.fmu.instantiate(callbacks=self._callbacks)
        except Exception as exc:
            raise RuntimeError(f"{exc}; the FMU said: {[m for _, m in self.messages]}") from None

    def set(self, **values):
        for name, value in values.items():
            t = self.types[name]
            if t == "Real":
                self.fmu.setReal([self.vr[name]], [float(value)])
            elif t == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            elif t == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.fmu.setString([self.vr[name]], [str(value)])

    def get(self, *names):
        out = []
        for name in names:
            t = self.types[name]
            getter = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                      "Boolean": self.fmu.getBoolean, "String": self.fmu.getString}[t]
            out.append(getter([self.vr[name]])[0])
        return out if len(out) > 1 else out[0]

    def initialize(self, start_time=0.0, **values):
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()
        return self

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:  # noqa: BLE001 - closing after an error
            pass
        self.fmu.freeInstance()

    def errors(self):
        return [m for s, m in self.messages if s >= 2]
