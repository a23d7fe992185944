"""Exception types of the airfoil model library, and the check of saved model states that raises them."""
from __future__ import annotations

import math


class AirfoilError(ValueError):
    """Bad airfoil input: a file, a designation, a parameter or a geometry.

    Messages name the offending file and line, or the parameter and its
    value, so that the caller can fix the input without a debugger.
    """


def saved_numbers(saved, count: int, what: str) -> list[float]:
    """A saved model state of ``count`` finite numbers as floats, or AirfoilError naming ``what``
    and the first value that is not (a state is data from outside: it is checked like a value set)."""
    try:
        values = [float(x) for x in saved] if not isinstance(saved, (str, bytes, dict)) else None
    except (TypeError, ValueError):
        values = None
    if values is None or len(values) != count:
        raise AirfoilError(f"{what} must be {count} numbers")
    for x in values:
        if not math.isfinite(x):
            raise AirfoilError(f"{what} value {x!r} is not finite")
    return values
