"""OMSimulator (v3.0.0.post114-gacb56d9, run only where it is on PATH) on the FMUs' interfaces other than an SSP
archive's FMI 2.0 Co-Simulation (tests/interchange/test_ssp.py), each driven by a Lua script on its command line:

- FMI 2.0 Model Exchange in a strongly coupled system (oms_system_sc), integrated by OMSimulator's CVODE (BDF,
  relative tolerance rtol, absolute tolerance rtol times each state's nominal value, 1 here), which also takes the
  communication step as its longest step. Ship3DOF under constant loads follows its own Co-Simulation (RK4 at 1 ms)
  to 10 rtol of each state's scale, at rtol = 1e-4 and 1e-6 (measured: 0.64 and 1.2 rtol); the error falls with
  rtol, so it is OMSimulator's solver that sets it. Ship3DOF and HeadingAutopilot connected in a closed heading
  loop are another matter: OMSimulator evaluates the connections only at the communication points and holds the
  inputs in between, so the loop follows the loop's ODE (the two Model Exchange interfaces integrated as one by
  scipy's DOP853) to first order in the communication step, whatever rtol.
- FMI 3.0 Co-Simulation in a weakly coupled system (oms_system_wc): every output equal to the FMI 2.0
  Co-Simulation's to the 12 digits of OMSimulator's CSV, at h = 1/16 s (where OMSimulator's time sum t += h is
  exact). OMSimulator reads every variable, parameters included, as one value: our array parameters (Ship3DOF's
  wind coefficient tables) must be left out of its results, or the FMU refuses the read, as FMI 3.0 demands of
  an nValues that is not the array's size, and names the function, the array and both sizes.

What does not run is in docs/tools.md: OMSimulator has no FMI 3.0 Model Exchange ("Unsupported FMI version: 3").
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import fmpy
import numpy as np
import pytest
from model_exchange_instances import (
    REFERENCE_MAX_STEP,
    continuous_time,
    derivatives,
    pointer,
    scaled_error,
    states,
)
from omsimulator import needs_omsimulator, omsimulator, read_result
from scipy.integrate import solve_ivp

pytestmark = [pytest.mark.external, needs_omsimulator]

STOP = 60.0  # s: Ship3DOF settles into its steady turn, the heading loop onto its new course
STEP = 0.05  # s: the communication step; in an sc system also CVODE's longest step
LOADS = {"tau_u": 3.0, "tau_r": 0.2}  # N, N.m: a turn at about 0.44 m/s
COURSE = 0.5  # rad: the heading loop's commanded heading
BOUND = 10.0  # times rtol, of a state's scale: CVODE keeps each step's local error below rtol (|x| + 1), and
# over 1200 steps of a damped motion such errors add up to a few of those
SHIP_STATES = ["x", "y", "psi", "u", "v", "r"]
AUTOPILOT_STATES = ["psi_d", "r_d", "a_d", "z_psi"]


def lua_script(path: Path, system: str, fmus: Mapping[str, Path], start_values: Mapping[str, float], *,
               connections: Sequence[tuple[str, str]] = (), step: float = STEP, rtol: float | None = None,
               unrecorded: str | None = None) -> Path:
    """A Lua script that runs the FMUs (by component name) in a root system of the kind "sc" or "wc" from 0 to
    STOP and writes result.csv beside itself; start values and connections by <component>.<variable>."""
    def cref(name: str) -> str:
        return f'"model.root.{name}"'
    lines = [f'oms_setTempDirectory("{path.parent.as_posix()}")', 'oms_newModel("model")',
             f'oms_addSystem("model.root", oms_system_{system})']
    lines += [f'oms_addSubModel({cref(name)}, "{fmu.as_posix()}")' for name, fmu in fmus.items()]
    lines += [f"oms_addConnection({cref(a)}, {cref(b)})" for a, b in connections]
    if unrecorded:
        lines.append(f'oms_removeSignalsFromResults("model", "model.root.{unrecorded}")')
    lines += ['oms_setResultFile("model", "result.csv")', f'oms_setStopTime("model", {STOP!r})']
    if system == "sc":
        lines += [f'oms_setTolerance("model.root", {rtol!r})',
                  f'oms_setVariableStepSize("model.root", 1e-6, 1e-12, {step!r})']
    else:
        lines.append(f'oms_setFixedStepSize("model.root", {step!r})')
    lines.append('oms_instantiate("model")')
    lines += [f"oms_setReal({cref(name)}, {value!r})" for name, value in start_values.items()]
    lines += ['oms_initialize("model")', 'oms_simulate("model")', 'oms_terminate("model")', 'oms_delete("model")']
    path.write_text("\n".join(lines) + "\n")
    return path


def run(script: Path) -> tuple[dict[str, np.ndarray], str]:
    log = omsimulator([script.name], script.parent)
    return read_result(script.parent / "result.csv"), log


def on_grid(result: Mapping[str, np.ndarray]) -> None:
    assert np.allclose(result["time"], np.arange(round(STOP / STEP) + 1) * STEP, rtol=0, atol=1e-9)


def test_cvode_on_model_exchange_follows_the_cosimulation_to_its_tolerance(fmus, tmp_path):
    reference = fmpy.simulate_fmu(str(fmus["Ship3DOF"]), fmi_type="CoSimulation", stop_time=STOP,
                                  output_interval=STEP, output=SHIP_STATES,
                                  start_values={"max_step": REFERENCE_MAX_STEP, **LOADS})
    worst = {}
    for rtol in (1e-4, 1e-6):
        (tmp_path / str(rtol)).mkdir()
        script = lua_script(tmp_path / str(rtol) / "me.lua", "sc", {"ship": fmus["Ship3DOF"]},
                            {f"ship.{k}": v for k, v in LOADS.items()}, rtol=rtol)
        result, log = run(script)
        assert "Final Statistics for 'model.root'" in log and "NumSteps" in log  # CVODE's, not the FMU's solver
        on_grid(result)
        error = scaled_error({n: result[f"ship.{n}"] for n in SHIP_STATES}, reference, SHIP_STATES)
        assert max(error.values()) < BOUND * rtol, (rtol, error)
        worst[rtol] = max(error.values())
    assert worst[1e-4] > 10 * worst[1e-6], worst  # OMSimulator's tolerance sets the error
    assert np.ptp(reference["psi"]) > 10.0 and reference["u"][-1] > 0.3  # the ship turned and made way


def heading_loop(fmus, times: np.ndarray) -> dict[str, np.ndarray]:
    """Ship3DOF's heading closed by HeadingAutopilot (psi, r into the autopilot, its tau_r back) as one ODE: their
    two Model Exchange interfaces, the loop closed at every evaluation of the derivatives, integrated by scipy's
    DOP853 at rtol 1e-11. The states and tau_r at the times."""
    with (continuous_time(fmus["Ship3DOF"], {"tau_u": LOADS["tau_u"]}) as (ship, ship_md),
          continuous_time(fmus["HeadingAutopilot"], {"psi_ref": COURSE}) as (autopilot, autopilot_md)):
        def reference(md, name):
            return next(v.valueReference for v in md.modelVariables if v.name == name)
        measured = [reference(ship_md, n) for n in ("psi", "r")]
        inputs = [reference(autopilot_md, n) for n in ("psi", "r")]
        command, moment = reference(autopilot_md, "tau_r"), reference(ship_md, "tau_r")
        n, m = ship_md.numberOfContinuousStates, autopilot_md.numberOfContinuousStates

        def set_states(t: float, x: np.ndarray) -> None:
            for fmu, part in ((ship, x[:n]), (autopilot, x[n:])):
                fmu.setTime(t)
                fmu.setContinuousStates(pointer(np.ascontiguousarray(part)), len(part))

        def close_loop() -> None:
            autopilot.setReal(inputs, ship.getReal(measured))
            ship.setReal([moment], autopilot.getReal([command]))

        def rhs(t: float, x: np.ndarray) -> np.ndarray:
            set_states(t, x)
            close_loop()
            return np.concatenate([derivatives(ship, n), derivatives(autopilot, m)])

        x = np.concatenate([states(ship, n), states(autopilot, m)])
        rows, tau_r = [], []
        for k, t in enumerate(times):
            if k:
                solution = solve_ivp(rhs, (times[k - 1], t), x, method="DOP853", rtol=1e-11, atol=1e-12)
                assert solution.success, solution.message
                x = solution.y[:, -1]
            set_states(t, x)
            close_loop()
            rows.append(x)
            tau_r.append(autopilot.getReal([command])[0])
    names = [f"ship.{s}" for s in SHIP_STATES] + [f"autopilot.{s}" for s in AUTOPILOT_STATES]
    return {"autopilot.tau_r": np.array(tau_r), **dict(zip(names, np.array(rows).T, strict=True))}


LOOP = [f"ship.{s}" for s in SHIP_STATES] + ["autopilot.z_psi", "autopilot.tau_r"]  # what the loop moves


def test_a_heading_loop_of_two_model_exchange_fmus_converges_at_first_order_in_the_communication_step(
        fmus, tmp_path):
    """OMSimulator's sc system evaluates the connections only when CVODE has returned at a communication point
    (its right-hand side sets the states and reads the derivatives, nothing else), so each FMU sees its connected
    inputs held over a step: the loop follows the loop's ODE to first order in the step, the error halving with
    it, and the Richardson extrapolation of two runs, 2 x(h/2) - x(h), which cancels that order, comes closer."""
    rtol = 1e-8  # CVODE's own error (about 10 rtol) far below the hold's (about 1e-4 at h = 0.05 s)
    runs = {}
    for step in (STEP, STEP / 2):
        (tmp_path / str(step)).mkdir()
        script = lua_script(tmp_path / str(step) / "loop.lua", "sc",
                            {"ship": fmus["Ship3DOF"], "autopilot": fmus["HeadingAutopilot"]},
                            {"ship.tau_u": LOADS["tau_u"], "autopilot.psi_ref": COURSE}, rtol=rtol, step=step,
                            connections=[("ship.psi", "autopilot.psi"), ("ship.r", "autopilot.r"),
                                         ("autopilot.tau_r", "ship.tau_r")])
        result, _ = run(script)
        runs[step] = {k: v[::round(STEP / step)] for k, v in result.items()}  # on the coarse run's grid
        on_grid(runs[step])
    reference = heading_loop(fmus, runs[STEP]["time"])
    coarse, fine = (scaled_error(runs[h], reference, LOOP) for h in (STEP, STEP / 2))
    extrapolated = scaled_error({n: 2 * runs[STEP / 2][n] - runs[STEP][n] for n in LOOP}, reference, LOOP)
    for n in LOOP:
        assert 1.6 < coarse[n] / fine[n] < 2.4, (n, coarse[n], fine[n])
        assert extrapolated[n] < fine[n] / 4, (n, extrapolated[n], fine[n])
    assert abs(reference["ship.psi"][-1] - COURSE) < 0.01  # the loop brought the ship onto its course ...
    assert np.max(np.abs(reference["autopilot.tau_r"])) > 0.3  # ... with the autopilot's moment


def fmi3_run(fmi3_fmus, tmp_path, unrecorded: str | None) -> str:
    """Ship3DOF's FMI 3.0 Co-Simulation under the loads at h = 1/16 s; its log (which must be clean where the
    arrays are left out of the results)."""
    script = lua_script(tmp_path / "cs3.lua", "wc", {"ship": fmi3_fmus["Ship3DOF"]},
                        {f"ship.{k}": v for k, v in LOADS.items()}, step=0.0625, unrecorded=unrecorded)
    return omsimulator([script.name], tmp_path, clean=unrecorded is not None)


def test_fmi3_cosimulation_runs_with_the_fmi2_cosimulations_outputs(fmus, fmi3_fmus, tmp_path):
    fmi3_run(fmi3_fmus, tmp_path, "ship.wind_C.*")
    result = read_result(tmp_path / "result.csv")
    reference = fmpy.simulate_fmu(str(fmus["Ship3DOF"]), fmi_type="CoSimulation", stop_time=STOP,
                                  output_interval=0.0625, start_values=LOADS)
    outputs = [n for n in reference.dtype.names if n != "time"]
    assert len(outputs) == 8 and np.array_equal(result["time"], reference["time"])
    for name in outputs:  # to every digit OMSimulator writes
        assert np.array_equal(result[f"ship.{name}"], [float(f"{x:.12g}") for x in reference[name]]), name
    assert np.ptp(reference["psi"]) > 10.0


def test_an_array_read_as_one_value_is_refused_with_the_function_the_array_and_the_sizes(fmi3_fmus, tmp_path):
    log = fmi3_run(fmi3_fmus, tmp_path, None)
    for table in ("wind_CX", "wind_CY", "wind_CN"):
        assert f"fmi3GetFloat64: nValues = 1, but {table} takes 19 values" in log, log
    assert "fmi3DoStep: illegal call in state Terminated after an error" in log, log  # and it stays refused
