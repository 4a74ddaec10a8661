"""The wind coefficients are smooth curves through their tables, so that the fixed-step RK4 keeps its
fourth order in a wind."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselfmu.runner import FMU
from vesselfmu.variables import parameter_defaults
from vesselfmu.wind_coefficients import TABLE_ANGLES_DEG, coefficient_curve

STATES = ["x", "y", "psi", "u", "v", "r"]
WIND = {"wind_speed": 2.0, "wind_direction": 1.0}
# |v| v and its kin have kinks of their own where a velocity changes sign, which this run's sway
# velocity does; without them the wind tables are the only thing in the model that could be rough.
MODULUS_DAMPING = ["Xuu", "Yvv", "Yrv", "Yvr", "Yrr", "Nvv", "Nrv", "Nvr", "Nrr"]


def turning_in_wind(path, max_step: float) -> np.ndarray:
    """CyberShip II turning for 60 s in a steady wind (its heading goes round most of a circle), the
    state after each 1 s communication step."""
    start = {"tau_u": 2.0, "tau_r": 0.1, "u": 0.3, "max_step": max_step, **WIND,
             **{name: 0.0 for name in MODULUS_DAMPING}}
    with FMU(path) as fmu:
        fmu.initialize(start)
        states = []
        for k in range(60):
            fmu.step(1.0, at=float(k))
            states.append(fmu.get(STATES))
    return np.array(states)


def test_with_wind_rk4s_error_falls_at_fourth_order_as_max_step_halves(fmus):
    max_steps = [0.2, 0.1, 0.05, 0.025, 0.0125]
    runs = [turning_in_wind(fmus["Ship3DOF"], h) for h in max_steps]
    # Richardson: if the error is C h^p, the difference of the runs at h and h/2 is C (1 - 2^-p) h^p,
    # so successive differences fall by 2^p.
    differences = np.array([np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)))
                            for a, b in zip(runs[:-1], runs[1:], strict=True)])
    orders = np.log2(differences[:-1] / differences[1:])
    assert np.all(np.abs(orders - 4.0) < 0.25), (orders, differences)
    # The relative wind went round: gamma_rw crossed most of the 36 table intervals of the full circle.
    psi, u, v = runs[-1][:, 2], runs[-1][:, 3], runs[-1][:, 4]
    u_rw = u - WIND["wind_speed"] * np.cos(WIND["wind_direction"] - psi)
    v_rw = v - WIND["wind_speed"] * np.sin(WIND["wind_direction"] - psi)
    intervals = np.unique(np.floor(-np.arctan2(v_rw, u_rw) / math.radians(10.0)))
    assert len(intervals) >= 30, intervals


def test_the_python_curve_meets_every_table_value_and_keeps_the_symmetries():
    table = np.array([parameter_defaults("Ship3DOF")[f"wind_CN[{k}]"] for k in range(1, 20)])
    for odd in (False, True):
        curve = coefficient_curve(table, odd)
        nodes = np.radians(TABLE_ANGLES_DEG)
        np.testing.assert_allclose(curve(nodes), table, rtol=0, atol=1e-15)
        np.testing.assert_allclose(curve(-nodes), -table if odd else table, rtol=0, atol=1e-15)
        gamma = np.linspace(-math.pi, math.pi, 721)
        np.testing.assert_allclose(curve(-gamma), -curve(gamma) if odd else curve(gamma), rtol=0, atol=1e-15)
        for derivative in (1, 2):  # smooth where the mirror image joins the table, and where the circle closes
            d = curve.derivative(derivative)
            np.testing.assert_allclose(d(np.array([-1e-12, math.pi - 1e-12])), d(np.array([1e-12, -math.pi + 1e-12])),
                                       rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="an odd coefficient must be 0 at 0 and 180 deg"):
        coefficient_curve(table + 0.1, True)
