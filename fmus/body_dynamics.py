"""BodyDynamics FMU: the airfoil as a rigid body in the vertical plane (RK4)."""
from __future__ import annotations

from ._lib import lib
from .glue import ModelSlave, Var

R, DEG = "rad", "deg"
_load_factor = lib.dynamics.load_factor
# Outputs: the state, integrated over a step with the loads held (no direct feedthrough); in
# Initialization Mode the initial state, from the initial-state parameters alone.
VARIABLES = (
    Var("m", 1, "fixed", start=84.57, unit="kg", description="mass", min=1e-9),
    Var("I", 2, "fixed", start=6.38e4, unit="kg.m2", description="pitch moment of inertia", min=1e-12),
    Var("rho", 3, "fixed", start=lib.dynamics.RHO_SEA_LEVEL, unit="kg/m3", description="air density", min=1e-9),
    Var("chord", 4, "fixed", start=1.0, unit="m", description="reference chord", min=1e-6),
    Var("span", 5, "fixed", start=1.0, unit="m", description="reference span", min=1e-6),
    Var("g", 6, "fixed", start=lib.dynamics.G0, unit="m/s2", description="gravitational acceleration", min=0.0),
    Var("u0", 7, "fixed", start=55.7, unit="m/s", description="initial body-axis x velocity"),
    Var("w0", 8, "fixed", start=0.0, unit="m/s", description="initial body-axis z velocity (down)"),
    Var("q0", 9, "fixed", start=0.0, unit="rad/s", display_unit="deg/s", description="initial pitch rate"),
    Var("theta0", 10, "fixed", start=0.0, unit=R, display_unit=DEG, description="initial pitch angle"),
    Var("x0", 11, "fixed", start=0.0, unit="m", description="initial earth-axis position forward"),
    Var("h0", 12, "fixed", start=1000.0, unit="m", description="initial altitude"),
    Var("max_substep", 13, "fixed", start=0.01, unit="s", description="largest internal RK4 step", min=1e-9),
    Var("CL", 14, "input", start=0.0, unit="1", description="lift coefficient"),
    Var("CD", 15, "input", start=0.0, unit="1", description="drag coefficient"),
    Var("CM", 16, "input", start=0.0, unit="1", description="moment coefficient about the c.g., nose up"),
    Var("u", 17, "output", initial_depends=('u0',), unit="m/s", description="body-axis x velocity"),
    Var("w", 18, "output", initial_depends=('w0',), unit="m/s", description="body-axis z velocity (down)"),
    Var("q", 19, "output", initial_depends=('q0',), unit="rad/s", display_unit="deg/s",
        description="pitch rate, nose up"),
    Var("theta", 20, "output", initial_depends=('theta0',), unit=R, display_unit=DEG,
        description="pitch angle, nose up"),
    Var("x", 21, "output", initial_depends=('x0',), unit="m", description="earth-axis position forward"),
    Var("z", 22, "output", initial_depends=('h0',), unit="m", description="earth-axis position down (z = -h)"),
    Var("h", 23, "output", initial_depends=('h0',), unit="m", description="altitude"),
    Var("h_dot", 24, "output", initial_depends=('u0', 'w0', 'theta0'), unit="m/s", description="climb rate"),
    Var("alpha", 25, "output", initial_depends=('u0', 'w0'), unit=R, display_unit=DEG, description="angle of attack"),
    Var("V", 26, "output", initial_depends=('u0', 'w0'), unit="m/s", description="airspeed", min=0.0),
    # The loads held over the last step (no direct feedthrough: set inputs act at the next step).
    Var("n_z", 27, "output", initial_depends=("u0", "w0", "CL", "CD", "m", "g", "rho", "chord", "span"), unit="1",
        description="normal load factor: aerodynamic force normal to the chord over the weight, last step's loads"),
)


class BodyDynamics(ModelSlave):
    """Longitudinal rigid-body equations of motion (see airfoil_model.dynamics)."""

    VARIABLES = VARIABLES
    description = "2-D rigid-body flight dynamics in body axes, classical RK4"

    _write = None  # sets OUTPUT_NAMES and n_z

    def build(self):
        self._write = self.output_writer((*lib.dynamics.OUTPUT_NAMES, "n_z"))
        v = self.values
        params = lib.dynamics.BodyParameters(
            mass=v["m"], inertia=v["I"], rho=v["rho"], chord=v["chord"], span=v["span"], g=v["g"])
        self.model = lib.dynamics.RigidBody2D(params, v["u0"], v["w0"], v["q0"], v["theta0"], v["x0"],
                                               v["h0"], max_substep=v["max_substep"])
        self._publish(self.inputs())  # the initial state, known in Initialization Mode

    def advance(self, t, h):
        loads = self.inputs()  # CL, CD, CM
        self.model.step(h, *loads)
        self._publish(loads)

    def _publish(self, loads):
        """The state's outputs and the load factor under ``loads`` (CL, CD, CM)."""
        model = self.model
        out = model.output_values()
        self._write(*out, _load_factor(out, loads[0], loads[1], model.params))
