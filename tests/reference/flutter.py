"""Flutter of the typical section in incompressible flow: Theodorsen's aerodynamics, k-method.

Independent of the panel code (Theodorsen, NACA Rep. 496, 1935; Bisplinghoff, Ashley &
Halfman 1955, ch. 9; Hodges & Pierce 2011, ch. 5). Nondimensional section: semi-chord b, elastic
axis a semi-chords aft of mid-chord, c.g. x_alpha semi-chords aft of the EA, radius of gyration
r (r^2 = I / (m b^2)), frequency ratio sigma = omega_h / omega_alpha, mass ratio
mu = m / (pi rho b^2). For harmonic motion h = hb e^(i w t) (down), alpha = ab e^(i w t) at
reduced frequency k = w b / U, the equations

    (M + A(k)) [h/b, alpha] = ((1 + i g) / (w / w_alpha)^2) K [h/b, alpha]

with the structural mass M = [[1, x_a], [x_a, r^2]], stiffness K = diag(sigma^2, r^2) and the
aerodynamic matrix A(k) (:func:`aero_matrix`) give, for each k, two eigenvalues (1 + i g) /
(w / w_alpha)^2 whose g is the structural damping a neutral oscillation would need; the flutter
point is where g of one branch crosses 0 (the k-method is exact there).
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import eig
from scipy.optimize import brentq

from .unsteady_theory import theodorsen


def aero_matrix(k: float, a: float, mu: float) -> np.ndarray:
    """Theodorsen's loads for harmonic motion as the matrix A(k) of the module docstring.

    With U = w b / k and eta = h / b, Theodorsen's lift (up) and moment about the EA (nose up),

        L = pi rho b^2 (h'' + U a' - b a a'') + 2 pi rho U b C(k) (h' + U alpha + b (1/2 - a) alpha')
        M = pi rho b^2 (b a h'' - U b (1/2 - a) alpha' - b^2 (1/8 + a^2) alpha'')
            + 2 pi rho U b^2 (a + 1/2) C(k) (h' + U alpha + b (1/2 - a) alpha'),

    are L = pi rho b^3 w^2 (L_eta eta + L_alpha alpha), M = pi rho b^4 w^2 (M_eta eta + M_alpha
    alpha); the plunge equation carries -L / (m b w^2) and the pitch equation M / (m b^2 w^2).
    """
    c = theodorsen(k)
    circ = 2.0 * c * np.array([1j / k, 1.0 / k**2 + 1j * (0.5 - a) / k])  # the circulatory bracket
    lift = np.array([-1.0, 1j / k + a]) + circ
    moment = np.array([-a, -1j * (0.5 - a) / k + 0.125 + a * a]) + (a + 0.5) * circ
    return np.array([-lift, moment]) / mu


def flutter_k_method(a: float, x_alpha: float, r2: float, sigma: float, mu: float,
                     k_range=(0.05, 2.0)) -> tuple[float, float]:
    """Flutter speed U_F / (b w_alpha) and frequency w_F / w_alpha by the k-method: the lowest
    speed at which the damping g of a branch (modes ordered by frequency) crosses zero."""
    mass = np.array([[1.0, x_alpha], [x_alpha, r2]])
    stiff = np.diag([sigma * sigma, r2])

    def branch(k, j):
        lam = eig(mass + aero_matrix(k, a, mu), stiff, right=False)  # (1 + i g) / (w / w_a)^2
        modes = sorted(((lv.imag / lv.real, 1.0 / np.sqrt(lv.real)) for lv in lam if lv.real > 0),
                       key=lambda m: m[1])
        return modes[j]

    ks = np.geomspace(k_range[1], k_range[0], 400)
    crossings = []
    for j in range(2):
        g = [branch(k, j)[0] for k in ks]
        for i in range(len(ks) - 1):
            if (g[i] < 0.0) != (g[i + 1] < 0.0):
                kf = brentq(lambda k, j=j: branch(k, j)[0], ks[i + 1], ks[i])
                wf = branch(kf, j)[1]
                crossings.append((wf / kf, wf))
                break
    if not crossings:
        raise ValueError("no flutter crossing in the k range")
    return min(crossings)
