"""Fixture factories shared by the test modules: airfoils, files, references."""
from __future__ import annotations

import numpy as np

from airfoil_model import Airfoil
from tests.reference.karman_trefftz import KarmanTrefftz


def kt_section(te_angle_deg: float = 10.0) -> KarmanTrefftz:
    """The ~15 % thick, 2.5 % cambered Kármán–Trefftz section of the accuracy table."""
    return KarmanTrefftz(mu=complex(-0.10, 0.06), te_angle_deg=te_angle_deg)


def kt_airfoil(n_panels: int, kt: KarmanTrefftz | None = None) -> Airfoil:
    """Panel nodes exactly on the Kármán–Trefftz contour."""
    kt = kt or kt_section()
    x, y = kt.coordinates(n_panels)
    return Airfoil(x, y, name="Karman-Trefftz")


def circle(n_panels: int) -> Airfoil:
    """Circle of diameter 1 through (0, 0) and (1, 0), nodes clockwise from (1, 0)."""
    phi = -np.linspace(0.0, 2 * np.pi, n_panels + 1)
    x, y = 0.5 + 0.5 * np.cos(phi), 0.5 * np.sin(phi)
    x[-1], y[-1] = x[0], y[0]
    return Airfoil(x, y, name="circle")


def selig_text(airfoil: Airfoil, title: str = "TEST AIRFOIL") -> str:
    """The airfoil as a Selig file: upper surface TE -> LE, then lower LE -> TE."""
    x, y = airfoil.x[::-1], airfoil.y[::-1]
    return title + "\n" + "".join(f" {a:.10f}  {b:.10f}\n" for a, b in zip(x, y))


def lednicer_text(airfoil: Airfoil, title: str = "TEST AIRFOIL") -> str:
    """The airfoil as a Lednicer file: counts, upper LE -> TE, lower LE -> TE."""
    (xl, yl), (xu, yu) = airfoil.surfaces()
    rows = lambda xs, ys: "".join(f" {a:.10f}  {b:.10f}\n" for a, b in zip(xs, ys))
    return (f"{title}\n {xu.size}.  {xl.size}.\n\n" + rows(xu, yu) + "\n" + rows(xl, yl))


def write(tmp_path, name: str, text: str):
    """Write text to tmp_path / name and return the path."""
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------ flight
def paper_body_parameters():
    """The paper's dynamic case: rho = 1, m = 84.57 kg, I = 6.38e4 kg m^2 as printed, c = 1 m."""
    from airfoil_model.dynamics import BodyParameters
    return BodyParameters(mass=84.57, inertia=6.38e4, rho=1.0, chord=1.0, span=1.0)


def paper_flight(n_panels: int = 100):
    """(airfoil, params, quasi-steady aero about c/4, level-flight speed at alpha = delta = 0)."""
    import math

    from airfoil_model.quasi_steady import QuasiSteadyAero
    from airfoil_model.trim import trim_cg_speed
    airfoil = Airfoil.naca("4415", n_panels)
    params = paper_body_parameters()
    speed = trim_cg_speed(airfoil, params).speed
    aero = QuasiSteadyAero(airfoil, hinge_x=0.75, x_ref=0.25, delta_step=math.radians(0.25))
    return airfoil, params, aero, speed


# --------------------------------------------------------------- unsteady
def harmonic_run(designation="0004", n_panels=160, k=0.5, mode="pitch", amplitude=0.01,
                 cycles=4, steps_per_cycle=80, wake="prescribed", merge=None, speed=10.0, x_ref=0.25):
    """Harmonic pitch about x_ref (amplitude [rad]) or plunge (amplitude h0/b) at reduced frequency k.

    Returns (t, loads, omega): time [s], a dict of arrays ``cl``, ``cd``, ``cm`` (far field),
    ``cl_pressure``, ``cd_pressure``, ``cm_pressure``, ``alpha`` from an UnsteadyPanelSolver run
    (chord 1 m, steady start, moment about x_ref), and omega [rad/s].
    """
    import math

    from airfoil_model.panel_unsteady import UnsteadyPanelSolver
    from airfoil_model.wake import MergeSettings
    solver = UnsteadyPanelSolver(Airfoil.naca(designation, n_panels), chord=1.0, x_ref=x_ref,
                                 start="steady", wake=wake,
                                 merge=merge if merge is not None else MergeSettings(enabled=False))
    omega = 2 * speed * k
    dt = 2 * math.pi / omega / steps_per_cycle
    rows = []
    for i in range(1, cycles * steps_per_cycle + 1):
        t = i * dt
        if mode == "pitch":
            th = amplitude * math.sin(omega * t)
            r = solver.step(dt, speed * math.cos(th), speed * math.sin(th),
                            amplitude * omega * math.cos(omega * t), th)
        else:
            h_dot = amplitude * 0.5 * omega * math.cos(omega * t)
            r = solver.step(dt, speed, h_dot, 0.0, 0.0)
        rows.append((t, *(getattr(r, name) for name in HARMONIC_LOADS)))
    t, *loads = np.array(rows).T
    return t, dict(zip(HARMONIC_LOADS, loads)), omega


HARMONIC_LOADS = ("cl", "cd", "cm", "cl_pressure", "cd_pressure", "cm_pressure", "alpha")


def fit_sine(t, y, omega):
    """Complex amplitude X of y ~ Im(X exp(i omega t)) + mean (least squares)."""
    a = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    s, c, _ = np.linalg.lstsq(a, y, rcond=None)[0]
    return complex(s, c)


# ------------------------------------------------------------------ master
def scenario_system(name: str, built_fmus: dict, **overrides):
    """A built-in scenario with its FMUs resolved to the session's build; fields overridden."""
    from orchestrator.cli import scenario_path
    from orchestrator.scenario import load
    system, info = load(scenario_path(name), lambda fmu, base: built_fmus[fmu])
    for key, value in overrides.items():
        setattr(system, key, value)
    return system, info


def every_output(system) -> list[tuple[str, str]]:
    """Every output (Real and Integer) of every component of the system."""
    from fmpy import read_model_description
    return [(c.name, v.name) for c in system.components for v in read_model_description(str(c.fmu)).modelVariables
            if v.causality == "output"]


def every_output_run(name: str, fmus: dict):
    """A built-in scenario through ``fmus`` with every output recorded (a sweep scenario: its
    polar sweep): the master's Result."""
    from orchestrator.master import Master
    system, info = scenario_system(name, fmus)
    if "sweep" in info:
        from orchestrator.fmu_polar import run_polar_sweep
        return run_polar_sweep(system, info["sweep"])
    system.record = every_output(system)
    result = Master(system).run()
    if result.failure is not None:
        raise AssertionError(f"{name}: {result.failure}")
    return result
