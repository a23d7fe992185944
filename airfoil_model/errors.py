"""Exception types of the airfoil model library."""


class AirfoilError(ValueError):
    """Bad airfoil input: a file, a designation, a parameter or a geometry.

    Messages name the offending file and line, or the parameter and its
    value, so that the caller can fix the input without a debugger.
    """
