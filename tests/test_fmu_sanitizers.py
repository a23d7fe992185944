"""The FMU binaries under AddressSanitizer and UndefinedBehaviorSanitizer (gcc), once per suite."""
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from tests.factories import scenario_system
from tests.fmi_hosts import Plan, compile_host, run_host, sanitizer_env, system_plan

FLAGS = ("-fsanitize=address,undefined", "-fno-omit-frame-pointer", "-fno-sanitize-recover=undefined")
FINDINGS = ("ERROR: AddressSanitizer", "runtime error:", "ERROR: LeakSanitizer")


def _runtime(name):
    path = subprocess.run(["gcc", f"-print-file-name={name}"], capture_output=True, text=True).stdout.strip()
    return path if os.path.isabs(path) and Path(path).exists() else None


@pytest.fixture(scope="module")
def sanitized(tmp_path_factory):
    """The FMUs (the suite's build, flags added) and the C host, compiled with the sanitizers: the
    Python FMUs, and the standalone ones (linux64) as ``fmus["standalone"]``."""
    if not (_runtime("libasan.so") and _runtime("libubsan.so")):
        pytest.skip("gcc's sanitizer runtimes are not installed")
    folder = tmp_path_factory.mktemp("sanitized")
    env = dict(os.environ, AFC_EXTRA_CFLAGS=" ".join(FLAGS))
    fmus = {}
    for flavour, options in (("python", ""), ("standalone", ", standalone=True, platforms=('linux64',), fmi=(2, 3)")):
        done = subprocess.run([sys.executable, "-c", "import sys; from fmus.build import build_fmus; "
                               f"[print(p) for p in build_fmus(sys.argv[1]{options})]", str(folder / flavour)],
                              capture_output=True, text=True, env=env, timeout=300, check=True)
        paths = [Path(p) for p in done.stdout.split()]
        fmus[flavour] = {p.stem: p for p in paths if p.parent.name != "fmi3"}
        if flavour == "standalone":
            fmus["fmi3"] = {p.stem: p for p in paths if p.parent.name == "fmi3"}
    return fmus, compile_host(folder, FLAGS), folder


def clean(log):
    assert not any(f in log for f in FINDINGS), log[-6000:]


@pytest.mark.slow
@pytest.mark.parametrize("flavour", ("python", "standalone"))
def test_c_host_runs_are_clean(sanitized, tmp_path, flavour):
    """Each FMU alone (twice in one process; the aerodynamics on its compiled kernels), the closed
    loop and (Python FMUs) a missing runtime, under ASan and UBSan: the results are right and the
    sanitizers report nothing."""
    every, host, _ = sanitized
    fmus = every[flavour]
    # The Aerodynamics FMU on its compiled kernels, shedding a wake from an impulsive start that
    # travels 24 chords in 60 steps: vortices near the body and far (its multipole), merged.
    aero = {"n_panels": 40, "kernels": "compiled", "start_mode": "impulsive", "u": 40.0, "w": 2.0}
    for model, start, rec, steps in [("Aerodynamics", aero, "CL", 60),
                                     ("BodyDynamics", {"CL": 0.3}, "h", 20),
                                     ("Controller", {"mode": "pid", "theta": -0.01}, "delta", 20),
                                     ("TypicalSection", {"alpha0": 0.02, "L": 5.0}, "pitch", 20)]:
        plan = Plan(tmp_path / model)
        plan.folder.mkdir()
        plan = plan.fmu("m", fmus[model], **start).record("m", rec).run(0.0, 0.01, steps, 2)
        runs, status, log = run_host(host, plan, sanitizer_env())
        assert status == 0, log
        clean(log)
        np.testing.assert_array_equal(runs[0], runs[1])
    system, _ = scenario_system("E2", fmus, stop=0.2, algorithm="jacobi")
    (tmp_path / "loop").mkdir()
    runs, status, log = run_host(host, system_plan(tmp_path / "loop", system, [("body", "theta")]).run(0.0, 0.01, 20),
                                 sanitizer_env())
    assert status == 0 and len(runs[0]) == 21, log
    clean(log)
    if flavour == "standalone":
        return
    (tmp_path / "missing").mkdir()
    plan = Plan(tmp_path / "missing").fmu("m", fmus["Controller"]).run(0.0, 0.01, 1)
    runs, status, log = run_host(host, plan, dict(sanitizer_env(), AFC_PYTHON_LIBRARY="/nonexistent/libpython.so"))
    assert status == 3 and "cannot load the Python runtime" in log
    clean(log)


@pytest.mark.slow
@pytest.mark.parametrize("flavour", ("python", "standalone", "fmi3"))
def test_random_calls_are_clean(sanitized, flavour):
    """The fuzz drivers (tests/fuzz_fmi.py; tests/fuzz_fmi3.py for the FMI 3.0 FMUs) against the
    sanitized binaries: no finding."""
    every, _, folder = sanitized
    unzipped = []
    for model, path in sorted(every[flavour].items()):
        with zipfile.ZipFile(path) as z:
            z.extractall(folder / "fuzz" / flavour / model)
        unzipped.append(str(folder / "fuzz" / flavour / model))
    preload = f"{_runtime('libasan.so')}:{_runtime('libubsan.so')}"
    env = dict(os.environ, LD_PRELOAD=preload, **{k: v for k, v in sanitizer_env().items() if k != "PATH"})
    driver = "tests.fuzz_fmi3" if flavour == "fmi3" else "tests.fuzz_fmi"
    done = subprocess.run([sys.executable, "-W", "ignore", "-m", driver, "7", "2000", *unzipped],
                          capture_output=True, text=True, timeout=300, env=env, cwd=str(Path(__file__).parent.parent))
    assert done.returncode == 0 and done.stdout.rstrip().endswith("done"), done.stdout[-2000:] + done.stderr[-4000:]
    assert "bad status" not in done.stdout
    clean(done.stderr)




_COMPILED_LOOP_RUNS = """
import sys
from pathlib import Path

from orchestrator import fixed_steps
from orchestrator.master import Master, RunError
from orchestrator.system import Signal
from tests.factories import scenario_system

fixed_steps._candidates = lambda: iter([Path(sys.argv[1])])
fmus = {p.stem: p for p in map(Path, sys.argv[2:])}
for name, options in (("E2", {"algorithm": "jacobi"}), ("E2", {}), ("B1", {})):
    system, _ = scenario_system(name, fmus, stop=0.6, **options)
    result = Master(system, loop="compiled").run()
    print(name, result.stats["loop"], len(result.times))
system, _ = scenario_system("E1", fmus, stop=0.3)  # a discard inside a chunk
system.connections = [c for c in system.connections if c.dst not in (("aero", "u"), ("aero", "w"))]
system.signals[("aero", "u")] = Signal("step", {"time": 0.1, "value": 56.0, "after": 0.0})
system.signals[("aero", "w")] = Signal("step", {"time": 0.1, "value": 5.9, "after": 0.0})
try:
    Master(system, loop="compiled").run()
except RunError as exc:
    print("stopped", len(exc.result.times), str(exc)[:33])
print("done")
"""


@pytest.mark.slow
def test_compiled_master_loop_is_clean(sanitized, monkeypatch):
    """The master's compiled loop (fixed_steps.c built with the sanitizers) stepping the sanitized
    FMUs: Jacobi and Gauss-Seidel with three FMUs, signals and an Integer read, and a discard
    inside a chunk. The runs end as expected and the sanitizers report nothing."""
    from airfoil_model.kernel_build import compile_kernels
    from orchestrator import fixed_steps
    every, _, folder = sanitized
    fmus = every["python"]
    monkeypatch.setenv("AFC_EXTRA_CFLAGS", " ".join(FLAGS))
    lib = compile_kernels(folder / "loop" / fixed_steps.LIBRARY, fixed_steps.SOURCE)
    preload = f"{_runtime('libasan.so')}:{_runtime('libubsan.so')}"
    run_env = dict(os.environ, LD_PRELOAD=preload, **{k: v for k, v in sanitizer_env().items() if k != "PATH"})
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", _COMPILED_LOOP_RUNS, str(lib),
                           *(str(p) for p in fmus.values())], capture_output=True, text=True, timeout=300,
                          env=run_env, cwd=str(Path(__file__).parent.parent))
    assert done.returncode == 0 and done.stdout.rstrip().endswith("done"), done.stdout[-2000:] + done.stderr[-4000:]
    runs = done.stdout.split("\n")[:4]
    assert runs == ["E2 compiled 61", "E2 compiled 61", "B1 compiled 121",
                    "stopped 11 FMU aero: doStep returned discard"], done.stdout
    clean(done.stderr)
