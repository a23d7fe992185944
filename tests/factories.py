"""Fixture factories shared by the test modules: airfoils, files, references."""
from __future__ import annotations

import numpy as np

from airfoil_model import Airfoil
from tests.reference.karman_trefftz import KarmanTrefftz


def kt_section(te_angle_deg: float = 10.0) -> KarmanTrefftz:
    """The ~15 % thick, 2.5 % cambered Kármán–Trefftz section of the accuracy table."""
    return KarmanTrefftz(mu=complex(-0.10, 0.06), te_angle_deg=te_angle_deg)


def kt_airfoil(n_panels: int, kt: KarmanTrefftz | None = None) -> Airfoil:
    """Panel nodes exactly on the Kármán–Trefftz contour."""
    kt = kt or kt_section()
    x, y = kt.coordinates(n_panels)
    return Airfoil(x, y, name="Karman-Trefftz")


def circle(n_panels: int) -> Airfoil:
    """Circle of diameter 1 through (0, 0) and (1, 0), nodes clockwise from (1, 0)."""
    phi = -np.linspace(0.0, 2 * np.pi, n_panels + 1)
    x, y = 0.5 + 0.5 * np.cos(phi), 0.5 * np.sin(phi)
    x[-1], y[-1] = x[0], y[0]
    return Airfoil(x, y, name="circle")


def selig_text(airfoil: Airfoil, title: str = "TEST AIRFOIL") -> str:
    """The airfoil as a Selig file: upper surface TE -> LE, then lower LE -> TE."""
    x, y = airfoil.x[::-1], airfoil.y[::-1]
    return title + "\n" + "".join(f" {a:.10f}  {b:.10f}\n" for a, b in zip(x, y))


def lednicer_text(airfoil: Airfoil, title: str = "TEST AIRFOIL") -> str:
    """The airfoil as a Lednicer file: counts, upper LE -> TE, lower LE -> TE."""
    (xl, yl), (xu, yu) = airfoil.surfaces()
    rows = lambda xs, ys: "".join(f" {a:.10f}  {b:.10f}\n" for a, b in zip(xs, ys))
    return (f"{title}\n {xu.size}.  {xl.size}.\n\n" + rows(xu, yu) + "\n" + rows(xl, yl))


def write(tmp_path, name: str, text: str):
    """Write text to tmp_path / name and return the path."""
    path = tmp_path / name
    path.write_text(text)
    return path


# ------------------------------------------------------------------ flight
def paper_body_parameters():
    """The paper's dynamic case: rho = 1, m = 84.57 kg, I = 6.38e4 kg m^2 as printed, c = 1 m."""
    from airfoil_model.dynamics import BodyParameters
    return BodyParameters(mass=84.57, inertia=6.38e4, rho=1.0, chord=1.0, span=1.0)


def paper_flight(n_panels: int = 100):
    """(airfoil, params, quasi-steady aero about c/4, level-flight speed at alpha = delta = 0)."""
    import math
    from airfoil_model.quasi_steady import QuasiSteadyAero
    from airfoil_model.trim import trim_cg_speed
    airfoil = Airfoil.naca("4415", n_panels)
    params = paper_body_parameters()
    speed = trim_cg_speed(airfoil, params).speed
    aero = QuasiSteadyAero(airfoil, hinge_x=0.75, x_ref=0.25, delta_step=math.radians(0.25))
    return airfoil, params, aero, speed
