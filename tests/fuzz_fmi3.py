"""Drive random FMI 3.0 calls, legal and illegal, into our FMI 3.0 FMUs (run in a child process).

Usage: python -m tests.fuzz_fmi3 SEED CALLS UNZIPPED_FMU [UNZIPPED_FMU ...]

The FMI 3.0 twin of tests/fuzz_fmi.py (its argument pools, instances, states and blobs): every
entry point with random arguments, arrays read with right and wrong ``nValues``, structural
parameters set in and out of Configuration Mode, the types the FMUs have none of, NULL result
pointers of fmi3DoStep. Prints the same lines; the parent test checks that the process lived
and printed only FMI statuses.
"""
from __future__ import annotations

import ctypes as C
import math
import random
import sys
from collections import Counter
from pathlib import Path

from fmpy import read_model_description

from tests.fuzz_fmi import INTS, REALS, STATUS, STRINGS, VR, Fuzzer, main

INST = C.c_void_p
P = C.c_void_p
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
_LOG: list = []
_LOGGER = LOGGER(lambda env, status, category, message: _LOG.append(status))

GET_SET = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64", "Boolean",
           "String")
SIGNATURES = {
    "fmi3InstantiateCoSimulation": (INST, [C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool, C.c_bool, C.c_bool,
                                           P, C.c_size_t, P, LOGGER, P]),
    "fmi3InstantiateModelExchange": (INST, [C.c_char_p, C.c_char_p, C.c_char_p, C.c_bool, C.c_bool, P, LOGGER]),
    "fmi3FreeInstance": (None, [INST]),
    "fmi3SetDebugLogging": (STATUS, [INST, C.c_bool, C.c_size_t, P]),
    "fmi3EnterConfigurationMode": (STATUS, [INST]),
    "fmi3ExitConfigurationMode": (STATUS, [INST]),
    "fmi3EnterInitializationMode": (STATUS, [INST, C.c_bool, C.c_double, C.c_double, C.c_bool, C.c_double]),
    "fmi3ExitInitializationMode": (STATUS, [INST]),
    "fmi3EnterEventMode": (STATUS, [INST]),
    "fmi3EnterStepMode": (STATUS, [INST]),
    "fmi3Terminate": (STATUS, [INST]),
    "fmi3Reset": (STATUS, [INST]),
    "fmi3DoStep": (STATUS, [INST, C.c_double, C.c_double, C.c_bool, P, P, P, P]),
    "fmi3GetFMUState": (STATUS, [INST, P]),
    "fmi3SetFMUState": (STATUS, [INST, P]),
    "fmi3FreeFMUState": (STATUS, [INST, P]),
    "fmi3SerializedFMUStateSize": (STATUS, [INST, P, P]),
    "fmi3SerializeFMUState": (STATUS, [INST, P, P, C.c_size_t]),
    "fmi3DeserializeFMUState": (STATUS, [INST, P, C.c_size_t, P]),
    "fmi3GetBinary": (STATUS, [INST, P, C.c_size_t, P, P, C.c_size_t]),
    "fmi3GetClock": (STATUS, [INST, P, C.c_size_t, P]),
    "fmi3GetDirectionalDerivative": (STATUS, [INST, P, C.c_size_t, P, C.c_size_t, P, C.c_size_t, P, C.c_size_t]),
    "fmi3GetOutputDerivatives": (STATUS, [INST, P, C.c_size_t, P, P, C.c_size_t]),
    "fmi3GetNumberOfVariableDependencies": (STATUS, [INST, C.c_uint, P]),
    "fmi3UpdateDiscreteStates": (STATUS, [INST, P, P, P, P, P, P]),
    "fmi3SetTime": (STATUS, [INST, C.c_double]),
    **{f"fmi3{op}{t}": (STATUS, [INST, P, C.c_size_t, P, C.c_size_t]) for op in ("Get", "Set") for t in GET_SET},
}
CTYPES = {"Float32": C.c_float, "Float64": C.c_double, "Int8": C.c_int8, "UInt8": C.c_uint8, "Int16": C.c_int16,
          "UInt16": C.c_uint16, "Int32": C.c_int32, "UInt32": C.c_uint32, "Int64": C.c_int64, "UInt64": C.c_uint64,
          "Boolean": C.c_bool, "String": C.c_char_p}
HUGE_NVALUES = [0, 1, 2, 5, 99, 100, 101, 1023, 1024, 1025]


class Fuzzer3(Fuzzer):
    STATE_CALLS = {"get": "fmi3GetFMUState", "set": "fmi3SetFMUState", "free": "fmi3FreeFMUState",
                   "size": "fmi3SerializedFMUStateSize", "serialize": "fmi3SerializeFMUState",
                   "deserialize": "fmi3DeserializeFMUState"}

    def __init__(self, folder: Path, rng: random.Random, others: list):  # noqa: D107 - Fuzzer's
        self.md = read_model_description(str(folder))
        self.rng, self.others = rng, others
        binary = folder / "binaries" / "x86_64-linux" / f"{self.md.coSimulation.modelIdentifier}.so"
        self.lib = C.CDLL(str(binary))
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.lib, name)
            f.restype, f.argtypes = res, args
        self.resources = str(folder / "resources").encode() + b"/"
        self.by_type: dict[str, list[int]] = {}
        for v in self.md.modelVariables:
            self.by_type.setdefault(v.type, []).append(v.valueReference)
        self.sizes = {v.valueReference: int(math.prod(v.shape)) for v in self.md.modelVariables if v.shape}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.instances, self.freed, self.states, self.blobs = [], [], [], []
        self.statuses, self.bad = Counter(), []

    def instantiate(self):
        rng = self.rng
        token = self.md.guid.encode() if rng.random() < 0.9 else rng.choice([b"", b"{wrong}", None])
        name = b"fuzz" if rng.random() < 0.95 else rng.choice([b"", None])
        res = self.resources if rng.random() < 0.95 else rng.choice([None, b"/nonexistent/"])
        logger = _LOGGER if rng.random() < 0.97 else LOGGER()
        if rng.random() < 0.03:
            self.lib.fmi3InstantiateModelExchange(name, token, res, False, False, None, logger)
            return
        c = self.lib.fmi3InstantiateCoSimulation(name, token, res, False, False, rng.random() < 0.03, False, None,
                                                 0 if rng.random() < 0.97 else 2, None, logger, None)
        if c:
            self.instances.append(c)

    def n_values(self, vrs, n):
        """Mostly the right count (an array counts its elements), sometimes a wrong one."""
        right = sum(self.sizes.get(vrs[i], 1) for i in range(n)) if vrs is not None else n
        return right if self.rng.random() < 0.8 else self.rng.choice(HUGE_NVALUES)

    def values(self, type_, count, setting):
        if self.rng.random() < 0.05:
            return None
        ctype = CTYPES[type_]
        buf = (ctype * max(count, 1))()
        if setting:
            pool = REALS if type_ in ("Float32", "Float64") else STRINGS if type_ == "String" else INTS
            for i in range(max(count, 1)):
                x = self.rng.choice(pool)
                if type_ == "String":
                    buf[i] = x if self.rng.random() > 0.1 else None
                elif type_ == "Boolean":
                    buf[i] = bool(x)
                elif type_ in ("Float32", "Float64"):
                    buf[i] = x
                else:
                    bits = 8 * C.sizeof(ctype)
                    buf[i] = x % (1 << bits) if type_.startswith("U") else x
        return buf

    def legal(self, c):
        rng, lib = self.rng, self.lib
        self.record("reset", lib.fmi3Reset(c))
        if self.md.modelName == "Aerodynamics":
            self.record("config", lib.fmi3EnterConfigurationMode(c))
            n = rng.choice([16, 40, 64])
            vrs = (VR * 3)(self.vr["n_panels"], self.vr["n_nodes"], self.vr["wake_capacity"])
            vals = (C.c_uint64 * 3)(n, n + 1 if rng.random() < 0.9 else n, rng.choice([4, 50, 1024]))
            self.record("setUInt64", lib.fmi3SetUInt64(c, vrs, 3, vals, 3))
            self.record("exitConfig", lib.fmi3ExitConfigurationMode(c))
            self.sizes.update({self.vr["cp"]: n, self.vr["x_nodes"]: n + 1, self.vr["y_nodes"]: n + 1})
        self.record("enter", lib.fmi3EnterInitializationMode(c, False, 0.0, 0.0, False, 0.0))
        if self.md.modelName == "Aerodynamics":
            vrs = (VR * 3)(self.vr["u"], self.vr["w"], self.vr["delta"])
            self.record("setFloat64", lib.fmi3SetFloat64(c, vrs, 3, (C.c_double * 3)(30.0, 2.0, 0.05), 3))
        self.record("exit", lib.fmi3ExitInitializationMode(c))
        flags = [C.c_bool() for _ in range(3)] + [C.c_double()]
        for k in range(rng.choice([1, 3, 8])):
            self.record("doStep", lib.fmi3DoStep(c, 0.01 * k, 0.01, True, *map(C.byref, flags)))
            if flags[0].value or flags[2].value:
                self.bad.append("bad status: fmi3DoStep asked for events or returned early")

    def step(self):
        rng, lib = self.rng, self.lib
        if not self.instances or (len(self.instances) < 3 and rng.random() < 0.03):
            self.instantiate()
            return
        what = rng.choice(["enter", "exit", "config", "get", "get", "set", "set", "step", "step", "state",
                           "serialize", "misc", "terminate", "reset", "free", "logging", "legal", "legal"])
        c = self.comp()
        if what == "legal":  # a legal run from wherever the instance is, so deep states are reached
            self.legal(rng.choice(self.instances))
        elif what == "enter":
            self.record(what, lib.fmi3EnterInitializationMode(c, rng.random() < 0.5, rng.choice(REALS),
                                                             rng.choice([0.0, 0.0, *REALS]), rng.random() < 0.5,
                                                             rng.choice(REALS)))
        elif what == "exit":
            self.record(what, lib.fmi3ExitInitializationMode(c))
        elif what == "config":
            self.record(what, rng.choice([lib.fmi3EnterConfigurationMode, lib.fmi3ExitConfigurationMode,
                                          lib.fmi3EnterEventMode, lib.fmi3EnterStepMode])(c))
        elif what == "terminate":
            self.record(what, lib.fmi3Terminate(c))
        elif what == "reset":
            self.record(what, lib.fmi3Reset(c))
        elif what == "free":
            if c in self.instances and rng.random() < 0.3:
                lib.fmi3FreeInstance(c)
                self.instances.remove(c)
                self.freed.append(c)
                self.states = [(i, s) for i, s in self.states if i != c]
            elif c not in self.instances:
                lib.fmi3FreeInstance(c)  # freed, foreign or NULL: refused without being read
        elif what in ("get", "set"):
            type_ = rng.choice(["Float64", "Float64", "Float64", "Int32", "UInt64", "Boolean", "String",
                                rng.choice(GET_SET)])
            vrs, n = self.vrs(type_)
            count = self.n_values(vrs, n)
            values = self.values(type_, count, what == "set")
            name = f"fmi3{'Get' if what == 'get' else 'Set'}{type_}"
            self.record(name, getattr(lib, name)(c, vrs, n, values, count))
        elif what == "step":
            t = rng.choice([0.0, 0.01, 0.02, 1.0, math.nan, -1.0, 1e300])
            h = rng.choice([0.01, 0.01, 0.005, 0.02, 0.0, -0.01, math.nan, math.inf, 1e300, 1e-12])
            flags = [C.c_bool() for _ in range(3)] + [C.c_double()]
            refs = [C.byref(f) if rng.random() > 0.03 else None for f in flags]
            self.record(what, lib.fmi3DoStep(c, t, h, rng.random() < 0.5, *refs))
        elif what == "state":
            self.state_call(c)
        elif what == "serialize":
            self.serialize_call(c)
        elif what == "logging":
            n = rng.choice([0, 1, 3])
            cats = (C.c_char_p * max(n, 1))(*[rng.choice([b"logAll", None]) for _ in range(max(n, 1))])
            self.record(what, lib.fmi3SetDebugLogging(c, True, n, cats if rng.random() > 0.2 else None))
        else:
            vrs, n = self.vrs("Float64")
            buf = (C.c_double * max(n, 1))()
            out = C.c_size_t()
            self.record("misc", rng.choice([
                lambda: lib.fmi3GetDirectionalDerivative(c, vrs, n, vrs, n, buf, n, buf, n),
                lambda: lib.fmi3GetOutputDerivatives(c, vrs, n, None, buf, n),
                lambda: lib.fmi3GetBinary(c, vrs, n, None, None, n),
                lambda: lib.fmi3GetClock(c, vrs, n, None),
                lambda: lib.fmi3GetNumberOfVariableDependencies(c, rng.choice([0, 21, 10**6]), C.byref(out)),
                lambda: lib.fmi3UpdateDiscreteStates(c, None, None, None, None, None, None),
                lambda: lib.fmi3SetTime(c, 1.0)])())

    def close(self):
        for c in self.instances:
            self.lib.fmi3FreeInstance(c)


if __name__ == "__main__":
    main(sys.argv[1:], Fuzzer3, _LOG)
