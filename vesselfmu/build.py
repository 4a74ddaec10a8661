"""Builds FMUs: generate from the variable table, compile for each platform, package, and record a reference result.

Each model is built twice from the same sources, as an FMI 2.0 FMU into build/fmus/<Model>.fmu and as an FMI 3.0 FMU
into build/fmi3/<Model>.fmu: the same physics and generated table, each standard's layer (vesselfmu.codegen
.model_description.c_files). FMI 2.0 has a binaries/ folder per platform (linux64, win64, darwin64: one universal
binary of both macOS architectures); FMI 3.0 one per architecture and system (x86_64-linux, x86_64-windows,
x86_64-darwin, aarch64-darwin), each a thin binary.

Release binaries for all three platforms come from one compiler, zig cc (the PyPI package ziglang), cross-compiling
from Linux: it brings clang with the libc of each target (MinGW-w64 against the Universal CRT, glibc stubs of any
version, the macOS SDK stubs), so the same pinned version builds the same bytes everywhere. The macOS slices are
compiled by zig but linked by LLVM's ld64.lld (Debian's lld package): zig's Mach-O linker puts the two symbols it
synthesizes for the image header (___dso_handle, __mh_dylib_header) into the export trie and ignores export
lists, and every binary must export the FMI functions and nothing else. Without zig only linux64 is built, with
the system cc and no glibc floor; the sanitizer binaries always use the system cc, whose ASan and UBSan runtimes
are the ones installed here.
"""

from __future__ import annotations

import functools
import glob
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from platform import machine

import fmpy

from .binary_formats import fat_macho
from .codegen import c_tables, documentation, fmi3_model_description
from .codegen.c_tables import STANDARDS, standard_headers
from .codegen.model_description import c_files, instantiation_token, model_description
from .codegen.osp import write as write_osp_model_description
from .variables import IN_CHECKOUT, REPOSITORY, ModelSpec, load_all

# Outside a checkout (an installed package) FMUs are built where the command runs, not into site-packages.
BUILD_DIR = (Path(os.environ["VESSELFMU_BUILD_DIR"]).resolve() if os.environ.get("VESSELFMU_BUILD_DIR")
             else REPOSITORY / "build" if IN_CHECKOUT else Path.cwd() / "build")
FMU_DIR = BUILD_DIR / "fmus"
FMI3_DIR = BUILD_DIR / "fmi3"
FMU_DIRS = {"fmi2": FMU_DIR, "fmi3": FMI3_DIR}
SANITIZE_DIR = BUILD_DIR / "sanitize"  # FMI 2.0 binaries; the FMI 3.0 ones in its fmi3/ folder
SANITIZE_DIRS = {"fmi2": SANITIZE_DIR, "fmi3": SANITIZE_DIR / "fmi3"}
STAGE_DIRS = {"fmi2": BUILD_DIR / "stage", "fmi3": BUILD_DIR / "stage" / "fmi3"}
FMPY_C_CODE = Path(fmpy.__file__).resolve().parent / "c-code"

WARNINGS = ["-Wall", "-Wextra", "-Wpedantic", "-Werror"]
CFLAGS = ["-std=c99", "-fPIC", "-fvisibility=hidden", "-ffp-contract=off", *WARNINGS]
RELEASE_FLAGS = ["-O2"]
SANITIZE_FLAGS = ["-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined",
                  "-fno-sanitize-recover=undefined"]
LDFLAGS = ["-shared", "-Wl,--no-undefined", "-lm"]

PLATFORMS = ("linux64", "win64", "darwin64")
GLIBC_FLOOR = "2.17"  # CentOS 7, RHEL 7, Ubuntu 14.04: the oldest distributions still met in the field
MACOS_FLOOR = "11.0"  # Big Sur, the first macOS on arm64
# -s: no debug information, which would hold the build's paths; and zig then writes no .pdb and a PE
# timestamp that is a hash of the content, so a build is the same bytes wherever it runs.
ZIG_FLAGS = ["-std=c99", "-fvisibility=hidden", "-ffp-contract=off", *WARNINGS, *RELEASE_FLAGS, "-shared", "-s"]
# The macOS slices: zig compiles each source to an object without debug information (which would hold the
# paths, and ld64.lld would record the objects' paths beside it), ld64.lld links them.
ZIG_OBJECT_FLAGS = ["-std=c99", "-fvisibility=hidden", "-ffp-contract=off", *WARNINGS, *RELEASE_FLAGS, "-g0", "-c"]
MACHO_ARCH = {"x86_64": "x86_64", "aarch64": "arm64"}  # zig's architecture names, and the Mach-O ones


@dataclass(frozen=True)
class Platform:
    name: str  # the FMI 2.0 binaries/ folder
    suffix: str
    zig_targets: tuple[str, ...]  # one thin binary each; more than one are joined into a universal binary in FMI 2.0
    flags: tuple[str, ...]
    fmi3_folders: tuple[str, ...]  # FMI 3.0's binaries/ folder (platform tuple) of each zig target

    def folders(self, standard: str) -> tuple[str, ...]:
        """The binaries/ folders of a standard: FMI 2.0 one per platform, FMI 3.0 one per architecture."""
        return (self.name,) if standard == "fmi2" else self.fmi3_folders


PLATFORM_TARGETS = {
    "linux64": Platform("linux64", ".so", (f"x86_64-linux-gnu.{GLIBC_FLOOR}",),
                        ("-fPIC", "-Wl,--no-undefined", "-lm"), ("x86_64-linux",)),
    # zig's MinGW-w64 links the C runtime from the Universal CRT (api-ms-win-crt-*.dll, part of Windows
    # since 10) and libgcc statically: the DLL needs no MinGW DLL beside it.
    "win64": Platform("win64", ".dll", ("x86_64-windows-gnu",), (), ("x86_64-windows",)),
    "darwin64": Platform("darwin64", ".dylib", (f"x86_64-macos.{MACOS_FLOOR}", f"aarch64-macos.{MACOS_FLOOR}"), (),
                         ("x86_64-darwin", "aarch64-darwin")),
}


class BuildError(RuntimeError):
    pass


@dataclass(frozen=True)
class BuiltFMU:
    identifier: str
    fmu: Path
    sources: Path  # the staged sources/ folder, for sanitizer builds and fmpy compile checks
    standard: str = "fmi2"


def _stage_sources(spec: ModelSpec, token: str, sources: Path, standard: str) -> list[str]:
    """Copies every C file the standard's FMU needs, flat, into sources/; returns the .c files in build order. An
    FMI 2.0 FMU carries the standard's headers; an FMI 3.0 one must not (the importer brings them, FMI 3.0 section
    2.5.1), so they are compiled from fmpy's copy."""
    sources.mkdir(parents=True)
    files = c_files(spec, standard)
    for path in files:
        shutil.copy2(path, sources / path.name)
    if standard == "fmi2":
        for name in standard_headers(standard):
            shutil.copy2(FMPY_C_CODE / name, sources / name)
    (sources / f"{spec.identifier}_variables.h").write_text(c_tables.header(spec, token), encoding="utf-8")
    (sources / f"{spec.identifier}_variables.c").write_text(c_tables.table_source(spec), encoding="utf-8")
    return [p.name for p in files if p.suffix == ".c"] + [f"{spec.identifier}_variables.c"]


def include_flags(sources: Path, standard: str) -> list[str]:
    """The include folders of a standard's sources: sources/ itself, and for FMI 3.0 the standard's headers, as
    system headers (fmi3FunctionTypes.h declares two callbacks without a prototype, which -Wpedantic -Werror
    refuses in our code)."""
    return ["-I", str(sources)] + (["-isystem", str(FMPY_C_CODE)] if standard == "fmi3" else [])


def zig_available() -> bool:
    return importlib.util.find_spec("ziglang") is not None


def zig_cc() -> list[str]:
    return [sys.executable, "-m", "ziglang", "cc"]


def ld64_lld() -> str | None:
    """LLVM's Mach-O linker: ld64.lld, or the newest ld64.lld-<N> on the PATH (Debian installs only those)."""
    if found := shutil.which("ld64.lld"):
        return found
    versioned = sorted((int(m.group(1)), path) for d in os.environ.get("PATH", "").split(os.pathsep) if d
                       for path in glob.glob(os.path.join(d, "ld64.lld-*"))
                       if (m := re.fullmatch(r"ld64\.lld-(\d+)", os.path.basename(path))) and os.access(path, os.X_OK))
    return versioned[-1][1] if versioned else None


def zig_lib_dir() -> Path:
    env = subprocess.run([sys.executable, "-m", "ziglang", "env"], capture_output=True, text=True, check=True).stdout
    match = re.search(r'\.lib_dir = "([^"]+)"', env) or re.search(r'"lib_dir":\s*"([^"]+)"', env)
    if not match:
        raise BuildError(f"zig env does not name its lib_dir:\n{env}")
    return Path(match.group(1))


def _tbd_targets(match: re.Match[str]) -> str:
    targets: list[str] = []
    for target in (t.strip() for t in match.group(1).split(",")):
        if target and not target.startswith("arm64e.x1-"):
            target = target.replace("arm64e-", "arm64-")
            if target not in targets:
                targets.append(target)
    return "[ " + ", ".join(targets) + " ]"


@functools.cache
def macos_sdk() -> tuple[str, str]:
    """zig's libSystem text stub as ld64.lld 14 reads it, and the SDK version zig states in its dylibs.

    zig's stub lists its arm64 symbols for arm64e, which lld matches to arm64e only, and for arm64e.x1, which
    lld 14 cannot parse: the arm64e targets become arm64 (macOS loads the arm64e slice of libSystem into
    arm64 processes, so those are the symbols an arm64 dylib binds to) and the arm64e.x1 ones are dropped."""
    darwin = zig_lib_dir() / "libc" / "darwin"
    stub = re.sub(r"\[([^\]\[']*-mac(?:os|catalyst)\b[^\]\[']*)\]", _tbd_targets,
                  (darwin / "libSystem.tbd").read_text(encoding="utf-8"))
    sdk = json.loads((darwin / "SDKSettings.json").read_text(encoding="utf-8"))["MinimalDisplayName"]
    return stub, sdk


def macos_link(work: Path, objects: list[Path], target: str, name: str) -> Path:
    """Links one thin dylib with ld64.lld against zig's libSystem stub. It exports what the sources mark
    FMI2_Export (default visibility) and nothing the linker makes; arm64 gets the ad hoc code signature
    macOS requires of arm64 code. The LC_UUID is a hash of the content, so the bytes depend on nothing but the
    objects (and the lld version)."""
    linker = ld64_lld()
    if linker is None:
        raise BuildError(LLD_MISSING)
    stub, sdk = macos_sdk()
    (work / "libSystem.tbd").write_text(stub, encoding="utf-8")
    arch = MACHO_ARCH[target.split("-")[0]]
    minimum = target.split("-macos.")[1]
    output = work / name
    _run([linker, "-dylib", "-arch", arch, "-platform_version", "macos", minimum, sdk,
          "-install_name", "@rpath/" + name, *(["-adhoc_codesign"] if arch == "arm64" else []),
          "-o", str(output), *[str(o) for o in objects], "-L", str(work), "-lSystem"], f"{name} for {target}")
    return output


LLD_MISSING = ("darwin64 binaries are linked with LLVM's ld64.lld, which is not installed: "
               "apt-get install lld (build_scripts/install_dependencies.sh does)")


def system_cc_builds_linux64() -> bool:
    """Without zig the system cc builds the binaries, which are linux64 binaries only on x86_64 Linux."""
    return sys.platform.startswith("linux") and machine().lower() in ("x86_64", "amd64")


NEEDS_ZIG = ("on this machine the binaries are built by zig cc: python3 -m pip install ziglang "
             "(in the build extra); without it only x86_64 Linux builds, with its system cc")


def default_platforms() -> tuple[str, ...]:
    return PLATFORMS if zig_available() else ("linux64",)


def _run(command: list[str], what: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise BuildError(f"compiling {what} failed:\n{' '.join(command)}\n{result.stderr}")


def compile_binary(sources: Path, c_sources: list[str], output: Path, *, sanitize: bool = False,
                   standard: str = "fmi2") -> None:
    """The system cc: the sanitizer binaries, and linux64 where zig is not installed."""
    output.parent.mkdir(parents=True, exist_ok=True)
    flags = CFLAGS + (SANITIZE_FLAGS if sanitize else RELEASE_FLAGS)
    command = ["cc", *flags, *include_flags(sources, standard), "-o", str(output),
               *[str(sources / s) for s in c_sources], *LDFLAGS]
    if sanitize:
        command.insert(-len(LDFLAGS), "-fsanitize=address,undefined")
    _run(command, output.name)


def zig_compile(sources: Path, c_sources: list[str], target: str, flags: Sequence[str], name: str,
                standard: str = "fmi2") -> bytes:
    """One thin binary for one zig target, all sources in one invocation; returns its bytes.

    It is linked in a directory of its own, because zig leaves an import library (.lib) beside a DLL. A dylib
    records its install name: @rpath/<name>, as importers expect, rather than the path it was linked at; its
    sources are compiled to objects one by one (in the same order) and linked by macos_link."""
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="zig-", dir=BUILD_DIR) as work:
        if "-macos" in target:
            objects = [Path(work) / f"{i:02d}_{Path(s).stem}.o" for i, s in enumerate(c_sources)]
            for source, obj in zip(c_sources, objects, strict=True):
                _run([*zig_cc(), "-target", target, *ZIG_OBJECT_FLAGS, *flags, *include_flags(sources, standard),
                      "-o", str(obj), str(sources / source)], f"{source} for {target}")
            return macos_link(Path(work), objects, target, name).read_bytes()
        output = Path(work) / name
        command = [*zig_cc(), "-target", target, *ZIG_FLAGS, *include_flags(sources, standard), "-o", str(output),
                   *[str(sources / s) for s in c_sources], *flags]
        _run(command, f"{name} for {target}")
        return output.read_bytes()


def _zip(stage: Path, fmu: Path) -> None:
    fmu.parent.mkdir(parents=True, exist_ok=True)
    tmp = fmu.with_suffix(".fmu.part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for path in sorted(stage.rglob("*")):
            if path.is_file():
                z.write(path, path.relative_to(stage).as_posix())
    tmp.replace(fmu)


def _reference_result(fmu: Path, csv: Path) -> None:
    """The FMU's own trajectory under its default experiment, for importers to compare against."""
    result = fmpy.simulate_fmu(str(fmu))
    fmpy.write_csv(str(csv), result)


@dataclass(frozen=True)
class _Staged:
    spec: ModelSpec
    standard: str
    stage: Path
    sources: Path
    c_sources: list[str]


def _stage(spec: ModelSpec, standard: str) -> _Staged:
    token = instantiation_token(spec)
    stage = STAGE_DIRS[standard] / spec.identifier
    if stage.exists():
        shutil.rmtree(stage)
    sources = stage / "sources"
    c_sources = _stage_sources(spec, token, sources, standard)
    if standard == "fmi2":
        (stage / "modelDescription.xml").write_bytes(model_description(spec, token, c_sources))
    else:
        (stage / "modelDescription.xml").write_bytes(fmi3_model_description.model_description(spec, token))
        (sources / "buildDescription.xml").write_bytes(fmi3_model_description.build_description(spec, c_sources))
    docs = stage / "documentation"
    docs.mkdir()
    (docs / "index.html").write_text(documentation.index_html(spec, token), encoding="utf-8")
    return _Staged(spec, standard, stage, sources, c_sources)


def resolve_standards(standards: Sequence[str] | None) -> tuple[str, ...]:
    chosen = tuple(dict.fromkeys(standards)) if standards else STANDARDS
    unknown = [s for s in chosen if s not in STANDARDS]
    if unknown:
        raise BuildError(f"unknown standard(s) {unknown}; choose from {list(STANDARDS)}")
    return chosen


def resolve_platforms(platforms: Sequence[str] | None) -> tuple[str, ...]:
    chosen = tuple(dict.fromkeys(platforms)) if platforms else default_platforms()
    unknown = [p for p in chosen if p not in PLATFORMS]
    if unknown:
        raise BuildError(f"unknown platform(s) {unknown}; choose from {list(PLATFORMS)}")
    if not zig_available() and not system_cc_builds_linux64():
        raise BuildError(NEEDS_ZIG)
    if not zig_available() and chosen != ("linux64",):
        raise BuildError(f"{', '.join(p for p in chosen if p != 'linux64')} binaries are cross-compiled with zig, "
                         "which is not installed: python3 -m pip install ziglang (in the test extra)")
    if "darwin64" in chosen and ld64_lld() is None:
        raise BuildError(LLD_MISSING)
    return chosen


def build_specs(specs: Sequence[ModelSpec], *, sanitize: bool = False, reference: bool = True,
                platforms: Sequence[str] | None = None, jobs: int | None = None,
                standards: Sequence[str] | None = None) -> list[BuiltFMU]:
    """Stages every FMU of every standard (by default FMI 2.0 and 3.0), compiles all binaries (each FMU's sources
    for one target in one compiler run; the runs in parallel), then packages each FMU and records its reference
    result."""
    chosen = resolve_platforms(platforms)
    if reference and fmpy.platform not in chosen:
        raise BuildError(f"the reference result is simulated with this machine's binary, {fmpy.platform}: "
                         "build it too")
    if sanitize and not system_cc_builds_linux64():
        raise BuildError("the sanitizer binaries are built by the system cc of x86_64 Linux, with its ASan "
                         "and UBSan runtimes; build without --sanitize here")
    BUILD_DIR.mkdir(parents=True, exist_ok=True)
    staged = [_stage(spec, standard) for standard in resolve_standards(standards) for spec in specs]
    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        thin: dict[tuple[int, str], list[Future[bytes]]] = {}
        direct: list[Future[None]] = []
        for i, s in enumerate(staged):
            for platform in chosen:
                target = PLATFORM_TARGETS[platform]
                name = s.spec.identifier + target.suffix
                if zig_available():
                    thin[i, platform] = [pool.submit(zig_compile, s.sources, s.c_sources, t, target.flags, name,
                                                     s.standard) for t in target.zig_targets]
                else:
                    direct.append(pool.submit(compile_binary, s.sources, s.c_sources,
                                              s.stage / "binaries" / target.folders(s.standard)[0] / name,
                                              standard=s.standard))
            if sanitize:
                direct.append(pool.submit(compile_binary, s.sources, s.c_sources,
                                          SANITIZE_DIRS[s.standard] / f"{s.spec.identifier}.so", sanitize=True,
                                          standard=s.standard))
        for future in direct:
            future.result()  # raises the first failure, with the compiler's output
        for (i, platform), futures in thin.items():
            _write_binaries(staged[i], PLATFORM_TARGETS[platform], [f.result() for f in futures])
    built = []
    for s in staged:
        fmu = FMU_DIRS[s.standard] / f"{s.spec.identifier}.fmu"
        _zip(s.stage, fmu)
        if s.standard == "fmi2":  # OSP-IS describes FMI 2.0 FMUs; beside the FMU, where libcosim expects it
            write_osp_model_description(s.spec, fmu.parent)
        if reference:
            _reference_result(fmu, s.stage / "documentation" / "reference_result.csv")
            _zip(s.stage, fmu)
        built.append(BuiltFMU(s.spec.identifier, fmu, s.sources, s.standard))
    return built


def _write_binaries(s: _Staged, target: Platform, slices: list[bytes]) -> None:
    """FMI 2.0: one binary per platform, the macOS slices joined into a universal binary; FMI 3.0: each slice in
    the folder of its architecture."""
    name = s.spec.identifier + target.suffix
    folders = target.folders(s.standard)
    binaries = [slices[0] if len(slices) == 1 else fat_macho(slices)] if len(folders) == 1 else slices
    for folder, data in zip(folders, binaries, strict=True):
        output = s.stage / "binaries" / folder / name
        output.parent.mkdir(parents=True, exist_ok=True)
        output.write_bytes(data)


def build_all(identifiers: list[str] | None = None, *, sanitize: bool = False, reference: bool = True,
              platforms: Sequence[str] | None = None, standards: Sequence[str] | None = None) -> list[BuiltFMU]:
    """platforms: folders of binaries/ to build; by default all three, or only linux64 where zig is missing.
    standards: fmi2, fmi3 or both (the default)."""
    specs = load_all()
    if identifiers:
        known = {s.identifier: s for s in specs}
        missing = [i for i in identifiers if i not in known]
        if missing:
            raise BuildError(f"unknown FMU(s) {missing}; the catalogue has {sorted(known)}")
        specs = [known[i] for i in identifiers]
    return build_specs(specs, sanitize=sanitize, reference=reference, platforms=platforms, standards=standards)
