"""modelDescription.xml (FMI 2.0 Co-Simulation) from a variable table."""

from __future__ import annotations

import hashlib
from pathlib import Path

from lxml import etree

from .. import __version__
from ..units import unit
from ..variables import FMU_SOURCES, ModelSpec
from . import c_tables

LOG_CATEGORIES = {  # the names fmu_src/shared/fmu_instance.c knows; tests check that the two agree
    "logStatusError": "Errors, always logged",
    "logStatusWarning": "Warnings and unavailable statuses (on by default)",
    "logCalls": "Every FMI function call",
}

# Capability flags: each is backed by code in fmu_src/fmi2 and by a test in tests/fmi/test_fmi_behaviour.py.
CAPABILITIES = {
    "needsExecutionTool": "false",
    "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false",
    "maxOutputDerivativeOrder": "0",
    "canRunAsynchronuously": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "false",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "false",
}


def c_files(spec: ModelSpec) -> list[Path]:
    """Every hand-written C file that goes into this FMU, shared layer first."""
    files = c_tables.layer_files("fmi2")
    for source in spec.physics_sources:
        files.append(FMU_SOURCES / source)
        header = (FMU_SOURCES / source).with_suffix(".h")
        if header.exists():
            files.append(header)
    return files


def instantiation_token(spec: ModelSpec) -> str:
    """A hash of everything the binary and the XML are made from, formatted as a GUID."""
    digest = hashlib.sha256()
    codegen = sorted(Path(__file__).resolve().parent.glob("*.py"))
    package = Path(__file__).resolve().parent.parent
    for path in [*spec.toml_paths, *c_files(spec), *codegen, package / "variables.py", package / "units.py"]:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    h = digest.hexdigest()
    return f"{{{h[0:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"


def unit_definitions(parent: etree._Element, names: set[str]) -> etree._Element:
    """<UnitDefinitions> of the named units, sorted: BaseUnit exponents and DisplayUnits from units.py
    (the same element in modelDescription.xml and in the OSP-IS model description)."""
    definitions = etree.SubElement(parent, "UnitDefinitions")
    for name in sorted(names):
        u = unit(name)
        el = etree.SubElement(definitions, "Unit", {"name": u.name})
        etree.SubElement(el, "BaseUnit", {k: str(e) for k, e in u.base.items()})
        for d in u.display:
            attrs = {"name": d.name, "factor": _fmt(d.factor)}
            if d.offset:
                attrs["offset"] = _fmt(d.offset)
            etree.SubElement(el, "DisplayUnit", attrs)
    return definitions


def _fmt(x: float) -> str:
    return repr(float(x))


def model_description(spec: ModelSpec, token: str, source_files: list[str]) -> bytes:
    root = etree.Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": spec.identifier,
        "guid": token,
        "description": spec.description,
        "author": "vesselfmu",
        "version": __version__,
        "generationTool": f"vesselfmu {__version__}",
        "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0",
    })
    cs = etree.SubElement(root, "CoSimulation", {"modelIdentifier": spec.identifier, **CAPABILITIES})
    files = etree.SubElement(cs, "SourceFiles")
    for name in source_files:
        etree.SubElement(files, "File", {"name": name})

    unit_definitions(root, {v.unit for v in spec.variables if v.unit})

    categories = etree.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES.items():
        etree.SubElement(categories, "Category", {"name": name, "description": description})

    de = spec.default_experiment
    etree.SubElement(root, "DefaultExperiment", {
        "startTime": _fmt(de["start"]), "stopTime": _fmt(de["stop"]), "stepSize": _fmt(de["step"])})

    model_variables = etree.SubElement(root, "ModelVariables")
    ordered = sorted(spec.variables, key=lambda v: v.value_reference)
    index = {v.name: i + 1 for i, v in enumerate(ordered)}
    for v in ordered:
        attrs = {"name": v.name, "valueReference": str(v.value_reference), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.initial:
            attrs["initial"] = v.initial
        sv = etree.SubElement(model_variables, "ScalarVariable", attrs)
        type_attrs: dict[str, str] = {}
        if v.type == "Real" and v.unit:
            type_attrs["unit"] = v.unit
            shown = v.display_unit or unit(v.unit).preferred_display
            if shown and shown != v.unit:
                type_attrs["displayUnit"] = shown
        if v.min is None and v.positive:
            type_attrs["min"] = "0.0"  # the closest an inclusive bound comes to "> 0"
        if v.min is not None:
            type_attrs["min"] = _fmt(v.min) if v.type == "Real" else str(int(v.min))
        if v.max is not None:
            type_attrs["max"] = _fmt(v.max) if v.type == "Real" else str(int(v.max))
        if v.start is not None and v.initial != "calculated":
            if v.type == "Real":
                type_attrs["start"] = _fmt(v.start)
            elif v.type == "Boolean":
                type_attrs["start"] = "true" if v.start else "false"
            else:
                type_attrs["start"] = str(int(v.start))
        etree.SubElement(sv, v.type, type_attrs)

    structure = etree.SubElement(root, "ModelStructure")
    outputs = [v for v in ordered if v.causality == "output"]
    out_el = etree.SubElement(structure, "Outputs")
    for v in outputs:
        # Outputs are functions of the state only: none depends directly on an input.
        etree.SubElement(out_el, "Unknown", {"index": str(index[v.name]), "dependencies": ""})
    initial_unknowns = [v for v in ordered if v.causality == "output" and v.initial == "calculated"]
    if initial_unknowns:
        init_el = etree.SubElement(structure, "InitialUnknowns")
        for v in initial_unknowns:
            attrs = {"index": str(index[v.name])}
            if v.depends_on is not None:  # absent: depends on every known, the safe statement
                attrs["dependencies"] = " ".join(str(i) for i in sorted(index[d] for d in v.depends_on))
            etree.SubElement(init_el, "Unknown", attrs)
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")
