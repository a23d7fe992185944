"""Serialized FMU states are data: a versioned, checksummed binary format read without running code."""
import struct
import zlib

import numpy as np
import pytest

from fmus.state_format import MAGIC, StateFormatError, dumps, loads
from tests.fmu_helpers import OpenFMU

GUID = "{00000000-1111-2222-3333-444444444444}"


def test_round_trip_is_exact():
    """Floats (NaN, -0.0, subnormals), ints, strings, bytes, nested lists, tuples, dicts and
    float/int/bool arrays of any shape come back bit for bit and of the same types."""
    value = {"f": [0.1, -0.0, 5e-324, float("nan"), 1e308], "i": -(2**63), "s": "αβ", "b": b"\x00\xff",
             "t": (1, (2.5, None)), "flag": True,
             "a": np.arange(12.0).reshape(3, 4) / 7, "q": np.array([-3, 2**40]), "m": np.array([True, False]),
             "e": np.zeros((0, 2))}
    back = loads(dumps(value, GUID), GUID)
    assert back.keys() == value.keys()
    assert struct.pack("<5d", *back["f"]) == struct.pack("<5d", *value["f"])
    assert back["i"] == value["i"] and back["s"] == value["s"] and back["b"] == value["b"]
    assert back["t"] == (1, (2.5, None)) and isinstance(back["t"], tuple) and back["flag"] is True
    for k in ("a", "q", "m", "e"):
        assert back[k].dtype == value[k].dtype and back[k].shape == value[k].shape
        assert back[k].tobytes() == value[k].tobytes()


@pytest.mark.parametrize("thing", [object(), {1: 2}, np.array(["text"]), lambda: 0])
def test_only_data_can_be_written(thing):
    """Objects, non-str keys, text arrays and functions are refused when writing."""
    with pytest.raises(StateFormatError):
        dumps({"x": thing}, GUID)


def _resealed(body: bytes) -> bytes:
    """A buffer with a valid checksum over an arbitrary body (what an attacker can make)."""
    return body + struct.pack("<I", zlib.crc32(body))


def _header(payload: bytes, guid=GUID) -> bytes:
    g = guid.encode()
    return MAGIC + struct.pack("<II", 1, len(g)) + g + struct.pack("<Q", len(payload)) + payload


@pytest.mark.parametrize("data, needle", [
    (b"", "not an airfoil-cosim FMU state"),
    (b"\x80\x04\x95pickle", "not an airfoil-cosim FMU state"),
    (_resealed(_header(b"N", guid="{another}")), "belongs to the FMU with GUID {another}"),
    (_resealed(MAGIC + struct.pack("<II", 9, 0) + struct.pack("<Q", 1) + b"N"), "format version 9"),
    (_resealed(_header(b"X")), "unknown value tag"),
    (_resealed(_header(b"L" + struct.pack("<I", 2**31))), "items announced"),
    (_resealed(_header(b"S" + struct.pack("<I", 2**31))), "truncated"),
    (_resealed(_header(b"Ad" + struct.pack("<BQQ", 2, 2**40, 2**40))), "truncated state: array"),
    (_resealed(_header(b"L\x01\x00\x00\x00" * 40 + b"N")), "nests deeper"),
    (_resealed(_header(b"NN")), "left over"),
    (_resealed(_header(b"M\x01\x00\x00\x00I" + b"\x00" * 8 + b"N")), "key of type int"),
])
def test_malformed_buffers_are_refused_with_a_reason(data, needle):
    """Each malformed buffer raises StateFormatError naming what is wrong."""
    with pytest.raises(StateFormatError, match=None) as info:
        loads(data, GUID)
    assert needle in str(info.value)


def test_truncation_and_any_flipped_bit_are_detected():
    """Every truncation and every single flipped bit of a real state is refused."""
    blob = dumps({"real": b"\x01" * 16, "x": np.arange(3.0)}, GUID)
    for n in range(len(blob)):
        with pytest.raises(StateFormatError):
            loads(blob[:n], GUID)
    for i in range(len(blob)):
        for bit in range(8):
            bad = bytearray(blob)
            bad[i] ^= 1 << bit
            with pytest.raises(StateFormatError):
                loads(bytes(bad), GUID)


def test_an_fmu_refuses_another_fmus_and_damaged_states(flavour_fmus):
    """Through FMI: the Aerodynamics state given to the Controller, a truncated and an altered
    state are fmi2Error with the reason logged; the intact one restores bit for bit."""
    from fmpy.fmi1 import FMICallException
    aero = OpenFMU(flavour_fmus["Aerodynamics"]).initialize(n_panels=40, u=10.0, w=0.5)
    ctrl = OpenFMU(flavour_fmus["Controller"], instance="ctrl").initialize()
    try:
        aero.fmu.doStep(0.0, 0.01)
        blob = aero.fmu.serializeFMUstate(aero.fmu.getFMUstate())
        for data, needle in [(blob, "belongs to the FMU with GUID"), (blob[:-9], "checksum"),
                             (blob[:40] + bytes([blob[40] ^ 4]) + blob[41:], "checksum")]:
            target = ctrl if needle.startswith("belongs") else aero
            with pytest.raises(FMICallException):
                target.fmu.deSerializeFMUstate(data)
            assert any(needle in m for m in target.errors()), target.errors()
            other = aero if target is ctrl else ctrl
            assert not any(needle in m for m in other.errors())  # each instance gets its own messages
        aero.fmu.doStep(0.01, 0.01)
        after = aero.get("CL", "CM", "Gamma")
        aero.fmu.setFMUstate(aero.fmu.deSerializeFMUstate(blob))
        aero.fmu.doStep(0.01, 0.01)
        assert aero.get("CL", "CM", "Gamma") == after
    finally:
        aero.close()
        ctrl.close()


def test_a_refused_state_leaves_the_state_given_untouched(flavour_fmus):
    """Deserializing damaged bytes into an existing FMU state is fmi2Error and that state still
    restores the instance bit for bit (a failed call loses nothing)."""
    import ctypes
    f = OpenFMU(flavour_fmus["BodyDynamics"], instance="untouched").initialize(CL=0.3)
    try:
        f.fmu.doStep(0.0, 0.01)
        state = f.fmu.getFMUstate()
        at_state = f.get("h", "theta")
        blob = f.fmu.serializeFMUstate(state)
        call = f.fmu.dll.fmi2DeSerializeFMUstate
        call.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_void_p)]
        call.restype = ctypes.c_int
        handle = ctypes.c_void_p(state.value if hasattr(state, "value") else state)
        assert call(f.fmu.component, blob[:-3], len(blob) - 3, ctypes.byref(handle)) == 3
        f.fmu.doStep(0.01, 0.01)
        f.fmu.setFMUstate(state)
        assert f.get("h", "theta") == at_state
    finally:
        f.close()
