"""A step's work is bounded: a communication step that would take more than the documented number
of RK4 substeps or controller samples is refused at once with a message naming the bound."""
import re
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

from airfoil_model.dynamics import MAX_SUBSTEPS
from fmus.controller import MAX_SAMPLES_PER_STEP
from tests.fmu_helpers import OpenFMU

ROOT = Path(__file__).resolve().parent.parent


def c_define(path: Path, name: str) -> float:
    return float(re.search(rf"#define {name} ([0-9.]+)L?", path.read_text()).group(1))


def test_the_bounds_are_the_same_in_both_flavours():
    """The numpy library's and the model core's substep bound, and both controllers' sample bound,
    are one number each: 100000."""
    assert MAX_SUBSTEPS == c_define(ROOT / "airfoil_model" / "core" / "afc_core.h", "AFC_MAX_SUBSTEPS") == 100_000
    assert MAX_SAMPLES_PER_STEP == c_define(ROOT / "fmus" / "native" / "controller.c", "MAX_SAMPLES_PER_STEP") \
        == 100_000


@pytest.mark.parametrize("model, start, h, needle", [
    ("TypicalSection", {"L": 1.0}, 1000.0, "1000000 RK4 substeps of at most max_substep = 0.001 s (limit 100000)"),
    ("BodyDynamics", {"CL": 0.3}, 1e4, "(limit 100000)"),
    ("Controller", {"mode": "pid"}, 1e4, "spans more than 100000 samples of sample_time = 0.01 s"),
])
def test_a_step_beyond_the_bound_is_refused_and_the_instance_goes_on(flavour_fmus, model, start, h, needle):
    """fmi2DoStep over the bound is fmi2Error naming it (TypicalSection h = 1000 s took 15 s of
    substeps before the bound); the instance is unchanged and takes a normal step after it."""
    f = OpenFMU(flavour_fmus[model]).initialize(**start)
    try:
        with pytest.raises(FMICallException):
            f.fmu.doStep(0.0, h)
        assert any(needle in m for m in f.errors()), f.errors()
        f.fmu.doStep(0.0, 0.01)
    finally:
        f.close()


def test_a_step_at_the_bound_runs(flavour_fmus):
    """A step of exactly 100000 substeps (TypicalSection h = 100 s at max_substep 1 ms) is taken."""
    f = OpenFMU(flavour_fmus["TypicalSection"]).initialize(L=1.0, c_h=5.0, c_alpha=0.5)
    try:
        f.fmu.doStep(0.0, 100.0)
        assert f.get("plunge") != 0.0
    finally:
        f.close()
