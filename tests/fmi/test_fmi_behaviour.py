"""The FMUs behave as FMI 2.0 Co-Simulation requires, and every declared capability is real."""

from __future__ import annotations

import ctypes
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from conftest import MODELS, SOLVER_MODELS
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
    fmi2Terminated,
)
from fmpy.logging import addLoggerProxy
from lxml import etree

from vesselfmu.runner import FMU, FMUError, unpack

STATES = ["x", "y", "psi", "u", "v", "r"]
ERROR = 3


def status(call, *args) -> int:
    """The fmi2Status a call returned (fmpy raises for anything worse than a warning)."""
    try:
        call(*args)
    except FMICallException as e:
        return e.status
    return 0


def errors(fmu: FMU) -> list[str]:
    return [r.message for r in fmu.log if r.status == "ERROR"]


def started(path, start_values=None) -> FMU:
    fmu = FMU(path)
    fmu.initialize(start_values)
    return fmu


def first_input(fmu: FMU):
    return next((v for v in fmu.description.modelVariables if v.causality == "input" and v.type == "Real"), None)


def run(fmu: FMU, steps: int, h: float = 0.05, t0: float | None = None) -> np.ndarray:
    """Steps with the FMU's first input (if it has one) varying in time; returns every output at every step.
    A generator without inputs varies by itself."""
    t = fmu.time if t0 is None else t0
    driven = first_input(fmu)
    outputs = [v.name for v in fmu.description.modelVariables if v.causality == "output"]
    rows = []
    for k in range(steps):
        if driven is not None:
            start = float(driven.start)
            fmu.set({driven.name: start + 0.1 * (abs(start) + 1.0) * np.sin(2.0 * (t + k * h))})
        fmu.step(h, at=t + k * h)
        rows.append(fmu.get(outputs))
    return np.array(rows)


def another_setting(fmu: FMU) -> dict[str, float]:
    """A start value that changes what the FMU does: its first input, or the seed of a generator."""
    driven = first_input(fmu)
    return {"seed": 7} if driven is None else {driven.name: 0.3}


def solver_cases() -> list[tuple[str, int | None]]:
    """Every model with each solver; a model that moves by its exact flow has no solver to choose."""
    return [(m, solver) for m in MODELS for solver in ((1, 2) if m in SOLVER_MODELS else (None,))]


# ---- the state machine ----

def test_do_step_before_initialization_is_an_error_that_names_the_state(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.raw.setupExperiment(startTime=0.0)
        assert status(fmu.raw.doStep, 0.0, 0.1) == ERROR
        assert any("fmi2DoStep" in m and "instantiated" in m for m in errors(fmu))


@pytest.mark.parametrize("model", MODELS)
def test_a_fixed_parameter_cannot_be_set_after_initialization(fmus, model):
    with started(fmus[model]) as fmu:
        fixed = next(v for v in fmu.description.modelVariables if v.variability == "fixed" and v.type == "Real")
        assert status(fmu.raw.setReal, [fixed.valueReference], [1.0]) == ERROR
        assert any("fmi2SetReal" in m and fixed.name in m and "fixed parameter" in m for m in errors(fmu))


def test_an_output_cannot_be_set_after_initialization_and_a_calculated_one_never(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        assert status(fmu.raw.setReal, [fmu.variable("u").valueReference], [1.0]) == ERROR
    with FMU(fmus["Ship3DOF"]) as fmu:
        assert status(fmu.raw.setReal, [fmu.variable("sog").valueReference], [1.0]) == ERROR
        assert any("sog" in m for m in errors(fmu))


def test_states_and_parameters_set_before_initialization_take_effect(fmus):
    with started(fmus["Ship3DOFSimplified"], {"u": 2.0, "d11": 0.0, "tau_u": 0.0, "tau_r": 0.0}) as fmu:
        fmu.step(10.0, at=0.0)
        u, x = fmu.get(["u", "x"])
        assert u == pytest.approx(2.0, abs=1e-12) and x == pytest.approx(20.0, rel=1e-12)


def test_inputs_can_be_set_in_every_state_before_termination(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.set({"tau_u": 1.0})
        fmu.raw.setupExperiment(startTime=0.0)
        fmu.raw.enterInitializationMode()
        fmu.set({"tau_u": 1.5})
        fmu.raw.exitInitializationMode()
        fmu.set({"tau_u": 2.5})
        assert fmu.get(["tau_u"]) == [2.5]


def test_a_wrong_instantiation_token_is_refused_with_a_log_line(fmus):
    directory, md = unpack(fmus["Ship3DOF"])
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=directory,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
    messages: list[str] = []
    callbacks = _callbacks(messages)
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate(callbacks=callbacks)
    assert any("fmuGUID does not match" in m for m in messages)


@pytest.mark.parametrize("h", [0.0, -0.1, float("nan"), float("inf")])
def test_a_communication_step_that_is_not_positive_and_finite_is_an_error(fmus, h):
    with started(fmus["Ship3DOF"]) as fmu:
        assert status(fmu.raw.doStep, 0.0, h) == ERROR
        assert any("communicationStepSize" in m for m in errors(fmu))


@pytest.mark.parametrize(("start", "h"), [(1e17, 1.0), (1.0, 1e-300)])
def test_a_step_that_cannot_advance_the_time_is_refused(fmus, start, h):
    """t + h rounds to t: the state must not move while the time stands still."""
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize(start_time=start)
        before = fmu.get(STATES)
        assert status(fmu.raw.doStep, start, h) == ERROR
        assert any(m.startswith("fmi2DoStep: ") and "does not advance the time" in m for m in errors(fmu))
        assert fmu.get(STATES) == before


@pytest.mark.parametrize(("start", "h"), [(0.0, 1e-300), (1e9, 0.05)])
def test_a_step_that_advances_the_time_however_little_is_taken(fmus, start, h):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize(start_time=start)
        fmu.step(h, at=start)
        assert fmu.raw.getRealStatus(fmi2LastSuccessfulTime) == start + h > start


def test_a_communication_point_that_is_not_the_fmus_time_is_an_error(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        fmu.step(0.1, at=0.0)
        assert status(fmu.raw.doStep, 0.2, 0.1) == ERROR
        assert any("currentCommunicationPoint" in m for m in errors(fmu))


def test_after_an_error_only_reset_restores_a_usable_instance(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        status(fmu.raw.doStep, 0.0, -1.0)
        assert status(fmu.raw.doStep, 0.0, 0.1) == ERROR  # the instance is in the error state
        fmu.reset()
        fmu.initialize()
        fmu.step(0.1, at=0.0)


def test_terminate_is_the_end(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        fmu.raw.terminate()
        assert status(fmu.raw.doStep, 0.0, 0.1) == ERROR


# ---- FMU state ----

@pytest.mark.parametrize(("model", "solver"), solver_cases())
def test_get_and_set_fmu_state_reproduces_a_continuation_bitwise(fmus, model, solver):
    """Also for the adaptive solver, whose proposed next step is part of the state."""
    with started(fmus[model], None if solver is None else {"solver": solver}) as fmu:
        run(fmu, 40)
        state = fmu.raw.getFMUstate()
        t = fmu.time
        first = run(fmu, 40)
        fmu.raw.setFMUstate(state)
        second = run(fmu, 40, t0=t)
        fmu.raw.freeFMUstate(state)
    assert first.tobytes() == second.tobytes()


CONTINUE_IN_ANOTHER_PROCESS = textwrap.dedent("""
    import sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    sys.path[:0] = [sys.argv[1] + "/tests", sys.argv[1] + "/tests/fmi"]
    from test_fmi_behaviour import run, started
    fmu = started(sys.argv[2])
    blob = open(sys.argv[3], "rb").read()
    fmu.raw.setFMUstate(fmu.raw.deSerializeFMUstate(blob))
    sys.stdout.write(run(fmu, 40, t0=float(sys.argv[4])).tobytes().hex())
""")


@pytest.mark.parametrize("model", MODELS)
def test_a_serialized_state_restores_in_another_process_and_continues_bitwise(fmus, model, tmp_path):
    with started(fmus[model]) as fmu:
        run(fmu, 40)
        t = fmu.time
        blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())
        here = run(fmu, 40)
    (tmp_path / "state.bin").write_bytes(blob)
    from conftest import REPOSITORY

    other = subprocess.run([sys.executable, "-c", CONTINUE_IN_ANOTHER_PROCESS, str(REPOSITORY), str(fmus[model]),
                            str(tmp_path / "state.bin"), repr(t)], capture_output=True, text=True, check=True)
    assert bytes.fromhex(other.stdout) == here.tobytes()


def _corruptions(blob: bytes) -> dict[str, bytes]:
    flipped = bytearray(blob)
    flipped[len(blob) // 2] ^= 0x01
    return {"one flipped bit": bytes(flipped), "truncated": blob[:-1], "extended": blob + b"\0",
            "foreign bytes": bytes(len(blob)), "empty": b""}


def test_a_corrupted_or_foreign_serialized_state_is_refused(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())
        for what, bad in _corruptions(blob).items():
            fmu.reset()
            fmu.initialize()
            assert status(fmu.raw.deSerializeFMUstate, bad) == ERROR, what
    with started(fmus["Ship3DOFSimplified"]) as other:
        foreign = other.raw.serializeFMUstate(other.raw.getFMUstate())
    with started(fmus["Spherical3DOF"]) as fmu:
        assert status(fmu.raw.deSerializeFMUstate, foreign) == ERROR
        assert any("another FMU" in m or "bytes" in m for m in errors(fmu))


# An FMU state belongs to the instance that made it (FMI 2.0 section 2.1.8). Each use is tried in a process of
# its own: an instance that took another's state for its own would free it, and freeing its maker then frees
# it twice.
USE_ANOTHER_INSTANCES_STATE = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[1])
    sys.path[:0] = [sys.argv[1] + "/tests", sys.argv[1] + "/tests/fmi"]
    from test_fmi_behaviour import errors, run, started, status
    a, b = started(sys.argv[2]), started(sys.argv[2])
    run(a, 5)
    state = a.raw.getFMUstate()
    print(status(getattr(b.raw, sys.argv[3]), state))
    print([m for m in errors(b) if m.startswith(sys.argv[4] + ": ")])
    a.raw.setFMUstate(state)  # still A's, and whole
    a.raw.freeFMUstate(state)
    b.close()
    a.close()
""")

FOREIGN_STATE_USES = {"setFMUstate": "fmi2SetFMUstate", "serializeFMUstate": "fmi2SerializedFMUstateSize",
                      "freeFMUstate": "fmi2FreeFMUstate"}


@pytest.mark.parametrize(("use", "function"), sorted(FOREIGN_STATE_USES.items()))
def test_an_fmu_state_is_refused_by_an_instance_that_did_not_make_it(fmus, use, function):
    from conftest import REPOSITORY

    result = subprocess.run([sys.executable, "-c", USE_ANOTHER_INSTANCES_STATE, str(REPOSITORY), str(fmus["Ship3DOF"]),
                             use, function], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-3000:]
    refused, messages = result.stdout.splitlines()
    assert int(refused) == ERROR
    assert "was not made by instance" in messages


# ---- what the FMU writes it reads back, whatever state it was taken in ----

def _setting_refused_when_initialization_ends(fmu: FMU) -> None:
    """Issue 12's rtol = -1e-11, or a parameter below its minimum where there is no solver to set."""
    if "rtol" in fmu.variables:
        fmu.set({"rtol": -1e-11})  # parameters are checked when initialization ends
        return
    bounded = next(v for v in fmu.description.modelVariables
                   if v.causality == "parameter" and v.type == "Real" and v.min is not None)
    fmu.set({bounded.name: float(bounded.min) - 1.0})


def _stop_time_infinite(fmu: FMU) -> None:
    fmu.raw.setupExperiment(startTime=0.0, stopTime=math.inf)


def _a_start_value_that_is_nan(fmu: FMU) -> None:
    fmu.raw.setupExperiment(startTime=0.0)
    fmu.raw.enterInitializationMode()
    parameter = next(v for v in fmu.description.modelVariables if v.causality == "parameter" and v.type == "Real")
    fmu.set({parameter.name: math.nan})


def _initialization_refused(fmu: FMU) -> None:
    _setting_refused_when_initialization_ends(fmu)
    fmu.raw.setupExperiment(startTime=0.0)
    fmu.raw.enterInitializationMode()
    assert status(fmu.raw.exitInitializationMode) == ERROR


def _adaptive_steps(fmu: FMU) -> None:
    fmu.initialize({"solver": 2} if "solver" in fmu.variables else None)  # generators move by their exact flow
    run(fmu, 5)


def _terminated_at_stop_time(fmu: FMU) -> None:
    fmu.initialize(stop_time=0.25)
    run(fmu, 5)
    fmu.raw.terminate()


def _step_refused(fmu: FMU) -> None:
    fmu.initialize()
    run(fmu, 3)
    assert status(fmu.raw.doStep, fmu.time, -1.0) == ERROR


STATES_TAKEN = {
    "instantiated, with a setting refused when initialization ends": _setting_refused_when_initialization_ends,
    "instantiated, with an unbounded stop time": _stop_time_infinite,
    "initializationMode, with a start value that is NaN": _a_start_value_that_is_nan,
    "error, after initialization was refused": _initialization_refused,
    "stepComplete, after adaptive steps": _adaptive_steps,
    "terminated, at the stop time": _terminated_at_stop_time,
    "error, after a refused step": _step_refused,
}


@pytest.mark.parametrize("taken", sorted(STATES_TAKEN))
def test_every_state_the_fmu_lets_a_master_take_deserializes_again(fmus, taken):
    """In the instance that wrote it and in another one, which then holds the very same state."""
    for model in MODELS:
        with FMU(fmus[model]) as fmu, FMU(fmus[model]) as other:
            STATES_TAKEN[taken](fmu)
            blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())
            try:
                fmu.raw.deSerializeFMUstate(blob)
                other.raw.setFMUstate(other.raw.deSerializeFMUstate(blob))
            except FMICallException:
                pytest.fail(f"{model}: {errors(fmu)[-1:]} {errors(other)[-1:]}")
            assert other.raw.serializeFMUstate(other.raw.getFMUstate()) == blob, model


# ---- instances and reset ----

@pytest.mark.parametrize("model", MODELS)
def test_two_instances_in_one_process_are_independent(fmus, model):
    with started(fmus[model]) as alone:
        expected = run(alone, 30)
    a = started(fmus[model])
    b = started(fmus[model], another_setting(a))
    rows_a = []
    for k in range(30):
        run(b, 1, t0=0.05 * k)
        rows_a.append(run(a, 1, t0=0.05 * k)[0])
    a.close()
    b.close()
    assert np.array(rows_a).tobytes() == expected.tobytes()


@pytest.mark.parametrize("model", MODELS)
def test_reset_returns_the_instance_to_its_just_instantiated_state(fmus, model):
    with FMU(fmus[model]) as fmu:
        fmu.initialize()
        first = run(fmu, 50)
        fmu.reset()
        first_state = next((v.name for v in fmu.description.modelVariables if v.initial == "exact"
                            and v.causality == "output"), None)
        changes = another_setting(fmu) | ({} if first_state is None else {"max_step": 0.5, first_state: 123.0})
        fmu.set(changes)  # changed before initialization ...
        fmu.reset()  # ... and forgotten again: start values come back
        fmu.initialize()
        second = run(fmu, 50)
    assert first.tobytes() == second.tobytes()


# ---- logging ----

def test_debug_logging_follows_the_categories_and_errors_are_always_logged(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize()
        fmu.step(0.1, at=0.0)
        assert not [r for r in fmu.log if r.category == "logCalls"]
        fmu.raw.setDebugLogging(True, ["logCalls"])
        fmu.step(0.1, at=0.1)
        assert any(r.category == "logCalls" and "fmi2DoStep" in r.message for r in fmu.log)
        fmu.raw.setDebugLogging(False, [])
        n = len(fmu.log)
        fmu.step(0.1, at=0.2)
        assert len(fmu.log) == n
        status(fmu.raw.doStep, 0.0, 0.1)
        assert len(errors(fmu)) == 1


def test_an_unknown_log_category_is_a_warning_that_leaves_the_instance_usable(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.raw.setDebugLogging(True, ["logEverything"])  # fmpy raises for anything worse than a warning
        assert any(r.status == "WARNING" and "logEverything" in r.message for r in fmu.log)
        fmu.initialize()
        fmu.step(0.1, at=0.0)


def test_the_declared_log_categories_are_the_ones_the_fmu_knows(fmus):
    for model in MODELS:
        _, md = unpack(fmus[model])
        with FMU(fmus[model]) as fmu:
            fmu.raw.setDebugLogging(True, [c.name for c in md.logCategories])
            assert not errors(fmu)


def test_nothing_is_printed_to_stdout(fmus, tmp_path):
    from conftest import REPOSITORY

    script = textwrap.dedent("""
        import sys
        sys.path[:0] = [sys.argv[1], sys.argv[1] + "/tests", sys.argv[1] + "/tests/fmi"]
        from test_fmi_behaviour import run, started, status
        fmu = started(sys.argv[2])
        fmu.raw.setDebugLogging(True, [])
        run(fmu, 5)
        status(fmu.raw.doStep, 0.0, -1.0)
    """)
    out = subprocess.run([sys.executable, "-c", script, str(REPOSITORY), str(fmus["Ship3DOF"])], capture_output=True,
                         text=True, check=True)
    assert out.stdout == ""


# ---- status functions ----

def test_last_successful_time_and_terminated_at_stop_time(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize(stop_time=0.2)
        fmu.step(0.1, at=0.0)
        assert fmu.raw.getRealStatus(fmi2LastSuccessfulTime) == 0.1
        assert not fmu.raw.getBooleanStatus(fmi2Terminated)
        fmu.step(0.1, at=0.1)
        assert fmu.raw.getBooleanStatus(fmi2Terminated)
        assert fmu.raw.getRealStatus(fmi2LastSuccessfulTime) == 0.2
        assert status(fmu.raw.doStep, 0.2, 0.1) == ERROR  # past stopTime
        assert any("passes stopTime" in m for m in errors(fmu))


def test_a_status_the_fmu_does_not_have_is_discard_with_a_log_message(fmus):
    with started(fmus["Ship3DOF"]) as fmu:
        function = fmu.raw.dll.fmi2GetRealStatus
        function.restype = ctypes.c_int
        value = ctypes.c_double()
        assert function(fmu.raw.component, 0, ctypes.byref(value)) == 2  # fmi2DoStepStatus: fmi2Discard
        assert any(r.status == "DISCARD" and "fmi2GetRealStatus" in r.message for r in fmu.log)
        fmu.step(0.1, at=0.0)  # and the instance goes on


def test_free_instance_frees_the_fmu_states_the_master_forgot(fmus):
    counts: dict[str, int] = {}
    directory, md = unpack(fmus["Ship3DOF"])
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="Ship3DOF", instanceName="forgetful")
    slave.instantiate(callbacks=_callbacks([], counts))
    for _ in range(3):
        slave.getFMUstate()
    slave.fmi2FreeInstance(slave.component)
    assert counts["allocate"] == counts["free"]


# ---- capability flags: each declared value is backed here ----

def _callbacks(messages: list[str], counts: dict[str, int] | None = None) -> fmi2CallbackFunctions:
    libc = ctypes.CDLL(None)
    libc.calloc.restype = ctypes.c_void_p
    libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    counts = counts if counts is not None else {}

    def allocate(n: int, size: int) -> int:
        counts["allocate"] = counts.get("allocate", 0) + 1
        return libc.calloc(n, size)

    def free(pointer: int) -> None:
        if pointer:
            counts["free"] = counts.get("free", 0) + 1
        libc.free(pointer)

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, st, cat, msg: messages.append(msg.decode()))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(allocate)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    callbacks._keep = (allocate, free, libc)  # the C side holds pointers to these
    addLoggerProxy(ctypes.byref(callbacks))
    return callbacks


def check_memory_comes_from_the_host(fmus):
    directory, md = unpack(fmus["Ship3DOF"])
    counts: dict[str, int] = {}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="Ship3DOF", instanceName="memory")
    slave.instantiate(callbacks=_callbacks([], counts))
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    state = slave.getFMUstate()
    slave.freeFMUstate(state)
    allocated = counts["allocate"]
    for k in range(100):
        slave.doStep(0.05 * k, 0.05)
    assert counts["allocate"] == allocated  # no allocation inside a step
    slave.fmi2FreeInstance(slave.component)
    assert counts["allocate"] == counts["free"] > 0


def check_unsupported_calls_are_refused(fmus, name: str, model: str = "Ship3DOF", *args) -> None:
    with started(fmus[model]) as fmu:
        function = getattr(fmu.raw.dll, name)
        function.restype = ctypes.c_int
        assert function(fmu.raw.component, *args) == ERROR
        assert any(name in m for m in errors(fmu))


def check_no_execution_tool_is_needed(fmus) -> None:
    """The binary links only libc and libm and runs from the unzipped FMU alone."""
    from test_fmu_package import test_linux_binary_loads_and_exports_exactly_the_fmi2_api

    test_linux_binary_loads_and_exports_exactly_the_fmi2_api(fmus, "Ship3DOF")


def check_variable_communication_steps(fmus) -> None:
    """Steps of 0.1, 0.037, 0.25 and 0.013 s reach the same state as one step over their sum."""
    with started(fmus["Ship3DOFSimplified"], {"max_step": 0.001}) as varied, \
            started(fmus["Ship3DOFSimplified"], {"max_step": 0.001}) as single:
        t = 0.0
        for h in (0.1, 0.037, 0.25, 0.013):
            varied.step(h, at=t)
            t += h
        single.step(t, at=0.0)
        assert varied.raw.getRealStatus(fmi2LastSuccessfulTime) == t
        assert np.allclose(varied.get(STATES), single.get(STATES), rtol=1e-10, atol=1e-12)
        assert varied.get(["u"])[0] > 0.0  # the default thrust moved it


def _ramp_run(fmu_path, h: float, slopes: bool, stop: float = 10.0) -> list[float]:
    """Ship3DOF under tau_r = 0.05 t N m (a ramp), in steps of h: the input set at each step's start and, with
    `slopes`, its exact derivative too (first-order hold). Returns the states at the end."""
    rate = 0.05
    with started(fmu_path, {"max_step": 0.01}) as fmu:
        vr = [fmu.variable("tau_r").valueReference]
        for k in range(int(round(stop / h))):
            fmu.set({"tau_r": rate * k * h})
            if slopes:
                fmu.raw.setRealInputDerivatives(vr, [1], [rate])
            fmu.step(h, at=k * h)
        return fmu.get(STATES)


def check_inputs_are_interpolated(fmus) -> None:
    """A ramp given with its slope is followed inside the step: steps of 1 s give the states of steps of 0.1 s
    (the same internal RK4 grid sees the same line), where holding the input over 1 s is off by far more. The
    derivative applies to one step: the input ends where its line reached, then holds. A generator, which
    moves by its exact flow under held inputs, refuses input derivatives."""
    fine = np.array(_ramp_run(fmus["Ship3DOF"], 0.1, slopes=True))
    coarse = np.array(_ramp_run(fmus["Ship3DOF"], 1.0, slopes=True))
    held = np.array(_ramp_run(fmus["Ship3DOF"], 1.0, slopes=False))
    scale = np.maximum(np.abs(fine), 1e-3)
    assert np.all(np.abs(coarse - fine) <= 1e-9 * scale), (coarse, fine)
    assert np.max(np.abs(held - fine) / scale) > 1e-3, (held, fine)
    with started(fmus["Ship3DOF"]) as fmu:
        vr = [fmu.variable("tau_r").valueReference]
        fmu.set({"tau_r": 1000.0})
        fmu.raw.setRealInputDerivatives(vr, [1], [50.0])
        fmu.step(2.0, at=0.0)
        assert fmu.get(["tau_r"]) == [1100.0]
        for bad_order, bad_value, message in ((2, 1.0, "order 2"), (1, math.nan, "not finite")):
            with pytest.raises(FMICallException):
                fmu.raw.setRealInputDerivatives(vr, [bad_order], [bad_value])
            assert any("fmi2SetRealInputDerivatives" in m and "tau_r" in m and message in m for m in errors(fmu))
            fmu.raw.reset()
            fmu.initialize()
    check_unsupported_calls_are_refused(fmus, "fmi2SetRealInputDerivatives", "WaveGenerator",
                                        None, ctypes.c_size_t(0), None, None)


def check_output_derivatives(fmus) -> None:
    """Every Real output gives its first derivative, the slope a very short step shows: an output that is a state
    that of the state at the current state and inputs, der(x) as fmi2GetReal reads it; another (sog, cog, computed
    from the velocities and the heading) the rate of its formula along the motion. A variable that is not an
    output has none, and is refused by name."""
    with started(fmus["Ship3DOF"], {"max_step": 1e-4, "tau_u": 3.0, "tau_r": 0.2}) as fmu:
        fmu.step(5.0, at=0.0)
        names = [*STATES, "sog", "cog"]
        refs = [fmu.variable(n).valueReference for n in names]
        slopes = fmu.raw.getRealOutputDerivatives(refs, [1] * len(refs))
        assert slopes[:len(STATES)] == fmu.get([f"der({n})" for n in STATES])
        before, h = np.array(fmu.get(names)), 1e-4
        fmu.step(h, at=5.0)
        assert np.allclose((np.array(fmu.get(names)) - before) / h, slopes, rtol=1e-3, atol=1e-9)
        assert abs(slopes[-2]) > 1e-3 and abs(slopes[-1]) > 1e-3, "sog and cog hardly move: the check proves nothing"
        with pytest.raises(FMICallException):
            fmu.raw.getRealOutputDerivatives([fmu.variable("m").valueReference], [1])
        assert any("fmi2GetRealOutputDerivatives" in m and "parameter m is not an output" in m for m in errors(fmu))
    check_unsupported_calls_are_refused(fmus, "fmi2GetRealOutputDerivatives", "WaveGenerator",
                                        None, ctypes.c_size_t(0), None, None)


def _solver_models_only(spec_value: str, other: str):
    """A flag a model integrated by a solver declares with one value, a generator with the other."""
    return lambda model: spec_value if model in SOLVER_MODELS else other


CAPABILITY_CHECKS = {
    "needsExecutionTool": ("false", check_no_execution_tool_is_needed),
    "canHandleVariableCommunicationStepSize": ("true", check_variable_communication_steps),
    "canInterpolateInputs": (_solver_models_only("true", "false"), check_inputs_are_interpolated),
    "maxOutputDerivativeOrder": (_solver_models_only("1", "0"), check_output_derivatives),
    "canRunAsynchronuously": ("false", lambda f: check_unsupported_calls_are_refused(f, "fmi2CancelStep")),
    "canBeInstantiatedOnlyOncePerProcess": ("false", lambda f: test_two_instances_in_one_process_are_independent(
        f, "Ship3DOF")),
    "canNotUseMemoryManagementFunctions": ("false", check_memory_comes_from_the_host),
    "canGetAndSetFMUstate": ("true", lambda f: test_get_and_set_fmu_state_reproduces_a_continuation_bitwise(
        f, "Ship3DOF", 2)),
    "canSerializeFMUstate": ("true", lambda f: test_a_corrupted_or_foreign_serialized_state_is_refused(f)),
    "providesDirectionalDerivative": ("false", lambda f: check_unsupported_calls_are_refused(
        f, "fmi2GetDirectionalDerivative", "Ship3DOF", None, ctypes.c_size_t(0), None, ctypes.c_size_t(0), None,
        None)),
}


@pytest.mark.parametrize("model", MODELS)
def test_every_declared_capability_flag_is_checked_and_none_is_left_out(fmus, model):
    directory, _ = unpack(fmus[model])
    # read raw: fmpy's reader leaves out flags it does not know or that are unset
    attributes = etree.parse(f"{directory}/modelDescription.xml").find("CoSimulation").attrib
    declared = {k: v for k, v in attributes.items() if k != "modelIdentifier"}
    assert declared == {flag: value(model) if callable(value) else value
                        for flag, (value, _) in CAPABILITY_CHECKS.items()}


@pytest.mark.parametrize("flag", sorted(CAPABILITY_CHECKS))
def test_capability_flag_is_backed_by_behaviour(fmus, flag):
    CAPABILITY_CHECKS[flag][1](fmus)


def test_fmu_error_names_what_to_fix(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu, pytest.raises(FMUError, match="parameter Iz = 0 must be > 0"):
        fmu.initialize({"Iz": 0.0})
