"""The model core compiled (``airfoil_model/core/*.c``): its loader and its Python face.

The core is the one fast implementation of the physics: the library's compiled route
(:class:`~airfoil_model.panel_unsteady.UnsteadyPanelSolver` with ``kernels="compiled"`` runs a
:class:`Solver` of it) and the standalone FMUs' binaries are built from the same sources. The
numpy code of the library stays the readable reference; the tests hold the two together.

Where it comes from: the library is compiled when the project is installed (``setup.py``) and
when the FMUs are built (it travels inside the Python FMUs), by :mod:`airfoil_model.kernel_build`;
it is used only if it was compiled from exactly the sources in ``core/`` beside this module (the
digest it carries) and its structs have the layout declared here. Without it the solver runs its
numpy stages, with the same results to rounding. ``AFC_KERNELS=numpy`` in the environment makes
the numpy stages the solvers' default.
"""
from __future__ import annotations

import ctypes
import os
import struct
from pathlib import Path

import numpy as np

from .errors import AirfoilError
from .kernel_build import CORE, LIBRARY, source_digest

OK, DISCARD, ERROR, NO_MEMORY = 0, 1, 2, 3  # afc_status
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


class Airfoil_(ctypes.Structure):
    """afc_airfoil"""

    _fields_ = [("n", ctypes.c_long), ("x", _DOUBLE_P), ("y", _DOUBLE_P), ("name", ctypes.c_char * 256)]


class Message(ctypes.Structure):
    """afc_message"""

    _fields_ = [("text", ctypes.c_char * 2048)]


class Config(ctypes.Structure):
    """afc_solver_config (see afc_core.h for the fields' units)."""

    _fields_ = [("hinge_x", ctypes.c_double), ("x_ref", ctypes.c_double), ("chord", ctypes.c_double),
                ("rho", ctypes.c_double), ("impulsive", ctypes.c_int), ("free_wake", ctypes.c_int),
                ("core_radius", ctypes.c_double), ("vatistas", ctypes.c_int), ("tol", ctypes.c_double),
                ("max_iter", ctypes.c_long), ("merge", ctypes.c_int), ("merge_near", ctypes.c_double),
                ("merge_spacing", ctypes.c_double), ("merge_power", ctypes.c_double), ("merge_far", ctypes.c_double),
                ("merge_every", ctypes.c_long), ("cache_size", ctypes.c_long), ("extrapolated", ctypes.c_int)]


class Kinematics(ctypes.Structure):
    """afc_kinematics: u, w [m/s], q [rad/s], theta, delta [rad], w_gust [m/s]."""

    _fields_ = [(name, ctypes.c_double) for name in ("u", "w", "q", "theta", "delta", "w_gust")]


RESULT_NAMES = ("time", "cl", "cd", "cm", "cl_pressure", "cd_pressure", "cm_pressure", "alpha", "speed",
                "gamma_bound", "gamma_shed")


class Result(ctypes.Structure):
    """afc_step_result"""

    _fields_ = [(name, ctypes.c_double) for name in RESULT_NAMES] + [("iterations", ctypes.c_long),
                                                                      ("n_wake", ctypes.c_long)]


_RESULT = struct.Struct(f"@{len(RESULT_NAMES)}d2l")  # a Result's bytes (native layout), read in one call


if _RESULT.size != ctypes.sizeof(Result):  # pragma: no cover - a platform whose layout differs
    raise ImportError(f"afc_step_result: struct {_RESULT.size} bytes, ctypes {ctypes.sizeof(Result)}")


def _layout() -> str:
    return (f"airfoil={ctypes.sizeof(Airfoil_)} message={ctypes.sizeof(Message)} config={ctypes.sizeof(Config)} "
            f"kinematics={ctypes.sizeof(Kinematics)} result={ctypes.sizeof(Result)}")


def _candidates():
    """Where the library may be: beside this module (an installed package, an FMU); for the
    top-level package also in an installed distribution of the project (a checkout whose tests
    run on its sources). An FMU's vendored copy looks only beside itself: it is self-contained."""
    yield Path(__file__).with_name(LIBRARY)
    if __name__ == "airfoil_model.compiled":
        from importlib.metadata import distributions
        for dist in distributions(name="airfoil-cosim"):
            yield Path(dist.locate_file(f"airfoil_model/{LIBRARY}"))


def _declare(lib) -> None:
    vp, c_long, c_double = ctypes.c_void_p, ctypes.c_long, ctypes.c_double
    signatures = {
        "afc_airfoil_naca": ([ctypes.c_char_p, c_long, ctypes.c_int, vp, vp], ctypes.c_int),
        "afc_airfoil_file": ([ctypes.c_char_p, c_long, vp, vp], ctypes.c_int),
        "afc_airfoil_spec": ([ctypes.c_char_p, c_long, vp, vp], ctypes.c_int),
        "afc_airfoil_points": ([vp, vp, c_long, ctypes.c_char_p, ctypes.c_char_p, vp, c_long, vp, vp], ctypes.c_int),
        "afc_airfoil_deflect": ([vp, c_double, c_double, vp, vp, vp], ctypes.c_int),
        "afc_airfoil_free": ([vp], None),
        "afc_solver_new": ([vp, vp, vp, vp], ctypes.c_int),
        "afc_solver_free": ([vp], None),
        "afc_solver_initialize": ([vp, vp, vp, vp, vp], ctypes.c_int),
        "afc_solver_step": ([vp, c_double, vp, vp, vp], ctypes.c_int),
        "afc_solver_cp": ([vp, vp], _DOUBLE_P),
        "afc_solver_started": ([vp], ctypes.c_int),
        "afc_solver_time": ([vp], c_double),
        "afc_solver_total_circulation": ([vp], c_double),
        "afc_solver_wake_size": ([vp], c_long),
        "afc_solver_wake": ([vp, ctypes.c_int, vp, vp, vp, c_long], c_long),
        "afc_solver_body": ([vp, c_double, ctypes.c_char_p, vp, vp], _DOUBLE_P),
        "afc_solver_state_size": ([vp], ctypes.c_size_t),
        "afc_solver_save": ([vp, vp, ctypes.c_size_t], ctypes.c_int),
        "afc_solver_restore": ([vp, vp, ctypes.c_size_t, vp], ctypes.c_int),
        "afc_solver_config_default": ([vp], None),
        "afc_solver_cached_bodies": ([vp], c_long),
        "afc_solver_body_velocity": ([vp, c_double, vp, c_double, c_long, vp, vp, vp, vp, vp], ctypes.c_int),
        "afc_merge_block": ([c_long, vp, vp, c_double, vp, c_long], c_long),
        "afc_py_hypot": ([c_double, c_double], c_double),
        "afc_repr": ([c_double, ctypes.c_char_p], ctypes.c_char_p),
    }
    for name, (args, res) in signatures.items():
        fn = getattr(lib, name)
        fn.argtypes, fn.restype = args, res


def _load():
    """The library compiled from these very sources, or None (and why not)."""
    if not CORE.is_dir():
        return None, f"{CORE.name}/ is not beside {Path(__file__).name}"
    digest = source_digest().encode()
    reason = f"no {LIBRARY} compiled from this {CORE.name}/"
    for path in _candidates():
        if not path.is_file():
            continue
        try:
            lib = ctypes.CDLL(str(path))
            lib.afc_core_digest.restype = ctypes.c_char_p
        except (OSError, AttributeError) as exc:
            reason = f"{path}: {exc}"
            continue
        if lib.afc_core_digest() != digest:
            reason = f"{path} was compiled from another {CORE.name}/"
            continue
        text = ctypes.create_string_buffer(200)
        lib.afc_core_layout(text, ctypes.c_size_t(200))
        if text.value.decode() != _layout():
            reason = f"{path}: its structs ({text.value.decode()}) differ from {Path(__file__).name}'s ({_layout()})"
            continue
        _declare(lib)
        return lib, ""
    return None, reason


_LOADED: tuple | None = None  # (library or None, why not): loaded by the first user that asks


def library():
    """The loaded core, or None (see :func:`why_not`)."""
    global _LOADED
    if _LOADED is None:
        _LOADED = _load()
    return _LOADED[0]


def available() -> bool:
    """Whether the compiled core of these sources loaded (tried once, when first asked)."""
    return library() is not None


def why_not() -> str:
    """Why the compiled core is not available ("" when it is)."""
    library()
    return _LOADED[1]


def default_kernels() -> str:
    """The solvers' default: "compiled" where the core loads, unless ``AFC_KERNELS=numpy``."""
    return "compiled" if os.environ.get("AFC_KERNELS", "") != "numpy" and available() else "numpy"


def _raise(status: int, message: Message, discard=AirfoilError):
    text = message.text.decode("utf-8", "replace")
    if status == NO_MEMORY:
        raise MemoryError(text)
    raise (discard if status == DISCARD else AirfoilError)(text)


def _airfoil_arrays(a: Airfoil_) -> tuple[np.ndarray, np.ndarray]:
    return (np.ctypeslib.as_array(a.x, (a.n,)).copy(), np.ctypeslib.as_array(a.y, (a.n,)).copy())


def airfoil(spec: str, n_panels: int | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """The nodes (chord units, the library's order) and name of an airfoil made by the core from a
    NACA designation or a ``.dat`` path, as :meth:`Airfoil.from_spec <airfoil_model.geometry.Airfoil.from_spec>`
    makes it (the same checks and messages; AirfoilError on bad input)."""
    lib, a, msg = _need(), Airfoil_(), Message()
    status = lib.afc_airfoil_spec(os.fsencode(str(spec)), -1 if n_panels is None else int(n_panels),
                                  ctypes.byref(a), ctypes.byref(msg))
    if status:
        _raise(status, msg)
    try:
        x, y = _airfoil_arrays(a)
        return x, y, a.name.decode("utf-8", "replace")
    finally:
        lib.afc_airfoil_free(ctypes.byref(a))


def deflect(x, y, name: str, hinge_x: float, delta: float) -> tuple[np.ndarray, np.ndarray]:
    """The core's flap deflection of the nodes x, y (chord units) by delta [rad] about the hinge at
    hinge_x [1] (:func:`airfoil_model.flap.deflect`)."""
    lib, msg = _need(), Message()
    x, y = np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float)
    a = Airfoil_(x.size, x.ctypes.data_as(_DOUBLE_P), y.ctypes.data_as(_DOUBLE_P), name.encode()[:255])
    ox, oy = np.empty(x.size), np.empty(x.size)
    status = lib.afc_airfoil_deflect(ctypes.byref(a), float(hinge_x), float(delta), ox.ctypes.data, oy.ctypes.data,
                                     ctypes.byref(msg))
    if status:
        _raise(status, msg)
    return ox, oy


def py_hypot(x: float, y: float) -> float:
    """The core's Python-compatible hypot (its ``afc_py_hypot``)."""
    return _need().afc_py_hypot(x, y)


def merge(wake, te, chord: float, settings, first: int) -> None:
    """The core's two merging passes over ``wake`` (a :class:`~airfoil_model.wake.Wake`, given the
    merged block), as a step runs them: ``Wake.merge`` with offsets ``first`` and 1 - ``first``;
    trailing edge ``te`` [m] (inertial), ``chord`` [m], ``settings`` a MergeSettings."""
    rows = np.ascontiguousarray(wake.data, dtype=float).copy()
    te_ = np.array(te, dtype=float)
    s = np.array([settings.near, settings.spacing, settings.power, settings.far])
    m = _need().afc_merge_block(rows.shape[1], rows.ctypes.data, te_.ctypes.data, float(chord), s.ctypes.data,
                                int(first))
    wake.data = rows.ravel()[:7 * m].reshape(7, m).copy()


def _need():
    lib = library()
    if lib is None:
        raise AirfoilError(f"the compiled model core is not available ({why_not()})")
    return lib


class Solver:
    """An unsteady solver of the core (``afc_solver``): the compiled route of
    :class:`~airfoil_model.panel_unsteady.UnsteadyPanelSolver`, which documents the parameters.

    Parameters
    ----------
    x, y : ndarray
        The undeflected airfoil's nodes [chord units].
    name : str
        Its name (for messages).
    config : dict
        ``afc_solver_config`` fields (SI units, radians; see ``afc_core.h``).
    discard : type
        The exception raised for a step the solver cannot take (AFC_DISCARD).
    """

    def __init__(self, x, y, name: str, config: dict, discard=AirfoilError):
        self._lib = lib = _need()
        self._discard = discard
        self._x, self._y = np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float)
        a = Airfoil_(self._x.size, self._x.ctypes.data_as(_DOUBLE_P), self._y.ctypes.data_as(_DOUBLE_P),
                     name.encode()[:255])
        cfg = Config()
        lib.afc_solver_config_default(ctypes.byref(cfg))
        for key, value in config.items():
            setattr(cfg, key, value)
        self._msg = Message()
        handle = ctypes.c_void_p()
        status = lib.afc_solver_new(ctypes.byref(cfg), ctypes.byref(a), ctypes.byref(handle), ctypes.byref(self._msg))
        if status:
            _raise(status, self._msg)
        self._handle = handle
        self._k = Kinematics()
        self._r = Result()
        self._n_panels = self._x.size - 1
        self._cp_n = ctypes.c_long()
        # The hot path's pointers, taken once.
        self._k_at, self._r_at, self._msg_at = (ctypes.addressof(v) for v in (self._k, self._r, self._msg))
        self._step_fn, self._unpack = lib.afc_solver_step, _RESULT.unpack
        self._r_bytes = (ctypes.c_char * ctypes.sizeof(Result)).from_address(self._r_at)
        self._cp = None  # a view of the core's cp buffer (fixed once the solver exists)

    def __del__(self):
        handle = getattr(self, "_handle", None)
        if handle:
            self._lib.afc_solver_free(handle)
            self._handle = None

    def _kin(self, u, w, q, theta, delta, w_gust):
        k = self._k
        k.u, k.w, k.q, k.theta, k.delta, k.w_gust = u, w, q, theta, delta, w_gust

    def _result(self):
        """The last result: its scalars (RESULT_NAMES, iterations, n_wake) and cp [1]."""
        if self._cp is None:
            cp = self._lib.afc_solver_cp(self._handle, ctypes.byref(self._cp_n))
            self._cp = np.ctypeslib.as_array(cp, (self._n_panels,))
        return self._unpack(self._r_bytes), self._cp.copy()

    def initialize(self, u, w, q, theta, delta, w_gust):
        """The starting flow; None for an impulsive start, else (scalars, cp)."""
        self._kin(u, w, q, theta, delta, w_gust)
        has = ctypes.c_int()
        status = self._lib.afc_solver_initialize(self._handle, self._k_at, self._r_at, ctypes.byref(has), self._msg_at)
        if status:
            _raise(status, self._msg, self._discard)
        return self._result() if has.value else None

    def step(self, dt, u, w, q, theta, delta, w_gust):
        """One step to t + dt: (scalars, cp)."""
        k = self._k
        k.u, k.w, k.q, k.theta, k.delta, k.w_gust = u, w, q, theta, delta, w_gust
        status = self._step_fn(self._handle, dt, self._k_at, self._r_at, self._msg_at)
        if status:
            _raise(status, self._msg, self._discard)
        if self._cp is None:
            return self._result()
        return self._unpack(self._r_bytes), self._cp.copy()

    @property
    def started(self) -> bool:
        return bool(self._lib.afc_solver_started(self._handle))

    @property
    def time(self) -> float:
        return self._lib.afc_solver_time(self._handle)

    @property
    def total_circulation(self) -> float:
        return self._lib.afc_solver_total_circulation(self._handle)

    def wake(self, chord_frame: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        k = self._lib.afc_solver_wake_size(self._handle)
        x, y, g = np.empty(k), np.empty(k), np.empty(k)
        self._lib.afc_solver_wake(self._handle, int(chord_frame), x.ctypes.data, y.ctypes.data, g.ctypes.data, k)
        return x, y, g

    def body_array(self, delta: float, name: str) -> np.ndarray:
        """An array of the core's body at flap angle delta (x, y, xm, ym, a_t, vt, minv_vn, w_at,
        ray_us; metres), for the tests of the stages."""
        size = ctypes.c_long()
        p = self._lib.afc_solver_body(self._handle, float(delta), name.encode(), ctypes.byref(size),
                                      ctypes.byref(self._msg))
        if not p:
            _raise(ERROR, self._msg)
        return np.ctypeslib.as_array(p, (size.value,)).copy()

    @property
    def cached_bodies(self) -> int:
        """How many flap angles' bodies the core keeps."""
        return self._lib.afc_solver_cached_bodies(self._handle)

    def body_velocity(self, delta: float, sigma, gamma: float, px, py) -> tuple[np.ndarray, np.ndarray]:
        """The velocity [m/s] the body at flap angle delta [rad] with source strengths sigma [m/s]
        and vortex strength gamma [m/s] induces at chord-frame points (px, py) [m], as a step takes
        it at the free vortices: from its multipole far away, from its panels near it."""
        sigma = np.ascontiguousarray(sigma, dtype=float)
        px, py = (np.ascontiguousarray(p, dtype=float) for p in np.broadcast_arrays(px, py))
        u, v = np.empty(px.size), np.empty(px.size)
        status = self._lib.afc_solver_body_velocity(self._handle, float(delta), sigma.ctypes.data, float(gamma),
                                                    px.size, px.ctypes.data, py.ctypes.data, u.ctypes.data,
                                                    v.ctypes.data, ctypes.byref(self._msg))
        if status:
            _raise(status, self._msg)
        return u, v

    def save(self) -> bytes:
        """The evolving state as bytes (``afc_solver_save``)."""
        size = self._lib.afc_solver_state_size(self._handle)
        buf = ctypes.create_string_buffer(size)
        if self._lib.afc_solver_save(self._handle, buf, size):
            raise MemoryError("the solver's state could not be saved")
        return buf.raw

    def restore(self, data: bytes) -> None:
        """Restore :meth:`save`'s bytes; AirfoilError naming what is wrong (the state unchanged)."""
        if not isinstance(data, (bytes, bytearray)):
            raise AirfoilError(f"saved solver state: bytes expected, got {type(data).__name__}")
        status = self._lib.afc_solver_restore(self._handle, bytes(data), len(data), ctypes.byref(self._msg))
        if status:
            _raise(status, self._msg)
