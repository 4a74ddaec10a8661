"""Runs every FMU binary, built with AddressSanitizer + UBSan, through tests/c/fmi_sanitizer_driver.c.

The driver dlopen()s build/sanitize/<Model>.so, the FMI 2.0 binary, or build/sanitize/fmi3/<Model>.so, the
FMI 3.0 one, and drives it through the standard's API (one driver over tests/c/fmi_standard.h, each scenario
written once): the normal lifecycle with FMU-state save/restore and (de)serialization, Model Exchange (where
the model has it) with an Euler solver of the driver's own (repeatable derivatives, states that round-trip,
step events, FMU states, the calls Model Exchange refuses), the refused calls (wrong GUID, calls in the wrong
state, bad step sizes, NaN inputs, corrupted serialized states, NULL arrays), Reset, two instances at once,
and an instance made with loggingOn off (FMI 3.0: it never calls logMessage). FMI 2.0 only: input
derivatives; FMI 3.0 only: an array parameter set and read whole, and a wrong nValues refused. The driver
prints a "skipped [...]" line for each scenario the standard or the model does not have. A run passes when
the driver exits 0 and no sanitizer reported anything.

LeakSanitizer: verified to work on this machine (no ptrace tracer; a deliberately leaking program is
reported), so detect_leaks=1 and a leak fails the test; test_sanitizer_is_active["leak"] keeps
that true. Where LSan cannot run (it prints "LeakSanitizer does not work under ptrace"), the
driver's stderr contains "LeakSanitizer" and the test fails, saying so, rather than passing silently.
"""

from __future__ import annotations

import math
import subprocess
from dataclasses import dataclass
from pathlib import Path

import fmpy
import pytest
from fmpy.model_description import ModelDescription, ModelVariable
from sanitized_binaries import (
    MODELS,
    STANDARDS,
    compile_driver,
    compile_sanitized,
    model_description_path,
    sanitized_binary,
    sanitizer_env,
    sanitizer_reports,
    tail,
)

pytestmark = [pytest.mark.slow, pytest.mark.fmu_builds("sanitizers")]

PASSED_LINE = "checks passed"
RUN_TIMEOUT = 600  # seconds; a sanitized run takes well under one


@pytest.fixture(scope="module")
def driver(fmus) -> Path:
    """The compiled driver; `fmus` has rebuilt any sanitizer binary older than its sources."""
    return compile_driver("fmi_sanitizer_driver")


@dataclass(frozen=True)
class DriverArguments:
    guid: str
    vr_fixed_parameter: int
    vr_input: str  # a Real input's value reference, or seed=<vr> for an FMU without inputs
    vr_state_output: int
    nx: int  # continuous states of Model Exchange, 0 for a model that is for co-simulation only
    array: str | None  # FMI 3.0: array=<vr>:<elements> of a Float64 array parameter, start values not all equal

    def command(self, driver: Path, binary: Path) -> list[str]:
        return [str(driver), str(binary), self.guid, str(self.vr_fixed_parameter), self.vr_input,
                str(self.vr_state_output), f"nx={self.nx}", *([self.array] if self.array else [])]


REAL, INTEGER = ("Real", "Float64"), ("Integer", "Int32")  # FMI 2.0's type names, FMI 3.0's


def _array_argument(variables: list[ModelVariable]) -> str | None:
    for v in variables:
        starts = str(v.start).split()
        if v.dimensions and v.causality == "parameter" and v.type in REAL and len(set(map(float, starts))) > 1:
            return f"array={v.valueReference}:{math.prod(int(d.start) for d in v.dimensions)}"
    return None


def _driver_arguments(md: ModelDescription) -> DriverArguments:
    variables = md.modelVariables
    scalars = [v for v in variables if not v.dimensions]
    fixed = next(
        (v for v in scalars
         if v.causality == "parameter" and v.variability == "fixed" and v.type in REAL and v.name != "max_step"),
        None,
    )
    real_input = next((v for v in scalars if v.causality == "input" and v.type in REAL), None)
    seed = next((v for v in scalars if v.name == "seed" and v.type in INTEGER), None)
    output = next((v for v in scalars if v.causality == "output"), None)
    assert fixed is not None, "no fixed parameter other than max_step"
    assert real_input is not None or seed is not None, "no Real input, and no seed to vary the run by"
    assert output is not None, "no output"
    driven = str(real_input.valueReference) if real_input is not None else f"seed={seed.valueReference}"
    nx = md.numberOfContinuousStates if md.modelExchange else 0
    return DriverArguments(md.guid, fixed.valueReference, driven, output.valueReference, nx,
                           _array_argument(variables))


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_fmu_under_sanitizers(driver: Path, model: str, standard: str) -> None:
    md = fmpy.read_model_description(str(model_description_path(model, standard)))
    command = _driver_arguments(md).command(driver, sanitized_binary(model, standard))
    result = subprocess.run(command, capture_output=True, text=True, env=sanitizer_env(), timeout=RUN_TIMEOUT)
    # The FMU's expected error log lines go to stderr too; show the end of it on failure.
    report = f"{' '.join(command)}\nexit code {result.returncode}\nstdout:\n{result.stdout}\n" \
             f"stderr (tail):\n{tail(result.stderr)}"
    assert not sanitizer_reports(result.stderr), f"{sanitizer_reports(result.stderr)}:\n{report}"
    assert result.returncode == 0, report
    assert any(line.startswith("sanitizer driver: ") and line.endswith(PASSED_LINE)
               for line in result.stdout.splitlines()), report


# ------------------------------------------------------------------------------------------------
# Negative controls: the same flags and options do catch a bug here.
# ------------------------------------------------------------------------------------------------

_HEAP_OVERFLOW = r"""
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv)
{
    char *p = malloc(8);
    volatile int index = 7 + argc; /* 8: one past the end */
    (void)argv;
    if (!p) return 2;
    p[index] = 'x';
    printf("%c\n", p[index]);
    free(p);
    return 0;
}
"""

_LEAK = r"""
#include <stdio.h>
#include <stdlib.h>
int main(void)
{
    void *p = malloc(77);
    printf("%p\n", p);
    p = NULL;
    printf("%p\n", p);
    return 0;
}
"""

_SIGNED_OVERFLOW = r"""
#include <limits.h>
#include <stdio.h>
int main(int argc, char **argv)
{
    volatile int x = INT_MAX;
    int y;
    (void)argv;
    y = x + argc; /* signed overflow */
    printf("%d\n", y);
    return 0;
}
"""


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        pytest.param(_HEAP_OVERFLOW, "ERROR: AddressSanitizer: heap-buffer-overflow", id="heap-overflow"),
        pytest.param(_LEAK, "ERROR: LeakSanitizer: detected memory leaks", id="leak"),
        pytest.param(_SIGNED_OVERFLOW, "runtime error: signed integer overflow", id="ubsan"),
    ],
)
def test_sanitizer_is_active(tmp_path: Path, source: str, expected: str) -> None:
    c_file = tmp_path / "bug.c"
    program = tmp_path / "bug"
    c_file.write_text(source)
    compile_sanitized([c_file], program)
    result = subprocess.run([str(program)], capture_output=True, text=True, env=sanitizer_env(), timeout=RUN_TIMEOUT)
    assert result.returncode != 0, f"the deliberate bug went unnoticed:\n{result.stderr}"
    assert expected in result.stderr, result.stderr
