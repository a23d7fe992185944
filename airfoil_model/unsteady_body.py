"""The panel body of the unsteady solver at one flap angle: geometry, factored influence
matrices, and the surface potential.

Built on the steady solver's :class:`~airfoil_model.panels.Panels` (the same panels and
influence coefficients), in metres, chord frame (x aft, y up, nodes clockwise from the
trailing edge along the lower surface).
"""
from __future__ import annotations

import numpy as np

from .errors import AirfoilError
from .geometry import Airfoil
from .influence import source_panel_velocity
from .panel_steady import MIN_EXTRAPOLATED, RICHARDSON, paired_nodes, trailing_edge_shape, vortex_velocity
from .panels import Panels

# How the body's vortex sheet is made (UnsteadyPanelSolver's ``method``): "hess-smith", the
# paper's uniform sheet on the given panels; "extrapolated", the sheet that vanishes at the
# trailing edge (panel_steady.trailing_edge_shape) on the given panels and on them merged in
# pairs and in fours, combined with the weights RICHARDSON (as the steady solver's loads).
METHODS = ("extrapolated", "hess-smith")

# Gauss-Legendre nodes on (0, 1) for the potential of the leading edge,
# integrated along the ray to upstream infinity (mapped x = LE - l (1/t - 1)).
_GL_T, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_T, _GL_W = 0.5 * (_GL_T + 1.0), 0.5 * _GL_W


def level_panels(airfoil: Airfoil, method: str) -> list[int]:
    """The panel count of each of the body's levels for the section ``airfoil`` [1]."""
    if method != "extrapolated" or airfoil.n_panels < MIN_EXTRAPOLATED:
        return [airfoil.n_panels]
    x, y, sizes = airfoil.x, airfoil.y, [airfoil.n_panels]
    for _ in RICHARDSON[1:]:
        nodes = paired_nodes(x.size - 1, int(np.argmin(np.hypot(x, y))))
        x, y = x[nodes], y[nodes]
        sizes.append(nodes.size - 1)
    return sizes


class UnsteadyBody:
    """Panel geometry and factored influence matrices of one flap angle (metres).

    Parameters
    ----------
    airfoil : Airfoil
        The (deflected) section, chord units.
    chord : float
        Chord [m].
    method : {"extrapolated", "hess-smith"}
        The vortex sheet (see ``METHODS``): the body's ``levels`` are then this body alone with a
        uniform sheet ("hess-smith", and "extrapolated" below ``MIN_EXTRAPOLATED`` panels, as the
        steady solver), or this body and its panels merged in pairs and in fours, each with the
        trailing-edge sheet, combined with the ``weights`` (sum 1).
    """

    def __init__(self, airfoil: Airfoil, chord: float, method: str = "hess-smith"):
        if method not in METHODS:
            raise AirfoilError(f"method = {method!r}: expected one of {', '.join(map(repr, METHODS))}")
        levelled = method == "extrapolated" and airfoil.n_panels >= MIN_EXTRAPOLATED
        self._build(airfoil.x, airfoil.y, airfoil.name, chord, levelled)
        self.levels, self.weights = [self], (1.0,)
        if levelled:
            x, y = airfoil.x, airfoil.y
            for _ in RICHARDSON[1:]:
                nodes = paired_nodes(x.size - 1, int(np.argmin(np.hypot(x, y))))
                x, y = x[nodes], y[nodes]
                level = object.__new__(UnsteadyBody)
                level._build(x, y, airfoil.name, chord, True)
                level.levels, level.weights = [level], (1.0,)
                self.levels.append(level)
            self.weights = RICHARDSON
        self.mid_all = np.concatenate([level.mid for level in self.levels], axis=1)

    def _build(self, xc, yc, name: str, chord: float, shaped: bool):
        """The panels of the nodes xc, yc [chord] in metres, with the trailing-edge sheet (shaped)
        or the uniform one."""
        p = Panels.of(xc * chord, yc * chord)  # the steady solver's panels, in metres
        x, y = p.x, p.y
        self.chord = chord
        self.x, self.y = x, y
        self.length, self.cos_t, self.sin_t, self.xm, self.ym = p.length, p.cos_t, p.sin_t, p.xm, p.ym
        self.nx, self.ny = -self.sin_t, self.cos_t
        self.mid = np.stack([self.xm, self.ym])
        a_n, a_t = p.a_n, p.a_t
        self.a_t = a_t
        self.a_t_ends = a_t[[0, -1]]
        # The vortex sheet's strength per panel per unit unknown gamma (None: uniform), the
        # circulation it carries per unit gamma, and its normal and tangential velocity.
        self.shape = trailing_edge_shape(self.length) if shaped else None
        self.circ = float(self.length.sum()) if self.shape is None else float(self.shape @ self.length)
        self.vn, self.vt = vortex_velocity(a_n, a_t, self.shape)
        self.vt_ends = self.vt[[0, -1]]
        self.a_n = a_n
        try:
            self.minv = np.linalg.inv(a_n)
        except np.linalg.LinAlgError:
            raise AirfoilError(f"{name}: singular source matrix (degenerate geometry)") from None
        self.minv_vn = self.minv @ self.vn
        self.perimeter = float(self.length.sum())
        # Trapezoid weights of Phi_N - Phi_1 along the surface between midpoints.
        ell = 0.5 * (self.length[:-1] + self.length[1:])
        self.ell = ell
        w = np.zeros(x.size - 1)
        w[:-1] += 0.5 * ell
        w[1:] += 0.5 * ell
        self.w_path = w
        self.w_at = w @ a_t
        self.w_vt = float(w @ self.vt)
        self.te = (0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1]))
        # Area and centroid of the contour (shoelace; the nodes run clockwise).
        cross = x[:-1] * y[1:] - x[1:] * y[:-1]
        self.area = -0.5 * float(cross.sum())
        self.xc = float(((x[:-1] + x[1:]) * cross).sum() / (-6.0 * self.area))
        self.yc = float(((y[:-1] + y[1:]) * cross).sum() / (-6.0 * self.area))
        # Polar second moment of the area about its centroid [m^4].
        j_origin = -float(((x[:-1] ** 2 + x[:-1] * x[1:] + x[1:] ** 2
                            + y[:-1] ** 2 + y[:-1] * y[1:] + y[1:] ** 2) * cross).sum()) / 12.0
        self.j_c = j_origin - self.area * (self.xc ** 2 + self.yc ** 2)
        self.le = int(np.argmin(np.hypot(xc, yc)))
        # Quadrature points on the ray upstream of the leading edge.
        self.gl_t, self.gl_w = _GL_T, _GL_W
        self.ray_x = x[self.le] - 0.5 * chord * (1.0 / _GL_T - 1.0)
        self.ray_y = np.full(self.ray_x.size, y[self.le])
        # The body's influence there is fixed in the chord frame: once per geometry.
        us, vs = source_panel_velocity(self.ray_x, self.ray_y, x, y)
        self.ray_us, self.ray_vs_sum = us, self.sheet_sum(vs)

    def split(self, values):
        """``values`` at the midpoints of every panel level (``mid_all``'s order) as one array per
        level."""
        return np.split(values, np.cumsum([lv.xm.size for lv in self.levels])[:-1])

    def sheet_sum(self, v):
        """``v`` (rows per panel, last axis) summed over the vortex sheet: times its shape."""
        return v.sum(axis=-1) if self.shape is None else v @ self.shape

    def panel_velocity(self, px, py, sigma, gamma):
        """Velocity [m/s] at chord-frame points [m] from the source strengths sigma [m/s]
        and the clockwise vortex sheet of strength gamma [m/s] (times its shape)."""
        us, vs = source_panel_velocity(px, py, self.x, self.y)
        return us @ sigma + gamma * self.sheet_sum(vs), vs @ sigma - gamma * self.sheet_sum(us)

    def ray_velocity(self, sigma, gamma):
        """x velocity [m/s] at the leading-edge ray points from the source strengths sigma [m/s]
        and the clockwise vortex sheet of strength gamma [m/s] (:meth:`panel_velocity` there)."""
        return self.ray_us @ sigma + gamma * self.ray_vs_sum

    def potential(self, g, ray_u):
        """Perturbation potential at the midpoints [m^2/s].

        Integrated along the surface from the leading-edge node with the perturbation
        tangential velocity ``g`` [m/s]; the node's own potential is the integral of the
        perturbation velocity ``ray_u`` [m/s] (x component, at ``ray_x``, ``ray_y``) along
        the ray from upstream infinity (16-point Gauss–Legendre on the mapped ray).
        """
        seg = 0.5 * (g[:-1] + g[1:]) * self.ell
        phi = np.concatenate([[0.0], np.cumsum(seg)])
        k = self.le  # node index: the panels k-1 and k meet there
        phi_le_rel = phi[k - 1] + 0.5 * g[k - 1] * self.length[k - 1]
        phi_le = 0.5 * self.chord * float(np.dot(self.gl_w, ray_u / (self.gl_t * self.gl_t)))
        return phi - phi_le_rel + phi_le

    def te_velocity(self, qt):
        """Mean relative velocity leaving the trailing edge (chord frame) [m/s], from the
        tangential velocity ``qt`` [m/s] on the two trailing-edge panels."""
        return (0.5 * (qt[0] * self.cos_t[0] + qt[-1] * self.cos_t[-1]),
                0.5 * (qt[0] * self.sin_t[0] + qt[-1] * self.sin_t[-1]))
