"""Trailing-edge flap deflection with the panel count unchanged.

Every node aft of the hinge is rotated about the hinge, a point on the mean
line, by delta (counter-clockwise positive: trailing edge up). At the hinge
the rotated flap overlaps the fixed part on one surface and leaves a gap on
the other. On each surface the new contour follows the surface as it was up to
its crossing with the same surface rotated, then the rotated surface: on
the overlap side the crossing lies just ahead of the hinge station and the
rotated surface emerging from inside the body is cut off; on the gap side it
lies just aft and the original surface seals the gap. Either way the joint
is a kink of angle delta and nothing folds.

The few nodes near the hinge (inside a window a little wider than the
joint) are placed on that composite surface at their original fractions of
arc length, so no panel folds back and every other node is exactly fixed
or exactly rotated.
"""
from __future__ import annotations

import math

import numpy as np

from . import contour
from .contour import station_index
from .errors import AirfoilError

HINGE_RANGE = (0.5, 0.95)  # supported hinge positions [chord fraction]
DELTA_MAX = float(np.radians(25.0))  # largest supported |delta| [rad]


def _rotate(x, y, cx, cy, angle):
    c, s = np.cos(angle), np.sin(angle)
    dx, dy = x - cx, y - cy
    return cx + c * dx - s * dy, cy + s * dx + c * dy


def _crossing_nearest(ax, ay, bx, by, px, py):
    """Crossing of polylines a and b nearest to point p.

    Returns (i, j, point) with i, j the crossing segments of a and b, or None.
    """
    p0 = np.stack([ax[:-1], ay[:-1]], 1)[:, None, :]
    r = np.stack([np.diff(ax), np.diff(ay)], 1)[:, None, :]
    q0 = np.stack([bx[:-1], by[:-1]], 1)[None, :, :]
    s = np.stack([np.diff(bx), np.diff(by)], 1)[None, :, :]
    den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
    qp = q0 - p0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[..., 0] * s[..., 1] - qp[..., 1] * s[..., 0]) / den
        u = (qp[..., 0] * r[..., 1] - qp[..., 1] * r[..., 0]) / den
    hit = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    if not hit.any():
        return None
    ii, jj = np.nonzero(hit)
    pts = p0[ii, 0] + t[ii, jj][:, None] * r[ii, 0]
    k = int(np.argmin(np.hypot(pts[:, 0] - px, pts[:, 1] - py)))
    return int(ii[k]), int(jj[k]), pts[k]


def _resample(px, py, fractions):
    """Points of polyline p at the given fractions of its arc length."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(px), np.diff(py)))])
    target = fractions * s[-1]
    return np.interp(target, s, px), np.interp(target, s, py)


def _deflect_surface(xs, ys, hx, hy, delta, window, name):
    """One surface, given LE -> TE, with its flap rotated and its joint mended."""
    k = station_index(xs, hx)  # xs[k-1] < hx <= xs[k]
    # At least one whole panel on each side of the hinge station is re-placed.
    a = min(station_index(xs, hx - window) - 1, k - 2)  # last node kept fixed
    b = max(station_index(xs, hx + window), k + 1)  # first node kept rotated
    if k < 2 or a < 1 or b > xs.size - 2:
        raise AirfoilError(f"{name}: too few panels around the hinge at x = {hx:g} "
                           "to deflect the flap; use more panels")
    out_x, out_y = xs.copy(), ys.copy()
    out_x[k:], out_y[k:] = _rotate(xs[k:], ys[k:], hx, hy, delta)
    # The surface near the hinge as it was (F) and rotated with the flap (R):
    # the new surface follows F up to their crossing, then R.
    fx, fy = xs[a:b + 1], ys[a:b + 1]
    rx, ry = _rotate(fx, fy, hx, hy, delta)
    qy = np.interp(hx, xs[k - 1:k + 1], ys[k - 1:k + 1])
    cut = _crossing_nearest(fx, fy, rx, ry, hx, qy)
    if cut is None:
        raise AirfoilError(f"{name}: flap deflection {np.degrees(delta):g} deg at hinge "
                           f"{hx:g}: surfaces do not meet near the hinge")
    i, j, p = cut
    path_x = np.concatenate([fx[:i + 1], [p[0]], rx[j + 1:]])
    path_y = np.concatenate([fy[:i + 1], [p[1]], ry[j + 1:]])
    # Nodes strictly inside the window keep their fractions of arc length.
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(fx), np.diff(fy)))])
    out_x[a + 1:b], out_y[a + 1:b] = _resample(path_x, path_y, s[1:-1] / s[-1])
    return out_x, out_y


def deflect(airfoil, hinge_x: float, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """Node coordinates of ``airfoil`` with its flap deflected.

    Parameters
    ----------
    airfoil : Airfoil
        The undeflected airfoil.
    hinge_x : float
        Hinge chord fraction [1], in ``HINGE_RANGE``.
    delta : float
        Deflection [rad], counter-clockwise (trailing edge up) positive,
        ``|delta| <= DELTA_MAX``.

    Returns
    -------
    x, y : ndarray
        New nodes, same count, same order.
    """
    name = airfoil.name
    if not np.isfinite(hinge_x) or not HINGE_RANGE[0] <= hinge_x <= HINGE_RANGE[1]:
        raise AirfoilError(f"flap hinge_x = {hinge_x!r} is outside the supported range "
                           f"{HINGE_RANGE[0]} to {HINGE_RANGE[1]} chord")
    if not np.isfinite(delta) or abs(delta) > DELTA_MAX + 1e-12:
        raise AirfoilError(f"flap delta = {math.degrees(delta):.6g} deg is outside the supported "
                           f"range of +/-{math.degrees(DELTA_MAX):g} deg")
    if delta == 0.0:
        return airfoil.x.copy(), airfoil.y.copy()
    (xl, yl), (xu, yu) = airfoil.surfaces()
    hy = airfoil.camber_at(hinge_x)
    half = 0.5 * airfoil.thickness_at(hinge_x)
    window = 3.0 * half * np.tan(0.5 * abs(delta)) + 0.02
    lx, ly = _deflect_surface(xl, yl, hinge_x, hy, delta, window, name)
    ux, uy = _deflect_surface(xu, yu, hinge_x, hy, delta, window, name)
    x = np.concatenate([lx[::-1], ux[1:]])
    y = np.concatenate([ly[::-1], uy[1:]])
    if contour.segments_cross(x, y) is not None:
        raise AirfoilError(f"{name}: flap deflection {np.degrees(delta):g} deg at hinge "
                           f"{hinge_x:g} folds the contour; reduce the deflection")
    return x, y


class FlapCache:
    """Objects made once per flap angle (a deflected geometry and its factored matrices).

    ``cache(delta)`` returns ``make(airfoil deflected by delta [rad])``, made at the first
    request and kept; beyond ``size`` angles the least recently used is dropped.

    Parameters
    ----------
    airfoil : Airfoil
        The undeflected airfoil.
    hinge_x : float
        Hinge chord fraction [1].
    make : callable
        ``make(shape) -> object`` for a (deflected) Airfoil.
    size : int
        Angles kept (>= 1).
    """

    def __init__(self, airfoil, hinge_x: float, make, size: int):
        if int(size) < 1:
            raise AirfoilError(f"cache_size = {size!r} must be >= 1")
        self.airfoil, self.hinge_x, self.make, self.size = airfoil, float(hinge_x), make, int(size)
        self._items: dict[float, object] = {}

    def __call__(self, delta: float):
        key = float(delta)
        item = self._items.pop(key, None)
        if item is None:
            item = self.make(self.airfoil if key == 0.0 else self.airfoil.deflected(self.hinge_x, key))
            while len(self._items) >= self.size:
                self._items.pop(next(iter(self._items)))  # least recently used
        self._items[key] = item  # (re)inserted last: most recently used
        return item

    def __contains__(self, delta: float) -> bool:
        return float(delta) in self._items

    def __len__(self) -> int:
        return len(self._items)
