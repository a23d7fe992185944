"""Exact potential flow about a Kármán–Trefftz airfoil (conformal map).

Independent of the panel code: the circle theorem in the zeta-plane, the
Kutta condition at the map's singular point and the map

    z = n b (1 + r^n) / (1 - r^n),   r = (zeta - b) / (zeta + b),

(Milne-Thomson, *Theoretical Aerodynamics*, sec. 7.2) give the surface speed
analytically; lift is Kutta–Joukowski and the moment is the surface
integral of the exact pressure by adaptive quadrature. Everything is
returned in the airfoil's own normalised frame (leading edge (0, 0),
trailing edge (1, 0)), so that it compares directly with the solver.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.optimize import minimize_scalar


@dataclass
class KarmanTrefftz:
    """Kármán–Trefftz section from a circle through zeta = b = 1.

    Parameters
    ----------
    mu : complex
        Circle centre in the zeta-plane (negative real part: thickness,
        positive imaginary part: camber).
    te_angle_deg : float
        Trailing-edge angle tau [deg]; n = 2 - tau / 180.
    """

    mu: complex = complex(-0.10, 0.06)
    te_angle_deg: float = 10.0

    def __post_init__(self):
        self.b = 1.0
        self.n = 2.0 - self.te_angle_deg / 180.0
        self.a = abs(self.b - self.mu)
        self.theta_te = np.angle(self.b - self.mu)
        # Chord frame: leading edge = the point farthest from the trailing edge.
        z_te = self._map(self.b + 0j)
        res = minimize_scalar(lambda t: -abs(self._map_theta(t) - z_te),
                              bounds=(self.theta_te + 0.5 * np.pi, self.theta_te + 1.5 * np.pi),
                              method="bounded", options={"xatol": 1e-13})
        self.theta_le = float(res.x)
        z_le = self._map_theta(self.theta_le)
        self.z_le = z_le
        self.chord = abs(z_te - z_le)
        self.rot = np.angle(z_te - z_le)  # chord angle in the z-plane

    # -- mapping
    def _map(self, zeta):
        r = (zeta - self.b) / (zeta + self.b)
        rn = r**self.n
        return self.n * self.b * (1 + rn) / (1 - rn)

    def _dmap(self, zeta):
        r = (zeta - self.b) / (zeta + self.b)
        rn = r**self.n
        return 4 * self.n**2 * self.b**2 * rn / ((1 - rn) ** 2 * (zeta - self.b) * (zeta + self.b))

    def _map_theta(self, theta):
        return self._map(self.mu + self.a * np.exp(1j * np.asarray(theta)))

    def normalised(self, z):
        """z-plane points in the chord frame."""
        return (z - self.z_le) * np.exp(-1j * self.rot) / self.chord

    # -- geometry
    def coordinates(self, n_panels: int, return_theta: bool = False):
        """Clockwise contour nodes (TE, lower, LE, upper, TE), exactly on the curve.

        Nodes are cosine-spaced in chord-frame x on each surface: the circle
        angle of each target x is found on a fine grid, and the node is the
        exact image of that angle.
        """
        nl = n_panels // 2
        nu = n_panels - nl
        fine = 200001
        t_lower = np.linspace(self.theta_te + 2 * np.pi, self.theta_le, fine)  # TE -> LE
        t_upper = np.linspace(self.theta_le, self.theta_te, fine)  # LE -> TE

        def nodes(t_grid, n, reverse):
            xg = self.normalised(self._map_theta(t_grid)).real
            target = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n + 1)))  # 0 -> 1
            if reverse:  # grid runs TE -> LE (x decreasing)
                return np.interp(target, xg[::-1], t_grid[::-1])[::-1]
            return np.interp(target, xg, t_grid)

        theta = np.concatenate([nodes(t_lower, nl, True), nodes(t_upper, nu, False)[1:]])
        theta[0], theta[nl], theta[-1] = self.theta_te, self.theta_le, self.theta_te
        z = self.normalised(self._map_theta(theta))
        z[0] = z[-1] = 1.0
        z[nl] = 0.0
        if return_theta:
            return z.real.copy(), z.imag.copy(), theta
        return z.real.copy(), z.imag.copy()

    # -- flow
    def _alpha_z(self, alpha):
        return alpha + self.rot  # free-stream angle in the z (and zeta) plane

    def circulation(self, alpha: float) -> float:
        """Clockwise circulation / (V c) that puts the rear stagnation point at zeta = b."""
        return 4 * np.pi * self.a * np.sin(self._alpha_z(alpha) - self.theta_te) / self.chord

    def cl(self, alpha: float) -> float:
        """Exact lift coefficient, alpha [rad] relative to the chord line."""
        return 2.0 * self.circulation(alpha)

    def surface_speed(self, theta, alpha: float):
        """|velocity| / V on the surface at circle angles theta."""
        az = self._alpha_z(alpha)
        gam = self.circulation(alpha) * self.chord  # dimensional, V = 1
        e = np.exp(1j * np.asarray(theta))
        zeta = self.mu + self.a * e
        dw = (np.exp(-1j * az) - np.exp(1j * az) / e**2 + 1j * gam / (2 * np.pi * self.a * e))
        return np.abs(dw / self._dmap(zeta))

    def cp(self, theta, alpha: float):
        """Exact pressure coefficient at circle angles theta."""
        return 1.0 - self.surface_speed(theta, alpha) ** 2

    def cm(self, alpha: float, x_ref: float = 0.25) -> float:
        """Exact moment coefficient about (x_ref, 0) of the chord frame, nose up positive."""
        def integrand(theta, part):
            zeta = self.mu + self.a * np.exp(1j * theta)
            z = self.normalised(self._map(zeta))
            dz = self._dmap(zeta) * 1j * self.a * np.exp(1j * theta) * np.exp(-1j * self.rot) / self.chord
            cp = self.cp(theta, alpha)
            # Force on an element (counter-clockwise around the body): -cp * n ds,
            # outward normal n ds = -i dz.  Moment (counter-clockwise) r x dF.
            df = -cp * (-1j * dz)
            r = z - x_ref
            m = (np.conj(r) * df).imag
            return m if part == "m" else df.imag
        lo, hi = self.theta_te, self.theta_te + 2 * np.pi
        m_ccw, _ = quad(integrand, lo, hi, args=("m",), limit=400, epsabs=1e-13, epsrel=1e-12,
                        points=[self.theta_le])
        return -m_ccw  # nose up = clockwise with x aft
