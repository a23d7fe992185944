"""Unsteady Hess–Smith panel method with a shed wake panel and a free vortex wake.

The paper's section II.A, after Basu & Hancock (J. Fluid Mech. 87, 1978) and
Katz & Plotkin (2001, ch. 13). In the body (chord) frame, x aft, y up, metres:

- N constant-strength source panels and one uniform vortex strength gamma on
  the body, flow tangency at the panel midpoints with the body's own
  kinematic velocity (translation u, w, pitch rate q about the reference
  point, and the flap's motion when delta changes);
- a shed vortex panel at the trailing edge of uniform strength gamma_w, whose
  length and angle are iterated until they match the local velocity at its
  midpoint times dt (Basu & Hancock), with Kelvin's theorem
  gamma P + gamma_w Delta = (bound circulation of the previous step);
- the unsteady Kutta condition: equal pressure on the two trailing-edge
  panels from the unsteady Bernoulli equation, with dPhi/dt of the surface
  potential, a quadratic equation in gamma solved in closed form;
- the pressure p - p_inf = rho (abs(V_p)^2 - Q_t^2)/2 - rho dPhi/dt at every
  panel (V_p the panel's velocity, Q_t the tangential velocity relative to
  it, Phi the perturbation potential: integrated along the surface from the
  leading edge, whose own potential is integrated from upstream infinity):
  the pressure loads;
- the main loads CL, CD, CM from the rates of the flow's linear and angular
  impulses about the reference point (``unsteady_loads.Impulses``): the
  far-field loads, which in steady flow are the steady solver's
  Kutta–Joukowski lift and Blasius moment on the same panels;
- the previous shed panel becomes a point vortex at its midpoint; point
  vortices live in an inertial frame and move with the induced velocity
  (free wake, desingularised by a Lamb–Oseen or Vatistas core) or stay put
  (prescribed wake: convected with the free stream only).

Wake time integration: second-order Adams–Bashforth on the velocities of the
end of each step. It needs one evaluation of the wake's velocities per step
(the dominant cost, O(N_w^2 + N N_w)), where a second-order Runge–Kutta step
would need two, and it is second-order accurate, where Euler is first.

Far-wake vortices are merged (see :class:`airfoil_model.wake.MergeSettings`)
so that the cost per step stays bounded on long runs.

Two routes run a step: the numpy stages below, the readable reference, and the model core
compiled (``airfoil_model/core/solver.c`` through :mod:`airfoil_model.compiled`; the default where
it is installed), which runs the same stages with the same formulas and keeps the whole state in C
(the standalone FMUs run the same core). The compiled route takes the body's influence on far
vortices from its multipole expansion (exact to rounding) and solves with the LU factors of the
source matrix where the numpy route multiplies by its inverse.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from . import compiled
from .dynamics import RHO_SEA_LEVEL
from .errors import AirfoilError
from .flap import FlapCache
from .frames import Frame, air_velocity, inertial_velocity
from .geometry import Airfoil
from .gust import Gust
from .influence import panels_at_point, vortex_panel_at_points
from .panel_steady import kutta_system
from .unsteady_body import METHODS, UnsteadyBody, level_panels
from .unsteady_loads import (
    Impulses,
    WakeChange,
    at_rest,
    backward_difference,
    far_field_coefficients,
    moved,
    pressure_loads,
)
from .wake import MergeSettings, Wake, vortex_velocity, vortex_velocity_at


class ShedPanelConvergenceError(AirfoilError):
    """The shed wake panel's length and angle did not converge in the allowed iterations."""


@dataclass
class UnsteadyStep:
    """Result of one step.

    Attributes
    ----------
    time : float
        Time at the end of the step [s].
    cl, cd, cm : float
        Lift, drag and moment (about the reference point, nose up) coefficients from the rates
        of the flow's linear and angular impulses [1], on the airspeed of the reference point:
        the far-field loads, which in steady flow are the steady solver's Kutta–Joukowski lift
        and Blasius moment on the same panels (``cl_panels``, ``cm_panels``) and drag Q V.
    cl_pressure, cd_pressure, cm_pressure : float
        The same from the integrated unsteady Bernoulli pressure, each panel
        level's weighted (extrapolated in the panel count, as the steady
        solver's) [1].
    alpha : float
        Angle of attack atan2(w, u) [rad].
    speed : float
        Airspeed of the reference point [m/s].
    cp : ndarray
        Pressure coefficient at the given panels' midpoints [1].
    gamma_bound : float
        Bound circulation, clockwise positive [m^2/s]: the weighted sum of the
        panel levels' sheets (their gamma times their sheet's circulation).
    gamma_shed : float
        Circulation of the shed panel this step [m^2/s].
    iterations : int
        Shed-panel iterations used.
    n_wake : int
        Number of free wake vortices.
    x_nodes, y_nodes : ndarray or None
        With the solver's ``arrays``: the contour's nodes at the step's flap angle, chord frame
        (x aft of the leading edge, y up) [m], n + 1 of them.
    wake_x, wake_y, wake_gamma : ndarray or None
        With the solver's ``arrays``: the free wake vortices in the chord frame [m] and their
        clockwise circulations [m^2/s], in shedding order (``n_wake`` of them).
    """

    time: float
    cl: float
    cd: float
    cm: float
    cl_pressure: float
    cd_pressure: float
    cm_pressure: float
    alpha: float
    speed: float
    cp: np.ndarray
    gamma_bound: float
    gamma_shed: float
    iterations: int
    n_wake: int
    x_nodes: np.ndarray | None = None
    y_nodes: np.ndarray | None = None
    wake_x: np.ndarray | None = None
    wake_y: np.ndarray | None = None
    wake_gamma: np.ndarray | None = None


@dataclass
class _State:
    """Everything that evolves: saved and restored whole by get_state/set_state."""

    time: float = 0.0
    started: bool = False
    x_ref: tuple = (0.0, 0.0)  # inertial position [m]
    theta: float = 0.0
    v_ref: tuple = (0.0, 0.0)  # inertial velocity [m/s]
    delta: float = 0.0
    gamma_bound: float = 0.0
    gamma_total: float = 0.0
    pending: float = 0.0
    # The surface potential at the midpoints of every panel level, the given panels' first
    # (UnsteadyBody.mid_all's order) [m^2/s]: the levels' pressure and unsteady Kutta conditions.
    phi: np.ndarray | None = None
    phi_prev: np.ndarray | None = None  # the step before (BDF2); None: first order
    last_dt: float = 0.0
    motion: tuple | None = None  # the inputs (u, w, q, theta, delta, w_gust) of the last step
    motion_rate: tuple | None = None  # their rate over it; None: unknown (just started)
    motion_accel: tuple | None = None  # the change of that rate from the step before, per second
    rate_scale: tuple = (0.0,) * 6  # recent largest |rate|
    smooth: bool = False  # the last step's motion continued the one before smoothly
    mid: np.ndarray | None = None  # (2, M) chord-frame midpoints of the last step, every level's (UnsteadyBody.mid_all)
    shed_len: float = 0.0
    shed_hist: tuple | None = None
    shed_ang: float = 0.0
    shed_gamma: float = 0.0
    shed_mid: tuple = (0.0, 0.0)  # inertial
    shed_vel: tuple = (0.0, 0.0)  # inertial, induced
    has_shed: bool = False
    wake: Wake = field(default_factory=Wake)  # the free vortices (inertial)
    gust: Gust = field(default_factory=Gust)  # the vertical gust field met so far (inertial)
    # The impulses of the last two instants, the older first, and how the last step changed the
    # free vorticity, as plain floats (unsteady_loads.Impulses.to_list, WakeChange.to_list: the
    # compiled kernels' form).
    impulses: list = field(default_factory=list)
    wake_change: list = field(default_factory=lambda: [0.0] * 6)
    steps: int = 0
    merges: int = 0


class _Boundary(NamedTuple):
    """The known part of a step's boundary conditions, at the panel midpoints (chord frame)."""

    ku: np.ndarray  # velocity of the air relative to the surface, x and y [m/s]
    kv: np.ndarray
    kt: np.ndarray  # its tangential component [m/s]
    wt: np.ndarray  # tangential velocity induced by the free wake [m/s]
    b0: np.ndarray  # source strengths that cancel the normal part of both [m/s]
    dvp2: float  # |V_p|^2 at the last trailing-edge panel minus at the first [m^2/s^2]


# A step follows a kink in the motion (a start, a flap or gust step, a ramp that stops) when its
# inputs' rate changes by more than KINK times the recent largest rate (decaying by RATE_MEMORY
# per step) and so does the change itself (the inputs are not locally quadratic: the rate's
# change per second differs from the step before's, times dt) — both also by more than
# SIGNIFICANT of the airspeed (u, w, w_gust), of airspeed / chord (q) or of a radian (theta,
# delta) per step. A smooth motion passes at any step that samples it (a sine at 11 steps per
# cycle changes its rate by up to 0.55 and that change by up to 0.3 of its largest rate); rounding
# and the start of a smooth motion pass too.
KINK, RATE_MEMORY, SIGNIFICANT = 0.5, 0.98, 1e-4


def _motion_step(s: _State, new: tuple, dt: float, chord: float):
    """(smooth, rate, accel, scale): whether the inputs ``new`` continue the last steps smoothly,
    their rates over this step, the change of those rates per second, and the updated rate scale
    (tuples of six floats)."""
    if s.motion is None:
        return False, None, None, s.rate_scale
    rate = tuple([(a - b) / dt for a, b in zip(new, s.motion)])
    scale = tuple([max(abs(r), RATE_MEMORY * c) for r, c in zip(rate, s.rate_scale)])
    if s.motion_rate is None:
        return False, rate, None, scale
    speed = math.hypot(new[0], new[1])
    significant = (speed, speed, speed / chord, 1.0, 1.0, speed)
    before = s.motion_accel if s.motion_accel is not None else (0.0,) * 6
    accel, smooth = [], True
    for r, last, b, sc, sg in zip(rate, s.motion_rate, before, scale, significant):
        a = (r - last) / dt
        accel.append(a)
        if smooth:
            change = min(abs(r - last), abs(a - b) * dt)
            smooth = not (change > KINK * sc and change > SIGNIFICANT * sg / dt)
    return smooth, rate, tuple(accel), scale


class _PotentialRate(NamedTuple):
    """d/dt of the surface potential by backward differences, the same in the Kutta condition and
    in the pressure: second order where the motion is smooth; first order on the first step and
    on the steps whose three-point stencil spans a kink in the motion, where a second-order
    difference across the jump of the potential would ring (its impulse then falls in the steps
    where it happens)."""

    c_now: float  # weights of the new, last and second-to-last potentials [1/s]
    c_1: float
    c_0: float
    phi_1: np.ndarray  # the last and second-to-last potentials of every panel level [m^2/s]
    phi_0: np.ndarray
    rests: tuple  # per level: the old potentials' part of d(Phi_N - Phi_1)/dt [m^2/s^2]

    @classmethod
    def of(cls, s: _State, body, dt: float, smooth: bool) -> _PotentialRate:
        if s.phi_prev is None or not smooth:
            c_now, c_1, c_0 = 1.0 / dt, -1.0 / dt, 0.0
        else:
            c_now, c_1, c_0 = backward_difference(s.last_dt, dt)
        phi_1 = s.phi
        phi_0 = s.phi_prev if s.phi_prev is not None else s.phi
        rests = tuple(c_1 * (p1[-1] - p1[0]) + c_0 * (p0[-1] - p0[0])
                      for p1, p0 in zip(body.split(phi_1), body.split(phi_0)))
        return cls(c_now, c_1, c_0, phi_1, phi_0, rests)

    def of_values(self, now, last, before):
        """The same difference of any quantity from its values now, at the last and the
        second-to-last instants [its unit / s]."""
        return self.c_now * now + self.c_1 * last + self.c_0 * before


class _GustLoads(NamedTuple):
    """The gust's additions to the far-field loads, per unit density: force [m^3/s^2] (complex,
    inertial), counter-clockwise moment [m^4/s^2], and the air's velocity at the reference point
    [m/s] (complex), which the moment's carry-over takes relative to."""

    force: complex
    moment: float
    air: complex


_NO_GUST = _GustLoads(0j, 0.0, 0j)


class _Release(NamedTuple):
    """What the last shed panel becomes in a step (UnsteadyPanelSolver._release)."""

    a: complex  # the reference point at the step's start [m], about which the change is taken
    vortex: tuple | None  # the vortex to add: x, y [m], g [m^2/s], u, v [m/s]
    # With a vortex, its change of the angular impulse and of the first moment (db [m^4/s], ds
    # [m^3/s] complex); without one, the circulation that stays pending and where, (g [m^2/s],
    # z [m] complex), for WakeChange.with_vortex; None when nothing was shed.
    released: tuple | None
    # The far wake merges (due, and two vortices or more): the trailing edge at the step's start
    # [m], and the first pass's offset.
    merge_te: tuple | None
    merge_first: int


class _Shed(NamedTuple):
    """The converged shed panel and the body's strengths that go with it (chord frame)."""

    length: float  # [m]
    angle: float  # [rad] from the chord-frame x axis
    ex: float  # its far end [m]
    ey: float
    mx: float  # its midpoint [m]
    my: float
    sigma: np.ndarray | None  # source strengths [m/s] (the compiled route keeps them in a gust only)
    gamma: float  # body vortex strength [m/s]
    g_shed: float  # its circulation, clockwise [m^2/s]
    gamma_w: float  # its strength g_shed / length [m/s]
    s_t: np.ndarray | None  # tangential velocity it induces at the midpoints per unit strength [1]
    iterations: int
    levels: tuple = ()  # (sigma, gamma, s_t) of each panel level, the given panels' first
    g_bound: float = 0.0  # the bound circulation, the levels' weighted [m^2/s]


class _Flow(NamedTuple):
    """The flow at t + dt and its loads, by either route (the numpy stages or the compiled
    kernels): the shed panel with the body's strengths, the surface velocity and potential, the
    pressure and its loads, the impulses, (free wake) the velocities of the vortices and of the
    shed panel's midpoint (inertial, the gust's own velocity not included), the kink test of the
    inputs, and the rates of the impulses with the far-field loads they give in still air."""

    sh: _Shed
    qt: np.ndarray  # tangential velocity relative to the body [m/s]
    phi: np.ndarray  # surface potential of every panel level [m^2/s]
    cp: np.ndarray  # pressure coefficient on the given panels [1]
    pressure: tuple  # cl, cd, cm of the pressure, the panel levels' weighted [1]
    imp: list  # the impulses (Impulses.to_list)
    # per panel level: the body's equivalent sheet, circulation per panel [m^2/s], and the inertial
    # heights of the midpoints above the reference point [m]
    sheets: list
    wake_u: np.ndarray | None  # [m/s]
    wake_v: np.ndarray | None
    shed_vel: tuple  # [m/s]
    smooth: bool  # the inputs continued the last steps smoothly (_motion_step) ...
    motion_rate: tuple | None  # ... their rates, the change of those per second, the rate scale
    motion_accel: tuple | None
    rate_scale: tuple
    change: list  # how this step changed the free vorticity, the shed panel included (WakeChange.to_list)
    d_pi: complex  # the rates of the impulses (_impulse_rates) [m^3/s^2, m^4/s^2]
    d_b: float
    far: tuple  # cl, cd, cm from them, without a gust [1]


class UnsteadyPanelSolver:
    """Time-stepping unsteady Hess–Smith solver for arbitrary motion and flap deflection.

    Parameters
    ----------
    airfoil : Airfoil
        The undeflected airfoil (chord units).
    hinge_x : float
        Flap hinge chord fraction [1].
    x_ref : float
        Chord fraction [1] of the reference point: the point whose velocity
        (u, w) is given, about which q rotates and CM is reported.
    chord : float
        Chord [m].
    rho : float
        Air density [kg/m^3] (for dimensional loads; coefficients do not depend on it).
    start : {"steady", "impulsive"}
        "steady": the first step starts from the converged steady solution at
        the initial kinematics (constant conditions stay constant);
        "impulsive": the fluid is at rest before t = 0 (Wagner's problem).
    wake : {"free", "prescribed"}
        Free wake (vortices move with the induced velocity) or prescribed
        (they stay where they were shed, in still air).
    core_radius : float
        Vortex core radius as a chord fraction [1].
    core_model : {"lamb-oseen", "vatistas"}
        Desingularisation of the point vortices.
    tol : float
        Convergence tolerance of the shed panel's length (relative) and angle [rad].
    max_iter : int
        Iteration limit of the shed panel; beyond it ShedPanelConvergenceError.
    merge : MergeSettings, optional
        Far-wake merging (default: enabled, see MergeSettings).
    cache_size : int
        Flap angles whose geometry and factored matrices are kept (least
        recently used dropped first); a bang-bang controller needs 3, a
        continuous controller benefits little from more.
    method : {"extrapolated", "hess-smith"}
        The body's vortex sheet. "extrapolated" (the default): the sheet that vanishes at the
        trailing edge as a flat plate's loading, on the given panels and on them merged in pairs
        and in fours, each solved at every step with the same wake and shed panel (flow
        tangency and the unsteady Kutta condition on each, Kelvin's theorem on their
        combination), their singularities combined with the Richardson weights 8/3, -2, 1/3 of
        the steady solver's loads: steady flow then gives the steady solver's extrapolated
        ``cl`` and ``cm`` (below 64 panels, as there, the Hess–Smith sheet). "hess-smith": the
        paper's uniform sheet on the given panels (steady flow gives ``cl_panels``,
        ``cm_panels``), about 0.75 times the cost of a step.
    kernels : {"compiled", "numpy"}, optional
        How a step is computed: by the compiled model core (:mod:`airfoil_model.compiled`, the
        default where it is installed) or by the numpy stages (the reference; the default
        elsewhere). Both give the same results to rounding.
    arrays : bool, optional
        The step results carry the contour and the wake in the chord frame (``x_nodes``,
        ``y_nodes``, ``wake_x``, ``wake_y``, ``wake_gamma``; copies, the FMI 3.0 FMU's arrays).
        Default False: they are None, and a step costs nothing more.
    """

    def __init__(self, airfoil: Airfoil, hinge_x: float = 0.75, x_ref: float = 0.25,
                 chord: float = 1.0, rho: float = RHO_SEA_LEVEL, start: str = "steady",
                 wake: str = "free", core_radius: float = 0.02, core_model: str = "lamb-oseen",
                 tol: float = 1e-9, max_iter: int = 50, merge: MergeSettings | None = None,
                 cache_size: int = 32, kernels: str | None = None, method: str = "extrapolated",
                 arrays: bool = False):
        if not isinstance(airfoil, Airfoil):
            raise AirfoilError(f"UnsteadyPanelSolver needs an Airfoil, got {type(airfoil).__name__}")
        checks = {"chord": chord, "rho": rho, "core_radius": core_radius, "tol": tol}
        for name, value in checks.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise AirfoilError(f"UnsteadyPanelSolver {name} = {value!r} must be finite and > 0")
        if not (math.isfinite(x_ref)):
            raise AirfoilError(f"UnsteadyPanelSolver x_ref = {x_ref!r} must be finite")
        if start not in ("steady", "impulsive"):
            raise AirfoilError(f"start = {start!r}: expected 'steady' or 'impulsive'")
        if wake not in ("free", "prescribed"):
            raise AirfoilError(f"wake = {wake!r}: expected 'free' or 'prescribed'")
        if core_model not in ("lamb-oseen", "vatistas"):
            raise AirfoilError(f"core_model = {core_model!r}: expected 'lamb-oseen' or 'vatistas'")
        if int(max_iter) < 1:
            raise AirfoilError(f"max_iter = {max_iter!r} must be >= 1")
        if method not in METHODS:
            raise AirfoilError(f"method = {method!r}: expected one of {', '.join(map(repr, METHODS))}")
        self.method = method
        self.arrays = bool(arrays)
        kernels = compiled.default_kernels() if kernels is None else kernels
        if kernels not in ("compiled", "numpy"):
            raise AirfoilError(f"kernels = {kernels!r}: expected 'compiled' or 'numpy'")
        if kernels == "compiled" and not compiled.available():
            raise AirfoilError(f"kernels = 'compiled': the compiled model core is not available "
                               f"({compiled.why_not()})")
        self.kernels = kernels
        self.cache_size = int(cache_size)
        self.airfoil = airfoil.base or airfoil
        self.hinge_x = float(hinge_x)
        self.x_ref = float(x_ref)
        self.chord = float(chord)
        self.rho = float(rho)
        self.start = start
        self.wake_model = wake
        self.core = float(core_radius) * self.chord
        self.core_model = core_model
        self.tol = float(tol)
        self.max_iter = int(max_iter)
        self.merge = merge if merge is not None else MergeSettings()
        self._bodies = FlapCache(self.airfoil, self.hinge_x, lambda shape: UnsteadyBody(shape, self.chord, method),
                                 cache_size)
        self._pivot = self.x_ref * self.chord  # chord-frame abscissa of the reference point [m]
        m = self.merge
        self._s = _State()
        self.last: UnsteadyStep | None = None
        self._core = None if kernels == "numpy" else compiled.Solver(
            self.airfoil.x, self.airfoil.y, self.airfoil.name, dict(
                hinge_x=self.hinge_x, x_ref=self.x_ref, chord=self.chord, rho=self.rho,
                impulsive=start == "impulsive", free_wake=wake == "free", core_radius=float(core_radius),
                vatistas=core_model == "vatistas", tol=self.tol, max_iter=self.max_iter, merge=m.enabled,
                merge_near=m.near, merge_spacing=m.spacing, merge_power=m.power, merge_far=m.far,
                merge_every=int(m.every), cache_size=self.cache_size, extrapolated=method == "extrapolated"),
            ShedPanelConvergenceError)

    def _core_step(self, values) -> UnsteadyStep:
        """The UnsteadyStep of the core's result (its scalars and cp)."""
        (t, cl, cd, cm, clp, cdp, cmp, alpha, speed, gb, gs, it, nw), cp = values
        return UnsteadyStep(t, cl, cd, cm, clp, cdp, cmp, alpha, speed, cp, gb, gs, it, nw)

    # ----------------------------------------------------------------- geometry
    def body(self, delta: float) -> UnsteadyBody:
        """Panel geometry and factored matrices at flap angle delta [rad] (cached)."""
        return self._bodies(delta)

    def _frame(self) -> Frame:
        """The chord frame at the current pose."""
        s = self._s
        return Frame(s.x_ref[0], s.x_ref[1], s.theta, self._pivot)

    def _air(self, px, py, kinematics):
        """Velocity of the air relative to the rigid chord frame at chord-frame points [m/s]."""
        return air_velocity(px, py, *kinematics, self._pivot)

    def _gust(self, px, py):
        """The gust's velocity at chord-frame points, in chord-frame components [m/s]."""
        frame = self._frame()
        return _gust_in_chord_frame(frame, self._s.gust.at(frame.to_inertial(px, py)[0]))

    def _gust_on_panels(self, body):
        """The gust's mean velocity over each panel, in chord-frame components [m/s]."""
        frame = self._frame()
        xn = frame.to_inertial(body.x, body.y)[0]
        return _gust_in_chord_frame(frame, self._s.gust.mean_over(xn[:-1], xn[1:]))

    # ------------------------------------------------------------------ steps
    def initialize(self, u: float, w: float, q: float = 0.0, theta: float = 0.0,
                   delta: float = 0.0, w_gust: float = 0.0) -> UnsteadyStep | None:
        """Set the kinematics at t = 0 and the starting flow.

        Parameters
        ----------
        u, w : float
            Body-axis velocity of the reference point [m/s] (x forward, z down).
        q : float
            Pitch rate [rad/s].
        theta : float
            Pitch angle [rad].
        delta : float
            Flap angle [rad].
        w_gust : float
            Upward velocity of the air [m/s], here everywhere (a steady start inside a gust).

        Returns
        -------
        UnsteadyStep or None
            The loads at t = 0 of the steady start; None for an impulsive start
            (the fluid at rest has no loads).
        """
        _check_inputs(u, w, q, theta, delta, w_gust)
        if self._core is not None:
            values = self._core.initialize(float(u), float(w), float(q), float(theta), float(delta), float(w_gust))
            self.last = None if values is None else self._with_arrays(self._core_step(values), delta)
            return self.last
        s = self._s = _State()
        s.theta = float(theta)
        s.v_ref = tuple(float(v) for v in inertial_velocity(u, w, theta))
        s.delta = float(delta)
        body = self.body(delta)
        s.mid = body.mid_all
        s.started = True
        s.gust.uniform(self._frame().to_inertial(body.x[body.le], body.y[body.le])[0], float(w_gust))
        if self.start == "impulsive":  # the fluid starts with the first step: a kink
            s.phi = np.zeros(body.mid_all.shape[1])
            s.gamma_bound = 0.0
            s.gamma_total = 0.0
            s.impulses = [at_rest(complex(*s.x_ref)).to_list()]  # the fluid and the body at rest before t = 0
            self.last = None
            return None
        # Converged steady solution at the initial kinematics (linear Kutta
        # condition, no shed panel): the fixed point of constant conditions, held before t = 0.
        s.motion = tuple(float(v) for v in (u, w, q, theta, delta, w_gust))
        s.motion_rate = s.motion_accel = (0.0,) * 6
        s.smooth = True
        kinematics = (u, w, q)
        flows, boundary = [], []  # per panel level: (qt, sigma, gamma), and (ku, kv, kt)
        for lv in body.levels:
            ku, kv = self._air(lv.xm, lv.ym, kinematics)
            if s.gust.active:
                gu, gv = self._gust_on_panels(lv)
                ku, kv = ku + gu, kv + gv
            kn = ku * lv.nx + kv * lv.ny
            kt = ku * lv.cos_t + kv * lv.sin_t
            n = lv.xm.size
            rhs = np.concatenate([-kn, [-(kt[0] + kt[-1])]])
            sol = np.linalg.solve(kutta_system(lv.a_n, lv.a_t, lv.shape), rhs)  # the steady solver's system
            sigma, gamma = sol[:n], sol[n]
            flows.append((kt + lv.a_t @ sigma + gamma * lv.vt, sigma, gamma))
            boundary.append((ku, kv, kt))
        qt = flows[0][0]
        s.gamma_bound = _bound_circulation(body, [f[2] for f in flows])
        s.gamma_total = s.gamma_bound
        s.phi = np.concatenate([lv.potential(qt_l - kt, lv.ray_velocity(sigma, gamma))
                                for lv, (qt_l, sigma, gamma), (_, _, kt) in zip(body.levels, flows, boundary)])
        v_te = body.te_velocity(qt)
        s.shed_len = math.hypot(*v_te)  # speed [m/s]: the first guess is this times dt
        s.shed_ang = math.atan2(v_te[1], v_te[0])
        cp, pressure = self._pressure(body, u, w, [f[0] for f in flows], [b[:2] for b in boundary],
                                      np.zeros(s.phi.size))
        self.last = UnsteadyStep(s.time, math.nan, math.nan, math.nan, *pressure, math.atan2(w, u),
                                 math.sqrt(u * u + w * w), cp, float(s.gamma_bound), 0.0, 0, 0)
        frame = self._frame()
        imp, sheets = self._impulses(body, frame, flows, None, q)
        gust = self._gust_loads(body, frame, sheets, [f[1] for f in flows], self._free_vorticity(frame, None)) \
            if s.gust.active else _NO_GUST
        s.impulses = [imp.to_list()]
        # The steady flow turns rigidly with the body (q) about the reference point moving at V_a,
        # and keeps its angular impulse about that point.
        v_a = complex(*s.v_ref)
        d_pi = -1j * q * (imp.pi + imp.p_wake) + (imp.q_gamma + 1j * imp.g_wake) * v_a
        self.last.cl, self.last.cd, self.last.cm = self._far_field(
            imp, d_pi, (v_a.conjugate() * (imp.p_body + imp.p_wake)).imag, gust, self.last.alpha, self.last.speed)
        return self._with_arrays(self.last, delta)

    def step(self, dt: float, u: float, w: float, q: float, theta: float,
             delta: float = 0.0, w_gust: float = 0.0) -> UnsteadyStep:
        """Advance from t to t + dt, given the kinematics at t + dt.

        Parameters
        ----------
        dt : float
            Time step [s] (> 0; may vary between steps).
        u, w : float
            Body-axis velocity of the reference point [m/s] (x forward, z down).
        q : float
            Pitch rate [rad/s], positive nose up.
        theta : float
            Pitch angle [rad], positive nose up.
        delta : float
            Flap angle [rad], positive trailing edge up.
        w_gust : float
            Upward velocity of the air arriving at the leading edge [m/s] (frozen and convected:
            a point x behind the leading edge meets it x / V later); it raises the incidence.

        Returns
        -------
        UnsteadyStep

        Raises
        ------
        AirfoilError
            On non-finite input, zero airspeed, or a flap angle outside the
            geometric range; ShedPanelConvergenceError when the shed panel
            does not converge. The state is unchanged in every case.
        """
        _check_inputs(u, w, q, theta, delta, w_gust)
        if self._core is not None:  # the core checks the rest, with the same messages
            (t, cl, cd, cm, clp, cdp, cmp, alpha, speed, gb, gs, it, nw), cp = self._core.step(
                dt, u, w, q, theta, delta, w_gust)
            self.last = UnsteadyStep(t, cl, cd, cm, clp, cdp, cmp, alpha, speed, cp, gb, gs, it, nw)
            return self._with_arrays(self.last, delta)
        if not (math.isfinite(dt) and dt > 0):
            raise AirfoilError(f"step dt = {dt!r} must be finite and > 0")
        if math.hypot(u, w) <= 0.0:
            raise AirfoilError(f"airspeed is zero (u = {u!r}, w = {w!r}): coefficients undefined")
        if not self._s.started:
            self.initialize(u, w, q, theta, delta, w_gust)
        saved = self._snapshot()
        try:
            result = self._step(float(dt), (float(u), float(w), float(q)), float(theta), float(delta), float(w_gust))
        except Exception:
            self._s = saved  # a failed step loses nothing
            raise
        return self._with_arrays(result, delta)

    def _with_arrays(self, result: UnsteadyStep, delta: float) -> UnsteadyStep:
        """The result with the contour at flap angle ``delta`` and the wake (chord frame) where
        the solver keeps ``arrays``."""
        if self.arrays:
            if self._core is not None:
                result.x_nodes, result.y_nodes = self._core.body_array(delta, "x"), self._core.body_array(delta, "y")
            else:
                body = self.body(delta)
                result.x_nodes, result.y_nodes = body.x.copy(), body.y.copy()
            result.wake_x, result.wake_y, result.wake_gamma = self.wake("chord")
        return result

    def _snapshot(self) -> _State:
        """The state as it is: a step rebinds the state's fields and the wake's arrays and changes
        only the gust's records in place, so copying those and the two records is enough."""
        s = self._s
        saved = _shallow_copy(s)
        saved.wake = s.wake.copy()
        saved.gust = Gust(s.gust.x.copy(), s.gust.w.copy(), s.gust.before) if s.gust.active else s.gust
        return saved

    def _step(self, dt, kinematics, theta, delta, w_gust):
        s = self._s
        body = self.body(delta)
        # 1. What the last shed panel becomes (the flow's stage then moves the wake to t + dt).
        release = self._release(dt)
        # 2. Move the body to its pose at t + dt; the gust the leading edge meets there.
        gusty = w_gust != 0.0 or s.gust.active  # still air costs nothing
        le_before = self._frame().to_inertial(body.x[body.le], body.y[body.le])[0] if gusty else 0.0
        frame = self._move(dt, kinematics, theta)
        if gusty:
            s.gust.record(frame.to_inertial(body.x[body.le], body.y[body.le])[0], w_gust, le_before)
        motion = (*kinematics, theta, delta, w_gust)
        # 3.-5. The flow at t + dt: the wake's move with the vortex released, the kink test of the
        #    inputs, boundary conditions, shed panel, surface velocity, potential and pressure,
        #    impulses, the velocities of the free vortices, the rates of the impulses.
        flow = self._flow_numpy(body, dt, kinematics, motion, frame, release)
        sh = flow.sh
        # 6. Bookkeeping and loads at t + dt.
        self._commit(body, frame, dt, delta, flow.phi, sh)
        s.motion, s.motion_rate, s.motion_accel, s.rate_scale = motion, flow.motion_rate, flow.motion_accel, \
            flow.rate_scale
        s.smooth = flow.smooth
        u, w = kinematics[0], kinematics[1]
        result = UnsteadyStep(s.time, *flow.far, *flow.pressure, math.atan2(w, u), math.sqrt(u * u + w * w), flow.cp,
                              float(sh.g_bound), float(sh.g_shed), int(sh.iterations), int(s.wake.size))
        if s.gust.active:  # the far-field loads with what the gust adds
            gust = self._gust_loads(body, frame, flow.sheets, [lv[0] for lv in sh.levels],
                                    self._free_vorticity(frame, sh))
            result.cl, result.cd, result.cm = self._far_field(Impulses.from_list(flow.imp), flow.d_pi, flow.d_b, gust,
                                                              result.alpha, result.speed)
        s.impulses, s.wake_change = [s.impulses[-1], flow.imp], flow.change
        # 7. Wake velocities at t + dt, for the next convection step.
        if self.wake_model == "free":
            self._store_wake_velocities(body, frame, sh, flow)
        self.last = result
        return result

    def _impulse_rates(self, imp: Impulses, change: WakeChange, rate: _PotentialRate) -> tuple[complex, float]:
        """The rates of the impulse [m^3/s^2] and the angular impulse [m^4/s^2] about the reference
        point now, held fixed, with the weights of dPhi/dt: the body's from the records of the
        last instants, the free vorticity's from the exact changes ``change`` of this step and
        the last (the weights sum to zero)."""
        s, o = self._s, imp.a
        last_imp, before_imp = Impulses.from_list(s.impulses[-1]), Impulses.from_list(s.impulses[0])
        (pi, b), (pi_1, b_1), (pi_0, b_0) = imp.body_about(o), last_imp.body_about(o), before_imp.body_about(o)
        last = WakeChange.from_list(s.wake_change).about(o)
        w_now, w_last = rate.c_now, rate.c_now + rate.c_1
        return (rate.of_values(pi, pi_1, pi_0) + 1j * (w_now * change.ds + w_last * last.ds),
                rate.of_values(b, b_1, b_0) + w_now * change.db + w_last * last.db)

    def _flow_numpy(self, body, dt, kinematics, motion, frame, release) -> _Flow:
        """The flow at t + dt and its loads by the numpy stages (the reference of the compiled
        kernels), given the inputs ``motion`` and what the last shed panel becomes (``release``)."""
        s = self._s
        change = self._advance_wake(dt, release)
        smooth, motion_rate, motion_accel, rate_scale = _motion_step(s, motion, dt, self.chord)
        # BDF2 reaches two steps back: both this step and the last must be smooth.
        rate = _PotentialRate.of(s, body, dt, smooth and s.smooth)
        wcx, wcy = frame.to_chord(s.wake.x, s.wake.y)  # the wake as the body sees it
        # 3. The known part of the boundary conditions of each panel level: the air's motion
        #    relative to the surface (a moving flap included) and the wake's velocity at the midpoints.
        last_mid = np.split(s.mid, np.cumsum([lv.xm.size for lv in body.levels])[:-1], axis=1)
        bcs = [self._boundary(lv, kinematics, (lv.mid - mid) / dt, wcx, wcy) for lv, mid in zip(body.levels, last_mid)]
        # 4. Shed panel iterations (Basu & Hancock): fixed point on its length and angle.
        sh = self._shed_panel(body, bcs, rate, dt, kinematics, wcx, wcy)
        # 5. Surface velocity, potential and its rate, pressure of every panel level; impulses;
        #    the field velocities.
        flows = [(b.kt + b.wt + lv.a_t @ sigma + gamma * lv.vt + sh.gamma_w * s_t, sigma, gamma)
                 for lv, b, (sigma, gamma, s_t) in zip(body.levels, bcs, sh.levels)]
        qt = flows[0][0]
        phi = np.concatenate([lv.potential(f[0] - b.kt, self._ray_velocity(lv, body.te, sh, f[1], f[2], wcx, wcy))
                              for lv, b, f in zip(body.levels, bcs, flows)])
        dphi = rate.of_values(phi, rate.phi_1, rate.phi_0)
        cp, (cl, cd, cm) = self._pressure(body, kinematics[0], kinematics[1], [f[0] for f in flows],
                                          [(b.ku, b.kv) for b in bcs], dphi)
        imp, sheets = self._impulses(body, frame, flows, sh, kinematics[2])
        wake_u = wake_v = None
        shed_vel = (0.0, 0.0)
        if self.wake_model == "free":
            fu, fv, shed_self = self._field(body, sh, wcx, wcy)
            # The shed panel's own induction at its midpoint is tangential and averages to zero.
            fu[-1] -= sh.gamma_w * shed_self[0]
            fv[-1] -= sh.gamma_w * shed_self[1]
            iu, iv = frame.vector_to_inertial(fu, fv)
            wake_u, wake_v, shed_vel = iu[:-1], iv[:-1], (iu[-1], iv[-1])
        # 6. The rates of the impulses and the far-field loads in still air.
        change = change.about(imp.a).with_vortex(sh.g_shed, complex(*frame.to_inertial(sh.mx, sh.my)))
        d_pi, d_b = self._impulse_rates(imp, change, rate)
        u, w = kinematics[0], kinematics[1]
        far = self._far_field(imp, d_pi, d_b, _NO_GUST, math.atan2(w, u), math.sqrt(u * u + w * w))
        return _Flow(sh, qt, phi, cp, (cl, cd, cm), imp.to_list(), sheets, wake_u, wake_v, shed_vel,
                     smooth, motion_rate, motion_accel, rate_scale, change.to_list(), d_pi, d_b, far)

    def _move(self, dt, kinematics, theta) -> Frame:
        """Move the reference point to t + dt (trapezoidal rule on its inertial velocity)."""
        s = self._s
        (vx, vy), (x, y) = s.v_ref, s.x_ref
        vx_new, vy_new = inertial_velocity(kinematics[0], kinematics[1], theta)
        half = 0.5 * dt
        x, y = x + half * (vx + vx_new), y + half * (vy + vy_new)
        s.x_ref, s.v_ref, s.theta = (x, y), (vx_new, vy_new), theta
        return Frame(x, y, theta, self._pivot)

    def _boundary(self, lv, kinematics, v_flap, wcx, wcy) -> _Boundary:
        """Terms of the boundary conditions of the panel level ``lv`` that do not depend on the
        shed panel."""
        ku, kv = self._air(lv.xm, lv.ym, kinematics)
        ku, kv = ku - v_flap[0], kv - v_flap[1]
        if self._s.gust.active:  # the gust's air moves with the rest of the air at infinity
            gu, gv = self._gust_on_panels(lv)
            ku, kv = ku + gu, kv + gv
        kn = ku * lv.nx + kv * lv.ny
        kt = ku * lv.cos_t + kv * lv.sin_t
        wu, wv = vortex_velocity(lv.xm, lv.ym, wcx, wcy, self._s.wake.g, self.core, self.core_model)
        wn = wu * lv.nx + wv * lv.ny
        wt = wu * lv.cos_t + wv * lv.sin_t
        # |V_p|^2 of the two trailing-edge panels (V_p = -(relative velocity)).
        dvp2 = (ku[-1] ** 2 + kv[-1] ** 2) - (ku[0] ** 2 + kv[0] ** 2)
        return _Boundary(ku, kv, kt, wt, lv.minv @ (-kn - wn), dvp2)

    def _first_guess(self, body, dt, kinematics):
        """The shed panel's length [m] and angle [rad] to start the iterations from: the last
        two converged panels extrapolated linearly (the trailing edge's own motion at an
        impulsive start)."""
        s = self._s
        if s.steps == 0 and self.start == "impulsive":
            kte = self._air(body.te[0], body.te[1], kinematics)
            s.shed_len, s.shed_ang = math.hypot(*kte), math.atan2(kte[1], kte[0])
        if s.shed_hist is not None:
            (sp0, an0), _ = s.shed_hist
            return (2.0 * s.shed_len - sp0) * dt, 2.0 * s.shed_ang - an0
        return s.shed_len * dt, s.shed_ang

    def _shed_panel(self, body, bcs, rate, dt, kinematics, wcx, wcy) -> _Shed:
        """Solve the body with the shed panel, iterating its geometry to the local flow.

        For a trial length and angle the flow tangency, Kelvin's theorem and the unsteady
        Kutta condition give the body's strengths (in closed form on one panel level, by
        :func:`_kutta_levels` on several); the panel is then aligned with the relative velocity
        at its midpoint times dt, until both move by < tol.
        """
        s = self._s
        te = body.te
        length, ang = self._first_guess(body, dt, kinematics)
        g_c = s.gamma_bound + s.pending  # circulation available to the body and the shed panel
        levels, weights = body.levels, body.weights
        rests = rate.rests
        # The parts of each level's trailing-edge speeds (a) and potential difference (phi) that do
        # not depend on the shed panel, and their rates per unit body vortex strength (b).
        known = []
        for lv, bc in zip(levels, bcs):
            kt_wt_ends = np.array([bc.kt[0] + bc.wt[0], bc.kt[-1] + bc.wt[-1]])
            known.append((kt_wt_ends, lv.w_path @ bc.wt, kt_wt_ends + lv.a_t_ends @ bc.b0,
                          lv.w_path @ bc.wt + lv.w_at @ bc.b0, lv.vt_ends - lv.a_t_ends @ lv.minv_vn,
                          lv.w_vt - lv.w_at @ lv.minv_vn))
        for it in range(1, self.max_iter + 1):  # noqa: B007 - the count is reported after the loop
            ex, ey = te[0] + length * math.cos(ang), te[1] + length * math.sin(ang)
            inv_len = 1.0 / length
            shed = []  # per level: s_t, ms (its tangential velocity and the sources cancelling its normal one)
            for lv in levels:
                su, sv = vortex_panel_at_points(lv.xm, lv.ym, te[0], te[1], ex, ey)
                s_t = su * lv.cos_t + sv * lv.sin_t
                shed.append((s_t, lv.minv @ (su * lv.nx + sv * lv.ny)))
            if len(levels) == 1:
                lv, bc, (s_t, ms), (kt_wt_ends, w_wt, *_) = levels[0], bcs[0], shed[0], known[0]
                # Strengths linear in gamma: sigma = q0 + gamma q1 (tangency and Kelvin).
                q0 = bc.b0 - (g_c * inv_len) * ms
                q1 = (lv.circ * inv_len) * ms - lv.minv_vn
                st_ends = s_t[[0, -1]]
                a_ends = kt_wt_ends + lv.a_t_ends @ q0 + (g_c * inv_len) * st_ends
                b_ends = lv.a_t_ends @ q1 + lv.vt_ends - (lv.circ * inv_len) * st_ends
                w_st = lv.w_path @ s_t
                phi_a = w_wt + lv.w_at @ q0 + (g_c * inv_len) * w_st
                phi_b = lv.w_at @ q1 + lv.w_vt - (lv.circ * inv_len) * w_st
                gamma = _kutta_root(a_ends, b_ends, phi_a, phi_b, rate.c_now, rests[0], bc.dvp2)
                gammas = (gamma,)
                sigmas = (q0 + gamma * q1,)
                g_shed = g_c - gamma * lv.circ
            else:
                terms = [(a, b, s_t[[0, -1]] - lv.a_t_ends @ ms, phi_a, phi_b, lv.w_path @ s_t - lv.w_at @ ms)
                         for lv, (s_t, ms), (_, _, a, phi_a, b, phi_b) in zip(levels, shed, known)]
                gammas = _kutta_levels(terms, rests, [bc.dvp2 for bc in bcs], weights,
                                       [lv.circ for lv in levels], length, g_c, rate.c_now)
                g_shed = g_c - _bound_circulation(body, gammas)
                sigmas = tuple(bc.b0 - (g_shed * inv_len) * ms - g * lv.minv_vn
                               for lv, bc, (_, ms), g in zip(levels, bcs, shed, gammas))
            gamma_w = g_shed * inv_len
            # Relative velocity at the shed panel's midpoint (its own influence excluded).
            mx, my = 0.5 * (te[0] + ex), 0.5 * (te[1] + ey)
            kmx, kmy = self._air(mx, my, kinematics)
            if s.gust.active:
                gu, gv = self._gust(np.array([mx]), np.array([my]))
                kmx, kmy = kmx + gu[0], kmy + gv[0]
            vu, vv = vortex_velocity_at(mx, my, wcx, wcy, s.wake.g, self.core, self.core_model)
            rel_x, rel_y = kmx + vu, kmy + vv
            for lv, wt, sigma, gamma in zip(levels, weights, sigmas, gammas):
                pu, pv = panels_at_point(mx, my, lv.x, lv.y, lv.cos_t, lv.sin_t)
                bu, bv = pu @ sigma + gamma * lv.sheet_sum(pv), pv @ sigma - gamma * lv.sheet_sum(pu)
                rel_x, rel_y = rel_x + wt * bu, rel_y + wt * bv
            new_len = math.hypot(rel_x, rel_y) * dt
            new_ang = math.atan2(rel_y, rel_x)
            if abs(new_len - length) <= self.tol * length and abs(new_ang - ang) <= self.tol:
                break  # the solution of this iteration stands: its geometry moved by < tol
            length, ang = new_len, new_ang
        else:
            raise _not_converged(self.max_iter, s.time + dt, length, ang)
        return _Shed(length, ang, ex, ey, mx, my, sigmas[0], gammas[0], g_shed, gamma_w, shed[0][0], it,
                     tuple(zip(sigmas, gammas, (st for st, _ in shed))), _bound_circulation(body, gammas))

    def _field(self, body, sh, wcx, wcy):
        """Perturbation velocity [m/s] from body (every panel level's, weighted), shed panel and
        wake at the free vortices and the shed panel's midpoint (chord frame), and the shed
        panel's own induction per unit strength at its midpoint (the last point), for
        _flow_numpy to take out again."""
        px, py = np.append(wcx, sh.mx), np.append(wcy, sh.my)
        su, sv = vortex_panel_at_points(px, py, body.te[0], body.te[1], sh.ex, sh.ey)
        vu, vv = vortex_velocity(px, py, wcx, wcy, self._s.wake.g, self.core, self.core_model)
        bu, bv = np.zeros(px.size), np.zeros(px.size)
        for lv, wt, (sigma, gamma, _) in zip(body.levels, body.weights, sh.levels):
            lu, lw = lv.panel_velocity(px, py, sigma, gamma)
            bu += wt * lu
            bv += wt * lw
        return bu + sh.gamma_w * su + vu, bv + sh.gamma_w * sv + vv, (su[-1], sv[-1])

    def _ray_velocity(self, lv, te, sh, sigma, gamma, wcx, wcy):
        """Perturbation velocity along x [m/s] on the leading-edge ray of the panel level ``lv``
        (for its potential): its own sheet's (sources sigma, vortex strength gamma [m/s]; the
        matrix cached in ``ray_velocity``), the shed panel's from the trailing edge ``te`` and
        the wake's (chord frame)."""
        su, _ = vortex_panel_at_points(lv.ray_x, lv.ray_y, te[0], te[1], sh.ex, sh.ey)
        vu, _ = vortex_velocity(lv.ray_x, lv.ray_y, wcx, wcy, self._s.wake.g, self.core, self.core_model)
        return lv.ray_velocity(sigma, gamma) + sh.gamma_w * su + vu

    def _pressure(self, body, u, w, qts, kuvs, dphi):
        """The pressure coefficients on the given panels and the pressure's cl, cd, cm: the panel
        levels' (from their tangential velocities ``qts`` [m/s], air velocities ``kuvs`` = (ku,
        kv) [m/s] and the rate of the potential of all of them ``dphi`` [m^2/s^2]) weighted."""
        cp, loads = None, np.zeros(3)
        for lv, weight, qt, (ku, kv), d in zip(body.levels, body.weights, qts, kuvs, body.split(dphi)):
            cp_l, cl, cd, cm, _, _ = pressure_loads(lv, self.chord, self.x_ref, u, w, qt, ku, kv, d)
            cp = cp_l if cp is None else cp
            loads += weight * np.array([cl, cd, cm])
        return cp, tuple(float(v) for v in loads)

    def _commit(self, body, frame, dt, delta, phi, sh):
        """The state at t + dt."""
        s = self._s
        s.time += dt
        s.steps += 1
        s.delta = delta
        s.mid = body.mid_all
        s.phi_prev = s.phi
        s.phi = phi
        s.last_dt = dt
        s.gamma_bound = sh.g_bound
        s.pending = 0.0
        s.shed_hist = ((s.shed_len, s.shed_ang), (sh.length / dt, sh.angle)) if s.steps > 1 else None
        s.shed_len, s.shed_ang, s.shed_gamma = sh.length / dt, sh.angle, sh.g_shed
        s.shed_mid = frame.to_inertial(sh.mx, sh.my)
        s.has_shed = True

    def _store_wake_velocities(self, body, frame, sh, flow):
        """Keep the inertial velocities of the vortices and the shed panel's midpoint, with the
        gust's, which carries the wake with it."""
        wake_v, (shed_u, shed_v) = flow.wake_v, flow.shed_vel
        gust, wake = self._s.gust, self._s.wake
        if gust.active:
            wg = gust.at(np.concatenate([wake.x, [frame.to_inertial(sh.mx, sh.my)[0]]]))
            wake_v, shed_v = wake_v + wg[:-1], shed_v + wg[-1]
            te_x = frame.to_inertial(*body.te)[0]
            gust.forget_beyond(max(float(wake.x.max()) if wake.size else te_x, te_x) + self.chord)
        wake.set_velocities(flow.wake_u, wake_v)
        self._s.shed_vel = (shed_u, shed_v)

    def _impulses(self, body, frame, flows, shed, q_rate) -> tuple[Impulses, list]:
        """The impulses of the flow now (``unsteady_loads.Impulses``): the body's, each panel
        level's weighted, from its source strengths sigma [m/s], vortex strength gamma [m/s] and
        tangential velocity relative to the body qt [m/s] (its equivalent vortex sheet), given
        as ``flows`` = ((qt, sigma, gamma) of each level); the shed panel (or None) and the wake;
        and, per level, that sheet's circulations [m^2/s] with the inertial heights of the
        midpoints above the reference point [m] (what a gust moves through, :meth:`_gust_loads`)."""
        s = self._s
        a, v_a = complex(*s.x_ref), complex(*s.v_ref)
        omega = -q_rate  # counter-clockwise rotation rate of the body in the inertial frame
        pi = q_gamma = p_body = 0j
        b_body = 0.0
        sheets = []
        for lv, weight, (qt, sigma, gamma) in zip(body.levels, body.weights, flows):
            zx, zy = frame.vector_to_inertial(lv.xm - frame.pivot, lv.ym)
            z = zx + 1j * zy
            zc = complex(*frame.vector_to_inertial(lv.xc - frame.pivot, lv.yc))
            # The sheet carries the bound circulation less the interior's exactly (Kelvin): the rest
            # of the midpoint sum is spread evenly.
            circulation = gamma * lv.circ
            g_b = qt * lv.length
            g_int = 2.0 * q_rate * lv.area  # clockwise circulation of the interior's rigid rotation
            g_b += (circulation - g_b.sum() - g_int) / lv.perimeter * lv.length
            inertia = lv.j_c + lv.area * abs(zc) ** 2  # polar moment of the area about a
            b = 0.5 * (g_b @ (zx * zx + zy * zy + lv.length ** 2 / 12.0)) + q_rate * inertia
            p = 1j * (g_b @ z + g_int * zc)
            vortex = lv.length if lv.shape is None else lv.shape * lv.length
            d = (sigma * lv.length) @ z + 1j * gamma * (vortex @ z)
            # The interior fluid moving with the body: momentum A V_c, angular momentum about a.
            momentum = lv.area * (v_a + 1j * omega * zc)
            b -= lv.area * (zc.conjugate() * v_a).imag + omega * inertia
            p -= momentum
            pi += weight * (d - momentum)
            q_gamma += weight * complex(sigma @ lv.length, circulation)
            b_body += weight * b
            p_body += weight * p
            sheets.append((g_b, zy))
        # The free vorticity: the wake, and the shed panel as the point vortex it becomes.
        zx_w, zy_w = s.wake.x - s.x_ref[0], s.wake.y - s.x_ref[1]
        p_wake = 1j * complex(s.wake.g @ zx_w, s.wake.g @ zy_w)
        g_wake = float(s.wake.g.sum())
        if shed is not None:
            zs = complex(*frame.vector_to_inertial(shed.mx - frame.pivot, shed.my))
            p_wake += 1j * shed.g_shed * zs
            g_wake += shed.g_shed
        return Impulses(a, pi, q_gamma, float(b_body), p_body, p_wake, g_wake), sheets

    def _free_vorticity(self, frame, shed):
        """The free vorticity a gust moves through: circulations [m^2/s], inertial abscissae [m]
        and heights above the reference point [m] of the wake and the shed panel (or None)."""
        s = self._s
        free = (s.wake.g, s.wake.x, s.wake.y - s.x_ref[1])
        if shed is not None:
            zs = complex(*frame.vector_to_inertial(shed.mx - frame.pivot, shed.my))
            free = tuple(np.append(v, e) for v, e in zip(free, (shed.g_shed, frame.x0 + zs.real, zs.imag)))
        return free

    def _gust_loads(self, body, frame, sheets, sigmas, free) -> _GustLoads:
        """What the impulses miss in a gust, the air at infinity not being at rest: the gust's air
        moving through the vorticity (force i G v_g; each panel level's sheet g_b at heights zy
        above the reference point, ``sheets`` from :meth:`_impulses`, weighted, and the free
        vorticity ``free`` = (G, inertial x, height)) and through the sources ``sigmas`` (q v_g),
        per unit density."""
        gust = self._s.gust
        force, moment = 0j, 0.0
        for lv, weight, (g_b, zy), sigma in zip(body.levels, body.weights, sheets, sigmas):
            xn = frame.to_inertial(lv.x, lv.y)[0]
            w_b = gust.mean_over(xn[:-1], xn[1:])
            force += weight * complex(-(g_b @ w_b), (sigma * lv.length) @ w_b)
            moment += weight * float(g_b @ (w_b * zy))
        g_f, x_f, y_f = free
        w_f = gust.at(x_f)
        force -= g_f @ w_f
        moment += float(g_f @ (w_f * y_f))
        return _GustLoads(force, moment, 1j * float(gust.at(np.array([self._s.x_ref[0]]))[0]))

    def _far_field(self, imp: Impulses, d_pi: complex, d_b: float, gust: _GustLoads, alpha: float,
                   speed: float) -> tuple[float, float, float]:
        """The far-field loads (cl, cd, cm) from the rates of the impulses about the reference point
        held fixed, d_pi [m^3/s^2] and d_b [m^4/s^2]: force -d_pi, moment -d_b plus the correction
        to the far-field impulse of the body, and the gust's force and moment; at the angle of
        attack alpha [rad] and airspeed speed [m/s]."""
        force = -d_pi + gust.force
        moment = -d_b + imp.moment_correction(complex(*self._s.v_ref) - gust.air) + gust.moment
        return far_field_coefficients(force, moment, self._s.theta, alpha, speed, self.chord)

    def _release(self, dt) -> _Release:
        """What the last shed panel becomes: a point vortex at its midpoint moved over dt with
        its velocity (free wake), or, too weak to be worth one, circulation kept pending (shed
        with the next); and whether the far wake merges in this step."""
        s = self._s
        a = complex(*s.x_ref)
        count = s.wake.size
        vortex = released = None
        if s.has_shed:
            s.has_shed = False
            g = s.shed_gamma
            scale = max(abs(s.gamma_total), abs(s.gamma_bound), 1e-300)
            mx, my = s.shed_mid
            if abs(g) <= 1e-13 * scale:
                s.pending += g  # not worth a vortex: kept in the books, shed with the next one
                released = (-g, complex(mx, my))
            else:
                u, v = s.shed_vel
                dx, dy = (dt * u, dt * v) if self.wake_model == "free" else (0.0, 0.0)
                vortex = (mx + dx, my + dy, g, u, v)
                # The shed panel's midpoint moves to where the vortex is released.
                db = g * (dx * (mx - a.real) + dy * (my - a.imag) + 0.5 * (dx * dx + dy * dy))
                released = (db, g * complex(dx, dy))
                count += 1
        merge_te, first = None, s.merges % 2
        if self.merge.enabled and s.steps % self.merge.every == 0 and count > 1:
            merge_te = self._frame().to_inertial(*self.body(s.delta).te)
            s.merges += 1
        return _Release(a, vortex, released, merge_te, first)

    def _advance_wake(self, dt, release: _Release) -> WakeChange:
        """Move every free vortex over dt, then add the vortex the last shed panel becomes and
        merge the far wake (``release``); how that changed the free vorticity, about the
        reference point of the step's start."""
        s, a = self._s, release.a
        change = WakeChange(a, 0.0, 0j, 0.0)
        if self.wake_model == "free" and s.wake.size:
            x, y = s.wake.x, s.wake.y
            change = moved(a, x, y, *s.wake.advance(dt), s.wake.g)
        if release.vortex is not None:
            s.wake.add(*release.vortex)
            change = WakeChange(a, change.db + release.released[0], change.ds + release.released[1], 0.0)
        elif release.released is not None:
            change = change.with_vortex(*release.released)
        # Merging is a modelling step, not a motion of the air: no change of the impulses that a
        # load would see (see WakeChange).
        if release.merge_te is not None:
            for offset in (release.merge_first, 1 - release.merge_first):
                s.wake.merge(release.merge_te, self.chord, self.merge, offset)
        return change

    # ----------------------------------------------------------------- state
    def get_state(self) -> dict:
        """A deep copy of the whole evolving state (wake, potential, pose, time): on the compiled
        route the core's checked bytes (``{"core": bytes}``), on the numpy route its fields."""
        if self._core is not None:
            return {"core": self._core.save()}
        out = {}
        for k, v in vars(self._s).items():
            out[k] = v.copy() if isinstance(v, np.ndarray) else [list(i) for i in v] if k == "impulses" else \
                list(v) if k == "wake_change" else v.to_dict() if isinstance(v, (Wake, Gust)) else v
        return out

    def set_state(self, state: dict) -> None:
        """Restore a state from :meth:`get_state` (bit-identical continuation); AirfoilError
        naming what is wrong with one that is not this solver's (nothing is changed then)."""
        if self._core is not None:
            if not isinstance(state, dict) or set(state) != {"core"}:
                raise AirfoilError("not a state of this solver's compiled route: expected {'core': bytes}")
            self._core.restore(state["core"])
            return
        s = _State()
        fields = set(vars(s)) | set(_State.__dataclass_fields__)
        if not isinstance(state, dict) or set(state) - fields:
            unknown = sorted(set(state) - fields) if isinstance(state, dict) else type(state).__name__
            raise AirfoilError(f"not a state of this solver: unknown fields {unknown}")
        for k, v in state.items():
            restore = _RESTORE.get(k)
            setattr(s, k, restore(v) if restore else v.copy() if isinstance(v, np.ndarray) else v)
        _check_fields(s, level_panels(self.airfoil, self.method))
        self._s = s

    @property
    def cached_bodies(self) -> int:
        """How many flap angles' geometries and factored matrices are kept (at most cache_size)."""
        return self._core.cached_bodies if self._core is not None else len(self._bodies)

    @property
    def time(self) -> float:
        """Current time [s]."""
        return self._core.time if self._core is not None else self._s.time

    @property
    def total_circulation(self) -> float:
        """Bound + shed + wake + pending circulation (constant by Kelvin) [m^2/s]."""
        if self._core is not None:
            return self._core.total_circulation
        s = self._s
        return float(s.gamma_bound + s.wake.g.sum() + s.pending + (s.shed_gamma if s.has_shed else 0.0))

    def wake(self, frame: str = "inertial") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Free wake vortices (x [m], y [m], clockwise circulation [m^2/s]).

        frame : "inertial" (x aft, y up, fixed in the air) or "chord" (body frame).
        """
        if self._core is not None:
            return self._core.wake(frame == "chord")
        s = self._s
        if frame == "chord":
            x, y = self._frame().to_chord(s.wake.x, s.wake.y)
            return x, y, s.wake.g.copy()
        return s.wake.x.copy(), s.wake.y.copy(), s.wake.g.copy()


# The saved form of the state's fields that are not plain values or arrays, read back as data.
def _numbers(value, count: int, name: str) -> list[float]:
    """A saved state's field of ``count`` plain floats, or AirfoilError naming it."""
    try:
        numbers = [float(x) for x in value]
    except (TypeError, ValueError):
        numbers = None
    if numbers is None or len(numbers) != count:
        raise AirfoilError(f"saved state: {name} must hold {count} numbers, got {value!r:.100}")
    return numbers


def _saved_impulses(value) -> list[list[float]]:
    if not isinstance(value, (list, tuple)) or not 1 <= len(value) <= 2:
        raise AirfoilError(f"saved state: impulses must hold the records of one or two instants, got {value!r:.100}")
    return [_numbers(v, _SIZES["impulses_last"], "impulses") for v in value]


def _finite_numbers(value) -> bool:
    """Whether a saved field is numbers only (nested in tuples, lists or arrays), all finite."""
    if isinstance(value, bool) or value is None:
        return True
    if isinstance(value, (int, float)):
        return math.isfinite(value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "biuf" and bool(np.isfinite(value).all())
    if isinstance(value, (tuple, list)):
        return all(_finite_numbers(v) for v in value)
    return False


def _check_fields(s: _State, sizes: list[int]) -> None:
    """A restored state's fields are finite numbers, and its panel arrays hold the solver's panels
    (``sizes``: of each panel level, the given panels' first): AirfoilError naming the first that
    is not."""
    for k, v in vars(s).items():
        if isinstance(v, (Wake, Gust)):
            continue
        if not _finite_numbers(v):
            raise AirfoilError(f"saved state: {k} = {v!r:.100} is not made of finite numbers")
    m = sum(sizes)
    for k, shape in (("phi", (m,)), ("phi_prev", (m,)), ("mid", (2, m))):
        v = getattr(s, k)
        if v is not None and (not isinstance(v, np.ndarray) or v.shape != shape):
            raise AirfoilError(f"saved state: {k} has shape {getattr(v, 'shape', None)}, this solver's "
                               f"{sizes[0]} panels over {len(sizes)} panel level(s) need {shape}")
    if not np.isfinite(s.wake.data).all():
        raise AirfoilError("saved state: the wake holds a non-finite position or circulation")


_SIZES = {"impulses_last": 12, "wake_change_last": 6}  # the floats of Impulses.to_list, WakeChange.to_list
_RESTORE = {"impulses": _saved_impulses,
            "wake_change": lambda v: _numbers(v, _SIZES["wake_change_last"], "wake_change"),
            "wake": Wake.from_dict, "gust": Gust.from_dict}


def _bound_circulation(body, gammas) -> float:
    """The bound circulation [m^2/s] of the body's panel levels with vortex strengths gammas [m/s]:
    the weighted sum of each level's (one level: its own)."""
    if len(gammas) == 1:
        return float(gammas[0] * body.circ)
    return float(sum(w * lv.circ * g for w, lv, g in zip(body.weights, body.levels, gammas)))


# Newton's iterations on the shed panel's strength over the panel levels (_kutta_levels): its step
# relative to the strengths in play (the shed panel's, and those the levels' circulations and
# trailing-edge speeds would give it), and the most iterations (it converges quadratically: 2-5).
NEWTON_TOL, NEWTON_MAX = 1e-13, 50


def _kutta_levels(terms, rests, dvp2s, weights, circs, length, g_c, c_now):
    """The vortex strengths gamma_k [m/s] of the panel levels from their unsteady Kutta conditions
    with one shed panel whose circulation Kelvin's theorem gives from their weighted sum.

    Level k's trailing-edge speeds are Q = a + gamma_w c + gamma_k b and its potential difference
    phi_a + gamma_w phi_c + gamma_k phi_b (``terms`` = (a, b, c, phi_a, phi_b, phi_c) per level,
    the 2-vectors as arrays), gamma_w the shed panel's strength; Kelvin: sum_k w_k circ_k gamma_k +
    gamma_w length = g_c. For a given gamma_w each level's condition is the quadratic of
    :func:`_kutta_root`; Newton's method on gamma_w solves Kelvin with those roots, from the
    solution with the linear Kutta condition on every level."""
    sum_a = [a[0] + a[1] for a, *_ in terms]
    sum_b = [b[0] + b[1] for _, b, *_ in terms]
    sum_c = [c[0] + c[1] for _, _, c, *_ in terms]
    lin = sum(w * k * sa / sb for w, k, sa, sb in zip(weights, circs, sum_a, sum_b))
    slope = sum(w * k * sc / sb for w, k, sc, sb in zip(weights, circs, sum_c, sum_b))
    gamma_w = (g_c + lin) / (length - slope)
    for _ in range(NEWTON_MAX):
        residual, derivative, scale = gamma_w * length - g_c, length, abs(g_c) / length
        for (a, b, c, phi_a, phi_b, phi_c), rest, dvp2, w, k in zip(terms, rests, dvp2s, weights, circs):
            g = _kutta_root(a + gamma_w * c, b, phi_a + gamma_w * phi_c, phi_b, c_now, rest, dvp2)
            q = a + gamma_w * c + g * b
            f_g = 2.0 * (q[1] * b[1] - q[0] * b[0]) + 2.0 * c_now * phi_b
            f_w = 2.0 * (q[1] * c[1] - q[0] * c[0]) + 2.0 * c_now * phi_c
            residual += w * k * g
            derivative -= w * k * f_w / f_g
            scale += abs(w * k) * (abs(g) + abs(a[0]) + abs(a[1])) / length  # (a: the speeds in play)
        step = residual / derivative
        if not math.isfinite(step):
            break
        gamma_w -= step
        if abs(step) <= NEWTON_TOL * (abs(gamma_w) + scale):
            return [_kutta_root(a + gamma_w * c, b, phi_a + gamma_w * phi_c, phi_b, c_now, rest, dvp2)
                    for (a, b, c, phi_a, phi_b, phi_c), rest, dvp2 in zip(terms, rests, dvp2s)]
    raise ShedPanelConvergenceError(f"the unsteady Kutta conditions of the {len(terms)} panel levels found no "
                                    f"common shed circulation in {NEWTON_MAX} iterations")


def _kutta_root(a, b, phi_a, phi_b, c_now, rest, dvp2):
    """gamma from the unsteady Kutta condition Q_N^2 - Q_1^2 + 2 d(Phi_N - Phi_1)/dt = dvp2.

    Q_1 = a[0] + b[0] gamma, Q_N = a[1] + b[1] gamma, Phi_N - Phi_1 = phi_a + phi_b gamma,
    and d/dt of it = c_now (phi_a + phi_b gamma) + rest (backward differences).
    Of the two roots, the one nearest to the linear Kutta condition Q_1 + Q_N = 0
    (the flow leaves the trailing edge on both sides).
    """
    qa = b[1] * b[1] - b[0] * b[0]
    qb = 2.0 * (a[1] * b[1] - a[0] * b[0]) + 2.0 * c_now * phi_b
    qc = a[1] * a[1] - a[0] * a[0] + 2.0 * (c_now * phi_a + rest) - dvp2
    lin = -(a[0] + a[1]) / (b[0] + b[1])
    if abs(qa * lin * lin) <= 1e-12 * max(abs(qb * lin), abs(qc), 1e-300):
        return -qc / qb
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        raise _no_kutta_root(disc)
    root = math.sqrt(disc)
    # Numerically stable pair of roots.
    qq = -0.5 * (qb + math.copysign(root, qb))
    roots = (qq / qa, qc / qq if qq != 0.0 else -qb / qa)
    return min(roots, key=lambda g: abs(g - lin))


def _shallow_copy(obj):
    """A new object of obj's class sharing its attributes' values (no __init__ run)."""
    new = object.__new__(type(obj))
    new.__dict__.update(obj.__dict__)
    return new


def _not_converged(max_iter, t, length, ang) -> ShedPanelConvergenceError:
    return ShedPanelConvergenceError(f"shed wake panel did not converge in {max_iter} iterations at t = {t:g} s "
                                     f"(length {length:.3g} m, angle {math.degrees(ang):.3g} deg)")


def _no_kutta_root(disc) -> ShedPanelConvergenceError:
    return ShedPanelConvergenceError(f"unsteady Kutta condition has no real root (discriminant {disc:.3g})")


def _gust_in_chord_frame(frame, wg):
    """The inertial vector (0, wg) in chord-frame components (the inverse of vector_to_inertial)."""
    return -math.sin(frame.theta) * wg, math.cos(frame.theta) * wg


_PLAIN_NUMBERS = frozenset((float, int))


def _check_inputs(u, w, q, theta, delta, w_gust=0.0):
    try:  # the common case at once: plain numbers whose sum is finite
        if {type(u), type(w), type(q), type(theta), type(delta), type(w_gust)} <= _PLAIN_NUMBERS and \
                math.isfinite(u + w + q + theta + delta + w_gust):
            return
    except OverflowError:
        pass
    for name, value in (("u", u), ("w", w), ("q", q), ("theta", theta), ("delta", delta), ("w_gust", w_gust)):
        if not isinstance(value, (int, float, np.floating)) or not math.isfinite(value):
            raise AirfoilError(f"input {name} = {value!r} is not finite")
