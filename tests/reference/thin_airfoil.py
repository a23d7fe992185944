"""Thin-airfoil theory (Glauert), by quadrature of the mean-line slope.

Abbott & von Doenhoff (1959), sec. 4.3; Katz & Plotkin (2001), sec. 5.3.
With x = (1 - cos t) / 2 and slope dz/dx(t):

    alpha_L0 = -(1/pi) int_0^pi dz/dx (cos t - 1) dt
    A_n      = (2/pi) int_0^pi dz/dx cos(n t) dt
    Cm_c/4   = (pi/4) (A_2 - A_1),   dCl/dalpha = 2 pi.

A plain flap hinged at x_h (cos t_h = 1 - 2 x_h), deflected trailing edge down
by d, adds dCl/dd = 2 (pi - t_h) + 2 sin t_h and
dCm_c/4/dd = -sin t_h (1 - cos t_h) / 2 (Glauert 1927; Abbott & von Doenhoff
sec. 5.3). Our delta is positive trailing edge *up*, so both change sign.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import quad


def _integral(slope, weight, breakpoints=()):
    val, _ = quad(lambda t: slope(0.5 * (1 - np.cos(t))) * weight(t), 0.0, np.pi,
                  points=[np.arccos(1 - 2 * b) for b in breakpoints] or None, limit=200)
    return val


def zero_lift_angle(slope, breakpoints=()) -> float:
    """Zero-lift angle [rad] of a mean line with slope dz/dx(x)."""
    return -_integral(slope, lambda t: np.cos(t) - 1.0, breakpoints) / np.pi


def cm_quarter(slope, breakpoints=()) -> float:
    """Moment coefficient about the quarter chord (independent of alpha)."""
    a1 = 2 / np.pi * _integral(slope, np.cos, breakpoints)
    a2 = 2 / np.pi * _integral(slope, lambda t: np.cos(2 * t), breakpoints)
    return np.pi / 4 * (a2 - a1)


def flap_lift_slope(hinge_x: float) -> float:
    """dCl/ddelta [1/rad] for delta positive trailing edge up (negative)."""
    th = np.arccos(1 - 2 * hinge_x)
    return -(2 * (np.pi - th) + 2 * np.sin(th))


def flap_moment_slope(hinge_x: float) -> float:
    """dCm_c/4/ddelta [1/rad] for delta positive trailing edge up (positive)."""
    th = np.arccos(1 - 2 * hinge_x)
    return 0.5 * np.sin(th) * (1 - np.cos(th))


def naca4_slope(m: float, p: float):
    """Mean-line slope of a NACA 4-digit section, written out independently."""
    def slope(x):
        return np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
    return slope
