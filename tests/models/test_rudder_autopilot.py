"""RudderAutopilot on the ship it is tuned from, the first-order Nomoto model T r_dot + r = K delta: the
closed loop has the poles the gains were placed for, the feed-forward makes the ship follow the reference
model, the integral removes a rudder bias, and the rudder stays within its limit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from vesselfmu.runner import FMU, FMUError

K, T = 0.185, 107.0  # the Mariner's Nomoto constants, the FMU's defaults


def nomoto_loop(fmus, start: dict, *, psi0: float = 0.0, bias: float = 0.0, h: float = 0.02,
                duration: float = 300.0) -> dict[str, np.ndarray]:
    """The autopilot closing the loop around a Nomoto ship stepped exactly under the held rudder (delta + bias),
    ship first (Gauss-Seidel): the autopilot sees the heading at the end of each step."""
    psi, r = psi0, 0.0
    decay = math.exp(-h / T)
    rows = []
    with FMU(fmus["RudderAutopilot"]) as autopilot:
        autopilot.initialize({"psi": psi, "r": r, **start})
        delta, psi_d = autopilot.get(["delta_c", "psi_d"])
        for k in range(int(round(duration / h))):
            steady = K * (delta + bias)
            psi, r = psi + steady * h + (r - steady) * T * (1.0 - decay), steady + (r - steady) * decay
            autopilot.set({"psi": psi, "r": r})
            autopilot.step(h, at=k * h)
            delta, psi_d = autopilot.get(["delta_c", "psi_d"])
            rows.append(((k + 1) * h, psi, r, delta, psi_d))
    return dict(zip(("time", "psi", "r", "delta", "psi_d"), np.array(rows).T, strict=True))


def test_the_closed_loop_has_the_poles_placed_from_the_nomoto_model(fmus):
    """With the reference at rest, the heading error of the Nomoto ship under delta = -Kp e - Kd e_dot - Ki z
    follows [z, e, e_dot]' = A [z, e, e_dot] with the gains of Fossen's pole placement for m = T/K, d = 1/K:
    Kp = m omega^2, Kd = 2 zeta omega m - d, Ki = omega Kp / 10."""
    omega, zeta, e0 = 0.08, 0.9, 0.1
    run = nomoto_loop(fmus, {"omega_n": omega, "zeta": zeta, "psi_ref": 0.0, "delta_max": 1.0}, psi0=e0)
    m, d = T / K, 1.0 / K
    Kp, Kd = m * omega**2, 2 * zeta * omega * m - d
    Ki = omega / 10 * Kp
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-K * Ki / T, -K * Kp / T, -(1.0 + K * Kd) / T]])
    expected = np.array([(expm(A * t) @ [0.0, e0, 0.0])[1] for t in run["time"]])
    assert np.max(np.abs(run["psi"] - expected)) < 2e-3 * e0
    # the characteristic polynomial the rules place: s^3 + 2 zeta omega s^2 + omega^2 s + omega^3 / 10
    assert np.sort_complex(np.linalg.eigvals(A)) == pytest.approx(
        np.sort_complex(np.roots([1.0, 2 * zeta * omega, omega**2, omega**3 / 10])), rel=1e-9)


def test_the_feed_forward_makes_the_nomoto_ship_follow_the_reference_model(fmus):
    run = nomoto_loop(fmus, {"psi_ref": 0.5}, duration=400.0)
    assert np.max(np.abs(run["psi"] - run["psi_d"])) < 2e-3  # rad; without feed-forward it lags by degrees
    assert run["psi"][-1] == pytest.approx(0.5, abs=1e-3)


def test_the_integral_removes_a_rudder_bias(fmus):
    """The Mariner's propeller turns it as 1.1 deg of starboard rudder would."""
    bias = math.radians(1.1)
    run = nomoto_loop(fmus, {"psi_ref": 0.0}, bias=bias, duration=900.0)
    assert abs(run["psi"][-1]) < 1e-4
    assert run["delta"][-1] == pytest.approx(-bias, rel=1e-3)


def test_the_rudder_stays_within_its_limit_and_the_integral_does_not_wind_up(fmus):
    """A 143 deg course change on 10 deg of rudder: saturated most of the way; without the anti-windup the
    integral gathered meanwhile would overshoot the heading by about 55 deg."""
    limit = math.radians(10.0)
    run = nomoto_loop(fmus, {"psi_ref": 2.5, "delta_max": limit}, h=0.05, duration=1000.0)
    assert np.max(np.abs(run["delta"])) == pytest.approx(limit)  # saturated, at the limit and not beyond
    assert np.max(run["psi"]) < 2.5 + math.radians(0.5)
    assert run["psi"][-1] == pytest.approx(2.5, abs=1e-3)


def test_gains_that_would_need_a_negative_derivative_gain_are_refused_by_name(fmus):
    with FMU(fmus["RudderAutopilot"]) as autopilot, pytest.raises(FMUError, match=r"omega_n = 0\.004 .*Kd"):
        autopilot.initialize({"omega_n": 0.004})
