"""The command line's standalone FMUs: `build --standalone`, and `run`, `export-ssp` and `sweep`
through them with --standalone."""
import csv
import json
import shutil
import zipfile

import numpy as np
import pytest

from fmus.build import MODELS, is_standalone
from orchestrator.cli import EXIT_INPUT, main


def test_build_standalone_writes_the_four_and_says_where(tmp_path, capsys):
    """`build --standalone --platforms linux64 --out DIR` writes the four standalone FMUs (linux64
    binaries only), one line each."""
    assert main(["build", "--standalone", "--platforms", "linux64", "--out", str(tmp_path)]) == 0
    paths = sorted(tmp_path.glob("*.fmu"))
    assert [p.stem for p in paths] == sorted(MODELS)
    assert all(is_standalone(p) for p in paths)
    with zipfile.ZipFile(tmp_path / "Aerodynamics.fmu") as z:
        assert [n for n in z.namelist() if n.startswith("binaries/")] == ["binaries/linux64/Aerodynamics.so"]
    assert capsys.readouterr().out.count("wrote ") == 4


def test_without_mingw_the_build_says_which_package_in_one_line(tmp_path, capsys, monkeypatch):
    """With no mingw-w64 on the machine the default build makes linux64 binaries and says, in one
    line, which Debian package adds win64."""
    import fmus.standalone as standalone
    which = shutil.which
    monkeypatch.setattr(standalone.shutil, "which", lambda cmd: None if "mingw" in cmd else which(cmd))
    assert main(["build", "--standalone", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("airfoil-cosim: warning: ") and "gcc-mingw-w64-x86-64-win32" in err[0]
    with zipfile.ZipFile(tmp_path / "Controller.fmu") as z:
        assert not any(n.startswith("binaries/win64") for n in z.namelist())


@pytest.mark.parametrize("argv, needle", [
    (["build", "--platforms", "linux64"], "--platforms is an option of the standalone build: add --standalone"),
    (["build", "--standalone", "--platforms", "mac64"], "unknown platform 'mac64': expected linux64, win64"),
    (["build", "--standalone", "--platforms", ","], "--platforms ',': name at least one of linux64, win64"),
])
def test_bad_build_options_are_one_line(tmp_path, capsys, argv, needle):
    """A platform option out of place, an unknown platform or none: one line naming it, exit status 1."""
    assert main([*argv, "--out", str(tmp_path)]) == EXIT_INPUT
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err
    assert not list(tmp_path.glob("*.fmu"))


@pytest.fixture
def standalone_dir(standalone_fmus, tmp_path):
    """A copy of the session's standalone FMUs: a folder the commands find current."""
    folder = tmp_path / "fmus-standalone"
    folder.mkdir()
    for path in standalone_fmus.values():
        shutil.copy(path, folder)
    return folder


def read_csv(path):
    with open(path, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_run_standalone_equals_the_python_run(built_fmus, standalone_dir, tmp_path):
    """`run D --standalone` runs through the standalone FMUs it finds, and its results file equals
    the default (Python FMUs) run's."""
    python_dir = next(iter(built_fmus.values())).parent
    assert main(["run", "D", "--standalone", "--fmu-dir", str(standalone_dir), "--out", str(tmp_path / "sa")]) == 0
    assert main(["run", "D", "--fmu-dir", str(python_dir), "--out", str(tmp_path / "py")]) == 0
    names, ours = read_csv(tmp_path / "sa" / "D.csv")
    names_py, theirs = read_csv(tmp_path / "py" / "D.csv")
    assert names == names_py and ours.shape == theirs.shape and len(ours) == 301
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


def test_run_standalone_builds_them_where_there_are_python_fmus(built_fmus, tmp_path, capsys):
    """A --fmu-dir holding the Python FMUs is rebuilt with the standalone ones (said on stderr)
    before `run --standalone` goes on."""
    folder = tmp_path / "fmus"
    folder.mkdir()
    for path in built_fmus.values():
        shutil.copy(path, folder)
    assert main(["run", "A", "--standalone", "--fmu-dir", str(folder), "--out", str(tmp_path / "out")]) == 0
    assert f"building the standalone FMUs into {folder}" in capsys.readouterr().err
    assert all(is_standalone(folder / f"{m}.fmu") for m in MODELS)


def test_export_ssp_standalone_packs_the_standalone_fmus(standalone_dir, tmp_path):
    """`export-ssp E2 --standalone` puts the standalone FMUs into the archive."""
    out = tmp_path / "e2.ssp"
    assert main(["export-ssp", "E2", "--standalone", "--fmu-dir", str(standalone_dir), "-o", str(out)]) == 0
    with zipfile.ZipFile(out) as z:
        for model in ("Aerodynamics", "BodyDynamics", "Controller"):
            (tmp_path / f"{model}.fmu").write_bytes(z.read(f"resources/{model}.fmu"))
            assert is_standalone(tmp_path / f"{model}.fmu")


def test_sweep_standalone_runs_its_variants_through_them(standalone_dir, tmp_path):
    """`sweep E2 --standalone` on one local Dask worker runs every variant through the standalone
    FMUs, and the pitch gain changes the result."""
    out = tmp_path / "sweep"
    assert main(["sweep", "E2", "--standalone", "--fmu-dir", str(standalone_dir), "--vary", "ctrl.delta_pos_deg=12,14",
                 "--stop", "0.5", "--workers", "1", "--out", str(out)]) == 0
    with open(out / "sweep.csv", encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 and all(r["status"] == "ok" for r in rows)
    assert rows[0]["body.q.final"] != rows[1]["body.q.final"]
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["totals"]["ok"] == 2
