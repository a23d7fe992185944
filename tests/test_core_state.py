"""The core solver's saved state is data from outside: restoring it checks every field, and a state
that is not this solver's, or is damaged, is refused by name and changes nothing."""
import math
import struct

import numpy as np
import pytest

from airfoil_model import Airfoil, AirfoilError, UnsteadyPanelSolver, compiled

pytestmark = pytest.mark.skipif(not compiled.available(), reason=f"no compiled core: {compiled.why_not()}")


def flown(n=40, steps=30, gust=0.0):
    s = UnsteadyPanelSolver(Airfoil.naca("2412", n), kernels="compiled")
    for i in range(steps):
        th = 0.03 * math.sin(0.3 * i)
        s.step(0.01, 30 * math.cos(th), 30 * math.sin(th), 0.9 * math.cos(0.3 * i), th, 0.0, gust if i > 10 else 0.0)
    return s


def next_loads(s):
    r = s.step(0.01, 30.0, 1.0, 0.0, 0.02)
    return r.cl, r.cm, r.n_wake


def test_a_round_trip_continues_bit_for_bit():
    """Saved bytes restored into another solver of the same airfoil continue exactly as the original."""
    a, b = flown(gust=1.5), UnsteadyPanelSolver(Airfoil.naca("2412", 40), kernels="compiled")
    b.set_state(a.get_state())
    assert next_loads(a) == next_loads(b)


@pytest.mark.parametrize("damage, match", [
    (lambda d: d[:40], "truncated|do not fit"),
    (lambda d: d[:-3], "truncated|left over|do not fit|more than"),
    (lambda d: d + b"\0", "left over"),
    (lambda d: b"XFCSOLV1" + d[8:], "not a state of the unsteady solver"),
    (lambda d: d[:8] + struct.pack("<I", 7) + d[12:], "format version 7"),
    (lambda d: d[:12] + struct.pack("<I", 41) + d[16:], "41 panels, this solver has 40"),
    (lambda d: d[:16] + struct.pack("<I", 1 << 20) + d[20:], "unknown flags"),
    (lambda d: d[:20] + struct.pack("<I", 41) + d[24:], "41 midpoints over 1 panel level"),
    (lambda d: d[:28] + struct.pack("<d", math.nan) + d[36:], "time = nan is not finite"),
    (lambda d: d[:28 + 8 * 6] + struct.pack("<d", 1.0) + d[36 + 8 * 6:], "flap angle delta"),
    (lambda d: d[:28 + 8 * 10] + struct.pack("<d", -1.0) + d[36 + 8 * 10:], "last_dt = -1.0"),
], ids=["short", "end cut", "extra byte", "magic", "version", "panels", "flags", "midpoints", "NaN time", "delta",
        "last_dt"])
def test_damaged_states_are_refused_by_name_and_change_nothing(damage, match):
    """Truncated, extended or altered states are AirfoilError naming the field; the solver goes on
    from the state it had."""
    s, ref = flown(), flown()
    data = s.get_state()["core"]
    with pytest.raises(AirfoilError, match=match):
        s.set_state({"core": damage(data)})
    assert next_loads(s) == next_loads(ref)


def test_random_damage_never_crashes_and_never_half_restores():
    """Thousands of random byte changes: each is refused with a message, leaving the solver exactly
    as it was, or restores values that pass every check (a step from them runs; the FMU layer's
    checksum is what tells an altered state from a good one)."""
    s = flown()
    good = s.get_state()
    data = bytearray(good["core"])
    rng = np.random.default_rng(11)
    refused = 0
    for _ in range(3000):
        bad = bytearray(data)
        for _ in range(int(rng.integers(1, 4))):
            bad[int(rng.integers(0, len(bad)))] = int(rng.integers(0, 256))
        try:
            s.set_state({"core": bytes(bad)})
        except AirfoilError:
            refused += 1
            assert s.get_state() == good
            continue
        try:
            s.step(0.01, 30.0, 1.0, 0.0, 0.02)
        except AirfoilError:
            pass
        s.set_state(good)
    assert refused > 10


def test_another_solvers_state_is_refused():
    """A state of a solver with another panel count, and the numpy route's dict, are refused."""
    s = flown(n=40)
    with pytest.raises(AirfoilError, match="panels"):
        s.set_state(flown(n=60).get_state())
    with pytest.raises(AirfoilError, match="compiled route"):
        s.set_state(UnsteadyPanelSolver(Airfoil.naca("2412", 40), kernels="numpy").get_state())


def test_a_state_of_the_other_method_is_refused_by_name():
    """A state saved by the extrapolated method (three panel levels) is refused by a Hess–Smith solver of
    the same airfoil, and the reverse, naming the levels; each goes on from its own state."""
    def made(method):
        s = UnsteadyPanelSolver(Airfoil.naca("2412", 100), kernels="compiled", method=method)
        s.step(0.01, 30.0, 1.0, 0.0, 0.0)
        return s
    for method, other in (("extrapolated", "hess-smith"), ("hess-smith", "extrapolated")):
        s, twin = made(method), made(method)
        with pytest.raises(AirfoilError, match="midpoints over 1 panel level|midpoints over 3 panel level"):
            s.set_state(made(other).get_state())
        assert next_loads(s) == next_loads(twin)
