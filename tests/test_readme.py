"""The README's commands are true: CLI examples run, the CI test command is the README's."""
import os
import re
import shlex
from pathlib import Path

import pytest

from orchestrator.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
EXAMPLES = re.findall(r"^\$ airfoil-cosim (.+)$", README, flags=re.MULTILINE)


@pytest.mark.slow
@pytest.mark.parametrize("line", EXAMPLES)
def test_cli_example_runs(line, tmp_path, monkeypatch, capsys, request):
    """Every '$ airfoil-cosim ...' example in the README exits 0 (an example that runs FMUs finds
    the session's, current, where it looks for them: the build examples build their own)."""
    import shutil
    monkeypatch.chdir(tmp_path)
    if not line.startswith("build"):
        for fixture, folder in (("built_fmus", "build/fmus"), ("standalone_fmus", "build/fmus-standalone"),
                                ("fmi3_fmus", "build/fmus-standalone/fmi3")):
            fmi3 = "--fmi 3" in line or line.startswith("animate")
            if fixture == "built_fmus" or (fixture == "fmi3_fmus" and fmi3) or \
                    ("--standalone" in line and fixture == "standalone_fmus"):
                (tmp_path / folder).mkdir(parents=True)
                for path in request.getfixturevalue(fixture).values():
                    shutil.copy(path, tmp_path / folder)
    assert main(shlex.split(line)) == 0, capsys.readouterr().err


def test_there_are_examples():
    """The README shows at least the polar examples."""
    assert len(EXAMPLES) >= 4


def test_ci_runs_the_readme_test_command():
    """.ci/run takes its test command from the marked README line, which exists and runs pytest."""
    marker = README.index("<!-- test-command")
    block = README[marker:].split("```")[1]
    command = block.split("\n", 1)[1].strip()
    assert "pytest" in command and "pip install" in command
    assert "test-command" in (ROOT / ".ci" / "run").read_text()


def test_main_job_command_has_no_arguments():
    """The README's first set-up command installs and runs the main job with no arguments."""
    first = README.split("```bash", 1)[1].split("```", 1)[0].strip()
    assert first.endswith("&& airfoil-cosim")
    assert os.path.exists(ROOT / "pyproject.toml")


def test_fmpy_example_runs(tmp_path, built_fmus):
    """The README's `fmpy simulate` example runs on the FMUs its build line makes (the session's
    build; the build line is an example of its own) and writes its CSV."""
    import shutil
    import subprocess
    import sys
    line = re.findall(r"^\$ (fmpy simulate .+)$", README, flags=re.MULTILINE)[0]
    (tmp_path / "examples").mkdir()
    shutil.copy(ROOT / "examples" / "aerodynamics_input.csv", tmp_path / "examples")
    (tmp_path / "build" / "fmus").mkdir(parents=True)
    for path in built_fmus.values():
        shutil.copy(path, tmp_path / "build" / "fmus")
    args = shlex.split(line)
    done = subprocess.run([sys.executable, "-m", "fmpy"] + args[1:], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    out = (tmp_path / "aero.csv").read_text().splitlines()
    assert out[0].replace('"', "").startswith("time,CL,CM,alpha") and len(out) > 90, done.stderr


def test_the_python_sweep_example_is_the_example_script():
    """The README's sweep script is examples/sweep_from_python.py (which the example tests run)."""
    body = (ROOT / "examples" / "sweep_from_python.py").read_text()
    assert body[body.index("from fmus.build import ensure_built"):] in README
