"""NavigationSensors: its measurements are the seeded recursions its documentation states, sampled on each
sensor's grid, held between updates, delayed by the GNSS latency; its noise, biases and dropouts have the
statistics of their parameters; the same seed gives the same bits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_generators import autocorrelation_time, uniform_draws

from vesselfmu.runner import FMUError, simulate

MODEL = "NavigationSensors"
QUIET = {"gnss_noise_std": 0.0, "gnss_bias_std": 0.0, "gyro_noise_std": 0.0, "gyro_bias_std": 0.0,
         "rot_noise_std": 0.0, "log_noise_std": 0.0}
STREAMS = {"gnss_noise_x": 1, "gnss_noise_y": 2, "gnss_bias_x": 3, "gnss_bias_y": 4, "gnss_fix": 5,
           "gyro_noise": 6, "gyro_bias": 7, "rot_noise": 8, "log_noise": 9}


def normals(seed: int, stream: str, n: int) -> np.ndarray:
    """Box-Muller on the pairs of SplitMix64 uniforms of a stream: draw k of the stream belongs to sample k."""
    u = uniform_draws(seed, STREAMS[stream], 2 * n)
    return np.sqrt(-2.0 * np.log(1.0 - u[0::2])) * np.cos(2.0 * math.pi * u[1::2])


def bias(seed: int, stream: str, n: int, std: float, time_constant: float, period: float) -> np.ndarray:
    """b_0 = s m_0, b_k = phi b_(k-1) + s sqrt(1 - phi^2) m_k, phi = exp(-period / T): stationary from the start."""
    m = normals(seed, stream, n)
    phi = math.exp(-period / time_constant)
    b = np.empty(n)
    b[0] = std * m[0]
    for k in range(1, n):
        b[k] = phi * b[k - 1] + std * math.sqrt(1.0 - phi**2) * m[k]
    return b


def fixes(seed: int, n: int, rate: float, duration: float, period: float) -> np.ndarray:
    p, q = 1.0 - math.exp(-rate * period), 1.0 - math.exp(-period / duration)
    u = uniform_draws(seed, STREAMS["gnss_fix"], n)
    fix = np.ones(n, dtype=bool)
    for k in range(1, n):
        fix[k] = u[k] >= p if fix[k - 1] else u[k] < q
    return fix


def truth(t: np.ndarray | float) -> dict[str, np.ndarray]:
    """A ship's true motion to measure: turning, speeding up."""
    t = np.asarray(t, dtype=float)
    return {"x": 3.0 * t + 20.0 * np.sin(0.05 * t), "y": -2.0 * t + 0.01 * t**2, "psi": 0.4 + 0.8 * np.sin(0.03 * t),
            "r": 0.024 * np.cos(0.03 * t), "sog": 5.0 + 0.01 * t}


def run(fmus, start: dict, *, duration: float, h: float, inputs=()) -> np.ndarray:
    return simulate(fmus[MODEL], stop_time=duration, step_size=h, start_values=start, inputs=inputs)


def test_every_output_is_the_seeded_recursion_sampled_on_its_grid_held_and_delayed(fmus):
    """An independent recomputation: sample k of a sensor of period T is due at k T and taken at the end of
    the step that reaches it, from the inputs held over that step (here set at k T - h); GNSS sample k is
    shown from k T + latency on, and without a fix the last fix stays, with gnss_valid false."""
    h, duration, seed = 0.1, 400.0, 5
    periods = {"gnss": 0.5, "gyro": 0.2, "rot": 0.1, "log": 1.0}
    p = {"seed": seed, "gnss_period": 0.5, "gnss_latency": 0.3, "gnss_noise_std": 0.7, "gnss_bias_std": 2.0,
         "gnss_bias_time_constant": 40.0, "gnss_dropout_rate": 0.05, "gnss_dropout_duration": 3.0,
         "gyro_period": 0.2, "gyro_noise_std": 0.01, "gyro_bias_std": 0.02, "gyro_bias_time_constant": 60.0,
         "rot_period": 0.1, "rot_noise_std": 0.001, "log_period": 1.0, "log_noise_std": 0.05}
    steps = int(round(duration / h))
    schedule = [(k * h, {n: float(v) for n, v in truth(k * h).items()}) for k in range(steps)]
    r = run(fmus, p, duration=duration, h=h, inputs=schedule)
    t = r["time"]

    def sampled(name: str, count: int) -> np.ndarray:
        """The truth each sample of a sensor saw: the inputs of the step that ends on its grid time."""
        return truth(np.maximum(np.arange(count) * periods[name] - h, 0.0))

    # GNSS
    n = int(round(duration / periods["gnss"])) + 1
    seen = sampled("gnss", n)
    fix = fixes(seed, n, 0.05, 3.0, 0.5)
    north = seen["x"] + bias(seed, "gnss_bias_x", n, 2.0, 40.0, 0.5) + 0.7 * normals(seed, "gnss_noise_x", n)
    east = seen["y"] + bias(seed, "gnss_bias_y", n, 2.0, 40.0, 0.5) + 0.7 * normals(seed, "gnss_noise_y", n)
    shown = np.floor((t - 0.3) / 0.5 + 1e-9).astype(int).clip(0)  # the last sample released by time t
    last_fix = np.maximum.accumulate(np.where(fix, np.arange(n), 0))  # the last sample with a fix, up to k
    np.testing.assert_allclose(r["gnss_x"], north[last_fix[shown]], rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(r["gnss_y"], east[last_fix[shown]], rtol=0.0, atol=1e-9)
    np.testing.assert_array_equal(r["gnss_valid"], fix[shown])
    assert 0.05 < 1.0 - r["gnss_valid"].mean() < 0.5  # dropouts happened, and ended
    # gyro compass, rate of turn, speed log: no latency
    for name, output, quantity, std, noise in (("gyro", "gyro_psi", "psi", 0.01, "gyro_noise"),
                                               ("rot", "rot_r", "r", 0.001, "rot_noise"),
                                               ("log", "log_speed", "sog", 0.05, "log_noise")):
        n = int(round(duration / periods[name])) + 1
        measured = sampled(name, n)[quantity] + std * normals(seed, noise, n)
        if name == "gyro":
            measured = np.mod(measured + bias(seed, "gyro_bias", n, 0.02, 60.0, 0.2), 2.0 * math.pi)
        k = np.floor(t / periods[name] + 1e-9).astype(int)
        np.testing.assert_allclose(r[output], measured[k], rtol=0.0, atol=1e-9, err_msg=output)


def test_a_change_of_the_truth_appears_at_the_next_grid_time_plus_the_latency(fmus):
    """x jumps at t = 5.0 (set before the step from 5.0): the GNSS sample due at 5 s was taken at the end of
    the step from 4.9, before the jump; the one due at 6 s sees it and is shown 0.3 s later, at 6.3 s."""
    start = QUIET | {"gnss_period": 1.0, "gnss_latency": 0.3, "x": 0.0}
    r = run(fmus, start, duration=10.0, h=0.1, inputs=[(5.0, {"x": 100.0})])
    jump = r["time"][np.flatnonzero(r["gnss_x"] == 100.0)[0]]
    assert jump == pytest.approx(6.3)
    assert np.all(r["gnss_x"][r["time"] < 6.3 - 1e-9] == 0.0)


def test_outputs_hold_between_updates_and_change_only_at_them(fmus):
    start = {"gnss_period": 2.0, "gnss_latency": 0.0, "gyro_period": 0.5, "rot_period": 0.3, "log_period": 1.5}
    r = run(fmus, start, duration=60.0, h=0.1)
    for output, period in (("gnss_x", 2.0), ("gyro_psi", 0.5), ("rot_r", 0.3), ("log_speed", 1.5)):
        changed = r["time"][1:][np.diff(r[output]) != 0.0]
        phase = np.mod(changed / period + 1e-9, 1.0)
        assert np.all(phase < 1e-6), output  # only on the sensor's grid
        assert len(changed) >= 0.9 * (60.0 / period), output  # and there, with noise, nearly always


@pytest.mark.parametrize(("output", "truth_name", "std_name"), [
    ("gnss_x", "x", "gnss_noise_std"), ("gnss_y", "y", "gnss_noise_std"), ("gyro_psi", "psi", "gyro_noise_std"),
    ("rot_r", "r", "rot_noise_std"), ("log_speed", "sog", "log_noise_std")])
def test_the_white_noise_has_its_standard_deviation_and_no_memory(fmus, output, truth_name, std_name):
    std = {"gnss_noise_std": 0.8, "gyro_noise_std": 0.003, "rot_noise_std": 0.002, "log_noise_std": 0.1}[std_name]
    period = {"gnss_x": 1.0, "gnss_y": 1.0, "gyro_psi": 0.1, "rot_r": 0.1, "log_speed": 1.0}[output]
    start = QUIET | {std_name: std, "gnss_latency": 0.0, "x": 30.0, "y": -4.0, "psi": 2.0, "r": 0.01, "sog": 6.0}
    r = run(fmus, start, duration=20000 * period, h=period)
    error = r[output][1:] - start[truth_name]
    assert error.std() == pytest.approx(std, rel=0.03)
    assert abs(error.mean()) < 4.0 * std / math.sqrt(len(error))
    assert abs(np.corrcoef(error[:-1], error[1:])[0, 1]) < 0.03


@pytest.mark.slow
@pytest.mark.parametrize(("output", "truth_name", "prefix", "period"), [
    ("gnss_x", "x", "gnss", 1.0), ("gnss_y", "y", "gnss", 1.0), ("gyro_psi", "psi", "gyro", 1.0)])
def test_the_bias_has_its_spread_and_its_correlation_time(fmus, output, truth_name, prefix, period):
    """Var b = s^2 and the autocorrelation s^2 exp(-lag / T_b), fitted over 24 h of samples."""
    std, T = (2.0, 30.0) if prefix == "gnss" else (0.01, 30.0)
    start = QUIET | {f"{prefix}_bias_std": std, f"{prefix}_bias_time_constant": T, f"{prefix}_period": period,
                     "gnss_latency": 0.0, "psi": 1.0}
    r = run(fmus, start, duration=24 * 3600.0, h=period)
    b = r[output] - {"x": 0.0, "y": 0.0, "psi": 1.0}[truth_name]
    assert b.std() == pytest.approx(std, rel=0.05)
    assert autocorrelation_time(b, period, int(T / period)) == pytest.approx(T, rel=0.1)


def test_dropouts_start_at_their_rate_and_last_their_mean_duration(fmus):
    """Per sample of period T a fix is lost with p = 1 - exp(-lambda T) and regained with q = 1 - exp(-T / D):
    a fraction p / (p + q) of the samples has no fix, a dropout lasts T / q, a fix T / p on average."""
    rate, duration, T = 0.05, 5.0, 1.0
    start = QUIET | {"gnss_dropout_rate": rate, "gnss_dropout_duration": duration, "gnss_period": T,
                     "gnss_latency": 0.0}
    valid = run(fmus, start, duration=24 * 3600.0, h=T)["gnss_valid"] != 0.0
    p, q = 1.0 - math.exp(-rate * T), 1.0 - math.exp(-T / duration)
    assert 1.0 - valid.mean() == pytest.approx(p / (p + q), rel=0.05)
    edges = np.flatnonzero(np.diff(valid.astype(int)))
    runs = np.diff(edges)  # alternately lengths of dropouts and of fixes, in samples
    lost_first = not valid[edges[0] + 1]
    dropouts, fixes_between = (runs[0::2], runs[1::2]) if lost_first else (runs[1::2], runs[0::2])
    assert T * dropouts.mean() == pytest.approx(T / q, rel=0.05)
    assert T * fixes_between.mean() == pytest.approx(T / p, rel=0.05)


def test_during_a_dropout_the_position_holds_the_last_fix(fmus):
    start = {"gnss_dropout_rate": 0.1, "gnss_dropout_duration": 4.0, "gnss_latency": 0.0}
    r = run(fmus, start, duration=600.0, h=1.0, inputs=[(k, {"x": 2.0 * k}) for k in range(600)])
    lost = np.flatnonzero(r["gnss_valid"] == 0.0)
    assert len(lost) > 20
    assert np.all(r["gnss_x"][lost] == r["gnss_x"][lost - 1])  # held from the sample before, valid or not
    regained = lost[lost + 1 < len(r)] + 1
    regained = regained[r["gnss_valid"][regained] != 0.0]
    assert np.all(r["gnss_x"][regained] != r["gnss_x"][regained - 1])  # the next fix moves on


def test_the_same_seed_gives_the_same_bits_and_another_seed_another_realisation(fmus):
    def once(seed: int) -> np.ndarray:
        return run(fmus, {"seed": seed, "gnss_dropout_rate": 0.02}, duration=300.0, h=0.1)

    first, again, other = once(3), once(3), once(4)
    assert first.tobytes() == again.tobytes()
    for name in ("gnss_x", "gnss_y", "gyro_psi", "rot_r", "log_speed"):
        assert np.max(np.abs(first[name] - other[name])) > 0.1 * np.ptp(first[name]), name


@pytest.mark.parametrize("h", [0.5, 0.3])
def test_the_errors_do_not_depend_on_the_master_s_step(fmus, h):
    """With the truth held, a coarser step (one that lands on the grids, or one that does not and samples
    late) shows, at the times both runs have, the same samples: noise, biases and dropouts advance by the
    sample, not by the step."""
    start = {"gnss_dropout_rate": 0.05, "gnss_period": 1.0, "gnss_latency": 0.2}
    fine = run(fmus, start, duration=300.0, h=0.1)
    coarse = run(fmus, start, duration=300.0, h=h)
    every = int(round(h / 0.1))
    for name in ("gnss_x", "gnss_y", "gnss_valid", "gyro_psi", "rot_r", "log_speed"):
        np.testing.assert_array_equal(coarse[name], fine[name][::every], err_msg=name)


def test_a_latency_of_more_than_14_gnss_periods_is_refused_by_name(fmus):
    with pytest.raises(FMUError, match=r"gnss_latency = 15 s is 15 GNSS periods"):
        run(fmus, {"gnss_latency": 15.0, "gnss_period": 1.0}, duration=1.0, h=0.1)
    run(fmus, {"gnss_latency": 14.0, "gnss_period": 1.0}, duration=1.0, h=0.1)  # the most it holds
