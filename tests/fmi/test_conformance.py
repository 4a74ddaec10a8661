"""Conformance beyond `fmpy validate`, which reads only the XML: the archive's layout, a binary in the right format
for every platform folder with exactly the FMI 2.0 API exported, the causality, variability,
initial and start attributes against the table of the FMI 2.0 standard, unique value references, and the
fmi-cross-check layout that vesselfmu.cross_check generates for each FMU.

Each checker returns the problems it finds; the tests that feed it broken input show it finds them.
"""

from __future__ import annotations

import re
import struct
import subprocess
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, SPECS
from fmpy.cross_check.validate_vendor_repo import validate_repo
from fmpy.util import read_csv, read_ref_opt_file, validate_result
from lxml import etree
from test_fmu_package import fmi2_api

from vesselfmu import cross_check
from vesselfmu.binary_formats import IMAGE_FILE_MACHINE_AMD64, FormatError, fat_slices, read_macho, read_pe
from vesselfmu.build import PLATFORM_TARGETS, PLATFORMS

pytestmark = [pytest.mark.external, pytest.mark.fmu_builds("every platform")]

TOP_LEVEL = {"modelDescription.xml", "binaries", "sources", "documentation"}
PLAIN_SEGMENT = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*")

# FMI 2.0 standard, section 2.2.7 (Definition of Model Variables): the combinations of variability (rows) and
# causality (columns) that the table allows, each with the values `initial` may take there: (A) exact;
# (B) calculated or approx; (C) calculated, exact or approx; (D) input and (E) independent, where `initial`
# must not be given. The first value is the default when `initial` is absent. Every other combination is one of
# the table's (a) to (e), which "do not make sense". Further: "If initial = 'exact' or 'approx', or causality =
# 'input', a start value must be provided. If initial = 'calculated', or causality = 'independent', it is not
# allowed to provide a start value", and only Real variables can be continuous.
A, B, C, D_E = ("exact",), ("calculated", "approx"), ("calculated", "exact", "approx"), (None,)
INITIAL = {
    ("constant", "output"): A, ("constant", "local"): A,
    ("fixed", "parameter"): A, ("fixed", "calculatedParameter"): B, ("fixed", "local"): B,
    ("tunable", "parameter"): A, ("tunable", "calculatedParameter"): B, ("tunable", "local"): B,
    ("discrete", "input"): D_E, ("discrete", "output"): C, ("discrete", "local"): C,
    ("continuous", "input"): D_E, ("continuous", "output"): C, ("continuous", "local"): C,
    ("continuous", "independent"): D_E,
}
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


def variable_problems(model_description: bytes) -> list[str]:
    """The attributes of every ScalarVariable as written in the XML (fmpy fills in defaults, hiding absence)."""
    problems = []
    seen: dict[str, str] = {}
    for sv in etree.fromstring(model_description).iter("ScalarVariable"):
        name = sv.get("name")
        vr = sv.get("valueReference")
        if vr in seen:
            problems.append(f"{name}: valueReference {vr} is {seen[vr]}'s too")
        seen[vr] = name
        typed = [child for child in sv if child.tag in TYPES]
        if len(typed) != 1:
            problems.append(f"{name}: {len(typed)} type elements")
            continue
        vtype, start = typed[0].tag, typed[0].get("start")
        causality, variability = sv.get("causality", "local"), sv.get("variability", "continuous")
        allowed = INITIAL.get((variability, causality))
        if allowed is None:
            problems.append(f"{name}: variability {variability} with causality {causality} is not allowed")
            continue
        if variability == "continuous" and vtype != "Real":
            problems.append(f"{name}: a {vtype} cannot be continuous")
        given = sv.get("initial")
        if given is not None and (allowed == D_E or given not in allowed):
            problems.append(f"{name}: initial={given} is not allowed for {variability} {causality}")
            continue
        initial = given or allowed[0]
        if (initial in ("exact", "approx") or causality == "input") and start is None:
            problems.append(f"{name}: {causality} with initial={initial} needs a start value")
        if (initial == "calculated" or causality == "independent") and start is not None:
            problems.append(f"{name}: {causality} with initial={initial} must not have a start value")
    return problems


def archive_problems(fmu: Path) -> list[str]:
    """The ZIP layout of FMI 2.0 section 2.3, as strictly as our FMUs keep it."""
    problems = []
    with zipfile.ZipFile(fmu) as z:
        infos = z.infolist()
        names = [i.filename for i in infos]
        xml = z.read("modelDescription.xml") if "modelDescription.xml" in names else None
    if len(set(names)) != len(names):
        problems.append("duplicate entries")
    for info in infos:
        segments = info.filename.rstrip("/").split("/")
        if not all(PLAIN_SEGMENT.fullmatch(s) for s in segments):  # no /abs, C:, .., empty, \ or odd names
            problems.append(f"{info.filename}: not a plain relative path")
        if segments[0] not in TOP_LEVEL:
            problems.append(f"{info.filename}: unexpected at the top level")
        if info.is_dir() and not any(n.startswith(info.filename) and n != info.filename for n in names):
            problems.append(f"{info.filename}: an empty directory entry")
        if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            problems.append(f"{info.filename}: compression {info.compress_type}, not deflate or stored")
        if info.flag_bits & 0x1:
            problems.append(f"{info.filename}: encrypted")
    if xml is None:
        return [*problems, "no modelDescription.xml at the root"]
    root = etree.fromstring(xml)
    cs = root.find("CoSimulation")
    if cs is None:
        return [*problems, "not a Co-Simulation FMU"]
    identifier = cs.get("modelIdentifier")
    me = root.find("ModelExchange")
    if me is not None and (me.get("modelIdentifier") != identifier or
                           [f.get("name") for f in me.iter("File")] != [f.get("name") for f in cs.iter("File")]):
        problems.append("ModelExchange has another binary or other sources than CoSimulation")
    files = {n for n in names if not n.endswith("/")}
    binaries = {n for n in files if n.startswith("binaries/")}
    expected = {f"binaries/{p}/{identifier}{PLATFORM_TARGETS[p].suffix}" for p in PLATFORMS}
    problems += [f"{n}: missing" for n in sorted(expected - binaries)]
    problems += [f"{n}: not a binary of a platform folder" for n in sorted(binaries - expected)]
    sources = {n.removeprefix("sources/") for n in files if n.startswith("sources/")}
    listed = [f.get("name") for f in cs.iter("File")]
    problems += [f"sources/{s}: listed in SourceFiles, not in the archive" for s in listed if s not in sources]
    problems += [f"sources/{s}: a C file not listed in SourceFiles" for s in sorted(sources)
                 if s.endswith(".c") and s not in listed]
    if "documentation/index.html" not in files:
        problems.append("no documentation/index.html")
    return problems


def elf_exports(data: bytes, tmp_path: Path) -> set[str]:
    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        raise FormatError("not a 64-bit little-endian ELF file")
    e_type, e_machine = struct.unpack_from("<HH", data, 16)
    if (e_type, e_machine) != (3, 62):  # ET_DYN, EM_X86_64
        raise FormatError(f"ELF type {e_type} for machine {e_machine}, not a shared object for x86-64")
    path = tmp_path / "binary.so"
    path.write_bytes(data)
    return set(subprocess.run(["nm", "-D", "--defined-only", str(path)], capture_output=True, text=True,
                              check=True).stdout.split()[2::3])


def binary_exports(platform: str, data: bytes, tmp_path: Path) -> set[str]:
    """The exported C names of a platform folder's binary, read as that platform reads it (raises if it cannot)."""
    if platform == "linux64":
        return elf_exports(data, tmp_path)
    if platform == "win64":
        dll = read_pe(data)
        if dll.machine != IMAGE_FILE_MACHINE_AMD64 or not dll.is_dll:
            raise FormatError("not an x86-64 DLL")
        return set(dll.exports)
    exports = [set(read_macho(data[s.offset:s.offset + s.size]).exports) for s in fat_slices(data)]
    if not exports or any(e != exports[0] for e in exports):
        raise FormatError("the slices of the universal binary export different names")
    return {name.removeprefix("_") for name in exports[0]}


def thin_binary_exports(folder: str, data: bytes, tmp_path: Path) -> set[str]:
    """The exported C names of an FMI 3.0 binaries/ folder's binary (one architecture each), read as its system reads
    it (raises if it cannot)."""
    if folder == "x86_64-linux":
        return elf_exports(data, tmp_path)
    if folder == "x86_64-windows":
        return binary_exports("win64", data, tmp_path)
    dylib = read_macho(data)
    expected = {"x86_64-darwin": "x86_64", "aarch64-darwin": "arm64"}[folder]
    if dylib.architecture != expected:
        raise FormatError(f"a {dylib.architecture} dylib in {folder}")
    return {name.removeprefix("_") for name in dylib.exports}


@pytest.mark.parametrize("model", MODELS)
def test_archive_has_the_fmi2_layout(fmus, model):
    assert archive_problems(fmus[model]) == []


@pytest.mark.parametrize("model", MODELS)
def test_every_platform_folder_has_a_binary_of_its_platform_exporting_exactly_the_api(fmus, model, tmp_path):
    with zipfile.ZipFile(fmus[model]) as z:
        binaries = {n: z.read(n) for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")}
    assert {n.split("/")[1] for n in binaries} == set(PLATFORMS)
    for name, data in binaries.items():
        assert binary_exports(name.split("/")[1], data, tmp_path) == fmi2_api(), name


@pytest.mark.parametrize("model", MODELS)
def test_attributes_and_start_values_are_where_the_fmi2_table_allows_them(fmus, model):
    with zipfile.ZipFile(fmus[model]) as z:
        assert variable_problems(z.read("modelDescription.xml")) == []


def _description(*variables: str) -> bytes:
    return ("<fmiModelDescription><ModelVariables>" + "".join(variables) + "</ModelVariables></fmiModelDescription>"
            ).encode()


@pytest.mark.parametrize(("variable", "problem"), [
    ('<ScalarVariable name="a" valueReference="1" causality="output" initial="calculated"><Real start="1"/>'
     "</ScalarVariable>", "must not have a start value"),
    ('<ScalarVariable name="a" valueReference="1" causality="output"><Real start="1"/></ScalarVariable>',
     "must not have a start value"),  # calculated is the default of a continuous output
    ('<ScalarVariable name="a" valueReference="1" causality="parameter" variability="fixed"><Real/>'
     "</ScalarVariable>", "needs a start value"),
    ('<ScalarVariable name="a" valueReference="1" causality="input"><Real/></ScalarVariable>', "needs a start"),
    ('<ScalarVariable name="a" valueReference="1" causality="input" initial="exact"><Real start="0"/>'
     "</ScalarVariable>", "initial=exact is not allowed"),
    ('<ScalarVariable name="a" valueReference="1" causality="parameter" variability="fixed" initial="approx">'
     '<Real start="0"/></ScalarVariable>', "initial=approx is not allowed"),
    ('<ScalarVariable name="a" valueReference="1" causality="output" initial="approx"><Real/></ScalarVariable>',
     "needs a start value"),
    ('<ScalarVariable name="a" valueReference="1" causality="parameter"><Real start="0"/></ScalarVariable>',
     "continuous with causality parameter is not allowed"),
    ('<ScalarVariable name="a" valueReference="1" causality="output" variability="fixed"><Real/>'
     "</ScalarVariable>", "fixed with causality output is not allowed"),
    ('<ScalarVariable name="a" valueReference="1" causality="output"><Integer/></ScalarVariable>',
     "cannot be continuous"),
    ('<ScalarVariable name="a" valueReference="1" causality="output" variability="discrete"><Integer/>'
     '</ScalarVariable><ScalarVariable name="b" valueReference="1" causality="output"><Real/></ScalarVariable>',
     "valueReference 1 is a's too"),
])
def test_the_variable_checker_finds_what_the_standard_forbids(variable, problem):
    problems = variable_problems(_description(variable))
    assert len(problems) == 1 and problem in problems[0], problems


def test_the_variable_checker_accepts_what_the_standard_allows():
    assert variable_problems(_description(
        '<ScalarVariable name="p" valueReference="1" causality="parameter" variability="fixed"><Real start="1"/>'
        "</ScalarVariable>",
        '<ScalarVariable name="u" valueReference="2" causality="input"><Real start="0"/></ScalarVariable>',
        '<ScalarVariable name="y" valueReference="3" causality="output"><Real/></ScalarVariable>',
        '<ScalarVariable name="x" valueReference="4" causality="output" initial="exact"><Real start="0"/>'
        "</ScalarVariable>",
        '<ScalarVariable name="k" valueReference="5" causality="output" variability="discrete"><Integer/>'
        "</ScalarVariable>",
        '<ScalarVariable name="c" valueReference="6" causality="local" variability="constant"><Real start="2"/>'
        "</ScalarVariable>",
        '<ScalarVariable name="t" valueReference="7" causality="independent"><Real/></ScalarVariable>',
    )) == []


def test_the_archive_checker_finds_a_broken_layout(fmus, tmp_path):
    broken = tmp_path / "Ship3DOF.fmu"
    with zipfile.ZipFile(fmus["Ship3DOF"]) as original, zipfile.ZipFile(broken, "w") as copy:
        for item in original.infolist():
            if item.filename not in ("binaries/win64/Ship3DOF.dll", "sources/rk4.c", "documentation/index.html",
                                     "modelDescription.xml"):
                copy.writestr(item, original.read(item.filename))
        xml = original.read("modelDescription.xml").replace(b'<ModelExchange modelIdentifier="Ship3DOF"',
                                                            b'<ModelExchange modelIdentifier="Ship3DOF_me"')
        copy.writestr("modelDescription.xml", xml)
        copy.writestr("model.txt", "")
        copy.writestr("../escape.txt", "")
        copy.writestr("binaries/linux32/Ship3DOF.so", "")
        copy.writestr("sources/extra.c", "")
        copy.writestr("resources/", "")
    problems = "\n".join(archive_problems(broken))
    for expected in ("model.txt: unexpected at the top level", "../escape.txt: not a plain relative path",
                     "binaries/win64/Ship3DOF.dll: missing", "binaries/linux32/Ship3DOF.so: not a binary",
                     "sources/rk4.c: listed in SourceFiles, not in the archive",
                     "sources/extra.c: a C file not listed", "no documentation/index.html",
                     "resources/: an empty directory entry",
                     "ModelExchange has another binary or other sources than CoSimulation"):
        assert expected in problems, problems


def test_the_binary_check_rejects_a_binary_of_another_platform(fmus, tmp_path):
    with zipfile.ZipFile(fmus["Ship3DOF"]) as z:
        dll, so = z.read("binaries/win64/Ship3DOF.dll"), z.read("binaries/linux64/Ship3DOF.so")
    with pytest.raises(FormatError):
        binary_exports("linux64", dll, tmp_path)
    with pytest.raises(FormatError):
        binary_exports("win64", so, tmp_path)
    with pytest.raises(FormatError):
        binary_exports("darwin64", so, tmp_path)


# --- the fmi-cross-check layout ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def tree(fmus, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("cross-check")
    cross_check.write_tree([fmus[m] for m in MODELS], root)
    return root


def _folder(tree: Path, platform: str, model: str) -> Path:
    return cross_check.model_directory(tree, platform, model)


def _check_csv(path: Path, names: list[str]) -> list[str]:
    """Appendix B of the cross-check rules: quoted names, unquoted C numbers, no trailing separator, < 1 MB."""
    lines = path.read_text().splitlines()
    problems = [] if path.stat().st_size < 1_000_000 else [f"{path.name} is larger than 1 MB"]
    if lines[0] != ",".join(f'"{n}"' for n in ["time", *names]):
        problems.append(f"{path.name}: header {lines[0]}")
    for line in lines[1:]:
        fields = line.split(",")
        if len(fields) != len(names) + 1 or not all(re.fullmatch(r"-?\d+(\.\d*)?(e[-+]?\d+)?", f) for f in fields):
            problems.append(f"{path.name}: row {line!r}")
            break
    time = np.array([float(line.split(",")[0]) for line in lines[1:]])
    if np.any(np.diff(time) < 0):
        problems.append(f"{path.name}: time decreases")
    return problems


@pytest.mark.parametrize("model", MODELS)
def test_cross_check_folders_have_the_files_the_rules_ask_for(fmus, tree, model):
    spec = SPECS[model]
    inputs = [v.name for v in sorted(spec.of_role("input"), key=lambda v: v.value_reference)]
    outputs = [v.name for v in sorted(spec.of_role("state", "output"), key=lambda v: v.value_reference)]
    for platform in PLATFORMS:
        folder = _folder(tree, platform, model)
        expected = {f"{model}.fmu", f"{model}_ref.csv", f"{model}_ref.opt", "README.md"}
        assert {p.name for p in folder.iterdir()} == expected | ({f"{model}_in.csv"} if inputs else set())
        assert (folder / f"{model}.fmu").read_bytes() == fmus[model].read_bytes()
        opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
        de = spec.default_experiment
        assert (opt["StartTime"], opt["StopTime"]) == (de["start"], de["stop"])
        assert opt["StepSize"] / de["step"] in (1, 2, 4, 8, 16) and (opt["StopTime"] - opt["StartTime"]) / \
            opt["StepSize"] <= 1000
        reference = read_csv(str(folder / f"{model}_ref.csv"))
        recorded = list(reference.dtype.names[1:])
        assert recorded == outputs[:10]
        assert _check_csv(folder / f"{model}_ref.csv", recorded) == []
        assert reference["time"][0] == opt["StartTime"] and reference["time"][-1] == pytest.approx(opt["StopTime"])
        if inputs:
            assert _check_csv(folder / f"{model}_in.csv", inputs) == []
        readme = (folder / "README.md").read_text()
        assert model in readme and f"fmpy simulate {model}.fmu" in readme


def test_fmpy_cross_check_validator_finds_no_problem_in_the_tree(tree):
    fmu_count, result_count, problems = validate_repo(str(tree))
    assert (fmu_count, result_count, problems) == (len(MODELS) * len(PLATFORMS), 0, [])


def _importer_run(folder: Path, model: str, *, use_inputs: bool = True) -> tuple[np.ndarray, np.ndarray, dict]:
    """What an importer does with the folder: the options, the inputs and the reference's variables."""
    opt = read_ref_opt_file(str(folder / f"{model}_ref.opt"))
    reference = read_csv(str(folder / f"{model}_ref.csv"))
    in_csv = folder / f"{model}_in.csv"
    inputs = read_csv(str(in_csv)) if use_inputs and in_csv.exists() else None
    result = fmpy.simulate_fmu(str(folder / f"{model}.fmu"), start_time=opt["StartTime"], stop_time=opt["StopTime"],
                               output_interval=opt["StepSize"], input=inputs, output=list(reference.dtype.names[1:]))
    return result, reference, opt


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_with_the_input_file_and_options_reproduces_the_reference(tree, model):
    result, reference, opt = _importer_run(_folder(tree, "linux64", model), model)
    # fmpy's band comparison is what `python -m fmpy.cross_check` marks `passed` below 0.1; it finds a few
    # "outliers" even in a reference compared with itself when the signal turns within a few samples (the wave
    # loads of WaveGenerator), so the exact equality below is the real test.
    assert validate_result(result, reference, stop_time=opt["StopTime"]) < 0.1
    for name in reference.dtype.names:
        assert np.array_equal(result[name], reference[name]), name  # the same binary: the same bits


STEPPED = [m for m in MODELS if any(v.start for v in SPECS[m].of_role("input"))]


@pytest.mark.parametrize("model", STEPPED)
def test_an_importer_that_ignores_the_input_file_misses_the_reference(tree, model):
    result, reference, _ = _importer_run(_folder(tree, "linux64", model), model, use_inputs=False)
    half = len(reference) // 2
    assert any(not np.allclose(result[n][half + 2:], reference[n][half + 2:], rtol=1e-6, atol=1e-9)
               for n in reference.dtype.names[1:])
    # Up to the step the schedule holds the start values: the same trajectory, but for rounding (fmpy steps to
    # the input's event time, which splits the communication steps a little differently).
    for name in reference.dtype.names:
        assert np.allclose(result[name][:half], reference[name][:half], rtol=1e-12, atol=1e-12), name


def test_most_fmus_with_inputs_get_a_varying_schedule():
    """The exceptions have inputs that are all 0 by default: a ship's orders and disturbances
    (MarinerShip), the vessel's motion a generator reads (WaveGenerator), or a component that does
    nothing unconnected (RudderForce)."""
    with_inputs = [m for m in MODELS if SPECS[m].of_role("input")]
    assert len(STEPPED) >= len(with_inputs) - 3, sorted(set(with_inputs) - set(STEPPED))
