"""Running a manoeuvre on an FMU: the rudder input and its limit, the approach, the rudder orders.

The FMU is stepped on the grid t_k = k h of its communication step h. A zig-zag's rudder reversal is an
event of the simulation itself: when a step takes the heading past the switch angle, the FMU is put back to
the start of the step (fmi2SetFMUstate), the crossing located on the cubic Hermite interpolant of the
heading and the yaw rate over the step, and the FMU stepped exactly there (a shorter communication step,
then back onto the grid), the crossing refined until the heading is the switch angle to 1e-9 of it. The
rudder command then changes at the event, not at the next communication point, which would delay every
reversal by up to a step and change the overshoots to first order in h.

Approach: "trim" (the default) first finds the rudder angle that holds a straight course, the one for which
the yaw rate at the execute is zero after an approach from the model's initial state (secant iteration),
and approaches with it: MSC.137(76) prescribes its manoeuvres "following a steady approach with zero yaw
rate", and a model's initial state need not be one (the Mariner's propeller turns it to starboard with the
rudder amidships). "initial" approaches with the rudder input at its start value. Either way the rudder
angles of the manoeuvre itself are absolute (35 deg is 35 deg from the centre line); the trim angle only
holds the approach straight.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy.fmi2 import fmi2FMUstate
from scipy.optimize import brentq

from ..runner import FMU
from .settings import ManoeuvreError, Settings
from .track import Track

DEFAULT_RUDDER_INPUT = "delta_c"
POSITION_HEADING = ("x", "y", "psi", "r")
SPEED_OUTPUTS = ("U", "sog")  # the first the model has is the speed the figures use
SAMPLES_AFTER_LAST_EVENT = 4  # so that the last event lies inside the track's dense output, not at its end
TRIM_YAW_RATE = 1e-10  # rad/s: a trimmed approach ends with a yaw rate below this
CROSSING_TOLERANCE = 1e-9  # rad: a located rudder reversal is this close to the switch angle


@dataclass(frozen=True)
class Rudder:
    """The input a manoeuvre moves, and its limits: the input's declared min and max, or, where it declares
    none, the parameter that limits the command (<q>_max for an input <q>_c: delta_max for delta_c)."""

    name: str
    unit: str | None
    low: float | None
    high: float | None
    start: float
    limited_by: str  # where the limits come from, for messages

    @property
    def angle(self) -> bool:
        return self.unit == "rad"

    def value(self, amount: float) -> float:
        """An amount of rudder as the input takes it: degrees for an angle, else the input's own unit."""
        return math.radians(amount) if self.angle else amount

    def describe(self, value: float) -> str:
        return f"{math.degrees(value):g} deg" if self.angle else f"{value:g} {self.unit or ''}".rstrip()

    def check(self, value: float, what: str) -> None:
        for bound, beyond in ((self.high, self.high is not None and value > self.high),
                              (self.low, self.low is not None and value < self.low)):
            if beyond:
                raise ManoeuvreError(f"{what} puts {self.name} at {self.describe(value)}, beyond the model's limit "
                                     f"of {self.describe(bound)} ({self.limited_by})")


def resolve_model(model: str | Path) -> Path:
    """A path to an .fmu, or the name of a catalogue FMU in the build folder."""
    from ..build import FMU_DIR

    text = str(model)
    path = Path(text) if text.endswith(".fmu") else FMU_DIR / f"{text}.fmu"
    if not path.exists():
        hint = f"build it with: vesselfmu build {path.stem}" if not text.endswith(".fmu") else "check the path"
        raise ManoeuvreError(f"{path} does not exist; {hint}")
    return path


def rudder_of(fmu: FMU, name: str | None, start_values: Mapping[str, float]) -> Rudder:
    chosen = name or DEFAULT_RUDDER_INPUT
    inputs = [v.name for v in fmu.description.modelVariables if v.causality == "input"]
    if chosen not in inputs:
        how = "name its rudder input" if name is None else "name one of them"
        raise ManoeuvreError(f"{fmu.path.name} has no input {chosen!r} (its inputs: {', '.join(inputs) or 'none'}); "
                             f"{how} with --input (rudder_input=)")
    v = fmu.variable(chosen)
    low, high = (None if v.min is None else float(v.min)), (None if v.max is None else float(v.max))
    limited_by = f"the min and max of {chosen} in the model description"
    # The steering gear's limit (delta_max) is the rudder's, and within the declared range of the order, which
    # only says what the model accepts at all (the ships accept up to a right angle and hold the order there).
    limit = f"{chosen.removesuffix('_c')}_max"
    if limit in fmu.variables and fmu.variables[limit].causality == "parameter":
        gear = abs(float(start_values.get(limit, fmu.variables[limit].start)))
        if high is None or gear < high or low is None or -gear > low:
            high, low = gear if high is None else min(high, gear), -gear if low is None else max(low, -gear)
            limited_by = f"the model's parameter {limit}"
    return Rudder(chosen, v.unit, low, high, float(v.start or 0.0), limited_by)


def _speed_output(fmu: FMU) -> str:
    names = {v.name for v in fmu.description.modelVariables if v.causality == "output"}
    missing = [n for n in POSITION_HEADING if n not in names]
    speed = next((n for n in SPEED_OUTPUTS if n in names), None)
    if missing or speed is None:
        needed = ", ".join(missing + ([] if speed else ["U or sog"]))
        raise ManoeuvreError(f"{fmu.path.name} lacks the outputs a manoeuvre reads: {needed}")
    return speed


def approach_start(fmu: FMU, speed: float | None) -> dict[str, float]:
    """The start values that give the approach speed: the nominal speed U0 of a prime-system model, else
    the initial surge velocity u."""
    if speed is None:
        return {}
    if not speed > 0.0:
        raise ManoeuvreError(f"the approach speed {speed} m/s must be > 0")
    variables = {v.name: v for v in fmu.description.modelVariables}
    if "U0" in variables and variables["U0"].causality == "parameter":
        return {"U0": speed}
    if "u" in variables and variables["u"].causality == "output" and variables["u"].initial == "exact":
        return {"u": speed}
    raise ManoeuvreError(f"{fmu.path.name} has neither a parameter U0 nor a state u to set the approach speed "
                         "with; set its propulsion with start values instead")


def ship_length(fmu: FMU, settings: Settings) -> float:
    if settings.length is not None:
        length = settings.length
    elif "L" in settings.start_values:
        length = float(settings.start_values["L"])
    elif "L" in fmu.variables and fmu.variables["L"].causality == "parameter":
        length = float(fmu.variables["L"].start)
    else:
        raise ManoeuvreError(f"{fmu.path.name} has no parameter L: give the ship's length for the MSC.137(76) "
                             "criteria with --length (length=)")
    if not length > 0.0:
        raise ManoeuvreError(f"the ship's length L = {length} m must be > 0")
    return length


class Run:
    """One FMU instance stepped through a manoeuvre; records the Track's quantities at every point."""

    def __init__(self, path: Path, settings: Settings) -> None:
        self.fmu = FMU(path, "manoeuvre")
        try:
            self.settings = settings
            self.rudder = rudder_of(self.fmu, settings.rudder_input, settings.start_values)
            self.speed_name = _speed_output(self.fmu)
            self.length = ship_length(self.fmu, settings)
            default_step = self.fmu.description.defaultExperiment
            self.h = settings.step or (float(default_step.stepSize) if default_step and default_step.stepSize
                                       else 0.05)
            n = settings.execute_time / self.h
            if not (settings.execute_time > 0.0 and abs(n - round(n)) < 1e-9 * max(1.0, n)):
                raise ManoeuvreError(f"the execute at t = {settings.execute_time} s must be a positive whole number "
                                     f"of communication steps of {self.h} s")
            if not settings.time_limit > 0.0:
                raise ManoeuvreError(f"the time limit of {settings.time_limit} s must be > 0")
            if settings.approach not in ("trim", "initial"):
                raise ManoeuvreError(f"approach = {settings.approach!r}; use 'trim' or 'initial'")
            self.n_execute = int(round(n))
            self.refs = [self.fmu.variable(n).valueReference for n in (*POSITION_HEADING, self.speed_name)]
            start = {**approach_start(self.fmu, settings.speed), **settings.start_values}
            self.fmu.initialize(start)
            self.snapshot = fmi2FMUstate()
            self.initial = self.fmu.raw.getFMUstate()
            self.command = float(start.get(self.rudder.name, self.rudder.start))
        except BaseException:
            self.fmu.close()
            raise
        self.times: list[float] = []
        self.rows: list[list[float]] = []
        self.commands: list[float] = []
        self.breaks: list[float] = []

    def close(self) -> None:
        self.fmu.close()

    # ---- stepping ----

    def read(self) -> list[float]:
        return self.fmu.get_reals(self.refs)

    def set_rudder(self, value: float, t: float | None = None) -> None:
        self.command = value
        self.fmu.set({self.rudder.name: value})
        if t is not None:
            self.breaks.append(t)

    def step(self, t: float, h: float) -> list[float]:
        self.fmu.step(h, at=t)
        return self.read()

    def next_grid(self, t: float) -> float:
        """The first point of the grid k h after t (a point less than 1e-9 h ahead is passed over)."""
        return (math.floor(t / self.h + 1e-9) + 1) * self.h

    def save(self) -> None:
        raw = self.fmu.raw
        raw.fmi2GetFMUstate(raw.component, ctypes.byref(self.snapshot))

    def restore(self) -> None:
        self.fmu.raw.setFMUstate(self.snapshot)

    def record(self, t: float, row: list[float]) -> None:
        self.times.append(t)
        self.rows.append(row)
        self.commands.append(self.command)

    def track(self) -> Track:
        values = np.array(self.rows)
        return Track(np.array(self.times), values[:, 0], values[:, 1], values[:, 2], values[:, 4],
                     np.array(self.commands), self.settings.execute_time, tuple(self.breaks))

    # ---- the approach ----

    def _yaw_rate_at_execute(self, command: float) -> float:
        self.fmu.raw.setFMUstate(self.initial)
        self.set_rudder(command)
        row = self.read()
        for k in range(self.n_execute):
            row = self.step(k * self.h, self.h)
        return row[3]

    def trim(self) -> float:
        """The rudder input that ends the approach with zero yaw rate (secant iteration)."""
        a = self.command
        low = self.rudder.low if self.rudder.low is not None else -math.inf
        high = self.rudder.high if self.rudder.high is not None else math.inf
        span = (high - low) if math.isfinite(high - low) else 1.0
        ra = self._yaw_rate_at_execute(a)
        if abs(ra) <= TRIM_YAW_RATE:
            return a
        b = min(high, a + 0.01 * span)
        rb = self._yaw_rate_at_execute(b)
        for _ in range(30):
            if abs(rb) <= TRIM_YAW_RATE:
                return b
            if rb == ra:
                break
            a, b, ra = b, min(high, max(low, b - rb * (b - a) / (rb - ra))), rb
            rb = self._yaw_rate_at_execute(b)
        raise ManoeuvreError(f"no rudder angle within the limits of {self.rudder.name} holds a straight course over "
                             f"the approach (the yaw rate at the execute stays at {rb:.3g} rad/s), as for a ship that "
                             "is directionally unstable; approach from the initial state (--approach initial) or "
                             "change the start values")

    def approach(self) -> None:
        """From the initial state to the execute, recording, with the trim angle or the start value."""
        command = self.trim() if self.settings.approach == "trim" else self.command
        self.fmu.raw.setFMUstate(self.initial)
        self.set_rudder(command)
        self.trim_command = command
        self.record(0.0, self.read())
        for k in range(self.n_execute):
            self.record((k + 1) * self.h, self.step(k * self.h, self.h))

    def approach_notes(self) -> list[str]:
        """What makes the approach less than steady and straight at the execute."""
        t, rows = np.array(self.times[:self.n_execute + 1]), np.array(self.rows[:self.n_execute + 1])
        speed = rows[t >= 0.9 * t[-1], 4]
        notes = []
        if abs(rows[-1, 3]) > 1e-4:
            notes.append(f"the yaw rate at the execute is {math.degrees(rows[-1, 3]):.3g} deg/s, not a straight "
                         "approach")
        if np.ptp(speed) > 0.005 * abs(speed[-1]):
            notes.append(f"the speed changed by {np.ptp(speed):.3g} m/s over the last tenth of the approach: not "
                         "steady at the execute; lengthen it (--execute-time)")
        return notes

    # ---- after the execute ----

    def fail(self, message: str) -> ManoeuvreError:
        return ManoeuvreError(message, self.track() if len(self.times) > 1 else None)

    def past_time_limit(self, t: float) -> bool:
        return t - self.settings.execute_time > self.settings.time_limit

    def step_to_crossing(self, t0: float, row0: list[float], t1: float, row1: list[float], level: float,
                         direction: int) -> tuple[float, list[float]]:
        """The FMU is at t1, past the heading `level` it crossed (going `direction`) since t0, whose state is
        saved. Leaves the FMU exactly at the crossing and returns its time and values."""
        lo_t, lo, hi_t, hi = t0, row0, t1, row1
        for _ in range(60):
            span = hi_t - lo_t

            def hermite(t: float, lo: list[float] = lo, hi: list[float] = hi, lo_t: float = lo_t,
                        span: float = span) -> float:
                s = (t - lo_t) / span
                h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
                return h00 * lo[2] + h10 * span * lo[3] + h01 * hi[2] + h11 * span * hi[3] - level

            # the interpolant matches the heading at both ends, which bracket the level
            t = max(brentq(hermite, lo_t, hi_t, xtol=1e-13 * max(1.0, hi_t)), lo_t + 1e-12 * span)
            self.restore()
            row = self.step(lo_t, t - lo_t)
            error = direction * (row[2] - level)
            if abs(error) <= CROSSING_TOLERANCE or span <= 1e-9 * self.h:
                return t, row
            if error < 0.0:  # not there yet: the crossing lies after t
                lo_t, lo = t, row
                self.save()
            else:
                hi_t, hi = t, row
        return t, row



def run_turning_circle(run: Run, command: float, sign: int) -> None:
    """Rudder `command` at the execute, held until the heading has changed by 720 deg towards `sign`."""
    run.approach()
    t, row = run.times[-1], run.rows[-1]
    psi0 = row[2]
    run.set_rudder(command, t)
    k, after = run.n_execute, None
    while after is None or after < SAMPLES_AFTER_LAST_EVENT:
        if run.past_time_limit(t):
            change = math.degrees(np.max(sign * (np.array(run.rows)[:, 2] - psi0)))
            raise run.fail(f"the heading changed by {change:.1f} deg in the time limit of "
                           f"{run.settings.time_limit:g} s after the execute; the turning circle needs 720 deg (two "
                           "turns, for the steady diameter): more rudder, or a longer time limit")
        row = run.step(t, run.h)
        k += 1
        t = k * run.h
        run.record(t, row)
        change = sign * (row[2] - psi0)
        if change <= -math.pi / 2.0:
            raise run.fail(wrong_way(run, sign, 90.0))
        if after is not None:
            after += 1
        elif change >= 4.0 * math.pi:
            after = 0


def wrong_way(run: Run, sign: int, by: float) -> str:
    side, other = ("starboard", "port") if sign > 0 else ("port", "starboard")
    said = run.settings.positive_rudder
    instead = "port" if said == "starboard" else "starboard"
    return (f"with the rudder to {side} the ship turned {by:g} deg to {other}: either a positive {run.rudder.name} "
            f"turns this model to {instead}, not {said} (say so with --positive-rudder {instead}), or the rudder "
            "is too small to overcome what turns the ship the other way")


def run_zigzag(run: Run, command: float, switch: float, sign: int) -> None:
    """Rudder `command` to side `sign` at the execute, reversed whenever the heading is `switch` (rad) off
    the original heading on the side it turns to; stops once the heading has turned back after the third
    execute (the second check of the yaw)."""
    run.approach()
    t, row = run.times[-1], run.rows[-1]
    psi0 = row[2]
    run.set_rudder(sign * command, t)
    towards = sign  # the side the next reversal waits for: when towards * (psi - psi0) reaches switch
    reversals = 0
    after: int | None = None
    while after is None or after < SAMPLES_AFTER_LAST_EVENT:
        if run.past_time_limit(t):
            raise run.fail(zigzag_timeout(run, psi0, towards, switch, reversals))
        run.save()
        grid = run.next_grid(t)
        following = run.step(t, grid - t)
        level = psi0 + towards * switch
        if reversals < 2 and towards * (following[2] - level) >= 0.0:
            t, row = run.step_to_crossing(t, row, grid, following, level, towards)
            run.record(t, row)
            reversals += 1
            towards = -towards
            run.set_rudder(towards * command, t)
            continue
        t, row = grid, following
        run.record(t, row)
        if reversals == 0 and sign * (row[2] - psi0) <= -switch:
            raise run.fail(wrong_way(run, sign, math.degrees(switch)))
        if after is not None:
            after += 1
        elif reversals == 2 and sign * row[3] > 0.0:  # turning back towards the first side: the second check
            after = 0


def zigzag_timeout(run: Run, psi0: float, towards: int, switch: float, reversals: int) -> str:
    limit = f"within the time limit of {run.settings.time_limit:g} s after the execute"
    if reversals == 2:
        return f"the heading did not turn back after the third execute {limit}"
    reached = math.degrees(np.max(towards * (np.array(run.rows)[run.n_execute:, 2] - psi0)))
    side = "starboard" if towards > 0 else "port"
    return (f"the zig-zag never reached its switch angle of {math.degrees(switch):g} deg to {side} for the "
            f"{['second', 'third'][reversals]} execute: the heading changed by at most {reached:.2f} deg that way "
            f"{limit}; more rudder, a smaller switch angle, or a longer time limit")
