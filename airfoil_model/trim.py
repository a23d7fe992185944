"""Equilibrium (trim) of the airfoil in level flight with the steady aerodynamics.

In level, unaccelerated flight (theta = alpha, no thrust, inviscid so D = 0)
the body equations balance when the lift equals the weight and the moment
about the centre of gravity vanishes. Two ways to get there:

- :func:`trim_alpha_delta`: given the speed and the c.g., the angle of
  attack and flap angle (two unknowns, two equations, Newton's method);
- :func:`trim_cg_speed`: given alpha and delta, the c.g. position and speed
  (closed form), as in the paper's trimmed case.

Both report the residual accelerations of the body equations at the trimmed
state, so the equilibrium is checked on the equations actually integrated.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .dynamics import BodyParameters, derivatives
from .errors import AirfoilError
from .flap import DELTA_MAX
from .geometry import Airfoil
from .quasi_steady import QuasiSteadyAero

ALPHA_MAX = math.radians(20.0)  # largest trim angle of attack searched [rad]: beyond it the flow separates


@dataclass(frozen=True)
class TrimResult:
    """A trimmed level-flight state.

    Attributes
    ----------
    alpha, delta, theta : float
        Angle of attack, flap angle and pitch [rad] (theta = alpha).
    speed : float
        Airspeed V [m/s].
    x_ref : float
        Centre-of-gravity chord fraction [1].
    u, w : float
        Body-axis velocity [m/s].
    cl, cm : float
        Lift coefficient and moment coefficient about the c.g. [1].
    residual : ndarray
        (du/dt [m/s^2], dw/dt [m/s^2], dq/dt [rad/s^2]) of the body equations
        at this state: all ~0 at a true equilibrium.
    """

    alpha: float
    delta: float
    theta: float
    speed: float
    x_ref: float
    u: float
    w: float
    cl: float
    cm: float
    residual: np.ndarray


def _result(aero: QuasiSteadyAero, params: BodyParameters, alpha, delta, speed) -> TrimResult:
    cl, cd, cm = aero.coefficients(alpha, delta)
    u, w = speed * math.cos(alpha), speed * math.sin(alpha)
    state = np.array([u, w, 0.0, alpha, 0.0, 0.0])
    res = derivatives(state, cl, cd, cm, params)[:3]
    return TrimResult(alpha, delta, alpha, speed, aero.x_ref, u, w, cl, cm, res)


def trim_alpha_delta(airfoil: Airfoil, params: BodyParameters, speed: float, x_ref: float = 0.25,
                     hinge_x: float = 0.75, tol: float = 1e-12, max_iter: int = 30,
                     loads: str = "extrapolated") -> TrimResult:
    """Angle of attack and flap angle of level flight at a given speed and c.g.

    Parameters
    ----------
    airfoil : Airfoil
        Undeflected airfoil.
    params : BodyParameters
        Mass, inertia, density, chord, span, g.
    speed : float
        Airspeed [m/s].
    x_ref : float
        Centre of gravity, chord fraction [1].
    hinge_x : float
        Flap hinge, chord fraction [1].
    tol : float
        Convergence tolerance on the coefficients.
    max_iter : int
        Newton iterations allowed.
    loads : {"extrapolated", "panels", "pressure"}
        Steady loads to trim with (see QuasiSteadyAero); "extrapolated" matches the
        unsteady solver and the Aerodynamics FMU exactly with their default method,
        "panels" with ``method="hess-smith"``.

    Raises
    ------
    AirfoilError
        If no trim is found with the flap within its supported range.
    """
    if not (math.isfinite(speed) and speed > 0):
        raise AirfoilError(f"trim speed = {speed!r} must be finite and > 0")
    aero = QuasiSteadyAero(airfoil, hinge_x, x_ref, loads=loads)
    cl_req = params.mass * params.g / (0.5 * params.rho * speed**2 * params.area)

    def residual(x):
        cl, _, cm = aero.coefficients(x[0], x[1])
        return np.array([cl - cl_req, cm])

    x = np.array([0.0, 0.0])
    h = 1e-4
    for _ in range(max_iter):
        f = residual(x)
        if np.abs(f).max() < tol:
            break
        jac = np.column_stack([(residual(x + [h, 0.0]) - f) / h, (residual(x + [0.0, h]) - f) / h])
        x = x - np.linalg.solve(jac, f)
        if abs(x[1]) > DELTA_MAX or abs(x[0]) > ALPHA_MAX:
            raise AirfoilError(f"no level-flight trim at V = {speed:g} m/s, x_ref = {x_ref:g}: "
                               f"needs alpha = {math.degrees(x[0]):.1f} deg, delta = "
                               f"{math.degrees(x[1]):.1f} deg")
    else:
        raise AirfoilError(f"trim did not converge in {max_iter} iterations")
    return _result(aero, params, float(x[0]), float(x[1]), speed)


def trim_cg_speed(airfoil: Airfoil, params: BodyParameters, alpha: float = 0.0, delta: float = 0.0,
                  hinge_x: float = 0.75, loads: str = "extrapolated") -> TrimResult:
    """Centre of gravity and speed of level flight at a given alpha and delta (the paper's way).

    CM about x_ref, linear in x_ref, vanishes at x_ref = 0.25 - CM_c/4 / (dCM/dx_ref) (the
    slope is the chord-normal force of the loads' own moment transfer), and the lift equals
    the weight at V = sqrt(2 m g / (rho S CL)).

    Parameters
    ----------
    alpha, delta : float
        Angle of attack and flap angle [rad].
    """
    aero = QuasiSteadyAero(airfoil, hinge_x, 0.25, loads=loads)
    cl, _, cm = aero.exact(alpha, delta)
    if cl <= 0:
        raise AirfoilError(f"no level flight at alpha = {math.degrees(alpha):g} deg, delta = "
                           f"{math.degrees(delta):g} deg: CL = {cl:.4f} is not positive")
    x_ref = 0.25 - cm / (aero.exact(alpha, delta, x_ref=1.25)[2] - cm)
    speed = math.sqrt(params.mass * params.g / (0.5 * params.rho * params.area * cl))
    return _result(QuasiSteadyAero(airfoil, hinge_x, x_ref, loads=loads), params, alpha, delta, speed)


def flap_for_zero_moment(airfoil: Airfoil, alpha: float, x_ref: float = 0.25, hinge_x: float = 0.75,
                         tol: float = 1e-12, loads: str = "extrapolated") -> float:
    """Flap angle [rad] that cancels the moment about x_ref at angle of attack alpha [rad].

    The bang-bang controller's in-band deflection. Secant iterations on the
    (nearly linear) CM(delta).
    """
    aero = QuasiSteadyAero(airfoil, hinge_x, x_ref, loads=loads)
    f = lambda d: aero.coefficients(alpha, d)[2]
    d0, d1 = 0.0, math.radians(5.0)
    f0, f1 = f(d0), f(d1)
    for _ in range(40):
        if abs(f1) < tol:
            break
        d0, d1, f0 = d1, d1 - f1 * (d1 - d0) / (f1 - f0), f1
        if abs(d1) > DELTA_MAX:
            raise AirfoilError(f"no flap angle within +/-{math.degrees(DELTA_MAX):g} deg cancels the moment about "
                               f"x_ref = {x_ref:g} at alpha = {math.degrees(alpha):g} deg")
        f1 = f(d1)
    return d1
