"""Input derivatives in FMI 2.0 Co-Simulation (canInterpolateInputs = true): a master that gives the slope of an
input with fmi2SetRealInputDerivatives gets first-order-hold inputs over the step.

A master drives Ship3DOF's yaw moment tau_r with a sine and, in one run, gives its exact slope at every
communication point. Against a reference run at a fine step, the error of the run without slopes (zero-order hold)
falls with the communication step h as h (first order), that of the run with slopes as h squared (second order).
The test measures both orders, as log2 of the ratio of the errors at h and h / 2, from h = 0.5 s.
"""

from __future__ import annotations

import math

import numpy as np

from vesselfmu.runner import FMU

MODEL = "Ship3DOF"
AMPLITUDE = 2.0  # N.m of tau_r: a turn of a few degrees a second
OMEGA = 0.5  # rad/s: a period of 12.6 s, resolved by every h below
STOP = 20.0
STATES = ["x", "y", "psi", "u", "v", "r"]
STEPS = [0.5, 0.25, 0.125]
REFERENCE_STEP = 0.5 / 64


def run(fmu, h: float, slopes: bool) -> np.ndarray:
    """The states at every multiple of 0.5 s up to STOP, tau_r = A sin(omega t) set at each communication point and,
    with slopes, its derivative A omega cos(omega t) too."""
    every = round(0.5 / h)
    rows = []
    with FMU(fmu, "input-derivatives") as ship:
        ship.initialize({"tau_u": 10.0})
        tau_r = [ship.variable("tau_r").valueReference]
        for k in range(round(STOP / h)):
            t = k * h
            ship.set({"tau_r": AMPLITUDE * math.sin(OMEGA * t)})
            if slopes:
                ship.raw.setRealInputDerivatives(tau_r, [1], [AMPLITUDE * OMEGA * math.cos(OMEGA * t)])
            ship.step(h, at=t)
            if (k + 1) % every == 0:
                rows.append(ship.get(STATES))
    return np.array(rows)


def error(result: np.ndarray, reference: np.ndarray) -> float:
    """The largest state error over the run, each state relative to its largest magnitude."""
    return float(np.max(np.abs(result - reference) / np.max(np.abs(reference), axis=0)))


def orders(errors: list[float]) -> list[float]:
    return [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]


def test_input_slopes_raise_the_order_of_the_input_hold_from_one_to_two(fmus):
    fmu = fmus[MODEL]
    reference = run(fmu, REFERENCE_STEP, slopes=True)
    held = [error(run(fmu, h, slopes=False), reference) for h in STEPS]
    interpolated = [error(run(fmu, h, slopes=True), reference) for h in STEPS]
    assert all(0.85 < p < 1.15 for p in orders(held)), (held, orders(held))
    assert all(1.85 < p < 2.15 for p in orders(interpolated)), (interpolated, orders(interpolated))
    # What the slopes gain, the ratio of the two errors, is of order 1 / h: it doubles with every halving of h
    # (3.0, 5.7 and 11 at h = 0.5, 0.25 and 0.125 s).
    gains = [a / b for a, b in zip(held, interpolated, strict=True)]
    assert gains[0] > 2, gains
    assert all(1.7 < later / earlier < 2.3 for earlier, later in zip(gains, gains[1:], strict=False)), gains


def test_without_a_slope_the_input_is_held(fmus):
    """Control: a slope of 0 is no slope, so both runs are one (the order test compares two different holds)."""
    rows = []
    for slope in (None, 0.0):
        with FMU(fmus[MODEL], "hold") as ship:
            ship.initialize()
            ship.set({"tau_r": AMPLITUDE})
            if slope is not None:
                ship.raw.setRealInputDerivatives([ship.variable("tau_r").valueReference], [1], [slope])
            ship.step(0.5, at=0.0)
            rows.append(ship.get(STATES))
    assert rows[0] == rows[1]
