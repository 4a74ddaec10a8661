"""Demo: the 20/20 zig-zag manoeuvre of CyberShip II (Ship3DOF) steered by a rudder (RudderForce).

vesselfmu.harness couples the two FMUs: the ship's u, v, r feed the rudder, the rudder's force and
moment act on the ship as tauE_u, tauE_v, tauE_r. The ship runs up to speed on a steady thrust with
the rudder amidships; then the rudder is ordered hard over to starboard and reversed each time the
heading passes 20 deg off the initial course, as the IMO zig-zag test (MSC.137(76)) does it in calm
water. The manoeuvre is a sequence of runs of the system, one per rudder order, each starting from
the state in which the previous one reached its switching heading. The overshoots are the heading's
excursions beyond 20 deg after each reversal. Writes examples/output/ship3dof_zigzag.csv and .png.

    python examples/ship3dof_zigzag.py [--fmus build/fmus] [--out examples/output]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from fmpy.util import write_csv

REPOSITORY = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPOSITORY))

from vesselfmu import plots  # noqa: E402
from vesselfmu.harness import System  # noqa: E402
from vesselfmu.manoeuvres.figures import zigzag as zigzag_figures  # noqa: E402
from vesselfmu.manoeuvres.track import EventNotFound, Track  # noqa: E402

FMUS = REPOSITORY / "build" / "fmus"
STEP = 0.05  # s, communication step
APPROACH = 20.0  # s of straight running before the first order
DURATION = 150.0  # s in all
THRUST = 2.0  # N, surge force of the propellers
RUDDER = math.radians(20.0)
SWITCH = math.radians(20.0)  # heading change, off the initial course, at which the rudder is reversed
SHIP_STATES = ["x", "y", "psi", "u", "v", "r"]
RECORD = [*(f"ship.{s}" for s in SHIP_STATES), "ship.sog", "ship.cog", "rudder.delta", "rudder.delta_c",
          "rudder.tauRudder_r"]


def system(start: dict[str, float], order: float, fmus: Path = FMUS) -> System:
    """Ship and rudder from the given states (ship.x ..., rudder.delta), with the rudder ordered to `order`."""
    ship = {s: start[f"ship.{s}"] for s in SHIP_STATES}
    pair = System(step_size=STEP)
    pair.add("ship", fmus / "Ship3DOF.fmu", start_values={"tau_u": THRUST, "tau_r": 0.0, **ship})
    pair.add("rudder", fmus / "RudderForce.fmu", start_values={"delta_c": order, "delta": start["rudder.delta"]})
    pair.connect_by_name("ship", "rudder")  # u v r
    for dof in "uvr":
        pair.connect(f"rudder.tauRudder_{dof}", f"ship.tauE_{dof}")
    return pair


def next_order(order: float, psi: float) -> float:
    """The zig-zag's rule: hard over the other way once the heading passes the switching angle."""
    if order > 0.0 and psi > SWITCH:
        return -RUDDER
    if order < 0.0 and psi < -SWITCH:
        return RUDDER
    return order


def run(fmus: Path = FMUS) -> np.ndarray:
    """The whole manoeuvre: the approach, then one run of the system per rudder order, each cut at the
    first communication point at which the zig-zag's rule reverses the order."""
    start = {name: 0.0 for name in RECORD}
    legs, t, order = [], 0.0, 0.0
    while True:
        with system(start, order, fmus) as pair:
            leg = pair.run(APPROACH if order == 0.0 else DURATION, record=RECORD, start_time=t)
        if order == 0.0:
            end, following = len(leg) - 1, RUDDER  # the approach ends with the first order, to starboard
        else:
            reversed_at = [k for k, psi in enumerate(leg["ship.psi"]) if next_order(order, psi) != order]
            end, following = (reversed_at[0], -order) if reversed_at else (len(leg) - 1, None)
        legs.append(leg[: end + 1] if not legs else leg[1 : end + 1])  # each leg starts where the last ended
        if following is None:
            return np.concatenate(legs)
        start = {name: float(leg[name][end]) for name in RECORD}
        t, order = float(leg["time"][end]), following


def overshoots(result: np.ndarray) -> tuple[float, float]:
    """The first and second overshoot angles in degrees, by the manoeuvre module's zig-zag figures: the
    heading's checks located between communication points. An order's time is that of the last row of the
    leg before it, where the system's run that took it began."""
    order = result["rudder.delta_c"]
    breaks = tuple(float(result["time"][k - 1]) for k in range(1, len(order)) if order[k] != order[k - 1])
    track = Track(result["time"], result["ship.x"], result["ship.y"], result["ship.psi"], result["ship.sog"], order,
                  APPROACH, breaks)
    figures = zigzag_figures(track, math.degrees(SWITCH), "starboard").figures
    return figures["first_overshoot"], figures["second_overshoot"]


def plot(result: np.ndarray, path: Path) -> None:
    plots.standard(result, path, path=("ship.x", "ship.y"),
                   heading=[("ship.psi", "heading psi"), ("ship.cog", "course over ground")],
                   heading_lines_deg=(-20.0, 20.0),
                   speed=[("ship.sog", "speed over ground"), ("ship.u", "surge u")],
                   controls=[("rudder.delta", "rudder angle delta [rad]"), ("rudder.delta_c", "order [rad]"),
                             ("rudder.tauRudder_r", "rudder yaw moment [N m]")],
                   title="Ship3DOF (CyberShip II) with RudderForce: 20/20 zig-zag")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fmus", type=Path, default=FMUS, help="folder of Ship3DOF.fmu and RudderForce.fmu")
    parser.add_argument("--out", type=Path, default=REPOSITORY / "examples" / "output")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    result = run(args.fmus)
    csv, png = args.out / "ship3dof_zigzag.csv", args.out / "ship3dof_zigzag.png"
    write_csv(csv, result)
    plot(result, png)
    try:
        first, second = overshoots(result)
    except EventNotFound as missing:
        print(f"the zig-zag did not come round twice within {DURATION:g} s: {missing}", file=sys.stderr)
        return 1
    print(f"20/20 zig-zag of CyberShip II with a rudder: first overshoot {first:.1f} deg, "
          f"second {second:.1f} deg, mean speed {result['ship.sog'][int(APPROACH / STEP):].mean():.3f} m/s")
    print(f"wrote {csv}\nwrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
