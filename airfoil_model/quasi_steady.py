"""Quasi-steady aerodynamics from the steady panel solver, and the coupled loop on it.

The loads at each instant are the steady loads at the current angle of
attack and flap angle (no wake memory, no pitch-rate terms). Good for trim,
controller design and quick checks; the unsteady solver replaces it in the
co-simulation.
"""
from __future__ import annotations

import math

import numpy as np

from .dynamics import RigidBody2D
from .errors import AirfoilError
from .flap import FlapCache
from .geometry import Airfoil
from .panel_steady import SteadyPanelSolver

# The steady solution's lift and moment for each choice of loads.
LOADS = {"extrapolated": ("cl", "cm"), "panels": ("cl_panels", "cm_panels"),
         "pressure": ("cl_pressure", "cm_pressure")}


class QuasiSteadyAero:
    """Steady CL and CM (about a chosen point) as functions of alpha and delta.

    Parameters
    ----------
    airfoil : Airfoil
        The undeflected airfoil.
    hinge_x : float
        Flap hinge chord fraction [1].
    x_ref : float
        Moment reference point chord fraction [1] (the centre of gravity).
    cache_size : int
        How many flap angles keep a factored solver.
    loads : {"extrapolated", "panels", "pressure"}
        Which steady loads: ``cl``/``cm`` extrapolated in the panel count (most accurate),
        the Hess–Smith far-field ``cl_panels``/``cm_panels`` on these panels (what the
        unsteady solver and the Aerodynamics FMU give in steady flow), or the
        pressure-integrated ``cl_pressure``/``cm_pressure``.
    delta_step : float, optional
        When given [rad], flap angles between multiples of it are linearly
        interpolated between the two neighbouring exact solutions (the loads
        are nearly linear in delta), so that a continuously moving flap does
        not assemble a new solver at every step. Multiples are exact.
    """

    def __init__(self, airfoil: Airfoil, hinge_x: float = 0.75, x_ref: float = 0.25,
                 cache_size: int = 256, delta_step: float | None = None, loads: str = "extrapolated"):
        self.airfoil = airfoil
        self.hinge_x = float(hinge_x)
        self.x_ref = float(x_ref)
        self._cache = FlapCache(airfoil, hinge_x, SteadyPanelSolver, cache_size)
        if delta_step is not None and not (math.isfinite(delta_step) and delta_step > 0):
            raise AirfoilError(f"delta_step = {delta_step!r} must be finite and > 0")
        self.delta_step = delta_step
        if loads not in LOADS:
            raise AirfoilError(f"loads = {loads!r}: expected one of {', '.join(LOADS)}")
        self._names = LOADS[loads]

    def solver(self, delta: float) -> SteadyPanelSolver:
        """The factored solver of the airfoil with flap angle delta [rad] (cached)."""
        return self._cache(delta)

    def coefficients(self, alpha: float, delta: float) -> tuple[float, float, float]:
        """(CL, CD, CM) at alpha [rad] and delta [rad]; CD = 0 (inviscid), CM about x_ref."""
        step = self.delta_step
        if step is not None and float(delta) not in self._cache:
            k = math.floor(delta / step)
            frac = delta / step - k
            if frac > 1e-12:
                lo = self.exact(alpha, k * step)
                hi = self.exact(alpha, (k + 1) * step)
                return (lo[0] + frac * (hi[0] - lo[0]), 0.0, lo[2] + frac * (hi[2] - lo[2]))
            delta = k * step
        return self.exact(alpha, delta)

    def exact(self, alpha: float, delta: float, x_ref: float | None = None) -> tuple[float, float, float]:
        """(CL, CD, CM) at alpha [rad] and exactly this delta [rad] (no table interpolation), CM
        about x_ref [1] (default: the aero's)."""
        sol = self.solver(delta).solve(alpha_rad=alpha, x_ref=self.x_ref if x_ref is None else x_ref)
        cl, cm = self._names
        return getattr(sol, cl), 0.0, getattr(sol, cm)


def simulate_quasi_steady(aero: QuasiSteadyAero, body: RigidBody2D, t_end: float, dt: float,
                          controller=None, delta: float = 0.0) -> dict[str, np.ndarray]:
    """Couple quasi-steady aerodynamics, the rigid body and an optional controller.

    The loop of the paper's Figure 3 with explicit (Gauss-Seidel) coupling:
    at each step the controller samples when due, the loads are evaluated at
    the current state and flap angle, and the body advances by dt with them.

    Parameters
    ----------
    aero : QuasiSteadyAero
        Aerodynamics; its x_ref must be the body's centre of gravity.
    body : RigidBody2D
        The body, at its initial state.
    t_end : float
        Duration [s].
    dt : float
        Communication step [s].
    controller : Controller, optional
        Flap controller; without one the flap stays at ``delta``.
    delta : float
        Fixed flap angle [rad] when there is no controller.

    Returns
    -------
    dict of ndarray
        Time histories: t, u, w, q, theta, x, z, h, h_dot, alpha, V, delta, CL, CM.
    """
    if not (math.isfinite(dt) and dt > 0 and math.isfinite(t_end) and t_end > 0):
        raise AirfoilError(f"t_end = {t_end!r} and dt = {dt!r} must be finite and > 0")
    n = int(round(t_end / dt))
    keys = ("t", "u", "w", "q", "theta", "x", "z", "h", "h_dot", "alpha", "V", "delta", "CL", "CM")
    out = {k: np.empty(n + 1) for k in keys}

    def record(k, cl, cm):
        o = body.outputs()
        o.update(t=body.time, delta=delta, CL=cl, CM=cm)
        for key in keys:
            out[key][k] = o[key]

    for k in range(n + 1):
        o = body.outputs()
        if controller is not None and controller.sample_due(body.time):
            delta = controller.update(o["theta"], o["q"], o["h"], o["h_dot"])
        cl, cd, cm = aero.coefficients(o["alpha"], delta)
        record(k, cl, cm)
        if k < n:
            body.step(dt, cl, cd, cm)
    return out
