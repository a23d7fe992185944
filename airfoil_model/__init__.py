"""Physics of a 2-D airfoil with a trailing-edge flap: geometry, panel methods,
rigid-body dynamics and controllers, in plain numpy/scipy (no FMI here).

Units: SI and radians inside; chord units for geometry; degrees only where a
parameter name ends in ``_deg``.
"""
from . import compiled, control, dynamics, flap, typical_section, wake
from .errors import AirfoilError
from .geometry import Airfoil
from .panel_steady import SteadyPanelSolver, SteadySolution
from .panel_unsteady import ShedPanelConvergenceError, UnsteadyPanelSolver, UnsteadyStep

# The submodules are part of the API: the FMUs use them by attribute.
__all__ = ["AirfoilError", "Airfoil", "ShedPanelConvergenceError", "SteadyPanelSolver", "SteadySolution",
           "UnsteadyPanelSolver", "UnsteadyStep", "compiled", "control", "dynamics", "flap", "typical_section",
           "wake"]
