"""Typical-section benchmark: G1's flutter speed against Theodorsen, and strong against explicit coupling.

Run: ``python benchmarks/flutter.py``. (1) Scenario G1 (NACA 0004, 160 panels, mu = 20) at speeds
around Theodorsen's flutter speed (k-method, tests/reference/flutter.py): the logarithmic decrement
and frequency of the pitch peaks from 1 to 3 s, the interpolated zero crossing against theory. (2) The
same section made light (mu = 5 and 1 at 10 m/s, 1/2 at 8 m/s) with Gauss–Seidel and the iterative algorithm
at several steps: stable or not, the largest pitch error against the iterative run at ds = 0.025
semi-chords, and iterations per step.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from fmus.build import ensure_built
from orchestrator.master import Master, RunError
from orchestrator.sweep import Metric, metrics_of
from tests.reference.flutter import flutter_k_method
from tests.test_flutter import MU, OMEGA_ALPHA, R2, SIGMA, X_ALPHA, A, B
from tests.test_master_iterative import light_section

FMU_DIR = Path(__file__).resolve().parents[1] / "build" / "fmus"


def flutter(fmus) -> None:
    import copy

    from orchestrator.cli import scenario_path
    from orchestrator.scenario import load
    u_f, w_f = flutter_k_method(A, X_ALPHA, R2, SIGMA, MU)
    u_f, w_f = u_f * B * OMEGA_ALPHA, w_f * OMEGA_ALPHA
    print(f"Theodorsen (k-method): U_F = {u_f:.2f} m/s ({u_f / (B * OMEGA_ALPHA):.4f} b w_alpha), "
          f"w_F = {w_f:.2f} rad/s ({w_f / OMEGA_ALPHA:.4f} w_alpha)")
    base = load(scenario_path("G1"), lambda name, b: fmus[name])[0]
    metrics = [Metric("dec", "sec.pitch", "decrement", (1.0, 3.0)),
               Metric("freq", "sec.pitch", "frequency", (1.0, 3.0))]
    speeds = [u_f * f for f in (0.90, 0.94, 0.97, 1.0, 1.03)]  # at 1.06 the pitch passes 30 deg in 3 s
    dec, freq = [], []
    for v in speeds:
        system = copy.deepcopy(base)
        next(c for c in system.components if c.name == "sec").parameters["V"] = v
        t0 = time.perf_counter()
        m = metrics_of(Master(system).run(), metrics)
        dec.append(m["dec"])
        freq.append(m["freq"])
        print(f"  V = {v:6.2f} m/s ({v / u_f:.2f} U_F): decrement {m['dec']:+.4f}, {m['freq']:.2f} rad/s "
              f"({time.perf_counter() - t0:.1f} s)")
    k = next(i for i in range(len(dec) - 1) if dec[i] > 0 >= dec[i + 1])
    frac = dec[k] / (dec[k] - dec[k + 1])
    speed = speeds[k] + frac * (speeds[k + 1] - speeds[k])
    omega = freq[k] + frac * (freq[k + 1] - freq[k])
    print(f"G1 flutter: {speed:.2f} m/s ({(speed / u_f - 1) * 100:+.1f} %), {omega:.2f} rad/s "
          f"({(omega / w_f - 1) * 100:+.1f} %) (goal: within 3 %)")


def coupling(fmus) -> None:
    for mu, speed in ((5.0, 10.0), (1.0, 10.0), (0.5, 8.0)):
        ref = Master(light_section(fmus, mu, 0.025, stop=0.5, speed=speed)).run()
        print(f"light section mu = {mu:g}, V = {speed:g} m/s, 0.5 s:")
        for algorithm in ("gauss-seidel", "iterative"):
            for ds in (0.025, 0.1, 0.2, 0.5):
                system = light_section(fmus, mu, ds, stop=0.5, algorithm=algorithm, speed=speed)
                t0 = time.perf_counter()
                try:
                    r = Master(system).run()
                except RunError as exc:
                    print(f"  {algorithm:13s} ds {ds:5.3f}: FAILED at {exc.result.times[-1]:.4f} s "
                          f"({str(exc)[:90]}...)")
                    continue
                p = np.interp(ref.time, r.time, r.column("sec.pitch"))
                err = np.max(np.abs(p - ref.column("sec.pitch"))) / math.radians(1.0)
                its = r.stats.get("iterations_mean")
                print(f"  {algorithm:13s} ds {ds:5.3f}: max pitch error {err:.4f} of the 1 deg release"
                      + (f", {its:.2f} iterations per step" if its else "")
                      + f" ({time.perf_counter() - t0:.1f} s)")


def main() -> None:
    fmus = {p.stem: p for p in ensure_built(FMU_DIR)}
    flutter(fmus)
    coupling(fmus)


if __name__ == "__main__":
    main()
