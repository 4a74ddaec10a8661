"""Disturbance generators: their realisations have the statistics of their spectra and processes,
the same seed gives the same bits, and a manoeuvre changes the waves' frequency, never their phase."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from vesselfmu import spectra
from vesselfmu.runner import simulate

THREE_HOURS = 3.0 * 3600.0
HS, TP = 0.03, 1.0  # a model-scale sea (2.1 m and 8.4 s at 1:70)


def sea(fmus, start: dict, *, h: float = 0.1, duration: float = THREE_HOURS, inputs=()) -> np.ndarray:
    return simulate(fmus["WaveGenerator"], stop_time=duration, step_size=h, start_values=start, inputs=inputs)


def spectrum_start(spectrum: str, n: int, fraction: float = 0.995) -> dict:
    omega_min, omega_max = spectra.energy_range(spectra.wave_spectrum(spectrum, HS, TP), fraction)
    return {"spectrum": spectra.WAVE_SPECTRUM_CODES[spectrum], "Hs": HS, "Tp": TP, "n_components": n,
            "omega_min": omega_min, "omega_max": omega_max}


# ---- waves ----

@pytest.mark.parametrize(("spectrum", "n"), [("pierson-moskowitz", 100), ("jonswap", 100), ("jonswap", 400)])
def test_a_three_hour_sea_has_the_variance_hs_squared_over_16(fmus, spectrum, n):
    zeta = sea(fmus, spectrum_start(spectrum, n))["wave_elevation"]
    assert zeta.var() == pytest.approx(HS**2 / 16.0, rel=0.02)


@pytest.mark.parametrize("spectrum", ["pierson-moskowitz", "jonswap"])
def test_the_periodogram_of_the_elevation_peaks_at_the_peak_frequency(fmus, spectrum):
    start = spectrum_start(spectrum, 200)
    h = 0.1
    zeta = sea(fmus, start, h=h)["wave_elevation"]
    f, power = signal.welch(zeta, fs=1.0 / h, nperseg=2**14)
    omega_peak = 2.0 * math.pi * f[np.argmax(power)]
    spacing = (start["omega_max"] - start["omega_min"]) / start["n_components"]
    # the strongest component is the one nearest the spectrum's maximum, which is at omega_p
    assert abs(omega_peak - spectra.peak_frequency(TP)) <= spacing + 2.0 * math.pi * f[1]


def test_the_sea_repeats_after_the_period_the_helper_gives_and_not_before(fmus):
    """After 2 pi / d_omega every component has turned by 2 pi omega_min / d_omega + 2 pi i: the same sea
    up to one common phase, which is 0 here since the midpoints 4.0, 4.2, ... are multiples of d_omega."""
    start = {"n_components": 50, "omega_min": 3.9, "omega_max": 13.9}
    period = spectra.repeat_period(50, 3.9, 13.9)  # 31.4 s
    h = period / 400
    zeta = sea(fmus, start, h=h, duration=2.0 * period)["wave_elevation"]
    assert np.max(np.abs(zeta[400:] - zeta[:-400])) < 1e-9 * np.max(np.abs(zeta))
    assert np.max(np.abs(zeta[200:] - zeta[:-200])) > 0.1 * np.max(np.abs(zeta))


def single_wave(omega: float, amplitude: float = 0.01, chi_w: float = math.pi) -> dict:
    return {"spectrum": 3, "n_components": 1, "component_omega[1]": omega,
            "component_amplitude[1]": amplitude, "component_phase[1]": 0.3, "chi_w": chi_w}


@pytest.mark.slow
@pytest.mark.parametrize(("chi_w", "what"), [(math.pi, "head sea"), (0.0, "following sea"),
                                              (2.0, "bow quartering")])
def test_a_moving_vessel_meets_the_waves_at_the_encounter_frequency(fmus, chi_w, what):
    omega, u, v = 5.0, 0.4, 0.1
    r = sea(fmus, single_wave(omega, chi_w=chi_w) | {"u": u, "v": v}, h=0.01, duration=120.0)
    beta = chi_w  # psi = 0
    expected = spectra.encounter_frequency(omega, u * math.cos(beta) + v * math.sin(beta))
    got = spectra.dominant_frequency(r["time"], r["wave_elevation"], np.linspace(2.0, 8.0, 6001))
    assert got == pytest.approx(float(expected), abs=2e-3), what
    assert abs(got - omega) > 0.1  # the speed matters


def test_a_change_of_heading_changes_the_frequency_without_a_jump_in_phase(fmus):
    omega, amplitude, h = 5.0, 0.01, 0.01
    turn = [(0.0, {"u": 0.5, "psi": 0.0}), (10.0, {"psi": 2.0}), (20.0, {"u": 0.0})]
    zeta = sea(fmus, single_wave(omega, amplitude), h=h, duration=30.0, inputs=turn)["wave_elevation"]
    fastest = amplitude * float(spectra.encounter_frequency(omega, -0.5))  # head sea at 0.5 m/s
    assert np.max(np.abs(np.diff(zeta))) <= fastest * h * 1.001
    # the frequency did change: at rest (t > 20 s) the wave passes at omega itself
    t = np.arange(len(zeta)) * h
    late = t > 20.0
    at_rest = spectra.dominant_frequency(t[late], zeta[late], np.linspace(4.0, 6.0, 2001))
    assert at_rest == pytest.approx(omega, abs=0.01)


def test_the_wave_load_is_the_load_of_3_25_on_the_elevation_s_slope(fmus):
    """One component: tau_u / (rho g B L T cos beta) is the slope A k sin(theta) whose cosine part is the
    elevation, so (slope / (A k))^2 + (zeta / A)^2 = 1 at every instant."""
    omega, amplitude, chi_w, psi = 4.0, 0.01, 2.5, 0.4
    r = sea(fmus, single_wave(omega, amplitude, chi_w) | {"psi": psi}, h=0.05, duration=20.0)
    rho, g, B, L, T = 1025.0, 9.81, 0.29, 1.255, 0.098
    beta = chi_w - psi
    k = omega**2 / g
    slope = r["tauWave_u"] / (rho * g * B * L * T * math.cos(beta))
    np.testing.assert_allclose(r["tauWave_v"], -rho * g * B * L * T * math.sin(beta) * slope, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(r["tauWave_r"], rho * g * B * L * (L**2 - B**2) * math.sin(2 * beta) * slope**2 / 24,
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose((slope / (amplitude * k)) ** 2 + (r["wave_elevation"] / amplitude) ** 2, 1.0,
                               atol=1e-9)


# ---- current ----

def current(fmus, start: dict, *, h: float, duration: float) -> np.ndarray:
    return simulate(fmus["CurrentGenerator"], stop_time=duration, step_size=h, start_values=start)


def test_the_current_stays_within_its_bounds_and_reaches_them(fmus):
    start = {"speed_mean": 0.1, "speed_std": 0.02, "speed_deviation_max": 0.01, "speed_time_constant": 20.0,
             "direction_std": 0.2, "direction_deviation_max": 0.1, "direction_time_constant": 20.0}
    r = current(fmus, start, h=0.5, duration=THREE_HOURS)
    for name, mean, bound in (("current_speed", 0.1, 0.01), ("current_direction", math.pi / 2, 0.1)):
        deviation = np.abs(r[name] - mean)
        assert deviation.max() <= bound * (1.0 + 1e-12), name
        assert deviation.max() > 0.95 * bound, name  # the bound was active
    np.testing.assert_allclose(np.hypot(r["current_x"], r["current_y"]), r["current_speed"], rtol=1e-12)


def autocorrelation_time(x: np.ndarray, h: float, max_lag: int) -> float:
    """Least-squares fit of exp(-lag / T) to the sample autocorrelation up to max_lag samples."""
    x = x - x.mean()
    lags = np.arange(1, max_lag + 1)
    rho = np.array([np.dot(x[:-k], x[k:]) / np.dot(x, x) for k in lags])
    slope = np.dot(lags * h, np.log(rho)) / np.dot(lags * h, lags * h)
    return -1.0 / slope


@pytest.mark.parametrize("name", ["speed", "direction"])
def test_the_current_s_autocorrelation_time_and_spread_are_its_parameters(fmus, name):
    T, std, h = 30.0, 0.01, 1.0
    start = {f"{name}_time_constant": T, f"{name}_std": std, f"{name}_deviation_max": 10 * std, "speed_mean": 0.2}
    r = current(fmus, start, h=h, duration=24 * 3600.0)
    x = r[f"current_{name}"]
    assert autocorrelation_time(x, h, int(T / h)) == pytest.approx(T, rel=0.1)
    assert x.std() == pytest.approx(std, rel=0.05)


def test_the_current_is_the_same_whatever_step_the_master_takes(fmus):
    coarse = current(fmus, {}, h=0.3, duration=600.0)
    fine = current(fmus, {}, h=0.1, duration=600.0)
    for name in ("current_x", "current_y"):
        np.testing.assert_allclose(fine[name][::3], coarse[name], rtol=0.0, atol=1e-12)


# ---- wind ----

@pytest.mark.parametrize(("spectrum", "start"), [
    ("harris", {}),  # the defaults: 1.2 m/s, Froude-scaled length 25.7 m
    ("norsok", {"gust_spectrum": spectra.GUST_SPECTRUM_CODES["norsok"], "U10": 15.0, "z": 20.0, "omega_min": 0.005,
                "omega_max": 5.0}),
])
def test_the_gust_variance_is_the_integral_of_the_gust_spectrum(fmus, spectrum, start):
    defaults = {"U10": 1.2, "kappa": 0.0026, "harris_length": 25.7, "z": 10.0, "omega_min": 0.01, "omega_max": 10.0}
    p = defaults | start
    density = spectra.gust_spectrum(spectrum, p["U10"], kappa=p["kappa"], L=p["harris_length"], z=p["z"])
    expected = spectra.spectral_moment(density, 0, p["omega_min"], p["omega_max"])
    r = simulate(fmus["WindGenerator"], stop_time=6 * 3600.0, step_size=0.2, start_values=start)
    assert r["gust"].var() == pytest.approx(expected, rel=0.03)
    np.testing.assert_allclose(r["wind_speed"], np.maximum(0.0, p["U10"] + r["gust"]), rtol=1e-14)


def test_the_harris_gust_variance_is_6_68_kappa_u10_squared_over_all_frequencies():
    """The closed form: 4 kappa U10^2 times the integral of (2 + x^2)^(-5/6) over x > 0."""
    U10, kappa = 10.0, 0.0026
    closed = 4.0 * kappa * U10**2 * 2.0 ** (-1.0 / 3.0) * math.sqrt(math.pi) * math.gamma(1.0 / 3.0) / (
        2.0 * math.gamma(5.0 / 6.0))
    assert spectra.spectral_moment(spectra.gust_spectrum("harris", U10, kappa=kappa)) == pytest.approx(closed,
                                                                                                       rel=1e-8)
    assert closed / (kappa * U10**2) == pytest.approx(6.68, abs=0.01)


def test_without_a_gust_spectrum_the_wind_is_steady(fmus):
    r = simulate(fmus["WindGenerator"], stop_time=60.0, step_size=0.1,
                 start_values={"gust_spectrum": 0, "direction_std": 0.0})
    assert np.all(r["wind_speed"] == 1.2) and np.all(r["wind_direction"] == math.pi / 2)


# ---- seeds ----

SEEDED = [("CurrentGenerator", {}), ("WindGenerator", {}), ("WaveGenerator", {"u": 0.3, "psi": 0.2})]


@pytest.mark.parametrize(("model", "start"), SEEDED)
def test_the_same_seed_gives_the_same_bits_and_another_seed_another_realisation(fmus, model, start):
    def run(seed: int) -> np.ndarray:
        return simulate(fmus[model], stop_time=120.0, step_size=0.1, start_values=start | {"seed": seed})

    first, again, other = run(3), run(3), run(4)
    assert first.tobytes() == again.tobytes()
    names = [n for n in first.dtype.names if n != "time" and np.ptp(first[n]) > 0]
    assert names  # something varies
    for n in names:
        assert np.max(np.abs(first[n] - other[n])) > 0.1 * np.ptp(first[n]), n


# ---- the helpers users choose a sea state with ----

def test_the_pierson_moskowitz_spectrum_holds_hs_squared_over_16_and_peaks_at_2_pi_over_tp():
    density = spectra.wave_spectrum("pierson-moskowitz", 2.0, 8.0)
    assert spectra.spectral_moment(density) == pytest.approx(2.0**2 / 16.0, rel=1e-9)
    omega = np.linspace(0.3, 2.0, 170001)
    assert omega[np.argmax(density(omega))] == pytest.approx(spectra.peak_frequency(8.0), abs=1e-4)


def test_wave_settings_give_a_sea_that_does_not_repeat_within_the_duration_and_holds_the_energy():
    settings = spectra.wave_settings(0.03, 1.0, duration=240.0)
    assert spectra.repeat_period(settings["n_components"], settings["omega_min"], settings["omega_max"]) >= 240.0
    held = spectra.elevation_variance("jonswap", 0.03, 1.0, 3.3, settings["omega_min"], settings["omega_max"])
    assert held == pytest.approx(0.995 * spectra.elevation_variance("jonswap", 0.03, 1.0), rel=1e-6)
    with pytest.raises(ValueError, match="needs .* components; WaveGenerator holds 1000"):
        spectra.wave_settings(0.03, 1.0, duration=3 * 3600.0)


# ---- the realisation itself, recomputed independently ----

MASK = (1 << 64) - 1
GOLDEN_GAMMA = 0x9E3779B97F4A7C15


def splitmix_mix(z: int) -> int:
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def uniform_draws(seed: int, stream: int, n: int) -> np.ndarray:
    """The first n uniforms of a stream, as SplitMix64 (Steele, Lea, Flood 2014) gives them at random access."""
    key = splitmix_mix((splitmix_mix((((seed & 0xFFFFFFFF) << 32 | stream) + GOLDEN_GAMMA) & MASK)
                        + GOLDEN_GAMMA) & MASK)
    return np.array([(splitmix_mix((key + (k + 1) * GOLDEN_GAMMA) & MASK) >> 11) * 2.0**-53 for k in range(n)])


@pytest.mark.parametrize(("u", "psi"), [(0.0, 0.0), (0.6, 0.4), (-0.3, 2.5)])
def test_the_sea_is_the_sum_of_its_components_with_the_seeds_phases_at_their_encounter_frequencies(fmus, u, psi):
    """zeta(t) = sum A_i cos(phi_i + omega_e,i t): amplitudes from the spectrum, phases from the seed's
    stream 1, frequencies shifted by the vessel's speed along the waves; the FMU gets there by turning
    phasors with rotation factors from a recurrence, over 2000 steps."""
    n, seed, h, steps = 300, 11, 0.05, 2000
    start = spectrum_start("jonswap", n) | {"seed": seed, "u": u, "psi": psi}
    r = sea(fmus, start, h=h, duration=steps * h)
    omega, amplitude = spectra.wave_components("jonswap", HS, TP, 3.3, n, start["omega_min"], start["omega_max"])
    phases = 2.0 * math.pi * uniform_draws(seed, 1, n)
    chi_w = 2.356194490192345  # the default direction
    omega_e = spectra.encounter_frequency(omega, u * math.cos(chi_w - psi))
    zeta = np.cos(phases[None, :] + np.outer(r["time"], omega_e)) @ amplitude
    np.testing.assert_allclose(r["wave_elevation"], zeta, rtol=0.0, atol=1e-10 * HS)


def test_the_current_speed_is_the_exact_gauss_markov_recursion_on_its_grid(fmus):
    """d_{k+1} = phi d_k + std sqrt(1 - phi^2) n_k with phi = exp(-sample_time / T), n_k Box-Muller normals
    of the seed's stream 1, reflected at +-deviation_max; linear between grid points."""
    seed, T, std, bound, ts, mean = 4, 5.0, 0.01, 0.015, 0.1, 0.05
    start = {"seed": seed, "speed_mean": mean, "speed_std": std, "speed_time_constant": T,
             "speed_deviation_max": bound, "sample_time": ts}
    r = current(fmus, start, h=0.25, duration=300.0)
    n_grid = 3001
    u = uniform_draws(seed, 1, 2 * n_grid)
    normal = np.sqrt(-2.0 * np.log(1.0 - u[0::2])) * np.cos(2.0 * math.pi * u[1::2])
    phi = math.exp(-ts / T)
    d = np.zeros(n_grid + 1)
    for k in range(n_grid):
        x = phi * d[k] + std * math.sqrt(1.0 - phi**2) * normal[k]
        y = (x + bound) % (4.0 * bound)
        d[k + 1] = x if abs(x) <= bound else (y - bound if y <= 2.0 * bound else 3.0 * bound - y)
    expected = mean + np.interp(r["time"], np.arange(n_grid + 1) * ts, d)
    np.testing.assert_allclose(r["current_speed"], expected, rtol=0.0, atol=1e-12)
    assert np.max(np.abs(d)) == pytest.approx(bound, rel=0.05)  # the reflection was exercised


def test_the_gust_is_the_sum_of_its_components_with_the_seeds_phases(fmus):
    """u_g(t) = sum a_i cos(phi_i + omega_i t) on logarithmic bins, phases from the seed's stream 1."""
    seed, n = 9, 60
    r = simulate(fmus["WindGenerator"], stop_time=300.0, step_size=0.2,
                 start_values={"seed": seed, "n_components": n})
    omega, amplitude = spectra.gust_components(spectra.gust_spectrum("harris", 1.2, kappa=0.0026, L=25.7), n,
                                               0.01, 10.0)
    phases = 2.0 * math.pi * uniform_draws(seed, 1, n)
    gust = np.cos(phases[None, :] + np.outer(r["time"], omega)) @ amplitude
    np.testing.assert_allclose(r["gust"], gust, rtol=0.0, atol=1e-10 * np.max(np.abs(gust)))
