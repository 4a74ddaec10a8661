"""The full-scale, rudder-driven ships: each FMU agrees with an independent numpy/scipy reference
(tests/reference/) over random rudder sequences, and reproduces its vessel's published behaviour.

The references share no code with the C. They follow the rate limit of the steering gear exactly
(its closed form, the integration split at the kink), so the agreement also bounds what the FMU's
fixed-step Runge-Kutta loses where the rate limit takes over or lets go.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import container_reference, mariner_reference
from scipy.optimize import brentq

from vesselfmu.runner import FMU, FMUError, simulate
from vesselfmu.variables import parameter_defaults

TOLERANCE = 1e-6
MARINER, CONTAINER = "MarinerShip", "ContainerShip"
REFERENCES = {MARINER: mariner_reference, CONTAINER: container_reference}


def state_scaled_error(fmu: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Largest deviation of each state over time, relative to that state's range (at least 1)."""
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=0))
    return np.max(np.abs(fmu - ref), axis=0) / scale


def held_commands(rng: np.random.Generator, stop_time: float, step_size: float, draw: dict,
                  mean_hold: float) -> list[tuple[float, dict[str, float]]]:
    """Commands held for random times (whole communication steps): draw[name]() gives a new value."""
    schedule, t = [], 0.0
    while t < stop_time:
        schedule.append((t, {name: float(value()) for name, value in draw.items()}))
        t += step_size * max(1, round(rng.exponential(mean_hold) / step_size))
    return schedule


def run_against_reference(path, reference, params: dict, x0: dict, schedule, stop_time: float, step_size: float,
                          solver: dict | None = None) -> np.ndarray:
    names = reference.STATE_NAMES
    result = simulate(path, stop_time=stop_time, step_size=step_size, start_values={**params, **x0, **(solver or {})},
                      inputs=schedule, outputs=names)
    expected = reference.simulate(params, x0, schedule, result["time"])
    return state_scaled_error(np.column_stack([result[n] for n in names]), expected)


def one_step_jacobian(path, start: dict, perturbations: dict[str, float], rates_of: list[str],
                      hold: dict[str, str], h: float = 1e-3) -> np.ndarray:
    """d(rates of `rates_of`)/d(perturbed states) of an FMU at `start`, column by column, by central
    differences of the state after one Runge-Kutta step of h from start +- eps:
    (x+(h) - x-(h) - 2 eps e) / (2 eps h) = df/dx + O(h). An actuator state in `hold` gets its command
    moved with it (hold = {"delta": "delta_c"}), so that it stays where it is put."""
    columns = []
    for name, eps in perturbations.items():
        ends = []
        for sign in (1.0, -1.0):
            value = start.get(name, 0.0) + sign * eps
            moved = {name: value, **({hold[name]: value} if name in hold else {})}
            with FMU(path) as fmu:
                fmu.initialize({**start, **moved, "max_step": h})
                fmu.step(h, at=0.0)
                ends.append(np.array(fmu.get(rates_of)))
        columns.append((ends[0] - ends[1] - 2.0 * eps * (np.array(rates_of) == name)) / (2.0 * eps * h))
    return np.column_stack(columns)


# ---- MarinerShip ----


def mariner_schedule(rng: np.random.Generator, stop_time: float, step_size: float):
    """Rudder orders from hard over to small corrections, beyond the 40 deg limit too, with steady
    external loads and a current that change now and then."""
    return held_commands(rng, stop_time, step_size, {
        "delta_c": lambda: rng.choice([-1.0, 1.0]) * math.radians(rng.choice([2.0, 10.0, 20.0, 35.0, 45.0])),
        "tauE_u": lambda: rng.normal(0.0, 2e5), "tauE_v": lambda: rng.normal(0.0, 1e5),
        "tauE_r": lambda: rng.normal(0.0, 1e7), "current_x": lambda: rng.normal(0.0, 0.5),
        "current_y": lambda: rng.normal(0.0, 0.5)}, mean_hold=40.0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_mariner_matches_the_reference_over_random_rudder_sequences(fmus, seed):
    rng = np.random.default_rng(seed)
    params = parameter_defaults(MARINER)
    x0 = {"psi": float(rng.uniform(-3, 3)), "u": float(rng.uniform(-1, 0.5)), "v": float(rng.uniform(-0.3, 0.3)),
          "r": float(rng.uniform(-0.005, 0.005)), "delta": float(rng.uniform(-0.3, 0.3))}
    schedule = mariner_schedule(rng, 900.0, 0.5)
    error = run_against_reference(fmus[MARINER], mariner_reference, params, x0, schedule, 900.0, 0.5)
    assert np.all(error < TOLERANCE), dict(zip(mariner_reference.STATE_NAMES, error, strict=True))


def test_every_mariner_coefficient_acts_where_the_table_puts_it(fmus):
    """Each coefficient drawn anew (factors 0.5 to 1.5, signs kept): the reference reads the terms off
    the coefficients' names, so a coefficient wired to the wrong term in the C shows here."""
    rng = np.random.default_rng(11)
    params = {name: value * float(rng.uniform(0.5, 1.5)) if name[0] in "XYN" else value
              for name, value in parameter_defaults(MARINER).items()}
    params.update(T_delta=1.7, delta_rate_max=math.radians(3.0), delta_max=math.radians(30.0), L=150.0, U0=6.0)
    schedule = mariner_schedule(rng, 600.0, 0.5)
    error = run_against_reference(fmus[MARINER], mariner_reference, params, {"v": 0.2, "r": -0.002}, schedule,
                                  600.0, 0.5)
    assert np.all(error < TOLERANCE), dict(zip(mariner_reference.STATE_NAMES, error, strict=True))


def test_the_adaptive_solver_follows_the_rudder_kinks_closer_still(fmus):
    rng = np.random.default_rng(4)
    schedule = mariner_schedule(rng, 600.0, 0.5)
    adaptive = {"solver": 2, "rtol": 1e-10, "atol": 1e-12, "max_step": 1.0}
    error = run_against_reference(fmus[MARINER], mariner_reference, parameter_defaults(MARINER), {}, schedule,
                                  600.0, 0.5, adaptive)
    assert np.all(error < TOLERANCE / 10), dict(zip(mariner_reference.STATE_NAMES, error, strict=True))


@pytest.mark.parametrize("model", [MARINER, CONTAINER])
def test_rudder_orders_leave_the_state_independent_of_the_communication_step(fmus, model):
    """Orders every 13 s that start and stop the gear's rate limit: whatever the master's step, the
    substeps cross the kinks differently but each within max_step, so the state after 52 s agrees to
    1e-6 (state-scaled) for steps from 0.5 s to 0.001 s."""
    orders = [(13.0 * k, {"delta_c": math.radians(a)}) for k, a in enumerate((20.0, -35.0, 10.0, 3.0))]
    names = REFERENCES[model].STATE_NAMES
    finals = {}
    for h in (0.5, 0.1, 0.013, 0.001):
        result = simulate(fmus[model], stop_time=52.0, step_size=h, inputs=orders, outputs=names)
        finals[h] = np.array([result[n][-1] for n in names])
    scale = np.maximum(1.0, np.abs(finals[0.5]))
    for h, final in finals.items():
        assert np.all(np.abs(final - finals[0.5]) / scale < TOLERANCE), (h, dict(zip(names, final - finals[0.5],
                                                                                     strict=True)))


def test_the_mariners_linear_nomoto_constants_are_the_published_ones(fmus):
    """From the FMU itself: its sway-yaw Jacobian at U0 by central differences, with the rudder held
    (delta_c = delta), gives K = 0.185 1/s, T1 = 118 s, T2 = 7.8 s, T3 = 18.5 s, T = 107 s."""
    jacobian = one_step_jacobian(fmus[MARINER], {}, {"v": 1e-3, "r": 1e-6, "delta": 1e-4}, ["v", "r"],
                                 hold={"delta": "delta_c"})
    a, b = jacobian[:, :2], jacobian[:, 2]
    nomoto = mariner_reference.nomoto_constants(a, b)
    assert nomoto["K"] == pytest.approx(0.185, abs=0.0005)
    assert nomoto["T1"] == pytest.approx(118.0, abs=0.5)
    assert nomoto["T2"] == pytest.approx(7.8, abs=0.05)
    assert nomoto["T3"] == pytest.approx(18.5, abs=0.05)
    assert nomoto["T"] == pytest.approx(107.0, abs=0.5)


def test_with_the_rudder_amidships_the_propeller_turns_the_mariner_about_8_deg_to_starboard_in_100_s(fmus):
    result = simulate(fmus[MARINER], stop_time=100.0, step_size=0.5, outputs=["psi", "r"])
    assert math.degrees(result["psi"][-1]) == pytest.approx(8.0, abs=0.5)
    assert np.all(result["r"][1:] > 0.0)


def mariner_final_yaw_rate(path, delta_c: float) -> float:
    """Yaw rate after 2000 s with the rudder held at delta_c from the start."""
    result = simulate(path, stop_time=2000.0, step_size=10.0, start_values={"delta_c": delta_c, "delta": delta_c,
                                                                             "max_step": 0.1}, outputs=["r"])
    return float(result["r"][-1])


def test_about_1_1_deg_of_port_rudder_holds_the_mariner_on_a_straight_course(fmus):
    """Port is a negative command; 1.05 deg is too little (it still turns to starboard), 1.15 deg too much."""
    assert mariner_final_yaw_rate(fmus[MARINER], math.radians(-1.05)) > 0.0
    assert mariner_final_yaw_rate(fmus[MARINER], math.radians(-1.15)) < 0.0


def test_a_positive_rudder_command_turns_the_mariner_to_starboard_through_its_steering_gear(fmus):
    """10 deg ordered at rest amidships: the gear turns at its 5 deg/s limit until 5 deg short of the
    order (after 1 s), then closes in with its 1 s lag; the heading increases."""
    result = simulate(fmus[MARINER], stop_time=300.0, step_size=0.5, start_values={"delta_c": math.radians(10.0)},
                      outputs=["delta", "psi", "r"])
    delta = np.degrees(result["delta"])
    assert delta[2] == pytest.approx(5.0, abs=1e-6)  # t = 1 s
    assert delta[4] == pytest.approx(5.0 + 5.0 * (1.0 - math.exp(-1.0)), abs=1e-6)  # and 1 s of lag
    assert delta[-1] == pytest.approx(10.0, abs=1e-6)
    assert result["r"][-1] > 0.0 and math.degrees(result["psi"][-1]) > 90.0
    port = simulate(fmus[MARINER], stop_time=300.0, step_size=0.5, start_values={"delta_c": math.radians(-10.0)},
                    outputs=["psi"])
    assert math.degrees(port["psi"][-1]) < -90.0


def test_the_mariners_rudder_stops_at_its_limit_whatever_the_order(fmus):
    result = simulate(fmus[MARINER], stop_time=60.0, step_size=0.5, start_values={"delta_c": math.radians(70.0)},
                      outputs=["delta"])
    assert math.degrees(result["delta"][-1]) == pytest.approx(40.0, abs=1e-9)
    # 7 s at 5 deg/s bring it to 5 deg short of the limit, not of the order
    assert math.degrees(result["delta"][14]) == pytest.approx(35.0, abs=1e-9)


def test_an_external_surge_force_accelerates_the_mariner_as_its_mass_plus_added_mass(fmus):
    """tauE_u enters the prime system over 1/2 rho L^2 U^2 and leaves it times U^2 / L: 1 MN on
    (m' - Xudot') 1/2 rho L^3 = 840e-5 * 512.5 kg/m^3 * 160.93^3 m^3 = 17,942 t gives 0.0557 m/s^2."""
    mass = 840e-5 * 0.5 * 1025.0 * 160.93**3
    with FMU(fmus[MARINER]) as fmu:
        fmu.initialize({"tauE_u": 1e6, "max_step": 1e-5})
        fmu.step(1e-5, at=0.0)  # short enough that the damping of the speed it gains stays below 1e-7
        (u,) = fmu.get(["u"])
    assert u / 1e-5 == pytest.approx(1e6 / mass, rel=1e-6)


@pytest.mark.parametrize("u", [-7.7175, -2.0 * 7.7175])
def test_the_mariner_stopped_or_going_astern_fails_the_step_and_says_why(fmus, u):
    with FMU(fmus[MARINER]) as fmu:
        fmu.initialize({"u": u})
        with pytest.raises(FMUError, match=rf"fmi2DoStep.*going ahead.*U0 \+ u = {u + 7.7175:g} m/s \(u = {u:g} m/s, "
                                           r"v = 0 m/s, U = [0-9.e+-]+ m/s\)"):
            fmu.step(0.1, at=0.0)


def mariner_step_at(path, speed: float, **start: float) -> None:
    """One step from straight running at `speed` through the water."""
    with FMU(path) as fmu:
        fmu.initialize({"u": speed - 7.7175, **start})
        fmu.step(0.1, at=0.0)


def test_below_half_its_nominal_speed_the_mariner_fails_the_step_and_says_why(fmus):
    """At U0 + u = 0.01 m/s the expansion would be evaluated at u' = u / U = -771 (Xuuu u'^3 alone
    makes u_dot = 73 m/s^2). Straight ahead u' = 1 - U0 / U passes -1 at U0 / 2, the default U_min."""
    for speed in (0.01, 0.49 * 7.7175):
        with pytest.raises(FMUError, match=rf"fmi2DoStep.*speed through the water U = {speed:g} m/s "
                                           rf"\(u = {speed - 7.7175:g} m/s, v = 0 m/s\) is below U_min = 3\.85875 m/s"):
            mariner_step_at(fmus[MARINER], speed)
    mariner_step_at(fmus[MARINER], 0.51 * 7.7175)
    mariner_step_at(fmus[MARINER], 0.3 * 7.7175, U_min=2.0)  # a user who lowers the bound goes on


def test_a_lowest_speed_at_or_above_the_nominal_one_is_refused(fmus):
    with FMU(fmus[MARINER]) as fmu:
        with pytest.raises(FMUError, match=r"fmi2ExitInitializationMode.*U_min = 8 m/s.*below U0 = 7\.7175 m/s"):
            fmu.initialize({"U_min": 8.0})


def test_a_sway_yaw_inertia_that_cannot_be_inverted_is_refused_with_the_values(fmus):
    with FMU(fmus[MARINER]) as fmu:
        with pytest.raises(FMUError, match=r"fmi2ExitInitializationMode.*determinant .* must be > 0.*Nvdot = -0\.1"):
            fmu.initialize({"Yrdot": -0.1, "Nvdot": -0.1})


# ---- ContainerShip ----

SERVICE = {"u": 7.0, "n": 7.330382858376184}  # 7 m/s at 70 rpm, the service point of the published simulation
RPM = 2.0 * math.pi / 60.0
STILL_WATER = {"tauE_u": 0.0, "tauE_v": 0.0, "tauE_p": 0.0, "tauE_r": 0.0, "current_x": 0.0, "current_y": 0.0}


def container_schedule(rng: np.random.Generator, stop_time: float, step_size: float):
    """Rudder orders up to and beyond the 10 deg limit, shaft orders from slow ahead to beyond the
    160 rpm limit (through the 18 rpm where the shaft's lag stops growing), loads and a current."""
    return held_commands(rng, stop_time, step_size, {
        "delta_c": lambda: rng.choice([-1.0, 1.0]) * math.radians(rng.choice([1.0, 5.0, 10.0, 15.0])),
        "n_c": lambda: RPM * rng.choice([10.0, 40.0, 70.0, 100.0, 170.0]),
        "tauE_u": lambda: rng.normal(0.0, 2e5), "tauE_v": lambda: rng.normal(0.0, 1e5),
        "tauE_p": lambda: rng.normal(0.0, 1e6), "tauE_r": lambda: rng.normal(0.0, 1e7),
        "current_x": lambda: rng.normal(0.0, 0.5), "current_y": lambda: rng.normal(0.0, 0.5)}, mean_hold=60.0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_container_ship_matches_the_reference_over_random_rudder_and_shaft_sequences(fmus, seed):
    rng = np.random.default_rng(100 + seed)
    x0 = {**SERVICE, "psi": float(rng.uniform(-3, 3)), "v": float(rng.uniform(-0.3, 0.3)),
          "r": float(rng.uniform(-0.003, 0.003)), "phi": float(rng.uniform(-0.05, 0.05)),
          "p": float(rng.uniform(-0.005, 0.005)), "delta": float(rng.uniform(-0.1, 0.1))}
    schedule = container_schedule(rng, 900.0, 0.5)
    error = run_against_reference(fmus[CONTAINER], container_reference, parameter_defaults(CONTAINER), x0, schedule,
                                  900.0, 0.5)
    assert np.all(error < TOLERANCE), dict(zip(container_reference.STATE_NAMES, error, strict=True))


def test_every_container_ship_coefficient_acts_where_the_table_puts_it(fmus):
    """The hull's, propeller's and rudder's coefficients drawn anew (factors 0.8 to 1.2); the main
    particulars and the limits stay, since some draws of those make a ship that capsizes."""
    rng = np.random.default_rng(12)
    particulars = {"L", "nabla", "GM", "rho", "g", "D_P", "AR", "T_delta", "delta_max", "delta_rate_max", "n_max",
                   "shaft_revolutions", "n_low", "solver", "max_step", "rtol", "atol"}
    params = {name: value if name in particulars else value * float(rng.uniform(0.8, 1.2))
              for name, value in parameter_defaults(CONTAINER).items()}
    params.update(cpv=0.05, cpr=-0.04, Yp=0.0002)  # zero in the table: give them something to do
    schedule = container_schedule(rng, 600.0, 0.5)
    error = run_against_reference(fmus[CONTAINER], container_reference, params, SERVICE, schedule, 600.0, 0.5)
    assert np.all(error < TOLERANCE), dict(zip(container_reference.STATE_NAMES, error, strict=True))


def steady_turn(path, delta_c: float) -> dict[str, float]:
    result = simulate(path, stop_time=1500.0, step_size=1.0, start_values={"delta_c": delta_c, "max_step": 0.05},
                      outputs=["U", "r", "phi", "p", "n"])
    return {name: float(result[name][-1]) for name in ("U", "r", "phi", "p")}


def test_the_container_ship_heels_outward_in_a_steady_turn_less_than_the_classical_estimate(fmus):
    """The classical estimate of the heel in a turn, tan(phi) = U r (KG - T/2) / (g GM), puts the
    hull's side force at half draught and leaves out the rudder's heeling moment, which acts the other
    way: the ship's own heel is outward, between half the estimate and the estimate. Particulars:
    KM = 10.39 m, GM = 0.3 m (KG = 10.09 m), T = 8.5 m."""
    for side in (1.0, -1.0):
        turn = steady_turn(fmus[CONTAINER], side * math.radians(10.0))
        assert abs(turn["p"]) < 1e-6  # steady
        assert math.copysign(1.0, turn["r"]) == side  # turning to the side of the rudder
        assert math.copysign(1.0, turn["phi"]) == -side  # heeled outward
        estimate = math.atan(turn["U"] * abs(turn["r"]) * (10.39 - 0.3 - 8.5 / 2) / (9.81 * 0.3))
        assert 0.5 * estimate < abs(turn["phi"]) < estimate


def steady_speed(params: dict, n: float) -> float:
    """The reference's speed straight ahead at the shaft speed n (rad/s), the rudder amidships: the
    root of X' = 0, where u_dot changes sign between a crawl (thrust wins) and 40 m/s (drag wins)."""
    def surge_acceleration(u: float) -> float:
        ship = np.array([0.0, 0.0, 0.0, 0.0, u, 0.0, 0.0, 0.0])
        return float(container_reference.derivatives(params, ship, 0.0, n, STILL_WATER)[4])

    return brentq(surge_acceleration, 0.1, 40.0, xtol=1e-12, rtol=1e-14)


def test_the_container_ship_runs_at_a_speed_proportional_to_its_shaft_speed(fmus):
    """Straight ahead the forces depend on the speed only through the advance ratio J = u_P U / (n D)
    (every other term is prime and speed-free), so the ship settles at the same J at any shaft speed,
    and at the speed where the reference's X' vanishes (about 7.33 m/s at 70 rpm)."""
    params = parameter_defaults(CONTAINER)
    speeds = {}
    for rpm in (50.0, 100.0, 150.0):
        result = simulate(fmus[CONTAINER], stop_time=3000.0, step_size=5.0, outputs=["u"],
                          start_values={"n_c": rpm * RPM, "n": rpm * RPM, "u": 7.0 * rpm / 70.0, "max_step": 0.1})
        speeds[rpm] = float(result["u"][-1])
        assert speeds[rpm] == pytest.approx(steady_speed(params, rpm * RPM), rel=1e-6), rpm
    assert speeds[100.0] / speeds[50.0] == pytest.approx(2.0, rel=1e-6)
    assert speeds[150.0] / speeds[50.0] == pytest.approx(3.0, rel=1e-6)


# Fossen's linear model of the ship (Handbook 2021; MSS Lcontainer.m), prime, for [v r p] and rows Y N K:
# M nu_dot + (U / L) N nu + (U / L)^2 G eta = (U^2 / L) b delta, eta = [y psi phi].
FOSSEN_M = np.array([[0.01497, 0.0003525, -0.0002205], [0.0003525, 0.000875, 0.0], [-0.0002205, 0.0, 0.0000210]])
FOSSEN_N = np.array([[0.012035, 0.00522, 0.0], [0.0038436, 0.00243, -0.000213], [-0.000314, 0.0000692, 0.0000075]])
FOSSEN_G_PHI = np.array([0.0000704, 0.0001468, 0.0004966])
FOSSEN_B = np.array([-0.002578, 0.00126, 0.0000855])


def test_the_container_ship_linearised_at_7_m_s_is_fossens_published_linear_model(fmus):
    """A check of the transcription against a second published table: the FMU's Jacobian at 7 m/s and
    70 rpm, brought to Fossen's prime form, against his linear model. His inertia follows from the
    table exactly, his damping and restoring derivatives within 6 % (his table is rounded, and the
    propeller loading at which he linearised is not stated)."""
    U, L = 7.0, 175.0
    jacobian = one_step_jacobian(fmus[CONTAINER], SERVICE, {"v": 1e-3, "r": 1e-6, "p": 1e-6, "phi": 1e-5},
                                 ["v", "r", "p"], hold={})
    to_prime = np.diag([1.0, L, L])  # his T^-1: [v, r, p] in SI to [v, r L, p L], and [y, psi, phi] likewise
    # M T^-1 x_dot = -(U/L) N T^-1 x - (U/L)^2 G T^-1 eta: N = -(L/U) M T^-1 A T, G_phi = -(L/U)^2 M T^-1 a_phi / L
    damping = -(L / U) * FOSSEN_M @ to_prime @ jacobian[:, :3] @ np.linalg.inv(to_prime)
    restoring = -(L / U) ** 2 * FOSSEN_M @ to_prime @ jacobian[:, 3] / L
    nonzero = FOSSEN_N != 0.0
    assert np.all(np.abs(damping[nonzero] / FOSSEN_N[nonzero] - 1.0) < 0.06), damping / FOSSEN_N
    assert np.all(np.abs(restoring / FOSSEN_G_PHI - 1.0) < 0.06), restoring / FOSSEN_G_PHI
    params = parameter_defaults(CONTAINER)
    m, my = params["m"], params["my"]
    table_inertia = np.array([[m + my, my * params["alphay"], -my * params["ly"]],
                              [my * params["alphay"], params["Iz"] + params["Jz"], 0.0],
                              [-my * params["ly"], 0.0, params["Ix"] + params["Jx"]]])
    assert np.allclose(table_inertia, FOSSEN_M, rtol=1e-3, atol=0.0)


def rudder_derivative(path, rpm: float) -> np.ndarray:
    """The FMU's b of Fossen's form at 7 m/s with the shaft at `rpm`: (L / U^2) M T^-1 d[v r p]_dot / d delta."""
    U, L = 7.0, 175.0
    start = {"u": U, "n": rpm * RPM, "n_c": rpm * RPM}
    rates = one_step_jacobian(path, start, {"delta": 1e-4}, ["v", "r", "p"], hold={"delta": "delta_c"})[:, 0]
    return (L / U**2) * FOSSEN_M @ np.diag([1.0, L, L]) @ rates


def race_factor(params: dict, J: float) -> float:
    """1 + 8 kappa K_T / (pi J^2): u_R^2 of the rudder in the race over its value in the wake alone."""
    return 1.0 + 8.0 * params["kappa"] * (params["KT0"] + params["KTJ"] * J) / (math.pi * J**2)


def test_the_container_ships_rudder_derivative_is_fossens_at_a_lighter_propeller_loading(fmus):
    """The rudder works in the propeller's race: its derivative b = d[Y' N' K'] / d delta grows with
    u_R^2 = epsilon^2 u_P^2 (1 + 8 kappa K_T / (pi J^2)), the loading. Read through the published
    rudder formula, Fossen's Y_delta = -0.002578 is the rudder in a race factor of 1.25, which at
    7 m/s is J = 0.89, 59 rpm; the FMU at that shaft speed has his b in every row within 2 %
    (the geometry: (1 + aH), xR + aH xH and zR). At 70 rpm, where its b is 1.23 times his, it is
    larger by the ratio of the race factors. His linear model does not state its shaft speed (the
    ship runs steadily at 7 m/s at about 67 rpm, a heavier loading still)."""
    params = parameter_defaults(CONTAINER)
    L, U, D, wake = 175.0, 7.0, params["D_P"], 1.0 - params["wp"]
    slope = 6.13 * params["Lambda"] / (params["Lambda"] + 2.25)  # Fujii and Tsuda (1961)
    inflow = FOSSEN_B[0] / (-(1.0 + params["aH"]) * slope * params["AR"] / L**2)  # his u_R'^2
    excess = inflow / (params["epsilon"] * wake) ** 2 - 1.0  # his 8 kappa K_T / (pi J^2)
    a, b = 8.0 * params["kappa"] / math.pi * params["KT0"], 8.0 * params["kappa"] / math.pi * params["KTJ"]
    J = (b + math.sqrt(b * b + 4.0 * excess * a)) / (2.0 * excess)  # excess J^2 = a + b J
    rpm = wake * U / (J * D) * 60.0
    assert rpm < 70.0
    his_loading = rudder_derivative(fmus[CONTAINER], rpm)
    assert np.all(np.abs(his_loading / FOSSEN_B - 1.0) < 0.02), his_loading / FOSSEN_B
    at_70 = rudder_derivative(fmus[CONTAINER], 70.0)
    expected = race_factor(params, wake * U / (70.0 / 60.0 * D)) / race_factor(params, J)
    assert at_70 / his_loading == pytest.approx([expected] * 3, rel=1e-3)


def test_the_container_ship_keeps_to_its_rudder_and_shaft_limits(fmus):
    result = simulate(fmus[CONTAINER], stop_time=300.0, step_size=1.0, outputs=["delta", "n"],
                      start_values={"delta_c": math.radians(25.0), "n_c": 200.0 * RPM})
    assert math.degrees(result["delta"][-1]) == pytest.approx(10.0, abs=1e-9)
    assert math.degrees(result["delta"][1]) == pytest.approx(5.0, abs=1e-9)  # 5 deg/s until 5 deg short
    assert result["n"][-1] / RPM == pytest.approx(160.0, rel=1e-9)


def test_an_astern_shaft_order_is_refused_by_name(fmus):
    with FMU(fmus[CONTAINER]) as fmu:
        fmu.initialize()
        with pytest.raises(FMUError, match="input n_c = -1 is outside its range"):
            fmu.set({"n_c": -1.0})


@pytest.mark.parametrize("n", [0.0, 1e-310])
def test_with_its_engine_stopped_the_container_ship_coasts_as_its_resistance_says(fmus, n):
    """A shaft at rest (and one at a denormal speed, where J = u_P U / (n D) overflows) gives no
    thrust and no race: straight ahead with the rudder amidships only X' = Xuu u'^2 acts, so
    (m + mx) L u_dot = Xuu u^2 and u(t) = u0 / (1 + u0 t |Xuu| / ((m + mx) L)), until U_min."""
    params = parameter_defaults(CONTAINER)
    result = simulate(fmus[CONTAINER], stop_time=450.0, step_size=5.0, outputs=["u", "v", "r", "phi", "n"],
                      start_values={"u": 7.0, "n": n, "n_c": 0.0})
    coast = 7.0 / (1.0 + 7.0 * result["time"] * -params["Xuu"] / ((params["m"] + params["mx"]) * params["L"]))
    assert np.allclose(result["u"], coast, rtol=1e-10, atol=0.0)
    assert result["u"][-1] < 4.0  # it slowed down by almost half
    for name in ("v", "r", "phi"):
        assert np.all(result[name] == 0.0), name
    assert np.all(result["n"] <= n)


def test_the_container_ship_whose_engine_stops_in_a_turn_matches_the_reference(fmus):
    """Orders that stop the engine, restart it from rest and stop it again, with the rudder over:
    the FMU writes thrust and race multiplied out by n, the reference keeps the published form in
    J = u_P U / (n D) for n > 0."""
    schedule = [(0.0, {**STILL_WATER, "delta_c": math.radians(10.0), "n_c": 0.0}),
                (150.0, {**STILL_WATER, "delta_c": math.radians(10.0), "n_c": 60.0 * RPM}),
                (300.0, {**STILL_WATER, "delta_c": math.radians(-5.0), "n_c": 0.0})]
    error = run_against_reference(fmus[CONTAINER], container_reference, parameter_defaults(CONTAINER),
                                  {**SERVICE, "n": 0.0}, schedule, 420.0, 0.5)
    assert np.all(error < TOLERANCE), dict(zip(container_reference.STATE_NAMES, error, strict=True))


def test_the_container_ship_below_its_lowest_speed_fails_the_step_and_says_why(fmus):
    """U_min is half the 7 m/s of the published runs by default; a user may lower it."""
    def step_at(speed: float, **start: float) -> None:
        with FMU(fmus[CONTAINER]) as fmu:
            fmu.initialize({**SERVICE, "u": speed, **start})
            fmu.step(0.1, at=0.0)

    with pytest.raises(FMUError, match=r"fmi2DoStep.*speed through the water U = 3\.4 m/s \(u = 3\.4 m/s, "
                                       r"v = 0 m/s\) is below U_min = 3\.5 m/s"):
        step_at(3.4)
    step_at(3.6)
    step_at(1.0, U_min=0.5)


def test_the_container_ship_going_astern_fails_the_step_and_says_why(fmus):
    with FMU(fmus[CONTAINER]) as fmu:
        fmu.initialize({"u": 1e-3, "v": 5.0})  # U = 5 m/s, almost all sway
        fmu.set({"tauE_u": -5e8})  # a brake that drives it astern within the first substep
        with pytest.raises(FMUError, match=r"fmi2DoStep.*u > 0 and n >= 0, but u = -"):
            fmu.step(10.0, at=0.0)


# ---- both ships ----


@pytest.mark.parametrize("model", [MARINER, CONTAINER, "RudderForce"])
def test_a_rudder_order_or_angle_beyond_a_right_angle_is_refused_by_name(fmus, model):
    """+-pi/2 is what a rudder order can mean at all; within it the steering gear saturates at
    +-delta_max (the model's rudder limit, a parameter), beyond it the FMU refuses the value."""
    with FMU(fmus[model]) as fmu:
        with pytest.raises(FMUError, match=r"fmi2ExitInitializationMode.*output delta = 5 is outside its range "
                                           r"\[-1\.5708, 1\.5708\]"):
            fmu.initialize({"delta": 5.0})
    with FMU(fmus[model]) as fmu:
        fmu.initialize()
        with pytest.raises(FMUError, match=r"fmi2SetReal.*input delta_c = 10 is outside its range"):
            fmu.set({"delta_c": 10.0})


@pytest.mark.parametrize(("model", "start"), [(MARINER, {"U0": 1e-170, "U_min": 1e-300}),
                                              (CONTAINER, {"u": 1e-170, "U_min": 1e-300})])
def test_a_speed_whose_square_underflows_fails_the_step_with_u_v_and_u(fmus, model, start):
    """U = 1e-170 m/s is positive, and above a U_min set lower still, but U^2 is 0 in double
    precision: the prime system's scale 1/2 rho L^2 U^2 would divide the loads as 0/0. The step fails
    and names the velocities it came from."""
    with FMU(fmus[model]) as fmu:
        fmu.initialize(start)
        with pytest.raises(FMUError, match=r"fmi2DoStep.*U = 1e-170 m/s \(u = -?[0-9.e+-]+ m/s, v = [0-9.e+-]+ m/s\)"
                                           r".*positive and finite"):
            fmu.step(0.1, at=0.0)


DRIFT_MANOEUVRES = {MARINER: math.radians(35.0), CONTAINER: math.radians(10.0)}


@pytest.mark.parametrize("model", [MARINER, CONTAINER])
def test_a_uniform_current_carries_the_ship_over_ground_and_changes_nothing_else(fmus, model):
    """The hydrodynamics see only the motion through the water: with the rudder amidships and then
    hard over, the track in a current is the track in still water moved by the current times t, and
    every other state is the same. sog and cog are those of the ground velocity."""
    current = (0.8, -0.5)
    schedule = [(0.0, {"delta_c": 0.0}), (100.0, {"delta_c": DRIFT_MANOEUVRES[model]})]
    states = REFERENCES[model].STATE_NAMES
    names = [*states, "U", "sog", "cog"]
    still = simulate(fmus[model], stop_time=600.0, step_size=0.5, inputs=schedule, outputs=names)
    carried = simulate(fmus[model], stop_time=600.0, step_size=0.5, inputs=schedule, outputs=names,
                       start_values={"current_x": current[0], "current_y": current[1]})
    t = still["time"]
    assert np.allclose(carried["x"], still["x"] + current[0] * t, rtol=0.0, atol=1e-9 * np.max(np.abs(still["x"])))
    assert np.allclose(carried["y"], still["y"] + current[1] * t, rtol=0.0, atol=1e-9 * np.max(np.abs(still["y"])))
    for name in [*states[2:], "U"]:
        assert np.array_equal(carried[name], still[name]), name
    assert np.ptp(still["psi"]) > math.pi / 2  # the turn came round
    ground = still["sog"] * np.exp(1j * still["cog"]) + complex(*current)
    assert np.allclose(carried["sog"], np.abs(ground), rtol=1e-12)
    assert np.allclose(np.exp(1j * carried["cog"]), ground / np.abs(ground), atol=1e-12)
