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
            fmi3 = "--fmi 3" in line or line.startswith("animate") or "--plot" in line  # --plot: the flow figure
            if fixture == "built_fmus" or (fixture == "fmi3_fmus" and fmi3) or \
                    ("--standalone" in line and fixture == "standalone_fmus"):
                (tmp_path / folder).mkdir(parents=True)
                for path in request.getfixturevalue(fixture).values():
                    shutil.copy(path, tmp_path / folder)
    assert main(shlex.split(line)) == 0, capsys.readouterr().err


def test_there_are_examples():
    """The README shows a polar and a run on the command line."""
    assert any(e.startswith("polar") for e in EXAMPLES) and any(e.startswith("run") for e in EXAMPLES)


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


def test_the_python_sweep_example_is_the_example_script():
    """The sweeps page's script is examples/sweep_from_python.py (which the example tests run)."""
    body = (ROOT / "examples" / "sweep_from_python.py").read_text()
    page = (ROOT / "docs" / "guide" / "sweeps.md").read_text()
    assert body[body.index("from fmus.build import ensure_built"):] in page


def test_the_readme_is_a_front_page():
    """The README stays a front page: at most 200 lines, its picture and its links into docs/ exist."""
    assert len(README.splitlines()) <= 200
    targets = re.findall(r"\]\((docs/[^)#]+)(?:#[^)]*)?\)", README)
    assert targets and all((ROOT / t).exists() for t in targets), [t for t in targets if not (ROOT / t).exists()]
