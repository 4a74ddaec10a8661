"""modelDescription.xml and sources/buildDescription.xml of the FMI 3.0 FMU (Co-Simulation, and Model Exchange for
a model integrated by a solver) from a variable table.

The variables are those of the FMI 2.0 FMU (vesselfmu/codegen/model_description.py), with FMI 3.0's types
(Real, Integer, Boolean become Float64, Int32, Boolean) and its arrays: a TOML member with a size is one array
variable with a <Dimension> per axis, its start values listed in row-major (C) order, holding the value reference
of its first FMI 2.0 element. A scalar keeps its FMI 2.0 value reference, and the independent variable `time` has
value reference 0, which no FMI 2.0 variable uses.
"""

from __future__ import annotations

from dataclasses import dataclass

from lxml import etree

from .. import __version__
from ..variables import ModelSpec, Variable
from .model_description import (
    CAPABILITIES,
    initial_unknowns,
    log_categories_and_default_experiment,
    output_dependencies,
    start_literal,
    type_attributes,
    unit_definitions,
)

FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
TIME_VALUE_REFERENCE = 0

# FMI 2.0's flags of both interfaces under their FMI 3.0 names, and those FMI 3.0 adds. Each is backed by code in
# fmu_src/fmi3 and a test in tests/test_fmi3.py.
COMMON_CAPABILITIES = {
    "needsExecutionTool": CAPABILITIES["needsExecutionTool"],
    "canBeInstantiatedOnlyOncePerProcess": CAPABILITIES["canBeInstantiatedOnlyOncePerProcess"],
    "canGetAndSetFMUState": CAPABILITIES["canGetAndSetFMUstate"],
    "canSerializeFMUState": CAPABILITIES["canSerializeFMUstate"],
    "providesDirectionalDerivatives": CAPABILITIES["providesDirectionalDerivative"],
    "providesAdjointDerivatives": "false",
    "providesPerElementDependencies": "false",
}
# fmi3CompletedIntegratorStep runs the model's projection (a quaternion normalised, a waypoint passed).
MODEL_EXCHANGE_CAPABILITIES = {"needsCompletedIntegratorStep": "true", "providesEvaluateDiscreteStates": "false"}


def cosimulation_capabilities(spec: ModelSpec) -> dict[str, str]:
    """fmi3DoStep always completes the step it is given, has no event mode and no intermediate update. A model a
    solver integrates gives its state outputs' derivatives, as in FMI 2.0; FMI 3.0 has no input derivatives in
    Co-Simulation (fmi2SetRealInputDerivatives has no successor)."""
    return {
        "canHandleVariableCommunicationStepSize": "true",
        "maxOutputDerivativeOrder": "0" if spec.exact_flow else "1",
        "providesIntermediateUpdate": "false",
        "mightReturnEarlyFromDoStep": "false",
        "canReturnEarlyAfterIntermediateUpdate": "false",
        "hasEventMode": "false",
        "providesEvaluateDiscreteStates": "false",
    }


@dataclass(frozen=True)
class Fmi3Variable:
    """One FMI 3.0 variable: a scalar, or an array of the FMI 2.0 elements of one TOML member (row-major)."""

    elements: tuple[Variable, ...]
    shape: tuple[int, ...]

    @property
    def first(self) -> Variable:
        return self.elements[0]

    @property
    def name(self) -> str:
        return self.first.c_name if self.shape else self.first.name

    @property
    def value_reference(self) -> int:
        return self.first.value_reference


def fmi3_variables(spec: ModelSpec) -> list[Fmi3Variable]:
    """The FMI 3.0 variables in value-reference order (time not included): every member of the table with a
    shape becomes one array, every other variable stays a scalar."""
    shapes = {(m.role, m.c_name): m.shape for m in spec.members}
    groups: dict[tuple[str, ...], list[Variable]] = {}
    for v in sorted([*spec.variables, *spec.local_variables], key=lambda v: v.value_reference):
        shape = shapes.get((v.role, v.c_name), ()) if v.c_index else ()
        groups.setdefault(("array", v.role, v.c_name) if shape else ("scalar", v.name), []).append(v)
    return [Fmi3Variable(tuple(elements), shapes[(elements[0].role, elements[0].c_name)] if key[0] == "array" else ())
            for key, elements in groups.items()]


def _variable_attributes(x: Fmi3Variable, by_name: dict[str, Fmi3Variable]) -> dict[str, str]:
    v = x.first
    attrs = {"name": x.name, "valueReference": str(x.value_reference), "description": v.description,
             "causality": v.causality, "variability": v.variability}
    if v.initial:
        attrs["initial"] = v.initial
    typed = type_attributes(v)
    units = list(dict.fromkeys(e.unit for e in x.elements))
    if len(units) > 1:
        # A 6-DOF matrix or vector mixes linear and angular axes; an FMI 3.0 variable has one unit, so the array
        # has none and its description says the units of its blocks.
        typed.pop("unit")
        typed.pop("displayUnit", None)
        attrs["description"] = f"{v.description} ({_block_units(x)})"
    if "start" in typed and x.shape:
        typed["start"] = " ".join(start_literal(e, e.start) for e in x.elements if e.start is not None)
    if v.derivative_of:
        typed["derivative"] = str(by_name[v.derivative_of].value_reference)
    return {**attrs, **typed}


def _block_units(x: Fmi3Variable) -> str:
    """The units of a generalised 6-DOF vector or matrix, block by block (variables.py allows no other mix)."""
    unit_at = {e.c_index: e.unit for e in x.elements}
    if x.shape == (6,):
        return f"SI units: {unit_at[(0,)]} for elements 1-3, {unit_at[(3,)]} for elements 4-6"
    return (f"SI units: {unit_at[(0, 0)]} where row and column are in 1-3, {unit_at[(3, 3)]} where both are in "
            f"4-6, {unit_at[(0, 3)]} elsewhere")


def model_description(spec: ModelSpec, token: str) -> bytes:
    root = etree.Element("fmiModelDescription", {
        "fmiVersion": "3.0",
        "modelName": spec.identifier,
        "instantiationToken": token,
        "description": spec.description,
        "author": "vesselfmu",
        "version": __version__,
        "generationTool": f"vesselfmu {__version__}",
        "variableNamingConvention": "structured",
    })
    if spec.model_exchange:
        etree.SubElement(root, "ModelExchange", {"modelIdentifier": spec.identifier, **COMMON_CAPABILITIES,
                                                 **MODEL_EXCHANGE_CAPABILITIES})
    etree.SubElement(root, "CoSimulation", {"modelIdentifier": spec.identifier, **COMMON_CAPABILITIES,
                                            **cosimulation_capabilities(spec)})
    variables = fmi3_variables(spec)
    units = {e.unit for x in variables for e in x.elements if e.unit and len({f.unit for f in x.elements}) == 1}
    unit_definitions(root, units | {"s"})  # s: the unit of time

    log_categories_and_default_experiment(root, spec)

    model_variables = etree.SubElement(root, "ModelVariables")
    etree.SubElement(model_variables, "Float64", {
        "name": "time", "valueReference": str(TIME_VALUE_REFERENCE), "description": "Simulation time",
        "causality": "independent", "variability": "continuous", "unit": "s"})
    by_name = {e.name: x for x in variables for e in x.elements}
    for x in variables:
        element = etree.SubElement(model_variables, FMI3_TYPES[x.first.type], _variable_attributes(x, by_name))
        for n in x.shape:
            etree.SubElement(element, "Dimension", {"start": str(n)})

    def refs(known: list[Variable]) -> str:
        return " ".join(str(r) for r in sorted({by_name[k.name].value_reference for k in known}))

    structure = etree.SubElement(root, "ModelStructure")
    for x in variables:
        if x.first.causality == "output":
            etree.SubElement(structure, "Output", {"valueReference": str(x.value_reference),
                                                   "dependencies": refs(output_dependencies(spec, x.first))})
    for v in spec.derivatives():  # no dependencies attribute: a derivative may depend on every known
        etree.SubElement(structure, "ContinuousStateDerivative", {"valueReference": str(v.value_reference)})
    for v in initial_unknowns(spec):  # no dependencies attribute: see initial_unknowns
        etree.SubElement(structure, "InitialUnknown", {"valueReference": str(v.value_reference)})
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")


def build_description(spec: ModelSpec, source_files: list[str]) -> bytes:
    """sources/buildDescription.xml: the C files of the FMI 3.0 binary, in the order they are compiled. The FMI 3.0
    headers are not in sources/: the importer brings them (FMI 3.0, section 2.5.1)."""
    root = etree.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    configuration = etree.SubElement(root, "BuildConfiguration", {"modelIdentifier": spec.identifier})
    files = etree.SubElement(configuration, "SourceFileSet", {"language": "C99"})
    for name in source_files:
        etree.SubElement(files, "SourceFile", {"name": name})
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")
