"""NACA 4- and 5-digit section ordinates (Abbott & von Doenhoff, ch. 6).

All lengths are in chord units; the leading edge is at (0, 0) and the
trailing edge at (1, 0).
"""
from __future__ import annotations

import re

import numpy as np

from .errors import AirfoilError

# Thickness polynomial of the 4-digit family; the last coefficient is
# -0.1015 for the classic (open, blunt) trailing edge and -0.1036 to close it.
_THICKNESS = (0.2969, -0.1260, -0.3516, 0.2843)
_A4_OPEN, _A4_CLOSED = -0.1015, -0.1036

# 5-digit mean lines for a design lift coefficient of 0.3:
# P -> (m, k1) for the standard line, P -> (m, k1, k2/k1) for the reflexed one.
_STANDARD_5 = {1: (0.0580, 361.4), 2: (0.1260, 51.640), 3: (0.2025, 15.957),
               4: (0.2900, 6.643), 5: (0.3910, 3.230)}
_REFLEX_5 = {2: (0.1300, 51.990, 0.000764), 3: (0.2170, 15.793, 0.00677),
             4: (0.3180, 6.520, 0.0303), 5: (0.4410, 3.191, 0.1355)}


def parse_designation(name: str) -> str:
    """Return the digits of a NACA designation such as ``"NACA 4415"``.

    Parameters
    ----------
    name : str
        ``"4415"``, ``"NACA4415"``, ``"naca 23012"`` and the like.

    Raises
    ------
    AirfoilError
        If the designation is not a 4- or 5-digit NACA section.
    """
    match = re.fullmatch(r"\s*(?:naca)?[\s_-]*(\d{4,5})\s*", str(name), re.IGNORECASE)
    if not match:
        raise AirfoilError(f"unknown NACA designation {name!r}: expected 4 or 5 digits, "
                           "e.g. 'NACA4415' or 'NACA23012'")
    digits = match.group(1)
    if int(digits[-2:]) == 0:
        raise AirfoilError(f"unknown NACA designation {name!r}: zero thickness")
    if len(digits) == 5:
        p, s = int(digits[1]), int(digits[2])
        table = _STANDARD_5 if s == 0 else _REFLEX_5 if s == 1 else None
        if table is None or p not in table or digits[0] == "0":
            raise AirfoilError(f"unknown NACA designation {name!r}: 5-digit mean line "
                               f"'{digits[:3]}' is not tabulated")
    return digits


def thickness(x: np.ndarray, t: float, closed_te: bool = True) -> np.ndarray:
    """Half-thickness of the 4-digit family, in chord units, at stations ``x``."""
    a4 = _A4_CLOSED if closed_te else _A4_OPEN
    a0, a1, a2, a3 = _THICKNESS
    return 5.0 * t * (a0 * np.sqrt(x) + x * (a1 + x * (a2 + x * (a3 + x * a4))))


def camber(digits: str, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean-line height and slope dy/dx of a NACA section at stations ``x``."""
    x = np.asarray(x, dtype=float)
    if len(digits) == 4:
        m, p = int(digits[0]) / 100.0, int(digits[1]) / 10.0
        if m == 0.0 or p == 0.0:
            return np.zeros_like(x), np.zeros_like(x)
        fore = x < p
        yc = np.where(fore, m / p**2 * (2 * p * x - x**2),
                      m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x**2))
        dyc = np.where(fore, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
        return yc, dyc
    scale = int(digits[0]) * 0.15 / 0.3  # design CL = 0.15 L, tables are for 0.3
    p = int(digits[1])
    fore = x < (_STANDARD_5 if digits[2] == "0" else _REFLEX_5)[p][0]
    if digits[2] == "0":
        m, k1 = _STANDARD_5[p]
        yc = np.where(fore, k1 / 6 * (x**3 - 3 * m * x**2 + m**2 * (3 - m) * x),
                      k1 * m**3 / 6 * (1 - x))
        dyc = np.where(fore, k1 / 6 * (3 * x**2 - 6 * m * x + m**2 * (3 - m)),
                       -k1 * m**3 / 6)
    else:
        m, k1, r = _REFLEX_5[p]
        yc = np.where(fore,
                      k1 / 6 * ((x - m) ** 3 - r * (1 - m) ** 3 * x - m**3 * x + m**3),
                      k1 / 6 * (r * (x - m) ** 3 - r * (1 - m) ** 3 * x - m**3 * x + m**3))
        dyc = np.where(fore, k1 / 6 * (3 * (x - m) ** 2 - r * (1 - m) ** 3 - m**3),
                       k1 / 6 * (3 * r * (x - m) ** 2 - r * (1 - m) ** 3 - m**3))
    return scale * yc, scale * dyc


def coordinates(digits: str, n_panels: int, closed_te: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Clockwise contour points (TE, lower surface, LE, upper surface, TE).

    Cosine spacing in each surface; ``n_panels + 1`` points, ``n_panels // 2``
    panels on the lower surface.
    """
    n_lower = n_panels // 2
    n_upper = n_panels - n_lower
    t = int(digits[-2:]) / 100.0

    def surface(n: int, sign: float) -> tuple[np.ndarray, np.ndarray]:
        xc = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, n + 1)))  # LE -> TE
        yt = thickness(xc, t, closed_te)
        yc, dyc = camber(digits, xc)
        th = np.arctan(dyc)
        return xc - sign * yt * np.sin(th), yc + sign * yt * np.cos(th)

    xl, yl = surface(n_lower, -1.0)
    xu, yu = surface(n_upper, +1.0)
    x = np.concatenate([xl[::-1], xu[1:]])
    y = np.concatenate([yl[::-1], yu[1:]])
    if closed_te:  # both surfaces end on the same point: make it exactly one point
        x[0] = x[-1] = 1.0
        y[0] = y[-1] = 0.5 * (y[0] + y[-1])
    return x, y
