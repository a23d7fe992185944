"""TypicalSection FMU: the pitch–plunge section on springs (see airfoil_model.typical_section)."""
from __future__ import annotations

from ._lib import lib
from .glue import ModelSlave, Var

R, DEG = "rad", "deg"
# Outputs: the state, integrated over a step with the loads held (no direct feedthrough); in
# Initialization Mode the initial state, from the speed and the initial-state parameters.
KINEMATICS = ("V", "h_dot0", "alpha0")
VARIABLES = (
    Var("V", 1, "fixed", start=30.0, unit="m/s", description="flight speed (constant)", min=1e-9),
    Var("m", 2, "fixed", start=10.0, unit="kg", description="mass", min=1e-12),
    Var("S", 3, "fixed", start=0.5, unit="kg.m",
        description="static moment about the elastic axis, positive with the c.g. aft of it"),
    Var("I", 4, "fixed", start=1.0, unit="kg.m2", description="moment of inertia about the elastic axis", min=1e-12),
    Var("k_h", 5, "fixed", start=1e4, unit="N/m", description="plunge stiffness", min=1e-12),
    Var("k_alpha", 6, "fixed", start=1e3, unit="N.m/rad", description="pitch stiffness", min=1e-12),
    Var("c_h", 7, "fixed", start=0.0, unit="N.s/m", description="plunge damping", min=0.0),
    Var("c_alpha", 8, "fixed", start=0.0, unit="N.m.s/rad", description="pitch damping", min=0.0),
    Var("h0", 9, "fixed", start=0.0, unit="m", description="initial plunge, down"),
    Var("alpha0", 10, "fixed", start=0.0, unit=R, display_unit=DEG, description="initial pitch, nose up"),
    Var("h_dot0", 11, "fixed", start=0.0, unit="m/s", description="initial plunge rate, down"),
    Var("alpha_dot0", 12, "fixed", start=0.0, unit="rad/s", display_unit="deg/s", description="initial pitch rate"),
    Var("max_substep", 13, "fixed", start=0.001, unit="s", description="largest internal RK4 step", min=1e-12),
    Var("L", 14, "input", start=0.0, unit="N", description="lift, normal to the relative wind"),
    Var("M", 15, "input", start=0.0, unit="N.m", description="aerodynamic moment about the elastic axis, nose up"),
    Var("D", 16, "input", start=0.0, unit="N", optional=True, description="drag, along the relative wind"),
    Var("u", 17, "output", initial_depends=KINEMATICS, unit="m/s", description="body-axis x velocity at the EA"),
    Var("w", 18, "output", initial_depends=KINEMATICS, unit="m/s", description="body-axis z velocity (down) at the EA"),
    Var("q", 19, "output", initial_depends=("alpha_dot0",), unit="rad/s", display_unit="deg/s",
        description="pitch rate, nose up"),
    Var("theta", 20, "output", initial_depends=("alpha0",), unit=R, display_unit=DEG, description="pitch angle"),
    Var("plunge", 21, "output", initial_depends=("h0",), unit="m", description="plunge h, down"),
    Var("pitch", 22, "output", initial_depends=("alpha0",), unit=R, display_unit=DEG, description="pitch alpha"),
    Var("plunge_rate", 23, "output", initial_depends=("h_dot0",), unit="m/s", description="plunge rate, down"),
    Var("pitch_rate", 24, "output", initial_depends=("alpha_dot0",), unit="rad/s", display_unit="deg/s",
        description="pitch rate"),
)


class TypicalSection(ModelSlave):
    """Pitch–plunge typical section at constant speed, RK4 with the loads held over a step."""

    VARIABLES = VARIABLES
    description = "Aeroelastic typical section: pitch and plunge springs at the elastic axis, classical RK4"

    def build(self):
        v = self.values
        params = lib.typical_section.SectionParameters(
            V=v["V"], m=v["m"], S=v["S"], I=v["I"], k_h=v["k_h"], k_alpha=v["k_alpha"], c_h=v["c_h"],
            c_alpha=v["c_alpha"])
        self.model = lib.typical_section.TypicalSection(params, v["h0"], v["alpha0"], v["h_dot0"], v["alpha_dot0"],
                                                         max_substep=v["max_substep"])
        self.values.update(self.model.outputs())  # the initial state, known in Initialization Mode

    def advance(self, t, h):
        self.model.step(h, *self.inputs())  # L, M, D
        self.publish(**self.model.outputs())
