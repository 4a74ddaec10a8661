"""Behaviour published for the default vessels (docs/default-vessels.md)."""

from __future__ import annotations

import numpy as np
import pytest

from vesselfmu.runner import simulate

STILL = {"tau_r": 0.0, "tauE_u": 0.0, "tauE_v": 0.0, "tauE_r": 0.0, "current_x": 0.0, "current_y": 0.0}
# The published figures are hydrodynamic: without windage there is no air drag from the ship's own speed.
NO_WINDAGE = {"A_Fw": 0.0, "A_Lw": 0.0}


def test_do_monohull_steady_surge_is_thrust_over_linear_damping(fmus):
    tau_u, d11 = 1e5, 2.15e4
    result = simulate(fmus["Ship3DOFSimplified"], stop_time=100.0, step_size=0.1,
                      start_values={**STILL, "tau_u": tau_u})
    assert result["u"][-1] == pytest.approx(tau_u / d11, rel=1e-6)
    assert result["v"][-1] == 0.0 and result["r"][-1] == 0.0


def test_do_monohull_surge_time_constant_is_m11_over_d11(fmus):
    """A first-order lag: after one time constant (5.581 s) the speed has reached 1 - 1/e of its final value."""
    T = 1.2e5 / 2.15e4
    result = simulate(fmus["Ship3DOFSimplified"], stop_time=T, step_size=T / 100,
                      start_values={**STILL, "tau_u": 1e5}, outputs=["u"])
    assert result["u"][-1] / (1e5 / 2.15e4) == pytest.approx(1 - np.exp(-1), rel=1e-9)
    assert T == pytest.approx(5.581, abs=1e-3)


def test_cybership_ii_steady_surge_solves_its_cubic_damping_polynomial(fmus):
    tau_u = 2.0
    roots = np.roots([5.86643, 1.32742, 0.72253, -tau_u])
    u_steady = float(roots[np.isreal(roots)].real.max())
    result = simulate(fmus["Ship3DOF"], stop_time=200.0, step_size=0.05,
                      start_values={**STILL, **NO_WINDAGE, "tau_u": tau_u})
    assert result["u"][-1] == pytest.approx(u_steady, rel=1e-6)
    assert 0.3 < u_steady < 0.6  # the slow, heavily damped surge of a 1:70 model


def test_cybership_ii_without_the_cubic_term_is_the_seed_model_and_goes_faster(fmus):
    tau_u = 2.0
    roots = np.roots([1.32742, 0.72253, -tau_u])
    u_seed = float(roots[roots > 0][0])
    result = simulate(fmus["Ship3DOF"], stop_time=200.0, step_size=0.05,
                      start_values={**STILL, **NO_WINDAGE, "tau_u": tau_u, "Xuuu": 0.0})
    assert result["u"][-1] == pytest.approx(u_seed, rel=1e-6)


def test_air_drag_from_the_ships_own_speed_slows_cybership_ii_a_little(fmus):
    with_air = simulate(fmus["Ship3DOF"], stop_time=200.0, step_size=0.05, start_values={**STILL, "tau_u": 2.0})
    without = simulate(fmus["Ship3DOF"], stop_time=200.0, step_size=0.05,
                       start_values={**STILL, **NO_WINDAGE, "tau_u": 2.0})
    # a head wind of the ship's own speed: C_X(0) = -0.55 on the frontal area
    drag = 0.5 * 1.225 * without["u"][-1] ** 2 * 0.55 * 0.05
    slope = 0.72253 + 2 * 1.32742 * without["u"][-1] + 3 * 5.86643 * without["u"][-1] ** 2
    assert without["u"][-1] - with_air["u"][-1] == pytest.approx(drag / slope, rel=0.01)


def test_a_ship_without_thrust_in_a_steady_current_drifts_with_the_current(fmus):
    current = {"current_x": 0.1, "current_y": -0.05}
    for model in ("Ship3DOF", "Ship3DOFSimplified", "Spherical3DOF"):
        windage = NO_WINDAGE if model == "Ship3DOF" else {}  # still air would hold it back
        result = simulate(fmus[model], stop_time=600.0, step_size=0.1,
                          start_values={**STILL, **windage, "tau_u": 0.0, **current})
        x_dot = np.gradient(result["x"], result["time"])[-100:]
        y_dot = np.gradient(result["y"], result["time"])[-100:]
        assert np.allclose(x_dot, 0.1, atol=1e-4), model
        assert np.allclose(y_dot, -0.05, atol=1e-4), model


@pytest.mark.parametrize("model", ["Vehicle6DOF", "Vehicle5DOF"])
def test_remus_100_cruises_at_1_54_m_s_on_its_1500_rpm_thrust(fmus, model):
    """Prestero (2001): 3.86 N of propeller thrust against X|u|u = -1.62 kg/m gives sqrt(3.86/1.62) m/s;
    the 5-DOF model's linear d11 is chosen to give the same speed."""
    result = simulate(fmus[model], stop_time=200.0, step_size=0.1, start_values={"tau_u": 3.86}, outputs=["u", "v"])
    assert result["u"][-1] == pytest.approx(np.sqrt(3.86 / 1.62), rel=2e-3)
    assert result["v"][-1] == 0.0
