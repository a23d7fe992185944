"""Many FMUs in one process: any sequence of our FMUs, in a Python process and in a C host."""
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from tests.fmi_hosts import Plan, compile_host, run_host

SEQUENCE_SCRIPT = textwrap.dedent("""
    import itertools, sys
    import fmpy
    paths = dict(arg.split("=", 1) for arg in sys.argv[1:])
    first = {}
    orders = [("Aerodynamics", "Controller", "BodyDynamics"), ("Controller", "BodyDynamics", "Aerodynamics"),
              ("BodyDynamics", "Aerodynamics", "Aerodynamics", "Controller", "Controller"),
              ("Aerodynamics2", "Aerodynamics", "Controller2", "BodyDynamics2", "Controller")]
    for order in orders:
        for key in order:
            # simulate_fmu extracts the FMU into a new temporary folder and deletes it afterwards
            r = fmpy.simulate_fmu(paths[key], stop_time=0.05, output_interval=0.01,
                                  start_values={"n_panels": 40, "u": 10.0} if key.startswith("Aero") else {})
            values = [float(r[-1][name]) for name in r.dtype.names]
            model = key.rstrip("2")
            first.setdefault(model, values)
            assert values == first[model], (key, values, first[model])
            print("ok", key, values[1])
    print("done")
""")


def test_fmpy_simulates_any_sequence_of_our_fmus_in_one_process(built_fmus, tmp_path):
    """fmpy.simulate_fmu over the FMUs in several orders, the same model again, and a second
    build from another folder, in one fresh interpreter: every run succeeds and each model gives
    the same result every time (each extraction is deleted after its run)."""
    from fmus.build import build_fmus
    second = {p.stem + "2": p for p in build_fmus(tmp_path / "second_build")}
    args = [f"{k}={v}" for k, v in {**built_fmus, **second}.items()]
    done = subprocess.run([sys.executable, "-c", SEQUENCE_SCRIPT, *args], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and "done" in done.stdout, done.stdout + done.stderr[-3000:]
    assert done.stdout.count("ok ") == 16


def test_two_different_fmus_one_after_another_in_this_process(built_fmus):
    """The reported failure: Aerodynamics then Controller through fmpy.simulate_fmu in one
    (already busy) interpreter."""
    import fmpy
    r1 = fmpy.simulate_fmu(str(built_fmus["Aerodynamics"]), stop_time=0.02, output_interval=0.01,
                           start_values={"n_panels": 40, "u": 10.0})
    r2 = fmpy.simulate_fmu(str(built_fmus["Controller"]), stop_time=0.02, output_interval=0.01)
    assert r1["CL"][-1] > 0 and np.isfinite(r2["delta"][-1])


def test_a_c_host_runs_any_sequence_of_our_fmus(built_fmus, tmp_path):
    """One C host process (no Python in it) runs Aerodynamics, Controller, BodyDynamics, the
    Aerodynamics again from a new extraction after the first was deleted, and two builds from
    different folders: every run succeeds and each model's runs are equal."""
    from fmus.build import build_fmus
    second = {p.stem: p for p in build_fmus(tmp_path / "second_build")}
    host = compile_host(tmp_path)
    plan = Plan(tmp_path / "work")
    plan.folder.mkdir()
    rec = {"Aerodynamics": ("CL", "CM"), "Controller": ("delta",), "BodyDynamics": ("theta", "h")}
    start = {"Aerodynamics": {"n_panels": 40, "u": 12.0, "w": 0.8}, "Controller": {"mode": "pid", "theta": -0.01},
             "BodyDynamics": {"CL": 0.3}}
    sequence = [("a1", built_fmus, "Aerodynamics"), ("c1", built_fmus, "Controller"),
                ("b1", built_fmus, "BodyDynamics"), ("a2", built_fmus, "Aerodynamics"),
                ("c2", second, "Controller"), ("a3", second, "Aerodynamics"), ("b2", second, "BodyDynamics")]
    for name, build, model in sequence:
        plan.fmu(name, build[model], **start[model]).record(name, *rec[model]).run(0.0, 0.01, 10).remove(name).clear()
    runs, status, log = run_host(host, plan)
    assert status == 0, log
    assert len(runs) == len(sequence)
    by_model = {}
    for (_, _, model), rows in zip(sequence, runs):
        by_model.setdefault(model, rows)
        np.testing.assert_array_equal(rows, by_model[model])
    assert pytest.approx(by_model["Controller"][-1][1]) == 3 * 0.01
