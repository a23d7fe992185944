"""Scenario files (TOML): data that describe a System. Degrees only here, at the edge.

Format::

    name = "E2"
    description = "..."
    start = 0.0            # [s]
    stop = 30.0            # [s]
    step = 0.01            # [s]
    algorithm = "gauss-seidel"     # or "jacobi", "adaptive", "iterative"
    tolerance = 1e-4       # adaptive and iterative
    max_iterations = 30    # iterative only
    record = ["aero.n_wake"]        # more variables to record

    [components.aero]
    fmu = "Aerodynamics"   # a model name (built FMU) or a path to an .fmu
    parameters = { airfoil = "NACA4415", x_cg = 0.25, theta0_deg = 2.0 }

    connections = [["body.u", "aero.u"], ...]   # output -> input, before the tables

    [signals."aero.w"]     # prescribed input: kind table | step | harmonic | one_minus_cosine
    kind = "step"
    time = 0.0
    value = 0.0
    after = 0.87

A name ending in ``_deg`` is in degrees (``_deg_s``: degrees per second) and
is converted to radians for the variable without the suffix.
"""
from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path

from . import expect
from .system import Component, Connection, ScenarioError, Signal, System

_TOP = {"name", "description", "start", "stop", "step", "algorithm", "tolerance", "min_step",
        "max_step", "max_iterations", "record", "components", "connections", "signals", "expect", "sweep"}
_SIGNAL_KEYS = {"table": {"time", "value"}, "step": {"time", "value", "after"},
                "harmonic": {"amplitude", "frequency", "phase", "offset"},
                "one_minus_cosine": {"amplitude", "length", "speed", "time"}}


def _si(key: str, value, where: str):
    """(name, value in SI) for a possibly degree-suffixed key."""
    for suffix, factor in (("_deg_s", math.pi / 180), ("_deg", math.pi / 180)):
        if key.endswith(suffix):
            base = key[: -len(suffix)]
            try:
                if isinstance(value, list):
                    return base, [float(v) * factor for v in value]
                return base, float(value) * factor
            except (TypeError, ValueError):
                raise ScenarioError(f"{where}: {key} = {value!r} is not a number of degrees") from None
    return key, value


def _ref(text, where):
    if not isinstance(text, str) or text.count(".") != 1:
        raise ScenarioError(f"{where}: {text!r} is not 'component.variable'")
    comp, var = text.split(".")
    return comp, var


def read_toml(path: str | os.PathLike, what: str, error=ScenarioError) -> dict:
    """A TOML file as data; ``error`` (naming the file, and the line for bad TOML) if it cannot
    be read or parsed, ``what`` saying what it should have been."""
    label = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise error(f"{label}: cannot read {what} ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{label}: invalid TOML: {exc}") from None


def load(path: str | os.PathLike, resolve_fmu=None) -> tuple[System, dict]:
    """Read a scenario file.

    Parameters
    ----------
    path : str or path-like
        The TOML file.
    resolve_fmu : callable, optional
        Maps the ``fmu`` entry (model name or path) to an FMU path.

    Returns
    -------
    (System, dict)
        The system, and the scenario's other fields (name, description, expect).

    Raises
    ------
    ScenarioError
        Unreadable or malformed file (with the TOML line), unknown keys, bad values.
    """
    label = os.fspath(path)
    doc = read_toml(path, "scenario")
    unknown = set(doc) - _TOP
    if unknown:
        raise ScenarioError(f"{label}: unknown key(s) {', '.join(sorted(unknown))}")
    comps = doc.get("components")
    if not isinstance(comps, dict) or not comps:
        raise ScenarioError(f"{label}: no [components] table")
    components = []
    base = Path(label).parent
    for name, spec in comps.items():
        where = f"{label}: components.{name}"
        if not isinstance(spec, dict) or "fmu" not in spec:
            raise ScenarioError(f"{where}: needs an 'fmu' entry")
        extra = set(spec) - {"fmu", "parameters"}
        if extra:
            raise ScenarioError(f"{where}: unknown key(s) {', '.join(sorted(extra))}")
        params = {}
        for key, value in (spec.get("parameters") or {}).items():
            k, v = _si(key, value, where)
            params[k] = v
        fmu = spec["fmu"]
        if resolve_fmu is not None:
            fmu = resolve_fmu(fmu, base)
        components.append(Component(name, str(fmu), params))
    connections = []
    for k, pair in enumerate(doc.get("connections") or []):
        where = f"{label}: connections[{k}]"
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ScenarioError(f"{where}: expected [\"from.output\", \"to.input\"]")
        connections.append(Connection(_ref(pair[0], where), _ref(pair[1], where)))
    signals = {}
    for ref, spec in (doc.get("signals") or {}).items():
        where = f"{label}: signals.{ref}"
        key = _ref(ref, where)
        if not isinstance(spec, dict) or spec.get("kind") not in _SIGNAL_KEYS:
            raise ScenarioError(f"{where}: 'kind' must be one of {', '.join(_SIGNAL_KEYS)}")
        params = {}
        for k, v in spec.items():
            if k == "kind":
                continue
            name, value = _si(k, v, where)
            params[name] = value
        allowed = _SIGNAL_KEYS[spec["kind"]]
        bad = set(params) - allowed
        if bad:
            raise ScenarioError(f"{where}: unknown key(s) {', '.join(sorted(bad))} for kind {spec['kind']}")
        if spec["kind"] == "one_minus_cosine":
            missing = {"amplitude", "length", "speed", "time"} - set(params)
            if missing:
                raise ScenarioError(f"{where}: a one_minus_cosine gust needs {', '.join(sorted(missing))}")
            for name in ("amplitude", "length", "speed", "time"):
                if not isinstance(params[name], (int, float)) or not math.isfinite(params[name]):
                    raise ScenarioError(f"{where}: {name} = {params[name]!r} is not a finite number")
            if params["length"] <= 0 or params["speed"] <= 0:
                raise ScenarioError(f"{where}: length [m] and speed [m/s] must be > 0")
        if spec["kind"] == "table":
            t, v = params.get("time"), params.get("value")
            if not (isinstance(t, list) and isinstance(v, list) and len(t) == len(v) >= 1):
                raise ScenarioError(f"{where}: 'time' and 'value' must be lists of the same length")
            if any(b < a for a, b in zip(t, t[1:])):
                raise ScenarioError(f"{where}: 'time' must not decrease")
        signals[key] = Signal(spec["kind"], params)
    try:
        system = System(components=components, connections=connections, signals=signals,
                        start=float(doc.get("start", 0.0)), stop=float(doc.get("stop", 1.0)),
                        step=float(doc.get("step", 0.01)), algorithm=str(doc.get("algorithm", "gauss-seidel")),
                        record=[_ref(r, f"{label}: record") for r in doc.get("record", [])],
                        tolerance=float(doc.get("tolerance", 1e-4)),
                        min_step=doc.get("min_step"), max_step=doc.get("max_step"),
                        max_iterations=doc.get("max_iterations", 30))
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{label}: {exc}") from None
    info = {"name": doc.get("name", Path(label).stem), "description": doc.get("description", ""),
            "expect": expect.parse(doc.get("expect", {}), label)}
    if "sweep" in doc:
        sw = doc["sweep"]
        where = f"{label}: sweep"
        try:
            info["sweep"] = {"component": str(sw["component"]), "speed": float(sw["speed"]),
                             "alpha": [math.radians(float(a)) for a in sw["alpha_deg"]],
                             "delta": [math.radians(float(d)) for d in sw["delta_deg"]]}
        except (KeyError, TypeError, ValueError) as exc:
            raise ScenarioError(f"{where}: needs component, speed [m/s], alpha_deg and delta_deg lists "
                                f"({exc})") from None
    return system, info
