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
- ``afc_prepare``: the wake's part of the step before the flow (``UnsteadyPanelSolver._advance_wake``:
  the free vortices' move, the last shed panel's vortex, the far wake's merging), and the
  arguments of the atan2 and log of the body's influence on the free vortices near it, which
  numpy then takes in bulk (its SIMD versions are 5-10x faster than the C library's scalar ones)
  for ``afc_flow`` to use; beyond four radii of the body ``afc_flow`` takes its influence from a
  multipole expansion (``afc_body_moments``, once per body) whose terms left out are below the
  rounding of the direct sum;
- ``afc_merge``: the far wake's two merging passes of a step that merges (``Wake.merge``; also
  :func:`merge`).

:class:`Workspace` calls the first two with a solver's buffers (see its methods for the layouts).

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
            "a_x a_y release vortex_x vortex_y vortex_g vortex_u vortex_v release_db release_ds_x release_ds_y "
            "merge merge_first merge_te_x merge_te_y "
            "pivot core tol max_iter vatistas free chord kink rate_memory significant merge_near merge_spacing "
            "merge_power merge_far").split()
SETTINGS = IN_NAMES[IN_NAMES.index("pivot"):]
HISTORY = (("motion", 6), ("motion_rate", 6), ("motion_accel", 6), ("rate_scale", 6), ("impulses_last", 12),
           ("impulses_before", 12), ("wake_change_last", 6))
RELEASE_NONE, RELEASE_VORTEX, RELEASE_PENDING = 0, 1, 2  # the input release: what the last shed panel becomes
OUT_NAMES = ("status iterations length ang ex ey mx my gamma g_shed gamma_w cl cd cm a_re a_im pi_re pi_im "
             "q_body gamma_body b_body p_body_re p_body_im p_wake_re p_wake_im g_wake shed_u shed_v disc "
             "smooth has_rate has_accel cl_far cd_far cm_far d_pi_re d_pi_im d_b change_a_re change_a_im change_db "
             "change_ds_re change_ds_im change_dg").split()
N_IN = len(IN_NAMES) + sum(size for _, size in HISTORY)
_IN_FORMAT = f"{N_IN}d"
N_OUT = len(OUT_NAMES)
N_MOTION = 18  # after the scalar outputs: the inputs' rates, the change of those, the rate scale
OK, NOT_CONVERGED, NO_KUTTA_ROOT, NO_MEMORY = 0, 1, 2, 3  # afc_flow's status
PREP_BLOCK = 7  # where the wake's block starts in afc_prepare's output: after the count and the change (6)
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
        lib.afc_body_size.restype = lib.afc_n_inputs.restype = lib.afc_prep_block.restype = ctypes.c_long
        history = [f"{name}:{size}" for name, size in HISTORY]
        if (lib.afc_in_names().decode().split() != IN_NAMES or lib.afc_out_names().decode().split() != OUT_NAMES
                or lib.afc_history().decode().split() != history or lib.afc_n_inputs() != N_IN
                or lib.afc_body_size() != ctypes.sizeof(_Body) or lib.afc_prep_block() != PREP_BLOCK):
            reason = f"{path}: its layout differs from {Path(__file__).name}'s"
            continue
        lib.afc_flow.restype = ctypes.c_int
        lib.afc_flow.argtypes = [ctypes.c_void_p] * 7
        lib.afc_prepare.restype = ctypes.c_long
        lib.afc_prepare.argtypes = [ctypes.c_void_p] * 7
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


def merge(wake, te, chord: float, settings, first: int) -> None:
    """Two merging passes over ``wake`` (a :class:`~airfoil_model.wake.Wake`, given the merged
    block), compiled, as a step's ``afc_prepare`` runs them: ``Wake.merge`` with offsets ``first``
    and 1 - ``first``; trailing edge ``te`` [m] (inertial), ``chord`` [m], ``settings`` a
    MergeSettings."""
    k = wake.size
    data = np.ascontiguousarray(wake.data, dtype=float)
    out, scratch = np.empty((7, k)), np.empty(7 * k)
    settings_ = np.array([*te, chord, settings.near, settings.spacing, settings.power, settings.far])
    m = _library()[0].afc_merge(k, data.ctypes.data, settings_.ctypes.data, first, scratch.ctypes.data,
                                out.ctypes.data)
    wake.data = out.ravel()[:7 * m].reshape(7, m).copy()


class Workspace:
    """The buffers afc_prepare and afc_flow read and write for one solver, kept between steps
    (their addresses taken once: a step asks numpy for no array's address)."""

    def __init__(self):
        self._lib = _library()[0]
        self.inputs = np.zeros(N_IN)
        self._inputs_at = self.inputs.ctypes.data
        self.block = self.out = self.terms = self.prep = np.zeros(0)
        self._block_at = self._out_at = self._terms_at = self._prep_at = 0
        self._body = self._view = None  # the last body seen and its view

    def _reserve(self, block: int, out: int, terms: int, prep: int) -> None:
        """Room in each buffer for the given number of values."""
        if block > self.block.size or out > self.out.size or terms > self.terms.size or prep > self.prep.size:
            for name, size in (("block", block), ("out", out), ("terms", terms), ("prep", prep)):
                if size > getattr(self, name).size:
                    buffer = np.empty(2 * size)
                    setattr(self, name, buffer)
                    setattr(self, f"_{name}_at", buffer.ctypes.data)

    def flow(self, body, inputs: tuple, parts: list, size: int, n_wake: int,
             free: bool) -> tuple[np.ndarray, np.ndarray]:
        """Run afc_prepare and afc_flow.

        Parameters
        ----------
        body : UnsteadyBody
            The body at t + dt.
        inputs : tuple of float
            The scalars named by ``IN_NAMES`` (SI units, radians; flags as 0/1), then the history
            (``HISTORY``).
        parts : list of ndarray
            The array inputs (``size`` values in all), in this order: the potentials of the last
            two instants [m^2/s] (n each); the wake's block at t (``Wake.data``, 7 n_wake); as
            flagged, the last step's midpoints x, y [m] (a moving flap, (2, n)), the gust on the
            panels (chord-frame components, n each) [m/s], and the gust's records: abscissae
            (increasing) [m] and values [m/s].
        n_wake : int
            Number of free vortices at t.
        free : bool
            Whether the vortices are free (the body's influence on them is then needed: its
            atan2 and log are taken by numpy, in bulk, for those near the body).

        Returns
        -------
        out : ndarray
            This workspace's output buffer (valid until the next call): ``N_OUT`` scalars named
            by ``OUT_NAMES`` (status, shed panel, body strength, pressure loads, impulses, the
            shed midpoint's velocity, whether the inputs were smooth, the far-field loads without
            a gust, the impulse rates, the free vorticity's change), the inputs' rates, the change
            of those per second and the rate scale (6 each), then sigma [m/s], qt [m/s], phi
            [m^2/s], cp [1], the body's sheet circulations g_b [m^2/s] and the inertial heights of
            its midpoints above the reference point zy [m] (n each), and (free wake) the wake's
            block at t + dt (``Wake.data``, 7 m: its velocities at t + dt, inertial, and the last
            ones as the previous).
        wake : ndarray
            A view of this workspace's buffer (valid until the next call): the wake's block at
            t + dt before its new velocities (7 m: the last shed panel's vortex added, merged
            ones taken out).
        """
        if body is not self._body:
            self._body, self._view = body, body_view(body)
        view, n, most = self._view, body.xm.size, n_wake + 1
        self._reserve(size, N_OUT + N_MOTION + 6 * n + 7 * most, most * (3 * n + 1), PREP_BLOCK + 7 * most)
        np.concatenate(parts, axis=None, out=self.block[:size])
        struct.pack_into(_IN_FORMAT, self.inputs, 0, *inputs)
        # The arguments' rows: cross, dot (n each per vortex) and r2 (n + 1), for up to `most` vortices.
        beta_at, log_r2_at = self._terms_at, self._terms_at + 16 * most * n
        near = self._lib.afc_prepare(view.address, self._inputs_at, self._block_at, self._prep_at, beta_at,
                                     beta_at + 8 * most * n, log_r2_at)
        if near < 0:
            raise MemoryError("the flow kernels could not allocate their scratch arrays")
        if near:  # the vortices near the body (the far ones: its multipole)
            terms = self.terms
            cross, dot = terms[:near * n], terms[most * n:(most + near) * n]
            r2 = terms[2 * most * n:2 * most * n + near * (n + 1)]
            np.arctan2(cross, dot, out=cross)
            np.log(r2, out=r2)
        self._lib.afc_flow(view.address, self._inputs_at, self._block_at, self._prep_at, beta_at if free else None,
                           log_r2_at if free else None, self._out_at)
        m = int(self.prep[0])
        return self.out, self.prep[PREP_BLOCK:PREP_BLOCK + 7 * m].reshape(7, m)
