"""FMI 2.0 Model Exchange: every model integrated by a solver, integrated by fmpy's solvers instead of its own.

- fmpy's CVODE (rtol 1e-10) integrates the Model Exchange interface to the trajectory of the same FMU's
  Co-Simulation within 1e-6 of each state's scale, over the default experiment, every input moved from the start
  and stepped again at half time. The Co-Simulation runs its RK4 at max_step = 1 ms: at the default 10 ms its own
  error is 7e-6 of the scale of DepthAutopilot's pitch integral, whose loop is fast;
- fmpy's forward Euler, whose error is first order (5e-4 of a state's scale at h = 0.25 ms for the 6-DOF models'
  roll, where fmpy's Python loop takes 40 us a step), runs the first second at h = 0.25 ms and 0.125 ms: its error
  halves with h, and the Richardson extrapolation of the two runs, 2 x(h/2) - x(h), meets the same 1e-6 (at most
  5e-7). Plain Euler would need some 500 times more steps for 1e-6, and minutes per model;
- the rules fmuCheck applies: fmi2GetDerivatives is repeatable and free of side effects, and the continuous states
  set are the continuous states read, to the bit;
- the derivative variables der(x) read through fmi2GetReal are fmi2GetDerivatives (in Model Exchange) and, in
  Co-Simulation, the derivatives at the state reached;
- an output changes only with the knowns (inputs, continuous states) its ModelStructure declares.
"""

from __future__ import annotations

import fmpy
import numpy as np
import pytest
from conftest import MODELS, SPECS
from fmpy.fmi2 import FMU2Slave
from model_exchange_instances import (
    continuous_time,
    cosimulation,
    derivatives,
    pointer,
    scaled_error,
    state_names,
    states,
)

from vesselfmu import cross_check
from vesselfmu.runner import unpack

ME_MODELS = [m for m in MODELS if SPECS[m].model_exchange]
CS_ONLY = [m for m in MODELS if not SPECS[m].model_exchange]
TOLERANCE = 1e-6  # of a state's scale


def read(fmu, variables: list) -> np.ndarray:
    """The values of Real and Integer variables, in their order."""
    values = {}
    for vtype, getter in (("Real", fmu.getReal), ("Integer", fmu.getInteger)):
        chosen = [v for v in variables if v.type == vtype]
        values.update(zip((v.name for v in chosen), getter([v.valueReference for v in chosen]) if chosen else [],
                          strict=True))
    return np.array([float(values[v.name]) for v in variables])


def moved_inputs(md, scale: float = 1.25, offset: float = 0.1) -> dict[str, float]:
    """Every Real input off its start value (scaled, and offset by a multiple of offset) and inside its bounds, so
    that derivatives are not all 0."""
    out = {}
    for i, v in enumerate(v for v in md.modelVariables if v.causality == "input" and v.type in ("Real", "Float64")):
        value = float(v.start) * scale + offset * (i + 1)
        low = float(v.min) if v.min is not None else -np.inf
        high = float(v.max) if v.max is not None else np.inf
        out[v.name] = float(np.clip(value, low, high))
    return out


def moved_state(md, x: np.ndarray) -> np.ndarray:
    """Each state a little off, inside its bounds (a shaft speed stays positive); a quaternion stays a unit one."""
    state_variables = [d.variable.derivative for d in md.derivatives]
    moved = x + 0.01 * (1.0 + np.abs(x)) * np.linspace(1.0, 2.0, len(x))
    for k, v in enumerate(state_variables):
        low = float(v.min) if v.min is not None else -np.inf
        high = float(v.max) if v.max is not None else np.inf
        moved[k] = np.clip(moved[k], low, high)
    quaternion = [k for k, v in enumerate(state_variables) if v.name.startswith("quat_")]
    if quaternion:
        moved[quaternion] /= np.linalg.norm(moved[quaternion])
    return moved


def test_model_exchange_is_offered_exactly_by_the_models_a_solver_integrates(fmus):
    for model in MODELS:
        _, md = unpack(fmus[model])
        assert (md.modelExchange is not None) == (model not in CS_ONLY), model
        if md.modelExchange is not None:
            assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
            assert md.numberOfContinuousStates == SPECS[model].n_states


# ------------------------------------------------------------------------------------------------
# fmuCheck's rules
# ------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("model", ME_MODELS)
def test_get_derivatives_is_repeatable_and_set_states_round_trip(fmus, model):
    _, md = unpack(fmus[model])
    with continuous_time(fmus[model], moved_inputs(md)) as (fmu, md):
        n = md.numberOfContinuousStates
        x0 = states(fmu, n)
        dx0 = derivatives(fmu, n)
        assert np.array_equal(derivatives(fmu, n), dx0)  # twice in a row
        read(fmu, [v for v in md.modelVariables if v.causality == "output"])
        assert np.array_equal(derivatives(fmu, n), dx0)  # reading outputs changes nothing

        x1 = moved_state(md, x0)
        fmu.setContinuousStates(pointer(x1), n)
        assert np.array_equal(states(fmu, n), x1)  # the states set are the states read, to the bit
        derivatives(fmu, n)  # at another state (ConstantBearingGuidance's integral does not depend on itself)
        fmu.setContinuousStates(pointer(x0), n)
        assert np.array_equal(states(fmu, n), x0)
        assert np.array_equal(derivatives(fmu, n), dx0)  # a function of the state: no memory of x1


@pytest.mark.parametrize("model", ME_MODELS)
def test_the_derivative_variables_are_the_derivatives(fmus, model):
    """der(x) through fmi2GetReal: in Model Exchange fmi2GetDerivatives; in Co-Simulation after a step, the
    derivatives Model Exchange computes at the state that step reached."""
    directory, md = unpack(fmus[model])
    inputs = moved_inputs(md)
    by_name = {v.name: v for v in md.modelVariables}
    der_refs = [d.variable.valueReference for d in md.derivatives]
    n = md.numberOfContinuousStates
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="cs")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([by_name[k].valueReference for k in inputs], list(inputs.values()))
    slave.exitInitializationMode()
    slave.doStep(0.0, 0.5)
    reached = np.array(slave.getReal([d.variable.derivative.valueReference for d in md.derivatives]))
    in_cosimulation = np.array(slave.getReal(der_refs))
    slave.terminate()
    slave.freeInstance()
    with continuous_time(fmus[model], inputs) as (fmu, _):
        assert np.array_equal(np.array(fmu.getReal(der_refs)), derivatives(fmu, n))
        fmu.setTime(0.5)
        fmu.setContinuousStates(pointer(reached), n)
        assert np.array_equal(derivatives(fmu, n), in_cosimulation)
        assert np.array_equal(np.array(fmu.getReal(der_refs)), in_cosimulation)
    assert np.any(in_cosimulation != 0.0), "all derivatives 0: the comparison would prove nothing"


@pytest.mark.parametrize("model", ME_MODELS)
def test_an_output_changes_only_with_the_knowns_it_declares(fmus, model):
    """The ModelStructure is true of the binary: moving one input or one continuous state leaves every output that
    does not list it as a dependency (nor is that state) as it was, to the bit."""
    _, md = unpack(fmus[model])
    outputs = list(md.outputs)
    variables = [u.variable for u in outputs]
    state_variables = [d.variable.derivative for d in md.derivatives]
    with continuous_time(fmus[model], moved_inputs(md)) as (fmu, md):
        n = md.numberOfContinuousStates
        x0 = states(fmu, n)
        before = read(fmu, variables)
        moved = moved_state(md, x0)
        changed_any = False
        for k, state in enumerate(state_variables):
            x = x0.copy()
            x[k] = moved[k]
            fmu.setContinuousStates(pointer(x), n)
            after = read(fmu, variables)
            for u, b, a in zip(outputs, before, after, strict=True):
                if u.variable is not state and state not in u.dependencies:
                    assert a == b, f"{u.variable.name} changed with the state {state.name}, which it does not list"
            changed_any |= bool(np.any(after != before))
        fmu.setContinuousStates(pointer(x0), n)
        for v in (v for v in md.modelVariables if v.causality == "input" and v.type == "Real"):
            value = float(fmu.getReal([v.valueReference])[0])
            high = float(v.max) if v.max is not None else np.inf
            fmu.setReal([v.valueReference], [value + 0.1 if value + 0.1 <= high else value - 0.1])
            after = read(fmu, variables)
            for u, b, a in zip(outputs, before, after, strict=True):
                if v not in u.dependencies:
                    assert a == b, f"{u.variable.name} changed with the input {v.name}, which it does not list"
            changed_any |= bool(np.any(after != before))
            fmu.setReal([v.valueReference], [value])
        assert changed_any, "no output moved: the check would prove nothing"


# ------------------------------------------------------------------------------------------------
# Model Exchange integrated by fmpy against Co-Simulation
# ------------------------------------------------------------------------------------------------

def varied_inputs(md, exp: cross_check.Experiment) -> np.ndarray | None:
    """Every Real input moved off its start value from the start and stepped again at the communication point
    nearest half time (the default experiments hold the inputs at their start values, many of them 0)."""
    first, second = moved_inputs(md, 1.1, 0.01), moved_inputs(md, 0.9, 0.005)
    if not first:
        return None
    half = exp.start + round((exp.stop - exp.start) / exp.step / 2) * exp.step
    rows = [(t, *values.values()) for t, values in ((exp.start, first), (half, first), (half, second),
                                                    (exp.stop, second))]
    return np.array(rows, dtype=[("time", np.float64)] + [(name, np.float64) for name in first])


def experiment(md) -> tuple[cross_check.Experiment, np.ndarray | None]:
    """The default experiment, at fmpy's default communication step, with varied inputs."""
    exp = cross_check.experiment(md)
    return exp, varied_inputs(md, exp)


def on_grid(result: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The rows of a result at the communication points (fmpy adds rows at events)."""
    index = [int(np.flatnonzero(np.isclose(result["time"], t, rtol=0, atol=1e-9))[-1]) for t in times]
    return result[index]


def cvode_error(fmu) -> dict[str, float]:
    """Each state's scaled error of CVODE on the FMU's Model Exchange against its Co-Simulation, over the default
    experiment with varied inputs (FMI 2.0 or 3.0, whichever the FMU is)."""
    _, md = unpack(fmu)
    exp, schedule = experiment(md)
    reference = cosimulation(fmu, md, exp.stop, exp.step, schedule)
    result = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                               stop_time=exp.stop, output_interval=exp.step, input=schedule, output=state_names(md),
                               record_events=False)
    times = reference["time"]
    return scaled_error(on_grid(result, times), on_grid(reference, times), state_names(md))


@pytest.mark.parametrize("model", ME_MODELS)
def test_cvode_on_model_exchange_follows_the_cosimulation_trajectory(fmus, model):
    error = cvode_error(fmus[model])
    assert max(error.values()) < TOLERANCE, error


EULER_HORIZON = 1.0  # s; fmpy's Euler makes a Python round trip per step, so it runs the start of the experiment
EULER_STEP = 2.5e-4  # s, and half of it: 12000 steps a model


@pytest.mark.parametrize("model", ME_MODELS)
def test_forward_euler_on_model_exchange_converges_to_the_cosimulation_trajectory(fmus, model):
    """fmpy's forward Euler at h and h / 2 over the first EULER_HORIZON seconds, the inputs stepped half way: its
    error against Co-Simulation halves with h (first order), and the two runs' Richardson extrapolation
    2 x(h/2) - x(h), which cancels the first-order error, meets the Model Exchange tolerance."""
    _, md = unpack(fmus[model])
    exp = cross_check.Experiment(0.0, EULER_HORIZON, 0.1)
    schedule = varied_inputs(md, exp)
    names = state_names(md)
    reference = cosimulation(fmus[model], md, exp.stop, exp.step, schedule)
    times = reference["time"]
    runs = [on_grid(fmpy.simulate_fmu(str(fmus[model]), fmi_type="ModelExchange", solver="Euler", step_size=h,
                                      output_interval=h, stop_time=exp.stop, input=schedule, output=names,
                                      record_events=False), times) for h in (EULER_STEP, EULER_STEP / 2)]
    coarse, fine = (scaled_error(r, on_grid(reference, times), names) for r in runs)
    extrapolated = on_grid(reference, times).copy()
    for n in names:
        extrapolated[n] = 2 * runs[1][n] - runs[0][n]
    error = scaled_error(extrapolated, on_grid(reference, times), names)
    assert max(error.values()) < TOLERANCE, error
    measurable = [n for n in names if coarse[n] > 1e-9]  # Euler is exact (to round-off) for an integral of held inputs
    for n in measurable:
        assert 1.7 < coarse[n] / fine[n] < 2.3, (n, coarse[n], fine[n])
