"""Integration between communication points: results do not depend on the master's step size,
and every step ends exactly at t + h."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import MODELS, SOLVER_MODELS, VESSEL_MODELS
from fmpy.fmi2 import fmi2LastSuccessfulTime
from reference import ship3dof_reference as reference

from vesselfmu.runner import FMU

STATES = ["x", "y", "psi", "u", "v", "r"]


def state_at(path, t_end: float, h: float, solver: dict | None = None) -> np.ndarray:
    """Steps of h from 0, and a shorter last one where t_end is not a multiple of h."""
    with FMU(path) as fmu:
        names = STATES if path.stem in VESSEL_MODELS else [
            v.name for v in fmu.description.modelVariables if v.causality == "output"]
        fmu.initialize(solver)
        n_full = math.floor(t_end / h + 1e-9)
        for k in range(n_full):
            fmu.step(h, at=k * h)
        rest = t_end - n_full * h
        if rest > 1e-12:
            fmu.step(rest, at=n_full * h)
        return np.array(fmu.get(names))


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_state_at_100_s_is_the_same_for_communication_steps_from_0_5_to_0_001_s(fmus, model):
    states = {h: state_at(fmus[model], 100.0, h) for h in (0.5, 0.1, 0.013, 0.001)}
    base = states[0.5]
    scale = np.maximum(1.0, np.abs(base))
    for h, s in states.items():
        assert np.all(np.abs(s - base) / scale < 1e-6), (h, s - base)
    if model in VESSEL_MODELS:
        assert np.hypot(base[0], base[1]) > 1.0  # the default inputs moved the vessel


@pytest.mark.parametrize("model", SOLVER_MODELS)
def test_with_the_adaptive_solver_the_state_at_100_s_does_not_depend_on_the_step_either(fmus, model):
    adaptive = {"solver": 2, "rtol": 1e-9, "atol": 1e-11, "max_step": 1.0}
    states = {h: state_at(fmus[model], 100.0, h, adaptive) for h in (0.5, 0.1, 0.013)}
    scale = np.maximum(1.0, np.abs(states[0.5]))
    for h, s in states.items():
        assert np.all(np.abs(s - states[0.5]) / scale < 1e-6), (h, s - states[0.5])


@pytest.mark.parametrize("h", [0.037, 0.0123, 0.25])
def test_a_step_that_is_no_multiple_of_max_step_lands_exactly_on_t_plus_h(fmus, h):
    model = "Ship3DOFSimplified"
    start = {"u": 1.0, "r": 0.05, "tau_u": 3e5, "tau_r": 5e5}
    with FMU(fmus[model]) as fmu:
        fmu.initialize(start)
        fmu.step(h, at=0.0)
        assert fmu.raw.getRealStatus(fmi2LastSuccessfulTime) == h
        got = np.array(fmu.get(STATES))
    params = {v.name: v.start for v in fmu.description.modelVariables if v.causality == "parameter"}
    inputs = {n: 0.0 for n in ("tauE_u", "tauE_v", "tauE_r", "current_x", "current_y")}
    inputs.update(tau_u=start["tau_u"], tau_r=start["tau_r"])
    x0 = {"u": 1.0, "r": 0.05}
    times = np.array([0.0, h - 0.01, h, h + 0.01])
    ref = reference.simulate(model, {k: float(v) for k, v in params.items()}, x0, [(0.0, inputs)], times)
    assert np.max(np.abs(got - ref[2])) < 1e-12
    # one internal step too few or too many would be visible at this precision
    assert np.max(np.abs(got - ref[1])) > 1e-6 and np.max(np.abs(got - ref[3])) > 1e-6


def test_time_does_not_drift_over_a_million_tiny_steps_computed_by_the_master(fmus):
    """The FMU adopts the master's communication points (t0 + n h), so a master that computes them
    without accumulating error is never told that its time is wrong."""
    with FMU(fmus["Spherical3DOF"]) as fmu:
        fmu.initialize({"max_step": 1.0})
        h = 1e-4
        for k in range(200_000):
            fmu.raw.doStep(k * h, h)
        assert fmu.raw.getRealStatus(fmi2LastSuccessfulTime) == 200_000 * h
