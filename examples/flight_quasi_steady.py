"""The paper's flight cases with quasi-steady aerodynamics (no FMUs): D, E1, E2, F1, F2.

Run: ``python examples/flight_quasi_steady.py``. NACA 4415 (100 panels),
rho = 1 kg/m^3, m = 84.57 kg, I = 6.38e4 kg m^2 (as printed in the paper),
chord 1 m, span 1 m, c.g. at the quarter chord, flap hinge at 0.75 chord,
level start at alpha = theta = 0 and the speed where lift equals weight.
"""
from __future__ import annotations

import math

import numpy as np

from airfoil_model import Airfoil
from airfoil_model.control import AltitudeHoldController, BangBangController, PIDController
from airfoil_model.dynamics import BodyParameters, RigidBody2D
from airfoil_model.quasi_steady import QuasiSteadyAero, simulate_quasi_steady
from airfoil_model.trim import flap_for_zero_moment, trim_alpha_delta, trim_cg_speed

H0 = 1000.0


def main() -> None:
    airfoil = Airfoil.naca("4415", 100)
    params = BodyParameters(mass=84.57, inertia=6.38e4, rho=1.0, chord=1.0, span=1.0)
    aero = QuasiSteadyAero(airfoil, 0.75, 0.25, delta_step=math.radians(0.25))
    paper_trim = trim_cg_speed(airfoil, params)
    speed = paper_trim.speed
    deg = math.degrees
    print(f"level start: V = {speed:.3f} m/s (L = W at alpha = 0, CL = {paper_trim.cl:.4f})")
    print(f"paper-style trim at alpha = delta = 0: x_cg = {paper_trim.x_ref:.4f} c, "
          f"residual accelerations {np.abs(paper_trim.residual).max():.1e}")
    trim = trim_alpha_delta(airfoil, params, speed, 0.25)
    print(f"trim at c.g. 0.25 c: alpha = theta = {deg(trim.alpha):.3f} deg, delta = "
          f"{deg(trim.delta):.3f} deg, residuals {np.abs(trim.residual).max():.1e}")
    start = lambda: RigidBody2D(params, u0=speed, h0=H0)

    r = simulate_quasi_steady(aero, start(), 3.0, 0.01)
    print(f"D  uncontrolled, 3 s: theta {deg(r['theta'][-1]):.3f} deg, q {deg(r['q'][-1]):.3f} deg/s "
          f"(both falling monotonically), h {r['h'][-1] - H0:+.2f} m")

    r = simulate_quasi_steady(QuasiSteadyAero(airfoil, 0.75, 0.25),
                              RigidBody2D(params, u0=trim.u, w0=trim.w, theta0=trim.theta, h0=H0),
                              600.0, 0.01, delta=trim.delta)
    print(f"E1 trimmed, 600 s in 60,000 steps: drift theta {np.ptp(r['theta']):.1e} rad, "
          f"V {np.ptp(r['V']):.1e} m/s, h {np.ptp(r['h']):.1e} m")

    band = flap_for_zero_moment(airfoil, 0.0, 0.25)
    c = BangBangController(0.0, 0.0, delta_pos=band + math.radians(5), delta_neg=0.0,
                           delta_band=band, sample_time=0.01)
    r = simulate_quasi_steady(aero, start(), 30.0, 0.01, controller=c)
    print(f"E2 bang-bang (0 / {deg(band):.2f} / {deg(band) + 5:.2f} deg), 30 s: |theta| <= "
          f"{deg(np.abs(r['theta']).max()):.4f} deg, h {r['h'][-1] - H0:+.1f} m, mean CL "
          f"{r['CL'].mean():.3f}")

    c = PIDController(theta_ref=0.0, kp=3.0, kd=20.0, ki=0.2, delta_trim=trim.delta,
                      rate_limit=math.radians(60), sample_time=0.01)
    r = simulate_quasi_steady(aero, start(), 60.0, 0.01, controller=c)
    late = r["t"] > 30
    print(f"F1 PID pitch hold, 60 s: |theta| <= {deg(np.abs(r['theta'][late]).max()):.3f} deg "
          f"after 30 s, h {r['h'][-1] - H0:+.1f} m")

    inner = PIDController(kp=3.0, kd=20.0, delta_trim=trim.delta, rate_limit=math.radians(60),
                          sample_time=0.01)
    c = AltitudeHoldController(h_ref=H0, theta_trim=trim.theta, inner=inner)
    r = simulate_quasi_steady(aero, start(), 150.0, 0.01, controller=c)
    late = r["t"] > 80
    print(f"F2 altitude hold, 150 s: lowest {r['h'].min() - H0:+.1f} m at t = "
          f"{r['t'][np.argmin(r['h'])]:.1f} s, |h - h_ref| <= {np.abs(r['h'][late] - H0).max():.2f} m "
          f"after 80 s, final theta {deg(r['theta'][-1]):.2f} deg, V {r['V'][-1]:.2f} m/s")


if __name__ == "__main__":
    main()
