"""Every FMU is a valid FMI 2.0 Co-Simulation package: its XML, binary, sources and documentation."""

from __future__ import annotations

import ctypes
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, SPECS, VESSEL_MODELS
from fmpy.validation import validate_fmu
from lxml import etree

from vesselfmu.binary_formats import IMAGE_FILE_MACHINE_AMD64, fat_slices, read_macho, read_pe
from vesselfmu.codegen import c_tables
from vesselfmu.codegen.model_description import instantiation_token, model_description
from vesselfmu.runner import FMU, simulate, unpack
from vesselfmu.variables import MODEL_DESCRIPTIONS, load_model

FMPY_DIR = Path(fmpy.__file__).resolve().parent
XSD = FMPY_DIR / "schema" / "fmi2" / "fmi2ModelDescription.xsd"


def fmi2_function_names(section_title: str) -> set[str]:
    """The functions fmi2Functions.h declares under one of its section banners."""
    header = (FMPY_DIR / "c-code" / "fmi2Functions.h").read_text()
    sections = re.split(r"/\*{10,}\s*\n(.*?)\n\*{10,}/", header)
    names: set[str] = set()
    for title, body in zip(sections[1::2], sections[2::2], strict=True):
        if title.strip() == section_title:  # the header has the banners twice: #defines, then declarations
            names |= set(re.findall(r"FMI2_Export\s+\w+TYPE\s+(fmi2\w+);", body))
    assert names, f"no declarations under {section_title!r} in fmi2Functions.h"
    return names


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validate_finds_no_problem(fmus, model):
    assert validate_fmu(str(fmus[model])) == []


@pytest.mark.parametrize("model", MODELS)
def test_model_description_is_valid_against_the_fmi2_schema(fmus, model):
    schema = etree.XMLSchema(etree.parse(str(XSD)))
    with zipfile.ZipFile(fmus[model]) as z:
        document = etree.fromstring(z.read("modelDescription.xml"))
    assert schema.validate(document), schema.error_log


@pytest.mark.parametrize("model", MODELS)
def test_value_references_are_unique_across_types_and_banded(fmus, model):
    _, md = unpack(fmus[model])
    refs = [v.valueReference for v in md.modelVariables]
    assert len(refs) == len(set(refs))
    bands = {"output": range(1, 1001), "input": range(1001, 2001), "parameter": range(2001, 10000),
             "local": range(10001, 20001), "derivative": range(20001, 30001)}
    for v in md.modelVariables:
        band = "derivative" if v.derivative is not None else v.causality
        assert v.valueReference in bands[band], (v.name, v.valueReference)
    derivatives = [u.variable for u in md.derivatives]
    assert [d.valueReference for d in derivatives] == list(range(20001, 20001 + len(derivatives)))


@pytest.mark.parametrize("model", MODELS)
def test_every_real_variable_has_a_declared_unit_and_a_description(fmus, model):
    _, md = unpack(fmus[model])
    declared = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in declared, v.name


@pytest.mark.parametrize("model", MODELS)
def test_model_structure_lists_every_output_and_the_knowns_it_is_computed_from(fmus, model):
    """Outputs depend on the continuous states (unless they are one) and on no input but those their table entry
    names; the initial unknowns are the calculated outputs, states and derivatives, each once."""
    _, md = unpack(fmus[model])
    spec = SPECS[model]
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert [u.variable for u in md.outputs] == outputs
    states = [u.variable.derivative for u in md.derivatives]
    assert len(states) == (spec.n_states if spec.model_exchange else 0)
    for unknown in md.outputs:
        declared = spec.by_name()[unknown.variable.name].depends_on
        inputs = [d for d in unknown.dependencies if d.causality == "input"]
        assert all(declared is None or d.name in declared for d in inputs), unknown.variable.name
        others = [d for d in unknown.dependencies if d.causality != "input"]
        assert others == ([] if unknown.variable in states else sorted(states, key=md.modelVariables.index)), \
            unknown.variable.name
        if not spec.model_exchange:  # Co-Simulation only: outputs are computed at the end of a step
            assert unknown.dependencies == []
    calculated = [v for v in [*outputs, *states, *(u.variable for u in md.derivatives)] if v.initial == "calculated"]
    assert [u.variable for u in md.initialUnknowns] == sorted(set(calculated), key=md.modelVariables.index)
    for unknown in md.initialUnknowns:  # absent ("depends on all knowns"): parameters are knowns there too
        assert unknown.dependencies is None, unknown.variable.name


def test_an_initial_unknown_depends_on_parameters_which_is_why_it_lists_no_dependencies(fmus):
    """In Initialization Mode WaveGenerator's wave elevation, computed from the start values, changes with the
    significant wave height Hs, a parameter: a dependencies list of inputs and states would deny that."""
    elevations = []
    for hs in (0.01, 2.0):
        with FMU(fmus["WaveGenerator"]) as fmu:
            fmu.raw.setupExperiment(startTime=0.0)
            fmu.raw.enterInitializationMode()
            fmu.set({"Hs": hs})
            elevations.append(fmu.get(["wave_elevation"])[0])
    assert elevations[0] != elevations[1], elevations


@pytest.mark.parametrize("model", MODELS)
def test_packaged_files_are_what_the_variable_table_generates_now(fmus, model):
    """Nothing drifts: the XML and the C table inside the FMU equal a fresh generation from the TOML."""
    spec = load_model(MODEL_DESCRIPTIONS / f"{model}.toml")
    token = instantiation_token(spec)
    with zipfile.ZipFile(fmus[model]) as z:
        xml = z.read("modelDescription.xml")
        table = z.read(f"sources/{model}_variables.c").decode()
        header = z.read(f"sources/{model}_variables.h").decode()
        docs = z.read("documentation/index.html").decode()
    sources = [f.get("name") for f in etree.fromstring(xml).find("CoSimulation").iter("File")]
    assert xml == model_description(spec, token, sources)
    assert table == c_tables.table_source(spec)
    assert header == c_tables.header(spec, token)
    for v in spec.variables:
        assert (v.c_name if v.c_index else v.name) in docs


def fmi2_api() -> set[str]:
    """Every FMI 2.0 function: a binary holds Co-Simulation and Model Exchange (a model that moves by its exact flow
    refuses to be instantiated for Model Exchange, but exports its functions as every FMI 2.0 binary does)."""
    return (fmi2_function_names("Common Functions") | fmi2_function_names("Functions for FMI2 for Co-Simulation")
            | fmi2_function_names("Functions for FMI2 for Model Exchange"))


def fmi3_api() -> set[str]:
    """Every function fmi3Functions.h declares: an FMI 3.0 binary exports them all (FMI 3.0 section 2.5)."""
    header = (FMPY_DIR / "c-code" / "fmi3Functions.h").read_text()
    names = set(re.findall(r"FMI3_Export\s+\w+TYPE\s+(fmi3\w+);", header))
    assert len(names) > 50, "fmi3Functions.h declares fewer functions than FMI 3.0 has"
    return names


def _packaged(fmus, model: str, member: str) -> bytes:
    with zipfile.ZipFile(fmus[model]) as z:
        assert member in z.namelist(), f"{member} is not in {model}.fmu"
        return z.read(member)


@pytest.mark.parametrize("model", MODELS)
def test_linux_binary_loads_and_exports_exactly_the_fmi2_api(fmus, model):
    directory, _ = unpack(fmus[model])
    binary = Path(directory) / "binaries" / "linux64" / f"{model}.so"
    library = ctypes.CDLL(str(binary))
    library.fmi2GetVersion.restype = ctypes.c_char_p
    assert library.fmi2GetVersion() == b"2.0"
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(binary)], capture_output=True, text=True,
                             check=True).stdout.split()[2::3]
    assert set(symbols) == fmi2_api()
    needed = re.findall(r"\(NEEDED\).*\[(.*)\]", subprocess.run(["readelf", "-d", str(binary)], capture_output=True,
                                                                 text=True, check=True).stdout)
    assert set(needed) <= {"libc.so.6", "libm.so.6"}


@pytest.mark.external
@pytest.mark.fmu_builds("every platform")
@pytest.mark.parametrize("model", MODELS)
def test_windows_dll_exports_exactly_the_fmi2_api(fmus, model):
    dll = read_pe(_packaged(fmus, model, f"binaries/win64/{model}.dll"))
    assert dll.machine == IMAGE_FILE_MACHINE_AMD64 and dll.is_dll
    assert set(dll.exports) == fmi2_api()


@pytest.mark.external
@pytest.mark.fmu_builds("every platform")
@pytest.mark.parametrize("model", MODELS)
def test_macos_dylib_exports_exactly_the_fmi2_api_in_both_slices(fmus, model):
    data = _packaged(fmus, model, f"binaries/darwin64/{model}.dylib")
    expected = {"_" + name for name in fmi2_api()}  # Mach-O C names carry a leading underscore
    slices = fat_slices(data)
    assert [s.architecture for s in slices] == ["x86_64", "arm64"]
    for s in slices:
        # ld64.lld links them and exports no linker-made symbol (zig's linker exported ___dso_handle and
        # __mh_dylib_header): nothing but the FMI functions
        assert set(read_macho(data[s.offset:s.offset + s.size]).exports) == expected, s.architecture


@pytest.mark.parametrize("model", MODELS)
def test_documentation_and_reference_result_are_packaged(fmus, model):
    with zipfile.ZipFile(fmus[model]) as z:
        names = set(z.namelist())
        assert "documentation/index.html" in names
        reference = z.read("documentation/reference_result.csv").decode().splitlines()
    assert reference[0].startswith('"time"')
    assert len(reference) > 10


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "fmpy", *args], capture_output=True, text=True)


# Components whose every input is 0 by default, so that one left unconnected in a system acts on nothing:
# a rudder without its order stays amidships.
INERT_UNCONNECTED = ["RudderForce"]


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulate_from_the_command_line_with_defaults(fmus, model, tmp_path):
    out = tmp_path / "result.csv"
    run = _cli("simulate", str(fmus[model]), "--output-file", str(out))
    assert run.returncode == 0, run.stderr
    result = np.genfromtxt(out, delimiter=",", names=True)
    _, md = unpack(fmus[model])
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    if model in VESSEL_MODELS:  # the default inputs drive the default vessel forward: it moves
        assert np.hypot(result["x"][-1], result["y"][-1]) > 1.0
    elif model in INERT_UNCONNECTED:  # without its orders and inputs, it does nothing
        assert all(np.all(result[name] == 0.0) for name in result.dtype.names[1:])
    else:  # a controller with its default command acts
        assert any(np.ptp(result[name]) > 0 for name in result.dtype.names[1:])


@pytest.mark.parametrize("model", VESSEL_MODELS)
def test_fmpy_simulate_from_the_command_line_with_an_input_file(fmus, model, tmp_path):
    inputs = tmp_path / "input.csv"
    inputs.write_text('"time","tau_u","tau_r"\n0,0,0\n5,0,0\n5,0,0.2\n20,0,0.2\n')
    out = tmp_path / "result.csv"
    run = _cli("simulate", str(fmus[model]), "--input-file", str(inputs), "--stop-time", "20",
               "--output-file", str(out))
    assert run.returncode == 0, run.stderr
    result = np.genfromtxt(out, delimiter=",", names=True)
    # The command line applied the file: the same inputs from Python give the same trajectory.
    expected = simulate(fmus[model], stop_time=20.0, step_size=float(result["time"][1]),
                        inputs=[(0.0, {"tau_u": 0.0, "tau_r": 0.0}), (5.0, {"tau_r": 0.2})], outputs=["x", "psi", "u"])
    for name in ("x", "psi", "u"):
        assert np.allclose(result[name], expected[name], rtol=1e-9, atol=1e-12), name
    # and the file mattered: with the default inputs the vessel goes elsewhere
    default = simulate(fmus[model], stop_time=20.0, step_size=float(result["time"][1]), outputs=["x"])
    assert abs(default["x"][-1] - result["x"][-1]) > 0.1


def test_fmpy_simulate_with_start_values_changes_the_result(fmus, tmp_path):
    out = tmp_path / "result.csv"
    run = _cli("simulate", str(fmus["Ship3DOFSimplified"]), "--start-values", "tau_u", "0", "tau_r", "0",
               "u", "2.0", "--stop-time", "50", "--output-file", str(out))
    assert run.returncode == 0, run.stderr
    result = np.genfromtxt(out, delimiter=",", names=True)
    assert result["u"][0] == 2.0
    assert result["u"][-1] == pytest.approx(2.0 * np.exp(-50.0 * 2.15e4 / 1.2e5), rel=1e-6)
