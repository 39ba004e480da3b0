"""The system as an SSP 1.0 package: `SystemStructure.ssd` plus the four FMUs in resources/.

Generated from `description.describe`: one Component per FMU with its connectors (type and
unit from the FMU's model description) and its parameter values inline (ParameterBindings),
the connections, the units, and the default experiment. Validated against the SSD schema that
FMPy ships before it is written.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.ssp.ssd import validate_tree
from lxml import etree

from harness.system.description import SystemDescription

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _value(typ: str, value) -> str:
    if typ == "Real":
        return repr(float(value))
    if typ == "Boolean":
        return "true" if value else "false"
    return str(int(value))


def ssd_tree(desc: SystemDescription, fmus: dict[str, Path], name: str) -> etree._Element:
    """The SystemStructure.ssd document of `desc` (FMU files by their names in `desc`)."""
    root = etree.Element(
        _q("ssd", "SystemStructureDescription"),
        nsmap=NS,
        version="1.0",
        name=name,
        generationTool="gpsins harness.system",
    )
    system = etree.SubElement(root, _q("ssd", "System"), name=name)
    elements = etree.SubElement(system, _q("ssd", "Elements"))
    units: dict[str, object] = {}
    for comp in desc.components:
        md = read_model_description(str(fmus[comp.fmu]))
        # SSP units need integer SI exponents: a unit like m/sqrt(s) is left undeclared
        units |= {u.name: u.baseUnit for u in md.unitDefinitions if u.baseUnit is not None}
        variables = {v.name: v for v in md.modelVariables}
        used = [c.source_var for c in desc.connections if c.source == comp.name]
        used += [c.target_var for c in desc.connections if c.target == comp.name]
        used = list(dict.fromkeys(used + list(comp.parameters)))
        element = etree.SubElement(
            elements,
            _q("ssd", "Component"),
            name=comp.name,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{comp.fmu}",
        )
        connectors = etree.SubElement(element, _q("ssd", "Connectors"))
        for var in used:
            if var not in variables:
                raise KeyError(f"{fmus[comp.fmu]} has no variable {var!r} ({comp.name})")
            v = variables[var]
            c = etree.SubElement(connectors, _q("ssd", "Connector"), name=var, kind=v.causality)
            t = etree.SubElement(c, _q("ssc", v.type))
            if v.type == "Real" and v.unit in units:
                t.set("unit", v.unit)
        bindings = etree.SubElement(element, _q("ssd", "ParameterBindings"))
        values = etree.SubElement(
            etree.SubElement(bindings, _q("ssd", "ParameterBinding")), _q("ssd", "ParameterValues")
        )
        pset = etree.SubElement(values, _q("ssv", "ParameterSet"), version="1.0", name=comp.name)
        params = etree.SubElement(pset, _q("ssv", "Parameters"))
        for pname, value in comp.parameters.items():
            typ = variables[pname].type
            p = etree.SubElement(params, _q("ssv", "Parameter"), name=pname)
            etree.SubElement(p, _q("ssv", typ), value=_value(typ, value))
    connections = etree.SubElement(system, _q("ssd", "Connections"))
    for c in desc.connections:
        etree.SubElement(
            connections,
            _q("ssd", "Connection"),
            startElement=c.source,
            startConnector=c.source_var,
            endElement=c.target,
            endConnector=c.target_var,
        )
    unit_root = etree.SubElement(root, _q("ssd", "Units"))
    for uname, base in sorted(units.items()):
        u = etree.SubElement(unit_root, _q("ssc", "Unit"), name=uname)
        attrs = {k: str(getattr(base, k)) for k in _BASE if getattr(base, k)}
        if base.factor != 1.0:
            attrs["factor"] = repr(base.factor)
        if base.offset != 0.0:
            attrs["offset"] = repr(base.offset)
        etree.SubElement(u, _q("ssc", "BaseUnit"), attrs)
    etree.SubElement(
        root, _q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=repr(desc.stop_time)
    )
    return root


def write_ssp(
    desc: SystemDescription, fmus: dict[str, Path], path: str | Path, name: str = "gpsins_system"
) -> Path:
    """Validate the SSD against FMPy's SSP 1.0 schema and write the .ssp (zip) to `path`."""
    root = ssd_tree(desc, fmus, name)
    validate_tree(root, "SystemStructureDescription.xsd")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(dir=path.parent, suffix=".ssp.tmp")
    os.close(handle)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr(
                "SystemStructure.ssd",
                etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8"),
            )
            for comp in desc.components:
                z.write(fmus[comp.fmu], f"resources/{comp.fmu}")
        shutil.move(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path
