"""A set of straight panels: node coordinates to panel lengths, directions, midpoints and the
influence of constant-strength sources on each other's midpoints (shared by both solvers)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .influence import normal_tangential_source


@dataclass(frozen=True)
class Panels:
    """Panels between consecutive nodes (x[i], y[i]) -> (x[i+1], y[i+1]) of a closed contour.

    Attributes
    ----------
    x, y : ndarray, shape (N + 1,)
        Nodes (any length unit; the solvers pass chord units or metres).
    length, cos_t, sin_t : ndarray, shape (N,)
        Panel lengths and the direction cosines of their tangents.
    xm, ym : ndarray, shape (N,)
        Midpoints.
    a_n, a_t : ndarray, shape (N, N)
        Normal and tangential velocity at each midpoint per unit source strength on each panel.
    """

    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    cos_t: np.ndarray
    sin_t: np.ndarray
    xm: np.ndarray
    ym: np.ndarray
    a_n: np.ndarray
    a_t: np.ndarray

    @classmethod
    def of(cls, x: np.ndarray, y: np.ndarray) -> Panels:
        """The panels of the nodes x, y."""
        dx, dy = np.diff(x), np.diff(y)
        length = np.hypot(dx, dy)
        cos_t, sin_t = dx / length, dy / length
        xm, ym = 0.5 * (x[:-1] + x[1:]), 0.5 * (y[:-1] + y[1:])
        a_n, a_t = normal_tangential_source(x, y, cos_t, sin_t)
        return cls(x, y, length, cos_t, sin_t, xm, ym, a_n, a_t)
