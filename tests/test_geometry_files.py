"""Selig and Lednicer coordinate files: reading, ordering, normalising, re-panelling, bad input."""
import numpy as np
import pytest
from numpy.testing import assert_allclose

from airfoil_model import Airfoil, AirfoilError
from airfoil_model.naca import thickness
from tests.factories import lednicer_text, selig_text, write


@pytest.fixture
def naca0012():
    return Airfoil.naca("0012", n_panels=80)


def test_selig_round_trip(tmp_path, naca0012):
    """A Selig file (counter-clockwise) is reordered to the clockwise convention unchanged."""
    af = Airfoil.from_file(write(tmp_path, "a.dat", selig_text(naca0012)))
    assert af.name == "TEST AIRFOIL"
    assert_allclose(af.x, naca0012.x, atol=1e-9)
    assert_allclose(af.y, naca0012.y, atol=1e-9)


def test_lednicer_round_trip(tmp_path, naca0012):
    """A Lednicer file (two blocks from the leading edge) gives the same contour."""
    af = Airfoil.from_file(write(tmp_path, "a.dat", lednicer_text(naca0012)))
    assert_allclose(af.x, naca0012.x, atol=1e-9)
    assert_allclose(af.y, naca0012.y, atol=1e-9)


def test_clockwise_file_is_kept(tmp_path):
    """A file already in clockwise order reads the same as its Selig twin."""
    ref = Airfoil.naca("4415", 60)
    text = "cw\n" + "".join(f"{a:.12f} {b:.12f}\n" for a, b in zip(ref.x, ref.y))
    af = Airfoil.from_file(write(tmp_path, "cw.dat", text))
    assert_allclose(af.y, ref.y, atol=1e-10)


def test_chord_is_normalised(tmp_path):
    """Scaled, shifted and rotated coordinates are brought back to LE (0, 0), TE (1, 0)."""
    ref = Airfoil.naca("4415", 60)
    z = (ref.x + 1j * ref.y) * 2.5 * np.exp(1j * 0.3) + (3 - 1j)
    text = "moved\n" + "".join(f"{a:.14f} {b:.14f}\n" for a, b in zip(z.real[::-1], z.imag[::-1]))
    af = Airfoil.from_file(write(tmp_path, "m.dat", text))
    assert_allclose(af.x, ref.x, atol=1e-10)
    assert_allclose(af.y, ref.y, atol=1e-10)


def test_repanel_stays_on_the_surface(tmp_path):
    """Re-panelling a 61-point file to 150 panels keeps the nodes on the NACA 0012 shape."""
    coarse = Airfoil.naca("0012", 60, closed_te=True)
    af = Airfoil.from_file(write(tmp_path, "c.dat", selig_text(coarse)), n_panels=150)
    assert af.n_panels == 150
    inner = (af.x > 0.05) & (af.x < 0.95)
    assert_allclose(np.abs(af.y[inner]), thickness(af.x[inner], 0.12), atol=3e-4)
    ds = np.hypot(np.diff(af.x), np.diff(af.y))
    assert ds.max() < 0.05 and ds[0] < ds[40]


def test_name_defaults_to_file_stem(tmp_path, naca0012):
    """Without a title line, the file's stem names the airfoil."""
    body = selig_text(naca0012).split("\n", 1)[1]
    assert Airfoil.from_file(write(tmp_path, "mysection.dat", body)).name == "mysection"


# ---------------------------------------------------------------- bad input
def _lines(af):
    return [f"{a:.8f} {b:.8f}" for a, b in zip(af.x, af.y)]


def test_empty_file(tmp_path):
    """An empty file is named as empty."""
    with pytest.raises(AirfoilError, match=r"e\.dat: empty file"):
        Airfoil.from_file(write(tmp_path, "e.dat", "\n \n"))


def test_title_only(tmp_path):
    """A title with no coordinates is rejected."""
    with pytest.raises(AirfoilError, match="no coordinates"):
        Airfoil.from_file(write(tmp_path, "t.dat", "NACA 0012\n"))


def test_non_numeric_line_names_the_line(tmp_path, naca0012):
    """A non-numeric line is reported with its line number."""
    rows = _lines(naca0012)
    rows[10] = "0.5 abc"
    with pytest.raises(AirfoilError, match=r"n\.dat:12: non-numeric line '0\.5 abc'"):
        Airfoil.from_file(write(tmp_path, "n.dat", "title\n" + "\n".join(rows)))


def test_wrong_column_count(tmp_path, naca0012):
    """A line with three numbers is reported with its line number."""
    rows = _lines(naca0012)
    rows[3] += " 7"
    with pytest.raises(AirfoilError, match=r"w\.dat:5: expected two numbers"):
        Airfoil.from_file(write(tmp_path, "w.dat", "title\n" + "\n".join(rows)))


def test_too_few_points(tmp_path):
    """Four points are too few for a contour."""
    with pytest.raises(AirfoilError, match="too few points"):
        Airfoil.from_file(write(tmp_path, "f.dat", "1 0\n0.5 0.1\n0 0\n0.5 -0.1\n"))


def test_duplicate_consecutive_points(tmp_path, naca0012):
    """A repeated point names both lines."""
    rows = _lines(naca0012)
    rows.insert(20, rows[19])
    with pytest.raises(AirfoilError, match=r"line 22: duplicate consecutive point .* repeats line 21"):
        Airfoil.from_file(write(tmp_path, "d.dat", "title\n" + "\n".join(rows)))


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_non_finite_coordinate(tmp_path, naca0012, bad):
    """NaN and Inf coordinates are reported with their line."""
    rows = _lines(naca0012)
    rows[30] = f"0.4 {bad}"
    with pytest.raises(AirfoilError, match=r"line 32: coordinate is NaN or infinite"):
        Airfoil.from_file(write(tmp_path, "x.dat", "title\n" + "\n".join(rows)))


def test_zero_chord(tmp_path):
    """Points that all coincide have zero chord."""
    with pytest.raises(AirfoilError, match="zero chord"):
        Airfoil.from_file(write(tmp_path, "z.dat", "0.5 0.5\n" * 6))


def test_surfaces_that_cross(tmp_path):
    """A contour whose upper surface dips below the lower one is rejected."""
    af = Airfoil.naca("0012", 60)
    y = af.y.copy()
    upper = np.arange(af.le_index + 1, af.x.size - 1)
    y[upper] = np.where(af.x[upper] > 0.5, -2.0 * y[upper], y[upper])
    rows = [f"{a:.8f} {b:.8f}" for a, b in zip(af.x, y)]
    with pytest.raises(AirfoilError, match=r"surfaces cross: the panel from line \d+ to line \d+"):
        Airfoil.from_file(write(tmp_path, "c.dat", "title\n" + "\n".join(rows)))


def test_contour_that_does_not_close(tmp_path, naca0012):
    """Dropping the aft half of the lower surface leaves an open contour."""
    rows = _lines(naca0012)[20:]
    with pytest.raises(AirfoilError, match="does not close"):
        Airfoil.from_file(write(tmp_path, "o.dat", "title\n" + "\n".join(rows)))


def test_unreadable_file(tmp_path):
    """A missing file or a directory is reported with its path."""
    with pytest.raises(AirfoilError, match="missing.dat: cannot read"):
        Airfoil.from_file(tmp_path / "missing.dat")
    with pytest.raises(AirfoilError, match="cannot read"):
        Airfoil.from_file(tmp_path)


def test_lednicer_count_mismatch(tmp_path, naca0012):
    """A Lednicer header that announces the wrong number of points is reported."""
    text = lednicer_text(naca0012).replace(" 41.  41.", " 45.  41.")
    with pytest.raises(AirfoilError, match="Lednicer header announces 45 \\+ 41"):
        Airfoil.from_file(write(tmp_path, "l.dat", text))


def test_error_type_is_a_value_error():
    """AirfoilError is a ValueError, so generic handlers catch it."""
    assert issubclass(AirfoilError, ValueError)
