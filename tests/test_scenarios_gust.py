"""Scenarios G2 and G3: gusts through the Aerodynamics FMU (Küssner's problem; a 1 - cos gust in flight)."""
import copy

import numpy as np
import pytest

from orchestrator.cli import scenario_path
from orchestrator.master import Master
from orchestrator.scenario import load
from tests.reference.unsteady_theory import kussner


def _scenario(name, built_fmus):
    return load(scenario_path(name), lambda fmu, base: built_fmus[fmu])[0]


@pytest.mark.slow
def test_G2_sharp_edged_gust_through_the_fmu_follows_kussner(built_fmus):
    """(G2) The FMU's CL after a sharp-edged gust, over its steady value, is within 0.03 of Küssner for s in [1, 20]."""
    system = _scenario("G2", built_fmus)
    r = Master(system).run()
    steady = copy.deepcopy(system)
    steady.signals = {}
    steady.components[0].parameters["w_gust"] = 0.5  # the steady start inside the gust
    steady.stop = steady.step
    cl_steady = Master(steady).run().column("aero.CL")[0]
    v, b, h = 50.0, 0.5, system.step
    t, cl = r.time[1:], r.column("aero.CL")[1:]
    s = v * (t - 0.5 * h) / b  # the front's centre reaches the leading edge half a step in
    keep = s >= 1.0
    err = cl[keep] / cl_steady - np.array([kussner(x) for x in s[keep]])
    assert np.max(np.abs(err)) < 0.03 and s[-1] >= 19.9
    assert r.column("aero.CL")[0] == pytest.approx(0.0, abs=1e-12)  # zero incidence before the gust
