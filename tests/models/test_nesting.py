"""The models nest (docs/equations.md): given matching parameters, nested FMUs fly the same path."""

from __future__ import annotations

import numpy as np
import pytest
import random_vessels

from vesselfmu.runner import simulate

STATES = ["x", "y", "psi", "u", "v", "r"]
STOP, STEP = 120.0, 0.05


def trajectory(path, start_values, schedule) -> np.ndarray:
    result = simulate(path, stop_time=STOP, step_size=STEP, start_values=start_values, inputs=schedule,
                      outputs=STATES)
    return np.column_stack([result[n] for n in STATES])


def planar_schedule(model: str, seed: int) -> list:
    rng = np.random.default_rng(seed)
    schedule = random_vessels.input_schedule(model, rng, STOP, STEP)
    return [(t, {k: v for k, v in values.items() if not k.startswith("wind")}) for t, values in schedule]


@pytest.mark.parametrize("seed", [11, 12])
def test_spherical3dof_is_ship3dof_simplified_with_equal_surge_and_sway(fmus, seed):
    rng = np.random.default_rng(seed)
    sphere = random_vessels.parameters("Spherical3DOF", rng)
    x0 = random_vessels.initial_state("Spherical3DOF", rng)
    simplified = {"m11": sphere["m_xy"], "m22": sphere["m_xy"], "m33": sphere["m33"],
                  "d11": sphere["d_xy"], "d22": sphere["d_xy"], "d33": sphere["d33"]}
    schedule = planar_schedule("Spherical3DOF", seed)
    a = trajectory(fmus["Spherical3DOF"], {**sphere, **x0}, schedule)
    b = trajectory(fmus["Ship3DOFSimplified"], {**simplified, **x0}, schedule)
    assert np.max(np.abs(a - b)) < 1e-9 * max(1.0, np.max(np.abs(a)))
    assert np.ptp(a[:, 0]) > 0.5  # it moved


@pytest.mark.parametrize("seed", [21, 22])
def test_ship3dof_simplified_is_ship3dof_without_off_diagonal_and_nonlinear_terms(fmus, seed):
    rng = np.random.default_rng(seed)
    m, Iz = rng.uniform(15, 40), rng.uniform(1, 3)
    Xudot, Yvdot, Nrdot = -rng.uniform(1, 5), -rng.uniform(5, 20), -rng.uniform(0.5, 2)
    Xu, Yv, Nr = -rng.uniform(0.5, 2), -rng.uniform(0.5, 2), -rng.uniform(0.5, 3)
    zero = ["xg", "Yrdot", "Xuu", "Xuuu", "Yvv", "Yrv", "Yr", "Yvr", "Yrr", "Nv", "Nvv", "Nrv", "Nvr", "Nrr",
            "A_Fw", "A_Lw"]  # no windage area: no air drag either
    ship = {"m": m, "Iz": Iz, "Xudot": Xudot, "Yvdot": Yvdot, "Nrdot": Nrdot, "Xu": Xu, "Yv": Yv, "Nr": Nr,
            **dict.fromkeys(zero, 0.0)}
    simplified = {"m11": m - Xudot, "m22": m - Yvdot, "m33": Iz - Nrdot, "d11": -Xu, "d22": -Yv, "d33": -Nr}
    x0 = random_vessels.initial_state("Ship3DOF", rng)
    schedule = planar_schedule("Ship3DOF", seed)
    a = trajectory(fmus["Ship3DOF"], {**ship, **x0}, schedule)
    b = trajectory(fmus["Ship3DOFSimplified"], {**simplified, **x0}, schedule)
    assert np.max(np.abs(a - b)) < 1e-9 * max(1.0, np.max(np.abs(a)))
    assert np.ptp(a[:, 2]) > 0.1  # it turned
