"""The Aerodynamics FMU's own steady loads: exact Kármán–Trefftz sections to the polar's accuracy,
one lift for one flow (the FMU after a steady start = the polar), and the paper's Hess–Smith sheet
kept by a parameter."""
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from airfoil_model import Airfoil, SteadyPanelSolver, UnsteadyPanelSolver
from tests.factories import kt_airfoil, selig_text
from tests.fmu_helpers import OpenFMU
from tests.reference.karman_trefftz import KarmanTrefftz
from tests.test_steady_exact import FAMILY_ALPHAS, FAMILY_MU, FAMILY_TE_DEG

V = 30.0
GOAL_CL = {100: 3e-3, 200: 1.5e-3}  # of max(|CL|, 1)
GOAL_CM = 2e-3


def exact_loads(kt, alphas_deg):
    a = np.radians(alphas_deg)
    return np.array([kt.cl(x) for x in a]), np.array([kt.cm(x) for x in a])


def steady_start(solver, alpha):
    return solver.initialize(V * math.cos(alpha), V * math.sin(alpha))


@pytest.mark.parametrize("n_panels", sorted(GOAL_CL))
@pytest.mark.parametrize("te_angle", FAMILY_TE_DEG)
def test_steady_start_on_exact_nodes_meets_the_goal(te_angle, n_panels):
    """After a steady start the solver the FMU runs (default method) gives CL within 0.3 % (100 panels)
    and 0.15 % (200) of max(|CL|, 1) and CM about c/4 within 0.002 of the exact Kármán–Trefftz loads,
    over the family of sections (6-21 % thick, camber 0-7 %) and alpha -5..12 deg."""
    for mu in FAMILY_MU:
        kt = KarmanTrefftz(mu, te_angle)
        cl_exact, cm_exact = exact_loads(kt, FAMILY_ALPHAS)
        solver = UnsteadyPanelSolver(kt_airfoil(n_panels, kt))
        rows = [steady_start(solver, a) for a in np.radians(FAMILY_ALPHAS)]
        cl, cm = np.array([r.cl for r in rows]), np.array([r.cm for r in rows])
        assert np.max(np.abs(cl - cl_exact) / np.maximum(np.abs(cl_exact), 1.0)) < GOAL_CL[n_panels], mu
        assert np.max(np.abs(cm - cm_exact)) < GOAL_CM, mu


@pytest.mark.slow
@pytest.mark.parametrize("n_panels", sorted(GOAL_CL))
def test_files_repanelled_by_the_fmu_meet_the_goal(standalone_fmus, tmp_path, n_panels):
    """A .dat file of 600 exact panels, re-panelled by the standalone FMU: its CL and CM after a steady
    start meet the same goal over the family of sections (TE 0-15 deg, alpha -5, 4 and 12 deg)."""
    alphas = np.array([-5.0, 4.0, 12.0])
    for te_angle in FAMILY_TE_DEG:
        for j, mu in enumerate(FAMILY_MU):
            kt = KarmanTrefftz(mu, te_angle)
            path = tmp_path / f"kt_{te_angle:g}_{j}.dat"
            path.write_text(selig_text(kt_airfoil(600, kt), "KT"))
            cl_exact, cm_exact = exact_loads(kt, alphas)
            for a, cl_x, cm_x in zip(np.radians(alphas), cl_exact, cm_exact):
                f = OpenFMU(standalone_fmus["Aerodynamics"])
                try:
                    f.initialize(airfoil=str(path), n_panels=n_panels, u=V * math.cos(a), w=V * math.sin(a))
                    cl, cm = f.get("CL", "CM")
                finally:
                    f.close()
                assert abs(cl - cl_x) / max(abs(cl_x), 1.0) < GOAL_CL[n_panels], (te_angle, mu, a)
                assert abs(cm - cm_x) < GOAL_CM, (te_angle, mu, a)


@pytest.mark.parametrize("method, cl_name, cm_name", [("extrapolated", "cl", "cm"),
                                                      ("hess-smith", "cl_panels", "cm_panels")])
@pytest.mark.parametrize("spec, n_panels, delta_deg", [("NACA4415", 100, 0.0), ("NACA23012", 160, 6.0),
                                                       ("NACA0012", 48, 0.0)])
def test_the_fmu_after_a_steady_start_is_the_polar(aero, method, cl_name, cm_name, spec, n_panels, delta_deg):
    """Through the FMU, a steady start gives the polar's loads of the same section and panel count to
    1e-6 (the main cl, cm by default; cl_panels, cm_panels with the paper's Hess-Smith sheet; the two
    the same below 64 panels, as in the polar), and they stay constant over 20 steps."""
    alpha, delta = math.radians(4.0), math.radians(delta_deg)
    aero.initialize(airfoil=spec, n_panels=n_panels, method=method, u=V * math.cos(alpha), w=V * math.sin(alpha),
                    delta=delta)
    polar = SteadyPanelSolver(Airfoil.from_spec(spec, n_panels).deflected(0.75, delta)).solve(4.0)
    loads = []
    for k in range(20):
        aero.fmu.doStep(0.01 * k, 0.01)
        loads.append(aero.get("CL", "CM"))
    np.testing.assert_allclose(np.array(loads), [[getattr(polar, cl_name), getattr(polar, cm_name)]] * 20,
                               rtol=0, atol=1e-6)
    assert np.ptp(np.array(loads), axis=0).max() < 1e-12


def test_the_two_methods_differ_where_the_sheet_matters(aero):
    """On a thin trailing edge the default and the Hess-Smith sheet give lifts 0.4-2 % apart after a
    steady start: the parameter reaches the solver."""
    loads = {}
    for method in ("extrapolated", "hess-smith"):
        solver = UnsteadyPanelSolver(Airfoil.naca("0006", 100), method=method)
        loads[method] = steady_start(solver, math.radians(4.0)).cl
    assert 4e-3 < loads["hess-smith"] / loads["extrapolated"] - 1 < 2e-2
    aero.initialize(airfoil="NACA0006", n_panels=100, method="hess-smith", u=V * math.cos(0.07),
                    w=V * math.sin(0.07))
    assert aero.get("CL") == pytest.approx(
        steady_start(UnsteadyPanelSolver(Airfoil.naca("0006", 100), method="hess-smith"), 0.07).cl, rel=1e-12)


def test_an_unknown_method_is_refused_by_name(aero):
    """method = 'linear' is an error naming the parameter, its value and the two methods."""
    aero.fmu.setupExperiment(startTime=0.0)
    aero.fmu.enterInitializationMode()
    aero.set(method="linear", u=V)
    with pytest.raises(FMICallException):
        aero.fmu.exitInitializationMode()
    assert any("method = 'linear'" in m and "'extrapolated', 'hess-smith'" in m for m in aero.errors()), aero.messages


def test_an_unknown_method_is_refused_by_the_library():
    """UnsteadyPanelSolver(method='linear') is an AirfoilError naming it."""
    from airfoil_model import AirfoilError
    with pytest.raises(AirfoilError, match="method = 'linear'"):
        UnsteadyPanelSolver(Airfoil.naca("0012", 80), method="linear")
