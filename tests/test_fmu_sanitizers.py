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
    """The three FMUs (the suite's build, flags added) and the C host, compiled with the sanitizers."""
    if not (_runtime("libasan.so") and _runtime("libubsan.so")):
        pytest.skip("gcc's sanitizer runtimes are not installed")
    folder = tmp_path_factory.mktemp("sanitized")
    env = dict(os.environ, AFC_EXTRA_CFLAGS=" ".join(FLAGS))
    done = subprocess.run([sys.executable, "-c", "import sys; from fmus.build import build_fmus; "
                           "[print(p) for p in build_fmus(sys.argv[1])]", str(folder / "fmus")],
                          capture_output=True, text=True, env=env, timeout=300, check=True)
    fmus = {Path(p).stem: Path(p) for p in done.stdout.split()}
    return fmus, compile_host(folder, FLAGS), folder


def clean(log):
    assert not any(f in log for f in FINDINGS), log[-6000:]


@pytest.mark.slow
def test_c_host_runs_are_clean(sanitized, tmp_path):
    """Each FMU alone (twice in one process; the aerodynamics on its compiled kernels), the closed
    loop and a missing runtime, under ASan and UBSan: the results are right and the sanitizers
    report nothing."""
    fmus, host, _ = sanitized
    # The Aerodynamics FMU on its compiled kernels, shedding a wake from an impulsive start that
    # travels 24 chords in 60 steps: vortices near the body and far (its multipole), merged.
    aero = {"n_panels": 40, "kernels": "compiled", "start_mode": "impulsive", "u": 40.0, "w": 2.0}
    for model, start, rec, steps in [("Aerodynamics", aero, "CL", 60),
                                     ("BodyDynamics", {"CL": 0.3}, "h", 20),
                                     ("Controller", {"mode": "pid", "theta": -0.01}, "delta", 20)]:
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
    (tmp_path / "missing").mkdir()
    plan = Plan(tmp_path / "missing").fmu("m", fmus["Controller"]).run(0.0, 0.01, 1)
    runs, status, log = run_host(host, plan, dict(sanitizer_env(), AFC_PYTHON_LIBRARY="/nonexistent/libpython.so"))
    assert status == 3 and "cannot load the Python runtime" in log
    clean(log)


@pytest.mark.slow
def test_random_calls_are_clean(sanitized):
    """The fuzz driver (tests/fuzz_fmi.py) against the sanitized binaries: no finding."""
    fmus, _, folder = sanitized
    unzipped = []
    for model, path in sorted(fmus.items()):
        with zipfile.ZipFile(path) as z:
            z.extractall(folder / "fuzz" / model)
        unzipped.append(str(folder / "fuzz" / model))
    preload = f"{_runtime('libasan.so')}:{_runtime('libubsan.so')}"
    env = dict(os.environ, LD_PRELOAD=preload, **{k: v for k, v in sanitizer_env().items() if k != "PATH"})
    done = subprocess.run([sys.executable, "-W", "ignore", "-m", "tests.fuzz_fmi", "7", "2000", *unzipped],
                          capture_output=True, text=True, timeout=300, env=env, cwd=str(Path(__file__).parent.parent))
    assert done.returncode == 0 and done.stdout.rstrip().endswith("done"), done.stdout[-2000:] + done.stderr[-4000:]
    assert "bad status" not in done.stdout
    clean(done.stderr)


