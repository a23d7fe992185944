"""Velocities induced by constant-strength source and vortex panels.

Vectorised over field points and panels: no Python loop over panels. The
formulas are those of Hess & Smith (1967) as written by Moran (1984,
sec. 4.10) and Katz & Plotkin (2001, sec. 10.2.1). For a unit source panel
j seen from point i, in the panel's own axes (along, normal):

    u* = log(r_ij / r_i,j+1) / 2 pi,     v* = beta_ij / 2 pi,

with r the distances to the panel's end nodes and beta the angle the panel
subtends at the point. A unit clockwise vortex panel induces (v*, -u*).
"""
from __future__ import annotations

import math

import numpy as np

INV_2PI = 0.5 / np.pi


def panel_terms(px, py, xn, yn, on_panel: bool = False):
    """Subtended angles and log distance ratios of panels seen from points.

    Parameters
    ----------
    px, py : ndarray, shape (m,)
        Field points [chord].
    xn, yn : ndarray, shape (n + 1,)
        Panel end nodes [chord]; panel j joins node j and node j + 1.
    on_panel : bool
        True when point i is the midpoint of panel i (m == n): the point is
        then taken on the outer side of its own panel (beta_ii = pi, on the
        left of the panel direction, the exterior of a clockwise contour).

    Returns
    -------
    beta : ndarray, shape (m, n)
        Angle subtended by panel j at point i [rad], in (-pi, pi].
    log_ratio : ndarray, shape (m, n)
        log(r_ij / r_i,j+1) [1].
    """
    dx = np.subtract.outer(-px, -xn)  # xn[j] - px[i]
    dy = np.subtract.outer(-py, -yn)
    dx1, dx2, dy1, dy2 = dx[:, :-1], dx[:, 1:], dy[:, :-1], dy[:, 1:]
    # beta = angle from node j to node j + 1: arctan2(cross, dot), no wrapping.
    cross = dx1 * dy2
    cross -= dy1 * dx2
    dot = dx1 * dx2
    dot += dy1 * dy2
    beta = np.arctan2(cross, dot, out=cross)
    r2 = np.multiply(dx, dx, out=dx)
    r2 += np.multiply(dy, dy, out=dy)
    np.log(r2, out=r2)  # log r^2 to each node
    log_ratio = np.subtract(r2[:, :-1], r2[:, 1:], out=dot)
    log_ratio *= 0.5
    if on_panel:
        np.fill_diagonal(beta, np.pi)
        np.fill_diagonal(log_ratio, 0.0)
    return beta, log_ratio


def source_panel_velocity(px, py, xn, yn, on_panel: bool = False):
    """Global velocity at field points induced by unit-strength source panels.

    Parameters
    ----------
    px, py : ndarray, shape (m,)
        Field points [chord].
    xn, yn : ndarray, shape (n + 1,)
        Panel end nodes [chord].
    on_panel : bool
        See :func:`panel_terms`.

    Returns
    -------
    u, v : ndarray, shape (m, n)
        Velocity components per unit source strength [1]. A clockwise vortex
        panel of unit strength induces (v, -u).
    """
    beta, log_ratio = panel_terms(px, py, xn, yn, on_panel)
    c, s = panel_directions(xn, yn)
    u = log_ratio * c - beta * s
    v = log_ratio * s + beta * c
    return u, v


def panel_directions(xn, yn):
    """cos and sin of the panels' angles over 2 pi (as :func:`source_panel_velocity` uses them).

    Parameters
    ----------
    xn, yn : ndarray, shape (n + 1,)
        Panel end nodes [any length unit].

    Returns
    -------
    c, s : ndarray, shape (n,)
        [1].
    """
    theta = np.arctan2(np.diff(yn), np.diff(xn))
    return np.cos(theta) * INV_2PI, np.sin(theta) * INV_2PI


def normal_tangential_source(xn, yn, cos_t, sin_t):
    """Normal and tangential velocity at the panel midpoints from unit sources.

    Parameters
    ----------
    xn, yn : ndarray, shape (n + 1,)
        Contour nodes [chord].
    cos_t, sin_t : ndarray, shape (n,)
        Direction cosines of the panels.

    Returns
    -------
    a_n, a_t : ndarray, shape (n, n)
        Outward-normal and tangential (along the panel direction) velocity
        at midpoint i per unit source on panel j [1]. By the rotation rule a
        uniform unit clockwise vortex on all panels induces normal velocity
        ``-a_t.sum(1)`` and tangential velocity ``a_n.sum(1)``.
    """
    xm, ym = 0.5 * (xn[:-1] + xn[1:]), 0.5 * (yn[:-1] + yn[1:])
    beta, log_ratio = panel_terms(xm, ym, xn, yn, on_panel=True)
    # sin and cos of (theta_i - theta_j), scaled by 1 / 2 pi.
    s = np.multiply.outer(sin_t, cos_t * INV_2PI)
    s -= np.multiply.outer(cos_t, sin_t * INV_2PI)
    c = np.multiply.outer(cos_t, cos_t * INV_2PI)
    c += np.multiply.outer(sin_t, sin_t * INV_2PI)
    a_n = c * beta
    a_t = s * beta
    s *= log_ratio
    a_n -= s
    c *= log_ratio
    a_t += c
    return a_n, a_t


def vortex_panel_at_points(px, py, x0: float, y0: float, x1: float, y1: float):
    """Velocity at points (arrays) from one unit clockwise vortex panel from (x0, y0) to (x1, y1).

    The single-panel case of :func:`source_panel_velocity`, rotated by the
    vortex rule, without the (n, m) broadcasting overhead.
    """
    dx1, dy1, dx2, dy2 = x0 - px, y0 - py, x1 - px, y1 - py
    beta = np.arctan2(dx1 * dy2 - dy1 * dx2, dx1 * dx2 + dy1 * dy2)
    log_ratio = 0.5 * np.log((dx1 * dx1 + dy1 * dy1) / (dx2 * dx2 + dy2 * dy2))
    length = math.hypot(x1 - x0, y1 - y0)
    c, s = (x1 - x0) / length * INV_2PI, (y1 - y0) / length * INV_2PI
    return log_ratio * s + beta * c, beta * s - log_ratio * c


def panels_at_point(px: float, py: float, xn, yn, cos_t, sin_t):
    """Velocity at one point from each unit source panel of a contour: (u, v) arrays of length n."""
    dx, dy = xn - px, yn - py
    beta = np.arctan2(dx[:-1] * dy[1:] - dy[:-1] * dx[1:], dx[:-1] * dx[1:] + dy[:-1] * dy[1:])
    r2 = dx * dx + dy * dy
    log_ratio = 0.5 * np.log(r2[:-1] / r2[1:])
    return (INV_2PI * (log_ratio * cos_t - beta * sin_t),
            INV_2PI * (log_ratio * sin_t + beta * cos_t))
