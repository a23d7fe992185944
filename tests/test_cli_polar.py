"""The ``airfoil-cosim polar`` command: formats, ranges, flap options and one-line errors."""
import csv
import io
import json
import subprocess
import sys

import pytest

from orchestrator.cli import main, parse_alpha
from tests.factories import selig_text, write


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_polar_defaults_to_naca4415(capsys):
    """`polar` with no airfoil is a NACA 4415 polar table."""
    code, out, err = run(capsys, "polar")
    assert code == 0 and "NACA 4415" in out and "alpha_deg" in out


def test_json_has_the_documented_fields(capsys):
    """JSON is a list of objects with alpha_deg, cl, cm and cd; ranges include STOP."""
    code, out, _ = run(capsys, "polar", "NACA4415", "--alpha=-4:8:1", "--format", "json")
    rows = json.loads(out)
    assert code == 0 and len(rows) == 13
    assert rows[0]["alpha_deg"] == -4.0 and rows[-1]["alpha_deg"] == 8.0
    assert {"alpha_deg", "cl", "cm", "cd"} <= set(rows[0])


def test_csv_has_the_same_columns(capsys):
    """CSV carries the same columns and values as JSON."""
    _, out_csv, _ = run(capsys, "polar", "NACA23012", "--alpha", "0,2.5", "--format", "csv")
    _, out_json, _ = run(capsys, "polar", "NACA23012", "--alpha", "0,2.5", "--format", "json")
    rows = list(csv.DictReader(io.StringIO(out_csv)))
    ref = json.loads(out_json)
    assert [float(r["cl"]) for r in rows] == [r["cl"] for r in ref]


def test_flap_and_moment_reference(capsys):
    """--delta=-5 (trailing edge down) raises CL; --moment-ref moves the moment point."""
    _, plain, _ = run(capsys, "polar", "--alpha", "2", "--format", "json")
    _, flap, _ = run(capsys, "polar", "--alpha", "2", "--hinge", "0.7", "--delta=-5", "--format", "json")
    _, le, _ = run(capsys, "polar", "--alpha", "2", "--moment-ref", "0", "--format", "json")
    plain, flap, le = (json.loads(t)[0] for t in (plain, flap, le))
    assert flap["cl"] > plain["cl"] + 0.3
    assert le["cm"] == pytest.approx(plain["cm"] - 0.25 * plain["cl"] * 0.99939, abs=1e-4)


def test_dat_file_and_output_file(capsys, tmp_path):
    """A .dat path works as AIRFOIL and --output writes the file."""
    from airfoil_model import Airfoil
    path = write(tmp_path, "f.dat", selig_text(Airfoil.naca("0012", 120)))
    out_file = tmp_path / "polar.json"
    code, out, err = run(capsys, "polar", str(path), "--alpha", "0,4", "--format", "json",
                         "--output", str(out_file))
    rows = json.loads(out_file.read_text())
    assert code == 0 and out == "" and abs(rows[0]["cl"]) < 1e-9 and rows[1]["cl"] > 0.4


@pytest.mark.parametrize("argv, needle", [
    (["polar", "NACA9999x"], "unknown NACA designation"),
    (["polar", "missing.dat"], "missing.dat: cannot read"),
    (["polar", "--alpha", "1:2"], "--alpha '1:2'"),
    (["polar", "--alpha=-4:8:0"], "STEP must be finite and non-zero"),
    (["polar", "--alpha", "5:1:1"], "does not go from"),
    (["polar", "--panels", "4"], "n_panels must be an integer >= 8"),
    (["polar", "--delta", "40"], "delta = 40 deg"),
    (["polar", "--hinge", "0.2", "--delta", "5"], "hinge_x = 0.2"),
    (["polar", "--format", "xml"], "invalid choice"),
    (["fly"], "invalid choice"),
])
def test_errors_are_one_line(capsys, argv, needle):
    """Bad input gives one line on stderr naming the problem and a non-zero exit."""
    code, out, err = run(capsys, *argv)
    assert code != 0 and out == ""
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_parse_alpha_ranges():
    """Ranges include STOP and survive floating-point steps."""
    assert parse_alpha("-10:10:0.1")[-1] == 10.0 and len(parse_alpha("-10:10:0.1")) == 201
    assert parse_alpha("3,1,2") == [3.0, 1.0, 2.0]
    assert parse_alpha("4:0:-2") == [4.0, 2.0, 0.0]


def test_console_script_process():
    """The installed entry point runs as a process and exits 0 (and 1 on bad input)."""
    ok = subprocess.run([sys.executable, "-m", "orchestrator.cli", "polar", "--alpha", "0"],
                        capture_output=True, text=True)
    bad = subprocess.run([sys.executable, "-m", "orchestrator.cli", "polar", "NACA1"],
                         capture_output=True, text=True)
    assert ok.returncode == 0 and "NACA 4415" in ok.stdout
    assert bad.returncode == 1 and bad.stderr.startswith("airfoil-cosim: error:")
