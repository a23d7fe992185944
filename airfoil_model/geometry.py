"""Airfoil contours: NACA sections, coordinate files, re-panelling.

Coordinates are in chord units with the leading edge at (0, 0) and the
trailing edge at (1, 0); nodes run clockwise from the trailing edge along the
lower surface to the leading edge and back along the upper surface
(``docs/conventions.md`` in the repository).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from . import contour, naca
from .datfile import read_dat
from .errors import AirfoilError
from .flap import deflect


def _normalise(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Translate, rotate and scale so that LE -> (0, 0) and the TE midpoint -> (1, 0).

    The leading edge is the node farthest from the trailing-edge midpoint.
    """
    xt, yt = 0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1])
    k = int(np.argmax(np.hypot(x - xt, y - yt)))
    z = (x - x[k]) + 1j * (y - y[k])
    zt = complex(xt - x[k], yt - y[k])
    z = z / zt  # rotation and scale in one complex division
    return _exact_ends(z.real.copy(), z.imag.copy(), closed=x[0] == x[-1] and y[0] == y[-1], le=k)


def _exact_ends(x: np.ndarray, y: np.ndarray, closed: bool, le: int) -> tuple[np.ndarray, np.ndarray]:
    """The normalised leading edge exactly at (0, 0) and a sharp trailing edge exactly at (1, 0):
    the complex division leaves them off by rounding (1e-21), which would open a closed contour."""
    x[le], y[le] = 0.0, 0.0
    if closed:
        x[0] = x[-1] = 1.0
        y[0] = y[-1] = 0.0
    return x, y


def _cosine_params(s0: float, s1: float, n: int) -> np.ndarray:
    """``n + 1`` parameters from s0 to s1, clustered at both ends (cosine law)."""
    return s0 + (s1 - s0) * 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n + 1)))


@dataclass(frozen=True, eq=False)
class Airfoil:
    """A closed (or slightly blunt) airfoil contour in chord units.

    Parameters
    ----------
    x, y : array_like
        Node coordinates [chord], clockwise from the trailing edge along the
        lower surface, leading edge at (0, 0), trailing edge at (1, 0). The
        first and last nodes coincide for a sharp trailing edge.
    name : str
        A label used in results and messages.
    flap : tuple of float, optional
        ``(hinge_x, delta)`` of the deflected control surface: hinge chord
        fraction [1] and deflection [rad], set by :meth:`with_flap`.

    Use :meth:`naca`, :meth:`from_file` or :meth:`from_points` to build one:
    they order, normalise and check the points.
    """

    x: np.ndarray
    y: np.ndarray
    name: str = "airfoil"
    flap: tuple[float, float] | None = None
    base: Airfoil | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for attr in ("x", "y"):
            arr = np.array(getattr(self, attr), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, attr, arr)

    # ----------------------------------------------------------------- builders
    @classmethod
    def naca(cls, designation: str, n_panels: int = 200, closed_te: bool = True) -> Airfoil:
        """A NACA 4- or 5-digit section with cosine spacing.

        Parameters
        ----------
        designation : str
            ``"4415"``, ``"NACA4415"``, ``"23012"``, ``"NACA 23112"`` (reflexed).
        n_panels : int
            Number of panels (>= 8); ``n_panels // 2`` on the lower surface.
        closed_te : bool
            True (default) uses the -0.1036 x^4 thickness coefficient, which
            closes the trailing edge; False gives the classic blunt one
            (trailing-edge gap 0.021 t chord, t the thickness ratio).
        """
        digits = naca.parse_designation(designation)
        n_panels = _check_panels(n_panels)
        x, y = naca.coordinates(digits, n_panels, closed_te)
        label = f"NACA {digits}"
        contour.validate(x, y, label)
        return cls(x, y, name=label)

    @classmethod
    def from_points(cls, x, y, name: str = "airfoil", source: str | None = None,
                    lines=None, n_panels: int | None = None) -> Airfoil:
        """An airfoil from coordinates in either orientation.

        Parameters
        ----------
        x, y : array_like
            Contour points from one trailing-edge point round the leading edge
            to the other, in any length unit and either direction.
        name : str
            Label of the airfoil.
        source : str, optional
            What the points came from, for error messages (default: ``name``).
        lines : array_like of int, optional
            Source line numbers of the points, for error messages.
        n_panels : int, optional
            Re-panel to this many panels along a smooth spline.
        """
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        source = source or name
        if x.shape != y.shape:
            raise AirfoilError(f"{source}: x and y have different lengths ({x.size}, {y.size})")
        lines = None if lines is None else np.asarray(lines)
        # Checks run on the raw points so that messages can name their lines.
        contour.validate(x, y, source, lines)
        if contour.signed_area(x, y) > 0.0:  # counter-clockwise (Selig order): reverse
            x, y = x[::-1], y[::-1]
            lines = None if lines is None else lines[::-1]
        x, y = _normalise(x, y)
        if n_panels is not None:
            x, y = _repanel(x, y, _check_panels(n_panels))
        contour.validate(x, y, source)
        return cls(x, y, name=name)

    @classmethod
    def from_file(cls, path: str | os.PathLike, n_panels: int | None = None) -> Airfoil:
        """Read a Selig or Lednicer ``.dat`` file (UIUC database formats).

        Parameters
        ----------
        path : str or path-like
            The coordinate file.
        n_panels : int, optional
            Re-panel to this many panels with cosine-like spacing along a
            smooth parametric spline; by default the file's points are kept.
        """
        name, x, y, lines = read_dat(path)
        return cls.from_points(x, y, name=name, source=os.fspath(path), lines=lines,
                               n_panels=n_panels)

    @classmethod
    def from_spec(cls, spec: str, n_panels: int | None = None) -> Airfoil:
        """A NACA designation (``"NACA4415"``, ``"0012"``) or a path to a ``.dat`` file."""
        text = str(spec)
        if os.path.exists(text) or text.lower().endswith((".dat", ".txt")):
            return cls.from_file(text, n_panels=n_panels)
        return cls.naca(text, n_panels=200 if n_panels is None else n_panels)

    # ------------------------------------------------------------- properties
    @property
    def n_panels(self) -> int:
        """Number of panels (nodes minus one)."""
        return self.x.size - 1

    @property
    def le_index(self) -> int:
        """Index of the leading-edge node (the node nearest to (0, 0))."""
        return int(np.argmin(np.hypot(self.x, self.y)))

    @property
    def te_gap(self) -> float:
        """Distance between the first and last nodes [chord]."""
        return float(np.hypot(self.x[-1] - self.x[0], self.y[-1] - self.y[0]))

    def surfaces(self) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """(lower, upper) surfaces, each as (x, y) from leading to trailing edge."""
        k = self.le_index
        return (self.x[k::-1], self.y[k::-1]), (self.x[k:], self.y[k:])

    def camber_at(self, xs: float) -> float:
        """Height [chord] of the mean line (mid-point of the surfaces) at chord station xs."""
        (xl, yl), (xu, yu) = self.surfaces()
        return 0.5 * (_surface_height(xl, yl, xs, self.name) + _surface_height(xu, yu, xs, self.name))

    def thickness_at(self, xs: float) -> float:
        """Thickness [chord] between the surfaces at chord station xs."""
        (xl, yl), (xu, yu) = self.surfaces()
        return _surface_height(xu, yu, xs, self.name) - _surface_height(xl, yl, xs, self.name)

    def with_flap(self, hinge_x: float, delta_deg: float) -> Airfoil:
        """This airfoil with its trailing-edge flap deflected.

        Parameters
        ----------
        hinge_x : float
            Chord fraction [1] of the hinge, which lies on the mean line.
            Supported: 0.5 to 0.95.
        delta_deg : float
            Deflection [deg]; positive rotates the flap counter-clockwise
            (trailing edge up). Supported: abs(delta) <= 25.

        Returns
        -------
        Airfoil
            Same number of panels; ``flap`` holds (hinge_x, delta [rad]).
        """
        return self.deflected(hinge_x, math.radians(delta_deg))

    def deflected(self, hinge_x: float, delta: float) -> Airfoil:
        """:meth:`with_flap` with the deflection in radians (the library's own path).

        Parameters
        ----------
        hinge_x : float
            Hinge chord fraction [1], in ``flap.HINGE_RANGE``.
        delta : float
            Deflection [rad], positive trailing edge up; abs(delta) <= ``flap.DELTA_MAX``.
        """
        base = self.base or self
        x, y = deflect(base, hinge_x, float(delta))
        return Airfoil(x, y, name=base.name, flap=(float(hinge_x), float(delta)), base=base)


def _check_panels(n_panels) -> int:
    if isinstance(n_panels, bool) or not float(n_panels).is_integer() or int(n_panels) < 8:
        raise AirfoilError(f"n_panels must be an integer >= 8, got {n_panels!r}")
    if int(n_panels) > 20000:
        raise AirfoilError(f"n_panels = {n_panels} is beyond the supported 20000")
    return int(n_panels)


def _surface_height(xs: np.ndarray, ys: np.ndarray, x: float, name: str) -> float:
    """y of one surface (given LE -> TE) at station x, by linear interpolation."""
    k = contour.station_index(xs, x)
    if k < 1:
        raise AirfoilError(f"{name}: surface does not reach x = {x:g}")
    t = (x - xs[k - 1]) / (xs[k] - xs[k - 1])
    return float(ys[k - 1] + t * (ys[k] - ys[k - 1]))


def _repanel(x: np.ndarray, y: np.ndarray, n_panels: int) -> tuple[np.ndarray, np.ndarray]:
    """Re-panel a normalised contour along a chord-length parametric cubic spline."""
    from scipy.interpolate import CubicSpline  # imported here: start-up time of the CLI
    from scipy.optimize import minimize_scalar

    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    sx, sy = CubicSpline(s, x), CubicSpline(s, y)
    k = int(np.argmin(np.hypot(x, y)))
    lo, hi = s[max(k - 1, 0)], s[min(k + 1, s.size - 1)]
    # Leading edge of the spline: its point farthest from the trailing edge.
    xt, yt = 0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1])
    res = minimize_scalar(lambda t: -((sx(t) - xt) ** 2 + (sy(t) - yt) ** 2),
                          bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    s_le = float(res.x)
    n_lower = n_panels // 2
    t = np.concatenate([_cosine_params(0.0, s_le, n_lower),
                        _cosine_params(s_le, s[-1], n_panels - n_lower)[1:]])
    xn, yn = sx(t), sy(t)
    k = n_lower  # the spline leading edge is a node: normalise on it exactly
    z = (xn - xn[k]) + 1j * (yn - yn[k])
    z = z / complex(0.5 * (xn[0] + xn[-1]) - xn[k], 0.5 * (yn[0] + yn[-1]) - yn[k])
    return _exact_ends(z.real.copy(), z.imag.copy(), closed=x[0] == x[-1] and y[0] == y[-1], le=k)
