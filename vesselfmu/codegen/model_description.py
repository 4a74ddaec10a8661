"""modelDescription.xml (FMI 2.0 Co-Simulation, and Model Exchange for a model integrated by a solver) from a
variable table."""

from __future__ import annotations

import hashlib
from pathlib import Path

from lxml import etree

from .. import __version__
from ..units import unit
from ..variables import FMU_SOURCES, ModelSpec, Variable
from . import c_tables

LOG_CATEGORIES = {  # the names fmu_src/shared/fmu_instance.c knows; tests check that the two agree
    "logStatusError": "Errors, always logged",
    "logStatusWarning": "Warnings and unavailable statuses (on by default)",
    "logCalls": "Every FMI function call",
}

# Capability flags: each is backed by code in fmu_src and by a test in tests/fmi/test_fmi_behaviour.py or
# tests/fmi/test_model_exchange.py. The first ones are those of both interfaces.
CAPABILITIES = {
    "needsExecutionTool": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "false",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "false",
}
# fmi2CompletedIntegratorStep runs the model's projection (a quaternion normalised, a waypoint passed).
MODEL_EXCHANGE_CAPABILITIES = {"completedIntegratorStepNotNeeded": "false"}


def cosimulation_capabilities(spec: ModelSpec) -> dict[str, str]:
    """A model a solver integrates holds its inputs to first order and gives its state outputs' derivatives; one
    that moves by its exact flow does neither (fmu_src/shared/fmu_instance.c, fmu_set_input_derivatives)."""
    solver = not spec.exact_flow
    return {
        "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "true" if solver else "false",
        "maxOutputDerivativeOrder": "1" if solver else "0",
        "canRunAsynchronuously": "false",
    }


def c_files(spec: ModelSpec, standard: str | None = None) -> list[Path]:
    """Every hand-written C file that goes into the standard's FMU, shared layer first; without a standard, those of
    every standard (which the instantiation token hashes: one token for the FMI 2.0 and the FMI 3.0 FMU)."""
    layer = [f for s in ([standard] if standard else c_tables.STANDARDS) for f in c_tables.layer_files(s)]
    files = list(dict.fromkeys(layer))
    for source in spec.physics_sources:
        files.append(FMU_SOURCES / source)
        header = (FMU_SOURCES / source).with_suffix(".h")
        if header.exists():
            files.append(header)
    return files


def instantiation_token(spec: ModelSpec) -> str:
    """A hash of everything the binaries and the XML are made from, formatted as a GUID."""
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


def log_categories_and_default_experiment(root: etree._Element, spec: ModelSpec) -> None:
    """<LogCategories> and <DefaultExperiment>, the same in FMI 2.0 and 3.0."""
    categories = etree.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES.items():
        etree.SubElement(categories, "Category", {"name": name, "description": description})
    de = spec.default_experiment
    etree.SubElement(root, "DefaultExperiment", {
        "startTime": _fmt(de["start"]), "stopTime": _fmt(de["stop"]), "stepSize": _fmt(de["step"])})


def type_attributes(v: Variable) -> dict[str, str]:
    """unit, displayUnit, min, max and start of a variable, as FMI 2.0's type element and FMI 3.0's variable
    element write them (a start only where the variable's initial allows one)."""
    attrs: dict[str, str] = {}
    if v.type == "Real" and v.unit:
        attrs["unit"] = v.unit
        shown = v.display_unit or unit(v.unit).preferred_display
        if shown and shown != v.unit:
            attrs["displayUnit"] = shown
    if v.min is None and v.positive:
        attrs["min"] = "0.0"  # the closest an inclusive bound comes to "> 0"
    if v.min is not None:
        attrs["min"] = _fmt(v.min) if v.type == "Real" else str(int(v.min))
    if v.max is not None:
        attrs["max"] = _fmt(v.max) if v.type == "Real" else str(int(v.max))
    if v.start is not None and v.initial != "calculated":
        attrs["start"] = start_literal(v, v.start)
    return attrs


def start_literal(v: Variable, value: float) -> str:
    if v.type == "Real":
        return _fmt(value)
    if v.type == "Boolean":
        return "true" if value else "false"
    return str(int(value))


def output_dependencies(spec: ModelSpec, v: Variable) -> list[Variable]:
    """The knowns an output is computed from, in Model Exchange (inputs, continuous states, time): the state vector
    and the inputs its depends_on names (all of them for "all"); nothing for an output that is a continuous state
    itself (FMI leaves that self-dependency implicit). A Co-Simulation-only FMU (an exact flow) computes its outputs
    at the end of a step under the inputs held over it, so at a communication point they depend on no known."""
    if not spec.model_exchange:
        return []
    states = spec.continuous_states()
    if v in states:
        return []
    inputs = spec.of_role("input")
    if v.depends_on is not None:
        inputs = [i for i in inputs if i.name in v.depends_on]
    return states + inputs


def initial_unknowns(spec: ModelSpec) -> list[Variable]:
    """The outputs computed in initialization, and with Model Exchange the state variables and derivatives that
    are (each once, in value-reference order). Their knowns in initialization include every parameter and start
    value given (initial="exact"), which depends_on does not name (it names inputs): so they have no dependencies
    attribute, which says that they may depend on every known."""
    unknowns = {v.name: v for v in spec.variables if v.causality == "output" and v.initial == "calculated"}
    for v in [*spec.continuous_states(), *spec.derivatives()]:
        if v.initial == "calculated":
            unknowns.setdefault(v.name, v)
    return sorted(unknowns.values(), key=lambda v: v.value_reference)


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
    interfaces = [("ModelExchange", {**CAPABILITIES, **MODEL_EXCHANGE_CAPABILITIES})] if spec.model_exchange else []
    interfaces.append(("CoSimulation", {**CAPABILITIES, **cosimulation_capabilities(spec)}))
    for element, capabilities in interfaces:
        interface = etree.SubElement(root, element, {"modelIdentifier": spec.identifier, **capabilities})
        files = etree.SubElement(interface, "SourceFiles")
        for name in source_files:
            etree.SubElement(files, "File", {"name": name})

    every = sorted([*spec.variables, *spec.local_variables], key=lambda v: v.value_reference)
    unit_definitions(root, {v.unit for v in every if v.unit})

    log_categories_and_default_experiment(root, spec)

    model_variables = etree.SubElement(root, "ModelVariables")
    index = {v.name: i + 1 for i, v in enumerate(every)}
    for v in every:
        attrs = {"name": v.name, "valueReference": str(v.value_reference), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.initial:
            attrs["initial"] = v.initial
        sv = etree.SubElement(model_variables, "ScalarVariable", attrs)
        type_attrs = type_attributes(v)
        if v.derivative_of:
            type_attrs["derivative"] = str(index[v.derivative_of])
        etree.SubElement(sv, v.type, type_attrs)

    structure = etree.SubElement(root, "ModelStructure")
    out_el = etree.SubElement(structure, "Outputs")
    for v in every:
        if v.causality == "output":
            etree.SubElement(out_el, "Unknown", {"index": str(index[v.name]), "dependencies": _indices(
                index, output_dependencies(spec, v))})
    if spec.model_exchange:
        # No dependencies attribute: a derivative may depend on every known.
        derivatives = etree.SubElement(structure, "Derivatives")
        for v in spec.derivatives():
            etree.SubElement(derivatives, "Unknown", {"index": str(index[v.name])})
    unknowns = initial_unknowns(spec)
    if unknowns:
        init_el = etree.SubElement(structure, "InitialUnknowns")
        for v in unknowns:  # no dependencies attribute: see initial_unknowns
            etree.SubElement(init_el, "Unknown", {"index": str(index[v.name])})
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def _indices(index: dict[str, int], variables: list[Variable]) -> str:
    return " ".join(str(i) for i in sorted(index[v.name] for v in variables))
