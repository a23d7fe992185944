"""The compiled model core (airfoil_model/core/) against the numpy stages it mirrors, run for run."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from airfoil_model import Airfoil, AirfoilError, compiled, kernel_build
from airfoil_model.dynamics import BodyParameters, RigidBody2D
from airfoil_model.panel_unsteady import ShedPanelConvergenceError, UnsteadyPanelSolver
from airfoil_model.wake import MergeSettings, Wake

RTOL = 1e-12  # of each quantity's scale over the run
ROUTES = ("numpy", "compiled")
COEFFICIENTS = ("cl", "cd", "cm", "cl_pressure", "cd_pressure", "cm_pressure")

needs_kernels = pytest.mark.skipif(not compiled.available(),
                                   reason=f"no compiled core: {compiled.why_not()}")


def assert_same_runs(runs):
    """Both routes' steps equal: counts exactly; coefficients to RTOL of the run's largest load
    coefficient, circulations of the largest bound circulation, cp, angle and speed of their own."""
    a, b = runs["numpy"], runs["compiled"]
    assert len(a) == len(b)
    assert [r.iterations for r in a] == [r.iterations for r in b]
    assert [r.n_wake for r in a] == [r.n_wake for r in b]
    get = lambda rows, name: np.array([getattr(r, name) for r in rows])
    load = max(np.abs(get(a, name)).max() for name in COEFFICIENTS)
    circulation = np.abs(get(a, "gamma_bound")).max()
    scales = dict.fromkeys(COEFFICIENTS, load) | {"gamma_bound": circulation, "gamma_shed": circulation,
                                                   "cp": np.abs(get(a, "cp")).max()}
    for name in (*COEFFICIENTS, "gamma_bound", "gamma_shed", "cp", "alpha", "speed", "time"):
        x, y = get(a, name), get(b, name)
        scale = scales.get(name, np.abs(x).max())
        np.testing.assert_allclose(y, x, rtol=0, atol=RTOL * scale, err_msg=name)


def on_both_routes(make, drive):
    """{route: the steps of drive(solver)} for a solver made on each route."""
    return {route: drive(make(route)) for route in ROUTES}


@needs_kernels
def test_wagner_start_is_the_same_on_both_routes():
    """An impulsive start at 2 deg (Wagner's problem, free wake, Vatistas core) gives the same
    steps on both routes."""
    a = math.radians(2.0)
    make = lambda k: UnsteadyPanelSolver(Airfoil.naca("0012", 80), start="impulsive", core_model="vatistas",
                                         kernels=k)
    drive = lambda s: [s.step(0.005, 10 * math.cos(a), 10 * math.sin(a), 0.0, 0.0) for _ in range(200)]
    assert_same_runs(on_both_routes(make, drive))


@needs_kernels
@pytest.mark.parametrize("wake", ["free", "prescribed"])
def test_theodorsen_pitch_is_the_same_on_both_routes(wake):
    """Harmonic pitch at k = 0.5 about the quarter chord (Theodorsen's problem), merging on: the
    same steps on both routes, with either wake."""
    speed, k, amp = 10.0, 0.5, math.radians(2.0)
    omega = 2 * speed * k
    dt = 2 * math.pi / omega / 40

    def drive(s):
        rows = []
        for i in range(1, 161):
            t = i * dt
            th = amp * math.sin(omega * t)
            rows.append(s.step(dt, speed * math.cos(th), speed * math.sin(th), amp * omega * math.cos(omega * t), th))
        return rows

    make = lambda kern: UnsteadyPanelSolver(Airfoil.naca("0004", 120), wake=wake, merge=MergeSettings(every=5),
                                            kernels=kern)
    assert_same_runs(on_both_routes(make, drive))


@needs_kernels
@pytest.mark.parametrize("wake", ["free", "prescribed"])
def test_pending_circulation_and_merging_are_the_same_on_both_routes(wake):
    """A steady start held (shed circulation at rounding level: kept pending, no vortex), then
    pitching at the paper's step (V dt = 0.56 c: the far wake merges every 5 steps): the same
    steps on both routes, with either wake."""
    def drive(s):
        rows = []
        for i in range(260):
            th = math.radians(2.0) * math.sin(0.2 * max(0, i - 20))
            rows.append(s.step(0.01, 55.7 * math.cos(th), 55.7 * math.sin(th), 0.0, th))
        return rows

    make = lambda k: UnsteadyPanelSolver(Airfoil.naca("4415", 100), wake=wake, merge=MergeSettings(every=5),
                                         kernels=k)
    runs = on_both_routes(make, drive)
    assert_same_runs(runs)
    counts = [r.n_wake for r in runs["compiled"]]
    assert counts[:20] == [0] * 20  # pending, not shed
    assert any(b < a for a, b in zip(counts, counts[1:]))  # merged


@needs_kernels
def test_flap_gust_and_uneven_steps_are_the_same_on_both_routes():
    """A flap ramp, a sharp-edged gust, pitching and plunging in uneven steps about x_ref = 0.3
    (every optional input of the kernels): the same steps on both routes."""
    def drive(s):
        rows = []
        for i in range(150):
            delta = math.radians(5) * min(1, i / 20)
            rows.append(s.step(0.004 if i % 3 else 0.006, 20.0, 1.0 + 0.1 * math.sin(i / 7), 0.3 * math.cos(i / 9),
                               0.02 * math.sin(i / 9), delta, 0.5 if i > 60 else 0.0))
        return rows

    make = lambda k: UnsteadyPanelSolver(Airfoil.naca("0012", 80), chord=0.5, x_ref=0.3, start="impulsive",
                                         kernels=k)
    assert_same_runs(on_both_routes(make, drive))


@needs_kernels
def test_coupled_flight_is_the_same_on_both_routes():
    """The paper's airplane (NACA 4415, 100 panels) flying freely from E1's trim with the flap
    stepped by 1 deg at 1 s (the body and the aerodynamics coupled in-process): the same steps,
    and the same flight path to 1e-12 of its scale, on both routes."""
    params = BodyParameters(1000.0, 6.38e4, 1.225, 1.0, 1.0, 9.81)
    u0, w0, theta0, delta0 = 55.395078170732965, 5.767665961359733, 0.10374493194093391, 0.16912804724606542

    def fly(route):
        body = RigidBody2D(params, u0, w0, 0.0, theta0, 0.0, 1000.0)
        aero = UnsteadyPanelSolver(Airfoil.naca("4415", 100), rho=1.225, kernels=route)
        o = body.outputs()
        r = aero.initialize(o["u"], o["w"], o["q"], o["theta"], delta0)
        rows, states = [], []
        for i in range(300):
            body.step(0.01, r.cl, 0.0, r.cm)
            o = body.outputs()
            delta = delta0 + (math.radians(1.0) if i >= 100 else 0.0)
            r = aero.step(0.01, o["u"], o["w"], o["q"], o["theta"], delta)
            rows.append(r)
            states.append(body.state.copy())
        return rows, np.array(states)

    (a, path_a), (b, path_b) = fly("numpy"), fly("compiled")
    assert max(r.n_wake for r in a) > 10  # the flap step shed a wake
    assert_same_runs({"numpy": a, "compiled": b})
    for name, x, y in zip(("u", "w", "q", "theta", "x", "z"), path_a.T, path_b.T):
        np.testing.assert_allclose(y, x, rtol=0, atol=RTOL * np.abs(x).max(), err_msg=name)


@needs_kernels
@pytest.mark.parametrize("seed", range(6))
def test_compiled_merge_equals_the_numpy_passes(seed):
    """A far wake of mixed signs and spacings merges to the same vortices on both routes (two
    passes, both offsets; merged vortices restart their velocity history)."""
    rng = np.random.default_rng(seed)
    k = 120
    x = np.cumsum(rng.uniform(0.02, 1.5, k))  # from the trailing edge out to ~90 chords
    y = rng.normal(0.0, 0.3, k)
    g = rng.normal(0.0, 1.0, k) * rng.choice([1.0, 1e-3], k)
    u, v = rng.normal(size=k), rng.normal(size=k)
    up = np.where(rng.random(k) < 0.2, np.nan, rng.normal(size=k))
    te, settings = (0.1, 0.02), MergeSettings(near=3.0, spacing=0.4, far=30.0)
    for first in (0, 1):
        data = np.stack([x, y, g, u, v, up, rng.normal(size=k)])
        reference, core = Wake(data.copy()), Wake(data.copy())
        for offset in (first, 1 - first):
            reference.merge(te, 1.0, settings, offset)
        compiled.merge(core, te, 1.0, settings, first)
        assert 0 < reference.size < k
        np.testing.assert_array_equal(core.data, reference.data)


def _panels_in_extended_precision(body, sigma, gamma, px, py):
    """influence.panel_velocity's formulas in numpy's longdouble (64-bit mantissa here): a reference
    about a thousand times finer than double precision."""
    ld = np.longdouble
    x, y = body.x.astype(ld), body.y.astype(ld)
    dx, dy = x[None, :] - px.astype(ld)[:, None], y[None, :] - py.astype(ld)[:, None]
    beta = np.arctan2(dx[:, :-1] * dy[:, 1:] - dy[:, :-1] * dx[:, 1:], dx[:, :-1] * dx[:, 1:] + dy[:, :-1] * dy[:, 1:])
    r2 = dx * dx + dy * dy
    log_ratio = 0.5 * (np.log(r2[:, :-1]) - np.log(r2[:, 1:]))
    angle = np.arctan2(y[1:] - y[:-1], x[1:] - x[:-1])
    c, s = np.cos(angle) / (2 * np.pi), np.sin(angle) / (2 * np.pi)
    ui, vi = log_ratio * c - beta * s, log_ratio * s + beta * c
    sheet = (np.ones(body.xm.size) if body.shape is None else body.shape).astype(ld)  # the vortex sheet's shape
    return ui @ sigma.astype(ld) + ld(gamma) * (vi @ sheet), vi @ sigma.astype(ld) - ld(gamma) * (ui @ sheet)


@needs_kernels
@pytest.mark.parametrize("spec, delta", [("4415", 0.0), ("0012", 0.25), ("23012", -0.3)])
def test_far_influence_of_the_body_is_exact_to_rounding(spec, delta):
    """The compiled flow's multipole for the body's influence far away (and its panels' terms near
    it) agrees with the panel formulas in extended precision to 2e-15 of the panels' own scale,
    from 1 to 100 chords; the double-precision panel sum it replaces loses digits with distance."""
    solver = UnsteadyPanelSolver(Airfoil.naca(spec, 100), chord=1.0, kernels="compiled")
    body = solver.body(delta)
    sigma, gamma = np.random.default_rng(3).normal(size=body.xm.size), 0.7
    angle = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    for r in (1.0, 1.9, 2.1, 3.0, 10.0, 100.0):
        px, py = 0.5 + r * np.cos(angle), r * np.sin(angle)
        scale = float(np.abs(sigma) @ body.length + abs(gamma) * body.perimeter) / (2 * np.pi * r)
        ref_u, ref_v = _panels_in_extended_precision(body, sigma, gamma, px, py)
        u, v = solver._core.body_velocity(delta, sigma, gamma, px, py)
        error = float(np.max(np.hypot(u - ref_u, v - ref_v))) / scale
        assert error < 2e-15, (r, error)
        if r >= 10.0:
            pu, pv = body.panel_velocity(px, py, sigma, gamma)
            assert error < 0.1 * float(np.max(np.hypot(pu - ref_u, pv - ref_v))) / scale


@needs_kernels
def test_compiled_rollback_is_bit_identical():
    """Restoring a saved state (and a step that failed) continues to the last bit as the run
    that was not interrupted."""
    def pitching(s, first, count):
        out = []
        for i in range(first, first + count):
            th = 0.03 * math.sin(0.2 * i)
            out.append(s.step(0.01, 30 * math.cos(th), 30 * math.sin(th), 0.6 * math.cos(0.2 * i), th))
        return out

    s = UnsteadyPanelSolver(Airfoil.naca("2412", 60), kernels="compiled", max_iter=12)
    pitching(s, 1, 40)
    saved = s.get_state()
    straight = pitching(s, 41, 30)
    s.set_state(saved)
    with pytest.raises(ShedPanelConvergenceError):
        s.step(0.01, 30.0, 25.0, 20.0, 0.2)  # a jump the shed panel cannot follow in twelve iterations
    with pytest.raises(AirfoilError, match="flap delta"):
        s.step(0.01, 30.0, 0.0, 0.0, 0.0, 1.0)  # a flap beyond its range
    again = pitching(s, 41, 30)
    for x, y in zip(straight, again):
        assert (x.cl, x.cm, x.cd, x.gamma_bound, x.n_wake) == (y.cl, y.cm, y.cd, y.gamma_bound, y.n_wake)
        assert np.array_equal(x.cp, y.cp)


def test_a_library_of_other_sources_is_not_used(tmp_path, monkeypatch):
    """A compiled core whose sources differ from core/ beside the loader is refused (the solvers then
    run their numpy stages), with the reason."""
    import shutil
    folder = tmp_path / "core"
    shutil.copytree(kernel_build.CORE, folder)
    (folder / "solver.c").write_text((folder / "solver.c").read_text() + "\n/* another build */\n")
    library = kernel_build.compile_core(tmp_path / kernel_build.LIBRARY, folder)
    monkeypatch.setattr(compiled, "_candidates", lambda: iter([library]))
    lib, reason = compiled._load()
    assert lib is None and "another core/" in reason


def test_numpy_route_when_asked_or_without_the_library(monkeypatch):
    """AFC_KERNELS=numpy makes the numpy stages the default; asking for the compiled route where
    it is missing is an error that says why."""
    code = "from airfoil_model import compiled as c; print(c.default_kernels())"
    out = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, AFC_KERNELS="numpy"),
                         capture_output=True, text=True, check=True, cwd=os.path.dirname(os.path.dirname(__file__)))
    assert out.stdout.strip() == "numpy"
    monkeypatch.setattr(compiled, "_LOADED", (None, "no library here"))
    with pytest.raises(AirfoilError, match="no library here"):
        UnsteadyPanelSolver(Airfoil.naca("0012", 40), kernels="compiled")
    with pytest.raises(AirfoilError, match="kernels = 'fortran'"):
        UnsteadyPanelSolver(Airfoil.naca("0012", 40), kernels="fortran")


def test_the_install_compiled_the_core():
    """The project's install compiled the core from these sources (the tests run on both routes)."""
    assert compiled.available(), compiled.why_not()
    assert compiled.default_kernels() in ROUTES


def test_a_saved_wake_of_uneven_arrays_is_refused():
    """set_state refuses a wake whose arrays differ in length (the numpy route's saved fields)."""
    s = UnsteadyPanelSolver(Airfoil.naca("0012", 40), kernels="numpy")
    s.initialize(10.0, 1.0)
    for _ in range(5):
        s.step(0.01, 10.0, 1.0 + 0.1 * _, 0.0, 0.0)
    state = s.get_state()
    state["wake"]["g"] = state["wake"]["g"][:-1]
    with pytest.raises(AirfoilError, match="differ in shape"):
        s.set_state(state)


@pytest.mark.parametrize("field, value", [("impulses", [[1.0, 2.0]]), ("impulses", []), ("impulses", "abc"),
                                          ("wake_change", [0.0] * 5), ("wake_change", ["x"] * 6)])
def test_a_saved_state_of_malformed_records_is_refused(field, value):
    """set_state refuses impulse or wake-change records of the wrong shape, naming the field, and
    the solver goes on from the state it had."""
    s = UnsteadyPanelSolver(Airfoil.naca("0012", 40), start="impulsive", kernels="numpy")
    for _ in range(5):
        s.step(0.01, 10.0, 0.5, 0.0, 0.0)
    state = s.get_state()
    with pytest.raises(AirfoilError, match=f"saved state: {field}"):
        s.set_state(dict(state, **{field: value}))
    assert s.step(0.01, 10.0, 0.5, 0.0, 0.0).n_wake == 5
