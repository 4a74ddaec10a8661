"""The FMU binaries built with AddressSanitizer and UBSan (build/sanitize/<Model>.so) and the C drivers in
tests/c that load them: how they are built and how a run of them is judged. Shared by test_sanitizers.py and
test_fuzzer.py."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import fmpy

from vesselfmu.build import SANITIZE_DIRS, STAGE_DIRS

ROOT = Path(__file__).resolve().parent.parent
SANITIZE_DIR = ROOT / "build" / "sanitize"
STAGE_DIR = ROOT / "build" / "stage"
STANDARDS: tuple[str, ...] = tuple(SANITIZE_DIRS)  # "fmi2", "fmi3": each a binary and a modelDescription.xml
C_DIR = ROOT / "tests" / "c"
FMPY_C_CODE = Path(fmpy.__file__).resolve().parent / "c-code"

MODELS: list[str] = sorted(p.stem for p in (ROOT / "modelDescription").glob("*.toml"))  # not shared/

SANITIZER_CFLAGS: list[str] = [
    "-std=c99", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
    "-fno-omit-frame-pointer", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
]

SANITIZER_ENV: dict[str, str] = {
    "ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:halt_on_error=1",
    "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1",
}

SANITIZER_REPORTS: tuple[str, ...] = ("ERROR: AddressSanitizer", "runtime error:", "LeakSanitizer")
LSAN_UNDER_PTRACE = "does not work under ptrace"


def sanitizer_env() -> dict[str, str]:
    return {**os.environ, **SANITIZER_ENV}


def compile_sanitized(sources: list[Path], output: Path, *extra: str) -> Path:
    command = ["cc", *SANITIZER_CFLAGS, *extra, *map(str, sources), "-o", str(output), "-ldl", "-lm"]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, f"compiling {output.name} failed:\n{' '.join(command)}\n{result.stderr}"
    return output


def compile_driver(name: str, *extra: str) -> Path:
    """tests/c/<name>.c with the shared loader tests/c/fmi_api.c and the calls of either standard behind one
    interface, tests/c/fmi_standard.c, into build/sanitize/<name>."""
    SANITIZE_DIR.mkdir(parents=True, exist_ok=True)
    sources = [(C_DIR / f"{n}.c").relative_to(ROOT) for n in (name, "fmi_api", "fmi_standard")]
    return ROOT / compile_sanitized(sources, (SANITIZE_DIR / name).relative_to(ROOT), f"-I{FMPY_C_CODE}", *extra)


def sanitized_binary(model: str, standard: str) -> Path:
    return SANITIZE_DIRS[standard] / f"{model}.so"


def model_description_path(model: str, standard: str) -> Path:
    return STAGE_DIRS[standard] / model / "modelDescription.xml"


def sanitizer_reports(stderr: str) -> list[str]:
    """What in a sanitized run's stderr says the sanitizers found something, or could not look."""
    found = [marker for marker in SANITIZER_REPORTS if marker in stderr]
    if LSAN_UNDER_PTRACE in stderr:
        found.append("LeakSanitizer cannot run here (under ptrace): set detect_leaks=0 in SANITIZER_ENV and say so "
                     "in test_sanitizers.py's docstring")
    return found


def tail(text: str, lines: int = 60) -> str:
    return "\n".join(text.splitlines()[-lines:])
