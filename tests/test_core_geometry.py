"""The compiled core's geometry (core/geometry.c, flap.c) against the numpy library: the same nodes
and, for bad input, the same messages, on NACA sections, coordinate files of every shape and flap
deflections over the whole range."""
import math

import numpy as np
import pytest

from airfoil_model import Airfoil, AirfoilError, compiled
from tests.factories import lednicer_text, selig_text
from tests.reference.karman_trefftz import KarmanTrefftz

pytestmark = pytest.mark.skipif(not compiled.available(), reason=f"no compiled core: {compiled.why_not()}")


def both(spec, n_panels):
    """(numpy result or its message, core result or its message) for Airfoil.from_spec."""
    try:
        a = Airfoil.from_spec(spec, n_panels=n_panels)
        ref = (a.x, a.y, a.name)
    except AirfoilError as exc:
        ref = str(exc)
    try:
        got = compiled.airfoil(spec, n_panels)
    except AirfoilError as exc:
        got = str(exc)
    return ref, got


def assert_same(ref, got, tol=1e-15):
    if isinstance(ref, str) or isinstance(got, str):
        assert got == ref
        return
    np.testing.assert_allclose(got[0], ref[0], rtol=0, atol=tol)
    np.testing.assert_allclose(got[1], ref[1], rtol=0, atol=tol)
    assert got[2] == ref[2]


@pytest.mark.parametrize("spec", ["NACA4415", "0012", "naca 23012", "23112", "NACA0002", " NACA-2412 ", "44150",
                                  "00000", "NACA0000", "12345", "NACA 4415x", "", "x.txt"])
@pytest.mark.parametrize("n_panels", [8, 9, 100, 161, 2000])
def test_naca_sections_and_designations(spec, n_panels):
    """NACA 4- and 5-digit sections (reflexed too) have the library's nodes to 1e-15 chord, and bad
    designations its messages."""
    assert_same(*both(spec, n_panels))


def _rows(af):
    return [f"{a:.8f} {b:.8f}" for a, b in zip(af.x, af.y)]


def _files():
    """Coordinate files: well formed in every layout, and hostile (bytes)."""
    a, b = Airfoil.naca("0012", 80), Airfoil.naca("4415", 61)
    rows = _rows(a)
    body = lambda lines: ("title\n" + "\n".join(lines)).encode()
    files = {
        "selig": selig_text(a).encode(), "lednicer": lednicer_text(b).encode(),
        "crlf": selig_text(b).replace("\n", "\r\n").encode(), "cr": selig_text(b).replace("\n", "\r").encode(),
        "commas": selig_text(b).replace("  ", ",").encode(), "bom": b"\xef\xbb\xbf" + selig_text(b).encode(),
        "no_title": selig_text(b).split("\n", 1)[1].encode(),
        "spaces": ("  title  \n" + "\n".join("  " + r + "   \t" for r in rows)).encode(),
        "vertical_tab": ("title\x0b" + "\x0c".join(rows)).encode(),
        "nbsp": body([r.replace(" ", "\u00a0") for r in rows]),
        "underscores": body(["1_0.0e-1 0.0"] + rows[1:]),
        "non_numeric": body(rows[:10] + ["0.5 abc"] + rows[11:]),
        "long_line": body(rows[:10] + ["0.5 " + "x" * 100] + rows[11:]),
        "quotes": body(rows[:10] + ["it's \"q\" \\ \t tab"] + rows[11:]),
        "nul": body(rows[:10] + ["0.5\x00 0.1"] + rows[11:]),
        "bad_utf8": body(rows[:10])[:-1] + b"\n0.5 \xff\xfe\xc3 \xe2\x82 0.1\n" + "\n".join(rows[11:]).encode(),
        "unicode": body(rows[:10] + ["0.5 é€😀 \u200b \xa0x"] + rows[11:]),
        "double_underscore": body(rows[:5] + ["1__0 0.0"] + rows[6:]),
        "hex": body(rows[:5] + ["0x1p-1 0.0"] + rows[6:]),
        "three_numbers": body(rows[:3] + [rows[3] + " 7"] + rows[4:]),
        "too_few": b"1 0\n0.5 0.1\n0 0\n0.5 -0.1\n", "duplicate": body(rows[:20] + [rows[19]] + rows[20:]),
        "zero_chord": b"0.5 0.5\n" * 6, "open": body(rows[20:]), "empty": b"\n \n", "title_only": b"NACA 0012\n",
        "lednicer_count": lednicer_text(b).replace(" 31.  31.", " 35.  31.").encode(),
        "lednicer_inf": lednicer_text(b).replace(" 31.  31.", " inf  31.").encode(),
        "lednicer_huge": lednicer_text(b).replace(" 31.  31.", " 1e300  31.").encode(),
    }
    for bad in ("nan", "inf", "-inf", "Infinity", "+NaN"):
        files[f"non_finite_{bad}"] = body(rows[:30] + [f"0.4 {bad}"] + rows[31:])
    y = a.y.copy()
    upper = np.arange(a.le_index + 1, a.x.size - 1)
    y[upper] = np.where(a.x[upper] > 0.5, -2.0 * y[upper], y[upper])
    files["crossing"] = body([f"{p:.8f} {q:.8f}" for p, q in zip(a.x, y)])
    for te in (0.0, 5.0, 15.0):
        kt = KarmanTrefftz(mu=complex(-0.09, 0.05), te_angle_deg=te)
        for m in (20, 240):
            x, yy = kt.coordinates(m)
            for dec in (6, 15):
                files[f"kt{te:g}_{m}_{dec}"] = ("KT\n" + "".join(f"{p:.{dec}f} {q:.{dec}f}\n"
                                                                  for p, q in zip(x[::-1], yy[::-1]))).encode()
    return files


FILES = _files()


@pytest.mark.parametrize("name", sorted(FILES))
def test_coordinate_files_read_and_repanel_alike(tmp_path, name):
    """Every file reads to the library's nodes (kept, or re-panelled along the spline to 8-2000
    panels) within 1e-15 chord, or is refused with its message (file and line)."""
    path = tmp_path / f"{name}.dat"
    path.write_bytes(FILES[name])
    for n_panels in (None, 8, 100, 333, 2000):
        assert_same(*both(str(path), n_panels))


def test_unreadable_files(tmp_path):
    """A missing file and a directory are refused with the library's messages."""
    for path in (tmp_path / "missing.dat", tmp_path):
        ref, got = both(str(path), 100)
        assert isinstance(ref, str) and got == ref


@pytest.mark.parametrize("spec, n", [("4415", 100), ("0012", 60), ("23012", 200), ("0002", 640), ("4415", 16)])
def test_flap_deflections_are_the_libraries(spec, n):
    """The core's flap deflection equals the library's bit for bit over hinges 0.5-0.95 and
    deflections up to the limit, and refuses what the library refuses with its message."""
    a = Airfoil.naca(spec, n)
    for hinge in (0.5, 0.6, 0.75, 0.95, 0.3, 0.97, float("nan")):
        for delta in np.radians([-25, -10, -0.1, 1e-6, 5, 13.83, 25, 25.0000001, 30]):
            try:
                ref = a.deflected(hinge, delta)
            except AirfoilError as exc:
                ref = str(exc)
            try:
                got = compiled.deflect(a.x, a.y, a.name, hinge, delta)
            except AirfoilError as exc:
                got = str(exc)
            if isinstance(ref, str) or isinstance(got, str):
                assert got == ref, (hinge, math.degrees(delta))
            else:
                np.testing.assert_array_equal(got[0], ref.x)
                np.testing.assert_array_equal(got[1], ref.y)


def test_python_hypot_of_the_core():
    """The core's hypot is Python's math.hypot (correctly rounded) on random pairs and edge values."""
    rng = np.random.default_rng(7)
    xs = rng.uniform(-100, 100, 20000) * 10.0 ** rng.integers(-8, 8, 20000)
    ys = rng.uniform(-100, 100, 20000) * 10.0 ** rng.integers(-8, 8, 20000)
    pairs = list(zip(xs, ys)) + [(0.0, 0.0), (-0.0, 3.0), (1e-320, 1e-321), (1e308, 1e308), (3.0, 4.0)]
    assert all(compiled.py_hypot(x, y) == math.hypot(x, y) for x, y in pairs)
