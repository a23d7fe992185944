"""Checks and helpers on closed airfoil contours (arrays of node coordinates).

A contour is the clockwise sequence of panel end points from the trailing
edge along the lower surface to the leading edge and back along the upper
surface, in chord units.
"""
from __future__ import annotations

import numpy as np

from .errors import AirfoilError

MIN_POINTS = 5
DUPLICATE_TOL = 1e-10  # chord units


def signed_area(x: np.ndarray, y: np.ndarray) -> float:
    """Shoelace area of the closed polygon; negative for a clockwise contour."""
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def segments_cross(x: np.ndarray, y: np.ndarray) -> tuple[int, int] | None:
    """First pair (i, j) of non-adjacent panels of an open polyline that cross.

    Panel ``i`` joins nodes ``i`` and ``i + 1``. The first and last panels of a
    closed contour (its ends within DUPLICATE_TOL of its size) share the trailing-edge node
    and are treated as adjacent.
    Vectorised: bounding boxes first, then exact orientation tests on the
    few overlapping pairs.
    """
    x0, y0, x1, y1 = x[:-1], y[:-1], x[1:], y[1:]
    n = x0.size
    xmin, xmax = np.minimum(x0, x1), np.maximum(x0, x1)
    ymin, ymax = np.minimum(y0, y1), np.maximum(y0, y1)
    # Sort by xmin so that only a band of candidates is tested for each panel.
    order = np.argsort(xmin, kind="stable")
    last = np.searchsorted(xmin[order], xmax[order], side="right")
    counts = last - np.arange(n) - 1
    if counts.sum() == 0:
        return None
    a = np.repeat(np.arange(n), counts)
    b = a + 1 + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
    i, j = order[a], order[b]
    keep = (ymin[i] <= ymax[j]) & (ymin[j] <= ymax[i]) & (np.abs(i - j) > 1)
    # Closed within rounding: the two trailing-edge panels share their end node.
    scale = max(float(np.ptp(x)), float(np.ptp(y)), 1e-300)
    closed = float(np.hypot(x[-1] - x[0], y[-1] - y[0])) <= DUPLICATE_TOL * scale
    if closed:
        keep &= ~(((i == 0) & (j == n - 1)) | ((j == 0) & (i == n - 1)))
    i, j = i[keep], j[keep]
    if i.size == 0:
        return None

    def orient(ax, ay, bx, by, cx, cy):
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)

    d1 = orient(x0[i], y0[i], x1[i], y1[i], x0[j], y0[j])
    d2 = orient(x0[i], y0[i], x1[i], y1[i], x1[j], y1[j])
    d3 = orient(x0[j], y0[j], x1[j], y1[j], x0[i], y0[i])
    d4 = orient(x0[j], y0[j], x1[j], y1[j], x1[i], y1[i])
    hit = (d1 * d2 <= 0) & (d3 * d4 <= 0)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    return (int(min(i[k], j[k])), int(max(i[k], j[k])))


def validate(x: np.ndarray, y: np.ndarray, source: str, lines: np.ndarray | None = None,
             max_te_gap: float = 0.02) -> None:
    """Raise :class:`~airfoil_model.errors.AirfoilError` unless (x, y) is a well-formed contour.

    Parameters
    ----------
    x, y : ndarray
        Node coordinates, clockwise, in chord units (already normalised).
    source : str
        What the points came from (a file name or a generator), for messages.
    lines : ndarray of int, optional
        Source line number of each point, to name lines in messages.
    max_te_gap : float
        Largest trailing-edge gap (chord units) accepted as a closed contour.
    """
    def at(k: int) -> str:
        return f"line {int(lines[k])}" if lines is not None else f"point {k}"

    if x.size < MIN_POINTS:
        raise AirfoilError(f"{source}: too few points ({x.size}); at least {MIN_POINTS} are needed")
    bad = ~(np.isfinite(x) & np.isfinite(y))
    if bad.any():
        k = int(np.argmax(bad))
        raise AirfoilError(f"{source}, {at(k)}: coordinate is NaN or infinite ({x[k]}, {y[k]})")
    step = np.hypot(np.diff(x), np.diff(y))
    scale = max(float(np.ptp(x)), float(np.ptp(y)))
    if scale <= DUPLICATE_TOL:
        raise AirfoilError(f"{source}: zero chord (all points coincide at ({x[0]}, {y[0]}))")
    dup = step <= DUPLICATE_TOL * scale
    if dup.any():
        k = int(np.argmax(dup))
        raise AirfoilError(f"{source}, {at(k + 1)}: duplicate consecutive point "
                           f"({x[k + 1]}, {y[k + 1]}) repeats {at(k)}")
    te_gap = float(np.hypot(x[-1] - x[0], y[-1] - y[0]))
    chord = float(np.max(np.hypot(x - 0.5 * (x[0] + x[-1]), y - 0.5 * (y[0] + y[-1]))))
    if chord <= DUPLICATE_TOL:
        raise AirfoilError(f"{source}: zero chord")
    if te_gap > max_te_gap * chord:
        raise AirfoilError(f"{source}: contour does not close: trailing-edge gap "
                           f"{te_gap / chord:.4g} chord between the first and last points "
                           f"exceeds {max_te_gap:g}")
    cross = segments_cross(x, y)
    if cross is not None:
        i, j = cross
        raise AirfoilError(f"{source}: surfaces cross: the panel from {at(i)} to {at(i + 1)} "
                           f"crosses the panel from {at(j)} to {at(j + 1)}")


def station_index(xs: np.ndarray, x: float) -> int:
    """Index k of the aft-most crossing ``xs[k-1] < x <= xs[k]`` of a surface (LE -> TE).

    Returns -1 when the surface never reaches station x.
    """
    hits = np.nonzero((xs[:-1] < x) & (xs[1:] >= x))[0]
    return int(hits[-1]) + 1 if hits.size else -1
