"""Energy properties every model keeps (docs/equations.md, (3.33)-(3.35), (3.39))."""

from __future__ import annotations

import numpy as np
import pytest
import random_vessels
from conftest import PLANAR_MODELS
from reference import ship3dof_reference as reference

from vesselfmu.runner import simulate

STATES = ["x", "y", "psi", "u", "v", "r"]
NO_FORCING = {"tau_u": 0.0, "tau_r": 0.0, "tauE_u": 0.0, "tauE_v": 0.0, "tauE_r": 0.0,
              "current_x": 0.0, "current_y": 0.0}
UNDAMPED = {
    "Ship3DOF": dict.fromkeys(["Xu", "Xuu", "Xuuu", "Yv", "Yvv", "Yrv", "Yr", "Yvr", "Yrr", "Nv", "Nvv", "Nrv",
                               "Nr", "Nvr", "Nrr", "A_Fw", "A_Lw"], 0.0),
    "Ship3DOFSimplified": {"d11": 0.0, "d22": 0.0, "d33": 0.0},
    "Spherical3DOF": {"d_xy": 0.0, "d33": 0.0},
}


def energies(model: str, params: dict, result: np.ndarray) -> np.ndarray:
    return np.array([reference.kinetic_energy(model, params, np.array([row["u"], row["v"], row["r"]]))
                     for row in result])


def dissipative(model: str, params: dict) -> dict:
    """Linear damping whose symmetric part is positive definite, and no destabilising cross terms.

    CyberShip II's own table is not dissipative everywhere (its Yr, Nv make D + D^T indefinite), so
    "energy never increases" is a property of vessels with D(nu) > 0, as (3.35) states.
    """
    if model != "Ship3DOF":
        return params
    p = dict(params)
    p.update(Yr=-0.2, Nv=-0.2, Yrv=0.0, Yvr=0.0, Nvv=0.0, Nrv=0.0, A_Fw=0.0, A_Lw=0.0)
    return p


@pytest.mark.parametrize("model", PLANAR_MODELS)
def test_kinetic_energy_never_increases_without_forcing(fmus, model):
    rng = np.random.default_rng(5)
    params = dissipative(model, random_vessels.parameters(model, rng))
    x0 = random_vessels.initial_state(model, rng)
    x0["r"] = 0.1
    result = simulate(fmus[model], stop_time=60.0, step_size=0.05, start_values={**params, **x0, **NO_FORCING})
    e = energies(model, params, result)
    assert e[0] > 0 and e[-1] < e[0]
    assert np.all(np.diff(e) <= 1e-12 * e[0])


@pytest.mark.parametrize("model", PLANAR_MODELS)
def test_without_damping_kinetic_energy_is_conserved_because_c_is_skew_symmetric(fmus, model):
    """dE/dt = nu^T M nu_dot = -nu^T C(nu) nu, which is zero exactly when C(nu) = -C(nu)^T."""
    rng = np.random.default_rng(6)
    params = {**random_vessels.parameters(model, rng), **UNDAMPED[model]}
    x0 = random_vessels.initial_state(model, rng)
    x0.update(u=0.5 * random_vessels.SPEED_SCALE[model], v=0.2 * random_vessels.SPEED_SCALE[model], r=0.05)
    result = simulate(fmus[model], stop_time=100.0, step_size=0.05,
                      start_values={**params, **x0, **NO_FORCING, "max_step": 0.005})
    e = energies(model, params, result)
    assert np.max(np.abs(e - e[0])) < 1e-9 * e[0]
    # and the motion is not trivial: the velocities were exchanged between the axes
    assert np.ptp(result["v"]) > 1e-3 * random_vessels.SPEED_SCALE[model] or model == "Spherical3DOF"
