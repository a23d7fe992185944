"""The exchange plan of a system: who feeds whom, in which order, and what is recorded where.

Made from the :class:`~orchestrator.system.System` and each component's variable table
(name -> :class:`~orchestrator.fmu.Variable`) and direct-feedthrough inputs alone, so it is
testable without FMUs. The master turns it into FMI calls.

Order: an input that an output depends on directly (direct feedthrough) must be fed before
its component steps, so components are ordered topologically on those edges (cycles through
components without feedthrough are broken there), in declaration order otherwise.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .system import ScenarioError, System


@dataclass
class PortPlan:
    """One component's Real exchange: the outputs read after a step and the inputs set before.

    ``copies`` are (input position, source component, source output position); ``signals``
    are (input position, signal, the input has direct feedthrough).
    """

    name: str
    out_vrs: list[int] = field(default_factory=list)
    in_vrs: list[int] = field(default_factory=list)
    copies: list[tuple[int, str, int]] = field(default_factory=list)
    signals: list[tuple[int, object, bool]] = field(default_factory=list)

    def out_position(self, vr: int) -> int:
        return self.out_vrs.index(vr)


@dataclass
class Wiring:
    """The compiled plan (see the module docstring).

    ``sources[c]`` lists the components feeding ``c``; ``record`` the recorded variables
    (connected ones, signals, then the system's record list); ``layout`` the raw row of a
    recorded point: the output arrays of every port in ``order``, then the input arrays of
    ports driven by signals, then ``reads`` (variables read one by one: an FMI 3.0 array reads
    all its values); ``names`` the result's columns (an array's elements ``comp.var[1]`` ...)
    and ``columns[k]`` the raw position of ``names[k]``.
    """

    order: list[str]
    ports: dict[str, PortPlan]
    sources: dict[str, list[str]]
    record: list[tuple[str, str]]
    layout: list[tuple[str, str]]
    reads: list[tuple[str, object]]
    columns: list[int]
    width: int
    names: list[str] = field(default_factory=list)


def plan(system: System, variables: dict[str, dict], feedthrough: dict[str, set[str]]) -> Wiring:
    """The exchange plan of ``system``.

    Parameters
    ----------
    system : System
        Components, connections, signals and the record list (checked already).
    variables : dict
        ``{component: {name: Variable}}`` (value reference, type, causality).
    feedthrough : dict
        ``{component: inputs some output depends on directly}``.

    Raises
    ------
    ScenarioError
        An algebraic loop through direct feedthrough, naming its components.
    """
    order = _order(system, feedthrough)
    record = _record_list(system, variables)
    inputs = {c.name: [] for c in system.components}  # (dst var, src comp, src vr)
    for conn in system.connections:
        inputs[conn.dst[0]].append((conn.dst[1], conn.src[0], variables[conn.src[0]][conn.src[1]].vr))
    ports = {}
    for c in system.components:
        n, v = c.name, variables[c.name]
        out_vrs = [v[var].vr for comp, var in record
                   if comp == n and v[var].causality == "output" and v[var].type == "Real" and v[var].size == 1]
        for conn in system.connections:
            if conn.src[0] == n and v[conn.src[1]].vr not in out_vrs:
                out_vrs.append(v[conn.src[1]].vr)
        in_vrs = [v[dst].vr for dst, _, _ in inputs[n]] + [v[var].vr for (comp, var) in system.signals if comp == n]
        ports[n] = PortPlan(n, out_vrs, in_vrs)
    for n, port in ports.items():
        port.copies = [(k, src, ports[src].out_position(src_vr)) for k, (_, src, src_vr) in enumerate(inputs[n])]
        own = [(var, sig) for (comp, var), sig in system.signals.items() if comp == n]
        port.signals = [(len(port.copies) + k, sig, var in feedthrough[n]) for k, (var, sig) in enumerate(own)]
    sources = {n: list(dict.fromkeys(src for _, src, _ in inputs[n])) for n in inputs}
    layout, where, width = [], {}, 0
    for kind in ("out", "in"):
        for n in order:
            size = len(ports[n].out_vrs if kind == "out" else ports[n].in_vrs)
            if size and (kind == "out" or ports[n].signals):
                where[(kind, n)] = width
                layout.append((kind, n))
                width += size
    reads, columns, names, read_width = [], [], [], 0
    src_of = {conn.dst: conn.src for conn in system.connections}
    for comp, var in record:
        v = variables[comp][var]
        names.append(f"{comp}.{var}")
        if v.size != 1:  # an array: read on its own, a column per element
            names[-1:] = [f"{comp}.{var}[{i}]" for i in range(1, v.size + 1)]
            columns.extend(range(width + read_width, width + read_width + v.size))
            reads.append((comp, v))
            read_width += v.size
        elif v.causality == "output" and v.type == "Real":
            columns.append(where[("out", comp)] + ports[comp].out_position(v.vr))
        elif (comp, var) in src_of:
            sc, sv = src_of[(comp, var)]
            columns.append(where[("out", sc)] + ports[sc].out_position(variables[sc][sv].vr))
        elif (comp, var) in system.signals:
            columns.append(where[("in", comp)] + ports[comp].in_vrs.index(v.vr))
        else:  # read one by one after the arrays
            columns.append(width + read_width)
            reads.append((comp, v))
            read_width += 1
    return Wiring(order, ports, sources, record, layout, reads, columns, width + read_width, names)


def _order(system: System, feedthrough: dict[str, set[str]]) -> list[str]:
    names = [c.name for c in system.components]
    deps = {n: set() for n in names}
    for conn in system.connections:
        if conn.dst[1] in feedthrough[conn.dst[0]]:
            deps[conn.dst[0]].add(conn.src[0])
    order, done = [], set()
    while len(order) < len(names):
        ready = [n for n in names if n not in done and deps[n] <= done]
        if not ready:
            cycle = ", ".join(n for n in names if n not in done)
            raise ScenarioError(f"algebraic loop through direct feedthrough: {cycle}")
        order.append(ready[0])
        done.add(ready[0])
    return order


def _record_list(system: System, variables: dict[str, dict]) -> list[tuple[str, str]]:
    """Every connected variable, every signal and the requested variables (Real and Integer)."""
    seen, out = set(), []
    for conn in system.connections:
        for key in (conn.src, conn.dst):
            if key not in seen:
                seen.add(key)
                out.append(key)
    for key in list(system.signals) + list(system.record):
        if key not in seen:
            seen.add(key)
            out.append(key)
    return [(c, v) for c, v in out if variables[c][v].type in ("Real", "Integer")]
