"""Sharp-edged gust (Küssner) benchmark: the unsteady solver's response against Küssner's function.

Run: ``python benchmarks/gust.py``. Steady start at zero incidence, planar (prescribed) wake, a
gust of 0.01 V whose front reaches the leading edge in the first step; CL over its steady value
in the gust against Küssner's function (from the Sears function, tests/reference). Prints the
largest error for s in [1, 20] semi-chords and the mean error while the front crosses the chord
(s in [1, 2]) for sections of 1-12 % thickness, panel counts and steps.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from tests.reference.unsteady_theory import kussner
from tests.test_unsteady_gust import gust_response


def main() -> None:
    print(f"{'section':>8} {'panels':>6} {'ds':>5} {'max |err| s=1..20':>18} {'mean err s=1..2':>16} "
          f"{'err s=5':>8} {'err s=20':>9} {'wall':>6}")
    for section, n, ds in (("0001", 640, 0.05), ("0002", 320, 0.05), ("0002", 640, 0.05), ("0002", 640, 0.1),
                           ("0004", 160, 0.05), ("0004", 640, 0.05), ("0006", 320, 0.05), ("0012", 320, 0.05)):
        t0 = time.perf_counter()
        s, ratio = gust_response(section, n, ds=ds)
        wall = time.perf_counter() - t0
        keep = s >= 1.0
        err = ratio[keep] - np.array([kussner(x) for x in s[keep]])
        crossing = s[keep] <= 2.0
        e5, e20 = (err[np.argmin(np.abs(s[keep] - x))] for x in (5.0, 20.0))
        print(f"{'NACA ' + section:>8} {n:6d} {ds:5.2f} {np.max(np.abs(err)):18.4f} {np.mean(err[crossing]):+16.4f} "
              f"{e5:+8.4f} {e20:+9.4f} {wall:5.1f}s")


if __name__ == "__main__":
    main()
