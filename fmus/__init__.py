"""FMI 2.0 co-simulation adapters (pythonfmu) over :mod:`airfoil_model`.

Thin adapters only: the physics lives in ``airfoil_model``.
"""
