"""Aerodynamics FMU: the unsteady Hess–Smith solver behind FMI 2.0 co-simulation."""
from __future__ import annotations

import math

from ._lib import lib
from .glue import PARAMETERS, Fmi2Status, ModelSlave, StepDiscard, Var

R, DEG = "rad", "deg"
# The loads after doStep(t, h) follow the kinematics set for t + h (direct feedthrough); the
# starting flow (Initialization Mode) does not depend on the pitch angle.
KINEMATICS = ("u", "w", "q", "theta", "delta", "w_gust")
LOADS = dict(depends=KINEMATICS, initial_depends=("u", "w", "q", "delta", "w_gust", PARAMETERS))
WIND = dict(depends=("u", "w"), initial_depends=("u", "w"))
VARIABLES = (
    Var("airfoil", 1, "fixed", "String", "NACA4415", description="NACA designation or path to a .dat file"),
    Var("n_panels", 2, "fixed", "Integer", 100, description="number of panels", min=8, max=2000, structural=True),
    Var("chord", 3, "fixed", start=1.0, unit="m", description="chord", min=1e-6),
    Var("span", 4, "fixed", start=1.0, unit="m", description="span (reference area chord * span)", min=1e-6),
    Var("rho", 5, "fixed", start=lib.dynamics.RHO_SEA_LEVEL, unit="kg/m3", description="air density", min=1e-9),
    Var("x_cg", 6, "fixed", start=0.25, unit="1",
        description="chord fraction of the reference point (velocity u, w given there, CM about it)"),
    Var("hinge_x", 7, "fixed", start=0.75, unit="1", description="flap hinge chord fraction",
        min=lib.flap.HINGE_RANGE[0], max=lib.flap.HINGE_RANGE[1]),
    Var("start_mode", 8, "fixed", "String", "steady", description="steady | impulsive"),
    Var("wake_model", 9, "fixed", "String", "free", description="free | prescribed"),
    Var("core_radius", 10, "fixed", start=0.02, unit="1", description="vortex core radius / chord", min=1e-6),
    Var("wake_merge", 11, "fixed", "Boolean", True, description="merge far-wake vortices"),
    Var("shed_tol", 12, "fixed", start=1e-9, unit="1", description="shed panel tolerance", min=1e-15),
    Var("shed_max_iter", 13, "fixed", "Integer", 50, description="shed panel iteration limit", min=1, max=10000),
    Var("kernels", 14, "fixed", "String", "auto",
        description="the flow of a step: compiled (the model core built into this FMU) | numpy (the "
                    "reference stages, same results to rounding) | auto (compiled where it loads)"),
    Var("u", 15, "input", start=0.0, unit="m/s",
        description="body-axis x velocity of the reference point (0 until set: the air at rest)"),
    Var("w", 16, "input", start=0.0, unit="m/s", description="body-axis z velocity (down) of the reference point"),
    Var("q", 17, "input", start=0.0, unit="rad/s", display_unit="deg/s", description="pitch rate, nose up"),
    Var("theta", 18, "input", start=0.0, unit=R, display_unit=DEG, description="pitch angle, nose up"),
    Var("delta", 19, "input", start=0.0, unit=R, display_unit=DEG,
        description="flap angle, trailing edge up", min=-lib.flap.DELTA_MAX, max=lib.flap.DELTA_MAX),
    Var("w_gust", 20, "input", start=0.0, unit="m/s", optional=True,
        description="upward gust velocity of the air arriving at the leading edge (frozen, convected: "
                    "x behind the leading edge meets it x/V later)"),
    Var("CL", 21, "output", **LOADS, unit="1",
        description="lift coefficient (far field: rate of the flow's impulse; steady: Kutta-Joukowski)"),
    Var("CD", 22, "output", **LOADS, unit="1", description="drag coefficient (far field)"),
    Var("CM", 23, "output", **LOADS, unit="1",
        description="moment coefficient about the reference point, nose up (far field; steady: Blasius)"),
    Var("CL_pressure", 24, "output", **LOADS, unit="1", description="lift coefficient from the surface pressure"),
    Var("CD_pressure", 25, "output", **LOADS, unit="1", description="drag coefficient from the surface pressure"),
    Var("CM_pressure", 26, "output", **LOADS, unit="1", description="moment coefficient from the surface pressure"),
    Var("alpha", 27, "output", **WIND, unit=R, display_unit=DEG, description="angle of attack atan2(w, u)"),
    Var("V", 28, "output", **WIND, unit="m/s", description="airspeed of the reference point", min=0.0),
    Var("L", 29, "output", **LOADS, unit="N", description="lift"),
    Var("D", 30, "output", **LOADS, unit="N", description="drag"),
    Var("M", 31, "output", **LOADS, unit="N.m", description="pitching moment about the reference point"),
    Var("Gamma", 32, "output", **LOADS, unit="m2/s", description="bound circulation, clockwise (lifting) positive"),
    Var("n_wake", 33, "output", "Integer", 0, description="free wake vortices", **LOADS),
    Var("shed_iterations", 34, "output", "Integer", 0, description="shed-panel iterations of the last step", **LOADS),
    Var("method", 35, "fixed", "String", "extrapolated",
        description="the body's vortex sheet: extrapolated (vanishing at the trailing edge, on the panels and on "
                    "them merged in pairs and in fours, Richardson-combined: steady loads = the polar's cl, cm) | "
                    "hess-smith (the paper's uniform sheet: steady loads = the polar's cl_panels, cm_panels)"),
)

# The FMI 3.0 FMU's arrays (chord frame: x aft from the leading edge, y up, metres) and the
# structural parameters that size them (n_panels above is one).
FMI3_VARIABLES = (
    Var("wake_capacity", 36, "fixed", "Integer", 1024, structural=True, min=1, max=1000000,
        description="length of the wake arrays: the newest wake_capacity free vortices (a warning says when "
                    "the wake holds more)"),
    Var("n_nodes", 37, "fixed", "Integer", 101, structural=True, min=9, max=2001, follows=("n_panels", 1),
        description="length of the contour arrays: must be n_panels + 1 (set it with n_panels)"),
    Var("cp", 38, "output", **LOADS, unit="1", dims=("n_panels",),
        description="pressure coefficient at the given panels' midpoints (0 before the flow starts)"),
    Var("x_nodes", 39, "output", depends=("delta",), initial_depends=("delta", PARAMETERS), unit="m",
        dims=("n_nodes",), description="the deflected contour's nodes, chord frame x (aft of the leading edge)"),
    Var("y_nodes", 40, "output", depends=("delta",), initial_depends=("delta", PARAMETERS), unit="m",
        dims=("n_nodes",), description="the deflected contour's nodes, chord frame y (up)"),
    Var("wake_x", 41, "output", **LOADS, unit="m", dims=("wake_capacity",),
        description="free wake vortices, chord frame x, in shedding order (n_wake of them, the rest 0)"),
    Var("wake_y", 42, "output", **LOADS, unit="m", dims=("wake_capacity",),
        description="free wake vortices, chord frame y"),
    Var("wake_gamma", 43, "output", **LOADS, unit="m2/s", dims=("wake_capacity",),
        description="free wake vortices' circulation, clockwise positive"),
)


class Aerodynamics(ModelSlave):
    """Unsteady panel aerodynamics of an airfoil with a flap (see airfoil_model.panel_unsteady).

    Zero airspeed before the flow has started is a state of rest: the loads are
    zero until the airspeed first becomes positive, and the flow then starts
    (steady or impulsive, per ``start_mode``) from that point. Once the flow
    runs, a step to zero airspeed is discarded; reversed flow (u < 0) is refused.
    """

    VARIABLES = VARIABLES
    FMI3_VARIABLES = FMI3_VARIABLES
    description = "Unsteady panel aerodynamics with a shed wake and a moving flap"

    _solver_key = None
    _write = None  # sets the Real outputs, in _publish's order

    def build(self):
        self._write = self.output_writer(("CL", "CD", "CM", "CL_pressure", "CD_pressure", "CM_pressure", "alpha",
                                          "V", "L", "D", "M", "Gamma"))
        v = self.values
        key = (v["airfoil"], v["n_panels"], v["hinge_x"], v["x_cg"], v["chord"], v["rho"], v["start_mode"],
               v["wake_model"], v["core_radius"], v["wake_merge"], v["shed_tol"], v["shed_max_iter"], v["kernels"],
               v["method"])
        if key != self._solver_key:  # a master may iterate in Initialization Mode: geometry once
            kernels = None if v["kernels"] == "auto" else v["kernels"]
            if (kernels or lib.compiled.default_kernels()) == "compiled" and lib.compiled.available():
                # the core makes the geometry too: the standalone FMU's, to the last bit
                x, y, name = lib.compiled.airfoil(v["airfoil"], v["n_panels"])
                airfoil = lib.Airfoil(x, y, name=name)
            else:
                airfoil = lib.Airfoil.from_spec(v["airfoil"], n_panels=v["n_panels"])
            merge = lib.panel_unsteady.MergeSettings(enabled=bool(v["wake_merge"]))
            self._solver = lib.UnsteadyPanelSolver(
                airfoil, hinge_x=self.param("hinge_x", *lib.flap.HINGE_RANGE), x_ref=self.param("x_cg", -1.0, 2.0),
                chord=self.param("chord", positive=True), rho=self.param("rho", positive=True),
                start=v["start_mode"], wake=v["wake_model"],
                core_radius=self.param("core_radius", positive=True),
                tol=self.param("shed_tol", positive=True), max_iter=v["shed_max_iter"], merge=merge, kernels=kernels,
                method=v["method"])
            self._solver_key = key
            if v["kernels"] == "auto" and self._solver.kernels == "numpy" and lib.compiled.why_not():
                self.log(f"the compiled model core did not load ({lib.compiled.why_not()}): the numpy "
                         "stages run, with the same results, 4 to 6 times slower", Fmi2Status.warning)
        span = self.param("span", positive=True)
        # Dynamic pressure times reference area, per (m/s)^2, and the chord: fixed after here.
        self._scale = (0.5 * v["rho"] * v["chord"] * span, v["chord"])
        self._flowing = False
        inputs = self.inputs()
        if self._airspeed(*inputs[:2], running=False) > 0:
            self._start(inputs)
        else:
            self._publish(None, *inputs[:2])
        self.model = self._solver

    def advance(self, t, h):
        inputs = self.inputs()
        u, w = inputs[0], inputs[1]
        if not self._flowing:
            if self._airspeed(u, w, running=False) > 0:
                self._start(inputs, h)
            else:
                self._publish(None, u, w)
            return
        if not u > 0.0:  # else the flow comes from ahead and has a speed
            self._airspeed(u, w, running=True)
        try:
            result = self.model.step(h, *inputs)
        except lib.ShedPanelConvergenceError as exc:
            raise StepDiscard(str(exc)) from None
        self._publish(result, u, w)

    @staticmethod
    def _airspeed(u, w, running):
        if u < 0:
            raise ValueError(f"reversed flow (u = {u} m/s, w = {w} m/s): the relative wind must come "
                             "from ahead of the leading edge (u >= 0)")
        speed = math.hypot(u, w)
        if running and speed <= 0:
            raise StepDiscard(f"airspeed is zero (u = {u}, w = {w}) after the flow has started")
        return speed

    def _start(self, inputs, h=None):
        """The flow starts: at the end of this step (steady) or from its beginning (impulsive)."""
        u, w = inputs[0], inputs[1]
        result = self._solver.initialize(*inputs)
        if result is None and h is not None:  # impulsive: the airfoil moves over this step
            try:
                result = self._solver.step(h, *inputs)
            except lib.ShedPanelConvergenceError as exc:
                raise StepDiscard(str(exc)) from None
        self._flowing = True
        self._publish(result, u, w)

    def save_model(self):
        return {"flowing": self._flowing, "solver": self.model.get_state() if self._flowing else None}

    def restore_model(self, saved):
        if not isinstance(saved, dict) or set(saved) != {"flowing", "solver"} or \
                not isinstance(saved["flowing"], bool):
            raise ValueError("the state's model is not a flow flag and a solver state")
        if saved["flowing"]:
            self.model.set_state(saved["solver"])
        elif saved["solver"] is not None:
            raise ValueError("the state holds a solver state but no flow")
        self._flowing = saved["flowing"]

    def _publish(self, r, u, w):
        if r is None:  # at rest, or the impulsive start at t = 0: no flow yet
            self._write(*(0.0,) * 6, math.atan2(w, u), math.hypot(u, w), *(0.0,) * 4)
            self.values["n_wake"] = self.values["shed_iterations"] = 0
            return
        area_q, chord = self._scale
        qs = area_q * (u * u + w * w)
        self._write(r.cl, r.cd, r.cm, r.cl_pressure, r.cd_pressure, r.cm_pressure, r.alpha, r.speed,
                    qs * r.cl, qs * r.cd, qs * chord * r.cm, r.gamma_bound)
        other = self.values.other  # Integers: not in the Real buffer
        other["n_wake"], other["shed_iterations"] = r.n_wake, r.iterations
