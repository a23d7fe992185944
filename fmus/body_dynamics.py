"""BodyDynamics FMU: the airfoil as a rigid body in the vertical plane (RK4)."""
from __future__ import annotations

from ._lib import lib
from .glue import ModelSlave, Var

R, DEG = "rad", "deg"
VARIABLES = (
    Var("m", "fixed", start=84.57, unit="kg", description="mass", min=1e-9),
    Var("I", "fixed", start=6.38e4, unit="kg.m2", description="pitch moment of inertia", min=1e-12),
    Var("rho", "fixed", start=1.0, unit="kg/m3", description="air density", min=1e-9),
    Var("chord", "fixed", start=1.0, unit="m", description="reference chord", min=1e-6),
    Var("span", "fixed", start=1.0, unit="m", description="reference span", min=1e-6),
    Var("g", "fixed", start=9.80665, unit="m/s2", description="gravitational acceleration", min=0.0),
    Var("u0", "fixed", start=55.7, unit="m/s", description="initial body-axis x velocity"),
    Var("w0", "fixed", start=0.0, unit="m/s", description="initial body-axis z velocity (down)"),
    Var("q0", "fixed", start=0.0, unit="rad/s", display_unit="deg/s", description="initial pitch rate"),
    Var("theta0", "fixed", start=0.0, unit=R, display_unit=DEG, description="initial pitch angle"),
    Var("x0", "fixed", start=0.0, unit="m", description="initial earth-axis position forward"),
    Var("h0", "fixed", start=1000.0, unit="m", description="initial altitude"),
    Var("max_substep", "fixed", start=0.01, unit="s", description="largest internal RK4 step", min=1e-9),
    Var("CL", "input", start=0.0, unit="1", description="lift coefficient"),
    Var("CD", "input", start=0.0, unit="1", description="drag coefficient"),
    Var("CM", "input", start=0.0, unit="1", description="moment coefficient about the c.g., nose up"),
    Var("u", "output", unit="m/s", description="body-axis x velocity"),
    Var("w", "output", unit="m/s", description="body-axis z velocity (down)"),
    Var("q", "output", unit="rad/s", display_unit="deg/s", description="pitch rate, nose up"),
    Var("theta", "output", unit=R, display_unit=DEG, description="pitch angle, nose up"),
    Var("x", "output", unit="m", description="earth-axis position forward"),
    Var("z", "output", unit="m", description="earth-axis position down (z = -h)"),
    Var("h", "output", unit="m", description="altitude"),
    Var("h_dot", "output", unit="m/s", description="climb rate"),
    Var("alpha", "output", unit=R, display_unit=DEG, description="angle of attack"),
    Var("V", "output", unit="m/s", description="airspeed", min=0.0),
)


class BodyDynamics(ModelSlave):
    """Longitudinal rigid-body equations of motion (see airfoil_model.dynamics)."""

    VARIABLES = VARIABLES
    # In Initialization Mode the outputs are the initial state: the parameters alone.
    INITIAL_DEPENDENCIES = {
        "u": ("u0",), "w": ("w0",), "q": ("q0",), "theta": ("theta0",), "x": ("x0",), "z": ("h0",),
        "h": ("h0",), "h_dot": ("u0", "w0", "theta0"), "alpha": ("u0", "w0"), "V": ("u0", "w0")}
    description = "2-D rigid-body flight dynamics in body axes, classical RK4"

    def build(self):
        v = self.values
        params = lib.dynamics.BodyParameters(
            mass=v["m"], inertia=v["I"], rho=v["rho"], chord=v["chord"], span=v["span"], g=v["g"])
        self.model = lib.dynamics.RigidBody2D(params, v["u0"], v["w0"], v["q0"], v["theta0"], v["x0"],
                                               v["h0"], max_substep=v["max_substep"])
        self.values.update(self.model.outputs())  # the initial state, known in Initialization Mode

    def advance(self, t, h):
        self.model.step(h, *self.inputs())  # CL, CD, CM
        # outputs() lists u, w, q, theta, x, z, h, h_dot, alpha, V: the declaration order
        self.publish(self.model.outputs().values())
