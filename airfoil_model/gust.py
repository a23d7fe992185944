"""A frozen vertical gust convected past the airfoil (the field of the sharp-edged and 1 - cos gusts).

The gust is a field w_g(X) of upward air velocity frozen in the air (inertial frame, x aft, y
up, metres): the airfoil flies into it, so a point a distance x behind the leading edge meets
the air the leading edge met x / V earlier. It is known from what the leading edge met: each step
records the leading edge's inertial abscissa and the gust input there; between records the field
is linear, beyond the oldest record it keeps the value it had before them (the air the airfoil
has not flown through in this run), ahead of the leading edge it is the current input.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import AirfoilError


@dataclass
class Gust:
    """The recorded gust field (see the module docstring).

    ``x`` are leading-edge abscissae [m] in recording order (decreasing: the airfoil flies towards
    -x), ``w`` the upward gust velocity there [m/s], ``before`` the field beyond the oldest record.
    """

    x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    w: np.ndarray = field(default_factory=lambda: np.zeros(0))
    before: float = 0.0

    @property
    def active(self) -> bool:
        """Whether any air with a gust has been met (else the field is zero and costs nothing)."""
        return self.x.size > 0

    def uniform(self, x_le: float, value: float) -> None:
        """The air everywhere moves up at ``value`` [m/s] (a steady start inside a gust), the
        leading edge at inertial abscissa ``x_le`` [m]."""
        self.x, self.w, self.before = np.zeros(0), np.zeros(0), 0.0
        if value != 0.0:
            self.x, self.w, self.before = np.array([x_le]), np.array([value]), float(value)

    def record(self, x_le: float, value: float, x_before: float) -> None:
        """The leading edge, which was at inertial abscissa ``x_before`` [m] at the last record,
        is at ``x_le`` [m] and meets the gust ``value`` [m/s]."""
        if not self.active:
            if value != 0.0:  # the first gust: still air up to the last step
                self.x, self.w, self.before = np.array([x_before, x_le]), np.array([0.0, value]), 0.0
            return
        if x_le >= self.x[-1]:  # not ahead of the last record (a pitch motion at low speed)
            self.w[-1] = value
            return
        if self.w.size >= 2 and self.w[-1] == value and self.w[-2] == value:
            self.x[-1] = x_le  # a constant stretch stays two records long
            return
        self.x = np.append(self.x, x_le)
        self.w = np.append(self.w, value)

    def at(self, px) -> np.ndarray:
        """Upward gust velocity [m/s] at inertial abscissae ``px`` [m]."""
        px = np.asarray(px, dtype=float)
        if not self.active:
            return np.zeros(px.shape)
        return np.interp(px, self.x[::-1], self.w[::-1], left=self.w[-1], right=self.before)

    def _integral(self, px) -> np.ndarray:
        """Antiderivative of the field from the newest record to px [m/s m]."""
        xs, ws = self.x[::-1], self.w[::-1]  # increasing abscissa
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (ws[1:] + ws[:-1]) * np.diff(xs))])
        k = np.clip(np.searchsorted(xs, px, side="right") - 1, 0, xs.size - 1)
        inside = cum[k] + (px - xs[k]) * 0.5 * (ws[k] + np.interp(px, xs, ws))
        return np.where(px < xs[0], (px - xs[0]) * ws[0],
                        np.where(px > xs[-1], cum[-1] + (px - xs[-1]) * self.before, inside))

    def mean_over(self, x0, x1) -> np.ndarray:
        """Mean upward gust velocity [m/s] over the intervals [x0, x1] of inertial abscissa [m]
        (panels: a front crossing a panel raises its mean wash gradually); the value at the
        centre where an interval is shorter than 1e-9 m."""
        x0, x1 = np.asarray(x0, dtype=float), np.asarray(x1, dtype=float)
        if not self.active:
            return np.zeros(np.broadcast(x0, x1).shape)
        span = x1 - x0
        short = np.abs(span) < 1e-9
        mean = (self._integral(x1) - self._integral(x0)) / np.where(short, 1.0, span)
        return np.where(short, self.at(0.5 * (x0 + x1)), mean)

    def forget_beyond(self, x_max: float) -> None:
        """Drop the records beyond inertial abscissa ``x_max`` [m], which no point reaches any
        more, keeping the one that bounds the interpolation there (the field beyond keeps its
        value); a field that is zero everywhere is forgotten altogether."""
        k = int(np.searchsorted(-self.x, -x_max))  # records 0..k-1 lie beyond x_max
        if k >= 2:
            self.x, self.w = self.x[k - 1:].copy(), self.w[k - 1:].copy()
            self.before = float(self.w[0])
        if self.active and self.before == 0.0 and not np.any(self.w):
            self.x, self.w = np.zeros(0), np.zeros(0)

    def to_dict(self) -> dict:
        return {"x": self.x.copy(), "w": self.w.copy(), "before": float(self.before)}

    @classmethod
    def from_dict(cls, d: dict) -> Gust:
        x, w = np.asarray(d["x"], dtype=float).copy(), np.asarray(d["w"], dtype=float).copy()
        if x.shape != w.shape or x.ndim != 1 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(w))):
            raise AirfoilError("gust state: x and w must be finite arrays of one length")
        if x.size > 1 and np.any(np.diff(x) >= 0):
            raise AirfoilError("gust state: the recorded abscissae must decrease")
        return cls(x, w, float(d["before"]))
