"""``airfoil-cosim run --check``: a run compared with its scenario's [expect] table."""
import pytest

from orchestrator.cli import main
from orchestrator.scenario import load
from orchestrator.system import ScenarioError
from tests.factories import write

STEADY = ("stop = 0.2\nstep = 0.01\nrecord = ['aero.CL', 'aero.alpha']\n"
          "[components.aero]\nfmu = {fmu!r}\n"
          "parameters = {{ n_panels = 60, u = 10.0, w = 0.5, q = 0.0, theta = 0.0, delta = 0.0 }}\n"
          "[expect]\nconstant = {names}\n")


def test_steady_flow_passes_its_constant_check(built_fmus, tmp_path, capsys):
    """Scenario A, started from the steady solution in constant flow, keeps CL and CM constant."""
    assert main(["run", "A", "--check", "--out", str(tmp_path), "--fmu-dir", str(tmp_path / "fmus")]) == 0
    out = capsys.readouterr().out
    assert "check aero.CL constant: ok" in out and "check aero.CM constant: ok" in out


def test_an_unmet_expectation_fails_the_run(built_fmus, tmp_path, capsys):
    """An impulsive start does not keep CL constant: --check says which check failed, exit 1."""
    text = STEADY.format(fmu=str(built_fmus["Aerodynamics"]), names="['aero.CL', 'aero.alpha']")
    path = write(tmp_path, "s.toml", text.replace("n_panels = 60,", "n_panels = 60, start_mode = 'impulsive',"))
    assert main(["run", str(path), "--check", "--out", str(tmp_path / "out")]) == 1
    captured = capsys.readouterr()
    assert "check aero.CL constant: FAILED" in captured.out and "check aero.alpha constant: ok" in captured.out
    assert "1 expectation(s) not met" in captured.err


def test_unknown_checks_are_refused_by_name(built_fmus, tmp_path):
    """An [expect] key that is not a known check is a scenario error naming it."""
    text = STEADY.format(fmu=str(built_fmus["Aerodynamics"]), names="['aero.CL']") + "rising = ['aero.CL']\n"
    with pytest.raises(ScenarioError, match="unknown check rising"):
        load(write(tmp_path, "s.toml", text), lambda fmu, base: fmu)
