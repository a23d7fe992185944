"""The exchange plan of a system, without FMUs: order, feeds, recording layout."""
import pytest

from orchestrator.fmu import Variable
from orchestrator.system import Component, Connection, ScenarioError, Signal, System
from orchestrator.wiring import plan


def table(**spec):
    """{name: Variable}: spec name=(vr, causality[, type])."""
    return {n: Variable(n, s[0], s[2] if len(s) > 2 else "Real", s[1], "continuous", None, None)
            for n, s in spec.items()}


VARS = {
    "aero": table(u=(1, "input"), delta=(2, "input"), CL=(3, "output"), n=(4, "output", "Integer")),
    "body": table(CL=(1, "input"), u=(2, "output"), h=(3, "output")),
    "ctrl": table(u=(1, "input"), delta=(2, "output")),
}
FEED = {"aero": {"u", "delta"}, "body": set(), "ctrl": set()}


def loop(record=(), signals=None):
    links = [(("body", "u"), ("aero", "u")), (("ctrl", "delta"), ("aero", "delta")),
             (("aero", "CL"), ("body", "CL")), (("body", "u"), ("ctrl", "u"))]
    return System(components=[Component(n, n + ".fmu") for n in ("aero", "body", "ctrl")],
                  connections=[Connection(a, b) for a, b in links], signals=signals or {}, record=list(record))


def test_feedthrough_components_step_after_their_sources():
    """The aerodynamics (direct feedthrough from u and delta) steps after the body and the
    controller that feed it; the others keep their declaration order."""
    assert plan(loop(), VARS, FEED).order == ["body", "ctrl", "aero"]


def test_an_algebraic_loop_is_named():
    """Feedthrough both ways between two components is an algebraic loop naming them."""
    feed = dict(FEED, body={"CL"})
    with pytest.raises(ScenarioError, match="algebraic loop through direct feedthrough: aero, body"):
        plan(loop(), VARS, feed)


def test_inputs_are_fed_from_their_sources_outputs():
    """Each input copies the position of its source's output in that source's output array."""
    w = plan(loop(), VARS, FEED)
    aero, body = w.ports["aero"], w.ports["body"]
    assert aero.in_vrs == [1, 2] and body.out_vrs == [2] and w.ports["ctrl"].out_vrs == [2]
    assert aero.copies == [(0, "body", 0), (1, "ctrl", 0)]
    assert w.sources["aero"] == ["body", "ctrl"] and w.sources["body"] == ["aero"]


def test_recorded_columns_point_into_the_raw_row():
    """Connected variables, signals and the record list are recorded once each; an input is
    read from its source's output, an Integer output one by one after the arrays."""
    sig = Signal("step", {"time": 0.5, "value": 0.0, "after": 1.0})
    system = loop(record=[("body", "h"), ("aero", "n")])
    w = plan(system, VARS, FEED)
    names = [f"{c}.{v}" for c, v in w.record]
    assert names == ["body.u", "aero.u", "ctrl.delta", "aero.delta", "aero.CL", "body.CL", "ctrl.u", "body.h",
                     "aero.n"]
    # raw row: body outputs (u, h), ctrl outputs (delta), aero outputs (CL), then aero.n read alone
    assert w.layout == [("out", "body"), ("out", "ctrl"), ("out", "aero")]
    assert w.columns == [0, 0, 2, 2, 3, 3, 0, 1, 4] and w.width == 5
    assert [(c, v.name) for c, v in w.reads] == [("aero", "n")]
    driven = System(components=[Component("aero", "aero.fmu")], signals={("aero", "u"): sig, ("aero", "delta"): sig},
                    record=[("aero", "CL")])
    w = plan(driven, VARS, FEED)
    assert w.layout == [("out", "aero"), ("in", "aero")] and w.columns == [1, 2, 0]
    assert [k for k, _, ft in w.ports["aero"].signals] == [0, 1]
