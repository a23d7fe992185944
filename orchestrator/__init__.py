"""Co-simulation master, scenarios, results and the ``airfoil-cosim`` CLI.

The master speaks only FMI; only :mod:`orchestrator.cli` imports the physics
library, to dispatch library commands such as ``polar``.
"""
__version__ = "0.1.0"
