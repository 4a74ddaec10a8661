"""The 6-DOF and 5-DOF FMUs agree with an independent numpy/scipy implementation of docs/equations.md.

The reference (tests/reference/vehicle6dof_reference.py) integrates Euler angles with J2 of (3.4),
as the chapter writes the model; the FMUs integrate a unit quaternion. Agreement of the Euler-angle
outputs over 300 s of random vehicles, states and inputs checks both the physics and the attitude.
"""

from __future__ import annotations

import numpy as np
import pytest
import random_vessels
from conftest import SPATIAL_MODELS
from reference import vehicle6dof_reference as reference

from vesselfmu.runner import FMU, simulate

STOP_TIME = 300.0
STEP_SIZE = 0.05
MAX_STEP = 0.005  # roll of a small AUV with hydrostatic stiffness oscillates at ~5 rad/s: RK4 needs the finer step
TOLERANCE = 1e-6
ANGLES = {"phi", "theta", "psi"}


def input_names(path) -> list[str]:
    with FMU(path) as fmu:
        return [v.name for v in fmu.description.modelVariables if v.causality == "input"]


def compare(model: str, fmu_result: np.ndarray, expected: np.ndarray) -> dict[str, float]:
    """Largest state-scaled deviation of each state; angles compared modulo 2 pi."""
    errors = {}
    for k, name in enumerate(reference.STATE_NAMES[model]):
        diff = fmu_result[name] - expected[:, k]
        if name in ANGLES:
            diff = np.angle(np.exp(1j * diff))
        scale = max(1.0, float(np.max(np.abs(expected[:, k]))))
        errors[name] = float(np.max(np.abs(diff)) / scale)
    return errors


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("model", SPATIAL_MODELS)
def test_fmu_matches_independent_reference_over_300_s_of_random_inputs(fmus, model, seed):
    rng = np.random.default_rng(2000 * seed + SPATIAL_MODELS.index(model))
    params = random_vessels.spatial_parameters(model, rng)
    x0 = random_vessels.spatial_initial_state(model, rng)
    names = input_names(fmus[model])
    schedule = random_vessels.spatial_input_schedule(model, rng, STOP_TIME, STEP_SIZE, names)

    result = simulate(fmus[model], stop_time=STOP_TIME, step_size=STEP_SIZE,
                      start_values={**params, **x0, "max_step": MAX_STEP}, inputs=schedule,
                      outputs=reference.STATE_NAMES[model])
    # rtol 1e-10 leaves the reference 1e4 times inside the tolerance, at half the cost of 1e-12
    expected = reference.simulate(model, params, x0, schedule, result["time"], rtol=1e-10, atol=1e-10)

    errors = compare(model, result, expected)
    assert max(errors.values()) < TOLERANCE, errors
    assert np.ptp(expected[:, 0]) + np.ptp(expected[:, 1]) > 1.0  # it went somewhere
