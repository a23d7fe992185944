"""Re-panelling airfoil files: any well-formed file, any precision and point count, no false refusal."""
import numpy as np
import pytest

from airfoil_model import Airfoil, AirfoilError, SteadyPanelSolver
from tests.factories import write
from tests.reference.karman_trefftz import KarmanTrefftz

# Exact sections: sharp trailing edges of 0 (cusp) to 15 deg, 6-19 % thick, 0-5 % camber.
SECTIONS = {"cusp": KarmanTrefftz(complex(-0.06, 0.02), 0.0), "thin": KarmanTrefftz(complex(-0.05, 0.0), 0.5),
            "issue": KarmanTrefftz(complex(-0.08, 0.05), 7.0), "thick": KarmanTrefftz(complex(-0.12, 0.10), 15.0)}
DECIMALS = (6, 8, 10, 12, 15)
COUNTS = (20, 100, 160, 200, 300, 2000)


def selig(tmp_path, x, y, decimals: int, name="s.dat"):
    """A Selig file (upper trailing edge -> leading edge -> lower trailing edge) at a precision."""
    lines = "".join(f"{a:.{decimals}f} {b:.{decimals}f}\n" for a, b in zip(x[::-1], y[::-1]))
    return write(tmp_path, name, "SECTION\n" + lines)


@pytest.mark.parametrize("section", list(SECTIONS))
def test_exact_sections_repanel_at_any_precision(section, tmp_path):
    """A 240-point exact section, written with 6-15 decimals, re-panels to 20-2000 panels without refusal."""
    x, y = SECTIONS[section].coordinates(239)
    for decimals in DECIMALS:
        path = selig(tmp_path, x, y, decimals)
        for n in COUNTS:
            af = Airfoil.from_file(path, n_panels=n)
            assert af.n_panels == n and (af.x[0], af.y[0]) == (af.x[-1], af.y[-1]) == (1.0, 0.0)


@pytest.mark.parametrize("points", [20, 41, 80])
def test_coarse_files_repanel_to_any_count(points, tmp_path):
    """Files of only 20-80 points re-panel to any count in [20, 2000]."""
    x, y = SECTIONS["issue"].coordinates(points - 1)
    path = selig(tmp_path, x, y, 8)
    for n in COUNTS:
        assert Airfoil.from_file(path, n_panels=n).n_panels == n


def test_blunt_trailing_edges_repanel(tmp_path):
    """A blunt (open) trailing edge keeps its gap through re-panelling at any precision."""
    base = Airfoil.naca("4415", 240, closed_te=False)
    for decimals in DECIMALS:
        path = selig(tmp_path, base.x, base.y, decimals)
        for n in COUNTS:
            af = Airfoil.from_file(path, n_panels=n)
            assert af.te_gap == pytest.approx(base.te_gap, rel=1e-3)


def test_lift_does_not_depend_on_the_files_precision(tmp_path):
    """CL at 200 panels from a file written with 6 or with 15 decimals agrees within 0.05 %."""
    x, y = SECTIONS["issue"].coordinates(239)
    cls = []
    for decimals in DECIMALS:
        af = Airfoil.from_file(selig(tmp_path, x, y, decimals), n_panels=200)
        cls.append(SteadyPanelSolver(af).polar([0.0, 4.0, 8.0])["cl"])
    cls = np.array(cls)
    assert np.max(np.abs(cls / cls[-1] - 1.0)) < 5e-4


def test_a_real_crossing_is_still_refused_by_line(tmp_path):
    """Points swapped in the data make the surfaces cross: refused, naming the lines."""
    x, y = SECTIONS["issue"].coordinates(99)
    x, y = x.copy(), y.copy()
    x[30], x[31], y[30], y[31] = x[31], x[30], y[31], y[30]  # a bow-tie on the lower surface
    path = selig(tmp_path, x, y, 10)
    with pytest.raises(AirfoilError, match=r"s\.dat: surfaces cross: the panel from line \d+ to line \d+"):
        Airfoil.from_file(path, n_panels=160)
