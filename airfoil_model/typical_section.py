"""The typical section: a rigid airfoil on a plunge spring and a pitch spring at its elastic axis.

The classical aeroelastic model (Bisplinghoff, Ashley & Halfman 1955; Hodges & Pierce 2011,
ch. 5), flying at a constant speed V. About the elastic axis (EA), plunge h positive down, pitch
alpha positive nose up::

    m h'' + S a'' + c_h h' + k_h h = F_h
    S h'' + I a'' + c_a a' + k_a a = M

with S the static moment about the EA (positive when the centre of gravity is aft of it), I the
moment of inertia about the EA, F_h the downward aerodynamic force and M the aerodynamic moment
about the EA, nose up. The lift L is perpendicular and the drag D parallel to the relative wind,
which comes from the direction of flight (V forward, h' down), so F_h = -(L V + D h') / sqrt(V^2 +
h'^2). Integrated with classical RK4 (:func:`airfoil_model.dynamics.rk4_step`), loads held over
each step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import integrate_held
from .errors import AirfoilError, saved_numbers

STATE_NAMES = ("h", "alpha", "h_dot", "alpha_dot")


@dataclass(frozen=True)
class SectionParameters:
    """Structural parameters of the typical section (SI units, per unit span or per section).

    Parameters
    ----------
    V : float
        Flight speed [m/s] (> 0, constant).
    m : float
        Mass [kg] (> 0).
    S : float
        Static moment about the elastic axis [kg m], positive when the c.g. is aft of it.
    I : float
        Moment of inertia about the elastic axis [kg m^2] (> 0, with S^2 < m I).
    k_h : float
        Plunge stiffness [N/m] (> 0).
    k_alpha : float
        Pitch stiffness [N m/rad] (> 0).
    c_h : float
        Plunge damping [N s/m] (>= 0).
    c_alpha : float
        Pitch damping [N m s/rad] (>= 0).
    """

    V: float
    m: float
    S: float
    I: float  # noqa: E741 - the moment of inertia's usual name
    k_h: float
    k_alpha: float
    c_h: float = 0.0
    c_alpha: float = 0.0

    def __post_init__(self):
        for name in ("V", "m", "S", "I", "k_h", "k_alpha", "c_h", "c_alpha"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise AirfoilError(f"typical section {name} = {value!r} is not finite")
        for name in ("V", "m", "I", "k_h", "k_alpha"):
            if getattr(self, name) <= 0:
                raise AirfoilError(f"typical section {name} = {getattr(self, name)!r} must be > 0")
        for name in ("c_h", "c_alpha"):
            if getattr(self, name) < 0:
                raise AirfoilError(f"typical section {name} = {getattr(self, name)!r} must be >= 0")
        if self.S * self.S >= self.m * self.I:
            raise AirfoilError(f"typical section S^2 = {self.S * self.S:g} >= m I = {self.m * self.I:g}: "
                               "the mass matrix is not positive definite (S = m x_cg, I >= m x_cg^2)")

    @property
    def mass_matrix(self) -> np.ndarray:
        """[[m, S], [S, I]] [kg, kg m; kg m, kg m^2]."""
        return np.array([[self.m, self.S], [self.S, self.I]])


def plunge_force(lift: float, drag: float, speed: float, h_dot: float) -> float:
    """Downward aerodynamic force [N] from lift and drag [N] at flight speed [m/s] and plunge rate
    h_dot [m/s] (down): the vertical part of the force, lift normal to the relative wind."""
    return -(lift * speed + drag * h_dot) / math.hypot(speed, h_dot)


def derivatives(state, lift: float, drag: float, moment: float, p: SectionParameters) -> tuple:
    """Time derivative of [h, alpha, h_dot, alpha_dot] (SI, rad) under the held loads (floats): the
    mass matrix [[m, S], [S, I]] solved by Cramer's rule (plain floats round alike everywhere)."""
    h, a, hd, ad = state
    f_h = plunge_force(lift, drag, p.V, hd) - p.c_h * hd - p.k_h * h
    f_a = moment - p.c_alpha * ad - p.k_alpha * a
    det = p.m * p.I - p.S * p.S
    return hd, ad, (p.I * f_h - p.S * f_a) / det, (p.m * f_a - p.S * f_h) / det


class TypicalSection:
    """The typical section stepped with RK4, loads held over each call.

    Parameters
    ----------
    params : SectionParameters
    h0, alpha0 : float
        Initial plunge [m] (down) and pitch [rad] (nose up).
    h_dot0, alpha_dot0 : float
        Initial plunge rate [m/s] and pitch rate [rad/s].
    max_substep : float
        Largest internal RK4 step [s].
    """

    def __init__(self, params: SectionParameters, h0: float = 0.0, alpha0: float = 0.0, h_dot0: float = 0.0,
                 alpha_dot0: float = 0.0, max_substep: float = 0.001):
        if not (math.isfinite(max_substep) and max_substep > 0):
            raise AirfoilError(f"max_substep = {max_substep!r} must be finite and > 0")
        self.params = params
        self.max_substep = float(max_substep)
        self.time = 0.0
        self.state = np.array([h0, alpha0, h_dot0, alpha_dot0], dtype=float)
        if not np.all(np.isfinite(self.state)):
            raise AirfoilError(f"initial state {dict(zip(STATE_NAMES, self.state))} is not finite")

    def step(self, dt: float, lift: float, moment: float, drag: float = 0.0) -> np.ndarray:
        """Advance by dt [s] with lift [N], moment about the EA [N m] and drag [N] held."""
        f = lambda y: derivatives(y, lift, drag, moment, self.params)
        self.state = integrate_held(f, self.state, dt, self.max_substep, {"L": lift, "M": moment, "D": drag},
                                    "typical section", self.time)
        self.time += dt
        return self.state

    def outputs(self) -> dict[str, float]:
        """The Aerodynamics FMU's kinematics at the EA — body-axis u, w [m/s] (x forward, z down),
        q [rad/s], theta [rad] — and plunge [m], pitch [rad], plunge_rate [m/s], pitch_rate [rad/s]."""
        h, a, hd, ad = self.state.tolist()
        c, s = math.cos(a), math.sin(a)
        V = self.params.V
        return {"u": V * c - hd * s, "w": V * s + hd * c, "q": ad, "theta": a,
                "plunge": h, "pitch": a, "plunge_rate": hd, "pitch_rate": ad}

    def get_state(self) -> np.ndarray:
        """Everything needed to resume exactly: [time, h, alpha, h_dot, alpha_dot]."""
        return np.concatenate([[self.time], self.state])

    def set_state(self, saved) -> None:
        """Restore a state from :meth:`get_state`."""
        saved = saved_numbers(saved, 5, "typical section state")
        self.time = saved[0]
        self.state = np.array(saved[1:])
