"""Sweeps through Dask: a real scheduler and workers on 127.0.0.1, local clusters, failures, resume."""
import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from orchestrator.cli import main
from tests.factories import write

STARTUP_S = 60.0  # the scheduler and workers must be up within this
TEST_S = 300  # and a test using them must end within this
SHORT = ["--stop", "0.5"]  # 50 coupled steps of E2 per variant


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _too_long(signum, frame):
    raise TimeoutError(f"the sweep test took more than {TEST_S} s")


def _stop(procs):
    for p in procs:
        p.terminate()
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


@pytest.fixture
def dask_cluster(tmp_path):
    """``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 (stopped after the test)."""
    from distributed import Client
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    worker = [sys.executable, "-m", "distributed.cli.dask_worker"]
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("scheduler", "w1", "w2")]
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED="False")  # as the README advises
    procs = [subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=logs[0], stderr=subprocess.STDOUT, cwd=tmp_path)]
    try:
        deadline = time.monotonic() + STARTUP_S
        while time.monotonic() < deadline:
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", port)) == 0:
                    break
            time.sleep(0.2)
        for k, name in enumerate(("w1", "w2")):
            procs.append(subprocess.Popen(worker + [address, "--host", "127.0.0.1", "--nworkers", "1",
                                                    "--nthreads", "1", "--name", name, "--no-dashboard"],
                                          stdout=logs[k + 1], stderr=subprocess.STDOUT, cwd=tmp_path, env=env))
        with Client(address, timeout=STARTUP_S) as client:
            client.wait_for_workers(2, timeout=STARTUP_S)
        signal.signal(signal.SIGALRM, _too_long)
        signal.alarm(TEST_S)
        yield address
    finally:
        signal.alarm(0)
        _stop(procs)
        for log in logs:
            log.close()


def _rows(folder: Path) -> list[dict]:
    with open(folder / "sweep.csv", encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def _fmu_dir(built_fmus) -> str:
    return str(next(iter(built_fmus.values())).parent)


@pytest.mark.slow
def test_a_scheduler_and_two_workers_give_the_one_worker_results(built_fmus, dask_cluster, tmp_path):
    """Runs are deterministic: 8 variants on two remote workers give every metric of one local worker."""
    args = ["sweep", "E2", "--vary", "ctrl.delta_pos_deg=11:14:1", "--vary", "body.I=5e4,6.38e4",
            "--fmu-dir", _fmu_dir(built_fmus), *SHORT]
    assert main(args + ["--scheduler", dask_cluster, "--out", str(tmp_path / "remote")]) == 0
    assert main(args + ["--workers", "1", "--out", str(tmp_path / "local")]) == 0
    remote, local = _rows(tmp_path / "remote"), _rows(tmp_path / "local")
    assert len(remote) == len(local) == 8 and all(r["status"] == "ok" for r in remote + local)
    assert len({r["worker"] for r in remote}) == 2  # both workers ran variants
    skip = {"worker", "wall_s"}
    for a, b in zip(remote, local):
        assert {k: v for k, v in a.items() if k not in skip} == {k: v for k, v in b.items() if k not in skip}
    # The pitch moment of inertia matters: the runs differ between I values.
    assert remote[0]["body.q.final"] != remote[1]["body.q.final"]
    doc = json.loads((tmp_path / "remote" / "sweep.json").read_text())
    assert doc["engine"] == {"kind": "scheduler", "address": dask_cluster, "workers": 2}
    assert doc["totals"]["ok"] == 8 and doc["totals"]["failed"] == 0


@pytest.mark.slow
def test_python_api_takes_a_client(built_fmus, dask_cluster):
    """orchestrator.sweep on a given Client returns rows whose moment transfer is exact: dCM = CL dx."""
    from distributed import Client

    from orchestrator.cli import SCENARIO_DIR
    from orchestrator.scenario import load
    from orchestrator.sweep import Metric, sweep
    system = load(SCENARIO_DIR / "D_uncontrolled.toml", lambda name, base: built_fmus[name])[0]
    system.stop = 0.05
    variants = [{"aero.x_cg": x} for x in (0.2, 0.25, 0.35)]
    with Client(dask_cluster, timeout=STARTUP_S) as client:
        rows = sweep(system, variants, client=client,
                     metrics=[Metric("cm0", "aero.CM", "initial"), Metric("cl0", "aero.CL", "initial")])
    assert [r["variant"] for r in rows] == [0, 1, 2] and all(r["status"] == "ok" for r in rows)
    # At zero incidence the force is the lift (normal to the chord, plus the small pressure
    # drag along it): the moment about x_cg moves by CL * dx (chord 1).
    for r in rows[1:]:
        dx = r["aero.x_cg"] - rows[0]["aero.x_cg"]
        assert r["cm0"] - rows[0]["cm0"] == pytest.approx(rows[0]["cl0"] * dx, rel=1e-9)


@pytest.mark.slow
def test_failed_variants_are_rows_and_resume_runs_only_them(built_fmus, tmp_path, capsys):
    """A variant that cannot fly (no airspeed) is a failed row naming the FMU and time; exit 1; resume reruns it."""
    out = tmp_path / "out"
    args = ["sweep", "E2", "--vary", "body.u0=0,56.31,50", "--workers", "2", "--fmu-dir", _fmu_dir(built_fmus),
            "--out", str(out), "--keep-series", *SHORT]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "1 of 3 variants failed" in err and "Traceback" not in err
    rows = _rows(out)
    assert [r["status"] for r in rows] == ["failed", "ok", "ok"]
    assert rows[0]["message"].startswith("FMU aero: doStep returned discard at t = ")
    assert float(rows[2]["body.V.final"]) < float(rows[1]["body.V.final"])  # slower start, slower end
    assert sorted(p.name for p in (out / "series").iterdir()) == [f"variant-0000{k}.csv" for k in range(3)]
    ok_before = {r["variant"]: r for r in rows if r["status"] == "ok"}
    assert main(args + ["--resume"]) == 1
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["totals"]["resumed"] == 2 and doc["totals"]["finished"] == 3
    after = _rows(out)
    assert {r["variant"]: r for r in after if r["status"] == "ok"} == ok_before  # kept as they were
    assert after[0]["status"] == "failed" and after[0]["worker"] != ""  # run again


@pytest.mark.slow
def test_sweep_file_with_metrics_and_plots(built_fmus, tmp_path):
    """A sweep file's windowed metric is the height change from h0 = 1000 m that the run records; its map is drawn."""
    pytest.importorskip("matplotlib")
    spec = write(tmp_path, "s.toml", 'scenario = "E2"\nstop = 0.5\n[vary]\n"body.u0" = [52.0, 56.31]\n'
                 '"ctrl.delta_pos_deg" = [12.0, 13.86]\n[metrics.sink]\nof = "body.h"\nstat = "change"\n'
                 'window = [0.0, 0.5]\n')
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "--workers", "2", "--fmu-dir", _fmu_dir(built_fmus), "--out", str(out),
                 "--plot"]) == 0
    rows = _rows(out)
    assert len(rows) == 4 and (out / "sweep_sink.png").stat().st_size > 1000
    for r in rows:
        assert float(r["sink"]) == pytest.approx(float(r["body.h.final"]) - 1000.0, abs=1e-9)
        assert float(r["sink"]) < 0.0  # the paper's E2 loses height from the start
    assert len({r["sink"] for r in rows}) == 4


def test_bad_sweeps_are_refused_before_anything_runs(built_fmus, tmp_path, capsys):
    """Unknown scenarios, names fixed by the structure and empty ranges: one line, exit 1, no folder."""
    fmu_dir = _fmu_dir(built_fmus)
    cases = [(["NOPE", "--vary", "a.b=1"], "unknown scenario 'NOPE'"),
             (["E2", "--vary", "aero.delta=1,2"], "driven by a connection"),
             (["E2", "--vary", "ctrl.kp=3:1:1"], "empty range"),
             (["E2", "--vary", "body.nope=1"], "no variable 'nope'"),
             (["E2"], "nothing to vary")]
    for argv, needle in cases:
        out = tmp_path / "never"
        assert main(["sweep", *argv, "--fmu-dir", fmu_dir, "--out", str(out)]) == 1
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and needle in err and not out.exists()


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_line_and_writes_nothing(built_fmus, tmp_path, capsys):
    """A scheduler address where nothing listens: one line naming it, exit 1, no results folder."""
    address = f"tcp://127.0.0.1:{_free_port()}"
    out = tmp_path / "never"
    assert main(["sweep", "E2", "--vary", "ctrl.kp=1,2", "--scheduler", address, "--fmu-dir", _fmu_dir(built_fmus),
                 "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"cannot reach the Dask scheduler at {address}" in err and not out.exists()
