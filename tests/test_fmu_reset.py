"""fmi2Reset: back to the state after instantiation, for every FMU (FMI 2.0 requires it)."""
import pytest
from fmpy.fmi1 import FMICallException

from tests.fmu_helpers import OpenFMU

RUNS = {
    "Aerodynamics": ({"airfoil": "NACA0012", "n_panels": 40, "u": 20.0, "w": 1.0}, ["CL", "CM", "Gamma"]),
    "BodyDynamics": ({"u0": 50.0, "theta0": 0.05, "CL": 0.4, "CM": 0.01}, ["u", "w", "q", "theta", "h"]),
    "Controller": ({"mode": "pid", "theta": -0.02, "q": 0.01}, ["delta"]),
}


def run(f, params, outputs, steps=5):
    f.initialize(**params)
    values = []
    for k in range(steps):
        f.fmu.doStep(k * 0.01, 0.01)
        values.append(f.get(*outputs))
    f.fmu.terminate()
    return values


@pytest.mark.parametrize("model", sorted(RUNS))
def test_reset_replays_the_first_run_bit_for_bit(flavour_fmus, model):
    """After fmi2Reset the same calls give exactly the first run's outputs (no state survives)."""
    params, outputs = RUNS[model]
    f = OpenFMU(flavour_fmus[model])
    try:
        first = run(f, params, outputs)
        f.fmu.reset()
        assert run(f, params, outputs) == first
    finally:
        f.fmu.freeInstance()


def test_reset_forgets_parameters_and_recovers_from_a_failed_initialization(flavour_fmus):
    """A reset after a failed initialization gives start values again and a working instance."""
    f = OpenFMU(flavour_fmus["Aerodynamics"])
    try:
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(airfoil="bogus", chord=2.0)
        with pytest.raises(FMICallException):
            f.fmu.exitInitializationMode()
        f.fmu.reset()
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()  # (values are read from Initialization Mode on: FMI 2.0)
        assert f.get("chord") == 1.0 and f.fmu.getString([f.vr["airfoil"]]) == [b"NACA4415"]
        f.set(n_panels=40, u=20.0)
        f.fmu.exitInitializationMode()
        f.fmu.doStep(0.0, 0.01)
        assert 0.3 < f.get("CL") < 0.6  # NACA 4415 at 0 deg: CL about 0.45 (steady start)
    finally:
        f.close()
