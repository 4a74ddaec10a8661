"""Each FMU agrees with an independent numpy/scipy implementation of docs/equations.md (tests/reference/).

The reference shares no code with the C: it is written again from docs/equations.md as matrices and
integrated by scipy's DOP853 at rtol = atol = 1e-12, restarted at every input switch (the same
zero-order hold the FMU sees). Random vessels, initial states and inputs, several seeds.
"""

from __future__ import annotations

import numpy as np
import pytest
import random_vessels
from conftest import PLANAR_MODELS
from reference import ship3dof_reference as reference

from vesselfmu.runner import simulate

STOP_TIME = 300.0
STEP_SIZE = 0.05
TOLERANCE = 1e-6


def state_scaled_error(fmu: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Largest deviation of each state over time, relative to that state's range (at least 1)."""
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=0))
    return np.max(np.abs(fmu - ref), axis=0) / scale


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("model", PLANAR_MODELS)
def test_fmu_matches_independent_reference_over_300_s_of_random_inputs(fmus, model, seed):
    rng = np.random.default_rng(1000 * seed + PLANAR_MODELS.index(model))
    params = random_vessels.parameters(model, rng)
    x0 = random_vessels.initial_state(model, rng)
    schedule = random_vessels.input_schedule(model, rng, STOP_TIME, STEP_SIZE)
    names = reference.STATE_NAMES[model]

    result = simulate(fmus[model], stop_time=STOP_TIME, step_size=STEP_SIZE, start_values={**params, **x0},
                      inputs=schedule, outputs=names)
    fmu_states = np.column_stack([result[n] for n in names])

    inputs = [(t, {**schedule[0][1], **values}) for t, values in schedule]
    expected = reference.simulate(model, params, x0, inputs, result["time"])

    error = state_scaled_error(fmu_states, expected)
    assert np.all(error < TOLERANCE), dict(zip(names, error, strict=True))
    # The scenario is not trivial: the vessel moved and turned.
    assert np.ptp(expected[:, 0]) + np.ptp(expected[:, 1]) > 1.0


@pytest.mark.parametrize("model", PLANAR_MODELS)
def test_speed_and_course_outputs_match_the_reference(fmus, model):
    rng = np.random.default_rng(7)
    params = random_vessels.parameters(model, rng)
    x0 = random_vessels.initial_state(model, rng)
    schedule = random_vessels.input_schedule(model, rng, 60.0, STEP_SIZE)
    result = simulate(fmus[model], stop_time=60.0, step_size=STEP_SIZE, start_values={**params, **x0},
                      inputs=schedule, outputs=[*reference.STATE_NAMES[model], "sog", "cog"])
    for row in result[:: 50]:
        state = np.array([row[n] for n in reference.STATE_NAMES[model]])
        out = reference.outputs(model, state, params, schedule[0][1])
        assert row["sog"] == pytest.approx(out["sog"], rel=1e-12, abs=1e-15)
        assert np.cos(row["cog"] - out["cog"]) == pytest.approx(1.0, abs=1e-12)


ADAPTIVE = {"solver": 2, "rtol": 1e-10, "atol": 1e-12, "max_step": 1.0}


@pytest.mark.parametrize("model", PLANAR_MODELS)
def test_the_adaptive_solver_matches_the_reference_ten_times_closer(fmus, model):
    """Dormand-Prince 5(4) at rtol 1e-10 against the same reference: within 1e-7, ten times inside the
    tolerance the fixed-step RK4 is held to, with steps up to 1 s (20 communication steps)."""
    # the scenario of seed 1 above; some random CyberShip-like draws are directionally unstable
    # enough that any two integrators part ways, which says nothing about either
    rng = np.random.default_rng(1000 + PLANAR_MODELS.index(model))
    params = random_vessels.parameters(model, rng)
    x0 = random_vessels.initial_state(model, rng)
    schedule = random_vessels.input_schedule(model, rng, STOP_TIME, STEP_SIZE)
    names = reference.STATE_NAMES[model]
    result = simulate(fmus[model], stop_time=STOP_TIME, step_size=STEP_SIZE,
                      start_values={**params, **x0, **ADAPTIVE}, inputs=schedule, outputs=names)
    inputs = [(t, {**schedule[0][1], **values}) for t, values in schedule]
    expected = reference.simulate(model, params, x0, inputs, result["time"])
    error = state_scaled_error(np.column_stack([result[n] for n in names]), expected)
    assert np.all(error < TOLERANCE / 10), dict(zip(names, error, strict=True))
