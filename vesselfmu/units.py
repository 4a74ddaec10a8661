"""The units vesselfmu FMUs use, as FMI 2.0 UnitDefinitions: SI base-unit exponents and display units.

A unit's preferred display is what its variables are shown in by default; a variable may choose
another of its unit's display units in its table (display_unit = "rpm" for a shaft speed in rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class DisplayUnit:
    name: str
    factor: float
    offset: float = 0.0


@dataclass(frozen=True)
class Unit:
    name: str
    base: dict[str, int]
    display: tuple[DisplayUnit, ...] = field(default=())
    preferred_display: str | None = None  # what tools show by default, when not the unit itself

    def display_names(self) -> tuple[str, ...]:
        """What a variable of this unit may be shown in: the unit itself or one of its display units."""
        return (self.name, *(d.name for d in self.display))


_DEG = 180.0 / math.pi
_KNOT = 1852.0 / 3600.0
_RPM = 60.0 / (2.0 * math.pi)  # revolutions per minute in one rad/s: a shaft speed

UNITS: dict[str, Unit] = {
    u.name: u
    for u in (
        Unit("1", {}),
        Unit("s", {"s": 1}),
        Unit("m", {"m": 1}),
        Unit("m2", {"m": 2}),
        Unit("m3", {"m": 3}),
        Unit("m2.s", {"m": 2, "s": 1}),
        Unit("1/s", {"s": -1}),
        Unit("m/s2", {"m": 1, "s": -2}),
        Unit("kg/s2", {"kg": 1, "s": -2}),
        Unit("kg.m2.s", {"kg": 1, "m": 2, "s": 1}),
        Unit("m/s", {"m": 1, "s": -1}, (DisplayUnit("kn", 1.0 / _KNOT),)),
        Unit("rad", {"rad": 1}, (DisplayUnit("deg", _DEG),), "deg"),
        Unit("rad/s", {"rad": 1, "s": -1}, (DisplayUnit("deg/s", _DEG), DisplayUnit("rpm", _RPM)), "deg/s"),
        Unit("kg", {"kg": 1}),
        Unit("kg.m", {"kg": 1, "m": 1}),
        Unit("kg.m2", {"kg": 1, "m": 2}),
        Unit("kg/s", {"kg": 1, "s": -1}),
        Unit("kg/m", {"kg": 1, "m": -1}),
        Unit("kg/m3", {"kg": 1, "m": -3}),
        Unit("kg.m/s", {"kg": 1, "m": 1, "s": -1}),
        Unit("kg.m2/s", {"kg": 1, "m": 2, "s": -1}),
        Unit("kg.s/m2", {"kg": 1, "m": -2, "s": 1}),
        Unit("N", {"kg": 1, "m": 1, "s": -2}),
        Unit("N.m", {"kg": 1, "m": 2, "s": -2}),
        Unit("rad/s2", {"rad": 1, "s": -2}),
        Unit("rad/s3", {"rad": 1, "s": -3}),  # a rudder's angular acceleration, per second: its derivative
        Unit("rad.s", {"rad": 1, "s": 1}),
        Unit("N.m/rad", {"kg": 1, "m": 2, "s": -2, "rad": -1}),
        Unit("N.m/(rad.s)", {"kg": 1, "m": 2, "s": -3, "rad": -1}),
        Unit("N.m.s/rad", {"kg": 1, "m": 2, "s": -1, "rad": -1}),
        Unit("N.s/m", {"kg": 1, "s": -1}),
        Unit("N/m", {"kg": 1, "s": -2}),
        # DepthAutopilot: the integral of a depth error, and the depth loop's gains (pitch per metre)
        Unit("m.s", {"m": 1, "s": 1}),
        Unit("rad/m", {"rad": 1, "m": -1}),
        Unit("rad/(m.s)", {"rad": 1, "m": -1, "s": -1}),
    )
}


def unit(name: str) -> Unit:
    try:
        return UNITS[name]
    except KeyError:
        raise ValueError(f"unknown unit {name!r}; add it to vesselfmu/units.py (known: {', '.join(UNITS)})") from None


def derivative_unit(name: str) -> str:
    """The unit of a quantity's time derivative: the first unit here whose dimension is name's per second."""
    base = dict(unit(name).base)
    base["s"] = base.get("s", 0) - 1
    wanted = {k: e for k, e in base.items() if e}
    for candidate in UNITS.values():
        if candidate.base == wanted:
            return candidate.name
    raise ValueError(f"no unit for the time derivative of {name!r}; add one of that dimension to vesselfmu/units.py")
