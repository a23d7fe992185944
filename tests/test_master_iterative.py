"""The iterative (strongly coupled) algorithm: a light typical section that explicit coupling cannot fly."""
import copy
import math

import numpy as np
import pytest

from orchestrator.cli import scenario_path
from orchestrator.master import Master, RunError
from orchestrator.scenario import load

B = 0.5  # semi-chord [m]
# Mass ratio 0.5 at 8 m/s: far below flutter, and below the divergence speed of so soft a pitch
# spring (k_alpha > e dL/dalpha with the EA 0.15 chord behind the quarter chord).
MU_LIGHT, V_LIGHT = 0.5, 8.0


def light_section(built_fmus, mu: float, ds: float, stop: float = 0.3, algorithm: str = "iterative",
                  speed: float = V_LIGHT):
    """G1's section made light (mass ratio mu, same frequencies and geometry), at a speed [m/s],
    with dt = ds b / speed."""
    system = load(scenario_path("G1"), lambda name, base: built_fmus[name])[0]
    system = copy.deepcopy(system)
    sec = next(c for c in system.components if c.name == "sec").parameters
    scale = mu / 20.0
    for key in ("m", "S", "I", "k_h", "k_alpha"):
        sec[key] *= scale
    sec["V"] = speed
    system.step = ds * B / speed
    sec["max_substep"] = system.step
    system.stop, system.algorithm, system.tolerance = stop, algorithm, 1e-6
    return system


@pytest.mark.slow
def test_explicit_coupling_fails_where_iteration_converges(built_fmus):
    """At mass ratio 1/2 the aerodynamic added mass makes Gauss–Seidel diverge; iterating each step does not."""
    with pytest.raises(RunError, match="FMU aero"):
        Master(light_section(built_fmus, MU_LIGHT, 0.2, algorithm="gauss-seidel")).run()
    r = Master(light_section(built_fmus, MU_LIGHT, 0.2)).run()
    pitch = r.column("sec.pitch")
    assert np.max(np.abs(pitch)) <= math.radians(1.0) * (1 + 1e-9) and abs(pitch[-1]) < math.radians(1.0)
    assert 2 <= r.stats["iterations_mean"] <= 12 and r.stats["iterations_max"] <= 20


@pytest.mark.slow
def test_iterative_solution_converges_with_the_step(built_fmus):
    """The strongly coupled pitch response approaches its small-step solution as the step shrinks."""
    ref = Master(light_section(built_fmus, MU_LIGHT, 0.025)).run()
    errors = []
    for ds in (0.4, 0.2, 0.1):
        r = Master(light_section(built_fmus, MU_LIGHT, ds)).run()
        p = np.interp(ref.time, r.time, r.column("sec.pitch"))
        errors.append(np.max(np.abs(p - ref.column("sec.pitch"))))
    assert errors[0] > 1.5 * errors[1] > 2.25 * errors[2] and errors[2] < 0.05 * math.radians(1.0)


def test_a_coupling_that_does_not_converge_names_its_variables(built_fmus):
    """One pass allowed at a tight tolerance: the run stops, naming the time and the unconverged variables."""
    system = light_section(built_fmus, 5.0, 0.2, stop=0.05)
    system.max_iterations = 1
    with pytest.raises(RunError, match=r"coupling did not converge in 1 iterations at t = 0 s .*aero\.L") as exc:
        Master(system).run()
    assert exc.value.result.times == [0.0]  # the results so far are kept
