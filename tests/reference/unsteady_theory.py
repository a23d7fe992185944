"""Classical unsteady thin-airfoil theory: Theodorsen, Wagner, Garrick.

Independent of the panel code. Theodorsen (NACA Rep. 496, 1935):
C(k) = H1(k) / (H1(k) + i H0(k)) with Hankel functions of the second kind.
Wagner's function is the exact Fourier integral of C(k) (Bisplinghoff,
Ashley & Halfman, *Aeroelasticity*, sec. 5-7):

    Phi(s) = 1 + (2/pi) int_0^inf G(k)/k cos(k s) dk   (s > 0),

evaluated by adaptive quadrature (QAWO/QAWF). The moment about the pivot is
Theodorsen's (Bisplinghoff et al., eq. 5-311), on the chord c = 2b. Garrick (NACA Rep. 567, 1936):
mean thrust of pure plunge h = h0 sin(w t), C_T = pi k^2 (h0/b)^2 (F^2 + G^2).
Notation: b the semi-chord, k = w b / V, a the pivot's position aft of
mid-chord in semi-chords (quarter chord: a = -1/2), h positive down.
"""
from __future__ import annotations

import warnings

import numpy as np
from scipy.integrate import IntegrationWarning, quad
from scipy.special import hankel2


def theodorsen(k: float) -> complex:
    """Theodorsen's function C(k) = F + iG."""
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return complex(h1 / (h1 + 1j * h0))


def wagner(s: float) -> float:
    """Wagner's indicial lift function at reduced time s = 2 V t / c (exact integral)."""
    g_over_k = lambda k: theodorsen(max(k, 1e-14)).imag / max(k, 1e-14)
    near, _ = quad(g_over_k, 0.0, 1.0, weight="cos", wvar=s, limit=400)
    far, _ = quad(g_over_k, 1.0, np.inf, weight="cos", wvar=s, limit=400)
    return 1.0 + 2.0 / np.pi * (near + far)


def jones_wagner(s: float) -> float:
    """R. T. Jones' two-exponential approximation of Wagner's function (for comparison only)."""
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


def cl_pitch(k: float, a: float = -0.5) -> complex:
    """Complex CL per unit pitch amplitude, alpha = alpha0 exp(i w t), pivot at a."""
    return np.pi * 1j * k + np.pi * a * k**2 + 2 * np.pi * theodorsen(k) * (1 + 1j * k * (0.5 - a))


def cl_plunge(k: float) -> complex:
    """Complex CL per unit plunge amplitude h0/b, h = h0 exp(i w t) (positive down)."""
    return -np.pi * k**2 + 2j * np.pi * k * theodorsen(k)


def cm_pitch(k: float, a: float = -0.5) -> complex:
    """Complex CM (nose up, about the pivot a) per unit pitch amplitude, alpha = alpha0 exp(i w t)."""
    return (0.5 * np.pi * ((0.125 + a * a) * k**2 - 1j * k * (0.5 - a))
            + np.pi * (a + 0.5) * theodorsen(k) * (1 + 1j * k * (0.5 - a)))


def cm_plunge(k: float, a: float = -0.5) -> complex:
    """Complex CM (nose up, about a) per unit plunge amplitude h0/b, h = h0 exp(i w t) (down)."""
    return -0.5 * np.pi * a * k**2 + 1j * np.pi * (a + 0.5) * k * theodorsen(k)


def garrick_plunge_thrust(k: float, h0_over_b: float) -> float:
    """Mean thrust coefficient (on the chord) of pure sinusoidal plunge."""
    c = theodorsen(k)
    return np.pi * k**2 * h0_over_b**2 * (c.real**2 + c.imag**2)


def wagner_from_f(s: float) -> float:
    """Wagner's function from the other Fourier integral, (2/pi) int F(k)/k sin(k s) dk.

    Independent of :func:`wagner` (it uses the real part of C(k)); the two
    agreeing checks the reference itself.
    """
    f_over_k = lambda k: theodorsen(max(k, 1e-14)).real / max(k, 1e-14)
    with warnings.catch_warnings():  # the 1/k behaviour at 0 is integrable; QAWO says so loudly
        warnings.simplefilter("ignore", IntegrationWarning)
        near, _ = quad(f_over_k, 0.0, 1.0, weight="sin", wvar=s, limit=400)
    far, _ = quad(f_over_k, 1.0, np.inf, weight="sin", wvar=s, limit=400)
    return 2.0 / np.pi * (near + far)


def sears(k: float) -> complex:
    """Sears' function S(k) = [J0(k) - i J1(k)] C(k) + i J1(k): lift per sinusoidal gust of
    reduced frequency k, the gust's phase taken at mid-chord (Sears, J. Aero. Sci. 8, 1941)."""
    from scipy.special import j0, j1
    return (j0(k) - 1j * j1(k)) * theodorsen(k) + 1j * j1(k)


def kussner(s: float) -> float:
    """Küssner's function: the lift of a sharp-edged gust over its steady value, at s semi-chords
    after the front reached the leading edge, as the step response of the leading-edge
    referenced Sears function S(k) exp(-i k) (the mid-chord meets the gust one semi-chord later):

        psi(s) = (2/pi) int_0^inf Re[S(k) exp(-i k)] / k sin(k s) dk   (s > 0).
    """
    f = lambda k: (sears(max(k, 1e-14)) * np.exp(-1j * max(k, 1e-14))).real / max(k, 1e-14)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        near, _ = quad(f, 0.0, 1.0, weight="sin", wvar=s, limit=400)
        far, _ = quad(f, 1.0, np.inf, weight="sin", wvar=s, limit=400)
    return 2.0 / np.pi * (near + far)


def sears_sparks_kussner(s: float) -> float:
    """The two-exponential approximation 1 - 0.5 exp(-0.13 s) - 0.5 exp(-s) (comparison only)."""
    return 1.0 - 0.5 * np.exp(-0.13 * s) - 0.5 * np.exp(-s)
