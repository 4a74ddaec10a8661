"""Closed-form motion of a ship's actuators under a held command, and a zero-order-hold simulation
that integrates the ship across their kinks exactly.

The steering gear (a first-order lag with a rate limit) and the shaft of the container ship each
depend on their own command only, so under a held command their motion is known in closed form,
and so are the instants where it changes form (the rate limit lets go; the shaft's time constant
stops growing). :func:`simulate_actuated` splits every input segment at those instants and
integrates the ship's remaining states with the actuator positions as known functions of time, so
that DOP853 never steps across a kink: the reference is as exact at a kink as anywhere else. It
shares nothing with the FMUs, which integrate the actuators as states.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["Actuator", "RateLimitedLag", "ShaftSpeed", "simulate_actuated"]


class Actuator(Protocol):
    """An actuator state whose motion under a held command is known in closed form."""

    state: str  # the state variable it moves
    command: str  # the input that commands it

    def motion(self, start: float, command: float) -> tuple[Callable[[float], float], list[float]]:
        """(position(t) for t >= 0 after the command was set, the times t > 0 at which it changes form)."""
        ...


@dataclass(frozen=True)
class RateLimitedLag:
    """delta_dot = sat((sat(delta_c, limit) - delta) / T, rate_max): the steering gear.

    Farther than T rate_max from the (limited) command, the rudder turns at the rate limit; inside,
    it approaches the command exponentially with the time constant T. The two meet where the lag's
    rate equals the limit, so the angle and its rate are continuous and only the rate's slope jumps.
    """

    state: str
    command: str
    time_constant: float
    rate_max: float
    limit: float

    def motion(self, start: float, command: float) -> tuple[Callable[[float], float], list[float]]:
        target = min(max(command, -self.limit), self.limit)
        error = target - start
        band = self.time_constant * self.rate_max  # the error below which the lag is slower than the limit
        if abs(error) <= band:
            return (lambda t: target - error * math.exp(-t / self.time_constant)), []
        direction = math.copysign(1.0, error)
        ramp_end = (abs(error) - band) / self.rate_max

        def position(t: float) -> float:
            if t <= ramp_end:
                return start + direction * self.rate_max * t
            return target - direction * band * math.exp(-(t - ramp_end) / self.time_constant)

        return position, [ramp_end]


@dataclass(frozen=True)
class ShaftSpeed:
    """The container ship's shaft, in rad/s: n_dot = (n_c - n) / T_m, T_m = k / (n / 2 pi) the time of
    k = `revolutions` turns of the shaft; below n_low, T_m keeps its value there. n_c is at most n_max.

    Above n_low the equation is logistic, n_dot = (n_c / k') n (1 - n / n_c) with k' = 2 pi k, with the
    closed form n(t) = n_c / (1 + (n_c / n0 - 1) exp(-n_c t / k')) (and n0 / (1 + n0 t / k') for
    n_c = 0); below it the lag is linear with T_low = k' / n_low.
    """

    state: str
    command: str
    revolutions: float
    n_low: float
    n_max: float

    def motion(self, start: float, command: float) -> tuple[Callable[[float], float], list[float]]:
        target = min(command, self.n_max)
        if target < 0 or start < 0:
            raise ValueError("the shaft model holds for n >= 0 and n_c >= 0")
        k = 2.0 * math.pi * self.revolutions
        t_low = k / self.n_low

        def logistic(n0: float, t: float) -> float:
            if target == 0.0:
                return n0 / (1.0 + n0 * t / k)
            return target / (1.0 + (target / n0 - 1.0) * math.exp(-target * t / k))

        def linear(n0: float, t: float) -> float:
            return target + (n0 - target) * math.exp(-t / t_low)

        if start > self.n_low:
            if target >= self.n_low:
                return (lambda t: logistic(start, t)), []
            if target == 0.0:
                crossing = k * (1.0 / self.n_low - 1.0 / start)
            else:
                crossing = -k / target * math.log((target / self.n_low - 1.0) / (target / start - 1.0))
            first, then = (lambda t: logistic(start, t)), (lambda t: linear(self.n_low, t))
        else:
            if target <= self.n_low:
                return (lambda t: linear(start, t)), []
            crossing = -t_low * math.log((target - self.n_low) / (target - start))
            first, then = (lambda t: linear(start, t)), (lambda t: logistic(self.n_low, t))
        return (lambda t: first(t) if t <= crossing else then(t - crossing)), [crossing]


ShipDerivative = Callable[[np.ndarray, Mapping[str, float], Mapping[str, float]], np.ndarray]


def simulate_actuated(
    state_names: Sequence[str],
    actuators: Sequence[Actuator],
    derivative: ShipDerivative,
    initial_state: Mapping[str, float],
    segments: Sequence[tuple[float, Mapping[str, float]]],
    output_times: np.ndarray,
    rtol: float = 1e-12,
    atol: float = 1e-12,
) -> np.ndarray:
    """Integrates a ship with zero-order-hold inputs and closed-form actuators.

    ``derivative(ship_state, actuator_positions, inputs)`` is the rate of the states that are not
    actuators (``state_names`` without the actuators' states, in that order). ``segments[k] =
    (t_k, inputs_k)``: inputs_k hold on [t_k, t_{k+1}); ``segments[0][0]`` must be
    ``output_times[0]``. Missing initial states start at 0. Returns every state (``state_names``
    order) at ``output_times``.
    """
    unknown = set(initial_state) - set(state_names)
    if unknown:
        raise ValueError(f"unknown state names {sorted(unknown)}; expected {list(state_names)}")
    t_out = np.asarray(output_times, dtype=float)
    if segments[0][0] != t_out[0]:
        raise ValueError(f"segments[0] starts at {segments[0][0]}, output_times[0] is {t_out[0]}")
    moved = {a.state for a in actuators}
    ship_names = [n for n in state_names if n not in moved]
    ship = np.array([float(initial_state.get(n, 0.0)) for n in ship_names])
    positions = {a.state: float(initial_state.get(a.state, 0.0)) for a in actuators}
    result = np.full((t_out.size, len(state_names)), np.nan)
    column = {n: i for i, n in enumerate(state_names)}

    def record(mask: np.ndarray, ship_rows: np.ndarray, actuator_rows: Mapping[str, np.ndarray]) -> None:
        for j, n in enumerate(ship_names):
            result[mask, column[n]] = ship_rows[:, j]
        for n, rows in actuator_rows.items():
            result[mask, column[n]] = rows

    record(t_out == t_out[0], ship[None, :], {n: np.array([p]) for n, p in positions.items()})
    t_end = float(t_out[-1])
    for k, (t_k, inputs) in enumerate(segments):
        t_a = float(t_k)
        t_b = min(float(segments[k + 1][0]) if k + 1 < len(segments) else t_end, t_end)
        if t_b <= t_a:
            continue
        motions = {a.state: a.motion(positions[a.state], float(inputs[a.command])) for a in actuators}
        kinks = sorted({t_a + s for _, ks in motions.values() for s in ks if 0.0 < s < t_b - t_a})

        def at(t: float, t_a: float = t_a, motions: dict = motions) -> dict[str, float]:
            return {n: position(t - t_a) for n, (position, _) in motions.items()}

        def rhs(t: float, y: np.ndarray, inputs: Mapping[str, float] = inputs, at: Callable = at) -> np.ndarray:
            return derivative(y, at(t), inputs)

        bounds = sorted({t_a, *kinks, t_b})  # a kink that rounds onto a bound makes no piece
        for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
            mask = (t_out > lo) & (t_out <= hi)
            sol = solve_ivp(rhs, (lo, hi), ship, method="DOP853", t_eval=np.unique(np.append(t_out[mask], hi)),
                            rtol=rtol, atol=atol)
            if not sol.success:
                raise RuntimeError(f"solve_ivp failed on [{lo}, {hi}]: {sol.message}")
            index = np.searchsorted(sol.t, t_out[mask])
            record(mask, sol.y[:, index].T, {n: np.array([at(t)[n] for t in t_out[mask]]) for n in motions})
            ship = sol.y[:, -1].copy()
        positions = at(t_b)
    if np.isnan(result).any():
        raise RuntimeError("some output times were not covered by the input segments")
    return result
