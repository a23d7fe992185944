"""The free vortex wake: desingularised point vortices, their velocities, and far-wake merging.

Vortices are stored in an inertial frame (the air at rest far away), in
shedding order (oldest first), with clockwise-positive circulations (the
convention of the body's vortex panels: positive = positive lift).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import AirfoilError

INV_2PI = 0.5 / np.pi


def vortex_velocity(px, py, vx, vy, gamma, core: float, model: str = "lamb-oseen"):
    """Velocity at points p induced by clockwise point vortices at v, desingularised.

    Parameters
    ----------
    px, py : ndarray, shape (m,)
        Field points [m].
    vx, vy : ndarray, shape (k,)
        Vortex positions [m].
    gamma : ndarray, shape (k,)
        Circulations, clockwise positive [m^2/s].
    core : float
        Core radius r_c [m] (> 0).
    model : {"lamb-oseen", "vatistas"}
        Lamb–Oseen: u = G/(2 pi r) (1 - exp(-r^2/r_c^2)); Vatistas (n = 2):
        u = G r / (2 pi sqrt(r_c^4 + r^4)).

    Returns
    -------
    u, v : ndarray, shape (m,)
        Velocity components [m/s].
    """
    if len(vx) == 0 or len(px) == 0:
        return np.zeros(len(px)), np.zeros(len(px))
    dx = np.subtract.outer(px, vx)
    dy = np.subtract.outer(py, vy)
    r2 = dx * dx + dy * dy
    if model == "lamb-oseen":
        # At r = 0 the numerator vanishes too, and so does (dx, dy): no special case.
        f = -np.expm1(r2 * (-1.0 / (core * core))) / np.maximum(r2, 1e-300)
    else:
        f = 1.0 / np.sqrt(core**4 + r2 * r2)
    f *= gamma * INV_2PI
    # A clockwise vortex at the origin induces (dy, -dx) / (2 pi r^2) * G.
    return (f * dy).sum(axis=1), -(f * dx).sum(axis=1)


@dataclass
class MergeSettings:
    """Far-wake merging of neighbouring vortices (by age).

    Beyond ``near`` chords from the trailing edge, consecutive same-sign
    vortices closer than ``spacing * (d / near)^power`` chords (d: distance
    from the trailing edge) are merged into one at their circulation-weighted
    centroid, which keeps the total circulation and its first moment (the
    vortex impulse) exactly. Beyond ``far`` chords, opposite-sign neighbours
    are merged too (circulation exact, first moment approximately: a dipole
    that far has negligible effect), so the count stays bounded whatever the
    motion. ``enabled=False`` keeps every vortex.
    """

    enabled: bool = True
    near: float = 4.0
    spacing: float = 0.25
    power: float = 1.5
    far: float = 60.0
    every: int = 10

    def __post_init__(self):
        for name in ("near", "spacing", "power", "far"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise AirfoilError(f"wake merge setting {name} = {value!r} must be finite and > 0")
        if int(self.every) < 1:
            raise AirfoilError(f"wake merge setting every = {self.every!r} must be >= 1")


def merge_pass(x, y, gamma, te, chord: float, settings: MergeSettings, offset: int):
    """One merging pass over pairs (i, i+1), i = offset, offset + 2, ... (the compiled route runs
    the same passes: ``compiled.merge``).

    Parameters
    ----------
    x, y, gamma : ndarray
        Wake in shedding order [m], [m], [m^2/s].
    te : tuple of float
        Trailing-edge position in the same frame [m].
    chord : float
        Chord [m].
    settings : MergeSettings
    offset : int
        0 or 1: which pairing this pass uses.

    Returns
    -------
    x, y, gamma, src, merged : ndarray
        The merged wake; for each output vortex the index of the (first)
        input vortex it comes from, and whether it is a merger.
    """
    n = x.size
    idx = np.arange(offset, n - 1, 2)
    if idx.size == 0:
        return x, y, gamma, np.arange(n), np.zeros(n, bool)
    i, j = idx, idx + 1
    d = np.hypot(0.5 * (x[i] + x[j]) - te[0], 0.5 * (y[i] + y[j]) - te[1]) / chord
    sep = np.hypot(x[i] - x[j], y[i] - y[j]) / chord
    same = gamma[i] * gamma[j] > 0
    target = settings.spacing * np.maximum(d / settings.near, 1.0) ** settings.power
    ok = (d > settings.near) & (sep < target) & (same | (d > settings.far))
    if not ok.any():
        return x, y, gamma, np.arange(n), np.zeros(n, bool)
    i, j = i[ok], j[ok]
    gi, gj = gamma[i], gamma[j]
    g = gi + gj
    # Same sign: circulation-weighted centroid (first moment exact);
    # opposite signs (far only): |circulation|-weighted, circulation exact.
    w = np.where(gi * gj > 0, gi, np.abs(gi))
    wsum = np.where(gi * gj > 0, g, np.abs(gi) + np.abs(gj))
    x = x.copy()
    y = y.copy()
    gamma = gamma.copy()
    x[i] = (w * x[i] + (wsum - w) * x[j]) / wsum
    y[i] = (w * y[i] + (wsum - w) * y[j]) / wsum
    gamma[i] = g
    keep = np.ones(n, bool)
    keep[j] = False
    merged = np.zeros(n, bool)
    merged[i] = True
    return x[keep], y[keep], gamma[keep], np.arange(n)[keep], merged[keep]


def vortex_velocity_at(px: float, py: float, vx, vy, gamma, core: float,
                       model: str = "lamb-oseen") -> tuple[float, float]:
    """:func:`vortex_velocity` at a single point, as two floats [m/s]."""
    if len(vx) == 0:
        return 0.0, 0.0
    dx, dy = px - vx, py - vy
    r2 = dx * dx + dy * dy
    if model == "lamb-oseen":
        f = -np.expm1(r2 * (-1.0 / (core * core))) / np.maximum(r2, 1e-300)
    else:
        f = 1.0 / np.sqrt(core**4 + r2 * r2)
    f = f * gamma * INV_2PI
    return float(f @ dy), -float(f @ dx)


_FIELDS = ("x", "y", "g", "u", "v", "u_prev", "v_prev")  # the rows of Wake.data, in order


def _row(i: int, doc: str) -> property:
    return property(lambda self: self.data[i], doc=doc)


class Wake:
    """The free vortices of a solver's wake and their recent velocities.

    Inertial frame, shedding order (oldest first), one block ``data`` of shape (7, k) whose rows
    are ``x``, ``y`` positions [m]; ``g`` clockwise circulations [m^2/s]; ``u``, ``v`` the
    induced velocity at the last step and ``u_prev``, ``v_prev`` the one before (NaN where none:
    a new or merged vortex) [m/s]. Every change makes a new block (a saved reference to the old
    one stays valid: the solver's rollback relies on it).
    """

    __slots__ = ("data",)

    x = _row(0, "positions, inertial x [m]")
    y = _row(1, "positions, inertial y [m]")
    g = _row(2, "clockwise circulations [m^2/s]")
    u = _row(3, "induced velocities at the last step, x [m/s]")
    v = _row(4, "induced velocities at the last step, y [m/s]")
    u_prev = _row(5, "induced velocities at the step before, x (NaN: none) [m/s]")
    v_prev = _row(6, "induced velocities at the step before, y (NaN: none) [m/s]")

    def __init__(self, data: np.ndarray | None = None):
        self.data = np.zeros((len(_FIELDS), 0)) if data is None else data

    @property
    def size(self) -> int:
        """Number of vortices."""
        return self.data.shape[1]

    def copy(self) -> Wake:
        """A wake sharing this one's block (which no method changes in place)."""
        return Wake(self.data)

    def advance(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Move every vortex over dt [s]: second-order Adams–Bashforth where two velocities
        exist (one wake evaluation per step), Euler otherwise. Returns the displacements [m]."""
        ok = np.isfinite(self.u_prev)
        dx = dt * np.where(ok, 1.5 * self.u - 0.5 * self.u_prev, self.u)
        dy = dt * np.where(ok, 1.5 * self.v - 0.5 * self.v_prev, self.v)
        data = self.data.copy()
        data[0], data[1] = self.x + dx, self.y + dy
        self.data = data
        return dx, dy

    def add(self, x: float, y: float, g: float, u: float, v: float) -> None:
        """Append a vortex at (x, y) [m] of circulation g [m^2/s] moving at (u, v) [m/s]."""
        k = self.size
        data = np.empty((len(_FIELDS), k + 1))
        data[:, :k] = self.data
        data[:, k] = (x, y, g, u, v, np.nan, np.nan)
        self.data = data

    def set_velocities(self, u: np.ndarray, v: np.ndarray) -> None:
        """The induced velocities at the new time [m/s]; the current ones become the previous."""
        data = np.empty_like(self.data)
        data[:3], data[3], data[4], data[5:] = self.data[:3], u, v, self.data[3:5]
        self.data = data

    def merge(self, te, chord: float, settings: MergeSettings, offset: int) -> None:
        """One merging pass (:func:`merge_pass`); a merged vortex restarts its velocity history."""
        x, y, g, src, merged = merge_pass(self.x, self.y, self.g, te, chord, settings, offset)
        if src.size == self.size:
            return
        nan = np.where(merged, np.nan, 1.0)
        self.data = np.concatenate([[x, y, g], self.data[3:, src] * nan])

    def to_dict(self) -> dict:
        """A deep copy as plain arrays (for saved states)."""
        return {k: row.copy() for k, row in zip(_FIELDS, self.data)}

    @classmethod
    def from_dict(cls, saved: dict) -> Wake:
        """The wake of :meth:`to_dict`."""
        if not isinstance(saved, dict) or set(saved) != set(_FIELDS):
            raise AirfoilError(f"not a saved wake: fields {sorted(saved) if isinstance(saved, dict) else saved!r}")
        arrays = [np.array(saved[k], dtype=float) for k in _FIELDS]
        if len({a.shape for a in arrays}) != 1 or arrays[2].ndim != 1:
            raise AirfoilError(f"saved wake: its fields differ in shape {[a.shape for a in arrays]}")
        return cls(np.stack(arrays))
