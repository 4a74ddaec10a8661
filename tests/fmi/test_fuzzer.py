"""The project's own fuzzer of the FMI layer (tests/c/fmi_fuzzer.c), run on every FMU's sanitizer builds.

The fuzzer dlopen()s build/sanitize/<Model>.so, the FMI 2.0 binary, or build/sanitize/fmi3/<Model>.so, the
FMI 3.0 one (AddressSanitizer, LeakSanitizer, UBSan; it tells the standard by the symbols), and runs it, in
two threads with their own instances, through random legal and illegal call sequences, bad values,
corrupted serialized states whose checksum it recomputes, FMU states handed to the wrong instance,
extreme start times and step sizes, solver settings far from their defaults, many instances at once, and
Model Exchange's state machine stepped by an Euler solver of its own (states of the wrong length or not
finite, times, step events, FMU states; derivatives repeatable, states that round-trip).
Its oracles: no sanitizer report, crash or hang; no call takes more than a second of CPU time; a call
the standard forbids returns an Error, and every Error logs a line that names the function; no call that
returns OK leaves NaN or Inf in an output; what the layer serialized it deserializes and restores again;
the last successful time advances to t + h after a DoStep that returned OK; an FMU state is refused by an
instance that did not make it; instances do not disturb one another; FMI 3.0: an instance made with
loggingOn = fmi3False never calls logMessage. FMI 3.0 also gets its arrays (whole, by the value reference
of the first element, with right and wrong nValues, and by an element's value reference, refused) and the
types and functions no vesselfmu FMU has (Float32 ... Clock, configuration mode, ...: refused). The
scenarios and oracles are written once, over tests/c/fmi_standard.h; the header of tests/c/fmi_fuzzer.c
says more.

The run is seeded: case k of a seed always makes the same calls, and every finding prints the command
that replays its case call by call (`fmi_fuzzer <binary> <variables> --replay SEED:CASE --trace`; the
variables file is written into pytest's tmp_path, and the test's output names it).

In CI the module takes about 110 s in all: FUZZ_SECONDS_IN_TOTAL spread over the FMUs of both standards,
with the seed fixed, so that a run repeats the last one's cases. For long runs set, for example,

    VESSELFMU_FUZZ_SECONDS=600 VESSELFMU_FUZZ_SEED=$RANDOM VESSELFMU_FUZZ_INSTANCES=1000 \\
        python -m pytest tests/fmi/test_fuzzer.py -k "Ship3DOF and fmi3"

VESSELFMU_FUZZ_SECONDS   seconds per FMU and standard (default FUZZ_SECONDS_IN_TOTAL / their number)
VESSELFMU_FUZZ_SEED      the seed (default 1); another seed runs other cases
VESSELFMU_FUZZ_THREADS   threads per FMU, each with its own instances (default 2)
VESSELFMU_FUZZ_INSTANCES the most instances alive at once in the many-instances cases (default 100)
"""

from __future__ import annotations

import math
import os
import re
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy.model_description import ModelDescription, ModelVariable
from sanitized_binaries import (
    MODELS,
    STANDARDS,
    compile_driver,
    model_description_path,
    sanitized_binary,
    sanitizer_env,
    sanitizer_reports,
    tail,
)

pytestmark = [pytest.mark.slow, pytest.mark.fmu_builds("sanitizers")]

FUZZ_SECONDS_IN_TOTAL = 96.0  # the rest of the module's 110 s: starting, learning each state's layout, compiling
SECONDS = float(os.environ.get("VESSELFMU_FUZZ_SECONDS", FUZZ_SECONDS_IN_TOTAL / (len(MODELS) * len(STANDARDS))))
SEED = int(os.environ.get("VESSELFMU_FUZZ_SEED", "1"))
THREADS = int(os.environ.get("VESSELFMU_FUZZ_THREADS", "2"))
INSTANCES = int(os.environ.get("VESSELFMU_FUZZ_INSTANCES", "100"))
HANG_SECONDS = 30.0  # a call still running after this much wall time ends the run as a hang
SUMMARY = re.compile(r"^fuzzer: (\d+) cases, (\d+) calls, (\d+) findings in ")


@pytest.fixture(scope="module")
def fuzzer(fmus) -> Path:
    """The fuzzer, compiled with the sanitizers; `fmus` has rebuilt any sanitizer binary older than its sources."""
    return compile_driver("fmi_fuzzer", "-pthread")


def _bound(value: float | str | None, unbounded: str) -> str:
    return unbounded if value is None else repr(float(value))


KINDS = {"Real": "R", "Float64": "R", "Integer": "I", "Int32": "I", "Boolean": "B"}


def _first_start(v: ModelVariable) -> float:
    """The start value, of an FMI 3.0 array its first element's (fmpy reads an array's start as the XML's text)."""
    if v.start is None:
        return 0.0
    first = str(v.start).split()[0]
    if v.type == "Boolean":
        return 1.0 if first.lower() in ("true", "1") else 0.0
    return float(first)


def write_variables(md: ModelDescription, path: Path) -> Path:
    """The facts of the modelDescription.xml the fuzzer reads, one a line (see tests/c/fmi_fuzzer.c)."""
    experiment = md.defaultExperiment
    lines = [f"guid {md.guid}", f"default_step {float(experiment.stepSize)!r}",
             f"start_time {float(experiment.startTime or 0.0)!r}"]
    arrays = []
    for v in md.modelVariables:
        lines.append(f"variable {v.valueReference} {KINDS[v.type]} {v.causality} {v.variability} "
                     f"{v.initial or 'none'} {_bound(v.min, '-inf')} {_bound(v.max, 'inf')} {_first_start(v)!r} "
                     f"{v.name}")
        if v.dimensions:
            arrays.append(f"array {v.valueReference} {math.prod(int(d.start) for d in v.dimensions)}")
    lines += arrays
    derivatives = [unknown.variable for unknown in md.derivatives] if md.modelExchange else []
    lines.append(f"model_exchange {len(derivatives)}")
    lines += [f"state {d.derivative.valueReference}" for d in derivatives]
    lines += [f"derivative {d.valueReference}" for d in derivatives]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("standard", STANDARDS)
@pytest.mark.parametrize("model", MODELS)
def test_the_fuzzer_finds_nothing(fuzzer, model, standard, tmp_path):
    md = fmpy.read_model_description(str(model_description_path(model, standard)))
    variables = write_variables(md, tmp_path / f"{model}.{standard}.variables")
    command = [str(fuzzer), str(sanitized_binary(model, standard)), str(variables), "--seed", str(SEED),
               "--seconds", repr(SECONDS), "--threads", str(THREADS), "--instances", str(INSTANCES),
               "--hang-seconds", repr(HANG_SECONDS)]
    result = subprocess.run(command, capture_output=True, text=True, env=sanitizer_env(),
                            timeout=math.ceil(SECONDS + 2 * HANG_SECONDS + 60))
    # The FMU's error lines are the fuzzer's business (it judges each against its call); stderr is the sanitizers'.
    report = (f"{' '.join(command)}\nexit code {result.returncode}\n{result.stdout}\n"
              f"stderr (tail):\n{tail(result.stderr)}")
    assert not sanitizer_reports(result.stderr), report
    assert result.returncode == 0, report
    summary = [m for m in map(SUMMARY.match, result.stdout.splitlines()) if m]
    assert summary and int(summary[-1].group(3)) == 0, report
    assert int(summary[-1].group(1)) > 0, f"no case ran:\n{report}"
