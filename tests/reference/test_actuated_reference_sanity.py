"""Sanity tests of the full-scale ship references themselves: the closed-form actuators against a
brute-force integration of their differential equations, the force expansions against terms
evaluated by hand, and the Mariner's linear derivatives against the published Nomoto constants."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from vesselfmu.variables import parameter_defaults

from . import mariner_reference
from .actuators import RateLimitedLag, ShaftSpeed


def integrated(rate, start: float, times: np.ndarray) -> np.ndarray:
    """The ODE x_dot = rate(x) by LSODA with a tight tolerance and short steps (kinks included)."""
    sol = solve_ivp(lambda _t, x: [rate(x[0])], (0.0, times[-1]), [start], t_eval=times, rtol=1e-11, atol=1e-13,
                    max_step=0.01, method="LSODA")
    return sol.y[0]


@pytest.mark.parametrize(("start", "command"), [(0.0, 0.3), (0.2, -0.9), (0.1, 0.12), (-0.5, 0.0), (0.0, 2.0)])
def test_the_steering_gear_closed_form_solves_its_equation(start, command):
    gear = RateLimitedLag("delta", "delta_c", time_constant=1.3, rate_max=0.09, limit=0.7)
    position, kinks = gear.motion(start, command)
    times = np.linspace(0.0, 40.0, 401)
    target = min(max(command, -0.7), 0.7)
    expected = integrated(lambda d: min(max((target - d) / 1.3, -0.09), 0.09), start, times)
    assert np.allclose([position(t) for t in times], expected, atol=1e-8)
    assert len(kinks) == (abs(target - start) > 1.3 * 0.09)


@pytest.mark.parametrize(("start", "command"), [(7.3, 16.0), (7.3, 1.0), (7.3, 0.0), (1.0, 7.0), (1.0, 0.5),
                                                (1.884955592153876, 5.0), (3.0, 40.0), (0.0, 5.0), (0.0, 0.0)])
def test_the_shaft_closed_form_solves_its_equation(start, command):
    revolutions, n_low, n_max = 5.65, 2.0 * math.pi * 0.3, 16.755160819145562
    shaft = ShaftSpeed("n", "n_c", revolutions, n_low, n_max)
    position, _ = shaft.motion(start, command)
    target = min(command, n_max)

    def rate(n: float) -> float:
        time_constant = revolutions / (max(n, n_low) / (2.0 * math.pi))
        return (target - n) / time_constant

    times = np.linspace(0.0, 120.0, 241)
    assert np.allclose([position(t) for t in times], integrated(rate, start, times), rtol=1e-8, atol=1e-10)


def test_a_force_expansion_is_read_off_the_coefficient_names():
    params = {"Xuvd": 2.0, "Xrr": -3.0, "Y0": 5.0, "Y0uu": 7.0, "Yvvr": 11.0, "Xudot": 99.0, "Nd": 13.0}
    u, v, r, d = 0.1, 0.2, 0.3, 0.4
    assert mariner_reference.expansion(mariner_reference.expansion_terms(params, "X"), u, v, r, d) == pytest.approx(
        2.0 * u * v * d - 3.0 * r * r)
    assert mariner_reference.expansion(mariner_reference.expansion_terms(params, "Y"), u, v, r, d) == pytest.approx(
        5.0 + 7.0 * u * u + 11.0 * v * v * r)
    assert mariner_reference.expansion(mariner_reference.expansion_terms(params, "N"), u, v, r, d) == pytest.approx(
        13.0 * d)


def test_the_mariners_linear_derivatives_give_the_published_nomoto_constants():
    a, b = mariner_reference.linear_derivatives(parameter_defaults("MarinerShip"))
    nomoto = mariner_reference.nomoto_constants(a, b)
    assert nomoto["K"] == pytest.approx(0.185, abs=5e-4)
    assert (nomoto["T1"], nomoto["T2"], nomoto["T3"]) == pytest.approx((118.0, 7.8, 18.5), abs=0.05)


def test_nomoto_constants_of_a_model_built_from_them():
    """A sway-yaw system whose transfer function is 0.2 (1 + 10 s) / ((1 + 50 s)(1 + 5 s)) by construction."""
    k, t1, t2, t3 = 0.2, 50.0, 5.0, 10.0
    # companion form of r / delta: r'' + (1/t1 + 1/t2) r' + r / (t1 t2) = k / (t1 t2) (delta + t3 delta'),
    # with x = [w, r], w_dot = -r / (t1 t2) + k delta / (t1 t2), r_dot = w - (1/t1 + 1/t2) r + k t3 delta / (t1 t2)
    a = np.array([[0.0, -1.0 / (t1 * t2)], [1.0, -(1.0 / t1 + 1.0 / t2)]])
    b = np.array([k / (t1 * t2), k * t3 / (t1 * t2)])
    nomoto = mariner_reference.nomoto_constants(a, b)
    assert (nomoto["K"], nomoto["T1"], nomoto["T2"], nomoto["T3"]) == pytest.approx((k, t1, t2, t3), rel=1e-12)
