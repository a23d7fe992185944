"""FMUs under bad input: fmi2Error / fmi2Discard with a logged reason, never a dead host."""
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

from tests.fmu_helpers import OpenFMU


def status_of(call, *args):
    """The FMI status of a call (fmpy raises on errors and returns others)."""
    try:
        result = call(*args)
    except FMICallException as exc:
        return exc.status
    return 0 if result is None else result



def test_nan_input_is_an_error_naming_the_variable(aero):
    """Setting u = NaN returns fmi2Error and logs the name and value."""
    aero.initialize(airfoil="NACA0012", n_panels=60)
    assert status_of(aero.fmu.setReal, [aero.vr["u"]], [math.nan]) == 3
    assert any("u = nan" in m for m in aero.errors())


def test_zero_airspeed_discards_the_step(aero):
    """u = w = 0 makes the step fmi2Discard with the reason logged; the instance goes on."""
    aero.initialize(airfoil="NACA0012", n_panels=60, u=10.0)
    aero.set(u=0.0, w=0.0)
    assert status_of(aero.fmu.doStep, 0.0, 0.01) == 2
    assert any("airspeed is zero" in m for _, m in aero.messages)
    aero.set(u=10.0)
    assert status_of(aero.fmu.doStep, 0.0, 0.01) == 0


def test_after_a_discard_the_status_queries_say_where_the_fmu_stopped(aero):
    """fmi2LastSuccessfulTime is the end of the last good step; fmi2Terminated is false."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated
    aero.initialize(airfoil="NACA0012", n_panels=40, u=10.0)
    aero.fmu.doStep(0.0, 0.01)
    aero.fmu.doStep(0.01, 0.01)
    aero.set(u=0.0, w=0.0)
    assert status_of(aero.fmu.doStep, 0.02, 0.01) == 2
    assert aero.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(0.02, abs=1e-15)
    assert aero.fmu.getBooleanStatus(fmi2Terminated) is False


def test_after_a_discard_queries_report_their_own_status(aero):
    """After a discarded step, getInteger/getBoolean/getString/getFMUstate succeed (the step's
    verdict is not theirs), and the state taken then can be set and freed."""
    aero.initialize(airfoil="NACA0012", n_panels=40, u=10.0)
    aero.fmu.doStep(0.0, 0.01)
    aero.set(u=0.0, w=0.0)
    assert status_of(aero.fmu.doStep, 0.01, 0.01) == 2
    assert aero.fmu.getInteger([aero.vr["n_wake"]]) == [0]  # the first shed panel is not yet a vortex
    assert aero.fmu.getBoolean([aero.vr["wake_merge"]]) == [True]
    assert aero.fmu.getString([aero.vr["airfoil"]]) == [b"NACA0012"]
    state = aero.fmu.getFMUstate()
    aero.fmu.setFMUstate(state)
    aero.fmu.freeFMUstate(state)
    aero.set(u=10.0)
    assert status_of(aero.fmu.doStep, 0.01, 0.01) == 0


def test_flap_beyond_the_geometric_limit(aero):
    """delta = 40 deg is refused with fmi2Error naming delta."""
    aero.initialize(airfoil="NACA0012", n_panels=60, u=10.0)
    aero.set(delta=math.radians(40.0))
    assert status_of(aero.fmu.doStep, 0.0, 0.01) == 3
    assert any("delta" in m for m in aero.errors())


@pytest.mark.parametrize("params, needle", [
    (dict(airfoil="NACA9x9"), "unknown NACA designation"),
    (dict(airfoil="/nonexistent/foil.dat"), "cannot read airfoil file"),
    (dict(chord=-1.0), "chord"),
    (dict(start_mode="sideways"), "start"),
    (dict(hinge_x=0.2), "hinge_x"),
])
def test_bad_parameters_fail_initialization(aero, params, needle):
    """Unknown airfoil, unreadable file, bad parameter value: fmi2Error at initialization, logged."""
    aero.fmu.setupExperiment(startTime=0.0)
    aero.fmu.enterInitializationMode()
    aero.set(**params)
    assert status_of(aero.fmu.exitInitializationMode) == 3
    assert any(needle in m for m in aero.errors()), aero.errors()


def test_shed_panel_non_convergence_discards(aero):
    """With one shed-panel iteration allowed, a changing flow discards the step and says why."""
    aero.initialize(airfoil="NACA0012", n_panels=60, u=10.0, shed_max_iter=1)
    aero.set(w=2.0, q=0.5)
    assert status_of(aero.fmu.doStep, 0.0, 0.01) == 2
    assert any("did not converge" in m for _, m in aero.messages)


def test_do_step_before_initialization_is_refused(flavour_fmus):
    """doStep in the instantiated state returns fmi2Error (FMI 2.0 state machine)."""
    f = OpenFMU(flavour_fmus["BodyDynamics"])
    try:
        assert status_of(f.fmu.doStep, 0.0, 0.01) == 3
        assert any("not allowed in instantiated" in m for m in f.errors())
    finally:
        f.fmu.freeInstance()


@pytest.mark.parametrize("model, name", [("Aerodynamics", "chord"), ("BodyDynamics", "m"),
                                         ("Controller", "kp")])
def test_fixed_parameter_after_initialization_is_refused(flavour_fmus, model, name):
    """Setting a fixed parameter in step mode returns fmi2Error naming it."""
    f = OpenFMU(flavour_fmus[model]).initialize()
    try:
        assert status_of(f.fmu.setReal, [f.vr[name]], [2.0]) == 3
        assert any(f"fixed parameter {name}" in m for m in f.errors())
    finally:
        f.close()


def test_outputs_cannot_be_set(flavour_fmus):
    """An output is not settable: fmi2Error."""
    f = OpenFMU(flavour_fmus["BodyDynamics"]).initialize()
    try:
        assert status_of(f.fmu.setReal, [f.vr["h"]], [1.0]) == 3
    finally:
        f.close()


def test_host_survives_and_instances_can_be_made_again(flavour_fmus):
    """After every kind of error the instance frees cleanly and a new one works."""
    for _ in range(3):
        f = OpenFMU(flavour_fmus["Aerodynamics"])
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(airfoil="bogus")
        assert status_of(f.fmu.exitInitializationMode) == 3
        f.fmu.freeInstance()
    g = OpenFMU(flavour_fmus["Aerodynamics"]).initialize(airfoil="NACA0012", n_panels=40)
    assert status_of(g.fmu.doStep, 0.0, 0.01) == 0 and g.fmu.getInteger([0]) == [0]
    g.close()


def instantiate_in_a_fresh_interpreter(path, before: str) -> str:
    """Extract the FMU, run ``before`` (Python source; ``folder`` is the extraction), instantiate
    it through fmpy in a new interpreter; returns what it printed ("failed: ..." on failure)."""
    root = Path(__file__).resolve().parents[1]
    script = textwrap.dedent(f"""
        import glob, os, sys
        sys.path.insert(0, {str(root)!r})
        from fmpy import extract
        import tests.fmu_helpers as helpers
        folder = extract({str(path)!r})
    """) + textwrap.dedent(before) + textwrap.dedent("""
        try:
            helpers.OpenFMU(folder)
        except Exception as exc:
            print('failed:', exc)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    return done.stdout + done.stderr


def test_missing_numpy_is_reported_by_name(built_fmus):
    """A host interpreter without numpy gets a logged message naming numpy and the pip command
    for that interpreter, not a crash."""
    out = instantiate_in_a_fresh_interpreter(built_fmus["Aerodynamics"], """
        import fmpy.fmi2
        instantiate = fmpy.fmi2.FMU2Slave.instantiate
        def without_numpy(self, *args, **kwargs):  # fmpy keeps its numpy; the FMU's import fails
            sys.modules['numpy'] = None
            return instantiate(self, *args, **kwargs)
        fmpy.fmi2.FMU2Slave.instantiate = without_numpy
    """)
    assert "failed:" in out and "'numpy'" in out, out
    assert "-m pip install numpy" in out


def test_damaged_fmu_code_is_not_a_pip_problem(built_fmus):
    """An extraction whose model code is missing says so, and does not tell the user to pip
    install anything (installing would not help)."""
    out = instantiate_in_a_fresh_interpreter(built_fmus["Controller"], """
        for f in glob.glob(os.path.join(folder, 'resources', '_afc_*', 'fmus', 'controller.py')):
            os.remove(f)
    """)
    assert "failed:" in out and "could not import its model code" in out, out
    assert "pip" not in out


def test_python_exception_is_an_error_with_its_traceback(built_fmus):
    """An exception that escapes the Python slave (here its state copy, made to fail) is
    fmi2Error with the traceback logged, and the instance goes on working."""
    import gc
    f = OpenFMU(built_fmus["BodyDynamics"], instance="exception_probe").initialize()
    try:
        slave = next(o for o in gc.get_objects() if type(o).__name__ == "BodyDynamics"
                     and getattr(o, "instance_name", None) == "exception_probe")
        slave._get_fmu_state = lambda: 1 / 0
        assert status_of(f.fmu.getFMUstate) == 3
        text = "\n".join(f.errors())
        assert "get FMU state: Python exception" in text
        assert "Traceback" in text and "ZeroDivisionError" in text
        del slave._get_fmu_state
        f.fmu.doStep(0.0, 0.01)
        assert f.get("h") == pytest.approx(1000.0, abs=1.0)
    finally:
        f.close()


def test_garbage_state_bytes_are_refused_with_a_reason(flavour_fmus):
    """Bytes that are not a serialized state are fmi2Error with a one-line reason, not code run."""
    f = OpenFMU(flavour_fmus["BodyDynamics"]).initialize()
    try:
        assert status_of(f.fmu.deSerializeFMUstate, b"certainly not a state") == 3
        assert any("not an airfoil-cosim FMU state" in m for m in f.errors()), f.errors()
        assert not any("Traceback" in m for m in f.errors())
    finally:
        f.close()


def test_value_reference_of_another_type_is_refused(flavour_fmus):
    """getReal of an Integer variable, or getInteger of a Real one, is fmi2Error naming both types."""
    f = OpenFMU(flavour_fmus["Aerodynamics"]).initialize(n_panels=40)
    try:
        assert status_of(f.fmu.getReal, [f.vr["n_wake"]]) == 3
        assert status_of(f.fmu.getInteger, [f.vr["CL"]]) == 3
        assert any("n_wake" in m and "Integer, not Real" in m for m in f.errors())
        assert any("CL" in m and "Real, not Integer" in m for m in f.errors())
        assert status_of(f.fmu.getReal, [9999]) == 3
        assert any("unknown value reference 9999" in m for m in f.errors())
    finally:
        f.close()
