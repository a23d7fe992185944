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


_LAG_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
  generationTool="airfoil-cosim tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="lag" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="tau" valueReference="0" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/>
      </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="exact">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="steps" valueReference="3" causality="output" variability="discrete" initial="exact">
      <Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3" dependencies=""/><Unknown index="4" dependencies=""/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"""


def native_lag_fmu(folder):
    """A third-party FMU without Python (``tests/native_fmu/lag.c``: a first-order lag y' =
    (u - y) / tau stepped exactly, logging from a worker thread at each step), built into
    ``folder``; its path."""
    import zipfile
    from pathlib import Path

    import fmpy

    from airfoil_model.kernel_build import compile_library
    folder = Path(folder)
    source = Path(__file__).with_name("native_fmu") / "lag.c"
    binary = compile_library(source, folder / "lag.so", ["-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror",
                                                         "-Wno-unused-parameter"],
                             "for the test FMU", [str(Path(fmpy.__file__).parent / "c-code")], ["-lm", "-lpthread"])
    path = folder / "Lag.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", _LAG_DESCRIPTION)
        z.write(binary, f"binaries/{fmpy.platform}/lag.so")
    return path
