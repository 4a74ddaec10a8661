"""The IMO standard manoeuvres: their figures are what MSC.137(76) defines, read between the recorded points,
and the runner refuses what it cannot do, saying what to change."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import REPOSITORY
from scipy.integrate import solve_ivp

from vesselfmu import manoeuvres
from vesselfmu.manoeuvres import criteria, figures
from vesselfmu.manoeuvres.track import DenseTrack, EventNotFound, Track

# ---- synthetic tracks whose figures are known in closed form ----


def circle_track(side: str, *, R: float = 400.0, V0: float = 7.0, V1: float = 5.0, psi0: float = 0.7,
                 origin: tuple[float, float] = (120.0, -35.0), te: float = 50.0, h: float = 1.3) -> Track:
    """Straight at V0 on heading psi0 until te, then on a circle of radius R to `side` at V1 (a kink in the
    velocity at the execute, where the track breaks)."""
    sign = figures.side_sign(side)
    omega = V1 / R
    t = np.arange(0.0, te + 4.3 * math.pi / omega, h)
    t = np.union1d(t, [te])
    tau = np.maximum(t - te, 0.0)
    along = np.where(t < te, V0 * (t - te), R * np.sin(omega * tau))
    across = sign * np.where(t < te, 0.0, R * (1.0 - np.cos(omega * tau)))  # starboard positive
    x = origin[0] + math.cos(psi0) * along - math.sin(psi0) * across
    y = origin[1] + math.sin(psi0) * along + math.cos(psi0) * across
    speed = np.where(t <= te, V0, V1)
    return Track(t, x, y, psi0 + sign * omega * tau, speed, np.where(t < te, 0.0, sign), te, breaks=(te,))


@pytest.mark.parametrize("side", ["starboard", "port"])
def test_a_circle_s_advance_and_transfer_are_its_radius_and_its_diameters_twice_that(side):
    R, V0, V1, te, h = 400.0, 7.0, 5.0, 50.0, 1.3
    track = circle_track(side, R=R, V0=V0, V1=V1, te=te, h=h)
    reading = figures.turning_circle(track, side)
    omega = V1 / R
    expected = {"advance": R, "transfer": R, "tactical_diameter": 2 * R, "steady_diameter": 2 * R,
                "time_90": math.pi / 2 / omega, "time_180": math.pi / omega, "speed_loss": 100 * (1 - V1 / V0)}
    for key, value in expected.items():
        assert reading.figures[key] == pytest.approx(value, rel=1e-7), key
    # read between the samples: the 90 deg point falls between two of them, and the nearest one is far off
    t90 = reading.events["90 deg"]
    nearest = np.argmin(np.abs(track.time - t90))
    assert abs(track.time[nearest] - t90) > 0.1 * h
    assert abs(reading.origin.along_across(track.x[nearest], track.y[nearest])[1] - R) > 1e-4 * R
    assert reading.notes == []  # a circle is steady


def sine_track(*, A: float = 15.0, B: float = 18.0, switch: float = 7.5, period: float = 300.0, V: float = 6.0,
               te: float = 40.0, h: float = 0.7, side: str = "starboard") -> tuple[Track, dict[str, float]]:
    """Heading change (deg, towards `side`) A sin(W tau) for the first half period and -B sin(W' (tau - pi/W))
    after it, W' = A W / B so that the turning rate is continuous; at constant speed V. Returns the track and
    its figures worked out by hand."""
    sign = figures.side_sign(side)
    W = 2.0 * math.pi / period
    W2 = A * W / B

    def change(tau: float) -> float:
        if tau <= 0.0:
            return 0.0
        if tau <= math.pi / W:
            return A * math.sin(W * tau)
        return -B * math.sin(W2 * (tau - math.pi / W))

    psi0 = 1.1
    heading = np.vectorize(lambda t: psi0 + sign * math.radians(change(t - te)))
    second = te + math.asin(switch / A) / W
    third = te + math.pi / W + math.asin(switch / B) / W2
    # the execute and the reversals are recorded points, as a run records them
    t = np.union1d(np.arange(0.0, te + math.pi / W + 1.8 * math.pi / W2, h), [te, second, third])
    path = solve_ivp(lambda t, p: [V * math.cos(heading(t)), V * math.sin(heading(t))], (0.0, t[-1]), [10.0, -5.0],
                     t_eval=t, rtol=1e-12, atol=1e-9, max_step=h)
    track = Track(t, path.y[0], path.y[1], heading(t), np.full(len(t), V), np.zeros(len(t)), te,
                  breaks=(te, second, third))
    expected = {"first_overshoot": A - switch, "second_overshoot": B - switch,
                "initial_turning_time": second - te, "time_to_check": math.pi / (2 * W),
                "initial_turning_distance": V * (second - te)}
    return track, expected


@pytest.mark.parametrize("side", ["starboard", "port"])
def test_a_sine_s_overshoots_are_its_amplitudes_beyond_the_switch_angle(side):
    track, expected = sine_track(side=side)
    reading = figures.zigzag(track, 7.5, side)
    for key, value in expected.items():
        assert reading.figures[key] == pytest.approx(value, rel=1e-6), key
    # the first check is a maximum of the heading change, read between samples
    assert np.min(np.abs(track.time - reading.events["first check"])) > 0.05


def test_a_track_that_ends_before_an_event_says_how_far_it_got():
    track = circle_track("starboard")
    short = Track(*(getattr(track, n)[:200] for n in ("time", "x", "y", "psi", "speed", "rudder")),
                  track.execute_time, track.breaks)
    with pytest.raises(EventNotFound, match="never changed by 180 deg to starboard"):
        figures.turning_circle(short, "starboard")


# ---- the criteria of MSC.137(76) ----

@pytest.mark.parametrize(("l_over_v", "first", "second"), [
    (5.0, 10.0, 25.0), (9.99, 10.0, 25.0), (10.0, 10.0, 25.0), (20.0, 15.0, 32.5), (29.99, 19.995, 39.9925),
    (30.0, 20.0, 40.0), (45.0, 20.0, 40.0)])
def test_the_overshoot_limits_follow_l_over_v_continuously(l_over_v, first, second):
    assert criteria.first_overshoot_limit(l_over_v) == pytest.approx(first)
    assert criteria.second_overshoot_limit(l_over_v) == pytest.approx(second)


def test_a_verdict_flips_at_its_limit_and_only_the_standard_manoeuvres_get_one():
    L = 160.0
    at_limit = {"advance": 4.5 * L, "tactical_diameter": 5.0 * L + 1e-6}
    advance, tactical = criteria.turning_circle(at_limit, L, 35.0, 40.0)
    assert (advance.passed, tactical.passed) == (True, False)
    assert all(v.passed is None for v in criteria.turning_circle(at_limit, L, 20.0, 40.0))
    assert all(v.passed is not None for v in criteria.turning_circle(at_limit, L, 10.0, 10.0))  # the ship's largest
    zig = {"first_overshoot": 12.0, "second_overshoot": 30.0, "initial_turning_distance": 2.4 * L}
    reach, first, second = criteria.zigzag(zig, L, speed=L / 20.0, rudder_deg=10.0, switch_deg=10.0)
    assert (reach.passed, first.passed, second.passed) == (True, True, True)  # limits 15 and 32.5 deg at L/V = 20 s
    assert [v.passed for v in criteria.zigzag(zig, L, L / 8.0, 10.0, 10.0)] == [True, False, False]
    assert [v.passed for v in criteria.zigzag(zig, L, L / 8.0, 20.0, 20.0)] == [True]
    assert [v.passed for v in criteria.zigzag(zig, L, L / 8.0, 15.0, 15.0)] == [None]


# ---- the Mariner through the runner ----

@pytest.fixture(scope="module")
def mariner(fmus) -> Path:
    return fmus["MarinerShip"]


@pytest.fixture(scope="module")
def turn(mariner) -> manoeuvres.Result:
    return manoeuvres.turning_circle(mariner, rudder=35.0, side="starboard")


@pytest.fixture(scope="module")
def zigzag_10(mariner) -> manoeuvres.Result:
    return manoeuvres.zigzag(mariner, rudder=10.0, heading=10.0, side="starboard")


def test_the_trimmed_approach_is_straight_on_the_mariner_s_port_rudder(turn, zigzag_10):
    """The Mariner's propeller turns it to starboard; about 1.1 deg of port rudder holds its course."""
    for result in (turn, zigzag_10):
        assert math.degrees(result.trim) == pytest.approx(-1.1, abs=0.1)
        execute = np.searchsorted(result.track.time, result.track.execute_time)
        last = slice(execute - 100, execute + 1)  # the last 10 s of the approach
        turning = np.diff(result.track.psi[last]) / np.diff(result.track.time[last])
        assert abs(DenseTrack(result.track).rate("psi", result.track.execute_time)) < 1e-9  # rad/s, at the execute
        assert np.max(np.abs(turning)) < 2e-5  # and hardly any before; with the rudder amidships about 1.4e-3
        assert result.speed == pytest.approx(7.7175, rel=1e-3)
        assert result.notes == []


def test_the_steady_diameter_is_twice_the_speed_over_the_yaw_rate_of_the_steady_turn(turn):
    """In a steady turn the ship's course turns at r = psi_dot, so its track is a circle of diameter 2 U / r:
    the diameter read from two positions half a turn apart agrees with the one from the speed and yaw rate."""
    dense = DenseTrack(turn.track)
    t = turn.reading.events["720 deg"]
    assert turn.figures["steady_diameter"] == pytest.approx(2.0 * dense.at("speed", t) / dense.rate("psi", t),
                                                            rel=1e-3)
    assert turn.figures["speed_loss"] > 0.0  # the hull's drag in the turn


def test_at_another_approach_speed_the_mariner_turns_on_the_same_circle_in_its_own_time_scale(mariner, turn):
    """The approach speed sets the Mariner's U0. Its forces are those of the prime system at the actual speed,
    so its steady turn is the same circle at any speed, and the manoeuvre takes the time L / V sets; only the
    steering gear (1 s, 5 deg/s at any speed) keeps the start of the turn from scaling exactly."""
    slow = manoeuvres.turning_circle(mariner, speed=5.0)
    assert slow.speed == pytest.approx(5.0, rel=1e-3)
    assert slow.figures["steady_diameter"] == pytest.approx(turn.figures["steady_diameter"], rel=1e-9)
    assert slow.figures["speed_loss"] == pytest.approx(turn.figures["speed_loss"], rel=1e-3)
    for key in ("time_90", "time_180"):
        assert slow.figures[key] * slow.speed == pytest.approx(turn.figures[key] * turn.speed, rel=0.01), key
    assert slow.figures["advance"] == pytest.approx(turn.figures["advance"], rel=0.02)
    assert "L/V = 32.19 s" in criteria.table(slow.verdicts, slow.length, slow.speed)


@pytest.mark.parametrize(("model", "kind"), [("MarinerShip", "turning circle"), ("MarinerShip", "10/10 zig-zag"),
                                           ("MarinerShip", "20/20 zig-zag to port"),
                                           ("ContainerShip", "10/10 zig-zag")])
def test_halving_the_step_changes_every_figure_by_less_than_0_1_percent(fmus, model, kind):
    """The events are located between the communication points, and the zig-zag's rudder is reversed at the
    located event: the figures hardly depend on the step, also for the container ship, whose heading turns at
    r cos(phi) as it heels. (Reversed at the communication point after the event instead, the Mariner's
    overshoots change by about 0.6 %.)"""
    def run(step: float) -> dict[str, float]:
        if kind == "turning circle":
            return manoeuvres.turning_circle(fmus[model], rudder=35.0, step=step).figures
        size = 10.0 if kind.startswith("10") else 20.0
        side = "port" if "port" in kind else "starboard"
        return manoeuvres.zigzag(fmus[model], rudder=size, heading=size, side=side, step=step).figures

    coarse, fine = run(0.1), run(0.05)
    for key, value in coarse.items():
        assert abs(fine[key] / value - 1.0) < 1e-3, key  # what MSC.137(76) studies need ...
        assert abs(fine[key] / value - 1.0) < 1e-6, key  # ... and what locating the events gives


# ---- what the runner refuses, and how ----

def test_a_model_without_the_rudder_input_is_refused_with_the_inputs_it_has(fmus):
    with pytest.raises(manoeuvres.ManoeuvreError, match=r"has no input 'delta_c' \(its inputs: tau_u, tau_r.*--input"):
        manoeuvres.turning_circle(fmus["Ship3DOF"], rudder=35.0)
    with pytest.raises(manoeuvres.ManoeuvreError, match=r"has no input 'rudder'.*name one of them"):
        manoeuvres.zigzag(fmus["MarinerShip"], rudder_input="rudder")


def test_a_named_input_that_is_no_angle_runs_without_verdicts(fmus):
    """Ship3DOF's yaw moment standing in for a rudder: the figures, but no MSC.137(76) verdict."""
    result = manoeuvres.zigzag(fmus["Ship3DOF"], rudder=0.5, heading=20.0, rudder_input="tau_r", length=1.255,
                               start_values={"tau_u": 2.0, "tau_r": 0.0}, execute_time=8.0, approach="initial")
    assert result.figures["first_overshoot"] > 0.0
    assert [v.passed for v in result.verdicts] == [None]
    assert "not an angle" in result.verdicts[0].criterion


@pytest.mark.parametrize(("model", "rudder", "start", "limit"), [
    ("MarinerShip", 45.0, {}, "40 deg"), ("MarinerShip", 35.0, {"delta_max": 0.5}, "28.6479 deg"),
    ("ContainerShip", 35.0, {}, "10 deg")])
def test_a_rudder_beyond_the_model_s_limit_is_refused_before_the_run(fmus, model, rudder, start, limit):
    with pytest.raises(manoeuvres.ManoeuvreError, match=rf"beyond the model's limit of {limit} \(the model's "
                                                        r"parameter delta_max\)"):
        manoeuvres.turning_circle(fmus[model], rudder=rudder, start_values=start)


def test_a_ship_whose_rudder_stops_short_of_35_deg_is_judged_on_its_largest(fmus):
    """MSC.137(76): 35 deg, or the largest rudder angle permissible at the test speed (the container ship's
    steering gear stops at 10 deg)."""
    result = manoeuvres.turning_circle(fmus["ContainerShip"], rudder=10.0)
    assert [v.passed is not None for v in result.verdicts] == [True, True]


def test_a_zigzag_that_never_reaches_its_switch_angle_stops_at_the_time_limit_and_keeps_its_track(mariner):
    """Half a degree of port rudder does not overcome the propeller's pull to starboard: after the second
    execute the heading never comes back to 20 deg to port."""
    with pytest.raises(manoeuvres.ManoeuvreError, match=r"never reached its switch angle of 20 deg to port for "
                                                        r"the third execute.*time limit of 900 s") as error:
        manoeuvres.zigzag(mariner, rudder=0.5, heading=20.0, time_limit=900.0)
    track = error.value.track
    assert track.time[-1] == pytest.approx(track.execute_time + 900.0, abs=0.2)
    assert len(track.breaks) == 2  # the execute and the second execute happened
    with pytest.raises(manoeuvres.ManoeuvreError, match=r"never reached its switch angle of 10 deg to starboard "
                                                        r"for the second execute.*time limit of 20 s"):
        manoeuvres.zigzag(mariner, time_limit=20.0)


def test_a_ship_that_turns_away_from_its_rudder_stops_the_run_and_names_the_sign_convention(mariner):
    """Told that a positive delta_c turns it to port, the runner puts the Mariner's rudder the wrong way."""
    wrong = (r"with the rudder to starboard the ship turned 90 deg to port: either a positive delta_c turns this "
             r"model to starboard, not port \(say so with --positive-rudder starboard\)")
    with pytest.raises(manoeuvres.ManoeuvreError, match=wrong):
        manoeuvres.turning_circle(mariner, positive_rudder="port")
    with pytest.raises(manoeuvres.ManoeuvreError, match=r"with the rudder to port the ship turned 10 deg to starboard"):
        manoeuvres.zigzag(mariner, side="port", positive_rudder="port")


@pytest.mark.parametrize(("options", "message"), [
    ({"execute_time": 60.05}, r"execute at t = 60.05 s must be a positive whole number of communication steps"),
    ({"approach": "cold"}, r"approach = 'cold'; use 'trim' or 'initial'"),
    ({"speed": -3.0}, r"approach speed -3.0 m/s must be > 0"),
    ({"rudder": 0.0}, r"a positive amount put to one side, not 0.0"),
])
def test_settings_that_make_no_manoeuvre_are_refused_by_name(mariner, options, message):
    options = dict(options)
    rudder = options.pop("rudder", 35.0)
    with pytest.raises(manoeuvres.ManoeuvreError, match=message):
        manoeuvres.turning_circle(mariner, rudder=rudder, **options)


# ---- the command line and the figures drawn ----

def vesselfmu(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vesselfmu", *args], capture_output=True, text=True,
                          cwd=REPOSITORY)


def test_the_command_line_prints_the_issue_s_json_keys_and_the_verdict_table(mariner, zigzag_10):
    run = vesselfmu("manoeuvre", "zigzag", str(mariner), "--rudder", "10", "--heading", "10", "--json")
    assert run.returncode == 0, run.stderr
    printed = json.loads(run.stdout)
    for key in ("first_overshoot", "second_overshoot", "initial_turning_time", "time_to_check"):
        assert printed[key] == pytest.approx(zigzag_10.figures[key], rel=1e-12), key
    assert printed["units"]["first_overshoot"] == "deg" and printed["units"]["time_to_check"] == "s"
    assert "MSC.137(76): L = 160.93 m" in run.stderr and "10/10 first overshoot" in run.stderr
    run = vesselfmu("manoeuvre", "turning-circle", str(mariner), "--rudder", "35", "--side", "port", "--json")
    assert set(figures.TURNING_CIRCLE_KEYS) <= set(json.loads(run.stdout))
    assert "tactical diameter <= 5 L" in run.stderr


def test_the_command_line_says_what_to_fix_and_fails(fmus):
    run = vesselfmu("manoeuvre", "turning-circle", str(fmus["Ship3DOF"]))
    assert run.returncode == 1
    assert "has no input 'delta_c'" in run.stderr and "--input" in run.stderr


def test_the_turning_circle_is_drawn_in_ship_lengths_with_its_figures_marked(turn):
    import matplotlib

    matplotlib.use("Agg")
    fig = turn.plot()
    path = fig.axes[0]
    marks = {line.get_gid(): line for line in path.get_lines()}
    L = turn.length
    np.testing.assert_allclose([marks["90 deg"].get_xdata()[0], marks["90 deg"].get_ydata()[0]],
                               [turn.figures["transfer"] / L, turn.figures["advance"] / L], rtol=1e-9)
    assert marks["180 deg"].get_xdata()[0] == pytest.approx(turn.figures["tactical_diameter"] / L)
    labels = {text.get_gid(): text.get_text() for text in path.texts}
    assert labels["tactical diameter label"] == f"tactical diameter {turn.figures['tactical_diameter'] / L:.2f} L"


def test_the_zigzag_is_drawn_with_its_overshoots_marked(zigzag_10):
    import matplotlib

    matplotlib.use("Agg")
    ax = zigzag_10.plot().axes[0]
    labels = {text.get_gid(): text.get_text() for text in ax.texts}
    assert f"{zigzag_10.figures['first_overshoot']:.1f} deg" in labels["first_overshoot label"]
    assert f"{zigzag_10.figures['second_overshoot']:.1f} deg" in labels["second_overshoot label"]
    heading = next(line for line in ax.get_lines() if line.get_gid() == "heading change")
    assert np.max(heading.get_ydata()) == pytest.approx(10.0 + zigzag_10.figures["first_overshoot"], abs=1e-3)
