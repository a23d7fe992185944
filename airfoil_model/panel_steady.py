"""Steady Hess–Smith panel method, with loads extrapolated in the panel count.

Constant-strength sources q_j on each of the N panels plus one vortex
strength gamma, uniform over all panels (Hess & Smith 1967; Moran 1984,
sec. 4.10; Katz & Plotkin 2001, sec. 11.2). N flow-tangency conditions at the
panel midpoints and the Kutta condition (equal tangential speeds on the first
and last panels, which leave the trailing edge in opposite directions) make
N + 1 linear equations.

The system depends on the geometry only: it is LU-factored once per airfoil
and solved for the two unit free streams (along x and along y) in the same
LAPACK call. By linearity the solution at any angle of attack is their
combination cos(alpha) X + sin(alpha) Y, so a whole polar costs one
factorisation and two back-substitutions per system.

How the loads are obtained
--------------------------
Integrating the mid-panel pressure over the polygon converges slowly
(about 1.2 % error in CL and 0.006 in CM at 200 panels on a 15 % thick
Kármán–Trefftz section): the polygon's kinks and the one-point pressure per
panel make an O(1/N) error. The loads of potential flow are also fixed by
the far field of the singularity distribution alone (Blasius' theorem):
with the complex velocity w(z) = U + a1/z + a2/z^2 + ...,

- lift  L = rho V Gamma (Kutta–Joukowski), Gamma = sum gamma_j l_j,
- moment about the origin  M = 2 pi rho Im(U a2) + rho Q Gamma / (2 pi),

where a1 = (Q + i Gamma) / 2 pi, Q = sum q_j l_j (zero for a closed body, kept
for consistency) and a2 = sum (q_j + i gamma_j) l_j z_j / 2 pi exactly for
straight constant-strength panels with midpoints z_j. These are
``cl_panels`` and ``cm_panels``: the Hess–Smith far-field loads at this panel
count, which the unsteady solver reproduces in steady flow.

Their error is still O(1/N) on most sections, and worse on thin and cusped
trailing edges (2.4 % in CL at 200 panels on a cusped Kármán–Trefftz section,
converging as N^-0.7): a uniform vortex sheet carries a finite loading to the
trailing edge, which the sources must cancel there with a strength that grows
without bound as the edge thins. ``cl`` and ``cm`` are therefore computed
with a vortex sheet whose strength vanishes at the trailing edge as the square
root of the arc length to it (the flat plate's loading near its edge), on
these panels, on them merged in pairs and merged again (the same nodes): the
error of that sheet is first order on every section, and Richardson
extrapolation with the weights ``RICHARDSON`` removes the first- and
second-order terms. Measured on a grid of exact sections (6-21 % thick, camber
0-7 %, trailing-edge angles 0-15 deg, alpha -5 to 12 deg, 200 panels): CL
within 0.1 % and CM within 2e-4, against 2.5 % and 0.016 for the uniform sheet
(``benchmarks/accuracy_steady.py``). The unsteady solver's default method
solves the same three levels at every step, so that its steady loads are these.

The surface solution — ``sigma``, ``gamma``, ``vt``, ``cp`` — is that of the
trailing-edge sheet on these panels where the loads are extrapolated (the flow
the unsteady solver's default method reports on these panels), and the
Hess–Smith one below ``MIN_EXTRAPOLATED`` panels. Its pressure integrals
``cl_pressure``, ``cm_pressure`` and ``cd`` (the pressure drag, zero in exact
potential flow, is the discretisation check) are extrapolated over the same
three levels: on one level the trailing-edge sheet's pressure lift converges at
first order (2.4 % at 200 panels on the grid), the uniform sheet's from N^-0.7
on cusped edges to about N^-1.4 on thick ones (8.4 %); extrapolated, 0.2 %.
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
    cl, cm : float
        Lift and moment about (x_ref, 0) (positive nose up), far field,
        extrapolated in the panel count: the most accurate loads [1].
    cd : float
        Pressure drag, a discretisation check (ideally 0), extrapolated alike [1].
    cl_panels, cm_panels : float
        The Hess–Smith far-field loads on these panels (Kutta–Joukowski,
        Blasius), what the unsteady solver gives in steady flow with
        ``method="hess-smith"`` [1].
    cl_pressure, cm_pressure : float
        Lift and moment from mid-panel pressure integration, extrapolated in
        the panel count as ``cl``, ``cm`` from ``MIN_EXTRAPOLATED`` panels [1].
    x_ref : float
        Moment reference point on the chord line [chord].
    cp, vt : ndarray, shape (N,)
        Pressure coefficient [1] and tangential velocity / V (positive along
        the panel direction, clockwise) [1] at the panel midpoints, of the
        surface solution (module docstring).
    sigma : ndarray, shape (N,)
        Source strengths / V [1] of the surface solution.
    gamma : float
        Vortex strength / V [1] of its sheet; its circulation Gamma / (V c) is
        gamma * ``SteadyPanelSolver.sheet_circulation``.
    x_mid, y_mid : ndarray, shape (N,)
        Panel midpoints [chord].
    """

    alpha: float
    cl: float
    cm: float
    cd: float
    cl_panels: float
    cm_panels: float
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
        """Circulation Gamma / (V c) of the Hess–Smith solution, clockwise positive [1]
        (Kutta–Joukowski: half of ``cl_panels``)."""
        return 0.5 * self.cl_panels


# Richardson weights of the loads on panels of spacing h, 2h and 4h (merged in pairs, twice):
# they cancel the O(h) and O(h^2) error terms of the trailing-edge vortex sheet.
RICHARDSON = (8.0 / 3.0, -2.0, 1.0 / 3.0)
# Below this count the coarsest level has under 16 panels, outside the asymptotic range
# (measured: extrapolation from 8-12 panels is worse than the plain Hess-Smith loads);
# cl and cm are then cl_panels and cm_panels.
MIN_EXTRAPOLATED = 64


def vortex_velocity(a_n: np.ndarray, a_t: np.ndarray, shape: np.ndarray | None = None):
    """Normal and tangential velocity at the midpoints from a unit clockwise vortex sheet.

    Parameters
    ----------
    a_n, a_t : ndarray, shape (N, N)
        Normal and tangential velocity at the midpoints per unit source strength of each panel
        (``influence.normal_tangential_source``); by the rotation rule a vortex sheet of strength
        ``shape`` induces ``-a_t @ shape`` normal and ``a_n @ shape`` tangential velocity.
    shape : ndarray, shape (N,), optional
        Vortex strength on each panel per unit unknown [1]; uniform (Hess–Smith) by default.

    Returns
    -------
    vortex_n, vortex_t : ndarray, shape (N,)
        [1] per unit vortex unknown.
    """
    if shape is None:
        return -a_t.sum(axis=1), a_n.sum(axis=1)
    return -(a_t @ shape), a_n @ shape


def kutta_system(a_n: np.ndarray, a_t: np.ndarray, shape: np.ndarray | None = None) -> np.ndarray:
    """The (N + 1)-square Hess–Smith system: flow tangency at the N midpoints from the panel
    sources and one vortex strength, and the Kutta condition (equal tangential speed on the two
    trailing-edge panels, vt_1 + vt_N = 0).

    Parameters
    ----------
    a_n, a_t : ndarray, shape (N, N)
        Normal and tangential velocity at the midpoints per unit source strength of each panel
        (``influence.normal_tangential_source``; the vortex's from :func:`vortex_velocity`).
    shape : ndarray, shape (N,), optional
        The vortex sheet's strength on each panel per unit unknown [1]; uniform by default.
    """
    n = a_n.shape[0]
    vortex_n, vortex_t = vortex_velocity(a_n, a_t, shape)
    a = np.empty((n + 1, n + 1))
    a[:n, :n] = a_n
    a[:n, n] = vortex_n
    a[n, :n] = a_t[0] + a_t[-1]
    a[n, n] = vortex_t[0] + vortex_t[-1]
    return a


def trailing_edge_shape(length: np.ndarray) -> np.ndarray:
    """Vortex strength per panel that vanishes at the trailing edge like a flat plate's loading.

    Parameters
    ----------
    length : ndarray, shape (N,)
        Panel lengths, in contour order from the trailing edge [any length unit].

    Returns
    -------
    ndarray, shape (N,)
        sqrt(s / (P / 2)) at the midpoints [1], with s the arc length to the nearer end of the
        contour and P the perimeter: 1 at mid-contour, -> 0 at the trailing edge.
    """
    s = np.cumsum(length) - 0.5 * length
    half = 0.5 * float(length.sum())
    return np.sqrt(np.minimum(s, 2.0 * half - s) / half)


def paired_nodes(n_panels: int, le: int) -> np.ndarray:
    """Nodes of the contour with its panels merged in pairs, from each trailing edge forward.

    Parameters
    ----------
    n_panels : int
        Number of panels N (nodes 0..N, trailing edge at both ends).
    le : int
        Index of the leading-edge node.

    Returns
    -------
    ndarray of int
        Every other node from node 0 to the leading edge and from node N back to it; both
        trailing-edge nodes are kept, and an odd count leaves one unmerged panel at the
        leading edge, where the spacing is finest.
    """
    return np.union1d(np.arange(0, le + 1, 2), np.arange(n_panels, le - 1, -2))


def _free_stream_rhs(p: Panels) -> np.ndarray:
    """Right-hand sides of :func:`kutta_system` for the unit free streams (1, 0) and (0, 1)."""
    n = p.length.size
    rhs = np.empty((n + 1, 2))
    rhs[:n, 0], rhs[:n, 1] = p.sin_t, -p.cos_t
    rhs[n, 0] = -(p.cos_t[0] + p.cos_t[-1])
    rhs[n, 1] = -(p.sin_t[0] + p.sin_t[-1])
    return rhs


@dataclass(frozen=True)
class _FarField:
    """Far-field moments of a singularity solution, linear in its coefficients, which hold one
    entry per unit free stream (x, y): circ, circulation / V [chord]; q_sum, total source / V
    [chord]; a2, second Laurent coefficient of the complex velocity / V [chord^2] (module doc);
    qg, Q Gamma / V^2 [chord^2] as a quadratic form, the coefficients of cos^2, cos sin, sin^2."""

    circ: tuple[float, float]  # plain floats: the scalar path of solve() is cheap
    q_sum: tuple[float, float]
    a2: tuple[complex, complex]
    qg: tuple[float, float, float]

    @classmethod
    def of(cls, p: Panels, sol: np.ndarray, shape: np.ndarray | None = None) -> _FarField:
        """Moments of the solution ``sol`` ((N + 1, 2): sources, vortex unknown) on panels p."""
        n = p.length.size
        vortex = p.length if shape is None else shape * p.length
        zl = p.length * (p.xm + 1j * p.ym)
        zv = vortex * (p.xm + 1j * p.ym)
        circ = vortex.sum() * sol[n]
        q_sum = p.length @ sol[:n]
        a2 = (zl @ sol[:n] + 1j * sol[n] * zv.sum()) / (2 * np.pi)
        qg = (q_sum[0] * circ[0], q_sum[0] * circ[1] + q_sum[1] * circ[0], q_sum[1] * circ[1])
        return cls(tuple(circ.tolist()), tuple(q_sum.tolist()), tuple(complex(v) for v in a2),
                   tuple(float(v) for v in qg))

    @classmethod
    def combination(cls, terms) -> _FarField:
        """The far field of the singularities sum(weight * solution) of (field, weight) pairs
        (Richardson): its moments are the weighted sums, and its Q Gamma the product of the
        combined Q and Gamma (as the unsteady solver's far field of its combined panel levels)."""
        def combined(name):
            return tuple(sum(w * getattr(f, name)[k] for f, w in terms) for k in range(len(getattr(terms[0][0], name))))
        (c0, c1), (q0, q1) = combined("circ"), combined("q_sum")
        return cls((c0, c1), (q0, q1), combined("a2"), (q0 * c0, q0 * c1 + q1 * c0, q1 * c1))

    def loads(self, ca, sa, x_ref: float):
        """(cl, cm about (x_ref, 0)) at cos/sin of the angle of attack (floats or arrays)."""
        (c0, c1), (q0, q1), (a0, a1), (g0, g1, g2) = self.circ, self.q_sum, self.a2, self.qg
        cl = 2.0 * (ca * c0 + sa * c1)
        a2 = ca * a0 + sa * a1
        m_ccw = 2 * math.pi * ((ca - 1j * sa) * a2).imag + (g0 * ca * ca + g1 * ca * sa + g2 * sa * sa) / (2 * math.pi)
        # About (x_ref, 0): a2 - x_ref (Q + i Gamma) / 2 pi. Nose up is clockwise with x aft.
        return cl, -2.0 * m_ccw + x_ref * (cl * ca - 2.0 * (ca * q0 + sa * q1) * sa)


def _tangential_velocity(p: Panels, sol: np.ndarray, shape: np.ndarray | None) -> np.ndarray:
    """Tangential velocity / V at the midpoints ((N, 2)) for each unit free stream, of the solution
    ``sol`` of :func:`_solve_streams` with the vortex sheet ``shape``."""
    n = p.length.size
    return p.a_t @ sol[:n] + np.outer(vortex_velocity(p.a_n, p.a_t, shape)[1], sol[n]) + np.stack([p.cos_t, p.sin_t], 1)


def _pressure_integrals(p: Panels, vt: np.ndarray) -> np.ndarray:
    """The pressure integrals' coefficients ((3, 4)), quadratic in (cos a, sin a) since cp = 1 - vt^2:
    rows force x, force y, moment about the leading edge (counter-clockwise), columns the terms 1,
    cos^2, cos sin, sin^2 of :meth:`SteadyPanelSolver._loads`."""
    w = np.stack([p.sin_t * p.length, -p.cos_t * p.length, p.length * (-p.xm * p.cos_t - p.ym * p.sin_t)])
    return w @ np.stack([np.ones(p.length.size), vt[:, 0] ** 2, 2 * vt[:, 0] * vt[:, 1], vt[:, 1] ** 2], 1)


def _solve_streams(p: Panels, name: str, shapes) -> list[np.ndarray]:
    """Sources and vortex unknown ((N + 1, 2)) for the two unit free streams, for each vortex
    shape (None: uniform) of :func:`kutta_system`, from one LU factorisation of the source matrix:
    the vortex unknown by the Schur complement of the bordered system."""
    n = p.length.size
    rhs = _free_stream_rhs(p)
    normal, tangential = zip(*(vortex_velocity(p.a_n, p.a_t, shape) for shape in shapes))
    try:  # LAPACK gesv: one LU factorisation, 2 + len(shapes) back-substitutions
        x = np.linalg.solve(p.a_n, np.column_stack([rhs[:n], *normal]))
    except np.linalg.LinAlgError:
        raise AirfoilError(f"{name}: singular panel system (degenerate geometry)") from None
    kutta = p.a_t[0] + p.a_t[-1]
    out = []
    for k, v in enumerate(tangential):
        x_b = x[:, 2 + k]
        schur = v[0] + v[-1] - kutta @ x_b
        if not abs(schur) > 1e-14 * (abs(v[0]) + abs(v[-1]) + 1.0):
            raise AirfoilError(f"{name}: singular panel system (degenerate geometry)")
        gamma = (rhs[n] - kutta @ x[:, :2]) / schur
        out.append(np.vstack([x[:, :2] - np.outer(x_b, gamma), gamma]))
    return out


class SteadyPanelSolver:
    """Steady Hess–Smith solver for one airfoil geometry.

    Parameters
    ----------
    airfoil : Airfoil
        The contour (chord units). Assembly and LU factorisation happen here,
        once (the source matrix of these panels, for the Hess–Smith and the
        trailing-edge vortex sheets, and those of the panels merged in pairs
        and in fours for the extrapolated loads); every :meth:`solve` is then
        a cheap linear combination.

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
        shape = trailing_edge_shape(p.length)
        extrapolated = n >= MIN_EXTRAPOLATED
        sol, *sol_shaped = _solve_streams(p, airfoil.name, (None, shape) if extrapolated else (None,))
        # The surface solution (module docstring): the trailing-edge sheet's where extrapolated.
        surface, self.sheet = (sol_shaped[0], shape) if extrapolated else (sol, None)
        self._sigma_x, self._sigma_y = surface[:n, 0].copy(), surface[:n, 1].copy()
        self._gamma = surface[n].copy()
        vt = _tangential_velocity(p, surface, self.sheet)
        self._vt_x, self._vt_y = vt[:, 0].copy(), vt[:, 1].copy()
        self.x_mid, self.y_mid = p.xm, p.ym
        self.length = p.length
        self.cos_t, self.sin_t = p.cos_t, p.sin_t
        self.perimeter = float(p.length.sum())
        # The circulation of the surface solution's sheet per unit gamma [chord].
        self.sheet_circulation = self.perimeter if self.sheet is None else float(self.sheet @ p.length)
        self._panels = _FarField.of(p, sol)
        # The pressure integrals, extrapolated as the far-field loads where those are.
        if extrapolated:
            self._extrapolated, pressure = self._extrapolate(p, sol_shaped[0], shape)
        else:
            self._extrapolated, pressure = self._panels, _pressure_integrals(p, vt)
        self._pressure = pressure.tolist()  # plain floats: the scalar path is cheap

    def _extrapolate(self, p: Panels, sol: np.ndarray, shape: np.ndarray) -> tuple[_FarField, np.ndarray]:
        """The Richardson combinations of the trailing-edge vortex sheet's far fields and of its
        pressure integrals on these panels (solution ``sol``), on them merged in pairs and in fours."""
        x, y = self.airfoil.x, self.airfoil.y
        terms = [(_FarField.of(p, sol, shape), RICHARDSON[0])]
        pressure = RICHARDSON[0] * _pressure_integrals(p, _tangential_velocity(p, sol, shape))
        for weight in RICHARDSON[1:]:
            nodes = paired_nodes(x.size - 1, int(np.argmin(np.hypot(x, y))))
            x, y = x[nodes], y[nodes]
            p = Panels.of(x, y)
            shape = trailing_edge_shape(p.length)
            (sol,) = _solve_streams(p, self.airfoil.name, (shape,))
            terms.append((_FarField.of(p, sol, shape), weight))
            pressure = pressure + weight * _pressure_integrals(p, _tangential_velocity(p, sol, shape))
        return _FarField.combination(terms), pressure

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return self.length.size

    def _loads(self, ca, sa, x_ref: float):
        """cl, cm, cd, cl_panels, cm_panels, cl_p, cm_p at cos/sin alpha (floats or arrays)."""
        cl_n, cm_n = self._panels.loads(ca, sa, x_ref)
        cl, cm = self._extrapolated.loads(ca, sa, x_ref)
        cc, cs, ss = ca * ca, ca * sa, sa * sa
        fx, fy, m_p = (r[0] - r[1] * cc - r[2] * cs - r[3] * ss for r in self._pressure)
        cl_p = fy * ca - fx * sa
        cd = fx * ca + fy * sa
        cm_p = -m_p + x_ref * (cl_p * ca + cd * sa)
        return cl, cm, cd, cl_n, cm_n, cl_p, cm_p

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
        ca, sa = math.cos(alpha), math.sin(alpha)  # plain floats: the scalar path is cheap
        g = ca * self._gamma[0] + sa * self._gamma[1]
        vt = ca * self._vt_x + sa * self._vt_y
        return SteadySolution(alpha, *self._loads(ca, sa, float(x_ref)), float(x_ref),
                              1.0 - vt * vt, vt, ca * self._sigma_x + sa * self._sigma_y,
                              float(g), self.x_mid, self.y_mid)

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
            Arrays ``alpha_deg``, ``cl``, ``cm``, ``cd``, ``cl_panels``, ``cm_panels``,
            ``cl_pressure``, ``cm_pressure``, one entry per angle.
        """
        alphas = np.radians(np.atleast_1d(np.asarray(alphas_deg, dtype=float)))
        if not np.all(np.isfinite(alphas)):
            raise AirfoilError("angle of attack must be finite")
        values = self._loads(np.cos(alphas), np.sin(alphas), float(x_ref))
        names = ("cl", "cm", "cd", "cl_panels", "cm_panels", "cl_pressure", "cm_pressure")
        return {"alpha_deg": np.degrees(alphas), **dict(zip(names, values))}


def _angle(alpha_deg, alpha_rad) -> float:
    if (alpha_deg is None) == (alpha_rad is None):
        raise AirfoilError("give exactly one of alpha_deg [deg] and alpha_rad [rad]")
    value = np.radians(float(alpha_deg)) if alpha_rad is None else float(alpha_rad)
    if not np.isfinite(value):
        raise AirfoilError(f"angle of attack must be finite, got {alpha_deg if alpha_rad is None else alpha_rad!r}")
    return value
