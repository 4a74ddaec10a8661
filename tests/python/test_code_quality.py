"""The Python is ruff-clean, and the C layer keeps the project's rules."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import REPOSITORY

C_SOURCES = sorted((REPOSITORY / "fmu_src").rglob("*.c"))
FMI3_SHIM = REPOSITORY / "fmu_src" / "fmi3" / "fmi3_functions.c"
PYTHON_LAYER = sorted((REPOSITORY / "vesselfmu").rglob("*.py"))
# The team's spec lives outside the repository, where a user who clones it has none of it: the product
# cites docs/ instead. The names are split so that this file does not cite them itself.
OUTSIDE_CITATIONS = re.compile("|".join(re.escape(a + b) for a, b in (
    ("../", "shared"), ("shared/", "spec"), ("shared/", "seed"), ("MODELS", ".md"), ("DATA", ".md"))))


def tracked_files() -> list[str]:
    run = subprocess.run(["git", "ls-files"], cwd=REPOSITORY, capture_output=True, text=True)
    assert run.returncode == 0, f"git ls-files failed: {run.stderr}"
    return run.stdout.splitlines()


def test_python_is_ruff_clean():
    ruff = shutil.which("ruff")
    assert ruff, "ruff is installed by build_scripts/install_dependencies.sh test"
    folders = [f for f in ("vesselfmu", "tests", "examples", "build_scripts", "benchmarks")
               if (REPOSITORY / f).is_dir()]
    run = subprocess.run([ruff, "check", *folders], cwd=REPOSITORY, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


@pytest.mark.parametrize("path", C_SOURCES, ids=lambda p: p.name)
def test_c_has_no_mutable_global_state_and_never_prints(path):
    text = re.sub(r"/\*.*?\*/|//[^\n]*", "", path.read_text(), flags=re.S)
    assert not re.search(r"\b(printf|puts|putchar)\s*\(|fprintf\s*\(\s*stdout", text)
    allocates = re.search(r"\b(malloc|calloc|realloc|free)\s*\(", text)
    # Memory comes from the host through the core's callbacks. FMI 3.0 gives an FMU no memory callbacks, so its
    # shim is that host, with the C library's; no other file allocates.
    assert bool(allocates) == (path == FMI3_SHIM), path.name
    # file-scope variables: only const tables
    depth = 0
    for line in text.splitlines():
        declaration = (depth == 0 and re.match(r"^\s*[A-Za-z_]", line) and "(" not in line and re.search(r"[;=]", line)
                       and not re.match(r"^\s*(typedef|struct|enum|union|extern)\b", line))
        if declaration and not re.search(r"\bconst\b", line):
            raise AssertionError(f"{path.name}: file-scope variable that is not const: {line.strip()}")
        depth += line.count("{") - line.count("}")


def test_no_tracked_file_cites_the_spec_outside_the_repository():
    found = []
    for name in tracked_files():
        if name.startswith(".ci/"):
            continue  # the CI machinery, which is not the product
        path = REPOSITORY / name
        text = path.read_bytes().decode("utf-8", errors="replace") if path.is_file() else ""
        found += [f"{name}:{n}: {line.strip()}" for n, line in enumerate(text.splitlines(), 1)
                  if OUTSIDE_CITATIONS.search(line)]
    assert not found, "cite docs/ instead:\n" + "\n".join(found)


def test_the_citation_check_finds_each_form():
    for parts in (("see ../", "shared"), ("shared/", "spec/x"), ("MODELS", ".md section 2"), ("as in DATA", ".md"),
                  ("/work/shared/", "seed/a")):
        assert OUTSIDE_CITATIONS.search("".join(parts)), parts
    assert not OUTSIDE_CITATIONS.search("modelDescription/shared/planar_vessel.toml and docs/equations.md")


# ---- the Python layer runs on Windows and macOS too ----

POSIX_MODULES = {"fcntl", "resource", "signal", "pwd", "grp", "termios", "pty", "posix", "crypt"}
POSIX_CALLS = {"fork", "uname", "getuid", "geteuid", "killpg", "setsid", "getpgid", "dlopen", "mkfifo"}
# The C runtime by a name of one platform's: libc.so.6 is Linux's, libSystem macOS's, msvcrt one of Windows'
# several; the allocator comes from fmpy (fmpy.calloc, fmpy.free), which picks the right one on each.
C_RUNTIME_FILE = re.compile(r"(libc\.so(\.\d+)*|libc\.dylib|libSystem(\.B)?(\.dylib)?|msvcrt(\.dll)?|ucrtbase(\.dll)?)",
                            re.IGNORECASE)
C_RUNTIME_NAMES = {"c", "m", "System", "msvcrt", "ucrtbase"}  # what ctypes.util.find_library is asked for


def posix_only_idioms(source: str) -> list[str]:
    """What would not run on Windows (or not the same): POSIX-only modules and calls, the C library as
    ctypes.CDLL(None), by a file name of one platform or from ctypes.util.find_library, shell=True, fixed
    /tmp and /dev paths, and text files in the locale's encoding (cp1252 on Windows: the UTF-8
    documentation and tables would be misread or refused)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        line = getattr(node, "lineno", 0)
        if isinstance(node, ast.Import | ast.ImportFrom):
            modules = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            found += [f"{line}: imports {m}" for m in modules if m.split(".")[0] in POSIX_MODULES]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and re.match(r"/(tmp|dev)/", node.value):
            found.append(f"{line}: a POSIX path {node.value!r}")
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and \
                C_RUNTIME_FILE.fullmatch(node.value.rsplit("/", 1)[-1]):
            found.append(f"{line}: the C runtime of one platform, {node.value!r}")
        elif isinstance(node, ast.Attribute) and C_RUNTIME_FILE.fullmatch(node.attr):  # ctypes.cdll.msvcrt
            found.append(f"{line}: the C runtime of one platform, .{node.attr}")
        elif isinstance(node, ast.Call):
            name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
            keywords = {k.arg: k.value for k in node.keywords}
            if name in POSIX_CALLS:
                found.append(f"{line}: calls {name}")
            if name in ("CDLL", "LoadLibrary") and node.args and isinstance(node.args[0], ast.Constant) \
                    and node.args[0].value is None:
                found.append(f"{line}: {name}(None), the process's own symbols")
            if name == "find_library" and node.args and isinstance(node.args[0], ast.Constant) \
                    and node.args[0].value in C_RUNTIME_NAMES:
                found.append(f"{line}: find_library({node.args[0].value!r}), the C runtime by a search that differs "
                             "per platform")
            if isinstance(keywords.get("shell"), ast.Constant) and keywords["shell"].value is True:
                found.append(f"{line}: shell=True")
            mode = node.args[1] if name == "open" and len(node.args) > 1 else keywords.get("mode")
            binary = isinstance(mode, ast.Constant) and "b" in str(mode.value)
            if name in ("open", "read_text", "write_text") and not binary and "encoding" not in keywords:
                found.append(f"{line}: {name} in the locale's encoding; say encoding=")
    return found


@pytest.mark.parametrize("path", PYTHON_LAYER, ids=lambda p: str(p.relative_to(REPOSITORY)))
def test_the_python_layer_uses_no_posix_only_idiom(path: Path):
    assert posix_only_idioms(path.read_text(encoding="utf-8")) == []


def test_the_idiom_check_finds_each_idiom():
    for source in ("import fcntl", "from signal import SIGINT", "os.fork()", "ctypes.CDLL(None)",
                   "subprocess.run('ls', shell=True)", "open('/tmp/x', 'rb')", "p.read_text()",
                   "open(name, 'w')", "os.uname()", "ctypes.CDLL('libc.so.6')", "LIBC = 'libc.so'",
                   "cdll.LoadLibrary('/usr/lib/libSystem.B.dylib')", "ctypes.cdll.msvcrt", "CDLL('msvcrt.dll')",
                   "ctypes.util.find_library('c')", "find_library('System')", "CDLL('ucrtbase')"):
        assert posix_only_idioms(source), source
    for source in ("open(name, 'rb')", "p.read_text(encoding='utf-8')", "ctypes.CDLL(path)", "import os",
                   "'libSystem.tbd'", "find_library('logging')", "calloc = fmpy.calloc"):
        assert not posix_only_idioms(source), source


def test_without_zig_a_machine_that_is_not_x86_64_linux_is_told_to_install_it(monkeypatch):
    from vesselfmu import build

    monkeypatch.setattr(build, "zig_available", lambda: False)
    for system, arch in (("win32", "AMD64"), ("darwin", "arm64"), ("linux", "aarch64")):
        monkeypatch.setattr(build.sys, "platform", system)
        monkeypatch.setattr(build, "machine", lambda arch=arch: arch)
        with pytest.raises(build.BuildError, match="pip install ziglang"):
            build.resolve_platforms(None)
    monkeypatch.setattr(build.sys, "platform", "linux")
    monkeypatch.setattr(build, "machine", lambda: "x86_64")
    assert build.resolve_platforms(None) == ("linux64",)
