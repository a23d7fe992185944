"""The master refuses systems and scenario files that cannot run, with clear messages."""
import pytest

from orchestrator.master import Master, RunError
from orchestrator.scenario import load
from orchestrator.system import Component, Connection, ScenarioError, System
from tests.factories import write


def aero_body(built_fmus, connections, **kw):
    comps = [Component("aero", str(built_fmus["Aerodynamics"]), {"delta": 0.0}),
             Component("body", str(built_fmus["BodyDynamics"]), {})]
    return System(comps, connections, **kw)


LOOP = [Connection(("body", n), ("aero", n)) for n in ("u", "w", "q", "theta")] + \
       [Connection(("aero", n), ("body", n)) for n in ("CL", "CD", "CM")]


@pytest.mark.parametrize("connections, needle", [
    (LOOP[:-1] + [Connection(("aero", "CMX"), ("body", "CM"))], "has no variable 'CMX'"),
    (LOOP[:-1] + [Connection(("wing", "CM"), ("body", "CM"))], "unknown component 'wing'"),
    (LOOP[:-1] + [Connection(("aero", "u"), ("body", "CM"))], "is an input, not an output"),
    (LOOP[:-1] + [Connection(("aero", "CM"), ("body", "u"))], "is an output, not an input"),
    (LOOP[:-1] + [Connection(("aero", "V"), ("body", "CM"))], "unit mismatch (m/s -> 1)"),
    (LOOP[:-1], "input body.CM is not connected"),
    (LOOP + [Connection(("aero", "CD"), ("body", "CM"))], "already fed by"),
])
def test_bad_connections(built_fmus, connections, needle):
    """Unknown names, wrong causality, unit mismatch, unconnected and doubly fed inputs."""
    with pytest.raises(RunError, match=None) as info:
        Master(aero_body(built_fmus, connections)).run()
    assert needle in str(info.value)


def test_duplicate_instance_names(built_fmus):
    """Two components with one name are refused before anything runs."""
    comps = [Component("x", str(built_fmus["BodyDynamics"])), Component("x", str(built_fmus["BodyDynamics"]))]
    with pytest.raises(RunError, match="duplicate component name"):
        Master(System(comps, [])).run()


@pytest.mark.parametrize("text, needle", [
    ("stop = 1.0\n[components.a\n", "invalid TOML"),
    ("stopp = 1.0\n[components.a]\nfmu = 'Aerodynamics'\n", "unknown key(s) stopp"),
    ("stop = 1.0\n", "no [components] table"),
    ("[components.a]\nparameters = {}\n", "needs an 'fmu' entry"),
    ("connections = [['a.u']]\n[components.a]\nfmu = 'x.fmu'\n", "expected [\"from.output\""),
    ("[components.a]\nfmu = 'x.fmu'\n[signals.'a.u']\nkind = 'spline'\n", "'kind' must be one of"),
    ("[components.a]\nfmu = 'x.fmu'\nparameters = { theta_deg = 'ten' }\n", "is not a number of degrees"),
])
def test_bad_scenario_files(tmp_path, text, needle):
    """Malformed scenario files are refused with the file named and the problem said."""
    path = write(tmp_path, "bad.toml", text)
    with pytest.raises(ScenarioError) as info:
        load(path)
    assert str(path) in str(info.value) and needle in str(info.value)


def test_degrees_are_converted_at_the_edge(tmp_path):
    """`_deg` and `_deg_s` keys become radians for the variable without the suffix."""
    path = write(tmp_path, "s.toml", "[components.a]\nfmu = 'x.fmu'\n"
                 "parameters = { theta0_deg = 90.0, rate_limit_deg_s = 180.0, m = 2.0 }\n")
    system, _ = load(path)
    p = system.components[0].parameters
    assert p == pytest.approx({"theta0": 1.5707963267948966, "rate_limit": 3.141592653589793, "m": 2.0})


def test_cli_errors_are_one_line(capsys, tmp_path):
    """A bad scenario on the command line is one line on stderr and exit status 1."""
    from orchestrator.cli import main
    path = write(tmp_path, "bad.toml", "stop = [\n")
    assert main(["run", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "invalid TOML" in err
    assert main(["run", "Z9"]) == 1
    assert "unknown scenario 'Z9'" in capsys.readouterr().err


def test_optional_inputs_may_stay_at_their_start(built_fmus):
    """An input its FMU annotates optional (the gust: still air) may be left unconnected; others may not."""
    from fmus.build import TOOL as BUILD_TOOL
    from orchestrator.fmu import TOOL, describe
    assert TOOL == BUILD_TOOL  # the annotation the build writes is the one the master reads
    variables = describe(built_fmus["Aerodynamics"])[0]
    assert variables["w_gust"].optional and not variables["u"].optional
    assert describe(built_fmus["TypicalSection"])[0]["D"].optional
    r = Master(aero_body(built_fmus, LOOP, stop=0.02)).run()  # w_gust unconnected: runs
    assert r.stats["accepted"] == 2
