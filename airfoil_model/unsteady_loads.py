"""Loads of the unsteady solver: pressure integration and the far-field loads of the impulses.

Both are kernels of plain arrays: the solver (``panel_unsteady``) supplies the surface
velocities and the body geometry (metres, chord frame: x aft, y up).
"""
from __future__ import annotations

import math
from typing import NamedTuple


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


def far_field_coefficients(force: complex, moment: float, theta: float, alpha: float, speed: float,
                           chord: float) -> tuple[float, float, float]:
    """Lift, drag and nose-up moment coefficients of a force and a moment per unit density.

    Parameters
    ----------
    force : complex
        Force per unit span and density, fx + i fy in the inertial frame [m^3/s^2].
    moment : float
        Counter-clockwise moment per unit span and density about the reference point [m^4/s^2].
    theta : float
        Pitch angle [rad] (inertial -> chord frame).
    alpha, speed : float
        Angle of attack [rad] and airspeed [m/s].
    chord : float
        Chord [m].

    Returns
    -------
    cl, cd, cm : float
        [1]; nose up is clockwise with x aft.
    """
    c, sn = math.cos(theta), math.sin(theta)
    fcx, fcy = c * force.real - sn * force.imag, sn * force.real + c * force.imag  # chord frame
    ca, sa = math.cos(alpha), math.sin(alpha)
    q = 0.5 * speed * speed * chord
    return (float((-fcx * sa + fcy * ca) / q), float((fcx * ca + fcy * sa) / q), float(-moment / (q * chord)))


class Impulses(NamedTuple):
    """The body's impulses at one instant, per unit density, about the reference point a of that
    instant (inertial axes, the air at rest at infinity), and the free vorticity's totals.

    The loads are rates about one fixed point: the force is -d Pi / dt and the counter-clockwise
    moment -dB/dt, Pi taken from the far field of the singularities (so that steady flow gives the
    steady solver's Kutta–Joukowski lift and Blasius moment exactly), B from the equivalent
    vorticity. The body's part is differenced from these records (:meth:`body_about`); the free
    vorticity's (wake and shed panel) from the exact changes of each step (:class:`WakeChange`);
    :meth:`moment_correction` carries the moment over from the one impulse of the body to the
    other.

    Attributes
    ----------
    a : complex
        The reference point [m].
    pi : complex
        D - A V_c: 2 pi times the second Laurent coefficient of the perturbation velocity of
        the body's panels (z from a), less the momentum of the fluid that would fill the body
        moving with it [m^3/s].
    q_gamma : complex
        The body's total source and circulation, Q + i Gamma_body [m^2/s].
    b_body, p_body : float, complex
        Angular impulse 1/2 sum G abs(z - a)^2 and impulse i sum G (z - a) of the body's equivalent
        vorticity, less the interior fluid's angular momentum and momentum [m^4/s, m^3/s].
    p_wake, g_wake : complex, float
        The impulse i sum G (z - a) and the circulation of the free vorticity [m^3/s, m^2/s].
    """

    a: complex
    pi: complex
    q_gamma: complex
    b_body: float
    p_body: complex
    p_wake: complex
    g_wake: float

    def body_about(self, o: complex) -> tuple[complex, float]:
        """The body's (Pi, B) about the fixed point o [m]. Its 1/2 abs(a - o)^2 Gamma_body is left
        out: that rate vanishes when a = o, and a difference formula would not see it."""
        r = self.a - o
        return self.pi + self.q_gamma * r, self.b_body + (r.conjugate() * self.p_body).imag

    def moment_correction(self, v_a: complex) -> float:
        """-Im(conj(V_a) (D_body - P_body)) [m^4/s^2]: the moment of the reference point's motion
        V_a [m/s] through the body's far-field impulse instead of its vorticity's, plus Blasius'
        Q Gamma / 2 pi (Gamma the total circulation; zero for a closed body in the limit)."""
        gamma = self.q_gamma.imag + self.g_wake
        return -(v_a.conjugate() * (self.pi - self.p_body)).imag + self.q_gamma.real * gamma / (2.0 * math.pi)

    def to_list(self) -> list[float]:
        """Plain floats (saved states)."""
        return [self.a.real, self.a.imag, self.pi.real, self.pi.imag, self.q_gamma.real, self.q_gamma.imag,
                self.b_body, self.p_body.real, self.p_body.imag, self.p_wake.real, self.p_wake.imag, self.g_wake]

    @classmethod
    def from_list(cls, v) -> Impulses:
        """The inverse of :meth:`to_list`."""
        return cls(complex(v[0], v[1]), complex(v[2], v[3]), complex(v[4], v[5]), v[6], complex(v[7], v[8]),
                   complex(v[9], v[10]), v[11])


class WakeChange(NamedTuple):
    """How one step changed the free vorticity (wake vortices and shed panel), about the reference
    point a [m]: its angular impulse 1/2 sum G abs(z - a)^2 [m^4/s], its first moment sum G (z - a)
    [m^3/s] (complex; the impulse is i times it) and its circulation [m^2/s].

    Summed from what happened to each vortex — moved by d: G (d . (z - a) + abs(d)^2 / 2); shed or
    dropped into the books — so the rates of the impulses take the wake's part from these exact
    changes rather than from differences of sums that grow as G abs(z - a)^2 with the wake's length
    (their rounding, divided by the step, reached 1e-11 in CM after 600 fine steps). A merge of
    vortices moves no air: it is not a change.
    """

    a: complex
    db: float
    ds: complex
    dg: float

    def about(self, o: complex) -> WakeChange:
        """The same change about the point o [m]."""
        r = self.a - o
        return WakeChange(o, self.db + (r.conjugate() * self.ds).real + 0.5 * (r.real * r.real + r.imag * r.imag)
                          * self.dg, self.ds + self.dg * r, self.dg)

    def with_vortex(self, g: float, z: complex) -> WakeChange:
        """This change plus a vortex of circulation g [m^2/s] appearing at z [m] (negative g with
        the vortex there: one that goes)."""
        zr = z - self.a
        return WakeChange(self.a, self.db + 0.5 * g * (zr.real * zr.real + zr.imag * zr.imag), self.ds + g * zr,
                          self.dg + g)

    def to_list(self) -> list[float]:
        """Plain floats (saved states)."""
        return [self.a.real, self.a.imag, self.db, self.ds.real, self.ds.imag, self.dg]

    @classmethod
    def from_list(cls, v) -> WakeChange:
        """The inverse of :meth:`to_list`."""
        return cls(complex(v[0], v[1]), float(v[2]), complex(v[3], v[4]), float(v[5]))


def moved(a: complex, x, y, dx, dy, g) -> WakeChange:
    """The change of vortices of circulations g [m^2/s] at (x, y) [m] that moved by (dx, dy) [m]."""
    db = float(g @ (dx * (x - a.real) + dy * (y - a.imag) + 0.5 * (dx * dx + dy * dy)))
    return WakeChange(a, db, complex(g @ dx, g @ dy), 0.0)


def at_rest(a: complex) -> Impulses:
    """The impulses of the fluid and the body at rest (before an impulsive start)."""
    return Impulses(a, 0j, 0j, 0.0, 0j, 0j, 0.0)
