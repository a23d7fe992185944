"""The compiled flow of one unsteady step: the contract of ``flow_kernels.c`` and its loader.

The library's functions are pure functions of arrays (no state, nothing kept between calls):

- ``afc_flow``: given the body at t + dt (an :class:`~airfoil_model.unsteady_body.UnsteadyBody`),
  the step's inputs and pose, the wake, and the step's history (the last inputs and their rates,
  the potentials and impulses of the last two instants, the free vorticity's changes), what the
  numpy stages of :class:`~airfoil_model.panel_unsteady.UnsteadyPanelSolver` compute between
  moving the body and committing the state — the kink test of the inputs and the weights of
  d/dt, the shed panel, the surface velocity and potential, the pressure and its loads, the
  flow's impulses and their rates with the far-field loads in still air, and the velocities of
  the free vortices — with the same formulas, to rounding (the tests hold the two routes to 1e-12);
- ``afc_panel_arguments``: the arguments of the atan2 and log of the body's influence on the free
  vortices near it, which numpy then takes in bulk (its SIMD versions are 5-10x faster than the C
  library's scalar ones) for ``afc_flow`` to use; beyond four radii of the body ``afc_flow``
  takes its influence from a multipole expansion (``afc_body_moments``, once per body) whose
  terms left out are below the rounding of the direct sum;
- ``afc_advance``: the free vortices' move over a step (``Wake.advance``) and how it changed
  their impulses (``unsteady_loads.moved``);
- ``afc_merge``: the far wake's two merging passes of a step that merges (``Wake.merge``).

:class:`Workspace` calls them with a solver's buffers (see its methods for the layouts).

Where it comes from: the library is compiled when the project is installed (``setup.py``) and
when the FMUs are built (it travels inside them), by :mod:`airfoil_model.kernel_build`; it is
used only if it was compiled from exactly the ``flow_kernels.c`` beside this module (the digest
it carries), and without it the solver runs its numpy stages, with the same results.
``AFC_KERNELS=numpy`` in the environment makes the solvers' default the numpy stages.
"""
from __future__ import annotations

import ctypes
import os
import struct
import weakref
from pathlib import Path

import numpy as np

from .influence import panel_directions
from .kernel_build import LIBRARY, SOURCE, source_digest

# The scalar inputs and outputs of afc_flow, in order (the library's own lists must match): the
# step's values (x0, y0: the reference point, inertial; flags as 0/1), then the solver's settings
# (SETTINGS), then the step's history (HISTORY: name and length, the solver's state).
IN_NAMES = ("dt u w q x0 y0 theta delta w_gust g_c length0 ang0 n_wake flap gust_panels n_gust gust_before "
            "v_ref_x v_ref_y has_motion has_rate has_accel has_phi_prev smooth_last last_dt "
            "pivot core tol max_iter vatistas free chord kink rate_memory significant").split()
SETTINGS = IN_NAMES[IN_NAMES.index("pivot"):]
HISTORY = (("motion", 6), ("motion_rate", 6), ("motion_accel", 6), ("rate_scale", 6), ("impulses_last", 12),
           ("impulses_before", 12), ("wake_change_last", 6), ("wake_change", 6))
OUT_NAMES = ("status iterations length ang ex ey mx my gamma g_shed gamma_w cl cd cm a_re a_im pi_re pi_im "
             "q_body gamma_body b_body p_body_re p_body_im p_wake_re p_wake_im g_wake shed_u shed_v disc "
             "smooth has_rate has_accel cl_far cd_far cm_far d_pi_re d_pi_im d_b change_a_re change_a_im change_db "
             "change_ds_re change_ds_im change_dg").split()
N_IN = len(IN_NAMES) + sum(size for _, size in HISTORY)
_IN_FORMAT = f"{N_IN}d"
N_OUT = len(OUT_NAMES)
N_MOTION = 18  # after the scalar outputs: the inputs' rates, the change of those, the rate scale
OK, NOT_CONVERGED, NO_KUTTA_ROOT, NO_MEMORY = 0, 1, 2, 3  # afc_flow's status
# The body's arrays in afc_body's order (UnsteadyBody attributes; src_c, src_s: see BodyView).
_ARRAYS = ("x y xm ym nx ny cos_t sin_t length src_c src_s minv a_t vt minv_vn w_path w_at ell ray_us "
           "ray_vs_sum ray_x ray_y gl_w gl_t").split()
_SCALARS = "perimeter w_vt te_x te_y area xc yc j_c".split()


class _Body(ctypes.Structure):
    _fields_ = ([("n", ctypes.c_long), ("nr", ctypes.c_long), ("le", ctypes.c_long)]
                + [(name, ctypes.c_void_p) for name in _ARRAYS] + [(name, ctypes.c_double) for name in _SCALARS]
                + [("mp", ctypes.c_void_p)] + [(name, ctypes.c_double) for name in ("mp_x", "mp_y", "mp_radius")])


def _candidates():
    """Where the library may be: beside this module (an installed package, an FMU); for the
    top-level package also in an installed distribution of the project (a checkout whose tests
    run on its sources). An FMU's vendored copy looks only beside itself: it is self-contained."""
    yield Path(__file__).with_name(LIBRARY)
    if __name__ == "airfoil_model.flow_kernels":
        from importlib.metadata import distributions
        for dist in distributions(name="airfoil-cosim"):
            yield Path(dist.locate_file(f"airfoil_model/{LIBRARY}"))


def _load():
    """The library compiled from this very source, or None (and why not)."""
    if not SOURCE.is_file():
        return None, f"{SOURCE.name} is not beside {Path(__file__).name}"
    digest = source_digest().encode()
    reason = f"no {LIBRARY} compiled from this {SOURCE.name}"
    for path in _candidates():
        if not path.is_file():
            continue
        try:
            lib = ctypes.CDLL(str(path))
        except OSError as exc:
            reason = f"{path}: {exc}"
            continue
        lib.afc_source_digest.restype = ctypes.c_char_p
        if lib.afc_source_digest() != digest:
            reason = f"{path} was compiled from another {SOURCE.name}"
            continue
        for fn in (lib.afc_in_names, lib.afc_out_names, lib.afc_history):
            fn.restype = ctypes.c_char_p
        lib.afc_body_size.restype = lib.afc_n_inputs.restype = ctypes.c_long
        history = [f"{name}:{size}" for name, size in HISTORY]
        if (lib.afc_in_names().decode().split() != IN_NAMES or lib.afc_out_names().decode().split() != OUT_NAMES
                or lib.afc_history().decode().split() != history or lib.afc_n_inputs() != N_IN
                or lib.afc_body_size() != ctypes.sizeof(_Body)):
            reason = f"{path}: its layout differs from {Path(__file__).name}'s"
            continue
        lib.afc_flow.restype = ctypes.c_int
        lib.afc_flow.argtypes = [ctypes.c_void_p] * 6
        lib.afc_panel_arguments.restype = ctypes.c_long
        lib.afc_panel_arguments.argtypes = [ctypes.c_void_p] * 6
        lib.afc_advance.restype = None
        lib.afc_advance.argtypes = [ctypes.c_long, ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_double,
                                    ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        lib.afc_multipole_terms.restype = ctypes.c_long
        lib.afc_body_moments.restype = None
        lib.afc_body_moments.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        lib.afc_body_velocity.restype = None
        lib.afc_body_velocity.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_double, ctypes.c_long,
                                          ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
        lib.afc_merge.restype = ctypes.c_long
        lib.afc_merge.argtypes = [ctypes.c_long, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p,
                                  ctypes.c_void_p]
        return lib, ""
    return None, reason


_LOADED: tuple | None = None  # (library or None, why not): loaded by the first solver that asks


def _library():
    global _LOADED
    if _LOADED is None:
        _LOADED = _load()
    return _LOADED


def available() -> bool:
    """Whether the compiled library of this source loaded (tried once, when first asked)."""
    return _library()[0] is not None


def why_not() -> str:
    """Why the compiled library is not available ("" when it is)."""
    return _library()[1]


def default_kernels() -> str:
    """The solvers' default: "compiled" where the library loads, unless ``AFC_KERNELS=numpy``."""
    return "compiled" if os.environ.get("AFC_KERNELS", "") != "numpy" and available() else "numpy"


class BodyView:
    """One body's arrays as afc_flow reads them (kept alive here), built once per body."""

    def __init__(self, body):
        extra = dict(zip(("src_c", "src_s"), panel_directions(body.x, body.y)))
        self.arrays = {name: np.ascontiguousarray(extra[name] if name in extra else getattr(body, name), dtype=float)
                       for name in _ARRAYS}
        scalars = {"te_x": body.te[0], "te_y": body.te[1]}
        self.struct = _Body(body.xm.size, body.ray_x.size, body.le,
                            *(a.ctypes.data for a in self.arrays.values()),
                            *(float(scalars[k] if k in scalars else getattr(body, k)) for k in _SCALARS))
        self.address = ctypes.addressof(self.struct)
        # The panels' moments of the multipole that stands for them far away (afc_body_moments).
        lib = _library()[0]
        self.moments = np.empty(2 * lib.afc_multipole_terms() * (body.xm.size + 1))
        lib.afc_body_moments(self.address, self.moments.ctypes.data)


_VIEWS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def body_view(body) -> BodyView:
    """The (cached) view of an UnsteadyBody."""
    view = _VIEWS.get(body)
    if view is None:
        view = _VIEWS[body] = BodyView(body)
    return view


def body_velocity(body, sigma, gamma: float, px, py) -> tuple[np.ndarray, np.ndarray]:
    """The velocity [m/s] the body's panels (source strengths ``sigma`` [m/s], vortex strength
    ``gamma`` [m/s]) induce at chord-frame points (px, py) [m], as the compiled flow takes it at
    the free vortices: from the multipole beyond four radii of the body, from the panels nearer
    (``influence.panel_velocity``'s formulas)."""
    view = body_view(body)
    sigma = np.ascontiguousarray(sigma, dtype=float)
    px, py = (np.ascontiguousarray(p, dtype=float) for p in np.broadcast_arrays(px, py))
    u, v = np.empty(px.size), np.empty(px.size)
    _library()[0].afc_body_velocity(view.address, sigma.ctypes.data, gamma, px.size, px.ctypes.data, py.ctypes.data,
                                    u.ctypes.data, v.ctypes.data)
    return u, v


class Workspace:
    """The buffers afc_flow reads and writes for one solver, kept between steps (their addresses
    taken once: a step allocates nothing and asks numpy for no pointer but the wake's terms)."""

    def __init__(self):
        self._lib = _library()[0]
        self.inputs = np.zeros(N_IN)
        self._inputs_at = self.inputs.ctypes.data
        self.block = self.out = self.terms = np.zeros(0)
        self._block_at = self._out_at = self._terms_at = 0
        self._body = self._view = None  # the last body seen and its view
        self._change = np.zeros(3)  # afc_advance's change of the impulses ...
        self._change_at = self._change.ctypes.data
        self._vortex = np.zeros(5)  # ... and the vortex it appends
        self._vortex_at = self._vortex.ctypes.data
        self._merge_settings = np.zeros(7)  # afc_merge's settings
        self._merge_at = self._merge_settings.ctypes.data

    def advance(self, wake, dt: float, a: complex, vortex: tuple | None):
        """Move the free vortices of ``wake`` (a :class:`~airfoil_model.wake.Wake`, given the new
        block) over dt [s] (``Wake.advance``), then append ``vortex`` (x, y [m], g [m^2/s], u, v
        [m/s]) unless None (``Wake.add``), compiled. Returns the move's change of the angular
        impulse [m^4/s] and of the first moment [m^3/s] (complex) about a [m]
        (``unsteady_loads.moved``)."""
        k = wake.size
        m = k + (vortex is not None)
        self._reserve(0, 7 * m)
        if vortex is not None:
            self._vortex[:] = vortex
        self._lib.afc_advance(k, wake.data.ctypes.data if k else None, dt, a.real, a.imag,
                              self._vortex_at if vortex is not None else None, self._out_at, self._change_at)
        wake.data = self.out[:7 * m].reshape(7, m).copy()
        db, dsx, dsy = self._change.tolist()
        return db, complex(dsx, dsy)

    def merge(self, wake, te, chord: float, settings, first: int) -> None:
        """Two merging passes over ``wake`` (``Wake.merge`` with offsets ``first``, 1 - ``first``;
        trailing edge ``te`` [m], inertial; ``settings`` a MergeSettings), compiled."""
        k = wake.size
        self._reserve(7 * k, 0)
        self._merge_settings[:] = (*te, chord, settings.near, settings.spacing, settings.power, settings.far)
        out = np.empty((7, k))
        m = self._lib.afc_merge(k, wake.data.ctypes.data, self._merge_at, first, self._block_at, out.ctypes.data)
        if m < k:
            wake.data = out.ravel()[:7 * m].reshape(7, m)

    def _reserve(self, block: int, out: int) -> None:
        """Room for ``block`` inputs and ``out`` outputs."""
        if block <= self.block.size and out <= self.out.size:
            return
        if block > self.block.size:
            self.block = np.empty(2 * block)
            self._block_at = self.block.ctypes.data
        if out > self.out.size:
            self.out = np.empty(2 * out)
            self._out_at = self.out.ctypes.data

    def flow(self, body, inputs: tuple, parts: list, size: int, n_wake: int, free: bool) -> np.ndarray:
        """Run afc_flow.

        Parameters
        ----------
        body : UnsteadyBody
            The body at t + dt.
        inputs : tuple of float
            The scalars named by ``IN_NAMES`` (SI units, radians; flags as 0/1), then the history
            (``HISTORY``).
        parts : list of ndarray
            The array inputs (``size`` values in all), in this order: the potentials of the last two
            instants [m^2/s] (n each); the first five rows of the wake's block (``Wake.data``: x, y
            [m], circulations [m^2/s], the last velocities u, v [m/s], n_wake each); as
            flagged, the last step's midpoints x, y [m] (a moving flap, (2, n)), the gust on the
            panels (chord-frame components, n each) [m/s], and the gust's records: abscissae
            (increasing) [m] and values [m/s].
        n_wake : int
            Number of free vortices.
        free : bool
            Whether the vortices are free (the body's influence on them is then needed: its
            atan2 and log are taken by numpy, in bulk).

        Returns
        -------
        ndarray
            This workspace's output buffer (valid until the next call): ``N_OUT`` scalars named
            by ``OUT_NAMES`` (status, shed panel, body strength, pressure loads, impulses, the
            shed midpoint's velocity, whether the inputs were smooth, the far-field loads without
            a gust, the impulse rates, the free vorticity's change), the inputs' rates, the change
            of those per second and the rate scale (6 each), then sigma [m/s], qt [m/s], phi [m^2/s], cp [1], the
            body's sheet circulations g_b [m^2/s] and the inertial heights of its midpoints
            above the reference point zy [m] (n each), and (free wake) the wake's block at t + dt
            (``Wake.data``, 7 n_wake: its velocities at t + dt, inertial, and the last ones as the
            previous).
        """
        if body is not self._body:
            self._body, self._view = body, body_view(body)
        view = self._view
        self._reserve(size, N_OUT + N_MOTION + 6 * body.xm.size + 7 * n_wake)
        np.concatenate(parts, axis=None, out=self.block[:size])
        struct.pack_into(_IN_FORMAT, self.inputs, 0, *inputs)
        beta_at = log_r2_at = None
        if free and n_wake:
            n = body.xm.size
            size = n_wake * (3 * n + 1)
            if size > self.terms.size:
                self.terms = np.empty(2 * size)
                self._terms_at = self.terms.ctypes.data
            beta_at, log_r2_at = self._terms_at, self._terms_at + 8 * 2 * n_wake * n
            near = self._lib.afc_panel_arguments(view.address, self._inputs_at, self._block_at, beta_at,
                                                 beta_at + 8 * n_wake * n, log_r2_at)
            if near:  # the vortices near the body: rows of cross, dot and r2 (the far ones: its multipole)
                terms = self.terms
                cross, dot = terms[:near * n], terms[n_wake * n:(n_wake + near) * n]
                r2 = terms[2 * n_wake * n:2 * n_wake * n + near * (n + 1)]
                np.arctan2(cross, dot, out=cross)
                np.log(r2, out=r2)
        self._lib.afc_flow(view.address, self._inputs_at, self._block_at, beta_at, log_r2_at, self._out_at)
        return self.out
