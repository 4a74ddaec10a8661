"""The FMI 3.0 FMUs: their modelDescription.xml against the FMI 3.0 schema and fmpy's FMI 3.0 validator, and against
the FMI 2.0 FMU's: every FMI 2.0 variable is one FMI 3.0 scalar or one element of an array, with the same value
reference (an array's first element's, then row-major), type, causality, variability, initial and start, and the
same continuous states and derivatives."""

from __future__ import annotations

import math
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, SPECS
from fmpy.validation import validate_fmu
from lxml import etree

from vesselfmu.codegen import fmi3_model_description
from vesselfmu.codegen.model_description import instantiation_token, model_description
from vesselfmu.units import unit

FMI3_XSD = Path(fmpy.__file__).resolve().parent / "schema" / "fmi3" / "fmi3ModelDescription.xsd"
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


def generated(model: str) -> tuple[bytes, bytes]:
    """The FMI 2.0 and FMI 3.0 modelDescription.xml of a model, as the build writes them."""
    spec = SPECS[model]
    token = instantiation_token(spec)
    return model_description(spec, token, []), fmi3_model_description.model_description(spec, token)


def fmi3_variables(xml: bytes) -> dict[str, etree._Element]:
    return {e.get("name"): e for e in etree.fromstring(xml).find("ModelVariables")}


def elements_of(variable: etree._Element) -> list[tuple[str, tuple[int, ...]]]:
    """The FMI 2.0 names of an FMI 3.0 variable's elements, row-major, with their 0-based index."""
    shape = [int(d.get("start")) for d in variable.findall("Dimension")]
    if not shape:
        return [(variable.get("name"), ())]
    return [(f"{variable.get('name')}[{','.join(str(i + 1) for i in index)}]", index)
            for index in np.ndindex(*shape)]


def fmi3_problems(xml: bytes, tmp_path: Path) -> list[str]:
    """What the FMI 3.0 schema and fmpy's validator find in a modelDescription.xml."""
    schema = etree.XMLSchema(etree.parse(str(FMI3_XSD)))
    problems = [] if schema.validate(etree.fromstring(xml)) else [str(e) for e in schema.error_log]
    folder = tmp_path / "fmu"
    folder.mkdir(exist_ok=True)
    (folder / "modelDescription.xml").write_bytes(xml)
    return problems + validate_fmu(str(folder))


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_model_description_passes_the_schema_and_fmpys_validation(model, tmp_path):
    assert fmi3_problems(generated(model)[1], tmp_path) == []


def test_the_fmi3_validation_finds_a_broken_description(tmp_path):
    """Control: the two checks above see a start on a calculated output, a missing independent variable and a
    start value that is not a number."""
    xml = generated("Ship3DOF")[1].decode()
    for old, new, problem in [
        ('initial="calculated" unit="m/s"/>', 'initial="calculated" unit="m/s" start="1.0"/>',
         'has initial="calculated" but provides a start value'),
        ('causality="independent"', 'causality="local"', "Exactly one independent variable"),
        ('start="23.8"', 'start="heavy"', "'heavy' is not a valid value"),
    ]:
        assert old in xml
        problems = fmi3_problems(xml.replace(old, new, 1).encode(), tmp_path)
        assert any(problem in p for p in problems), problems


@pytest.mark.parametrize("model", MODELS)
def test_every_fmi2_variable_is_one_fmi3_scalar_or_array_element_with_the_same_attributes(model):
    fmi2, fmi3 = generated(model)
    scalars = {sv.get("name"): sv for sv in etree.fromstring(fmi2).iter("ScalarVariable")}
    seen = []
    for name, variable in fmi3_variables(fmi3).items():
        if variable.get("causality") == "independent":
            assert (name, variable.get("valueReference"), variable.tag) == ("time", "0", "Float64")
            continue
        starts = (variable.get("start") or "").split()
        elements = elements_of(variable)
        assert not starts or len(starts) == len(elements), name
        for k, (element, _) in enumerate(elements):
            sv = scalars[element]
            typed = sv[0]
            assert int(sv.get("valueReference")) == int(variable.get("valueReference")) + k, element
            assert variable.tag == FMI3_TYPES[typed.tag], element
            for attribute in ("causality", "variability", "initial"):
                assert variable.get(attribute) == sv.get(attribute), (element, attribute)
            for attribute in ("min", "max"):
                assert variable.get(attribute) == typed.get(attribute), (element, attribute)
            assert variable.get("description").startswith(sv.get("description")), element
            if starts:
                assert starts[k] == typed.get("start"), element
            else:
                assert typed.get("start") is None, element
            seen.append(element)
    assert sorted(seen) == sorted(scalars)


@pytest.mark.parametrize("model", [m for m in MODELS if any(member.shape for member in SPECS[m].members)])
def test_every_member_with_a_size_is_one_array_with_its_shape(model):
    variables = fmi3_variables(generated(model)[1])
    for member in SPECS[model].members:
        if member.shape:
            variable = variables[member.c_name]
            assert tuple(int(d.get("start")) for d in variable.findall("Dimension")) == member.shape
            assert len(variable.get("start").split()) == math.prod(member.shape)


def test_an_array_holds_its_start_values_in_row_major_order():
    """Element [i, j] of Vessel6DOF's linear damping matrix D is entry 6 i + j of the FMI 3.0 start list, the order
    of the C struct. D is not symmetric (heave-pitch coupling D[3,5] = 9.47, D[5,3] = 16.36), so a column-major
    list would differ."""
    spec = SPECS["Vessel6DOF"]
    variable = fmi3_variables(generated("Vessel6DOF")[1])["D"]
    matrix = np.array([float(x) for x in variable.get("start").split()]).reshape(6, 6)
    by_name = spec.by_name()
    assert matrix[2, 4] == by_name["D[3,5]"].start == 9.47 and matrix[4, 2] == by_name["D[5,3]"].start == 16.36
    for i in range(6):
        for j in range(6):
            assert matrix[i, j] == by_name[f"D[{i + 1},{j + 1}]"].start


@pytest.mark.parametrize("model", MODELS)
def test_an_array_has_its_elements_unit_or_none_when_they_mix_and_says_which_in_its_description(model):
    variables = fmi3_variables(generated(model)[1])
    declared = {u.get("name") for u in etree.fromstring(generated(model)[1]).iter("Unit")}
    spec = SPECS[model]
    for member in spec.members:
        if not member.shape or member.c_type != "double":
            continue
        units = {v.unit for v in spec.variables if v.role == member.role and v.c_name == member.c_name}
        variable = variables[member.c_name]
        if len(units) == 1:
            assert variable.get("unit") == units.pop() and variable.get("unit") in declared
        else:
            assert variable.get("unit") is None and variable.get("displayUnit") is None
            assert all(u in variable.get("description") for u in units), variable.get("description")


@pytest.mark.parametrize("model", MODELS)
def test_the_continuous_states_and_derivatives_are_those_of_the_fmi2_model_exchange(model):
    fmi2, fmi3 = generated(model)
    md2 = etree.fromstring(fmi2)
    by_index = list(md2.iter("ScalarVariable"))
    derivatives2 = [by_index[int(u.get("index")) - 1] for u in md2.iterfind("ModelStructure/Derivatives/Unknown")]
    states2 = [by_index[int(d[0].get("derivative")) - 1].get("valueReference") for d in derivatives2]
    md3 = etree.fromstring(fmi3)
    derivatives3 = [u.get("valueReference") for u in md3.iterfind("ModelStructure/ContinuousStateDerivative")]
    variables3 = {v.get("valueReference"): v for v in md3.find("ModelVariables")}
    assert derivatives3 == [d.get("valueReference") for d in derivatives2]
    assert [variables3[d].get("derivative") for d in derivatives3] == states2
    assert len(derivatives3) == (SPECS[model].n_states if SPECS[model].model_exchange else 0)
    assert (md3.find("ModelExchange") is not None) == SPECS[model].model_exchange
    for d in derivatives3:
        derivative, state = variables3[d], variables3[variables3[d].get("derivative")]
        per_second = dict(unit(state.get("unit")).base)
        per_second["s"] = per_second.get("s", 0) - 1
        assert unit(derivative.get("unit")).base == {k: e for k, e in per_second.items() if e}, derivative.get("name")


@pytest.mark.parametrize("model", MODELS)
def test_the_instantiation_token_is_the_fmi2_guid(model):
    fmi2, fmi3 = generated(model)
    assert etree.fromstring(fmi3).get("instantiationToken") == etree.fromstring(fmi2).get("guid")
