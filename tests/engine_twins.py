"""Every system a test builds, run again as twins: the same FMUs, start values and connections, once with each
engine (compiled, python) and each method (gauss-seidel, jacobi), to compare their recordings bit for bit.

As a pytest plugin (`pytest -p engine_twins tests/system`, with tests/ on PYTHONPATH and $ENGINE_TWINS_REPORT
naming a file) it wraps System.run for the whole session: before each run a test makes, the twins run and one
JSON line per method goes into the report; then the test's own run goes on as it was written, so the test
still checks what it checks. tests/python/test_compiled_core.py runs tests/system so and reads the report.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass

import numpy as np
import pytest

from vesselfmu.harness import RunError, System

METHODS = ("gauss-seidel", "jacobi")
REPORT_VARIABLE = "ENGINE_TWINS_REPORT"
_run = System.run


def twin(system: System, method: str, engine: str) -> System:
    """The same system, built again through the public API, with the given method and engine."""
    again = System(system.step_size, method=method, engine=engine)  # type: ignore[arg-type]
    for c in system.components():
        again.add(c.name, c.path, start_values=c.start_values)
    for c in system.connections:
        again.connect(c.source, c.target, check_units=False)
    return again


@dataclass(frozen=True)
class Outcome:
    """A run's recording (the rows before the failure, if an FMU failed) and its error message."""

    recording: np.ndarray
    error: str | None

    def same_bits(self, other: Outcome) -> bool:
        return (self.error == other.error and self.recording.dtype == other.recording.dtype
                and self.recording.tobytes() == other.recording.tobytes())


def outcome(system: System, stop_time: float, record: Sequence[str], options: dict[str, object]) -> Outcome:
    with system:
        try:
            return Outcome(_run(system, stop_time, record, **options), None)  # type: ignore[arg-type]
        except RunError as e:
            return Outcome(e.result, str(e))


@dataclass(frozen=True)
class Comparison:
    method: str
    equal: bool  # the compiled and the python twin recorded the same bits (or failed the same way, same rows)
    rows: int
    columns: int
    error: str | None


def engine_outcomes(system: System, stop_time: float, record: Sequence[str] = (),
                    **options: object) -> dict[tuple[str, str], Outcome]:
    """What the twins of the system record, by (method, engine)."""
    return {(method, engine): outcome(twin(system, method, engine), stop_time, record, options)
            for method in METHODS for engine in ("compiled", "python")}


def compare(outcomes: dict[tuple[str, str], Outcome]) -> list[Comparison]:
    comparisons = []
    for method in METHODS:
        compiled, python = outcomes[method, "compiled"], outcomes[method, "python"]
        comparisons.append(Comparison(method, compiled.same_bits(python), len(compiled.recording),
                                      len(compiled.recording.dtype.names or ()), compiled.error))
    return comparisons


@contextmanager
def twins_of_every_run(report: list[dict[str, object]], label: str = "") -> Iterator[None]:
    """While active, each System.run first runs the twins of its system and reports how the engines compare,
    and whether its twin of its own method was faithful: recorded what the run itself then records, or failed
    with the same message. The run then goes on as it was asked (and raises what it raises)."""
    calls = 0

    def run(self: System, stop_time: float, record: Sequence[str] = (), **options: object) -> np.ndarray:
        nonlocal calls
        calls += 1
        outcomes = engine_outcomes(self, stop_time, record, **options)
        own = outcomes[self.method, "compiled"]
        faithful = False
        try:
            result = _run(self, stop_time, record, **options)  # type: ignore[arg-type]
            faithful = own.same_bits(Outcome(result, None))
            return result
        except RunError as e:
            faithful = own.same_bits(Outcome(e.result, str(e)))
            raise
        finally:
            report.extend({"test": label, "call": calls, "faithful": faithful, **asdict(c)}
                          for c in compare(outcomes))

    System.run = run  # type: ignore[method-assign]
    try:
        yield
    finally:
        System.run = _run  # type: ignore[method-assign]


# ---- as a pytest plugin ----

@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Iterator[None]:
    report: list[dict[str, object]] = []
    with twins_of_every_run(report, item.nodeid):
        try:
            return (yield)
        finally:
            with open(os.environ[REPORT_VARIABLE], "a", encoding="utf-8") as out:
                out.writelines(json.dumps(entry) + "\n" for entry in report)
