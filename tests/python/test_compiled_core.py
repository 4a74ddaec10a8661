"""The compiled stepping core (vesselfmu/core) records bitwise what the Python path records, for every system of
tests/system and of the examples, with both methods; it is compiled once into the cache, for every platform;
without a compiler the Python path runs, and says once that it is the slow path."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import warnings

import pytest
from conftest import REPOSITORY
from engine_twins import METHODS, REPORT_VARIABLE, compare, engine_outcomes, twins_of_every_run

from vesselfmu import core, harness
from vesselfmu.binary_formats import fat_slices, read_macho, read_pe
from vesselfmu.build import zig_available
from vesselfmu.core import library
from vesselfmu.harness import HarnessError, SlowPathWarning, System

sys.path.insert(0, str(REPOSITORY / "examples"))
import path_following  # noqa: E402
import point_to_point  # noqa: E402
import target_tracking  # noqa: E402
import trajectory_tracking  # noqa: E402

SYSTEM_TESTS = REPOSITORY / "tests" / "system"


@pytest.mark.slow
def test_every_system_of_the_system_tests_records_the_same_bits_with_either_engine_and_method(fmus, tmp_path):
    """tests/system run as they are, each System.run preceded by its twins (tests/engine_twins.py)."""
    report = tmp_path / "twins.jsonl"
    env = {**os.environ, REPORT_VARIABLE: str(report),
           "PYTHONPATH": os.pathsep.join([str(REPOSITORY / "tests"), os.environ.get("PYTHONPATH", "")])}
    env.pop(harness.ENGINE_VARIABLE, None)
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "engine_twins", "-p", "no:cacheprovider",
                          str(SYSTEM_TESTS)], cwd=REPOSITORY, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    entries = [json.loads(line) for line in report.read_text().splitlines()]
    modules = {e["test"].split("::")[0].rsplit("/", 1)[-1] for e in entries}
    assert modules == {p.name for p in SYSTEM_TESTS.glob("test_*.py")}, "a module of tests/system ran no system"
    assert {e["method"] for e in entries} == set(METHODS)
    assert all(e["rows"] > 1 and e["columns"] > 1 for e in entries)
    unequal = [e for e in entries if not e["equal"]]
    assert not unequal, f"{len(unequal)} of {len(entries)} systems differ between the engines: {unequal[:5]}"
    unfaithful = [e for e in entries if not e["faithful"]]
    assert not unfaithful, f"the twins are not the systems the tests built: {unfaithful[:5]}"


# Each example's system as its command line runs it by default.
EXAMPLES = {
    "path_following": (lambda: path_following.system(), 450.0, path_following.RECORD),
    "path_following --weather": (lambda: path_following.system(weather=True), 450.0, path_following.RECORD),
    "target_tracking": (lambda: target_tracking.system(reference={}, guidance={"offset_x": 0.0, "offset_y": 0.0},
                                                       ship={**target_tracking.SHIP_START, "current_y": 0.0}),
                        600.0, target_tracking.RECORD),
    "trajectory_tracking": (lambda: trajectory_tracking.system(), 600.0, trajectory_tracking.RECORD),
}


@pytest.mark.parametrize("example", EXAMPLES)
def test_an_example_system_records_the_same_bits_with_either_engine_and_method(fmus, example):
    make, stop, record = EXAMPLES[example]
    with make() as system:
        comparisons = compare(engine_outcomes(system, stop, record))
    assert [c.method for c in comparisons] == list(METHODS)
    assert all(c.equal and c.error is None and c.rows == round(stop / system.step_size) + 1 for c in comparisons)


def test_the_point_to_point_example_records_the_same_bits_with_either_engine_and_method(fmus):
    """Its System is built inside its run(): the twins are made from inside that call."""
    report: list[dict[str, object]] = []
    with twins_of_every_run(report):
        result = point_to_point.run((20.0, 12.0, math.pi), 5.0, 500.0)
    assert result["guidance.segment_number"][-1] == 5  # it got there
    assert [e["method"] for e in report] == list(METHODS)
    assert all(e["equal"] and e["faithful"] and e["rows"] == 10001 for e in report)


def test_a_failing_fmu_stops_both_engines_in_the_same_step_with_the_same_message_and_rows(fmus):
    """The lead turns to port from 0.5 rad, and its heading, fed into the follower's wind speed (>= 0), goes
    negative some seconds in: the follower refuses it when it is set for the step that starts at the last
    recorded row. With
    Gauss-Seidel it sees the lead's heading at the end of that step, with Jacobi at its start."""
    with System(0.05) as system:
        system.add("lead", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": -0.5, "psi": 0.5})
        system.add("follower", fmus["Ship3DOF"])
        system.connect("lead.psi", "follower.wind_speed", check_units=False)
        outcomes = engine_outcomes(system, 60.0, ["lead.psi", "follower.x"])
    for (method, _), outcome in outcomes.items():
        psi, t = outcome.recording["lead.psi"], outcome.recording["time"]
        assert 20 < len(psi) < 1201
        assert outcome.error is not None and "input wind_speed = -" in outcome.error, method
        assert f"fmi2SetReal of wind_speed for the step at t = {t[-1]} failed" in outcome.error
        assert (psi[-1] >= 0.0) if method == "gauss-seidel" else (psi[-1] < 0.0 <= psi[-2])
    assert all(c.equal for c in compare(outcomes))


@pytest.fixture
def no_compiler(monkeypatch, tmp_path):
    """A process in which no compiler is found and the cache is empty; the real core again afterwards."""
    monkeypatch.setattr(library, "compiler", lambda: None)
    monkeypatch.setenv(library.CACHE_VARIABLE, str(tmp_path / "cache"))
    monkeypatch.delenv(harness.ENGINE_VARIABLE, raising=False)
    core._loaded.cache_clear()
    harness._warn_slow_path.cache_clear()
    yield
    monkeypatch.undo()
    core._loaded.cache_clear()
    harness._warn_slow_path.cache_clear()


def _demo(fmus, **options: object) -> System:
    system = System(0.05, **options)  # type: ignore[arg-type]
    system.add("ship", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": 0.1})
    system.add("los", fmus["LOSGuidance"])
    system.connect_by_name("ship", "los")
    return system


def test_without_a_compiler_the_python_path_runs_and_says_once_that_it_is_the_slow_path(fmus, no_compiler):
    with _demo(fmus, engine="python") as system:
        expected = system.run(20.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(2):
            with _demo(fmus) as system:
                assert system.resolved_engine() == "python"
                result = system.run(20.0)
            assert result.tobytes() == expected.tobytes()
    slow = [w for w in caught if issubclass(w.category, SlowPathWarning)]
    assert len(slow) == 1 and "slow path" in str(slow[0].message) and "no C compiler" in str(slow[0].message)
    with _demo(fmus, engine="compiled") as system, pytest.raises(HarnessError, match="no C compiler"):
        system.run(20.0)


def test_the_engine_is_forced_by_the_argument_or_else_the_environment(fmus, monkeypatch):
    monkeypatch.setenv(harness.ENGINE_VARIABLE, "python")
    with _demo(fmus) as auto, _demo(fmus, engine="compiled") as compiled:
        assert auto.resolved_engine() == "python" and compiled.resolved_engine() == "compiled"
    monkeypatch.setenv(harness.ENGINE_VARIABLE, "fast")
    with _demo(fmus) as system, pytest.raises(HarnessError, match="VESSELFMU_ENGINE='fast'"):
        system.run(1.0)
    with pytest.raises(ValueError, match="engine = 'fast'"):
        System(0.05, engine="fast")  # type: ignore[arg-type]


def test_the_core_is_compiled_once_into_the_cache_under_a_name_that_changes_with_its_source(monkeypatch, tmp_path):
    monkeypatch.setenv(library.CACHE_VARIABLE, str(tmp_path / "cache"))
    first = library.library_path()
    assert first.parent == tmp_path / "cache" and first.name.startswith(library.NAME)
    built = first.stat().st_mtime_ns
    assert library.library_path() == first and first.stat().st_mtime_ns == built  # not compiled again
    changed = tmp_path / library.SOURCE.name
    changed.write_text(library.SOURCE.read_text() + "/* another version */\n")
    monkeypatch.setattr(library, "SOURCE", changed)
    second = library.library_path()
    assert second != first and second.is_file()
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == sorted([first.name, second.name])


@pytest.mark.external
def test_the_win64_and_darwin64_cores_cross_compile_and_export_only_the_core(tmp_path):
    assert zig_available(), "zig cross-compiles the win64 and darwin64 binaries: python3 -m pip install ziglang"
    dll = read_pe(library.build("win64", tmp_path / "win64").read_bytes())
    assert dll.is_dll and set(dll.exports) == {"core_run", "core_layout"}
    assert all(name.lower().startswith(("api-ms-win-crt-", "kernel32")) for name in dll.imported_dlls)
    dylib = library.build("darwin64", tmp_path / "darwin64")
    assert dylib.name == "vesselfmu_stepping_core.dylib"
    data = dylib.read_bytes()
    slices = fat_slices(data)
    assert sorted(s.architecture for s in slices) == ["arm64", "x86_64"]
    for s in slices:
        assert set(read_macho(data[s.offset:s.offset + s.size]).exports) == {"_core_run", "_core_layout"}
