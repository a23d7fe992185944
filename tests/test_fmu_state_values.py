"""A serialized state is checked like the values a host sets: an altered value given a recomputed
checksum (a checksum is no seal) is refused with fmi2Error naming it, and the instance keeps its state."""
import math
import struct
import zlib

import pytest
from fmpy.fmi1 import FMICallException

from fmus import state_format
from tests.fmu_helpers import OpenFMU

# -- rewriting a state's values with a valid checksum (what anyone holding the bytes can do) -------

def _native_layout(md):
    """The value kinds of a standalone FMU's state in its order: (Integers and Booleans, Strings)."""
    ints = [v.name for v in md.modelVariables if v.type in ("Integer", "Boolean")]
    return ints, [v.name for v in md.modelVariables if v.type == "String"]


def rewrite_native(blob: bytes, md, changes: dict) -> bytes:
    """A standalone FMU's state ("AFCNATV1", fmus/native/native_backend.c) with ``changes`` (by
    variable name) applied and its checksum recomputed."""
    vr = {v.name: v.valueReference for v in md.modelVariables}
    glen = struct.unpack_from("<I", blob, 12)[0]
    head = 16 + glen + 8
    payload = bytearray(blob[head:-4])
    count = struct.unpack_from("<I", payload, 0)[0]
    reals = list(struct.unpack_from(f"<{count}d", payload, 4))
    ints, _ = _native_layout(md)
    at = 4 + 8 * count
    values = list(struct.unpack_from(f"<{len(ints)}q", payload, at))
    for name, value in changes.items():
        if md_type(md, name) == "Real":
            reals[vr[name]] = value
        else:
            values[ints.index(name)] = value
    payload[4:at] = struct.pack(f"<{count}d", *reals)
    payload[at:at + 8 * len(ints)] = struct.pack(f"<{len(ints)}q", *values)
    body = blob[:head - 8] + struct.pack("<q", len(payload)) + bytes(payload)
    return body + struct.pack("<I", zlib.crc32(body))


def rewrite_python(blob: bytes, md, changes: dict) -> bytes:
    """A Python FMU's state (fmus/state_format.py) with ``changes`` applied, its checksum recomputed."""
    state = state_format.loads(blob, md.guid)
    reals = list(struct.unpack(f"<{len(state['real']) // 8}d", state["real"]))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for name, value in changes.items():
        if md_type(md, name) == "Real":
            reals[vr[name]] = value
        else:
            state["other"][name] = value
    state["real"] = struct.pack(f"<{len(reals)}d", *reals)
    return state_format.dumps(state, md.guid)


def md_type(md, name):
    return next(v.type for v in md.modelVariables if v.name == name)


def rewrite(f: OpenFMU, blob: bytes, changes: dict) -> bytes:
    native = blob.startswith(b"AFCNATV1")
    return (rewrite_native if native else rewrite_python)(blob, f.md, changes)


# model, start values, outputs compared, the altered values, what the message names
CASES = [
    ("Aerodynamics", {"n_panels": 40, "u": 10.0, "w": 0.5}, ("CL", "Gamma"), {"shed_max_iter": 2**31 - 1},
     "the state's shed_max_iter = 2147483647 is outside [1, 10000]"),
    ("Aerodynamics", {"n_panels": 40, "u": 10.0, "w": 0.5}, ("CL", "Gamma"), {"n_panels": 2**32 + 40},
     "the state's n_panels = 4294967336 is outside [8, 2000]"),
    ("Aerodynamics", {"n_panels": 40, "u": 10.0, "w": 0.5}, ("CL", "Gamma"), {"shed_tol": 3e-309},
     "parameter shed_tol = 3e-309 is below its minimum 1e-15"),
    ("Aerodynamics", {"n_panels": 40, "u": 10.0, "w": 0.5}, ("CL", "Gamma"), {"u": math.inf},
     "the state's u = inf is not finite"),
    ("BodyDynamics", {"CL": 0.3}, ("h", "theta"), {"I": -1.0}, "body parameter inertia = -1.0 must be finite and > 0"),
    ("TypicalSection", {"L": 2.0, "alpha0": 0.01}, ("pitch", "plunge"), {"I": 0.0},
     "typical section I = 0.0 must be > 0"),
    ("Controller", {"mode": "pid", "theta": -0.01}, ("delta",), {"sample_time": math.nan},
     "the state's sample_time = nan is not finite"),
    ("Controller", {"mode": "pid", "theta": -0.01}, ("delta",), {"kp": -math.inf},
     "the state's kp = -inf is not finite"),
]


@pytest.mark.parametrize("model, start, outputs, changes, needle", CASES,
                         ids=[f"{c[0]}-{next(iter(c[3]))}" for c in CASES])
def test_an_altered_value_with_a_valid_checksum_is_refused(flavour_fmus, model, start, outputs, changes, needle):
    """Deserializing the altered state is fmi2Error with the reason (the same text in both
    flavours) logged; the instance then steps exactly as it would have without the attempt."""
    f = OpenFMU(flavour_fmus[model]).initialize(**start)
    twin = OpenFMU(flavour_fmus[model], instance="twin").initialize(**start)
    try:
        for g in (f, twin):
            g.fmu.doStep(0.0, 0.01)
        blob = f.fmu.serializeFMUstate(f.fmu.getFMUstate())
        bad = rewrite(f, blob, changes)
        assert bad != blob
        with pytest.raises(FMICallException):
            f.fmu.deSerializeFMUstate(bad)
        assert any(needle in m for m in f.errors()), f.errors()
        for g in (f, twin):
            g.fmu.doStep(0.01, 0.01)
        assert f.get(*outputs) == twin.get(*outputs)
    finally:
        f.close()
        twin.close()


def test_the_rewriter_itself_keeps_a_state_valid(flavour_fmus):
    """Control: a state rewritten with its own values deserializes and restores (so a refusal
    above is the value's, not the rewriting's)."""
    f = OpenFMU(flavour_fmus["BodyDynamics"]).initialize(CL=0.3)
    try:
        f.fmu.doStep(0.0, 0.01)
        blob = f.fmu.serializeFMUstate(f.fmu.getFMUstate())
        same = rewrite(f, blob, {"I": f.get("I")})
        assert same == blob
        moved = rewrite(f, blob, {"I": 5e4})  # another valid inertia: a state of another run
        f.fmu.setFMUstate(f.fmu.deSerializeFMUstate(moved))
        assert f.get("I") == 5e4
        f.fmu.doStep(0.01, 0.01)
    finally:
        f.close()


def test_a_state_with_other_parameters_rebuilds_its_model(flavour_fmus):
    """A state taken with other parameters (a 60-panel flow) set into an instance of 40 panels
    continues exactly as the instance it was taken from."""
    a = OpenFMU(flavour_fmus["Aerodynamics"], instance="a").initialize(n_panels=60, u=10.0, w=0.5)
    b = OpenFMU(flavour_fmus["Aerodynamics"], instance="b").initialize(n_panels=40, u=10.0, w=0.5)
    try:
        a.fmu.doStep(0.0, 0.01)
        blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
        assert b.get("n_panels") == 60
        for g in (a, b):
            g.fmu.doStep(0.01, 0.01)
        assert a.get("CL", "Gamma", "n_wake") == b.get("CL", "Gamma", "n_wake")
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("model, start, outputs", [
    ("Aerodynamics", {"n_panels": 40, "u": 10.0, "w": 0.5}, ("CL", "Gamma", "n_wake")),
    ("BodyDynamics", {"CL": 0.3}, ("h", "theta")),
])
def test_deserializing_a_state_does_not_apply_it(flavour_fmus, model, start, outputs):
    """fmi2DeSerializeFMUstate of a valid state of this instance's parameters only makes a state:
    the instance steps on exactly as its twin that never read it."""
    f = OpenFMU(flavour_fmus[model]).initialize(**start)
    twin = OpenFMU(flavour_fmus[model], instance="twin").initialize(**start)
    try:
        for g in (f, twin):
            g.fmu.doStep(0.0, 0.01)
        blob = f.fmu.serializeFMUstate(f.fmu.getFMUstate())
        for g in (f, twin):
            g.fmu.doStep(0.01, 0.01)
        f.fmu.deSerializeFMUstate(blob)
        for g in (f, twin):
            g.fmu.doStep(0.02, 0.01)
        assert f.get(*outputs) == twin.get(*outputs)
    finally:
        f.close()
        twin.close()
