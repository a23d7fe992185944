"""The compiled model core inside the Aerodynamics FMU: carried in it, chosen by its parameter."""
import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np

from airfoil_model.kernel_build import LIBRARY
from tests.fmu_helpers import OpenFMU

OUTPUTS = ("CL", "CD", "CM", "CL_pressure", "CD_pressure", "CM_pressure", "Gamma", "L", "M")


def pitching_flap_run(path, kernels):
    """NACA 4415 at 30 m/s pitching 2 deg with a flap ramp, 200 steps: the outputs per step."""
    f = OpenFMU(path).initialize(airfoil="NACA4415", n_panels=80, kernels=kernels, u=30.0)
    rows = []
    try:
        for k in range(200):
            th = math.radians(2.0) * math.sin(0.15 * k)
            f.set(u=30 * math.cos(th), w=30 * math.sin(th), q=math.radians(2.0) * 15 * math.cos(0.15 * k),
                  theta=th, delta=math.radians(4.0) * min(1.0, k / 50))
            f.fmu.doStep(k * 0.01, 0.01)
            rows.append([*f.get(*OUTPUTS), f.get("n_wake")])
    finally:
        f.close()
    return np.array(rows)


def test_the_fmu_carries_the_compiled_core(built_fmus):
    """The library is inside the FMU, beside the vendored model code that loads it."""
    with zipfile.ZipFile(built_fmus["Aerodynamics"]) as z:
        names = z.namelist()
    assert any(n.startswith("resources/_afc_") and n.endswith(f"/airfoil_model/{LIBRARY}") for n in names)


def test_kernels_parameter_gives_the_same_flow(built_fmus):
    """kernels = compiled, auto and numpy give the same outputs to 1e-12 of their scale (auto is
    the compiled route: bit for bit) and the same wake."""
    runs = {k: pitching_flap_run(built_fmus["Aerodynamics"], k) for k in ("compiled", "auto", "numpy")}
    assert np.array_equal(runs["auto"], runs["compiled"])
    np.testing.assert_array_equal(runs["numpy"][:, -1], runs["compiled"][:, -1])
    scale = np.abs(runs["numpy"]).max(axis=0)
    for j, name in enumerate(OUTPUTS):
        load = scale[OUTPUTS.index("L")] if name in ("L", "M") else scale[:6].max() if j < 6 else scale[j]
        np.testing.assert_allclose(runs["compiled"][:, j], runs["numpy"][:, j], rtol=0, atol=1e-12 * load,
                                   err_msg=name)


def test_without_its_library_the_fmu_runs_the_numpy_stages(built_fmus, tmp_path):
    """An Aerodynamics FMU stripped of its compiled library (another platform's, say) warns once
    and runs the numpy stages: the same outputs as the compiled route to 1e-12, the same wake.
    (In a fresh process: FMUs of one build share their loaded code within a process.)"""
    stripped = tmp_path / "Aerodynamics.fmu"
    with zipfile.ZipFile(built_fmus["Aerodynamics"]) as src, zipfile.ZipFile(stripped, "w") as dst:
        for item in src.infolist():
            if not item.filename.endswith(LIBRARY):
                dst.writestr(item, src.read(item.filename))
    code = ("import json, sys; from tests.test_fmu_kernels import pitching_flap_run, OpenFMU; "
            "f = OpenFMU(sys.argv[1]).initialize(airfoil='NACA4415', n_panels=80, u=30.0); "
            "warned = [m for s, m in f.messages if s == 1]; f.close(); "
            "print(json.dumps([warned, pitching_flap_run(sys.argv[1], 'auto').tolist()]))")
    done = subprocess.run([sys.executable, "-c", code, str(stripped)], capture_output=True, text=True, timeout=120,
                          cwd=Path(__file__).resolve().parents[1], check=True)
    warned, fallback = json.loads(done.stdout)
    assert len(warned) == 1 and "numpy stages run" in warned[0] and "no _afc_core.so" in warned[0]
    fallback, compiled = np.array(fallback), pitching_flap_run(built_fmus["Aerodynamics"], "compiled")
    np.testing.assert_array_equal(fallback[:, -1], compiled[:, -1])
    np.testing.assert_allclose(fallback[:, :6], compiled[:, :6], rtol=0, atol=1e-12 * np.abs(compiled[:, :6]).max())
    assert not np.array_equal(fallback[:, :6], compiled[:, :6])  # a different route, not the same code


def test_unknown_kernels_is_an_initialization_error(built_fmus):
    """kernels = 'fortran' fails Initialization Mode with a logged reason naming the parameter."""
    f = OpenFMU(built_fmus["Aerodynamics"])
    try:
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(kernels="fortran", u=30.0)
        try:
            f.fmu.exitInitializationMode()
        except Exception:  # noqa: BLE001 - fmpy raises on fmi2Error
            pass
        assert any("kernels = 'fortran'" in m for m in f.errors()), f.messages
    finally:
        f.close()
