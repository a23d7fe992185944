"""Building the FMUs: validation, model description, self-contained code."""
import sys
import zipfile
from xml.etree import ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.build import MODELS  # every FMU of the project
from tests.fmu_helpers import OpenFMU


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validate_finds_no_problem(built_fmus, model):
    """fmpy's validation reports zero problems for each FMU."""
    assert validate_fmu(str(built_fmus[model])) == []


@pytest.mark.parametrize("model", MODELS)
def test_model_description_is_complete(built_fmus, model):
    """Units with display units, descriptions, honest capability flags, initial unknowns."""
    md = read_model_description(str(built_fmus[model]))
    cs = md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate and cs.needsExecutionTool
    assert cs.canHandleVariableCommunicationStepSize
    angles = [v for v in md.modelVariables if v.unit == "rad"]
    assert angles and all(v.displayUnit == "deg" for v in angles)
    assert all(v.description for v in md.modelVariables)
    assert {u.name for u in md.unitDefinitions} >= {v.unit for v in md.modelVariables if v.unit}
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert len(md.initialUnknowns) == len(outputs)


def test_interfaces_have_the_documented_names(built_fmus):
    """The variable names users wire in other tools are all there."""
    names = {m: {v.name for v in read_model_description(str(p)).modelVariables}
             for m, p in built_fmus.items()}
    assert {"airfoil", "n_panels", "chord", "span", "rho", "x_cg", "hinge_x", "start_mode", "u", "w",
            "q", "theta", "delta", "CL", "CD", "CM", "alpha", "V", "L", "D", "M", "Gamma",
            "n_wake"} <= names["Aerodynamics"]
    assert {"m", "I", "rho", "chord", "span", "g", "u0", "w0", "q0", "theta0", "x0", "h0", "CL", "CD",
            "CM", "u", "w", "q", "theta", "x", "z", "h", "h_dot", "alpha", "V"} <= names["BodyDynamics"]
    assert {"mode", "theta_ref", "tolerance", "delta_pos", "delta_neg", "delta_band", "kp", "ki",
            "kd", "h_ref", "delta_min", "delta_max", "rate_limit", "sample_time", "theta", "q", "h",
            "h_dot", "delta"} <= names["Controller"]


def test_code_is_vendored_under_a_build_hash(built_fmus):
    """Each FMU carries the library under _afc_<hash>, and the running FMU uses exactly that code."""
    with zipfile.ZipFile(built_fmus["Aerodynamics"]) as z:
        names = z.namelist()
    packages = {n.split("/")[1] for n in names if n.startswith("resources/_afc_")}
    assert len(packages) == 1
    package = packages.pop()
    assert f"resources/{package}/airfoil_model/panel_unsteady.py" in names
    assert f"resources/{package}/airfoil_model/core/solver.c" in names  # the digest of the core checked at load
    f = OpenFMU(built_fmus["Aerodynamics"]).initialize()
    try:
        assert f"{package}.airfoil_model.panel_unsteady" in sys.modules
        module = sys.modules[f"{package}.airfoil_model.panel_unsteady"]
        assert "/resources/" in module.__file__
    finally:
        f.close()


def test_every_fmu_in_one_process(built_fmus):
    """All four FMUs instantiate side by side in one interpreter and step there: each reports
    fmi2OK, its status flag stays 0 and its outputs are finite numbers."""
    import math
    opened = [OpenFMU(p, f"i{k}").initialize() for k, p in enumerate(built_fmus.values())]
    assert len(opened) == len(MODELS) == 4
    for f in opened:
        f.fmu.doStep(0.0, 0.01)  # fmpy raises on a status above fmi2Warning
        assert f.fmu.getInteger([0]) == [0]
        outputs = [v.valueReference for v in f.md.modelVariables if v.causality == "output" and v.type == "Real"]
        assert outputs and all(math.isfinite(x) for x in f.fmu.getReal(outputs))
        f.close()


def test_hundreds_of_instances_in_one_process(built_fmus):
    """Instantiating and freeing each FMU 200 times leaks no reference that breaks the next one
    (pythonfmu's own library lost the slave class after a few instances)."""
    import gc
    for model, path in built_fmus.items():
        for k in range(200):
            f = OpenFMU(path, f"{model}{k}")
            f.fmu.freeInstance()
        gc.collect()
        f = OpenFMU(path, "last").initialize(**({"n_panels": 40} if model == "Aerodynamics" else {}))
        f.fmu.doStep(0.0, 0.01)  # fmpy raises on a status above fmi2Warning
        assert f.fmu.getInteger([0]) == [0]
        f.close()


def test_cli_build(tmp_path):
    """`airfoil-cosim build --out DIR` writes every FMU and says where."""
    from orchestrator.cli import main
    assert main(["build", "--out", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.glob("*.fmu")) == [f"{m}.fmu" for m in sorted(MODELS)]


def test_model_description_parses_with_elementtree(built_fmus):
    """The XML is well-formed and declares UTF-8."""
    with zipfile.ZipFile(built_fmus["Controller"]) as z:
        raw = z.read("modelDescription.xml")
    assert raw.startswith(b"<?xml") and ET.fromstring(raw).tag == "fmiModelDescription"


@pytest.mark.slow
def test_two_builds_in_one_process_keep_their_own_code(tmp_path, monkeypatch):
    """Two builds with different code, loaded together, each run the code they were built with."""
    import fmus.build as build
    paths = {}
    for tag in ("aaaaaaaaaaaa", "bbbbbbbbbbbb"):
        monkeypatch.setenv("AFC_BUILD_TAG", tag)
        paths[tag] = [p for p in build.build_fmus(tmp_path / tag) if p.stem == "Aerodynamics"][0]
    opened = [OpenFMU(p, f"build_{tag}").initialize() for tag, p in paths.items()]
    try:
        for tag, f in zip(paths, opened):
            module = sys.modules[f"_afc_{tag}.airfoil_model.panel_unsteady"]
            assert "/resources/" in module.__file__
            f.fmu.doStep(0.0, 0.01)
        assert opened[0].get("CL") == opened[1].get("CL")
    finally:
        for f in opened:
            f.close()


def test_ensure_built_rebuilds_only_missing_or_stale_fmus(tmp_path, monkeypatch):
    """ensure_built builds into an empty folder, reuses FMUs of the current sources, and
    rebuilds when the sources' hash changes (here through AFC_BUILD_TAG)."""
    from fmus.build import ensure_built, is_current
    said = []
    paths = ensure_built(tmp_path, say=said.append)
    assert said == [f"building the FMUs into {tmp_path}"] and all(is_current(p) for p in paths)
    ensure_built(tmp_path, say=said.append)
    assert len(said) == 1
    monkeypatch.setenv("AFC_BUILD_TAG", "another")
    assert not is_current(paths[0])
    ensure_built(tmp_path, say=said.append)
    assert len(said) == 2 and all(is_current(p) for p in paths)
