"""The 6-DOF and 5-DOF FMUs: nesting, attitude through the vertical, energy, and their own bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import random_vessels
from conftest import SPATIAL_MODELS
from reference import vehicle6dof_reference as reference

from vesselfmu.runner import FMU, FMUError, simulate

SPATIAL_STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
QUATERNION = ["quat_eta", "quat_eps1", "quat_eps2", "quat_eps3"]
STILL = {name: 0.0 for name in ("tau_u", "tau_p", "tau_q", "tau_r", "tauE_u", "tauE_v", "tauE_w", "tauE_p",
                                "tauE_q", "tauE_r", "current_x", "current_y", "current_z")}


def as_vessel6dof(vehicle: dict[str, float], mass: float = 30.0) -> dict[str, float]:
    """Vessel6DOF parameters that nest Vehicle6DOF (docs/equations.md): diagonal matrices, r_g = 0,
    W = B = rho g nabla and r_b = [0 0 -GM] with GM_T = GM_L = GM."""
    p = {f"MA[{i},{j}]": 0.0 for i in range(1, 7) for j in range(1, 7)}
    p.update({f"D[{i},{j}]": 0.0 for i in range(1, 7) for j in range(1, 7)})
    p.update(m=mass, xg=0.0, yg=0.0, zg=0.0, Ixy=0.0, Ixz=0.0, Iyz=0.0, Ix=0.1, Iy=2.0, Iz=2.0)
    for i in range(1, 4):
        p[f"MA[{i},{i}]"] = vehicle[f"m{i}{i}"] - mass
    for i, inertia in zip(range(4, 7), ("Ix", "Iy", "Iz"), strict=True):
        p[f"MA[{i},{i}]"] = vehicle[f"m{i}{i}"] - p[inertia]
    for i, axis in enumerate("uvwpqr", start=1):
        p[f"D[{i},{i}]"] = vehicle[f"d{i}{i}"]
        p[f"Dn2[{i}]"] = vehicle[f"d{axis}2"]
        p[f"Dn3[{i}]"] = vehicle[f"d{axis}3"]
    buoyancy = vehicle["rho"] * vehicle["g"] * vehicle["nabla"]
    p.update(W=buoyancy, B=buoyancy, xb=0.0, yb=0.0, zb=-vehicle["GM_T"], A_Fw=0.0, A_Lw=0.0)
    return p


@pytest.mark.parametrize("seed", [31, 32])
def test_vehicle6dof_is_vessel6dof_with_diagonal_matrices_and_neutral_buoyancy(fmus, seed):
    rng = np.random.default_rng(seed)
    vehicle = random_vessels.spatial_parameters("Vehicle6DOF", rng)
    vehicle["GM_L"] = vehicle["GM_T"]
    vessel = as_vessel6dof(vehicle)
    x0 = random_vessels.spatial_initial_state("Vehicle6DOF", rng)
    names = ["tau_u", "tau_p", "tau_q", "tau_r", "tauE_u", "tauE_v", "tauE_w", "current_x", "current_y", "current_z"]
    schedule = random_vessels.spatial_input_schedule("Vehicle6DOF", rng, 120.0, 0.05, names)
    a = simulate(fmus["Vehicle6DOF"], stop_time=120.0, step_size=0.05, start_values={**vehicle, **x0},
                 inputs=schedule, outputs=SPATIAL_STATES)
    b = simulate(fmus["Vessel6DOF"], stop_time=120.0, step_size=0.05, start_values={**vessel, **x0},
                 inputs=schedule, outputs=SPATIAL_STATES)
    for name in SPATIAL_STATES:
        scale = max(1.0, float(np.max(np.abs(a[name]))))
        assert np.max(np.abs(a[name] - b[name])) < 1e-9 * scale, name
    assert np.ptp(a["x"]) > 10.0  # it travelled


def vertical_loop(path, model: str) -> tuple[np.ndarray, dict[str, float], dict[str, float]]:
    """A vehicle pitching over at 0.5 rad/s with forward speed, without pitch damping or restoring:
    theta passes +-90 deg after about 3 s, and again and again."""
    if model == "Vehicle6DOF":
        params = {"GM_L": 0.0, "GM_T": 0.0, "d55": 0.0, "dq2": 0.0}
    else:
        params = {"W": 306.0, "zg": 0.0, "D[5,5]": 0.0, "D[3,5]": 0.0, "D[5,3]": 0.0, "Dn2[5]": 0.0}
    x0 = {"u": 1.0, "q": 0.5, "psi": 0.3}
    result = simulate(path, stop_time=10.0, step_size=0.01, start_values={**STILL, **params, **x0},
                      outputs=SPATIAL_STATES + QUATERNION)
    return result, params, x0


@pytest.mark.parametrize("model", ["Vessel6DOF", "Vehicle6DOF"])
def test_a_vertical_loop_passes_theta_90_deg_with_a_unit_quaternion(fmus, model):
    result, params, x0 = vertical_loop(fmus[model], model)
    fields = result.dtype.names
    assert all(np.all(np.isfinite(result[n])) for n in fields)
    norm = sum(result[n] ** 2 for n in QUATERNION)
    assert np.max(np.abs(np.sqrt(norm) - 1.0)) < 1e-12
    # pitch went through the vertical: the nose pointed straight up at some instant
    up = np.flatnonzero(np.abs(result["theta"]) > math.radians(89.0))
    assert up.size > 0
    # and before it, the Euler-angle reference (singular there) agrees
    away = result["time"] < result["time"][up[0]] - 0.5
    names = [n for n in reference.STATE_NAMES[model]]
    with FMU(fmus[model]) as fmu:
        defaults = {v.name: float(v.start) for v in fmu.description.modelVariables if v.causality == "parameter"}
    inputs = {v: 0.0 for v in STILL}
    if model == "Vessel6DOF":
        inputs.update(tau_v=0.0, tau_w=0.0, wind_speed=0.0, wind_direction=0.0)
    expected = reference.simulate(model, {**defaults, **params}, x0, [(0.0, inputs)], result["time"][away])
    for k, name in enumerate(names):
        assert np.max(np.abs(result[name][away] - expected[:, k])) < 1e-7, name


@pytest.mark.parametrize("model", ["Vessel6DOF", "Vehicle6DOF"])
def test_euler_angle_outputs_follow_the_quaternion_after_the_vertical(fmus, model):
    """After the loop the attitude is still a proper rotation: the Euler angles rebuild the quaternion."""
    result, _, _ = vertical_loop(fmus[model], model)
    for row in result[::10]:
        phi, theta, psi = row["phi"], row["theta"], row["psi"]
        c = np.cos(np.array([phi, theta, psi]) / 2)
        s = np.sin(np.array([phi, theta, psi]) / 2)
        q = np.array([c[0] * c[1] * c[2] + s[0] * s[1] * s[2], s[0] * c[1] * c[2] - c[0] * s[1] * s[2],
                      c[0] * s[1] * c[2] + s[0] * c[1] * s[2], c[0] * c[1] * s[2] - s[0] * s[1] * c[2]])
        fmu_q = np.array([row[n] for n in QUATERNION])
        assert min(np.max(np.abs(q - fmu_q)), np.max(np.abs(q + fmu_q))) < 1e-6


def kinetic_energies(model: str, params: dict[str, float], result: np.ndarray) -> np.ndarray:
    """1/2 nu^T M nu along a trajectory, M from the independent reference."""
    nu_names = ["u", "v", "w", "q", "r"] if model == "Vehicle5DOF" else ["u", "v", "w", "p", "q", "r"]
    return np.array([reference.kinetic_energy(model, params, np.array([row[n] for n in nu_names]))
                     for row in result])


@pytest.mark.parametrize("model", SPATIAL_MODELS)
def test_kinetic_energy_never_increases_without_forcing_or_restoring(fmus, model):
    rng = np.random.default_rng(41)
    params = random_vessels.spatial_parameters(model, rng)
    if model == "Vessel6DOF":
        params.update(W=300.0, B=300.0, xb=params["xg"], yb=params["yg"], zb=params["zg"], A_Fw=0.0, A_Lw=0.0,
                      **{"G[3,3]": 0.0, "G[4,4]": 0.0, "G[5,5]": 0.0})
    else:
        params.update({k: 0.0 for k in ("GM_L", "GM_T") if k in params})
    x0 = random_vessels.spatial_initial_state(model, rng)
    with FMU(fmus[model]) as fmu:
        inputs = {v.name: 0.0 for v in fmu.description.modelVariables if v.causality == "input"}
    result = simulate(fmus[model], stop_time=60.0, step_size=0.05, start_values={**params, **x0, **inputs})
    energy = kinetic_energies(model, params, result)
    assert energy[-1] < 0.5 * energy[0]
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])


def undamped(model: str, params: dict[str, float]) -> dict[str, float]:
    zero = [n for n in params if n.startswith(("D[", "Dn2[", "Dn3[", "G["))] if model == "Vessel6DOF" else [
        n for n in params if n.startswith("d") or n in ("GM_L", "GM_T")]
    p = {**params, **dict.fromkeys(zero, 0.0)}
    if model == "Vessel6DOF":
        p.update(W=300.0, B=300.0, xb=p["xg"], yb=p["yg"], zb=p["zg"], A_Fw=0.0, A_Lw=0.0)
    return p


@pytest.mark.parametrize("model", SPATIAL_MODELS)
def test_without_damping_kinetic_energy_is_conserved_because_c_is_skew_symmetric(fmus, model):
    """dE/dt = nu^T M nu_dot = -nu^T C(nu) nu, zero exactly when C(nu) = -C(nu)^T (3.34)."""
    rng = np.random.default_rng(43)
    params = undamped(model, random_vessels.spatial_parameters(model, rng))
    x0 = random_vessels.spatial_initial_state(model, rng)
    with FMU(fmus[model]) as fmu:
        inputs = {v.name: 0.0 for v in fmu.description.modelVariables if v.causality == "input"}
    result = simulate(fmus[model], stop_time=30.0, step_size=0.05,
                      start_values={**params, **x0, **inputs, "max_step": 0.002})
    energy = kinetic_energies(model, params, result)
    assert np.max(np.abs(energy - energy[0])) < 1e-9 * energy[0]
    assert np.ptp(result["w"]) > 1e-3  # the motion exchanged energy between the axes


@pytest.mark.parametrize("model", ["Vessel6DOF", "Vehicle6DOF"])
def test_a_neutrally_buoyant_vehicle_at_rest_stays_at_rest(fmus, model):
    params = {"W": 306.0, "zg": 0.0} if model == "Vessel6DOF" else {}
    result = simulate(fmus[model], stop_time=60.0, step_size=0.05, start_values={**STILL, **params})
    for name in SPATIAL_STATES:
        assert np.max(np.abs(result[name])) == 0.0, name


def test_a_positively_buoyant_remus_rises(fmus):
    """REMUS 100 weighs 299 N and displaces 306 N: without thrust it floats up (z decreases)."""
    result = simulate(fmus["Vessel6DOF"], stop_time=30.0, step_size=0.05, start_values={**STILL, "zg": 0.0})
    assert result["z"][-1] < -0.1


NOT_PHYSICAL = [
    ("Vessel6DOF", {"MA[2,6]": 5.0}, "added-mass matrix is not symmetric: MA[6,2] = -1.93 but MA[2,6] = 5"),
    ("Vessel6DOF", {"MA[1,1]": -40.0}, "mass matrix M = M_RB + MA is not positive definite"),
    ("Vessel6DOF", {"D[2,6]": 200.0}, "damping matrix D is not positive semi-definite"),
    ("Vessel6DOF", {"Dn2[5]": -1.0}, "parameter Dn2[5] = -1 is outside its range"),
    ("Vehicle6DOF", {"m44": 0.0}, "parameter m44 = 0 must be > 0"),
    ("Vehicle6DOF", {"d22": -1.0}, "parameter d22 = -1 is outside its range"),
    ("Vehicle5DOF", {"m55": -8.33}, "parameter m55 = -8.33 must be > 0"),
]


@pytest.mark.parametrize(("model", "values", "message"), NOT_PHYSICAL)
def test_a_matrix_or_mass_that_is_not_physical_is_refused_at_initialization(fmus, model, values, message):
    with FMU(fmus[model]) as fmu, pytest.raises(FMUError, match="fmi2ExitInitializationMode") as refused:
        fmu.initialize(values)
    assert message in str(refused.value)


def test_the_5dof_model_stops_with_an_error_near_the_vertical_never_nan(fmus):
    with FMU(fmus["Vehicle5DOF"]) as fmu:
        still = {k: 0.0 for k in STILL if k in fmu.variables}
        fmu.initialize({**still, "q": 0.5, "GM_L": 0.0, "d55": 0.0})
        t = 0.0
        with pytest.raises(FMUError, match="singular at \\+-90 deg; use Vehicle6DOF"):
            while t < 10.0:
                fmu.step(0.05, at=t)
                t += 0.05
                assert all(math.isfinite(x) for x in fmu.get(["theta", "psi", "x", "sog"]))
        theta = fmu.get(["theta"])[0]
    assert math.radians(85) < theta < math.pi / 2
