"""The win64, darwin64 and linux64 binaries are what their platforms load, and the Windows one computes what Linux does,
in the FMI 2.0 FMUs and in the FMI 3.0 ones (binaries/x86_64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin).

- linux64 asks for no glibc symbol version newer than the floor (GLIBC_2.17), so it loads on old distributions;
- win64 imports only DLLs that every Windows 10 has, no MinGW runtime;
- darwin64 is a universal binary of x86_64 and arm64 dylibs linked against libSystem only, arm64 signed (FMI 3.0:
  the two dylibs, one per folder);
- the same build twice, from sources elsewhere, gives the same bytes;
- under wine, the DLL runs a scenario (tests/c/fmi_platform_driver.c, cross-compiled for Windows, through FMI 2.0 or
  FMI 3.0 Co-Simulation as the binary is) whose trajectory agrees with the same driver and scenario on the Linux .so
  to 1e-12.

Wine is installed here with apt-get when missing (as build_scripts/install_dependencies.sh test does); when that
is impossible the wine tests fail, saying so, rather than skip. The exported-symbol checks of all three
platforms are in test_fmu_package.py.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, REPOSITORY

from vesselfmu import build, cli
from vesselfmu.binary_formats import (
    CPU_TYPE_ARM64,
    CPU_TYPE_X86_64,
    MH_DYLIB,
    MH_MAGIC_64,
    fat_macho,
    fat_slices,
    read_macho,
    read_pe,
)
from vesselfmu.build import (
    BUILD_DIR,
    GLIBC_FLOOR,
    MACOS_FLOOR,
    PLATFORM_TARGETS,
    PLATFORMS,
    STAGE_DIRS,
    BuildError,
    resolve_platforms,
    zig_available,
    zig_cc,
    zig_compile,
)
from vesselfmu.runner import unpack

pytestmark = [pytest.mark.external, pytest.mark.fmu_builds("every platform")]

FMPY_C_CODE = Path(fmpy.__file__).resolve().parent / "c-code"
DRIVER_SOURCE = REPOSITORY / "tests" / "c" / "fmi_platform_driver.c"
DRIVER_FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-isystem", str(FMPY_C_CODE)]
N_STEPS = 200
TOLERANCE = 1e-12  # relative to max(1, |value|)

# Windows system DLLs: the Universal CRT's API sets (Windows 10 and later), its implementation, the old
# msvcrt, and the kernel. A MinGW runtime (libgcc_s_seh-1.dll, libwinpthread-1.dll, ...) is none of these.
WINDOWS_SYSTEM_DLL = re.compile(r"(kernel32|ucrtbase|msvcrt|api-ms-win-crt-[a-z]+-l1-1-0)\.dll", re.IGNORECASE)


# The binaries/ folder of each platform in each standard: FMI 3.0 has one per architecture (macOS: two thin dylibs
# where FMI 2.0 has one universal binary).
FOLDERS = {(standard, platform): target.folders(standard) for platform, target in PLATFORM_TARGETS.items()
           for standard in ("fmi2", "fmi3")}
SUFFIX = {folder: target.suffix for (_, platform), folders in FOLDERS.items() for folder in folders
          for target in [PLATFORM_TARGETS[platform]]}


def _member(fmu: Path, model: str, folder: str) -> Path:
    directory, _ = unpack(fmu)
    path = Path(directory) / "binaries" / folder / (model + SUFFIX[folder])
    assert path.is_file(), f"{path.relative_to(directory)} is not in {fmu.name}"
    return path


@pytest.fixture(scope="module")
def packages(fmus, fmi3_fmus) -> dict[str, dict[str, Path]]:
    """The FMUs of each standard, by model."""
    return {"fmi2": fmus, "fmi3": fmi3_fmus}


STANDARD_MODELS = [(standard, model) for standard in ("fmi2", "fmi3") for model in MODELS]


def _run(command: list[str], **kwargs: object) -> subprocess.CompletedProcess:
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    assert result.returncode == 0, f"{' '.join(map(str, command))}\nexit {result.returncode}\n{result.stderr}"
    return result


@pytest.fixture(scope="module", autouse=True)
def _zig() -> None:
    assert zig_available(), "zig cross-compiles the win64 and darwin64 binaries: python3 -m pip install ziglang"


# ------------------------------------------------------------------------------------------------
# linux64: the glibc floor
# ------------------------------------------------------------------------------------------------

def glibc_versions_needed(binary: Path) -> set[str]:
    """The GLIBC_x.y versions in the binary's version-needs section (.gnu.version_r), which is what the
    dynamic loader checks against the installed glibc."""
    text = _run(["readelf", "-V", "--wide", str(binary)]).stdout
    needs = text.split("Version needs section", 1)
    return set(re.findall(r"Name: (GLIBC_[0-9.]+)", needs[1])) if len(needs) == 2 else set()


def _version(name: str) -> tuple[int, ...]:
    return tuple(int(x) for x in name.removeprefix("GLIBC_").split("."))


@pytest.mark.parametrize(("standard", "model"), STANDARD_MODELS)
def test_linux_binary_needs_no_glibc_newer_than_the_floor(packages, standard, model):
    binary = _member(packages[standard][model], model, FOLDERS[standard, "linux64"][0])
    versions = glibc_versions_needed(binary)
    assert versions, "no GLIBC version needed at all: the reader did not find the version-needs section"
    too_new = sorted(v for v in versions if _version(v) > _version(f"GLIBC_{GLIBC_FLOOR}"))
    assert not too_new, f"{binary.name} needs {too_new}, newer than GLIBC_{GLIBC_FLOOR}"


def test_the_glibc_check_sees_a_newer_version(tmp_path):
    """Control: exp() linked against this machine's glibc (2.29 gave it a new version) is caught."""
    source = tmp_path / "uses_exp.c"
    source.write_text("#include <math.h>\ndouble f(double x) { return exp(x); }\n")
    library = tmp_path / "uses_exp.so"
    _run(["cc", "-shared", "-fPIC", "-O2", "-fno-builtin", str(source), "-o", str(library), "-lm"])
    assert "GLIBC_2.29" in glibc_versions_needed(library)


# ------------------------------------------------------------------------------------------------
# win64: imports
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize(("standard", "model"), STANDARD_MODELS)
def test_windows_dll_imports_only_windows_system_dlls(packages, standard, model):
    dll = read_pe(_member(packages[standard][model], model, FOLDERS[standard, "win64"][0]).read_bytes())
    assert dll.imported_dlls, "no imports read at all"
    foreign = [name for name in dll.imported_dlls if not WINDOWS_SYSTEM_DLL.fullmatch(name)]
    assert not foreign, f"{model}.dll needs DLLs that Windows does not have: {foreign}"


def test_the_pe_reader_agrees_with_binutils(fmus):
    """The export and import tables read in Python are those objdump reads."""
    model = MODELS[0]
    dll = _member(fmus[model], model, "win64")
    text = _run(["objdump", "-p", str(dll)]).stdout
    names = text.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    parsed = read_pe(dll.read_bytes())
    assert set(re.findall(r"\]\s+(\w+)", names)) == set(parsed.exports)
    assert re.findall(r"DLL Name: (\S+)", text) == list(parsed.imported_dlls)


# ------------------------------------------------------------------------------------------------
# darwin64: a universal binary
# ------------------------------------------------------------------------------------------------

def _check_dylib(dylib, architecture: str, model: str) -> None:
    assert dylib.architecture == architecture
    assert dylib.filetype == MH_DYLIB
    assert dylib.dylibs == ("/usr/lib/libSystem.B.dylib",)
    assert dylib.install_name == f"@rpath/{model}.dylib"
    assert dylib.minimum_os == tuple(int(x) for x in f"{MACOS_FLOOR}.0".split(".")[:3])
    if architecture == "arm64":  # macOS on arm64 loads no unsigned code; ld64.lld signs ad hoc
        assert dylib.code_signature


@pytest.mark.parametrize("model", MODELS)
def test_macos_binary_is_universal_with_x86_64_and_arm64_dylibs(fmus, model):
    path = _member(fmus[model], model, "darwin64")
    data = path.read_bytes()
    slices = fat_slices(data)
    assert [s.architecture for s in slices] == ["x86_64", "arm64"]
    for s in slices:
        _check_dylib(read_macho(data[s.offset:s.offset + s.size]), s.architecture, model)
    if shutil.which("file"):
        description = _run(["file", "-b", str(path)]).stdout
        assert "universal binary with 2 architectures" in description, description
        assert "x86_64" in description and "arm64" in description, description


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_macos_binaries_are_a_thin_dylib_per_architecture(fmi3_fmus, model):
    for folder, architecture in (("x86_64-darwin", "x86_64"), ("aarch64-darwin", "arm64")):
        _check_dylib(read_macho(_member(fmi3_fmus[model], model, folder).read_bytes()), architecture, model)


def test_fat_header_round_trips():
    """The writer and the reader of the fat header agree on made-up slices, each aligned, bytes intact."""
    thin = [struct.pack("<IiiI", MH_MAGIC_64, CPU_TYPE_X86_64, 3, MH_DYLIB) + bytes(range(100)),
            struct.pack("<IiiI", MH_MAGIC_64, CPU_TYPE_ARM64, 0, MH_DYLIB) + bytes(3000)]
    data = fat_macho(thin)
    slices = fat_slices(data)
    assert [s.architecture for s in slices] == ["x86_64", "arm64"]
    for s, original in zip(slices, thin, strict=True):
        assert s.offset % (1 << s.align) == 0
        assert data[s.offset:s.offset + s.size] == original


# ------------------------------------------------------------------------------------------------
# All: an extra export is seen, and the build is reproducible
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("platform", sorted(PLATFORM_TARGETS))
def test_the_export_readers_see_an_extra_exported_function(tmp_path, platform):
    """Control for the export checks in test_fmu_package.py: a function marked FMI2_Export beside the FMI API
    shows up in what they read, and one with default (hidden) visibility does not."""
    source = tmp_path / "extra.c"
    source.write_text('#include "fmi2Functions.h"\n'
                      'FMI2_Export const char *fmi2GetVersion(void) { return "2.0"; }\n'
                      'FMI2_Export int extra_symbol(void) { return 1; }\n'
                      'int hidden_symbol(void) { return 2; }\n')
    shutil.copy2(FMPY_C_CODE / "fmi2Functions.h", tmp_path)
    for header in ("fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
        shutil.copy2(FMPY_C_CODE / header, tmp_path)
    target = PLATFORM_TARGETS[platform]
    name = "extra" + target.suffix
    for zig_target in target.zig_targets:
        data = zig_compile(tmp_path, ["extra.c"], zig_target, target.flags, name)
        if platform == "win64":
            exports = set(read_pe(data).exports)
        elif platform == "darwin64":
            exports = {n.removeprefix("_") for n in read_macho(data).exports}
        else:
            (tmp_path / name).write_bytes(data)
            exports = set(_run(["nm", "-D", "--defined-only", str(tmp_path / name)]).stdout.split()[2::3])
        assert {"fmi2GetVersion", "extra_symbol"} <= exports, zig_target
        assert "hidden_symbol" not in exports, zig_target


@pytest.mark.parametrize("standard", ["fmi2", "fmi3"])
def test_a_second_build_from_sources_elsewhere_gives_the_same_bytes(packages, standard, tmp_path):
    """Nothing of the build's paths or time gets into a binary: the staged sources copied to another folder
    compile, for every target, to the very bytes in the FMU."""
    model = MODELS[-1]
    fmu = packages[standard][model]
    _, md = unpack(fmu)
    sources = shutil.copytree(STAGE_DIRS[standard] / model / "sources", tmp_path / "elsewhere" / "sources")
    c_sources = md.buildConfigurations[0].sourceFileSets[0].sourceFiles  # in the build's order, which links
    assert sorted(c_sources) == sorted(f.name for f in sources.glob("*.c"))
    for target in PLATFORM_TARGETS.values():
        name = model + target.suffix
        slices = [zig_compile(sources, c_sources, t, target.flags, name, standard) for t in target.zig_targets]
        folders = target.folders(standard)
        again = slices if len(folders) > 1 else [slices[0] if len(slices) == 1 else fat_macho(slices)]
        for folder, data in zip(folders, again, strict=True):
            assert data == _member(fmu, model, folder).read_bytes(), folder


# ------------------------------------------------------------------------------------------------
# Choosing platforms
# ------------------------------------------------------------------------------------------------

def test_the_command_line_takes_repeated_platforms_and_refuses_unknown_ones(capsys):
    args = cli.parser().parse_args(["build", "Ship3DOF", "--platform", "win64", "--platform", "darwin64"])
    assert args.platform == ["win64", "darwin64"]
    with pytest.raises(SystemExit):
        cli.parser().parse_args(["build", "--platform", "win32"])
    assert "invalid choice: 'win32'" in capsys.readouterr().err


def test_platforms_default_to_all_three_with_zig_and_are_checked():
    assert resolve_platforms(None) == PLATFORMS == ("linux64", "win64", "darwin64")
    assert resolve_platforms(["win64", "win64", "linux64"]) == ("win64", "linux64")
    with pytest.raises(BuildError, match="unknown platform"):
        resolve_platforms(["win32"])



def test_darwin64_is_refused_without_ld64_lld(monkeypatch):
    """The dylibs are linked by ld64.lld, not zig's linker (which exports ___dso_handle and __mh_dylib_header):
    without it darwin64 is refused up front, the other platforms still build."""
    monkeypatch.setattr(build, "ld64_lld", lambda: None)
    with pytest.raises(BuildError, match="ld64.lld"):
        resolve_platforms(["linux64", "darwin64"])
    assert resolve_platforms(["linux64", "win64"]) == ("linux64", "win64")


def test_the_libsystem_stub_for_ld64_lld_has_arm64_and_x86_64_targets():
    stub, sdk = build.macos_sdk()
    targets = set(re.findall(r"[\w.]+-macos\b", stub))
    assert {"arm64-macos", "x86_64-macos"} <= targets
    assert not {t for t in targets if t.startswith("arm64e")}, "lld 14 would not match these to arm64"
    assert re.fullmatch(r"\d+(\.\d+)*", sdk)

# ------------------------------------------------------------------------------------------------
# win64 under wine, against linux64
# ------------------------------------------------------------------------------------------------

def _wine_binary() -> str | None:
    for candidate in (shutil.which("wine64"), shutil.which("wine"), "/usr/lib/wine/wine64"):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def _install_wine() -> str:
    """wine64 from the distribution, as build_scripts/install_dependencies.sh test installs it."""
    wine = _wine_binary()
    if wine:
        return wine
    sudo = [] if os.geteuid() == 0 else ["sudo", "-n"]
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    steps = [[*sudo, "apt-get", "update", "-qq"],
             [*sudo, "apt-get", "install", "-y", "-qq", "--no-install-recommends", "wine64"]]
    for step in steps:
        result = subprocess.run(step, capture_output=True, text=True, env=env)
        if result.returncode != 0:
            pytest.fail(f"wine is needed to run the win64 binaries and could not be installed:\n{' '.join(step)}\n"
                        f"{result.stdout}{result.stderr}")
    wine = _wine_binary()
    assert wine, "apt-get installed wine64 but no wine64 or wine program is there"
    return wine


@dataclass(frozen=True)
class Wine:
    program: str
    env: dict[str, str]

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run([self.program, *args], capture_output=True, text=True, env=self.env, timeout=120)


def windows_path(path: Path) -> str:
    return "Z:" + str(path.resolve()).replace("/", "\\")  # wine maps Z: to /


@pytest.fixture(scope="module")
def wine() -> Iterator[Wine]:
    program = _install_wine()
    (BUILD_DIR / "wine").mkdir(parents=True, exist_ok=True)
    prefix = Path(tempfile.mkdtemp(prefix="prefix-", dir=BUILD_DIR / "wine"))
    # no Mono and no Gecko: nothing here needs .NET or HTML, and wineboot would stop to offer them
    env = {**os.environ, "WINEPREFIX": str(prefix), "WINEDEBUG": "-all", "WINEDLLOVERRIDES": "mscoree,mshtml="}
    env.pop("DISPLAY", None)
    w = Wine(program, env)
    boot = w.run("wineboot", "--init")
    assert boot.returncode == 0, f"wineboot failed:\n{boot.stderr}"
    yield w
    server = Path(program).resolve().parent / "wineserver"
    subprocess.run([str(server) if server.exists() else "wineserver", "-k"], env=env, capture_output=True)
    shutil.rmtree(prefix, ignore_errors=True)


@pytest.fixture(scope="module")
def drivers() -> dict[str, Path]:
    """tests/c/fmi_platform_driver.c for Windows (zig cc) and for Linux (cc, dlopen)."""
    out = BUILD_DIR / "platform_driver"
    out.mkdir(parents=True, exist_ok=True)
    windows, linux = out / "fmi_platform_driver.exe", out / "fmi_platform_driver"
    _run([*zig_cc(), "-target", "x86_64-windows-gnu", *DRIVER_FLAGS, "-s", "-o", str(windows), str(DRIVER_SOURCE)])
    _run(["cc", *DRIVER_FLAGS, "-o", str(linux), str(DRIVER_SOURCE), "-ldl"])
    return {"win64": windows, "linux64": linux}


def scenario_arguments(md: fmpy.model_description.ModelDescription) -> list[str]:
    """guid, steps, step size, every Real input moved off its start value (once more halfway; an FMU may have
    none, a signal generator), every Real output."""
    real = ("Real", "Float64")  # FMI 2.0, FMI 3.0
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type in real]
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type in real]
    assert outputs, "no Real output to compare"
    moves = []
    for i, v in enumerate(inputs):
        start = float(v.start or 0.0)
        low = float(v.min) if v.min is not None else -np.inf
        high = float(v.max) if v.max is not None else np.inf
        first, second = (float(np.clip(x, low, high)) for x in (start * 1.25 + 0.1 * (i + 1),
                                                                 start * 0.75 + 0.05 * (i + 1)))
        moves.append(f"{v.valueReference}:{first!r}:{second!r}")
    step = float(md.defaultExperiment.stepSize) if md.defaultExperiment and md.defaultExperiment.stepSize else 0.05
    return [md.guid, str(N_STEPS), repr(step), ",".join(moves), ",".join(str(v.valueReference) for v in outputs)]


def trajectory(result: subprocess.CompletedProcess, what: str, version: str = "2.0 default") -> np.ndarray:
    assert result.returncode == 0, f"{what}: exit {result.returncode}\n{result.stdout[-2000:]}\n{result.stderr}"
    lines = result.stdout.splitlines()
    assert lines and lines[0] == f"version {version}", f"{what}: {lines[:1]}"
    rows = np.array([[float(x) for x in line.split()] for line in lines[1:]])
    assert rows.shape[0] == N_STEPS + 1, f"{what}: {rows.shape[0]} rows"
    return rows


@pytest.mark.parametrize(("standard", "model"), STANDARD_MODELS)
def test_windows_dll_under_wine_computes_what_the_linux_binary_does(packages, wine, drivers, standard, model):
    """The FMI 2.0 and the FMI 3.0 DLLs, each through its standard's Co-Simulation calls."""
    fmu = packages[standard][model]
    _, md = unpack(fmu)
    args = scenario_arguments(md)
    so = _member(fmu, model, FOLDERS[standard, "linux64"][0])
    dll = _member(fmu, model, FOLDERS[standard, "win64"][0])
    version = "2.0 default" if standard == "fmi2" else "3.0"
    linux = trajectory(subprocess.run([str(drivers["linux64"]), str(so), *args], capture_output=True, text=True,
                                      timeout=120), "linux64", version)
    windows = trajectory(wine.run(windows_path(drivers["win64"]), windows_path(dll), *args), "win64 under wine",
                         version)
    moving = np.ptp(linux[:, 1:], axis=0) > 0
    assert moving.any(), "the scenario moves no output: the comparison would prove nothing"
    error = np.abs(windows - linux) / np.maximum(1.0, np.abs(linux))
    worst = np.unravel_index(np.argmax(error), error.shape)
    assert error.max() <= TOLERANCE, (f"step {worst[0]}, output column {worst[1]}: win64 {windows[worst]!r} vs "
                                      f"linux64 {linux[worst]!r}")
