"""The serialized FMU state: a versioned binary format that holds data only.

``fmi2SerializeFMUstate`` writes, and ``fmi2DeSerializeFMUstate`` reads,
these bytes (all integers little-endian)::

    magic   8 bytes   b"AFCSTATE"
    version u32       FORMAT_VERSION
    guid    u32 length + UTF-8   the GUID of the FMU that wrote it
    payload u64 length + tagged value (below)
    crc32   u32       zlib.crc32 of everything before it

A tagged value is one byte of type then its data: ``N`` None, ``T``/``F``
booleans, ``I`` int64, ``D`` float64 (IEEE bits, so a round trip is exact),
``S`` str (u32 length + UTF-8), ``B`` bytes (u32 length), ``L`` list and
``U`` tuple (u32 count + values), ``M`` dict with str keys (u32 count +
key/value pairs), ``A`` array (dtype code ``d`` float64, ``q`` int64 or
``?`` bool, u8 ndim, u64 dims, raw C-order data). Nothing else is written
and nothing else is read: no pickle, no code. Reading checks every length
against the buffer, the nesting depth, the checksum and the GUID, and
raises :class:`StateFormatError` naming what is wrong.
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

MAGIC = b"AFCSTATE"
FORMAT_VERSION = 1
MAX_DEPTH = 32  # nesting of lists/dicts; the states we write use 3
_DTYPES = {"d": np.dtype("<f8"), "q": np.dtype("<i8"), "?": np.dtype("?")}
_CODES = {np.dtype(np.float64): "d", np.dtype(np.int64): "q", np.dtype(np.bool_): "?"}


class StateFormatError(ValueError):
    """A serialized FMU state that is not a valid state of this FMU (message says why)."""


# ------------------------------------------------------------------ writing
def dumps(value, guid: str) -> bytes:
    """Serialize ``value`` (None, bool, int, float, str, bytes, list, tuple, dict with str
    keys, numpy arrays of float64/int64/bool) as a state of the FMU ``guid``."""
    parts: list[bytes] = []
    _put(value, parts, 0)
    payload = b"".join(parts)
    g = guid.encode()
    head = MAGIC + struct.pack("<II", FORMAT_VERSION, len(g)) + g + struct.pack("<Q", len(payload))
    body = head + payload
    return body + struct.pack("<I", zlib.crc32(body))


def _put(v, out: list, depth: int) -> None:
    if depth > MAX_DEPTH:
        raise StateFormatError(f"state nests deeper than {MAX_DEPTH} levels")
    if v is None:
        out.append(b"N")
    elif isinstance(v, (bool, np.bool_)):
        out.append(b"T" if v else b"F")
    elif isinstance(v, (int, np.integer)):
        out.append(b"I" + struct.pack("<q", int(v)))
    elif isinstance(v, (float, np.floating)):
        out.append(b"D" + struct.pack("<d", float(v)))
    elif isinstance(v, str):
        b = v.encode()
        out.append(b"S" + struct.pack("<I", len(b)) + b)
    elif isinstance(v, (bytes, bytearray, memoryview)):
        b = bytes(v)
        out.append(b"B" + struct.pack("<I", len(b)) + b)
    elif isinstance(v, (list, tuple)):
        out.append((b"L" if isinstance(v, list) else b"U") + struct.pack("<I", len(v)))
        for item in v:
            _put(item, out, depth + 1)
    elif isinstance(v, dict):
        out.append(b"M" + struct.pack("<I", len(v)))
        for k, item in v.items():
            if not isinstance(k, str):
                raise StateFormatError(f"state dict key {k!r} is not a str")
            _put(k, out, depth + 1)
            _put(item, out, depth + 1)
    elif isinstance(v, np.ndarray):
        code = _CODES.get(v.dtype)
        if code is None:
            raise StateFormatError(f"state array of dtype {v.dtype} cannot be serialized")
        data = np.ascontiguousarray(v, dtype=_DTYPES[code]).tobytes()
        out.append(b"A" + code.encode() + struct.pack("<B", v.ndim) +
                   struct.pack(f"<{v.ndim}Q", *v.shape) + data)
    else:
        raise StateFormatError(f"state value of type {type(v).__name__} cannot be serialized")


# ------------------------------------------------------------------ reading
def loads(data: bytes, guid: str):
    """The value serialized by :func:`dumps` for the FMU ``guid``.

    Raises
    ------
    StateFormatError
        Not this format, another version, another FMU's state, a truncated or
        altered buffer, or a malformed value.
    """
    data = bytes(data)
    n = len(data)
    if n < len(MAGIC) + 8 or data[:len(MAGIC)] != MAGIC:
        raise StateFormatError(f"not an airfoil-cosim FMU state ({n} bytes, no {MAGIC!r} header)")
    if n < len(MAGIC) + 8 + 12:
        raise StateFormatError(f"truncated state: {n} bytes")
    (crc,) = struct.unpack_from("<I", data, n - 4)
    if zlib.crc32(data[:n - 4]) != crc:
        raise StateFormatError(f"the state's checksum does not match: truncated or altered ({n} bytes)")
    r = _Reader(data, n - 4, len(MAGIC))
    version = r.u32()
    if version != FORMAT_VERSION:
        raise StateFormatError(f"state format version {version}; this FMU reads version {FORMAT_VERSION}")
    their = r.take(r.u32()).decode("utf-8", "replace")
    if their != guid:
        raise StateFormatError(f"the state belongs to the FMU with GUID {their}, not to this one ({guid})")
    length = r.u64()
    if length != r.end - r.pos:
        raise StateFormatError(f"payload length {length} does not match the {r.end - r.pos} bytes present")
    value = r.value(0)
    if r.pos != r.end:
        raise StateFormatError(f"{r.end - r.pos} bytes left over after the state")
    return value


class _Reader:
    __slots__ = ("data", "end", "pos")

    def __init__(self, data: bytes, end: int, pos: int):
        self.data, self.end, self.pos = data, end, pos

    def take(self, k: int) -> bytes:
        if k < 0 or self.pos + k > self.end:
            raise StateFormatError(f"truncated state: {k} bytes wanted at byte {self.pos} of {self.end}")
        out = self.data[self.pos:self.pos + k]
        self.pos += k
        return out

    def u32(self) -> int:
        return struct.unpack("<I", self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack("<Q", self.take(8))[0]

    def value(self, depth: int):
        if depth > MAX_DEPTH:
            raise StateFormatError(f"state nests deeper than {MAX_DEPTH} levels")
        at = self.pos
        tag = self.take(1)
        if tag == b"N":
            return None
        if tag in (b"T", b"F"):
            return tag == b"T"
        if tag == b"I":
            return struct.unpack("<q", self.take(8))[0]
        if tag == b"D":
            return struct.unpack("<d", self.take(8))[0]
        if tag == b"S":
            try:
                return self.take(self.u32()).decode()
            except UnicodeDecodeError:
                raise StateFormatError(f"invalid UTF-8 text at byte {at}") from None
        if tag == b"B":
            return self.take(self.u32())
        if tag in (b"L", b"U"):
            count = self.u32()
            if count > self.end - self.pos:  # every value takes at least one byte
                raise StateFormatError(f"truncated state: {count} items announced at byte {at}")
            items = [self.value(depth + 1) for _ in range(count)]
            return items if tag == b"L" else tuple(items)
        if tag == b"M":
            count = self.u32()
            if 2 * count > self.end - self.pos:
                raise StateFormatError(f"truncated state: {count} entries announced at byte {at}")
            out = {}
            for _ in range(count):
                key = self.value(depth + 1)
                if not isinstance(key, str):
                    raise StateFormatError(f"state dict key of type {type(key).__name__} at byte {at}")
                out[key] = self.value(depth + 1)
            return out
        if tag == b"A":
            code = self.take(1).decode("latin-1")
            dtype = _DTYPES.get(code)
            if dtype is None:
                raise StateFormatError(f"unknown array type code {code!r} at byte {at}")
            ndim = struct.unpack("<B", self.take(1))[0]
            shape = struct.unpack(f"<{ndim}Q", self.take(8 * ndim))
            count = 1
            for d in shape:
                count *= d
            if count * dtype.itemsize > self.end - self.pos:
                raise StateFormatError(f"truncated state: array of shape {shape} at byte {at}")
            raw = self.take(count * dtype.itemsize)
            return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()
        raise StateFormatError(f"unknown value tag {tag!r} at byte {at}")
