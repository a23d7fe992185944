"""Drive random FMI 2.0 calls, legal and illegal, into our FMUs (run in a child process).

Usage: python -m tests.fuzz_fmi SEED CALLS UNZIPPED_FMU [UNZIPPED_FMU ...]

Each FMU is driven through ctypes with no checks of ours in between: random sequences of
every entry point with random arguments (unknown and huge value references, NULL arrays
and strings, NaN and negative times and steps, garbage, truncated and foreign FMU states,
freed and foreign instance pointers). Prints one line per FMU, "fmu MODEL calls N statuses
{status: count}", and "bad status S from CALL" for a status that is not an FMI one. The
parent test checks that the process lived and printed only FMI statuses.
"""
from __future__ import annotations

import ctypes as C
import math
import random
import sys
from collections import Counter
from pathlib import Path

from fmpy import read_model_description

from orchestrator.fmu import callbacks_for

STATUS = C.c_int
COMP = C.c_void_p
VR = C.c_uint
_LOG: list = []  # (status, message) of every FMU: the callbacks the master gives an FMU
CALLBACKS = callbacks_for(_LOG)

SIGNATURES = {
    "fmi2Instantiate": (COMP, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_void_p, C.c_int, C.c_int]),
    "fmi2FreeInstance": (None, [COMP]),
    "fmi2SetDebugLogging": (STATUS, [COMP, C.c_int, C.c_size_t, C.c_void_p]),
    "fmi2SetupExperiment": (STATUS, [COMP, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
    "fmi2EnterInitializationMode": (STATUS, [COMP]),
    "fmi2ExitInitializationMode": (STATUS, [COMP]),
    "fmi2Terminate": (STATUS, [COMP]),
    "fmi2Reset": (STATUS, [COMP]),
    "fmi2GetReal": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2SetReal": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2GetInteger": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2SetInteger": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2GetBoolean": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2SetBoolean": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2GetString": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2SetString": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2DoStep": (STATUS, [COMP, C.c_double, C.c_double, C.c_int]),
    "fmi2CancelStep": (STATUS, [COMP]),
    "fmi2GetFMUstate": (STATUS, [COMP, C.c_void_p]),
    "fmi2SetFMUstate": (STATUS, [COMP, C.c_void_p]),
    "fmi2FreeFMUstate": (STATUS, [COMP, C.c_void_p]),
    "fmi2SerializedFMUstateSize": (STATUS, [COMP, C.c_void_p, C.c_void_p]),
    "fmi2SerializeFMUstate": (STATUS, [COMP, C.c_void_p, C.c_void_p, C.c_size_t]),
    "fmi2DeSerializeFMUstate": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p]),
    "fmi2GetStatus": (STATUS, [COMP, C.c_int, C.c_void_p]),
    "fmi2GetRealStatus": (STATUS, [COMP, C.c_int, C.c_void_p]),
    "fmi2GetIntegerStatus": (STATUS, [COMP, C.c_int, C.c_void_p]),
    "fmi2GetBooleanStatus": (STATUS, [COMP, C.c_int, C.c_void_p]),
    "fmi2GetStringStatus": (STATUS, [COMP, C.c_int, C.c_void_p]),
    "fmi2GetDirectionalDerivative": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p, C.c_size_t,
                                              C.c_void_p, C.c_void_p]),
    "fmi2SetRealInputDerivatives": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p, C.c_void_p]),
    "fmi2GetRealOutputDerivatives": (STATUS, [COMP, C.c_void_p, C.c_size_t, C.c_void_p, C.c_void_p]),
}
HUGE_VRS = [2**31, 2**31 + 5, 2**32 - 1, 10**6, 9999]
REALS = [0.0, -0.0, 1.0, -1.0, 10.0, 55.7, 1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf, 0.01, 0.3]
INTS = [0, 1, -1, 8, 40, 100, 2000, 2001, 2**31 - 1, -2**31, 50]
STRINGS = [b"", b"NACA0012", b"NACA4415", b"garbage", b"pid", b"bangbang", b"altitude", b"impulsive",
           b"steady", b"free", b"prescribed", b"/nonexistent.dat", b"\xff\xfe", b"x" * 3000]


class Fuzzer:
    def __init__(self, folder: Path, rng: random.Random, others: list[Fuzzer]):
        self.md = read_model_description(str(folder))
        self.rng, self.others = rng, others
        binary = folder / "binaries" / "linux64" / f"{self.md.coSimulation.modelIdentifier}.so"
        self.lib = C.CDLL(str(binary))
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.lib, name)
            f.restype, f.argtypes = res, args
        self.resources = (folder / "resources").as_uri().encode()
        self.by_type: dict[str, list[int]] = {}
        for v in self.md.modelVariables:
            self.by_type.setdefault(v.type, []).append(v.valueReference)
        self.instances: list[int] = []  # live ones
        self.freed: list[int] = []
        self.states: list[tuple[int, int]] = []  # (instance, state)
        self.blobs: list[bytes] = []  # serialized states
        self.statuses = Counter()
        self.bad: list[str] = []

    # ---------------------------------------------------------- arguments
    def comp(self):
        r = self.rng.random()
        if self.instances and r < 0.85:
            return self.rng.choice(self.instances)
        if self.freed and r < 0.92:
            return self.rng.choice(self.freed)
        if r < 0.96:
            return None
        return self.rng.choice([0xDEADBEEF, 8, 2**40 + 16])

    def vrs(self, type_):
        n = self.rng.choice([0, 1, 1, 2, 3, 5])
        pool = self.by_type.get(type_, []) or [0]
        other = [vr for t, vrs in self.by_type.items() if t != type_ for vr in vrs]
        out = []
        for _ in range(n):
            r = self.rng.random()
            out.append(self.rng.choice(pool) if r < 0.75 else self.rng.choice(HUGE_VRS) if r < 0.88
                       else self.rng.choice(other or pool))
        if n and self.rng.random() < 0.05:
            return None, n  # NULL array with nvr > 0
        return (VR * n)(*out), n

    def state(self):
        r = self.rng.random()
        if self.states and r < 0.7:
            return self.rng.choice(self.states)[1]
        foreign = [s for o in self.others for _, s in o.states]
        if foreign and r < 0.8:
            return self.rng.choice(foreign)
        return self.rng.choice([None, 0xDEADBEEF, 16])

    def blob(self):
        r = self.rng.random()
        if self.blobs and r < 0.4:
            return self.rng.choice(self.blobs)
        if self.blobs and r < 0.6:
            b = self.rng.choice(self.blobs)
            return b[: self.rng.randrange(len(b))]
        if self.blobs and r < 0.75:
            b = bytearray(self.rng.choice(self.blobs))
            b[self.rng.randrange(len(b))] ^= 1 << self.rng.randrange(8)
            return bytes(b)
        foreign = [b for o in self.others for b in o.blobs]
        if foreign and r < 0.85:
            return self.rng.choice(foreign)
        return bytes(self.rng.randrange(256) for _ in range(self.rng.choice([0, 1, 7, 16, 100])))

    # --------------------------------------------------------------- calls
    def record(self, call, status):
        if status is None:
            return
        self.statuses[status] += 1
        if status not in (0, 1, 2, 3):
            self.bad.append(f"bad status {status} from {call}")

    def instantiate(self):
        rng = self.rng
        guid = self.md.guid.encode() if rng.random() < 0.9 else rng.choice([b"", b"{wrong}", None])
        name = b"fuzz" if rng.random() < 0.95 else rng.choice([b"", None])
        kind = 1 if rng.random() < 0.95 else rng.choice([0, 7])
        res = self.resources if rng.random() < 0.95 else rng.choice([None, b"file:///nonexistent"])
        cb = C.addressof(CALLBACKS) if rng.random() < 0.97 else None
        c = self.lib.fmi2Instantiate(name, kind, guid, res, cb, 0, 0)
        if c:
            self.instances.append(c)

    def step(self):
        rng, lib = self.rng, self.lib
        if not self.instances or (len(self.instances) < 3 and rng.random() < 0.03):
            self.instantiate()
            return
        what = rng.choice(["setup", "enter", "exit", "get", "set", "set", "step", "step", "step", "state",
                           "serialize", "status", "misc", "terminate", "reset", "free", "logging", "legal",
                           "legal"])
        c = self.comp()
        if what == "legal":  # a legal run from wherever the instance is, so deep states are reached
            c = rng.choice(self.instances)
            self.record("reset", lib.fmi2Reset(c))
            self.record("setup", lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0))
            self.record("enter", lib.fmi2EnterInitializationMode(c))
            if self.md.modelName == "Aerodynamics":
                vrs = {v.name: v.valueReference for v in self.md.modelVariables}
                n_panels = (VR * 1)(vrs["n_panels"])
                self.record("setInteger", lib.fmi2SetInteger(c, n_panels, 1, (C.c_int * 1)(rng.choice([16, 40]))))
            self.record("exit", lib.fmi2ExitInitializationMode(c))
            for k in range(rng.choice([1, 3, 8])):
                self.record("doStep", lib.fmi2DoStep(c, 0.01 * k, 0.01, 1))
        elif what == "setup":
            self.record(what, lib.fmi2SetupExperiment(c, rng.choice([0, 1]), rng.choice(REALS),
                                                      rng.choice([0.0, 0.0, *REALS]), rng.choice([0, 1]),
                                                      rng.choice(REALS)))
        elif what == "enter":
            self.record(what, lib.fmi2EnterInitializationMode(c))
        elif what == "exit":
            self.record(what, lib.fmi2ExitInitializationMode(c))
        elif what == "terminate":
            self.record(what, lib.fmi2Terminate(c))
        elif what == "reset":
            self.record(what, lib.fmi2Reset(c))
        elif what == "free":
            if c in self.instances and rng.random() < 0.3:
                lib.fmi2FreeInstance(c)
                self.instances.remove(c)
                self.freed.append(c)
                self.states = [(i, s) for i, s in self.states if i != c]
            elif c not in self.instances:
                lib.fmi2FreeInstance(c)  # freed, foreign or NULL: refused without being read
        elif what in ("get", "set"):
            type_ = rng.choice(["Real", "Real", "Integer", "Boolean", "String"])
            vrs, n = self.vrs(type_)
            name = f"fmi2{'Get' if what == 'get' else 'Set'}{type_}"
            if what == "get":
                ctype = {"Real": C.c_double, "Integer": C.c_int, "Boolean": C.c_int, "String": C.c_char_p}[type_]
                values = (ctype * max(n, 1))() if rng.random() > 0.05 else None
            elif type_ == "Real":
                values = (C.c_double * max(n, 1))(*[rng.choice(REALS) for _ in range(max(n, 1))])
            elif type_ in ("Integer", "Boolean"):
                values = (C.c_int * max(n, 1))(*[rng.choice(INTS) for _ in range(max(n, 1))])
            else:
                values = (C.c_char_p * max(n, 1))(*[rng.choice(STRINGS) if rng.random() > 0.1 else None
                                                    for _ in range(max(n, 1))])
            self.record(name, getattr(lib, name)(c, vrs, n, values))
        elif what == "step":
            t = rng.choice([0.0, 0.01, 0.02, 1.0, math.nan, -1.0, 1e300])
            h = rng.choice([0.01, 0.01, 0.005, 0.02, 0.0, -0.01, math.nan, math.inf, 1e300, 1e-12])
            self.record(what, lib.fmi2DoStep(c, t, h, rng.choice([0, 1])))
        elif what == "state":
            self.state_call(c)
        elif what == "serialize":
            self.serialize_call(c)
        elif what == "status":
            kind = rng.choice([0, 1, 2, 3, 4, 99])
            out = (C.c_double * 1)() if rng.random() > 0.1 else None
            name = rng.choice(["fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                               "fmi2GetBooleanStatus", "fmi2GetStringStatus"])
            self.record(name, getattr(lib, name)(c, kind, out))
        elif what == "logging":
            n = rng.choice([0, 1, 3])
            cats = (C.c_char_p * max(n, 1))(*[rng.choice([b"logAll", None]) for _ in range(max(n, 1))])
            self.record(what, lib.fmi2SetDebugLogging(c, 1, n, cats if rng.random() > 0.2 else None))
        else:
            vrs, n = self.vrs("Real")
            buf = (C.c_double * max(n, 1))()
            self.record("misc", rng.choice([
                lambda: lib.fmi2GetDirectionalDerivative(c, vrs, n, vrs, n, buf, buf),
                lambda: lib.fmi2SetRealInputDerivatives(c, vrs, n, None, buf),
                lambda: lib.fmi2GetRealOutputDerivatives(c, vrs, n, None, buf),
                lambda: lib.fmi2CancelStep(c)])())


    # FMU-state entry points by role (the FMI 3.0 driver names its own)
    STATE_CALLS = {"get": "fmi2GetFMUstate", "set": "fmi2SetFMUstate", "free": "fmi2FreeFMUstate",
                   "size": "fmi2SerializedFMUstateSize", "serialize": "fmi2SerializeFMUstate",
                   "deserialize": "fmi2DeSerializeFMUstate"}

    def state_call(self, c):
        """Get (new or into a given state), set or free an FMU state, of this instance or not."""
        rng, call = self.rng, {k: getattr(self.lib, v) for k, v in self.STATE_CALLS.items()}
        op = rng.choice(["get", "get", "set", "free"])
        if op == "get":
            ptr = C.c_void_p(None if rng.random() < 0.8 else self.state())
            status = call["get"](c, C.byref(ptr) if rng.random() > 0.05 else None)
            self.record("getFMUstate", status)
            if status == 0 and ptr.value and c in self.instances and (c, ptr.value) not in self.states:
                self.states.append((c, ptr.value))
        elif op == "set":
            self.record("setFMUstate", call["set"](c, self.state()))
        else:
            s = self.state()
            ptr = C.c_void_p(s)
            self.record("freeFMUstate", call["free"](c, C.byref(ptr)))
            if ptr.value is None:
                self.states = [(i, x) for i, x in self.states if x != s]

    def serialize_call(self, c):
        """Serialize a state (sometimes into too small a buffer), or deserialize a blob (saved,
        truncated, altered, foreign or garbage)."""
        rng, call = self.rng, {k: getattr(self.lib, v) for k, v in self.STATE_CALLS.items()}
        if rng.random() < 0.5:
            s, size = self.state(), C.c_size_t(0)
            status = call["size"](c, s, C.byref(size))
            self.record("serializedSize", status)
            if status == 0 and size.value < 10**8:
                n = size.value - (1 if rng.random() < 0.1 and size.value else 0)
                buf = (C.c_char * max(n, 1))()
                status = call["serialize"](c, s, buf, n)
                self.record("serialize", status)
                if status == 0:
                    self.blobs.append(bytes(buf[:n]))
        else:
            data = self.blob()
            ptr = C.c_void_p(None)
            status = call["deserialize"](c, data, len(data), C.byref(ptr))
            self.record("deserialize", status)
            if status == 0 and c in self.instances and ptr.value:
                self.states.append((c, ptr.value))

    def close(self):
        for c in self.instances:
            self.lib.fmi2FreeInstance(c)


def main(argv, kind=None, log=None):
    """Drive the FMUs in argv (SEED CALLS FOLDER...) with fuzzers of ``kind`` (default Fuzzer),
    counting the statuses logged into ``log`` (default this driver's)."""
    kind, log = kind or Fuzzer, _LOG if log is None else log
    seed, calls, folders = int(argv[0]), int(argv[1]), [Path(a) for a in argv[2:]]
    rng = random.Random(seed)
    fuzzers: list = []
    for folder in folders:
        fuzzers.append(kind(folder, rng, fuzzers))
    for f in fuzzers:
        f.others = [o for o in fuzzers if o is not f]
    for _ in range(calls):  # interleaved, so states and blobs of each FMU meet the others
        rng.choice(fuzzers).step()
    for f in fuzzers:
        print(f"fmu {f.md.modelName} calls {sum(f.statuses.values())} statuses {dict(sorted(f.statuses.items()))}")
        for line in f.bad:
            print(line)
        f.close()
    print(f"logged {dict(sorted(Counter(entry[0] if isinstance(entry, tuple) else entry for entry in log).items()))}")
    print("done", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
