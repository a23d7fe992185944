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


@pytest.mark.slow
def test_G3_gust_load_factor_follows_pratts_alleviation(built_fmus):
    """(G3) A 1 - cos gust of 25 chords raises n_z by Pratt's alleviated load K_g rho V a U / (2 W/S), within 15 %."""
    import math

    from airfoil_model import Airfoil, SteadyPanelSolver
    system = _scenario("G3", built_fmus)
    r = Master(system).run()
    t, n = r.time, r.column("body.n_z")
    body = next(c for c in system.components if c.name == "body").parameters
    aero = next(c for c in system.components if c.name == "aero").parameters
    # The section's own lift slope near its trimmed incidence (the steady solver, same panels).
    af = Airfoil.naca("4415", aero["n_panels"]).with_flap(0.75, 9.72)
    polar = SteadyPanelSolver(af).polar([5.0, 7.0])
    slope = (polar["cl"][1] - polar["cl"][0]) / math.radians(2.0)
    wing_loading = body["m"] * body["g"] / (aero["chord"] * aero["span"])
    mu_g = 2 * wing_loading / (aero["rho"] * aero["chord"] * slope * body["g"])
    k_g = 0.88 * mu_g / (5.3 + mu_g)
    v = 55.67
    dn_pratt = k_g * aero["rho"] * v * slope * 5.0 / (2 * wing_loading)
    before = (t > 95.0) & (t < 100.0)
    dn = n[t >= 100.0].max() - n[before].mean()
    assert dn == pytest.approx(dn_pratt, rel=0.15)
    assert dn < aero["rho"] * v * slope * 5.0 / (2 * wing_loading)  # less than the quasi-steady load
    h = r.column("body.h")
    assert 0.5 < h[t >= 100.0].max() - h[before].mean() < 5.0  # thrown up by a few metres ...
    assert abs(h[-1] - 1000.0) < 1.0  # ... and back at the held altitude
    theta = r.column("body.theta")
    assert np.ptp(theta[t >= 100.0]) < math.radians(0.2)  # the pitch loop holds
