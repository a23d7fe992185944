"""What a sweep varies: the ``--vary`` options or a sweep file (TOML), and the variants they give.

Sweep file::

    scenario = "E2"            # a built-in name, or a scenario file (relative to this file)
    stop = 30.0                # [s], optional: the scenario's own otherwise
    samples = 16               # optional: a design of this many points instead of the grid
    method = "sobol"           # or "lhs" (with samples)
    seed = 1                   # with samples

    [vary]
    "ctrl.delta_pos_deg" = "10:16:2"     # START:STOP:STEP (STOP included), "A,B,C" or a list
    "ctrl.tolerance_deg" = [0.0, 0.5]

    [metrics.altitude_change]  # optional columns over a time window
    of = "body.h"
    stat = "change"            # see orchestrator.sweep.STATS
    window = [0.0, 30.0]       # [s]

Names are ``component.parameter`` exactly as in the scenario file (``_deg`` for degrees).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from .scenario import read_toml
from .sweep import SAMPLING, Metric, SweepError, grid, parse_range, sample

_KEYS = {"scenario", "stop", "samples", "method", "seed", "vary", "metrics"}


@dataclass
class SweepSpec:
    """A sweep: the scenario, the values of each varied name (in the name's unit), and how to
    combine them.

    Parameters
    ----------
    scenario : str
        Built-in scenario name or scenario file.
    vary : dict
        name -> list of values (numbers; text for String parameters of a grid).
    samples : int, optional
        A design of this many points over each list's [min, max] instead of the full grid.
    seed : int
        Seed of the design.
    method : {"sobol", "lhs"}
        Scrambled Sobol' or Latin hypercube.
    metrics : list of Metric
        Further columns.
    stop : float, optional
        End time [s] replacing the scenario's.
    """

    scenario: str
    vary: dict[str, list]
    samples: int | None = None
    seed: int = 0
    method: str = "sobol"
    metrics: list[Metric] = field(default_factory=list)
    stop: float | None = None

    def __post_init__(self):
        if not self.vary:
            raise SweepError("nothing to vary: give --vary NAME=VALUES (or a [vary] table)")
        for name, values in self.vary.items():
            if not values:
                raise SweepError(f"varied name {name}: no values (empty range)")
        if self.method not in SAMPLING:
            raise SweepError(f"method {self.method!r}: expected one of {', '.join(SAMPLING)}")
        if self.samples is not None and not (isinstance(self.samples, int) and self.samples >= 1):
            raise SweepError(f"samples = {self.samples!r}: expected a whole number >= 1")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool):
            raise SweepError(f"seed = {self.seed!r}: expected a whole number")
        if self.stop is not None and not (isinstance(self.stop, (int, float)) and math.isfinite(self.stop)):
            raise SweepError(f"stop = {self.stop!r}: expected a finite time [s]")
        names = [m.name for m in self.metrics]
        if len(set(names)) != len(names):
            raise SweepError(f"metric names repeat: {names}")

    @property
    def is_grid(self) -> bool:
        return self.samples is None

    def variants(self, integers=frozenset()) -> list[dict]:
        """The grid of all lists, or the design of ``samples`` points (``integers``: names
        whose sampled values are rounded)."""
        if self.is_grid:
            size = math.prod(len(v) for v in self.vary.values())
            if size > 1_000_000:
                raise SweepError(f"the grid has {size} variants, more than a million: use --samples")
            return grid(self.vary)
        return sample(self.vary, self.samples, self.seed, self.method, integers)

    def to_dict(self) -> dict:
        """The spec as plain data (for sweep.json)."""
        return {"scenario": self.scenario, "vary": self.vary, "samples": self.samples,
                "seed": self.seed if self.samples else None, "method": self.method if self.samples else "grid",
                "stop": self.stop,
                "metrics": [{"name": m.name, "of": m.of, "stat": m.stat,
                             "window": list(m.window) if m.window else None} for m in self.metrics]}


def parse_vary(items) -> dict[str, list]:
    """``NAME=VALUES`` options -> {name: values}."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise SweepError(f"--vary {item!r}: expected NAME=VALUES (e.g. ctrl.kp=1:5:1)")
        name, text = (s.strip() for s in item.split("=", 1))
        if name in out:
            raise SweepError(f"--vary {name}: given twice")
        out[name] = _values(text, f"--vary {name}")
    return out


def _values(value, label):
    if isinstance(value, str):
        try:
            return parse_range(value, label)
        except SweepError:
            if ":" in value or not value.strip():
                raise
            return [s.strip() for s in value.split(",") if s.strip()]  # text values (String parameters)
    if isinstance(value, list) and value:
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            if not all(math.isfinite(v) for v in value):
                raise SweepError(f"{label}: values must be finite")
            return [float(v) for v in value]
        if all(isinstance(v, str) for v in value):
            return list(value)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
        return [float(value)]
    raise SweepError(f"{label} = {value!r}: expected START:STOP:STEP, A,B,C or a list of values")


def _flatten(table: dict, where: str) -> dict:
    """``[vary]`` may hold quoted ``"comp.param"`` keys or TOML's dotted keys (nested tables)."""
    out = {}
    for key, value in table.items():
        if isinstance(value, dict):
            for sub, v in value.items():
                if isinstance(v, dict):
                    raise SweepError(f"{where}.{key}.{sub}: expected values, not a table")
                out[f"{key}.{sub}"] = v
        else:
            out[key] = value
    return out


def is_sweep_file(path) -> bool:
    """A TOML file with a [vary] table or a ``scenario`` key (a scenario has [components])."""
    try:
        doc = read_toml(path, "sweep file", SweepError)
    except SweepError:
        return False
    return "components" not in doc and ("vary" in doc or "scenario" in doc)


def load_sweep_file(path: str | os.PathLike) -> SweepSpec:
    """Read a sweep file (see the module docstring); the scenario relative to its folder.

    Raises
    ------
    SweepError
        Unreadable or malformed file (with the TOML line), unknown keys, bad values.
    """
    label = os.fspath(path)
    doc = read_toml(path, "sweep file", SweepError)
    unknown = set(doc) - _KEYS
    if unknown:
        raise SweepError(f"{label}: unknown key(s) {', '.join(sorted(unknown))} (expected {', '.join(sorted(_KEYS))})")
    scenario = doc.get("scenario")
    if not isinstance(scenario, str) or not scenario:
        raise SweepError(f"{label}: needs scenario = \"NAME\" or a scenario file")
    if scenario.endswith(".toml") and not Path(scenario).is_absolute():
        scenario = str(Path(label).parent / scenario)
    vary_doc = doc.get("vary")
    if not isinstance(vary_doc, dict):
        raise SweepError(f"{label}: needs a [vary] table of NAME = VALUES")
    vary = {name: _values(v, f"{label}: vary.{name}") for name, v in _flatten(vary_doc, f"{label}: vary").items()}
    metrics = []
    for name, m in (doc.get("metrics") or {}).items():
        where = f"{label}: metrics.{name}"
        if not isinstance(m, dict) or not isinstance(m.get("of"), str):
            raise SweepError(f"{where}: needs of = \"component.variable\"")
        extra = set(m) - {"of", "stat", "window"}
        if extra:
            raise SweepError(f"{where}: unknown key(s) {', '.join(sorted(extra))}")
        window = m.get("window")
        if window is not None and not isinstance(window, list):
            raise SweepError(f"{where}: window must be [t0, t1] in seconds")
        try:
            metrics.append(Metric(name, m["of"], str(m.get("stat", "final")), tuple(window) if window else None))
        except SweepError as exc:
            raise SweepError(f"{label}: {exc}") from None
    try:
        return SweepSpec(scenario, vary, doc.get("samples"), doc.get("seed", 0), doc.get("method", "sobol"),
                         metrics, doc.get("stop"))
    except SweepError as exc:
        raise SweepError(f"{label}: {exc}") from None
