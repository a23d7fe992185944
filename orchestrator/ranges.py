"""Lists of values from the command line and sweep files (``START:STOP:STEP`` or ``A,B,C``), and
the error of a sweep that cannot run: light enough for every command (``polar --alpha`` too)."""
from __future__ import annotations

import math

from .system import ScenarioError

MAX_VARIANTS = 1_000_000  # values of one list, points of one design


class SweepError(ScenarioError):
    """A sweep that cannot run (message names the varied name, value or file)."""


def parse_range(text: str, label: str) -> list[float]:
    """Numbers from ``START:STOP:STEP`` (STOP included) or ``A,B,C``.

    Parameters
    ----------
    text : str
        The values, in the unit of the name they are for.
    label : str
        What they are for, for messages (``--vary ctrl.kp``).

    Raises
    ------
    SweepError
        Not numbers, a non-finite value, a zero step, a step that does not reach STOP from
        START, an empty list, or more than a million values.
    """
    text = text.strip()
    try:
        parts = [float(p) for p in text.split(":")] if ":" in text else None
        values = None if parts else [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise SweepError(f"{label} {text!r}: expected START:STOP:STEP or A,B,C") from None
    if parts is not None:
        if len(parts) != 3:
            raise SweepError(f"{label} {text!r}: expected START:STOP:STEP or A,B,C")
        start, stop, step = parts
        if step == 0 or not all(map(math.isfinite, parts)):
            raise SweepError(f"{label} {text!r}: STEP must be finite and non-zero")
        count = (stop - start) / step
        if count < -1e-9:
            raise SweepError(f"{label} {text!r}: STEP {step:g} does not go from {start:g} to {stop:g} "
                             "(empty range)")
        n = int(math.floor(count + 1e-9)) + 1
        if n > MAX_VARIANTS:
            raise SweepError(f"{label} {text!r}: {n} values is more than {MAX_VARIANTS}")
        return [round(start + k * step, 12) for k in range(n)]
    if not values:
        raise SweepError(f"{label} {text!r}: no values (empty range)")
    if not all(map(math.isfinite, values)):
        raise SweepError(f"{label} {text!r}: values must be finite")
    return values
