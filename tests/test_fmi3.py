"""The FMI 3.0 FMUs: the standalone model core behind an FMI 3.0 front end, with the Aerodynamics
FMU's arrays (surface pressure, contour, wake) sized by structural parameters."""
from __future__ import annotations

import ctypes
import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import airfoil_model as lib

MODELS = ("Aerodynamics", "BodyDynamics", "Controller", "TypicalSection")
INPUTS = {"Aerodynamics": {"u": 30.0, "w": 1.5, "delta": 0.05}, "BodyDynamics": {"CL": 0.3},
          "Controller": {"theta": -0.01}, "TypicalSection": {"L": 5.0}}


class Open3:
    """An FMI 3.0 instance through fmpy, its messages kept, its variables by name."""

    def __init__(self, path, tmp):
        self.md = read_model_description(str(path))
        folder = tmp / path.stem
        with zipfile.ZipFile(path) as z:
            z.extractall(folder)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=str(folder),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="t")
        self.fmu.instantiate(logMessage=lambda env, status, cat, msg: self.messages.append((status, msg.decode())))

    def configure(self, **values):
        self.fmu.enterConfigurationMode()
        self.fmu.setUInt64([self.vr[n] for n in values], list(values.values()))
        self.fmu.exitConfigurationMode()

    def get(self, name, n=None):
        return np.array(self.fmu.getFloat64([self.vr[name]], n))

    def set(self, **values):
        self.fmu.setFloat64([self.vr[n] for n in values], list(values.values()))

    def step(self, t, h):
        return self.fmu.doStep(t, h)

    def close(self):
        self.fmu.freeInstance()


@pytest.fixture
def open3(fmi3_fmus, tmp_path):
    """Open an FMI 3.0 FMU of the session's build (closed after the test)."""
    opened = []

    def make(model):
        opened.append(Open3(fmi3_fmus[model], tmp_path / f"{model}{len(opened)}"))
        return opened[-1]
    yield make
    for f in opened:
        f.close()


# -- the FMUs as other tools see them -----------------------------------------------------------

@pytest.mark.parametrize("model", MODELS)
def test_validators_report_nothing(fmi3_fmus, model):
    """fmpy's validation (schema, structure, names) and fmu-manipulation-toolbox's conformity and
    semantic checks of FMI 3.0 find nothing."""
    assert validate_fmu(str(fmi3_fmus[model])) == []
    done = subprocess.run([sys.executable, "-m", "fmu_manipulation_toolbox.cli.fmutool", "-input",
                           str(fmi3_fmus[model]), "-check"], capture_output=True, text=True, timeout=120)
    text = done.stdout + done.stderr
    assert "compliant with FMI-3.0" in text and "No semantic error against the FMI-3 standard" in text, text
    assert "ERROR" not in text, text


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulates_each_like_its_fmi2_twin(fmi3_fmus, standalone_fmus, model):
    """fmpy.simulate_fmu runs each FMI 3.0 FMU; every output it shares with the FMI 2.0 FMU equals
    that FMU's simulation to 1e-12."""
    kw = dict(stop_time=0.2, output_interval=0.01, start_values=INPUTS[model])
    ours, theirs = simulate_fmu(str(fmi3_fmus[model]), **kw), simulate_fmu(str(standalone_fmus[model]), **kw)
    assert set(theirs.dtype.names) <= set(ours.dtype.names) and len(ours) == len(theirs) == 21
    for name in theirs.dtype.names:
        np.testing.assert_allclose(ours[name], theirs[name], rtol=1e-12, atol=1e-12, err_msg=name)


def test_the_variables_are_the_fmi2_ones_plus_the_arrays(fmi3_fmus, standalone_fmus):
    """Every FMI 2.0 variable exists with the same value reference, causality and unit, in its
    FMI 3.0 type; the arrays are sized by UInt64 structural parameters."""
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for model in MODELS:
        three = {v.name: v for v in read_model_description(str(fmi3_fmus[model])).modelVariables}
        for v in read_model_description(str(standalone_fmus[model])).modelVariables:
            w = three[v.name]
            assert (w.valueReference, w.unit) == (v.valueReference, v.unit), v.name
            structural = w.causality == "structuralParameter"
            assert w.type == ("UInt64" if structural else types[v.type]), v.name
            assert w.causality == ("structuralParameter" if structural else v.causality), v.name
    aero = {v.name: v for v in read_model_description(str(fmi3_fmus["Aerodynamics"])).modelVariables}
    assert {n: aero[n].shape for n in ("cp", "x_nodes", "wake_gamma")} == {
        "cp": (100,), "x_nodes": (101,), "wake_gamma": (1024,)}
    assert aero["n_panels"].type == aero["wake_capacity"].type == "UInt64"


# -- the arrays --------------------------------------------------------------------------------

def _flapping(k):
    """Kinematics of a free-wake run with flap motion: u, w, q, theta, delta at step k (0.01 s)."""
    t = 0.01 * k
    return (30.0 + 2.0 * math.sin(3.0 * t), 1.0 + 1.5 * math.sin(5.0 * t), 0.2 * math.cos(4.0 * t),
            0.05 * math.sin(4.0 * t), 0.12 * math.sin(7.0 * t))


def _chord_forces(x, y, cp, alpha, x_ref):
    """The pressure's lift, drag and moment coefficients about x_ref (nose up) from cp at the
    panel midpoints of the contour (x, y) in chord units: each panel's force -cp n ds at its middle."""
    dx, dy = np.diff(x), np.diff(y)
    fx, fy = (cp * dy).sum(), -(cp * dx).sum()  # nodes clockwise from the trailing edge: n ds = (-dy, dx)
    xm, ym = 0.5 * (x[1:] + x[:-1]), 0.5 * (y[1:] + y[:-1])
    moment = -(((xm - x_ref) * (-cp * dx)) - (ym * (cp * dy))).sum()
    lift = -fx * math.sin(alpha) + fy * math.cos(alpha)
    drag = fx * math.cos(alpha) + fy * math.sin(alpha)
    return lift, drag, moment


@pytest.mark.parametrize("method", ("extrapolated", "hess-smith"))
def test_arrays_equal_the_library_at_every_step(open3, method):
    """Through a free-wake run with flap motion (120 steps, the wake shedding and merging), cp, the
    contour and the wake the FMU reports equal the library's step results (compiled route) to
    1e-12, and its loads equal theirs."""
    aero = open3("Aerodynamics")
    aero.fmu.enterInitializationMode(startTime=0.0)
    aero.fmu.setString([aero.vr["method"]], [method])
    u, w, q, theta, delta = _flapping(0)
    aero.set(u=u, w=w, q=q, theta=theta, delta=delta)
    aero.fmu.exitInitializationMode()
    solver = lib.UnsteadyPanelSolver(lib.Airfoil.from_spec("NACA4415", n_panels=100), kernels="compiled",
                                     method=method, arrays=True)
    r = solver.initialize(u, w, q, theta, delta)
    for k in range(1, 121):
        if k > 1:
            u, w, q, theta, delta = _flapping(k)
            aero.set(u=u, w=w, q=q, theta=theta, delta=delta)
            aero.step(0.01 * (k - 2), 0.01)
            r = solver.step(0.01, u, w, q, theta, delta)
        n = r.n_wake
        assert aero.fmu.getInt32([aero.vr["n_wake"]])[0] == n
        np.testing.assert_allclose(aero.get("cp", 100), r.cp, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(aero.get("x_nodes", 101), r.x_nodes, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(aero.get("y_nodes", 101), r.y_nodes, rtol=1e-12, atol=1e-12)
        for name, ref in (("wake_x", r.wake_x), ("wake_y", r.wake_y), ("wake_gamma", r.wake_gamma)):
            got = aero.get(name, 1024)
            np.testing.assert_allclose(got[:n], ref, rtol=1e-12, atol=1e-12, err_msg=f"{name} at step {k}")
            assert not got[n:].any()
        np.testing.assert_allclose(aero.get("CL_pressure"), r.cl_pressure, rtol=1e-12)
    assert 10 < n < 120 and np.ptp(r.x_nodes[:5]) > 0  # it shed (and merged), the flap moved


def test_the_numpy_stages_give_the_same_arrays():
    """The library's numpy stages and its compiled core give the same contour and wake in their
    step results, to rounding, through 40 steps of flap and body motion; without ``arrays`` the
    results carry none."""
    airfoil = lib.Airfoil.from_spec("NACA4415", n_panels=100)
    solvers = [lib.UnsteadyPanelSolver(airfoil, kernels=k, arrays=True) for k in ("numpy", "compiled")]
    plain = lib.UnsteadyPanelSolver(airfoil)
    results = [s.initialize(*_flapping(0)) for s in solvers]
    for k in range(1, 41):
        results = [s.step(0.01, *_flapping(k)) for s in solvers]
        ours, theirs = results
        for name in ("x_nodes", "y_nodes", "wake_x", "wake_y", "wake_gamma", "cp"):
            np.testing.assert_allclose(getattr(ours, name), getattr(theirs, name), rtol=1e-9, atol=1e-11,
                                       err_msg=f"{name} at step {k}")
    assert ours.n_wake == theirs.n_wake > 10 and ours.x_nodes.shape == (101,)
    plain.initialize(*_flapping(0))
    assert plain.step(0.01, *_flapping(1)).wake_x is None


def test_array_declarations_are_checked():
    """A declaration that makes an array of anything but a Real output, or a structural parameter
    of anything but an Integer parameter, is refused naming the variable."""
    from fmus.glue import Var
    with pytest.raises(ValueError, match="only Real outputs are arrays"):
        Var("p", 40, "input", dims=("n",))
    with pytest.raises(ValueError, match="only Integer parameters are structural"):
        Var("n", 41, "fixed", start=1.0, structural=True)


def test_cp_integrates_to_the_pressure_loads(open3):
    """On the paper's panels (method hess-smith) cp integrated over the contour the FMU reports
    gives CL_pressure, CD_pressure and CM_pressure to 1e-12 at every step of an unsteady run; with
    the extrapolated method the loads are extrapolated over the panel levels, and the given
    panels' cp integrates to within the discretisation's 2 % of them."""
    for method, rtol in (("hess-smith", 1e-12), ("extrapolated", 0.02)):
        aero = open3("Aerodynamics")
        aero.fmu.enterInitializationMode(startTime=0.0)
        aero.fmu.setString([aero.vr["method"]], [method])
        aero.set(**dict(zip(("u", "w", "q", "theta", "delta"), _flapping(0))))
        aero.fmu.exitInitializationMode()
        for k in range(1, 40):
            if k > 1:
                aero.set(**dict(zip(("u", "w", "q", "theta", "delta"), _flapping(k))))
                aero.step(0.01 * (k - 2), 0.01)
            x, y = aero.get("x_nodes", 101), aero.get("y_nodes", 101)  # chord 1 m: chord units
            lift, drag, moment = _chord_forces(x, y, aero.get("cp", 100), aero.get("alpha")[0], 0.25)
            loads = aero.get("CL_pressure")[0], aero.get("CD_pressure")[0], aero.get("CM_pressure")[0]
            np.testing.assert_allclose(lift, loads[0], rtol=rtol, err_msg=method)
            if method == "hess-smith":
                np.testing.assert_allclose([drag, moment], loads[1:], rtol=1e-10, atol=1e-12)


def test_structural_parameters_resize_the_arrays(open3):
    """n_panels, n_nodes and wake_capacity set in Configuration Mode give arrays of those sizes;
    set elsewhere, or inconsistent, they are refused with the reason; a wake that outgrows its
    arrays keeps the newest vortices and says so."""
    aero = open3("Aerodynamics")
    with pytest.raises(FMICallException):
        aero.fmu.setUInt64([aero.vr["n_panels"]], [64])  # not in Configuration Mode
    assert "Configuration Mode" in aero.messages[-1][1]
    aero.configure(n_panels=64, n_nodes=65, wake_capacity=8)
    aero.fmu.enterInitializationMode(startTime=0.0)
    aero.set(u=30.0, w=2.0)
    aero.fmu.exitInitializationMode()
    assert aero.get("cp", 64).shape == (64,) and aero.get("x_nodes", 65).shape == (65,)
    with pytest.raises(FMICallException):
        aero.get("cp", 100)  # the wrong count is refused
    assert "nValues = 100" in aero.messages[-1][1]
    solver = lib.UnsteadyPanelSolver(lib.Airfoil.from_spec("NACA4415", n_panels=64), arrays=True)
    solver.initialize(30.0, 2.0)
    for k in range(30):
        aero.set(delta=0.01 * k)
        aero.step(0.01 * k, 0.01)
        r = solver.step(0.01, 30.0, 2.0, 0.0, 0.0, 0.01 * k)
    assert r.n_wake > 8 and aero.fmu.getInt32([aero.vr["n_wake"]])[0] == r.n_wake
    np.testing.assert_allclose(aero.get("wake_gamma", 8), r.wake_gamma[-8:], rtol=1e-12, atol=1e-15)
    assert any("wake_capacity = 8" in m for _, m in aero.messages)
    wrong = open3("Aerodynamics")
    wrong.configure(n_panels=80)  # n_nodes left at 101
    wrong.fmu.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException):
        wrong.fmu.exitInitializationMode()
    assert "n_nodes = 101 must be n_panels + 1 = 81" in wrong.messages[-1][1]


# -- the behaviour the FMI 2.0 FMUs have -------------------------------------------------------

def test_steps_report_no_events_and_discard_like_fmi2(open3):
    """fmi3DoStep never asks for event handling nor returns early; a step to zero airspeed after
    the flow started is fmi3Discard with its reason, lastSuccessfulTime the step's start; the
    master may then restore a state and go on."""
    aero = open3("Aerodynamics")
    aero.fmu.enterInitializationMode(startTime=0.0)
    aero.set(u=30.0, w=2.0)
    aero.fmu.exitInitializationMode()
    assert aero.step(0.0, 0.01) == (False, False, False, 0.01)
    state = aero.fmu.getFMUState()
    aero.set(u=0.0, w=0.0)
    flags = [ctypes.c_bool(True) for _ in range(3)] + [ctypes.c_double()]
    status = aero.fmu.dll.fmi3DoStep(ctypes.c_void_p(aero.fmu.component), ctypes.c_double(0.01),
                                     ctypes.c_double(0.01), ctypes.c_bool(True), *map(ctypes.byref, flags))
    assert status == 2 and flags[3].value == 0.01 and not any(f.value for f in flags[:3])
    assert "airspeed is zero" in aero.messages[-1][1]
    aero.fmu.setFMUState(state)
    aero.set(u=30.0, w=2.0)
    assert aero.step(0.01, 0.01)[3] == 0.02


def test_serialized_states_round_trip_and_are_checked(open3):
    """A serialized state restores the run exactly (outputs and arrays), in another instance too;
    a truncated or altered one is refused with the reason and changes nothing."""
    a = open3("Aerodynamics")
    a.fmu.enterInitializationMode(startTime=0.0)
    a.set(u=30.0, w=2.0)
    a.fmu.exitInitializationMode()
    for k in range(10):
        a.set(delta=0.02 * k)
        a.step(0.01 * k, 0.01)
    blob = a.fmu.serializeFMUState(a.fmu.getFMUState())
    saved = a.get("cp", 100)
    a.set(delta=0.3)
    a.step(0.1, 0.01)
    after = a.get("CL"), a.get("cp", 100), a.get("wake_x", 1024)
    b = open3("Aerodynamics")
    b.fmu.enterInitializationMode(startTime=0.0)
    b.set(u=30.0, w=2.0)
    b.fmu.exitInitializationMode()
    b.fmu.setFMUState(b.fmu.deserializeFMUState(blob))
    np.testing.assert_array_equal(b.get("cp", 100), saved)  # the published cp travels in the state
    b.set(delta=0.3)
    b.step(0.1, 0.01)
    for ours, theirs in zip((b.get("CL"), b.get("cp", 100), b.get("wake_x", 1024)), after):
        np.testing.assert_array_equal(ours, theirs)
    for bad in (blob[:-9], blob[:40] + bytes([blob[40] ^ 1]) + blob[41:]):
        with pytest.raises(FMICallException):
            b.fmu.deserializeFMUState(bad)
        assert "state" in b.messages[-1][1]
    np.testing.assert_array_equal(b.get("CL"), after[0])


def test_wrong_calls_are_refused_with_a_reason(open3):
    """Unknown value references, a variable of another type, NULL arrays, a type the FMU has
    none of and a call in the wrong state are fmi3Error with a message naming the problem."""
    aero = open3("Aerodynamics")
    dll, c = aero.fmu.dll, ctypes.c_void_p(aero.fmu.component)
    vr = (ctypes.c_uint * 1)(9999)
    out = (ctypes.c_double * 1)()
    assert dll.fmi3GetFloat64(c, vr, ctypes.c_size_t(1), out, ctypes.c_size_t(1)) == 3
    assert "unknown value reference 9999" in aero.messages[-1][1]
    vr[0] = aero.vr["n_panels"]
    assert dll.fmi3GetFloat64(c, vr, ctypes.c_size_t(1), out, ctypes.c_size_t(1)) == 3
    assert "is UInt64, not Float64" in aero.messages[-1][1]
    assert dll.fmi3GetFloat64(c, None, ctypes.c_size_t(1), out, ctypes.c_size_t(1)) == 3
    assert "NULL" in aero.messages[-1][1]
    assert dll.fmi3GetFloat32(c, vr, ctypes.c_size_t(1), (ctypes.c_float * 1)(), ctypes.c_size_t(1)) == 3
    assert "is UInt64, not Float32" in aero.messages[-1][1]
    assert dll.fmi3ExitInitializationMode(c) == 3
    assert "not allowed in instantiated" in aero.messages[-1][1]
    vr[0] = aero.vr["CL"]
    assert dll.fmi3GetFloat64(c, vr, ctypes.c_size_t(1), out, ctypes.c_size_t(1)) == 3
    assert "from Initialization Mode on" in aero.messages[-1][1]


# -- the master --------------------------------------------------------------------------------

def scenario_names():
    from orchestrator.cli import SCENARIO_DIR
    return sorted(p.stem.split("_")[0] for p in SCENARIO_DIR.glob("*.toml"))


HEAVY = {"E1", "F1", "F2", "G3"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in HEAVY else n
                                  for n in scenario_names()])
def test_every_scenario_through_fmi3_equals_fmi2(scenario_runs, name):
    """Every output of every FMU in the built-in scenario, through the FMI 3.0 FMUs, equals the
    FMI 2.0 standalone FMUs' run to 1e-12 at every recorded step (the FMI 3.0 run also records
    the arrays)."""
    ours, theirs = scenario_runs(name, "fmi3"), scenario_runs(name, "standalone")
    assert set(theirs.names) <= set(ours.names) and len(ours.times) == len(theirs.times)
    columns = [ours.names.index(n) for n in theirs.names]
    np.testing.assert_allclose(ours.table()[:, columns], theirs.table(), rtol=1e-12, atol=1e-12)


def test_the_compiled_and_python_loops_agree_on_fmi3(fmi3_fmus):
    """The master's compiled loop and its Python loop give the same E2 run through the FMI 3.0
    FMUs, array records included (a CSV column per element, a MAT matrix per array)."""
    from orchestrator.master import Master
    from tests.factories import scenario_system
    runs = {}
    for loop in ("compiled", "python"):
        system, _ = scenario_system("E2", fmi3_fmus, stop=1.0)
        system.record = [*system.record, ("aero", "cp"), ("aero", "wake_gamma"), ("aero", "n_wake")]
        runs[loop] = Master(system, loop=loop).run()
        assert runs[loop].stats["loop"] == loop
    assert runs["compiled"].names == runs["python"].names
    assert "aero.cp[1]" in runs["compiled"].names and "aero.cp[100]" in runs["compiled"].names
    np.testing.assert_array_equal(runs["compiled"].table(), runs["python"].table())


# -- a plain C host, linux64 and win64 under Wine -----------------------------------------------

C_PLANS = {  # model: (structural parameters, start values, ramps (start, slope), records (name, count))
    "Aerodynamics": ({"n_panels": 64, "n_nodes": 65, "wake_capacity": 16}, {},
                     {"u": (30.0, 0.0), "w": (1.0, 5.0), "delta": (0.0, 0.5)},
                     [("CL", 1), ("CM_pressure", 1), ("cp", 64), ("x_nodes", 65), ("wake_gamma", 16)]),
    "BodyDynamics": ({}, {"CL": 0.3}, {}, [("h", 1), ("theta", 1)]),
    "Controller": ({}, {"mode": "pid"}, {"theta": (-0.01, 0.1)}, [("delta", 1)]),
    "TypicalSection": ({}, {"alpha0": 0.02, "L": 5.0}, {}, [("pitch", 1), ("plunge", 1)]),
}


@pytest.fixture(scope="module")
def c_hosts(tmp_path_factory):
    """The FMI 3.0 FMUs with linux64 and win64 binaries, tests/c_host/host3.c compiled for both,
    and a Wine prefix of the module's own (stopped afterwards); without mingw-w64 or Wine, the
    linux64 host alone."""
    import shutil

    from fmus.build import build_fmus
    from tests.fmi_hosts import FMI_HEADERS, wine_env
    folder = tmp_path_factory.mktemp("host3")
    source = str(__import__("pathlib").Path(__file__).parent / "c_host" / "host3.c")
    win = bool(shutil.which("x86_64-w64-mingw32-gcc") and shutil.which("wine"))
    fmus = {p.stem: p for p in build_fmus(folder / "fmus", standalone=True, fmi=(3,),
                                          platforms=("linux64", "win64") if win else ("linux64",))}
    subprocess.run(["gcc", "-Wall", "-Wextra", "-Werror", "-O2", "-o", str(folder / "host3"), source,
                    f"-I{FMI_HEADERS}", "-ldl"], check=True)
    hosts = {"x86_64-linux": folder / "host3"}
    if win:
        subprocess.run(["x86_64-w64-mingw32-gcc", "-Wall", "-Wextra", "-Werror", "-O2", "-static", "-o",
                        str(folder / "host3.exe"), source, f"-I{FMI_HEADERS}"], check=True)
        hosts["x86_64-windows"] = folder / "host3.exe"
    env = wine_env(folder / "prefix")
    yield fmus, hosts, env
    if win:
        subprocess.run(["wineserver", "-k"], env=env, capture_output=True, timeout=60)


def run_c_host(hosts, env, fmu, model, platform, folder):
    """The C host's run of the model's plan on one platform's binary: rows of floats, status."""
    from tests.fmi_hosts import BARE_ENV
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    md = read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    windows = platform == "x86_64-windows"
    binary = folder / "binaries" / platform / f"{model}{'.dll' if windows else '.so'}"
    prefix = "Z:" if windows else ""
    structural, start, ramps, records = C_PLANS[model]
    kinds = {"Float64": "real", "Int32": "int", "Boolean": "bool", "String": "string"}
    lines = [f"fmu {prefix}{binary} {prefix}{folder / 'resources'}/ {md.guid}"]
    lines += [f"uint64 {vr[n]} {v}" for n, v in structural.items()]
    lines += [f"{kinds[types[n]]} {vr[n]} {v}" for n, v in start.items()]
    lines += [f"ramp {vr[n]} {a!r} {b!r}" for n, (a, b) in ramps.items()]
    lines += [f"record {vr[n]} {k}" for n, k in records]
    lines.append("run 0.0 0.01 40")
    plan = folder / "plan.txt"
    plan.write_text("\n".join(lines) + "\n")
    cmd = ["wine", str(hosts[platform]), str(plan)] if windows else [str(hosts[platform]), str(plan)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env if windows else BARE_ENV)
    rows = [[float(x) for x in ln.split()] for ln in done.stdout.splitlines()
            if ln.strip() and not ln.startswith(("run ", "status "))]
    status = [int(ln.split()[1]) for ln in done.stdout.splitlines() if ln.startswith("status ")]
    assert done.returncode == 0 and status, done.stdout[-2000:] + done.stderr[-3000:]
    return np.array(rows), status[0], done.stderr


@pytest.mark.parametrize("model", MODELS)
def test_a_plain_c_host_runs_each_on_linux64_and_win64(c_hosts, tmp_path, model):
    """A plain C FMI 3.0 host (no Python; structural parameters in Configuration Mode, ramped
    inputs, arrays read with fmi3GetFloat64) runs each FMU's linux64 binary like fmpy does, and
    its win64 DLL under Wine equals linux64 to 1e-10 of each column's scale (the C libraries
    round exp, sin and cos differently in the last bit)."""
    fmus, hosts, env = c_hosts
    runs = {p: run_c_host(hosts, env, fmus[model], model, p, tmp_path / p) for p in hosts}
    rows, status, log = runs["x86_64-linux"]
    assert status == 0 and rows.shape == (41, 1 + sum(k for _, k in C_PLANS[model][3])), log
    assert np.isfinite(rows).all() and np.ptp(rows[:, 1]) > 0
    if model == "Aerodynamics":  # fmpy, driven the same way
        aero = Open3(fmus[model], tmp_path / "fmpy")
        try:
            aero.configure(**C_PLANS[model][0])
            aero.fmu.enterInitializationMode(startTime=0.0)
            ramps = C_PLANS[model][2]
            aero.set(**{n: a for n, (a, b) in ramps.items()})
            aero.fmu.exitInitializationMode()
            for k in range(1, 41):
                aero.set(**{n: a + b * (0.01 * k) for n, (a, b) in ramps.items()})
                aero.step(0.01 * (k - 1), 0.01)
            np.testing.assert_array_equal(rows[-1, 3:67], aero.get("cp", 64))
        finally:
            aero.close()
    if "x86_64-windows" not in runs:
        pytest.skip("mingw-w64 or Wine is not installed: linux64 only")
    theirs, status, log = runs["x86_64-windows"]
    assert status == 0 and theirs.shape == rows.shape, log
    scale = np.abs(rows).max(axis=0)
    assert (np.abs(theirs - rows) / np.where(scale > 0, scale, 1.0)).max() <= 1e-10
