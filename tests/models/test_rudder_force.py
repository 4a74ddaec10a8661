"""RudderForce: Fujii's normal force in the rudder's inflow, its sign convention (a positive rudder
turns the ship to starboard), the fin effect that damps sway and yaw, and its steering gear."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vesselfmu.harness import System
from vesselfmu.runner import FMU, simulate

RUDDER = "RudderForce"
FORCES = ["tauRudder_u", "tauRudder_v", "tauRudder_r", "alpha_R"]


def forces(path, delta: float, u: float, v: float, r: float, **params: float) -> dict[str, float]:
    """The outputs with the rudder held at delta (its order equal to its angle)."""
    with FMU(path) as fmu:
        fmu.initialize({"delta": delta, "delta_c": delta, "u": u, "v": v, "r": r, **params})
        return dict(zip(FORCES, fmu.get(FORCES), strict=True))


WHOLE = {"rudder_in_hull_damping": False}  # a hull whose damping is without the rudder: the whole force


def fujii_normal_force(alpha: float, u_r: float, v_r: float) -> float:
    """F_N of A_R = 0.01 m^2 of aspect ratio 1.5 in sea water (Fujii and Tsuda 1961)."""
    return 0.5 * 1025.0 * 0.01 * (u_r**2 + v_r**2) * 6.13 * 1.5 / (1.5 + 2.25) * math.sin(alpha)


FUJII_RUDDER = {"A_R": 0.01, "Lambda": 1.5, "x_R": -0.5, "rho": 1025.0}


def test_the_force_is_fujiis_normal_force_in_the_inflow_at_the_rudder(fmus):
    """A_R = 0.01 m^2 of aspect ratio 1.5 at x_R = -0.5 m in sea water, held at 15 deg, the ship at
    u = 0.8 m/s, v = 0.05 m/s, r = 0.2 rad/s: the inflow at the rudder has v_R = 0.05 - 0.5 * 0.2."""
    delta = math.radians(15.0)
    got = forces(fmus[RUDDER], delta, 0.8, 0.05, 0.2, **FUJII_RUDDER, **WHOLE)
    v_r = 0.05 - 0.5 * 0.2
    alpha = delta + math.atan2(v_r, 0.8)
    normal = fujii_normal_force(alpha, 0.8, v_r)
    assert got["alpha_R"] == pytest.approx(alpha, rel=1e-14)
    assert got["tauRudder_u"] == pytest.approx(-normal * math.sin(delta), rel=1e-13)
    assert got["tauRudder_v"] == pytest.approx(-normal * math.cos(delta), rel=1e-13)
    assert got["tauRudder_r"] == pytest.approx(0.5 * normal * math.cos(delta), rel=1e-13)


def test_on_a_hull_whose_damping_holds_the_rudder_only_the_part_due_to_its_angle_acts(fmus):
    """By default the vessel's identified damping already holds the rudder at zero angle (CyberShip
    II's was identified with its rudders on): the FMU applies its force less the force at delta = 0,
    the fin force F_N(beta_R) of the drift angle beta_R = atan2(v_R, u_R) at the rudder, which acts
    in sway alone. Amidships it adds nothing, however the ship moves."""
    delta = math.radians(15.0)
    got = forces(fmus[RUDDER], delta, 0.8, 0.05, 0.2, **FUJII_RUDDER)
    v_r = 0.05 - 0.5 * 0.2
    beta = math.atan2(v_r, 0.8)
    normal, fin = fujii_normal_force(delta + beta, 0.8, v_r), fujii_normal_force(beta, 0.8, v_r)
    assert got["alpha_R"] == pytest.approx(delta + beta, rel=1e-14)
    assert got["tauRudder_u"] == pytest.approx(-normal * math.sin(delta), rel=1e-13)
    assert got["tauRudder_v"] == pytest.approx(-normal * math.cos(delta) + fin, rel=1e-13)
    assert got["tauRudder_r"] == pytest.approx(-0.5 * got["tauRudder_v"], rel=1e-13)
    for motion in ((0.6, 0.05, 0.0), (0.6, 0.0, 0.1), (0.6, -0.1, 0.3)):
        assert {k: v for k, v in forces(fmus[RUDDER], 0.0, *motion).items() if k != "alpha_R"} == {
            "tauRudder_u": 0.0, "tauRudder_v": 0.0, "tauRudder_r": 0.0}, motion


def test_going_astern_the_angle_of_attack_is_wrapped_and_the_force_is_that_of_the_flow_from_aft(fmus):
    """The water comes from astern: beta_R = atan2(v_R, u_R) is near pi, and delta + beta_R is given in
    (-pi, pi], here 3.342 - 2 pi. F_N follows sin(alpha_R), which the wrapping leaves alone."""
    delta, u, v = 0.3, -0.5, 0.05
    got = forces(fmus[RUDDER], delta, u, v, 0.0, **FUJII_RUDDER, **WHOLE)
    alpha = delta + math.atan2(v, u)
    assert alpha > math.pi
    assert got["alpha_R"] == pytest.approx(alpha - 2.0 * math.pi, rel=1e-14)
    assert got["tauRudder_v"] == pytest.approx(-fujii_normal_force(alpha, u, v) * math.cos(delta), rel=1e-13)


@pytest.mark.parametrize("params", [{}, WHOLE], ids=["angle part", "whole force"])
def test_a_positive_rudder_pushes_the_stern_to_port_and_the_force_is_mirror_symmetric(fmus, params):
    starboard = forces(fmus[RUDDER], 0.3, 0.6, 0.02, 0.05, **params)
    port = forces(fmus[RUDDER], -0.3, 0.6, -0.02, -0.05, **params)
    assert starboard["tauRudder_v"] < 0.0 < starboard["tauRudder_r"]
    assert starboard["tauRudder_u"] < 0.0  # drag
    assert port["tauRudder_u"] == pytest.approx(starboard["tauRudder_u"], rel=1e-14)
    for name in ("tauRudder_v", "tauRudder_r", "alpha_R"):
        assert port[name] == pytest.approx(-starboard[name], rel=1e-14)


def test_amidships_the_whole_rudder_resists_sway_and_yaw_like_a_fin(fmus):
    swaying = forces(fmus[RUDDER], 0.0, 0.6, 0.05, 0.0, **WHOLE)
    yawing = forces(fmus[RUDDER], 0.0, 0.6, 0.0, 0.1, **WHOLE)
    assert swaying["tauRudder_v"] < 0.0  # against the sway
    assert yawing["tauRudder_r"] < 0.0  # against the yaw: the stern swings to port, the rudder pushes back
    assert forces(fmus[RUDDER], 0.0, 0.6, 0.0, 0.0, **WHOLE) == {name: 0.0 for name in FORCES}


def test_an_unconnected_rudder_stays_amidships_and_exerts_no_force(fmus):
    result = simulate(fmus[RUDDER], stop_time=2.0, step_size=0.1, outputs=["delta", *FORCES])
    for name in ("delta", *FORCES):
        assert np.all(result[name] == 0.0), name


def test_the_steering_gear_turns_at_its_rate_then_closes_in_with_its_lag(fmus):
    """Ordered 20 deg: 20 deg/s until 0.12 s x 20 deg/s = 2.4 deg short (at 0.88 s), then the 0.12 s lag."""
    result = simulate(fmus[RUDDER], stop_time=2.0, step_size=0.01, start_values={"delta_c": math.radians(20.0)},
                      outputs=["delta"])
    delta = np.degrees(result["delta"])
    assert delta[44] == pytest.approx(8.8, abs=1e-9)
    assert delta[88] == pytest.approx(17.6, abs=1e-9)
    assert delta[100] == pytest.approx(20.0 - 2.4 * math.exp(-0.12 / 0.12), abs=1e-6)  # RK4 at max_step = T / 12
    hard_over = simulate(fmus[RUDDER], stop_time=5.0, step_size=0.1, start_values={"delta_c": math.radians(60.0)},
                         outputs=["delta"])
    assert math.degrees(hard_over["delta"][-1]) == pytest.approx(35.0, abs=1e-9)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_positive_order_turns_cybership_ii_to_starboard(fmus, side):
    with System(step_size=0.05) as pair:
        pair.add("ship", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": 0.0, "u": 0.5})
        pair.add("rudder", fmus[RUDDER], start_values={"delta_c": side * math.radians(10.0)})
        pair.connect_by_name("ship", "rudder")
        for dof in "uvr":
            pair.connect(f"rudder.tauRudder_{dof}", f"ship.tauE_{dof}")
        result = pair.run(10.0, record=["ship.psi", "ship.r"])
    assert side * result["ship.psi"][-1] > math.radians(10.0)
    assert np.all(side * result["ship.r"][5:] > 0.0)
