"""The FMI 3.0 modelDescription.xml and sources/buildDescription.xml of a standalone FMU, from the
same Var declarations as the FMI 2.0 one (:func:`fmus.build.model_description`): the same names,
value references, units, ranges and dependencies, in FMI 3.0 types (Float64, Int32, Boolean,
String; UInt64 for the structural parameters that size the arrays), plus the adapter's
``FMI3_VARIABLES`` (its arrays). In FMI 3.0 ModelStructure names variables by value reference.
"""
from __future__ import annotations

from xml.etree import ElementTree as ET

from .build import TOOL, start_text, unit_and_range, units_and_categories

TIME_VR = 1000  # the independent variable time (FMI 3.0 requires one): above every model's own


def fmi3_variables(cls) -> tuple:
    """The FMI 3.0 FMU's variables of an adapter class: its FMI 2.0 ones, then its own."""
    return tuple(cls.VARIABLES) + tuple(getattr(cls, "FMI3_VARIABLES", ()))


def _variable(parent, v, vr_of) -> None:
    """One variable's element: its type, attributes, annotation, dimension and start."""
    attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description, "causality": v.causality3,
             "variability": v.variability}
    if v.initial:
        attrs["initial"] = v.initial
    attrs.update(unit_and_range(v))
    if v.kind != "output" and v.type != "String":
        attrs["start"] = start_text(v)
    node = ET.SubElement(parent, v.type3, attrs)
    if v.optional or v.follows:  # read by orchestrator.fmu
        note = ET.SubElement(ET.SubElement(node, "Annotations"), "Annotation", {"type": TOOL})
        if v.optional:  # a master may leave it at its start value
            ET.SubElement(note, "Input", {"optional": "true"})
        if v.follows:  # a master sets it from the other
            ET.SubElement(note, "Follows", {"variable": v.follows[0], "offset": str(v.follows[1])})
    for name in v.dims:
        ET.SubElement(node, "Dimension", {"valueReference": str(vr_of[name])})
    if v.kind != "output" and v.type == "String":
        ET.SubElement(node, "Start", {"value": str(v.start)})


def model_description_3(model: str, cls, token: str, digest: str) -> bytes:
    """The FMI 3.0 modelDescription.xml of a standalone FMU (co-simulation, no Event Mode)."""
    from .glue import initial_dependencies
    variables = fmi3_variables(cls)
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": model, "instantiationToken": token, "description": cls.description,
        "author": "airfoil-cosim", "license": "MIT", "version": digest,
        "generationTool": "airfoil-cosim build --standalone --fmi 3", "variableNamingConvention": "flat"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model, "needsExecutionTool": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
        "canGetAndSetFMUState": "true", "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
        "providesAdjointDerivatives": "false", "providesPerElementDependencies": "false",
        "canHandleVariableCommunicationStepSize": "true", "maxOutputDerivativeOrder": "0",
        "providesIntermediateUpdate": "false", "mightReturnEarlyFromDoStep": "false",
        "canReturnEarlyAfterIntermediateUpdate": "false", "hasEventMode": "false",
        "providesEvaluateDiscreteStates": "false"})
    units_and_categories(root, variables, cls, units=("s",))  # s: the time's
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", {"name": "time", "valueReference": str(TIME_VR), "causality": "independent",
                                  "variability": "continuous", "unit": "s", "description": "simulation time"})
    ET.SubElement(mv, "Int32", {
        "name": "fmu_status", "valueReference": "0", "causality": "local", "variability": "discrete",
        "initial": "exact", "start": "0",
        "description": "0 ok, 1 last call discarded, 2 last call failed (see the log)"})
    vr_of = {v.name: v.vr for v in variables}
    for v in variables:
        _variable(mv, v, vr_of)
    deps = lambda names: " ".join(str(i) for i in sorted(vr_of[n] for n in names))
    outputs = [v for v in variables if v.kind == "output"]
    ms = ET.SubElement(root, "ModelStructure")
    for v in outputs:
        ET.SubElement(ms, "Output", {"valueReference": str(v.vr), "dependencies": deps(v.depends)})
    for v in outputs:
        ET.SubElement(ms, "InitialUnknown", {"valueReference": str(v.vr),
                                             "dependencies": deps(initial_dependencies(variables, v))})
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_description_3(model: str, sources: tuple[str, ...]) -> bytes:
    """sources/buildDescription.xml: how a tool compiles the FMU from its C sources (FMI 3.0
    section 2.5.1: one C99 source set, the math library)."""
    root = ET.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    config = ET.SubElement(root, "BuildConfiguration", {"modelIdentifier": model})
    files = ET.SubElement(config, "SourceFileSet", {"language": "C99"})
    for name in sources:
        ET.SubElement(files, "SourceFile", {"name": name})
    ET.SubElement(config, "Library", {"name": "m", "description": "the C math library (libm)"})
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
