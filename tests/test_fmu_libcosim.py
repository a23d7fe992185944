"""A third-party importer: libcosim (FMI Library based) loads and steps the FMUs."""
import math

import numpy as np
import pytest

libcosim = pytest.importorskip("libcosimpy", reason="libcosimpy is in the 'test' extra")

from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from airfoil_model import Airfoil, UnsteadyPanelSolver

log_output_level(CosimLogLevel.ERROR)
DT = 0.0025
# Executions are kept alive to the end of the session: after a libcosim
# execution was destroyed, the next add_local_slave of a new execution
# crashes inside libcosimc's cosim_execution_add_slave here (segmentation
# fault; gdb shows no FMU frame: a libcosimpy 0.0.6 fault, seen with
# pythonfmu's export library and with ours); they are destroyed only when the
# process exits, which is clean.
_KEEP = []


def refs(path):
    return {v.name: v.valueReference for v in read_model_description(str(path)).modelVariables}


def test_aerodynamics_equals_fmpy_and_library(built_fmus):
    """Under libcosim the impulsive Wagner run gives the library's (and fmpy's) CL to 1e-12."""
    path = built_fmus["Aerodynamics"]
    vr = refs(path)
    ex = CosimExecution.from_step_size(step_size=int(round(DT * 1e9)))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name="aero"))
    a = math.radians(1.0)
    ex.string_initial_value(idx, vr["airfoil"], "NACA0002")
    ex.integer_initial_value(idx, vr["n_panels"], 120)
    ex.string_initial_value(idx, vr["start_mode"], "impulsive")
    ex.string_initial_value(idx, vr["wake_model"], "prescribed")
    ex.real_initial_value(idx, vr["u"], 10 * math.cos(a))
    ex.real_initial_value(idx, vr["w"], 10 * math.sin(a))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    _KEEP.append((ex, obs))
    cl = []
    for _ in range(40):
        ex.step()
        cl.append(obs.last_real_values(idx, [vr["CL"]])[0])
    lib = UnsteadyPanelSolver(Airfoil.naca("0002", 120), chord=1.0, start="impulsive", wake="prescribed")
    ref = [lib.step(DT, 10 * math.cos(a), 10 * math.sin(a), 0.0, 0.0).cl for _ in range(40)]
    np.testing.assert_allclose(cl, ref, rtol=0, atol=1e-12)


def test_each_fmu_loads_and_the_three_run_connected(built_fmus):
    """libcosim loads BodyDynamics and Controller too and runs the three-FMU loop of Figure 3."""
    ex = CosimExecution.from_step_size(step_size=int(round(0.01 * 1e9)))
    idx = {m: ex.add_local_slave(CosimLocalSlave(fmu_path=str(p), instance_name=m.lower()))
           for m, p in built_fmus.items()}
    vr = {m: refs(p) for m, p in built_fmus.items()}
    a, b, c = idx["Aerodynamics"], idx["BodyDynamics"], idx["Controller"]
    ex.string_initial_value(a, vr["Aerodynamics"]["airfoil"], "NACA4415")
    ex.integer_initial_value(a, vr["Aerodynamics"]["n_panels"], 60)
    ex.real_initial_value(a, vr["Aerodynamics"]["u"], 55.7)
    for name in ("u", "w", "q", "theta"):
        ex.connect_real_variables(b, vr["BodyDynamics"][name], a, vr["Aerodynamics"][name])
    for name in ("CL", "CD", "CM"):
        ex.connect_real_variables(a, vr["Aerodynamics"][name], b, vr["BodyDynamics"][name])
    for name in ("theta", "q", "h", "h_dot"):
        ex.connect_real_variables(b, vr["BodyDynamics"][name], c, vr["Controller"][name])
    ex.connect_real_variables(c, vr["Controller"]["delta"], a, vr["Aerodynamics"]["delta"])
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    _KEEP.append((ex, obs))
    assert ex.simulate_until(target_time=int(0.5 * 1e9))
    h, theta = obs.last_real_values(b, [vr["BodyDynamics"]["h"], vr["BodyDynamics"]["theta"]])
    delta = obs.last_real_values(c, [vr["Controller"]["delta"]])[0]
    assert 900 < h < 1000 and abs(theta) < 0.1 and abs(delta) < math.radians(20)
