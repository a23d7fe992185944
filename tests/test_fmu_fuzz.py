"""Random FMI calls, legal and illegal, never kill the host and always get an FMI status."""
import ast
import subprocess
import sys
import zipfile

import pytest

SEEDS = (1, 2, 3)
CALLS = 3000


FIXTURES = {"python": "built_fmus", "standalone": "standalone_fmus", "fmi3": "fmi3_fmus"}
DRIVERS = {"python": "tests.fuzz_fmi", "standalone": "tests.fuzz_fmi", "fmi3": "tests.fuzz_fmi3"}


@pytest.fixture(scope="module", params=tuple(FIXTURES))
def unzipped(request, tmp_path_factory):
    """Each flavour's FMUs in turn (the FMI 3.0 ones last), extracted, and their fuzz driver."""
    fmus = request.getfixturevalue(FIXTURES[request.param])
    folder = tmp_path_factory.mktemp(f"fuzz_{request.param}")
    out = []
    for model, path in sorted(fmus.items()):
        with zipfile.ZipFile(path) as z:
            z.extractall(folder / model)
        out.append(str(folder / model))
    return DRIVERS[request.param], out


@pytest.mark.parametrize("seed", SEEDS)
def test_random_fmi_calls_never_kill_the_host(unzipped, seed):
    """A child process drives 3000 random FMI calls into every FMU (NULLs, huge and unknown
    value references, NaN times, negative steps, freed instances, garbage, truncated and foreign
    states; FMI 3.0: wrong nValues for an array, structural parameters out of Configuration Mode,
    types the FMUs have none of): it lives, ends normally within the time bound, and every status
    is an FMI status."""
    driver, unzipped = unzipped
    done = subprocess.run([sys.executable, "-W", "ignore", "-m", driver, str(seed), str(CALLS),
                           *unzipped], capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, f"the host died (exit {done.returncode}): {done.stderr[-3000:]}"
    assert done.stdout.rstrip().endswith("done"), done.stdout[-2000:]
    assert "bad status" not in done.stdout, done.stdout
    lines = [ln for ln in done.stdout.splitlines() if ln.startswith("fmu ")]
    assert len(lines) == len(unzipped)
    for line in lines:  # each FMU saw successes, discards and refusals
        statuses = ast.literal_eval(line.split("statuses ", 1)[1])
        assert {0, 3} <= set(statuses), line
