"""A scenario's ``[expect]`` table, checked against a run (``airfoil-cosim run --check``).

Keys (each a list of recorded ``component.variable`` names):

- ``constant``: the variable keeps its first value over the run, to ``CONSTANT_TOLERANCE``
  relative to its magnitude (at least 1e-12 in SI units).
"""
from __future__ import annotations

import numpy as np

from .system import ScenarioError

CONSTANT_TOLERANCE = 1e-9
KINDS = ("constant",)


def parse(expect: dict, label: str) -> dict[str, list[str]]:
    """The checks of an ``[expect]`` table; unknown keys are a ScenarioError naming them."""
    unknown = sorted(set(expect) - set(KINDS))
    if unknown:
        raise ScenarioError(f"{label}: expect: unknown check {', '.join(unknown)} (known: {', '.join(KINDS)})")
    out = {}
    for kind, names in expect.items():
        if not isinstance(names, list) or not all(isinstance(n, str) and "." in n for n in names):
            raise ScenarioError(f"{label}: expect.{kind} must list \"component.variable\" names")
        out[kind] = list(names)
    return out


def check(result, expect: dict[str, list[str]]) -> list[tuple[str, bool, str]]:
    """(check, passed, detail) for every expectation, evaluated on ``result``."""
    out = []
    for name in expect.get("constant", []):
        x = np.asarray(result.column(name), dtype=float)
        change = float(np.max(np.abs(x - x[0]))) if x.size else 0.0
        scale = max(float(np.max(np.abs(x))) if x.size else 0.0, 1e-12)
        out.append((f"{name} constant", change <= CONSTANT_TOLERANCE * scale,
                    f"largest change {change:.3g} (relative {change / scale:.2g}, allowed {CONSTANT_TOLERANCE:g})"))
    return out
