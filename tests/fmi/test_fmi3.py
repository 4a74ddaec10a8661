"""The FMI 3.0 FMUs (build/fmi3/<Model>.fmu).

- Their modelDescription.xml against the FMI 3.0 schema and fmpy's FMI 3.0 validator, and against the FMI 2.0
  FMU's: every FMI 2.0 variable is one FMI 3.0 scalar or one element of an array, with the same value reference (an
  array's first element's, then row-major), type, causality, variability, initial and start, and the same
  continuous states and derivatives.
- The package: fmpy's validation, sources with a buildDescription.xml and without the FMI 3.0 headers, a thin binary
  per architecture and system exporting exactly the FMI 3.0 API.
- The behaviour: Co-Simulation bitwise the FMI 2.0 FMU's, Model Exchange integrated by fmpy's CVODE to the same
  trajectory, arrays read and written as arrays, bad input refused with fmi3Error and the variable's name, FMU
  states serialized in one process and continued bitwise in another.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, REPOSITORY, SPECS
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3Error
from fmpy.validation import validate_fmu
from lxml import etree
from test_conformance import thin_binary_exports
from test_fmu_package import fmi3_api
from test_model_exchange import TOLERANCE, cosimulation, experiment, moved_inputs, on_grid, scaled_error, state_names

from vesselfmu.codegen import fmi3_model_description
from vesselfmu.codegen.c_tables import standard_headers
from vesselfmu.codegen.model_description import instantiation_token, model_description
from vesselfmu.runner import unpack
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


# ------------------------------------------------------------------------------------------------
# The built FMI 3.0 FMUs
# ------------------------------------------------------------------------------------------------

def fmi3_slave(fmu: Path, name: str) -> tuple[FMU3Slave, object]:
    """fmpy's FMI 3.0 Co-Simulation slave of the FMU, not yet instantiated, and its model description."""
    directory, md = unpack(fmu)
    return FMU3Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName=name), md


@contextmanager
def fmi3_instance(fmu: Path, messages: list[str] | None = None, name: str = "fmi3") -> Iterator[tuple[FMU3Slave,
                                                                                                       object]]:
    """An FMI 3.0 Co-Simulation instance, its errors and warnings collected into messages (with loggingOn =
    fmi3False an FMI 3.0 FMU logs nothing at all)."""
    slave, md = fmi3_slave(fmu, name)
    log = messages if messages is not None else []
    slave.instantiate(loggingOn=True, logMessage=lambda env, status, category, message: log.append(message.decode()))
    slave.setDebugLogging(False, ["logCalls"])
    try:
        yield slave, md
    finally:
        slave.freeInstance()


def references(md, names: list[str]) -> list[int]:
    by_name = {v.name: v for v in md.modelVariables}
    return [by_name[n].valueReference for n in names]


def run3(slave: FMU3Slave, md, steps: int, t0: float = 0.0, h: float = 0.05) -> np.ndarray:
    """Steps an initialized instance and returns every Float64 output after each step. The communication points
    are fmpy's (t0 + k h, each step the difference to the next), so that a run matches fmpy.simulate_fmu's."""
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    rows = []
    for k in range(steps):
        point, step = t0 + k * h, (t0 + (k + 1) * h) - (t0 + k * h)
        event, terminate, early, reached = slave.doStep(point, step)
        assert not (event or terminate or early) and reached == point + step
        rows.append(slave.getFloat64(outputs))
    return np.array(rows)


def started3(fmu: Path, start: dict[str, list[float]] | None = None) -> tuple[FMU3Slave, object]:
    """An instance out of initialization, with start values set (an array's as one list)."""
    slave, md = fmi3_slave(fmu, "started")
    slave.instantiate()
    slave.enterInitializationMode(startTime=0.0)
    for name, values in (start or {}).items():
        slave.setFloat64(references(md, [name]), values)
    slave.exitInitializationMode()
    return slave, md


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_fmu_passes_fmpys_validation_and_holds_what_is_generated_now(fmi3_fmus, model):
    assert validate_fmu(str(fmi3_fmus[model])) == []
    spec = SPECS[model]
    with zipfile.ZipFile(fmi3_fmus[model]) as z:
        names = set(z.namelist())
        xml = z.read("modelDescription.xml")
        build = etree.fromstring(z.read("sources/buildDescription.xml"))
    assert xml == fmi3_model_description.model_description(spec, instantiation_token(spec))
    listed = [f.get("name") for f in build.iter("SourceFile")]
    assert {f"sources/{f}" for f in listed} == {n for n in names if n.startswith("sources/") and n.endswith(".c")}
    shipped_headers = names & {f"sources/{h}" for h in standard_headers("fmi3")}
    assert not shipped_headers, "FMI 3.0: the importer brings the standard's headers"
    assert "documentation/index.html" in names


@pytest.mark.external
@pytest.mark.fmu_builds("every platform")
@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_binaries_are_one_per_architecture_and_system_exporting_the_fmi3_api(fmi3_fmus, model, tmp_path):
    with zipfile.ZipFile(fmi3_fmus[model]) as z:
        binaries = {n: z.read(n) for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")}
    suffix = {"x86_64-linux": ".so", "x86_64-windows": ".dll", "x86_64-darwin": ".dylib", "aarch64-darwin": ".dylib"}
    assert set(binaries) == {f"binaries/{folder}/{model}{s}" for folder, s in suffix.items()}
    for name, data in binaries.items():
        folder = name.split("/")[1]
        assert thin_binary_exports(folder, data, tmp_path) == fmi3_api(), name


@pytest.mark.parametrize("model", MODELS)
def test_the_fmi3_cosimulation_is_the_fmi2_cosimulation_to_the_bit(fmus, fmi3_fmus, model):
    """Same inputs (each moved from its start, then stepped), same communication points: every output the same
    number."""
    _, md = unpack(fmus[model])
    exp, schedule = experiment(md)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    fmi2 = fmpy.simulate_fmu(str(fmus[model]), stop_time=exp.stop, output_interval=exp.step, input=schedule,
                             output=outputs)
    fmi3 = fmpy.simulate_fmu(str(fmi3_fmus[model]), stop_time=exp.stop, output_interval=exp.step, input=schedule,
                             output=outputs)
    assert len(fmi3) == len(fmi2)
    for name in ["time", *outputs]:
        assert np.array_equal(fmi3[name], fmi2[name]), name
    assert any(np.ptp(fmi2[n]) > 0 for n in outputs), "nothing moved: the comparison would prove nothing"


@pytest.mark.parametrize("model", [m for m in MODELS if SPECS[m].model_exchange])
def test_fmpy_integrates_the_fmi3_model_exchange_to_the_cosimulation_trajectory(fmi3_fmus, model):
    _, md = unpack(fmi3_fmus[model])
    exp, schedule = experiment(md)
    reference = cosimulation(fmi3_fmus[model], md, exp.stop, exp.step, schedule)
    result = fmpy.simulate_fmu(str(fmi3_fmus[model]), fmi_type="ModelExchange", solver="CVode",
                               relative_tolerance=1e-10, stop_time=exp.stop, output_interval=exp.step,
                               input=schedule, output=state_names(md), record_events=False)
    times = reference["time"]
    error = scaled_error(on_grid(result, times), on_grid(reference, times), state_names(md))
    assert max(error.values()) < TOLERANCE, error


def test_an_array_reads_and_writes_as_one_variable(fmus, fmi3_fmus):
    """Vessel6DOF's damping matrix D: 36 values under one value reference, row-major, alone or among scalars; set as
    an array it gives the trajectory that its 36 FMI 2.0 scalars, set one by one, give."""
    spec = SPECS["Vessel6DOF"]
    start = [v.start for v in spec.variables if v.c_name == "D" and v.role == "parameter"]
    damped = [x * 1.5 + (0.5 if i % 7 == 0 else 0.0) for i, x in enumerate(start)]  # still dissipative
    with fmi3_instance(fmi3_fmus["Vessel6DOF"]) as (slave, md):
        slave.enterInitializationMode(startTime=0.0)
        vr_d, vr_m, vr_u = references(md, ["D", "m", "u"])
        assert slave.getFloat64([vr_d], nValues=36) == start
        assert slave.getFloat64([vr_m, vr_d, vr_u], nValues=38) == [spec.by_name()["m"].start, *start, 0.0]
        slave.setFloat64([vr_d], damped)
        assert slave.getFloat64([vr_d], nValues=36) == damped
        slave.setFloat64(references(md, ["tau_u", "tau_r"]), [40.0, 3.0])
        slave.exitInitializationMode()
        fmi3 = run3(slave, md, 40)
    names = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
    fmi2 = fmpy.simulate_fmu(str(fmus["Vessel6DOF"]), stop_time=2.0, output_interval=0.05, output=names,
                             start_values={**{f"D[{i // 6 + 1},{i % 6 + 1}]": x for i, x in enumerate(damped)},
                                           "tau_u": 40.0, "tau_r": 3.0})
    assert np.array_equal(fmi3, np.array([list(row) for row in fmi2[names][1:]]))
    default = fmpy.simulate_fmu(str(fmus["Vessel6DOF"]), stop_time=2.0, output_interval=0.05, output=names,
                                start_values={"tau_u": 40.0, "tau_r": 3.0})
    assert not np.array_equal(default[names], fmi2[names]), "D made no difference: the check would prove nothing"


@pytest.mark.parametrize(("model", "name", "values", "where"), [
    ("Ship3DOF", "tau_r", [float("nan")], "set"),
    ("Ship3DOF", "m", [-1.0], "exit"),
    ("Ship3DOF", "wind_CX", [0.0] * 4 + [float("inf")] + [0.0] * 14, "exit"),
])
def test_bad_input_gets_fmi3_error_and_a_message_that_names_the_variable(fmi3_fmus, model, name, values, where):
    messages: list[str] = []
    with fmi3_instance(fmi3_fmus[model], messages) as (slave, md):
        slave.enterInitializationMode(startTime=0.0)
        with pytest.raises(FMICallException) as refused:
            slave.setFloat64(references(md, [name]), values)
            if where == "exit":
                slave.exitInitializationMode()
        assert refused.value.status == fmi3Error
        assert any(name in m for m in messages), messages


CONTINUE_IN_ANOTHER_PROCESS = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    sys.path.insert(0, sys.argv[1] + "/tests")
    sys.path.insert(0, sys.argv[1] + "/tests/fmi")
    from test_fmi3 import run3, started3
    slave, md = started3(sys.argv[2])
    slave.setFMUState(slave.deserializeFMUState(open(sys.argv[3], "rb").read()))
    sys.stdout.write(run3(slave, md, 40, t0=float(sys.argv[4])).tobytes().hex())
""")


@pytest.mark.parametrize("model", MODELS)
def test_a_serialized_fmi3_state_restores_in_another_process_and_continues_bitwise(fmi3_fmus, model, tmp_path):
    _, md = unpack(fmi3_fmus[model])
    # the inputs off their starts, so that every model moves (the state carries them to the other process)
    slave, md = started3(fmi3_fmus[model], {name: [x] for name, x in moved_inputs(md).items()})
    run3(slave, md, 40)
    blob = slave.serializeFMUState(slave.getFMUState())
    here = run3(slave, md, 40, t0=2.0)
    slave.freeInstance()
    (tmp_path / "state.bin").write_bytes(blob)
    other = subprocess.run([sys.executable, "-c", CONTINUE_IN_ANOTHER_PROCESS, str(REPOSITORY), str(fmi3_fmus[model]),
                            str(tmp_path / "state.bin"), repr(2.0)], capture_output=True, text=True, check=True)
    assert bytes.fromhex(other.stdout) == here.tobytes()
    assert np.ptp(here, axis=0).any(), "nothing moved after the state was taken: the check would prove nothing"


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_output_derivatives_are_the_slopes_of_the_outputs_where_declared(fmi3_fmus, model):
    """maxOutputDerivativeOrder = 1 where a solver integrates the model: an output that is a state gives der(x), as
    fmi3GetFloat64 reads it, and every continuous output the slope a very short step shows; a parameter is refused by
    name. A generator, which moves by its exact flow, declares 0 and refuses every request."""
    messages: list[str] = []
    with fmi3_instance(fmi3_fmus[model], messages) as (slave, md):
        slave.enterInitializationMode(startTime=0.0)
        moved = moved_inputs(md)
        if moved:
            slave.setFloat64(references(md, list(moved)), list(moved.values()))
        by_name = {v.name: v for v in md.modelVariables}
        if "max_step" in by_name:
            slave.setFloat64(references(md, ["max_step"]), [1e-4])
        slave.exitInitializationMode()
        run3(slave, md, 10)
        declared = int(md.coSimulation.maxOutputDerivativeOrder or 0)
        outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Float64"
                   and v.variability == "continuous"]
        assert declared == (0 if SPECS[model].exact_flow else 1)
        if not declared:
            with pytest.raises(FMICallException):
                slave.getOutputDerivatives([outputs[0].valueReference], [1])
            assert any("fmi3GetOutputDerivatives" in m for m in messages), messages
            return
        refs = [v.valueReference for v in outputs]
        slopes = np.array(slave.getOutputDerivatives(refs, [1] * len(refs)))
        states = [k for k, v in enumerate(outputs) if f"der({v.name})" in by_name]
        assert list(slopes[states]) == slave.getFloat64(references(md, [f"der({outputs[k].name})" for k in states]))
        before, h = np.array(slave.getFloat64(refs)), 1e-5
        slave.doStep(slave.getFloat64([0])[0], h)  # from the time reached (value reference 0)
        shown = (np.array(slave.getFloat64(refs)) - before) / h
        off = {v.name: (a, b) for v, a, b in zip(outputs, slopes, shown, strict=True)
               if abs(b - a) > 1e-2 * max(abs(a), 1e-6) + 1e-9}
        assert not off, off
        parameter = next(v for v in md.modelVariables if v.causality == "parameter" and v.type == "Float64")
        with pytest.raises(FMICallException):
            slave.getOutputDerivatives([parameter.valueReference], [1])
        assert any("fmi3GetOutputDerivatives" in m and parameter.name in m for m in messages), messages
