"""A co-simulation system: FMUs, connections, parameter values, signals, times — and its checks.

Everything here is data; :func:`check` refuses a system that cannot run,
with a message that names the component and variable, before any FMU
steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .algorithms import ALGORITHMS


class ScenarioError(ValueError):
    """A system or scenario that cannot run (message names what and where)."""


@dataclass
class Component:
    """One FMU instance: ``name`` (unique), ``fmu`` (path), ``parameters`` {variable: value}."""

    name: str
    fmu: str
    parameters: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """Output ``src`` (component, variable) feeds input ``dst`` (component, variable)."""

    src: tuple[str, str]
    dst: tuple[str, str]

    def __str__(self):
        return f"{self.src[0]}.{self.src[1]} -> {self.dst[0]}.{self.dst[1]}"


@dataclass
class Signal:
    """A prescribed input: piecewise-linear table, step, harmonic or 1 - cos gust (SI units).

    kind "table": ``time`` [s], ``value``; a repeated time makes a jump.
    kind "step": ``value`` before ``time`` and ``after`` from it on.
    kind "harmonic": offset + amplitude sin(2 pi frequency t + phase) [phase in rad].
    kind "one_minus_cosine": the discrete gust (amplitude / 2)(1 - cos(2 pi speed (t - time) /
    length)) from ``time`` [s] for ``length`` [m] flown at ``speed`` [m/s], 0 before and after:
    ``amplitude`` is its peak.
    """

    kind: str
    params: dict

    def __call__(self, t: float) -> float:
        p = self.params
        if self.kind == "table":
            times, values = p["time"], p["value"]
            if t <= times[0]:
                return float(values[0])
            if t >= times[-1]:
                return float(values[-1])
            k = int(np.searchsorted(times, t, side="right"))
            t0, t1, v0, v1 = times[k - 1], times[k], values[k - 1], values[k]
            return float(v0 + (v1 - v0) * (t - t0) / (t1 - t0)) if t1 > t0 else float(v1)
        if self.kind == "step":
            return float(p["after"] if t >= p["time"] else p["value"])
        if self.kind == "one_minus_cosine":
            x = p["speed"] * (t - p["time"])  # metres of the gust flown through
            if x <= 0.0 or x >= p["length"]:
                return 0.0
            return float(0.5 * p["amplitude"] * (1.0 - math.cos(2.0 * math.pi * x / p["length"])))
        if self.kind == "harmonic":
            return float(p.get("offset", 0.0) + p["amplitude"] *
                         math.sin(2 * math.pi * p["frequency"] * t + p.get("phase", 0.0)))
        raise ScenarioError(f"unknown signal kind {self.kind!r}")


@dataclass
class System:
    """Components, connections, signals {(component, input): Signal}, times [s], algorithm.

    ``tolerance`` is the adaptive step's error bound and the iterative step's convergence bound
    (relative, on the coupling variables); ``max_iterations`` the iterative step's limit.
    """

    components: list[Component]
    connections: list[Connection] = field(default_factory=list)
    signals: dict = field(default_factory=dict)
    start: float = 0.0
    stop: float = 1.0
    step: float = 0.01
    algorithm: str = "gauss-seidel"
    record: list[tuple[str, str]] = field(default_factory=list)
    tolerance: float = 1e-4
    min_step: float | None = None
    max_step: float | None = None
    max_iterations: int = 30


def check(system: System, variables: dict[str, dict]) -> None:
    """Refuse a system that cannot run.

    Parameters
    ----------
    system : System
    variables : dict
        {component: {variable name: orchestrator.fmu.Variable}} from the model descriptions.

    Raises
    ------
    ScenarioError
        Unknown names, wrong causality, unit mismatch, unconnected inputs, duplicate
        instance names, bad times or algorithm.
    """
    names = [c.name for c in system.components]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ScenarioError(f"duplicate component name(s): {', '.join(dup)}")
    if system.algorithm not in ALGORITHMS:
        raise ScenarioError(f"algorithm {system.algorithm!r}: expected one of {', '.join(ALGORITHMS)}")
    for label, value in (("start", system.start), ("stop", system.stop), ("step", system.step)):
        if not math.isfinite(value):
            raise ScenarioError(f"{label} = {value!r} is not finite")
    if not system.stop > system.start:
        raise ScenarioError(f"stop = {system.stop} must be after start = {system.start}")
    if not system.step > 0:
        raise ScenarioError(f"step = {system.step} must be > 0")
    if not (math.isfinite(system.tolerance) and system.tolerance > 0):
        raise ScenarioError(f"tolerance = {system.tolerance!r} must be finite and > 0")
    if not (isinstance(system.max_iterations, int) and system.max_iterations >= 1):
        raise ScenarioError(f"max_iterations = {system.max_iterations!r} must be a whole number >= 1")

    def var(comp, name, what):
        if comp not in variables:
            raise ScenarioError(f"{what}: unknown component {comp!r} (components: {', '.join(names)})")
        if name not in variables[comp]:
            raise ScenarioError(f"{what}: component {comp!r} has no variable {name!r}")
        return variables[comp][name]

    for c in system.components:
        for p in c.parameters:
            v = var(c.name, p, f"parameter {c.name}.{p}")
            if v.causality not in ("parameter", "structuralParameter", "input"):
                raise ScenarioError(f"parameter {c.name}.{p}: {p!r} is an {v.causality}, not a parameter")
    fed = {}
    for conn in system.connections:
        src = var(*conn.src, f"connection {conn}")
        dst = var(*conn.dst, f"connection {conn}")
        if src.causality != "output":
            raise ScenarioError(f"connection {conn}: {conn.src[0]}.{conn.src[1]} is an {src.causality}, "
                               "not an output")
        if dst.causality != "input":
            raise ScenarioError(f"connection {conn}: {conn.dst[0]}.{conn.dst[1]} is an {dst.causality}, "
                               "not an input")
        if (src.unit or "1") != (dst.unit or "1"):
            raise ScenarioError(f"connection {conn}: unit mismatch ({src.unit} -> {dst.unit})")
        if src.type != dst.type:
            raise ScenarioError(f"connection {conn}: type mismatch ({src.type} -> {dst.type})")
        if src.type != "Real":
            raise ScenarioError(f"connection {conn}: only Real variables can be connected ({src.type})")
        if src.dims or dst.dims:
            raise ScenarioError(f"connection {conn}: {conn.src[0]}.{conn.src[1] if src.dims else conn.dst[1]} is an "
                               "array: arrays are recorded, not connected")
        if conn.dst in fed:
            raise ScenarioError(f"connection {conn}: input already fed by {fed[conn.dst]}")
        fed[conn.dst] = conn
    for (comp, name) in system.signals:
        v = var(comp, name, f"signal {comp}.{name}")
        if v.causality != "input":
            raise ScenarioError(f"signal {comp}.{name}: {name!r} is an {v.causality}, not an input")
        if v.type != "Real":
            raise ScenarioError(f"signal {comp}.{name}: only Real inputs take signals ({v.type})")
        if (comp, name) in fed:
            raise ScenarioError(f"signal {comp}.{name}: the input is already connected")
    for c in system.components:
        for name, v in variables[c.name].items():
            if v.causality == "input" and not v.optional and (c.name, name) not in fed and \
                    (c.name, name) not in system.signals and name not in c.parameters:
                raise ScenarioError(f"input {c.name}.{name} is not connected, driven by a signal, "
                                   "or given a value")
    for (comp, name) in system.record:
        var(comp, name, f"recorded variable {comp}.{name}")
