"""Steady polars through an Aerodynamics FMU (a scenario's ``[sweep]`` table): one short
steady-start run per (alpha, delta)."""
from __future__ import annotations

import copy
import math

from .master import Master
from .results import Result


def run_polar_sweep(system, sweep: dict) -> Result:
    """CL and CM of ``sweep['component']`` for every alpha x delta (radians) at ``speed`` [m/s].

    Each point is a one-step run from the steady start, so its loads are the
    steady loads of the shape with that flap angle, as the FMU computes them.
    """
    comp = sweep["component"]
    result = Result(names=["alpha_deg", "delta_deg", f"{comp}.CL", f"{comp}.CM"])
    stats = {"points": 0, "wall_time": 0.0}
    for alpha in sweep["alpha"]:
        for delta in sweep["delta"]:
            point = copy.deepcopy(system)
            point.stop = point.start + point.step
            point.record = list(point.record) + [(comp, "CL"), (comp, "CM")]
            for c in point.components:
                if c.name == comp:
                    c.parameters.update(u=sweep["speed"] * math.cos(alpha), w=sweep["speed"] * math.sin(alpha),
                                        q=0.0, theta=0.0, delta=delta, start_mode="steady")
            r = Master(point).run()
            result.add(float(len(result.times)), [math.degrees(alpha), math.degrees(delta),
                                                  r.column(f"{comp}.CL")[0], r.column(f"{comp}.CM")[0]])
            stats["points"] += 1
            stats["wall_time"] += r.stats["wall_time"]
    result.stats = stats
    result.settings = {"sweep": {"component": comp, "speed": sweep["speed"],
                                 "alpha_deg": [math.degrees(a) for a in sweep["alpha"]],
                                 "delta_deg": [math.degrees(d) for d in sweep["delta"]]}}
    return result
