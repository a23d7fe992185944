"""Loads of the unsteady solver: pressure integration and the vortex-impulse lift.

Both are kernels of plain arrays: the solver (``panel_unsteady``) supplies the surface
velocities and the body geometry (metres, chord frame: x aft, y up).
"""
from __future__ import annotations

import math


def backward_difference(h1: float, h2: float) -> tuple[float, float, float]:
    """Weights (c_now, c_1, c_0) of the second-order backward difference of a derivative at t2
    from values at t2, t1 = t2 - h2 and t0 = t1 - h1 [s]: f' = c_now f2 + c_1 f1 + c_0 f0 [1/s]."""
    return ((2 * h2 + h1) / (h2 * (h1 + h2)), -(h1 + h2) / (h1 * h2), h2 / (h1 * (h1 + h2)))


def pressure_loads(body, chord: float, x_ref: float, u: float, w: float, qt, ku, kv, dphi):
    """Unsteady Bernoulli pressure and its load coefficients.

    Parameters
    ----------
    body : panel geometry
        ``length``, ``nx``, ``ny``, ``xm``, ``ym`` of the panels [m].
    chord : float
        Chord [m].
    x_ref : float
        Moment reference point, chord fraction [1].
    u, w : float
        Body-axis velocity of the reference point [m/s] (sets alpha and the dynamic pressure).
    qt : ndarray
        Tangential velocity at the midpoints relative to the body [m/s].
    ku, kv : ndarray
        Velocity of the air relative to the body frame at the midpoints [m/s].
    dphi : ndarray
        d(potential)/dt at the midpoints [m^2/s^2].

    Returns
    -------
    cp : ndarray
        Pressure coefficient at the midpoints [1].
    cl, cd, cm : float
        Lift, drag and nose-up moment (about ``x_ref``) coefficients [1].
    alpha : float
        atan2(w, u) [rad].
    speed : float
        Airspeed [m/s].
    """
    v2 = u * u + w * w
    vp2 = ku * ku + kv * kv  # |V_p|^2: the panel's speed through the still air
    cp = (vp2 - qt * qt - 2.0 * dphi) / v2
    # Force per unit span / (q_inf c): -sum cp n l / c.
    fl = -cp * body.length / chord
    fx, fy = fl @ body.nx, fl @ body.ny
    rx = (body.xm - x_ref * chord) / chord
    ry = body.ym / chord
    m_ccw = rx @ (fl * body.ny) - ry @ (fl * body.nx)
    alpha = math.atan2(w, u)
    ca, sa = math.cos(alpha), math.sin(alpha)
    return cp, float(-fx * sa + fy * ca), float(fx * ca + fy * sa), float(-m_ccw), alpha, math.sqrt(v2)


def impulse_lift(history, theta: float, alpha: float, speed: float, chord: float) -> float:
    """Lift coefficient from the rate of change of the vortex impulse, or NaN before three
    points exist.

    Parameters
    ----------
    history : list of (t [s], Px, Py)
        The last three impulses per unit span and density (inertial frame) [m^3/s].
    theta : float
        Pitch angle [rad] (inertial -> chord frame).
    alpha, speed : float
        Angle of attack [rad] and airspeed [m/s].
    chord : float
        Chord [m].
    """
    if len(history) < 3:
        return math.nan
    (t0, x0, y0), (t1, x1, y1), (t2, x2, y2) = history
    c2, c1, c0 = backward_difference(t1 - t0, t2 - t1)
    fx = -(c2 * x2 + c1 * x1 + c0 * x0)
    fy = -(c2 * y2 + c1 * y1 + c0 * y0)
    # To the chord frame, then onto the lift direction.
    c, sn = math.cos(theta), math.sin(theta)
    fcx, fcy = c * fx - sn * fy, sn * fx + c * fy
    ca, sa = math.cos(alpha), math.sin(alpha)
    return float((-fcx * sa + fcy * ca) / (0.5 * speed**2 * chord))


