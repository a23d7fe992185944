"""Export a coupled scenario as an SSP 1.0 archive (SystemStructure.ssd, the FMUs, parameter values).

The archive holds ``SystemStructure.ssd`` and the FMUs under ``resources/``.
Parameter values are bound inline on each component (``ssd:ParameterValues``
with an ``ssv:ParameterSet``); ``ssd:DefaultExperiment`` gives the times and,
in the Open Simulation Platform's annotation (``osp:Algorithm`` /
``osp:FixedStepAlgorithm baseStepSize``), the step size, so libcosim's
``from_ssp_file`` runs the archive without being told the step. Prescribed signals have no SSP form and
are refused.
"""
from __future__ import annotations

import os
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from fmpy import read_model_description

from .system import ScenarioError, System

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _value(v) -> tuple[str, str]:
    if isinstance(v, bool):
        return "Boolean", "true" if v else "false"
    if isinstance(v, int):
        return "Integer", str(v)
    if isinstance(v, float):
        return "Real", repr(v)
    return "String", str(v)


def export_ssp(system: System, path: str | os.PathLike, name: str = "system") -> Path:
    """Write ``system`` as an SSP archive at ``path``; returns the path."""
    if system.signals:
        raise ScenarioError("prescribed signals have no SSP form: export a coupled scenario")
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"name": name, "version": "1.0"})
    sysel = ET.SubElement(root, _q("ssd", "System"), {"name": name, "description": name})
    elements = ET.SubElement(sysel, _q("ssd", "Elements"))
    sources = {}
    for c in system.components:
        src = f"resources/{Path(c.fmu).name}"
        sources[src] = c.fmu
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": c.name, "source": src, "type": "application/x-fmu-sharedlibrary"})
        md = read_model_description(c.fmu)
        conns = ET.SubElement(comp, _q("ssd", "Connectors"))
        # Only what the system connects, and the parameters it sets (an input it gives a value
        # is bound by name below, not listed): a runner that wires every listed input (fmpy's
        # simulate_ssp pairs an unconnected one with the last connection's source) then wires
        # exactly the system's connections.
        used = {var for conn in system.connections for comp_name, var in (conn.src, conn.dst) if comp_name == c.name}
        for v in md.modelVariables:
            if v.name in used or (v.causality == "parameter" and v.name in c.parameters):
                node = ET.SubElement(conns, _q("ssd", "Connector"), {"name": v.name, "kind": v.causality})
                ET.SubElement(node, _q("ssc", v.type))
        if c.parameters:
            bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            binding = ET.SubElement(bindings, _q("ssd", "ParameterBinding"))
            values = ET.SubElement(binding, _q("ssd", "ParameterValues"))
            pset = ET.SubElement(values, _q("ssv", "ParameterSet"), {"version": "1.0", "name": f"{c.name}_parameters"})
            params = ET.SubElement(pset, _q("ssv", "Parameters"))
            types = {v.name: v.type for v in md.modelVariables}
            for pname, pvalue in c.parameters.items():
                typ = types.get(pname) or _value(pvalue)[0]
                text = {"Real": lambda x: repr(float(x)), "Integer": lambda x: str(int(x)),
                        "Boolean": lambda x: "true" if x else "false", "String": str}[typ](pvalue)
                p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": pname})
                ET.SubElement(p, _q("ssv", typ), {"value": text})
    conns = ET.SubElement(sysel, _q("ssd", "Connections"))
    for conn in system.connections:
        ET.SubElement(conns, _q("ssd", "Connection"), {
            "startElement": conn.src[0], "startConnector": conn.src[1],
            "endElement": conn.dst[0], "endConnector": conn.dst[1]})
    experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"), {"startTime": repr(float(system.start)),
                                                                       "stopTime": repr(float(system.stop))})
    # The step size where libcosim's SSP parser reads it (the Open Simulation Platform's
    # algorithm annotation of the default experiment); older parsers read stepSize.
    ann = ET.SubElement(experiment, _q("ssd", "Annotations"))
    a = ET.SubElement(ann, _q("ssc", "Annotation"), {"type": "com.opensimulationplatform"})
    algorithm = ET.SubElement(a, _q("osp", "Algorithm"))
    step = repr(float(system.step))
    ET.SubElement(algorithm, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": step, "stepSize": step})
    ET.indent(root)
    path = Path(path)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ET.tostring(root, encoding="UTF-8", xml_declaration=True))
        for arc, src in sources.items():
            z.write(src, arc)
    return path
