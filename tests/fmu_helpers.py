"""Fixture factories for the FMU tests: one FMU instance through fmpy's low-level API, with
its value references by name and its own log (orchestrator.fmu does the loading)."""
from __future__ import annotations

from orchestrator import fmu as fmulib


class OpenFMU:
    """An instantiated FMU (``fmu``: fmpy's FMU2Slave), its value references by name, and the
    messages it logged."""

    def __init__(self, path, instance="inst"):
        try:
            self._inst = fmulib.load(path, instance)
        except fmulib.FMUCallError as exc:
            raise RuntimeError(f"{exc}; the FMU said: {exc.messages}") from None
        self.fmu = self._inst.slave
        self.md = self._inst.model_description
        self.vr = {n: v.vr for n, v in self._inst.variables.items()}
        self.types = {n: v.type for n, v in self._inst.variables.items()}
        self.messages: list[tuple[int, str]] = self._inst.messages

    def set(self, **values):
        setters = {"Real": (self.fmu.setReal, float), "Integer": (self.fmu.setInteger, int),
                   "Boolean": (self.fmu.setBoolean, bool), "String": (self.fmu.setString, str)}
        for name, value in values.items():
            setter, conv = setters[self.types[name]]
            setter([self.vr[name]], [conv(value)])

    def get(self, *names):
        getters = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                   "Boolean": self.fmu.getBoolean, "String": self.fmu.getString}
        out = [getters[self.types[name]]([self.vr[name]])[0] for name in names]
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
