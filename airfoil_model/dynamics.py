"""Rigid-body dynamics of the airfoil in the vertical plane (body and earth axes).

The paper's equations 7-14 (section II.C), in Etkin's body axes: x forward
along the chord, z down, origin at the centre of gravity; earth axes x
forward, z down, altitude h = -z_e. With no thrust and constant m, I, rho, g:

    X = L sin(alpha) - D cos(alpha),   Z = -L cos(alpha) - D sin(alpha)
    du/dt = X/m - g sin(theta) - q w,   dw/dt = Z/m + g cos(theta) + q u
    dq/dt = M/I,                        dtheta/dt = q
    dx_e/dt = u cos(theta) + w sin(theta),   dz_e/dt = -u sin(theta) + w cos(theta)

with alpha = atan2(w, u), V = sqrt(u^2 + w^2) and L, D, M from CL, CD, CM on
the dynamic pressure of the body's own airspeed. Integrated with classical
fourth-order Runge-Kutta at a fixed internal step, loads held over a call.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import AirfoilError, saved_numbers

MAX_SUBSTEPS = 100_000  # RK4 substeps in one step: more is a unit mistake (AFC_MAX_SUBSTEPS in the core)

STATE_NAMES = ("u", "w", "q", "theta", "x_e", "z_e")
OUTPUT_NAMES = ("u", "w", "q", "theta", "x", "z", "h", "h_dot", "alpha", "V")  # RigidBody2D.output_values
G0 = 9.80665  # standard gravity [m/s^2]
RHO_SEA_LEVEL = 1.225  # ISA sea-level air density [kg/m^3]: every default density


@dataclass(frozen=True)
class BodyParameters:
    """Mass properties and reference geometry.

    Parameters
    ----------
    mass : float
        Mass [kg].
    inertia : float
        Pitch moment of inertia about the centre of gravity [kg m^2].
    rho : float
        Air density [kg/m^3].
    chord : float
        Reference chord [m].
    span : float
        Reference span [m] (area = chord * span).
    g : float
        Gravitational acceleration [m/s^2].
    """

    mass: float
    inertia: float
    rho: float = RHO_SEA_LEVEL
    chord: float = 1.0
    span: float = 1.0
    g: float = G0

    def __post_init__(self):
        for name in ("mass", "inertia", "rho", "chord", "span"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise AirfoilError(f"body parameter {name} = {value!r} must be finite and > 0")
        if not math.isfinite(self.g) or self.g < 0:
            raise AirfoilError(f"body parameter g = {self.g!r} must be finite and >= 0")

    @property
    def area(self) -> float:
        """Reference area chord * span [m^2]."""
        return self.chord * self.span


def body_to_earth(u: float, w: float, theta: float) -> tuple[float, float]:
    """Earth-axis velocity (dx_e/dt, dz_e/dt) [m/s] of body-axis velocity (u, w) at pitch theta [rad]."""
    c, s = math.cos(theta), math.sin(theta)
    return u * c + w * s, -u * s + w * c


def earth_to_body(vx: float, vz: float, theta: float) -> tuple[float, float]:
    """Body-axis velocity (u, w) [m/s] of earth-axis velocity (vx, vz) at pitch theta [rad]."""
    c, s = math.cos(theta), math.sin(theta)
    return vx * c - vz * s, vx * s + vz * c


def aero_to_body(lift: float, drag: float, alpha: float) -> tuple[float, float]:
    """Body-axis forces (X, Z) [N] of lift and drag [N] at angle of attack alpha [rad]."""
    c, s = math.cos(alpha), math.sin(alpha)
    return lift * s - drag * c, -lift * c - drag * s


def load_factor(state, cl: float, cd: float, p: BodyParameters) -> float:
    """Normal load factor n_z [1]: the aerodynamic force along the body's -z axis (up, normal to
    the chord) over the weight m g (standard gravity G0 where g = 0), at state [u, w, ...] under
    coefficients CL, CD: 1 in level flight, 1 + Delta n in a gust or a pull-up.

    With cos(alpha) = u / V and sin(alpha) = w / V the force (L cos(alpha) + D sin(alpha)) is
    1/2 rho S V (CL u + CD w): no angle is needed.
    """
    u, w = state[0], state[1]
    return 0.5 * p.rho * p.area * math.hypot(u, w) * (cl * u + cd * w) / (p.mass * (p.g if p.g > 0 else G0))


def derivatives(state, cl: float, cd: float, cm: float, p: BodyParameters) -> np.ndarray:
    """Time derivative of [u, w, q, theta, x_e, z_e] (SI units, rad) under coefficients CL, CD, CM.

    CM is about the centre of gravity, positive nose up.
    """
    return np.array(_rates(state, cl, cd, cm, p))


def _rates(state, cl: float, cd: float, cm: float, p: BodyParameters) -> tuple:
    """:func:`derivatives` as a tuple of floats (the integrator's form)."""
    u, w, q, theta = state[0], state[1], state[2], state[3]
    v2 = u * u + w * w
    alpha = math.atan2(w, u)
    qbar_s = 0.5 * p.rho * v2 * p.area
    x_force, z_force = aero_to_body(qbar_s * cl, qbar_s * cd, alpha)
    c, s = math.cos(theta), math.sin(theta)
    return (x_force / p.mass - p.g * s - q * w,
            z_force / p.mass + p.g * c + q * u,
            qbar_s * p.chord * cm / p.inertia,
            q,
            u * c + w * s,
            -u * s + w * c)


def rk4_step(f, y, dt: float) -> list:
    """One classical fourth-order Runge-Kutta step of dy/dt = f(y) (autonomous), y and f(y)
    sequences of floats: a few states cost less as Python floats than as numpy arrays."""
    half = 0.5 * dt
    k1 = f(y)
    k2 = f([a + half * b for a, b in zip(y, k1)])
    k3 = f([a + half * b for a, b in zip(y, k2)])
    k4 = f([a + dt * b for a, b in zip(y, k3)])
    sixth = dt / 6.0
    return [a + sixth * (b1 + 2.0 * b2 + 2.0 * b3 + b4) for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4)]


def integrate_held(f, y: np.ndarray, dt: float, max_substep: float, held: dict, what: str,
                   time: float) -> np.ndarray:
    """The state after dt [s] of dy/dt = f(y) with inputs held: RK4 in ceil(dt / max_substep)
    equal substeps (max_substep [s]).

    Raises
    ------
    AirfoilError
        A non-positive or non-finite dt, a non-finite held input (``held``: name -> value), more
        than MAX_SUBSTEPS substeps, or a state that became non-finite (``what`` names the model,
        ``time`` [s] is the start of the step).
    """
    if not (math.isfinite(dt) and dt > 0):
        raise AirfoilError(f"step dt = {dt!r} must be finite and > 0")
    for name, value in held.items():
        if not math.isfinite(value):
            raise AirfoilError(f"input {name} = {value!r} is not finite")
    n = max(1, math.ceil(dt / max_substep - 1e-12))
    if n > MAX_SUBSTEPS:
        raise AirfoilError(f"step dt = {dt!r} s needs {n} RK4 substeps of at most max_substep = "
                           f"{max_substep!r} s (limit {MAX_SUBSTEPS})")
    h = dt / n
    y = np.asarray(y, dtype=float).tolist()
    for _ in range(n):
        y = rk4_step(f, y, h)
    if not all(map(math.isfinite, y)):
        raise AirfoilError(f"{what} state became non-finite at t = {time + dt:g} s")
    return np.array(y)


class RigidBody2D:
    """Longitudinal rigid body stepped with RK4, loads held over each call.

    Parameters
    ----------
    params : BodyParameters
        Mass, inertia, density, chord, span, g.
    u0, w0 : float
        Initial body-axis velocity of the centre of gravity [m/s].
    q0 : float
        Initial pitch rate [rad/s].
    theta0 : float
        Initial pitch angle [rad].
    x0 : float
        Initial earth-axis position forward [m].
    h0 : float
        Initial altitude [m] (z_e = -h).
    max_substep : float
        Largest internal RK4 step [s]; a call of length dt takes
        ceil(dt / max_substep) equal substeps.
    """

    def __init__(self, params: BodyParameters, u0: float = 0.0, w0: float = 0.0, q0: float = 0.0,
                 theta0: float = 0.0, x0: float = 0.0, h0: float = 0.0, max_substep: float = 0.01):
        if not (math.isfinite(max_substep) and max_substep > 0):
            raise AirfoilError(f"max_substep = {max_substep!r} must be finite and > 0")
        self.params = params
        self.max_substep = float(max_substep)
        self.time = 0.0
        self.state = np.array([u0, w0, q0, theta0, x0, -h0], dtype=float)
        if not np.all(np.isfinite(self.state)):
            raise AirfoilError(f"initial state {dict(zip(STATE_NAMES, self.state))} is not finite")

    def step(self, dt: float, cl: float, cd: float, cm: float) -> np.ndarray:
        """Advance by dt [s] with CL, CD, CM (about the c.g.) held; returns the new state."""
        f = lambda y: _rates(y, cl, cd, cm, self.params)
        self.state = integrate_held(f, self.state, dt, self.max_substep, {"CL": cl, "CD": cd, "CM": cm},
                                    "body", self.time)
        self.time += dt
        return self.state

    # Outputs
    @property
    def alpha(self) -> float:
        """Angle of attack atan2(w, u) [rad]."""
        return math.atan2(self.state[1], self.state[0])

    @property
    def airspeed(self) -> float:
        """Airspeed V [m/s]."""
        return math.hypot(self.state[0], self.state[1])

    @property
    def altitude(self) -> float:
        """Altitude h = -z_e [m]."""
        return -self.state[5]

    def outputs(self) -> dict[str, float]:
        """All outputs: u, w, q, theta, x, z, h, h_dot, alpha, V (SI, rad)."""
        return dict(zip(OUTPUT_NAMES, self.output_values()))

    def output_values(self) -> tuple[float, ...]:
        """The outputs' values in the order of ``OUTPUT_NAMES`` (SI, rad)."""
        u, w, q, theta, x, z = self.state.tolist()  # Python floats: one conversion
        return (u, w, q, theta, x, z, -z, u * math.sin(theta) - w * math.cos(theta), math.atan2(w, u),
                math.hypot(u, w))

    def get_state(self) -> np.ndarray:
        """Everything needed to resume exactly: [time, u, w, q, theta, x_e, z_e]."""
        return np.concatenate([[self.time], self.state])

    def set_state(self, saved) -> None:
        """Restore a state from :meth:`get_state`."""
        saved = saved_numbers(saved, 7, "the body's state")
        self.time = saved[0]
        self.state = np.array(saved[1:])
