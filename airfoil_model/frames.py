"""The body's pose and the transforms between its chord frame and the inertial frame.

Chord frame: fixed to the airfoil, x aft along the chord, y up, origin at the leading
edge of the undeflected section [m]. Inertial frame: fixed in the air at rest far away,
x aft and y up when the pitch angle is zero [m]. The reference point (chord-frame
abscissa ``pivot``, on the chord line) is where the body-axis velocity (u, w) is given
and about which the body pitches (theta and q positive nose up).
"""
from __future__ import annotations

import math
from typing import NamedTuple


class Frame(NamedTuple):
    """The chord frame at one pose.

    Parameters
    ----------
    x0, y0 : float
        Inertial position of the reference point [m].
    theta : float
        Pitch angle [rad], positive nose up.
    pivot : float
        Chord-frame abscissa of the reference point [m].
    """

    x0: float
    y0: float
    theta: float
    pivot: float

    @property
    def _cs(self):
        return math.cos(self.theta), math.sin(self.theta)

    def to_chord(self, x, y):
        """Inertial points [m] -> chord-frame points [m]."""
        c, s = self._cs
        dx, dy = x - self.x0, y - self.y0
        return self.pivot + c * dx - s * dy, s * dx + c * dy

    def to_inertial(self, x, y):
        """Chord-frame points [m] -> inertial points [m]."""
        c, s = self._cs
        dx = x - self.pivot
        return self.x0 + c * dx + s * y, self.y0 - s * dx + c * y

    def vector_to_inertial(self, u, v):
        """Chord-frame vector components -> inertial components (same unit)."""
        c, s = self._cs
        return c * u + s * v, -s * u + c * v


def inertial_velocity(u: float, w: float, theta: float) -> tuple[float, float]:
    """Inertial velocity [m/s] of the reference point for body-axis velocity (u, w) [m/s]
    (x forward, z down) at pitch angle theta [rad]: the body flies towards -x."""
    c, s = math.cos(theta), math.sin(theta)
    return -u * c - w * s, u * s - w * c


def air_velocity(px, py, u: float, w: float, q: float, pivot: float):
    """Velocity of the air relative to the rigid chord frame at chord-frame points [m/s].

    Parameters
    ----------
    px, py : float or ndarray
        Chord-frame points [m].
    u, w : float
        Body-axis velocity of the reference point [m/s] (x forward, z down).
    q : float
        Pitch rate [rad/s], positive nose up.
    pivot : float
        Chord-frame abscissa of the reference point [m].
    """
    return u - q * py, w + q * (px - pivot)
