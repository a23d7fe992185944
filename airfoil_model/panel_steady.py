"""Steady Hess–Smith panel method.

Constant-strength sources q_j on each of the N panels plus one vortex
strength gamma, uniform over all panels (Hess & Smith 1967; Moran 1984,
sec. 4.10; Katz & Plotkin 2001, sec. 11.2). N flow-tangency conditions at the
panel midpoints and the Kutta condition (equal tangential speeds on the first
and last panels, which leave the trailing edge in opposite directions) make
N + 1 linear equations.

The system depends on the geometry only: it is LU-factored once per airfoil
and solved for the two unit free streams (along x and along y) in the same
LAPACK call. By
linearity the solution at any angle of attack is their combination
cos(alpha) X + sin(alpha) Y, so a whole polar costs one factorisation and two
back-substitutions.

How the loads are obtained
--------------------------
Integrating the mid-panel pressure over the polygon converges slowly
(about 1.2 % error in CL and 0.006 in CM at 200 panels on a 15 % thick
Kármán–Trefftz section): the polygon's kinks and the one-point pressure per
panel make an O(1/N) error. The loads of potential flow are also fixed by
the far field of the singularity distribution alone (Blasius' theorem):
with the complex velocity w(z) = U + a1/z + a2/z^2 + ...,

- lift  L = rho V Gamma (Kutta–Joukowski), Gamma = gamma * perimeter,
- moment about the origin  M = 2 pi rho Im(U a2) + rho Q Gamma / (2 pi),

where a1 = (Q + i Gamma) / 2 pi, Q = sum q_j l_j (zero for a closed body, kept
for consistency) and a2 = sum (q_j + i gamma) l_j z_j / 2 pi exactly for straight
constant-strength panels with midpoints z_j. These integrals of the
singularity strengths are smooth and converge at O(1/N^2): 0.02 % in CL and
2e-4 in CM at 200 panels on the same section. ``cl`` and ``cm`` are those
far-field values; the pressure integrals are reported as ``cl_pressure``,
``cm_pressure`` and ``cd`` (the pressure drag, zero in exact potential flow,
is the discretisation check).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import AirfoilError
from .geometry import Airfoil
from .panels import Panels


@dataclass(eq=False, slots=True)
class SteadySolution:
    """Result of a steady solve at one angle of attack.

    Attributes
    ----------
    alpha : float
        Angle of attack [rad].
    cl, cm, cd : float
        Lift (Kutta–Joukowski), moment about (x_ref, 0) (far field,
        positive nose up) and pressure drag (a check, ideally 0) [1].
    cl_pressure, cm_pressure : float
        Lift and moment from mid-panel pressure integration [1].
    x_ref : float
        Moment reference point on the chord line [chord].
    cp, vt : ndarray, shape (N,)
        Pressure coefficient [1] and tangential velocity / V (positive along
        the panel direction, clockwise) [1] at the panel midpoints.
    sigma : ndarray, shape (N,)
        Source strengths / V [1].
    gamma : float
        Vortex strength / V [1]; circulation Gamma / (V c) = gamma * perimeter.
    x_mid, y_mid : ndarray, shape (N,)
        Panel midpoints [chord].
    """

    alpha: float
    cl: float
    cm: float
    cd: float
    cl_pressure: float
    cm_pressure: float
    x_ref: float
    cp: np.ndarray
    vt: np.ndarray
    sigma: np.ndarray
    gamma: float
    x_mid: np.ndarray
    y_mid: np.ndarray

    @property
    def alpha_deg(self) -> float:
        """Angle of attack [deg]."""
        return float(np.degrees(self.alpha))

    @property
    def circulation(self) -> float:
        """Circulation Gamma / (V c), clockwise positive [1]."""
        return 0.5 * self.cl


def kutta_system(a_n: np.ndarray, a_t: np.ndarray) -> np.ndarray:
    """The (N + 1)-square Hess–Smith system: flow tangency at the N midpoints from the panel
    sources and one uniform vortex strength, and the Kutta condition (equal tangential speed
    on the two trailing-edge panels, vt_1 + vt_N = 0).

    Parameters
    ----------
    a_n, a_t : ndarray, shape (N, N)
        Normal and tangential velocity at the midpoints per unit source strength of each panel
        (``influence.normal_tangential_source``); a uniform unit clockwise vortex induces
        ``-a_t.sum(1)`` normal and ``a_n.sum(1)`` tangential velocity.
    """
    n = a_n.shape[0]
    vortex_t = a_n.sum(axis=1)
    a = np.empty((n + 1, n + 1))
    a[:n, :n] = a_n
    a[:n, n] = -a_t.sum(axis=1)
    a[n, :n] = a_t[0] + a_t[-1]
    a[n, n] = vortex_t[0] + vortex_t[-1]
    return a


class SteadyPanelSolver:
    """Steady Hess–Smith solver for one airfoil geometry.

    Parameters
    ----------
    airfoil : Airfoil
        The contour (chord units). Assembly and LU factorisation happen here,
        once; every :meth:`solve` is then a cheap linear combination.

    Examples
    --------
    >>> from airfoil_model import Airfoil, SteadyPanelSolver
    >>> sol = SteadyPanelSolver(Airfoil.naca("4415", n_panels=200)).solve(4.0)
    >>> round(sol.cl, 2)
    1.03
    """

    def __init__(self, airfoil: Airfoil):
        if not isinstance(airfoil, Airfoil):
            raise AirfoilError(f"SteadyPanelSolver needs an Airfoil, got {type(airfoil).__name__}")
        self.airfoil = airfoil
        p = Panels.of(airfoil.x, airfoil.y)
        n = p.length.size
        length, cos_t, sin_t, xm, ym, a_n, a_t = p.length, p.cos_t, p.sin_t, p.xm, p.ym, p.a_n, p.a_t
        a = kutta_system(a_n, a_t)
        vortex_t = a_n.sum(axis=1)  # uniform unit clockwise vortex: tangential velocity
        # Right-hand sides for the unit free streams (1, 0) and (0, 1).
        rhs = np.empty((n + 1, 2))
        rhs[:n, 0], rhs[:n, 1] = sin_t, -cos_t
        rhs[n, 0] = -(cos_t[0] + cos_t[-1])
        rhs[n, 1] = -(sin_t[0] + sin_t[-1])
        try:  # LAPACK gesv: one LU factorisation, two back-substitutions
            sol = np.linalg.solve(a, rhs)
        except np.linalg.LinAlgError:
            raise AirfoilError(f"{airfoil.name}: singular panel system (degenerate geometry)") from None
        self._sigma_x, self._sigma_y = sol[:n, 0].copy(), sol[:n, 1].copy()
        self._gamma = sol[n].copy()
        # Tangential velocity at the midpoints for each unit free stream.
        vt = a_t @ sol[:n] + np.outer(vortex_t, sol[n]) + np.stack([cos_t, sin_t], 1)
        self._vt_x, self._vt_y = vt[:, 0].copy(), vt[:, 1].copy()
        self.x_mid, self.y_mid = xm, ym
        self.length = length
        self.cos_t, self.sin_t = cos_t, sin_t
        self.perimeter = float(length.sum())
        # Far-field moments of the singularity distribution (see module doc).
        zl = length * (xm + 1j * ym)
        self._q_sum = length @ sol[:n]  # Q for each basis stream
        self._a2 = (zl @ sol[:n] + 1j * sol[n] * zl.sum()) / (2 * np.pi)
        # Pressure integrals are quadratic in (cos a, sin a) since cp = 1 - vt^2:
        # rows: force x, force y, moment about the LE (counter-clockwise).
        w = np.stack([sin_t * length, -cos_t * length,
                      length * (-xm * cos_t - ym * sin_t)])
        self._pressure = w @ np.stack([np.ones(n), vt[:, 0] ** 2, 2 * vt[:, 0] * vt[:, 1],
                                       vt[:, 1] ** 2], 1)
        self._scalars = (tuple(self._gamma.tolist()), tuple(self._q_sum.tolist()),
                         tuple(complex(v) for v in self._a2), self._pressure.tolist())

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return self.length.size

    def _coefficients(self, alpha, x_ref: float):
        """Loads at angles alpha [rad] (scalar or array): cl, cm, cd, cl_p, cm_p, gamma."""
        ca, sa = np.cos(alpha), np.sin(alpha)
        g = ca * self._gamma[0] + sa * self._gamma[1]
        q_sum = ca * self._q_sum[0] + sa * self._q_sum[1]
        a2 = ca * self._a2[0] + sa * self._a2[1]
        circ = g * self.perimeter
        cl = 2.0 * circ
        m_ccw = 2 * np.pi * np.imag((ca - 1j * sa) * a2) + q_sum * circ / (2 * np.pi)
        cm = -2.0 * m_ccw + x_ref * cl * ca  # nose up is clockwise with x aft
        k = self._pressure
        fx, fy, m_p = (k[:, :1] - k[:, 1:2] * ca * ca - k[:, 2:3] * ca * sa - k[:, 3:4] * sa * sa)
        cl_p = fy * ca - fx * sa
        cd = fx * ca + fy * sa
        cm_p = -m_p + x_ref * (cl_p * ca + cd * sa)
        return cl, cm, cd, cl_p, cm_p, g

    def solve(self, alpha_deg: float | None = None, x_ref: float = 0.25, *,
              alpha_rad: float | None = None) -> SteadySolution:
        """Solve at one angle of attack.

        Parameters
        ----------
        alpha_deg : float
            Angle of attack [deg] (or give ``alpha_rad`` [rad] instead).
        x_ref : float
            Chord fraction [1] of the moment reference point on the chord line.

        Returns
        -------
        SteadySolution
        """
        alpha = _angle(alpha_deg, alpha_rad)
        x_ref = float(x_ref)
        # Scalar path in plain floats: the same formulas as _coefficients.
        ca, sa = math.cos(alpha), math.sin(alpha)
        (g0, g1), (q0, q1), (a20, a21), k = self._scalars
        g = ca * g0 + sa * g1
        circ = g * self.perimeter
        cl = 2.0 * circ
        a2 = ca * a20 + sa * a21
        m_ccw = 2 * math.pi * ((ca - 1j * sa) * a2).imag + (ca * q0 + sa * q1) * circ / (2 * math.pi)
        cc, cs, ss = ca * ca, ca * sa, sa * sa
        fx, fy, m_p = (r[0] - r[1] * cc - r[2] * cs - r[3] * ss for r in k)
        cl_p = fy * ca - fx * sa
        cd = fx * ca + fy * sa
        vt = ca * self._vt_x + sa * self._vt_y
        cp = 1.0 - vt * vt
        return SteadySolution(alpha, cl, -2.0 * m_ccw + x_ref * cl * ca, cd, cl_p,
                              -m_p + x_ref * (cl_p * ca + cd * sa), x_ref, cp, vt,
                              ca * self._sigma_x + sa * self._sigma_y, g, self.x_mid, self.y_mid)

    def polar(self, alphas_deg, x_ref: float = 0.25) -> dict[str, np.ndarray]:
        """Loads over many angles at once.

        Parameters
        ----------
        alphas_deg : array_like
            Angles of attack [deg].
        x_ref : float
            Chord fraction [1] of the moment reference point.

        Returns
        -------
        dict
            Arrays ``alpha_deg``, ``cl``, ``cm``, ``cd``, ``cl_pressure``,
            ``cm_pressure``, one entry per angle.
        """
        alphas = np.radians(np.atleast_1d(np.asarray(alphas_deg, dtype=float)))
        if not np.all(np.isfinite(alphas)):
            raise AirfoilError("angle of attack must be finite")
        cl, cm, cd, cl_p, cm_p, _ = self._coefficients(alphas, float(x_ref))
        return {"alpha_deg": np.degrees(alphas), "cl": cl, "cm": cm, "cd": cd,
                "cl_pressure": cl_p, "cm_pressure": cm_p}


def _angle(alpha_deg, alpha_rad) -> float:
    if (alpha_deg is None) == (alpha_rad is None):
        raise AirfoilError("give exactly one of alpha_deg [deg] and alpha_rad [rad]")
    value = np.radians(float(alpha_deg)) if alpha_rad is None else float(alpha_rad)
    if not np.isfinite(value):
        raise AirfoilError(f"angle of attack must be finite, got {alpha_deg if alpha_rad is None else alpha_rad!r}")
    return value
