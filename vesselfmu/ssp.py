"""A harness System as SSP 1.0 data: a SystemStructure.ssd file, or an .ssp archive holding it and the FMUs.

    from vesselfmu import ssp
    ssp.write_ssp(system, "demo.ssp")          # SystemStructure.ssd + resources/*.fmu
    again = ssp.read_ssp("demo.ssp")          # a System with the same FMUs, connections and start values
    ssp.write_ssd(system, "out/SystemStructure.ssd")   # FMUs referenced relative to the file

What is carried, and how:
- each FMU instance is an ssd:Component (source = the FMU, relative to the .ssd), in the order of adding;
- connections are ssd:Connections; one made with check_units=False between different units carries
  suppressUnitConversion="true", which is what the harness does (it passes the value as it is);
- start values are an inline ssv:ParameterSet in the component's ParameterBindings, typed as the FMU
  declares the variable (Real written with repr, so it reads back bitwise);
- the communication step goes into ssd:DefaultExperiment twice: as the Open Simulation Platform's
  osp:FixedStepAlgorithm baseStepSize, which libcosim reads, and in an annotation of this project's own
  type (ANNOTATION) with the harness's method, since SSP 1.0 has no field for a master algorithm;
- and once more on ssd:System, in OpenModelica's annotation (type org.openmodelica), as the stepSize of
  an oms:FixedStepMaster "oms-ma": OMSimulator takes the type of a system from that annotation alone, and
  refuses a system without it. Its relativeTolerance is OMSimulator's default (OMSimulator passes it to
  fmi2SetupExperiment; these FMUs' accuracy is set by their parameters solver, max_step, rtol and atol).

fmpy, libcosim, ecos and OMSimulator run the same file (tests/interchange/test_ssp.py; OMSimulator, which no
package installs here, only where it is on PATH: checked by hand with v3.0.0.post114-gacb56d9, built
from its sources). All but our own reader step Jacobi, whatever the harness's method.

Connectors: every output of a component, its connected inputs and its parameters that have a start
value. An input with a start value but no connection is set through the ParameterBindings only: fmpy's
simulate_ssp drives every input connector from connections and sets an unconnected one to 0 each step,
which would overwrite the start value. Units used by connectors are copied from the FMUs' UnitDefinitions.

Not carried (the harness has none of them): nested systems, system-level connectors, signal dictionaries,
transformations on connections, parameter mappings. Reading a file that uses them raises SSPError.
"""

from __future__ import annotations

import os
import tempfile
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
from lxml import etree

from .harness import HarnessError, Method, System

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
VF = "https://github.com/vesselfmu/vesselfmu/ssp"
ANNOTATION = "org.vesselfmu.harness"
OMS_ANNOTATION = "org.openmodelica"
OMS_MASTER = "oms-ma"  # OMSimulator's fixed-step (Jacobi) master
OMS_RELATIVE_TOLERANCE = 1e-4  # OMSimulator's default; its schema requires one
# libcosim parses the .ssd as a property tree keyed by prefixed names, and OMSimulator matches elements by
# their prefixed names too, so these prefixes are not a choice.
NSMAP = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP, "oms": OMS, "vf": VF}
SSD_NAME = "SystemStructure.ssd"
# One name for every component's set: ecos applies only the set it is told to, by name across components.
PARAMETER_SET = "initial"
TYPES = ("Real", "Integer", "Boolean")  # what the harness sets and connects


class SSPError(HarnessError):
    """An SSP file that the harness cannot represent or that does not describe a valid system."""


def _q(namespace: str, tag: str) -> str:
    return f"{{{namespace}}}{tag}"


def value_text(value: object, vtype: str) -> str:
    """A start value as XML text of its FMI type (Reals by repr, so that they read back bitwise)."""
    if vtype == "Real":
        return repr(float(value))  # type: ignore[arg-type]
    if vtype == "Integer":
        return str(int(value))  # type: ignore[call-overload]
    if vtype == "Boolean":
        return "true" if value else "false"
    raise SSPError(f"a {vtype} start value {value!r}: the harness sets only {', '.join(TYPES)}")


def _decimal(value: float) -> str:
    """The shortest xs:decimal (no exponent, as OMSimulator's schema types these) that reads back as value."""
    return np.format_float_positional(value, unique=True, trim="-")


def _value(text: str, vtype: str) -> float:
    if vtype == "Real":
        return float(text)
    if vtype == "Integer":
        return int(text)
    if text not in ("true", "false", "1", "0"):
        raise SSPError(f"{text!r} is not an xs:boolean")
    return text in ("true", "1")


# ---- writing ----

def _document(system: System, sources: Mapping[str, str], name: str, stop_time: float | None) -> etree._Element:
    root = etree.Element(_q(SSD, "SystemStructureDescription"), nsmap=NSMAP,
                         attrib={"version": "1.0", "name": name, "generationTool": "vesselfmu"})
    ssd_system = etree.SubElement(root, _q(SSD, "System"), name=name)
    elements = etree.SubElement(ssd_system, _q(SSD, "Elements"))
    connected = {c.target for c in system.connections}
    units: dict[str, object] = {}
    for component in system.components():
        element = etree.SubElement(elements, _q(SSD, "Component"), name=component.name,
                                   source=sources[component.name], implementation="CoSimulation")
        connectors = etree.SubElement(element, _q(SSD, "Connectors"))
        definitions = {u.name: u for u in component.description.unitDefinitions}
        for v in component.description.modelVariables:
            endpoint = f"{component.name}.{v.name}"
            exposed = (v.causality == "output" or endpoint in connected
                       or (v.causality == "parameter" and v.name in component.start_values))
            if not exposed or v.type not in TYPES:
                continue
            connector = etree.SubElement(connectors, _q(SSD, "Connector"), name=v.name, kind=v.causality)
            typed = etree.SubElement(connector, _q(SSC, v.type))
            if v.type == "Real" and v.unit:
                typed.set("unit", v.unit)
                if v.unit in definitions:
                    units.setdefault(v.unit, definitions[v.unit])
        if not len(connectors):
            element.remove(connectors)
        if component.start_values:
            bindings = etree.SubElement(element, _q(SSD, "ParameterBindings"))
            values = etree.SubElement(etree.SubElement(bindings, _q(SSD, "ParameterBinding")),
                                      _q(SSD, "ParameterValues"))
            parameter_set = etree.SubElement(values, _q(SSV, "ParameterSet"), version="1.0", name=PARAMETER_SET)
            parameters = etree.SubElement(parameter_set, _q(SSV, "Parameters"))
            for variable, value in component.start_values.items():
                vtype = component.variable(variable).type
                parameter = etree.SubElement(parameters, _q(SSV, "Parameter"), name=variable)
                etree.SubElement(parameter, _q(SSV, vtype), value=value_text(value, vtype))
    if system.connections:
        connections = etree.SubElement(ssd_system, _q(SSD, "Connections"))
        for c in system.connections:
            (start_element, start), (end_element, end) = c.source.split(".", 1), c.target.split(".", 1)
            connection = etree.SubElement(connections, _q(SSD, "Connection"), startElement=start_element,
                                          startConnector=start, endElement=end_element, endConnector=end)
            if system.unit(c.source) != system.unit(c.target):
                connection.set("suppressUnitConversion", "true")
    # OMSimulator reads only the first ssc:Annotation of the system, so it is the only one there.
    oms = etree.SubElement(etree.SubElement(ssd_system, _q(SSD, "Annotations")), _q(SSC, "Annotation"),
                           type=OMS_ANNOTATION)
    information = etree.SubElement(etree.SubElement(oms, _q(OMS, "Annotations")), _q(OMS, "SimulationInformation"))
    etree.SubElement(information, _q(OMS, "FixedStepMaster"), description=OMS_MASTER,
                     stepSize=_decimal(system.step_size), relativeTolerance=_decimal(OMS_RELATIVE_TOLERANCE))
    if units:
        unit_list = etree.SubElement(root, _q(SSD, "Units"))
        for unit_name, unit in sorted(units.items()):
            base = unit.baseUnit  # type: ignore[attr-defined]
            u = etree.SubElement(unit_list, _q(SSC, "Unit"), name=unit_name)
            b = etree.SubElement(u, _q(SSC, "BaseUnit"))
            if base is not None:
                for exponent in ("kg", "m", "s", "A", "K", "mol", "cd", "rad"):
                    if getattr(base, exponent):
                        b.set(exponent, str(getattr(base, exponent)))
                if base.factor != 1.0:
                    b.set("factor", repr(base.factor))
                if base.offset != 0.0:
                    b.set("offset", repr(base.offset))
    experiment = etree.SubElement(root, _q(SSD, "DefaultExperiment"), startTime="0.0")
    if stop_time is not None:
        experiment.set("stopTime", repr(float(stop_time)))
    annotations = etree.SubElement(experiment, _q(SSD, "Annotations"))
    osp = etree.SubElement(annotations, _q(SSC, "Annotation"), type="com.opensimulationplatform")
    etree.SubElement(etree.SubElement(osp, _q(OSP, "Algorithm")), _q(OSP, "FixedStepAlgorithm"),
                     baseStepSize=repr(system.step_size))
    ours = etree.SubElement(annotations, _q(SSC, "Annotation"), type=ANNOTATION)
    etree.SubElement(ours, _q(VF, "Master"), stepSize=repr(system.step_size), method=system.method)
    return root


def _save(root: etree._Element, path: Path) -> None:
    path.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def write_ssd(system: System, path: str | Path, *, name: str = "system", stop_time: float | None = None) -> Path:
    """Writes the system as an .ssd file; each FMU is referenced by its path relative to the file."""
    path = Path(path)
    base = path.resolve().parent
    sources = {c.name: Path(os.path.relpath(c.path.resolve(), base)).as_posix() for c in system.components()}
    _save(_document(system, sources, name, stop_time), path)
    return path


def write_ssp(system: System, path: str | Path, *, name: str = "system", stop_time: float | None = None) -> Path:
    """Writes an .ssp archive: SystemStructure.ssd and each FMU once, as resources/<file name>."""
    path = Path(path)
    stored: dict[Path, str] = {}
    sources: dict[str, str] = {}
    for c in system.components():
        fmu = c.path.resolve()
        if fmu not in stored:
            stem, n = fmu.stem, 1
            while f"resources/{stem}.fmu" in stored.values():  # two FMUs of one file name from two folders
                n += 1
                stem = f"{fmu.stem}_{n}"
            stored[fmu] = f"resources/{stem}.fmu"
        sources[c.name] = stored[fmu]
    xml = etree.tostring(_document(system, sources, name, stop_time), xml_declaration=True, encoding="UTF-8",
                         pretty_print=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr(SSD_NAME, xml)
        for fmu, member in stored.items():
            archive.write(fmu, member)
    return path


# ---- reading ----

@dataclass(frozen=True)
class Master:
    """What the .ssd says of the master: the harness's own annotation first, then OSP's step size, then
    OMSimulator's."""

    step_size: float | None
    method: Method | None
    stop_time: float | None


def _master(root: etree._Element) -> Master:
    experiment = root.find("ssd:DefaultExperiment", NSMAP)
    stop = None if experiment is None or experiment.get("stopTime") is None else float(experiment.get("stopTime"))
    ours = root.find(f"ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation[@type='{ANNOTATION}']/vf:Master", NSMAP)
    if ours is not None:
        method = ours.get("method")
        if method not in ("gauss-seidel", "jacobi"):
            raise SSPError(f"the {ANNOTATION} annotation names method {method!r}; use 'gauss-seidel' or 'jacobi'")
        return Master(float(ours.get("stepSize", "nan")), method, stop)  # type: ignore[arg-type]
    for where, attribute in [
            ("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
             "/osp:Algorithm/osp:FixedStepAlgorithm", "baseStepSize"),
            (f"ssd:System/ssd:Annotations/ssc:Annotation[@type='{OMS_ANNOTATION}']/oms:Annotations"
             "/oms:SimulationInformation/oms:FixedStepMaster", "stepSize")]:
        found = root.find(where, NSMAP)
        if found is not None:
            return Master(float(found.get(attribute, "nan")), None, stop)
    return Master(None, None, stop)


def _resolve(source: str, base: Path) -> Path:
    parsed = urlparse(source)
    if parsed.scheme == "file":
        return Path(unquote(parsed.path))
    if parsed.scheme and len(parsed.scheme) > 1:  # one letter is a Windows drive, not a scheme
        raise SSPError(f"component source {source!r}: only files are supported, not {parsed.scheme}: URIs")
    return base / unquote(source)


def _parameters(binding: etree._Element, base: Path, component: str) -> list[tuple[str, str, str]]:
    if binding.find("ssd:ParameterMapping", NSMAP) is not None:
        raise SSPError(f"{component}: parameter mappings are not supported")
    prefix = binding.get("prefix", "")
    source = binding.get("source")
    if source is not None:
        sets = [etree.parse(str(_resolve(source, base))).getroot()]
    else:
        sets = binding.findall("ssd:ParameterValues/ssv:ParameterSet", NSMAP)
    found = []
    for parameter_set in sets:
        for p in parameter_set.findall("ssv:Parameters/ssv:Parameter", NSMAP):
            name = p.get("name", "")
            if prefix and not name.startswith(prefix):
                continue
            typed = [child for child in p if etree.QName(child).localname in TYPES]
            if not typed:
                raise SSPError(f"{component}.{name}: a parameter of a type the harness cannot set "
                               "(it sets Real, Integer and Boolean)")
            found.append((name[len(prefix):], etree.QName(typed[0]).localname, typed[0].get("value", "")))
    return found


def read_ssd(path: str | Path, *, step_size: float | None = None, method: Method | None = None) -> System:
    """The System an .ssd file describes. step_size and method, when given, override the file's."""
    path = Path(path)
    root = etree.parse(str(path)).getroot()
    if root.tag != _q(SSD, "SystemStructureDescription"):
        raise SSPError(f"{path}: not an SSP 1.0 SystemStructureDescription (root element {root.tag})")
    ssd_system = root.find("ssd:System", NSMAP)
    if ssd_system is None:
        raise SSPError(f"{path}: no ssd:System")
    if ssd_system.find("ssd:Connectors", NSMAP) is not None:
        raise SSPError(f"{path}: system-level connectors are not supported")
    master = _master(root)
    step = step_size if step_size is not None else master.step_size
    if step is None:
        raise SSPError(f"{path} records no step size (no {ANNOTATION}, osp:FixedStepAlgorithm or "
                       "oms:FixedStepMaster annotation): pass step_size")
    system = System(step, method=method or master.method or "gauss-seidel")
    base = path.resolve().parent
    try:
        elements = ssd_system.find("ssd:Elements", NSMAP)
        for element in [] if elements is None else elements:
            if not isinstance(element.tag, str):
                continue  # comments
            if element.tag != _q(SSD, "Component"):
                raise SSPError(f"{path}: {etree.QName(element).localname} elements are not supported, "
                               "only Components")
            name = element.get("name", "")
            start_values: dict[str, float] = {}
            for binding in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NSMAP):
                for variable, vtype, text in _parameters(binding, base, name):
                    start_values[variable] = _value(text, vtype)
            system.add(name, _resolve(element.get("source", ""), base), start_values=start_values)
        for connection in ssd_system.findall("ssd:Connections/ssd:Connection", NSMAP):
            if connection.get("startElement") is None or connection.get("endElement") is None:
                raise SSPError(f"{path}: connections to the system's own connectors are not supported")
            if len(connection.xpath("ssc:LinearTransformation|ssc:BooleanMappingTransformation|"
                                    "ssc:IntegerMappingTransformation|ssc:EnumerationMappingTransformation",
                                    namespaces=NSMAP)):
                raise SSPError(f"{path}: transformations on connections are not supported")
            suppressed = connection.get("suppressUnitConversion", "false") in ("true", "1")
            system.connect(f"{connection.get('startElement')}.{connection.get('startConnector')}",
                           f"{connection.get('endElement')}.{connection.get('endConnector')}",
                           check_units=not suppressed)
    except BaseException:
        system.close()
        raise
    return system


def read_ssp(path: str | Path, *, step_size: float | None = None, method: Method | None = None) -> System:
    """The System of an .ssp archive; its FMUs run from a folder the archive is extracted into."""
    directory = Path(tempfile.mkdtemp(prefix="vesselfmu-ssp-"))
    with zipfile.ZipFile(path) as archive:
        archive.extractall(directory)
    if not (directory / SSD_NAME).exists():
        raise SSPError(f"{path} holds no {SSD_NAME}")
    return read_ssd(directory / SSD_NAME, step_size=step_size, method=method)
