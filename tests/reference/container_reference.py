"""Independent numpy/scipy reference of the high-speed container ship (the ContainerShip FMU).

Written from the published model (Son and Nomoto 1982, the equations and the table as Fossen's
Marine Systems Simulator carries them), not from the C. The hull's expansions are read off the
coefficient names, as for the Mariner: Yvvphi is the coefficient of v'^2 phi, Xphiphi of phi^2. The
propeller (K_T(J)), the rudder in its race (Fujii's normal force) and the Coriolis terms follow the
published formulas term by term; the steering gear and the shaft move in closed form
(tests/reference/actuators.py).

The FMU's conventions: states [x y psi phi u v p r delta n], u and v through the water, a uniform
current added in the kinematics, n in rad/s (0 for a stopped shaft), external loads over 1/2 rho L^2 U^2 and
1/2 rho L^3 U^2.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence

import numpy as np

from .actuators import RateLimitedLag, ShaftSpeed, simulate_actuated

__all__ = ["STATE_NAMES", "derivatives", "hull_terms", "simulate"]

STATE_NAMES = ["x", "y", "psi", "phi", "u", "v", "p", "r", "delta", "n"]
_SHIP_STATES = ["x", "y", "psi", "phi", "u", "v", "p", "r"]
_TOKEN = re.compile(r"phi|u|v|r|p")
_HULL_TERM = re.compile(r"^([XYKN])((?:phi|u|v|r|p)+)$")

Params = Mapping[str, float]
Term = tuple[float, list[str]]


def hull_terms(params: Params, force: str) -> list[Term]:
    """The hull's terms of X', Y', K' or N' (``force``): (coefficient, the prime variables it multiplies)."""
    terms = []
    for name, coefficient in params.items():
        match = _HULL_TERM.match(name)
        if match and match.group(1) == force:
            terms.append((coefficient, _TOKEN.findall(match.group(2))))
    return terms


def _expansion(terms: list[Term], values: Mapping[str, float]) -> float:
    return sum(c * math.prod(values[t] for t in tokens) for c, tokens in terms)


def _inertia(params: Params) -> np.ndarray:
    """Sway, roll and yaw inertia (prime), in that order."""
    m, my = params["m"], params["my"]
    return np.array([[m + my, -my * params["ly"], my * params["alphay"]],
                     [-my * params["ly"], params["Ix"] + params["Jx"], 0.0],
                     [my * params["alphay"], 0.0, params["Iz"] + params["Jz"]]])


def _propeller_and_rudder(params: Params, up: float, vp: float, rp: float, U: float, n: float,
                          delta: float) -> tuple[float, float]:
    """(thrust T', rudder normal force F_N') at the prime velocities, the speed U and n (rad/s)."""
    L, D = params["L"], params["D_P"]
    n_rps = n / (2.0 * math.pi)
    u_p = up * ((1.0 - params["wp"]) + params["tau"] * ((vp + params["xp"] * rp) ** 2 + params["cpv"] * vp
                                                          + params["cpr"] * rp))
    if n_rps == 0.0:  # a stopped shaft: the limits of the formulas below as n -> 0, no thrust and no race
        thrust, race = 0.0, 1.0
    else:
        J = u_p * U / (n_rps * D)
        K_T = params["KT0"] + params["KTJ"] * J
        thrust = params["rho"] * n_rps * abs(n_rps) * D**4 * K_T / (0.5 * params["rho"] * L**2 * U**2)
        race = 1.0 + 8.0 * params["kappa"] * K_T / (math.pi * J**2)
    u_r = params["epsilon"] * u_p * math.sqrt(race)
    v_r = params["gamma"] * vp + params["cRr"] * rp + params["cRrrr"] * rp**3 + params["cRrrv"] * rp**2 * vp
    slope = 6.13 * params["Lambda"] / (params["Lambda"] + 2.25)  # Fujii and Tsuda (1961)
    normal = -(params["AR"] / L**2) * (u_r**2 + v_r**2) * slope * math.sin(delta + math.atan(v_r / u_r))
    return thrust, normal


def derivatives(params: Params, ship: np.ndarray, delta: float, n: float, inputs: Mapping[str, float],
                terms: Mapping[str, list[Term]] | None = None) -> np.ndarray:
    """Rates of [x y psi phi u v p r] for the actual rudder angle delta and shaft speed n."""
    terms = terms or {f: hull_terms(params, f) for f in "XYKN"}
    _x, _y, psi, phi, u, v, p, r = ship
    L = params["L"]
    U = math.hypot(u, v)
    values = {"u": u / U, "v": v / U, "p": p * L / U, "r": r * L / U, "phi": phi}
    up, vp, rp = values["u"], values["v"], values["r"]
    thrust, normal = _propeller_and_rudder(params, up, vp, rp, U, n, delta)
    force_scale = 0.5 * params["rho"] * L**2 * U**2
    weight = params["rho"] * params["g"] * params["nabla"] / force_scale
    m, mx, my = params["m"], params["mx"], params["my"]
    rudder_side = normal * math.cos(delta)
    X = (_expansion(terms["X"], values) + (1.0 - params["t_P"]) * thrust + params["cRX"] * normal * math.sin(delta)
         + (m + my) * vp * rp + inputs["tauE_u"] / force_scale)
    Y = (_expansion(terms["Y"], values) + (1.0 + params["aH"]) * rudder_side - (m + mx) * up * rp
         + inputs["tauE_v"] / force_scale)
    K = (_expansion(terms["K"], values) - (1.0 + params["aH"]) * params["zR"] * rudder_side
         + mx * params["lx"] * up * rp - weight * params["GM"] / L * phi + inputs["tauE_p"] / (force_scale * L))
    N = (_expansion(terms["N"], values) + (params["xR"] + params["aH"] * params["xH"]) * rudder_side
         + inputs["tauE_r"] / (force_scale * L))
    v_acc, p_acc, r_acc = np.linalg.solve(_inertia(params), [Y, K, N])
    c, s = math.cos(psi), math.sin(psi)
    v_horizontal = v * math.cos(phi)
    return np.array([c * u - s * v_horizontal + inputs["current_x"], s * u + c * v_horizontal + inputs["current_y"],
                     r * math.cos(phi), p, X / (m + mx) * U**2 / L, v_acc * U**2 / L, p_acc * U**2 / L**2,
                     r_acc * U**2 / L**2])


def actuators(params: Params) -> list[RateLimitedLag | ShaftSpeed]:
    return [RateLimitedLag("delta", "delta_c", params["T_delta"], params["delta_rate_max"], params["delta_max"]),
            ShaftSpeed("n", "n_c", params["shaft_revolutions"], params["n_low"], params["n_max"])]


def simulate(params: Params, initial_state: Mapping[str, float],
             segments: Sequence[tuple[float, Mapping[str, float]]], output_times: np.ndarray) -> np.ndarray:
    """The states [x y psi phi u v p r delta n] at ``output_times`` under zero-order-hold inputs."""
    terms = {f: hull_terms(params, f) for f in "XYKN"}

    def ship(y: np.ndarray, positions: Mapping[str, float], inputs: Mapping[str, float]) -> np.ndarray:
        return derivatives(params, y, positions["delta"], positions["n"], inputs, terms)

    return simulate_actuated(STATE_NAMES, actuators(params), ship, initial_state, segments, output_times)
