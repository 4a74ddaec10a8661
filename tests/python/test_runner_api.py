"""vesselfmu.runner speaks fmpy's conventions: what fmpy.simulate_fmu defaults, the runner defaults the
same way, and what fmpy accepts as input the runner accepts too, with the same meaning."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import REPOSITORY
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.model_description import ScalarVariable

from vesselfmu.harness import System
from vesselfmu.runner import FMU, FMUError, simulate


def test_times_default_to_the_default_experiment_as_in_fmpy(fmus):
    path = fmus["Ship3DOFSimplified"]
    experiment = fmpy.read_model_description(str(path)).defaultExperiment
    start, stop, step = (float(v) for v in (experiment.startTime, experiment.stopTime, experiment.stepSize))
    result = simulate(path, outputs=["x"])
    assert result["time"][0] == start and result["time"][-1] == pytest.approx(stop, rel=1e-12)
    assert np.diff(result["time"]) == pytest.approx(step, rel=1e-9)
    assert fmpy.simulate_fmu(str(path), output=["x"])["time"][-1] == pytest.approx(result["time"][-1], rel=1e-12)
    explicit = simulate(path, start_time=start, stop_time=stop, step_size=step, outputs=["x"])
    assert np.array_equal(result, explicit)


def test_an_fmu_without_a_default_experiment_asks_for_the_time_by_name(fmus, tmp_path):
    bare = tmp_path / "NoExperiment.fmu"
    with zipfile.ZipFile(fmus["Ship3DOFSimplified"]) as source, zipfile.ZipFile(bare, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb"<DefaultExperiment[^>]*/>", b"", data)
            target.writestr(item, data)
    with pytest.raises(ValueError, match="no DefaultExperiment stopTime: give stop_time"):
        simulate(bare)
    with pytest.raises(ValueError, match="no DefaultExperiment stepSize: give step_size"):
        simulate(bare, stop_time=1.0)
    assert simulate(bare, stop_time=1.0, step_size=0.5)["time"].tolist() == [0.0, 0.5, 1.0]


# ---- inputs as fmpy takes them: a table with a time field, or its CSV ----

RAMP = np.array([(0.0, 0.0, 0.0), (4.0, 0.0, 0.0), (12.0, 3.0, 0.5), (20.0, 3.0, -0.5)],
                dtype=[("time", float), ("tau_u", float), ("tau_r", float)])


def test_an_input_table_is_applied_as_fmpy_applies_it(fmus):
    path = fmus["Ship3DOF"]
    ours = simulate(path, stop_time=20.0, step_size=0.05, input=RAMP, outputs=["x", "y", "psi"])
    theirs = fmpy.simulate_fmu(str(path), stop_time=20.0, output_interval=0.05, input=RAMP, output=["x", "y", "psi"])
    assert np.array_equal(ours["time"], theirs["time"])
    for name in ("x", "y", "psi"):  # fmpy's steps are differences of grid points, the runner's exactly 0.05
        assert np.allclose(ours[name], theirs[name], rtol=1e-12, atol=1e-13), name
    # the table is interpolated between its rows: holding each row instead goes elsewhere
    held = simulate(path, stop_time=20.0, step_size=0.05, outputs=["x", "y", "psi"],
                    inputs=[(float(row["time"]), {"tau_u": float(row["tau_u"]), "tau_r": float(row["tau_r"])})
                            for row in RAMP])
    assert abs(held["x"][-1] - ours["x"][-1]) > 0.01  # 5 cm, against agreement to 1e-12


def test_a_csv_file_in_fmpys_input_format_is_the_same_table(fmus, tmp_path):
    csv = tmp_path / "input.csv"
    fmpy.util.write_csv(str(csv), RAMP)
    path = fmus["Ship3DOF"]
    from_file = simulate(path, stop_time=20.0, step_size=0.05, input=csv, outputs=["x", "psi"])
    from_array = simulate(path, stop_time=20.0, step_size=0.05, input=RAMP, outputs=["x", "psi"])
    assert np.array_equal(from_file, from_array)
    assert np.array_equal(simulate(path, stop_time=20.0, step_size=0.05, input=str(csv), outputs=["x"])["x"],
                          from_array["x"])


def test_a_repeated_time_in_the_table_is_a_step_like_the_schedule_s(fmus):
    table = np.array([(0.0, 0.0), (5.0, 0.0), (5.0, 0.2), (10.0, 0.2)], dtype=[("time", float), ("tau_r", float)])
    stepped = simulate(fmus["Ship3DOF"], stop_time=10.0, step_size=0.05, input=table, outputs=["psi"])
    scheduled = simulate(fmus["Ship3DOF"], stop_time=10.0, step_size=0.05, outputs=["psi"],
                         inputs=[(0.0, {"tau_r": 0.0}), (5.0, {"tau_r": 0.2})])
    assert np.array_equal(stepped["psi"], scheduled["psi"])


def test_an_event_between_communication_points_is_where_fmpy_and_the_runner_part(fmus):
    """docs/python.md: fmpy steps onto an input event that falls between two communication points (the FMUs can
    handle a variable step), the runner keeps its grid and applies the new value from the next point."""
    path, h = fmus["Ship3DOF"], 0.05
    off_grid = np.array([(0.0, 0.0), (5.025, 0.0), (5.025, 0.2), (10.0, 0.2)],
                        dtype=[("time", float), ("tau_r", float)])
    on_grid = off_grid.copy()
    on_grid["time"][1:3] = 5.05  # the next communication point
    ours = simulate(path, stop_time=10.0, step_size=h, input=off_grid, outputs=["psi"])
    theirs = fmpy.simulate_fmu(str(path), stop_time=10.0, output_interval=h, input=off_grid, output=["psi"])
    assert 5.025 in theirs["time"] and 5.025 not in ours["time"]  # fmpy ends a step at the event
    before = ours["time"] <= 5.0
    assert np.allclose(ours["psi"][before], theirs["psi"][theirs["time"] <= 5.0], rtol=1e-12, atol=1e-13)
    (theirs_at,), (ours_at,) = (np.flatnonzero(np.isclose(r["time"], 5.05)) for r in (theirs, ours))
    assert theirs["psi"][theirs_at] > 1e-6 and ours["psi"][ours_at] == 0.0  # 0.2 N.m from 5.025 s, or from 5.05 s
    # the runner sees the event at the next communication point, where fmpy and it agree again
    assert np.array_equal(ours, simulate(path, stop_time=10.0, step_size=h, input=on_grid, outputs=["psi"]))
    on = fmpy.simulate_fmu(str(path), stop_time=10.0, output_interval=h, input=on_grid, output=["psi"])
    assert np.array_equal(on["time"], ours["time"]) and np.allclose(on["psi"], ours["psi"], rtol=1e-12, atol=1e-13)


def test_a_table_of_one_row_holds_its_values_as_fmpy_holds_them(fmus):
    path = fmus["Ship3DOF"]
    row = np.array([(0.0, 3.0, 0.2)], dtype=[("time", float), ("tau_u", float), ("tau_r", float)])
    ours = simulate(path, stop_time=5.0, step_size=0.05, input=row, outputs=["x", "psi"])
    held = simulate(path, stop_time=5.0, step_size=0.05, start_values={"tau_u": 3.0, "tau_r": 0.2},
                    outputs=["x", "psi"])
    assert np.array_equal(ours, held)
    theirs = fmpy.simulate_fmu(str(path), stop_time=5.0, output_interval=0.05, input=row, output=["x", "psi"])
    assert np.allclose(ours["psi"], theirs["psi"], rtol=1e-12, atol=1e-13) and ours["psi"][-1] > 0.01


def test_a_table_that_cannot_be_applied_says_why(fmus):
    path = fmus["Ship3DOF"]

    def table(*fields: str) -> np.ndarray:
        return np.zeros(2, dtype=[(f, float) for f in fields])

    with pytest.raises(KeyError, match="no variable 'tau_x'"):
        simulate(path, stop_time=1.0, input=table("time", "tau_x"))
    with pytest.raises(ValueError, match="'m' is a parameter, not an input"):
        simulate(path, stop_time=1.0, input=table("time", "m"))
    with pytest.raises(ValueError, match="needs a 'time' field"):
        simulate(path, stop_time=1.0, input=table("t", "tau_u"))
    backwards = np.array([(1.0, 0.0), (0.0, 0.0)], dtype=[("time", float), ("tau_u", float)])
    with pytest.raises(ValueError, match="non-decreasing"):
        simulate(path, stop_time=1.0, input=backwards)
    with pytest.raises(ValueError, match="not both"):
        simulate(path, stop_time=1.0, input=RAMP, inputs=[(0.0, {"tau_u": 1.0})])


# ---- outputs: fmpy's name for them, and their own dtypes ----


def test_output_is_fmpys_name_for_outputs(fmus):
    path = fmus["Ship3DOF"]
    assert np.array_equal(simulate(path, stop_time=2.0, output=["x", "psi"]),
                          simulate(path, stop_time=2.0, outputs=["x", "psi"]))
    assert simulate(path, stop_time=2.0, output=["psi"]).dtype.names == ("time", "psi")
    with pytest.raises(ValueError, match="not both"):
        simulate(path, stop_time=2.0, output=["x"], outputs=["y"])


def test_output_interval_is_fmpys_name_for_the_step(fmus):
    path = fmus["Ship3DOF"]
    by_fmpys_name = simulate(path, stop_time=2.0, output_interval=0.1, outputs=["x", "psi"])
    assert np.array_equal(by_fmpys_name, simulate(path, stop_time=2.0, step_size=0.1, outputs=["x", "psi"]))
    assert np.diff(by_fmpys_name["time"]) == pytest.approx(0.1, rel=1e-9)
    with pytest.raises(ValueError, match="not both"):
        simulate(path, stop_time=2.0, step_size=0.1, output_interval=0.1)


def test_an_input_that_is_neither_table_nor_file_is_refused_by_its_kind(fmus):
    for wrong, kind in (([(0.0, 1.0)], "list"), ({"time": [0.0]}, "dict")):
        with pytest.raises(TypeError, match=f"input must be a structured array with a 'time' field or a CSV path; "
                                            f"got {kind}"):
            simulate(fmus["Ship3DOF"], stop_time=1.0, input=wrong)


def test_integer_outputs_come_back_as_integers_as_fmpy_records_them(fmus):
    path = fmus["LOSGuidance"]
    names = ["psi_ref", "waypoint", "e_cross"]
    ours = simulate(path, stop_time=60.0, step_size=0.05, output=names, inputs=[(0.0, {"x": 0.0, "y": 0.0}),
                                                                                  (10.0, {"x": 19.5, "y": 0.0})])
    theirs = fmpy.simulate_fmu(str(path), stop_time=60.0, output_interval=0.05, output=names,
                               input=np.array([(0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (10.0, 19.5, 0.0)],
                                              dtype=[("time", float), ("x", float), ("y", float)]))
    assert ours.dtype["waypoint"] == np.int32 == theirs.dtype["waypoint"]
    assert ours.dtype["psi_ref"] == np.float64
    assert np.array_equal(ours["waypoint"], theirs["waypoint"]) and set(ours["waypoint"].tolist()) == {2, 3}
    assert ours.dtype.names == ("time", *names)  # in the order asked for (fmpy puts the Reals first)


# ---- values are converted by the variable's type, as fmpy converts them ----


def test_an_integer_given_as_a_whole_float_is_set_as_that_integer(fmus):
    path = fmus["LOSGuidance"]
    schedule = [(0.0, {"x": 0.0, "y": 0.0}), (10.0, {"x": 19.5, "y": 0.0})]
    as_float = simulate(path, stop_time=20.0, start_values={"n_waypoints": 3.0}, output=["waypoint"], inputs=schedule)
    as_int = simulate(path, stop_time=20.0, start_values={"n_waypoints": 3}, output=["waypoint"], inputs=schedule)
    assert np.array_equal(as_float, as_int)
    with FMU(path) as fmu:
        fmu.initialize({"n_waypoints": np.float64(4.0)})
        assert fmu.get(["n_waypoints"]) == [4]
    for bad in (2.5, float("nan"), float("inf"), 2.0**40):
        with pytest.raises(ValueError, match=r"LOSGuidance.fmu: n_waypoints is an Integer; .* is not"):
            simulate(path, stop_time=1.0, start_values={"n_waypoints": bad})


def test_a_real_or_boolean_takes_what_python_converts(fmus):
    with FMU(fmus["Ship3DOF"]) as ship:
        ship.initialize({"tau_u": 3, "m": np.float32(23.8)})  # an int and a numpy number for Reals
        assert ship.get(["tau_u", "m"]) == [3.0, float(np.float32(23.8))]
        with pytest.raises(ValueError, match="Ship3DOF.fmu: tau_u is a Real; 'three' is not a number"):
            ship.set({"tau_u": "three"})
    from vesselfmu.runner import typed_value

    boolean = ScalarVariable(name="flag", valueReference=1)
    boolean.type = "Boolean"
    assert typed_value("X.fmu", boolean, 1.0) is True and typed_value("X.fmu", boolean, 0) is False


@pytest.mark.parametrize(("typed", "meant"), [("tau_uu", "tau_u"), ("TAU_U", "tau_u"), ("psii", "psi"),
                                              ("curent_x", "current_x"), ("wind_direcion", "wind_direction")])
def test_a_misspelt_name_is_answered_with_the_closest_one(fmus, typed, meant):
    with FMU(fmus["Ship3DOF"]) as fmu:
        with pytest.raises(KeyError, match=rf"no variable '{typed}' \(did you mean '{meant}'\?\)"):
            fmu.variable(typed)


def test_a_name_like_none_gets_no_guess(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        with pytest.raises(KeyError) as error:
            fmu.variable("qqqq")
    assert "did you mean" not in str(error.value)


# ---- a run that meets a fault keeps what it finished ----


def test_a_fault_part_way_keeps_the_rows_finished_before_it(fmus):
    path = fmus["Ship3DOF"]
    with pytest.raises(FMUError, match=r"fmi2SetReal of tau_u failed: .*tau_u = nan is not finite") as fault:
        simulate(path, stop_time=5.0, step_size=0.05, outputs=["x", "u"],
                 inputs=[(0.0, {"tau_u": 2.0}), (2.0, {"tau_u": float("nan")})])
    kept = fault.value.result
    assert kept.dtype.names == ("time", "x", "u") and kept["time"][0] == 0.0 and kept["time"][-1] == 2.0
    whole = simulate(path, stop_time=5.0, step_size=0.05, outputs=["x", "u"], inputs=[(0.0, {"tau_u": 2.0})])
    assert np.array_equal(kept, whole[:len(kept)]) and kept["u"][-1] > 0.0  # the rows up to 2 s, as they were


def test_a_failing_fmi_call_is_an_fmu_error_and_a_python_error_stays_itself(fmus, monkeypatch):
    """What fmpy raises for an FMI status becomes an FMUError, also on the all-Real recording path; an
    error of the Python code (a TypeError) is not blamed on the FMU."""
    path = fmus["Ship3DOF"]

    def failing_get_real(self, vr):
        raise FMICallException("fmi2GetReal", 3)

    with monkeypatch.context() as patch:
        patch.setattr(FMU2Slave, "getReal", failing_get_real)
        with pytest.raises(FMUError, match=r"Ship3DOF.fmu: fmi2GetReal failed"):
            simulate(path, stop_time=1.0, outputs=["x", "psi"])  # all Real: one fmi2GetReal per row

    def mistaken_do_step(self, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint=True):
        raise TypeError("a bug in the caller")

    with monkeypatch.context() as patch:
        patch.setattr(FMU2Slave, "doStep", mistaken_do_step)
        with pytest.raises(TypeError, match="a bug in the caller"):
            simulate(path, stop_time=1.0, outputs=["x"])


# ---- the life cycle: a closed instance says so ----

AFTER_CLOSE = """
import sys
from vesselfmu.runner import FMU, FMUError
fmu = FMU(sys.argv[1])
fmu.initialize()
fmu.close()
fmu.close()
calls = {"step": lambda: fmu.step(0.1), "get": lambda: fmu.get(["x"]), "set": lambda: fmu.set({"tau_u": 1.0}),
         "reset": fmu.reset, "initialize": fmu.initialize, "with": fmu.__enter__, "raw": lambda: fmu.raw}
for name, call in calls.items():
    try:
        call()
        print(name, "returned")
    except FMUError as e:
        print(name, e)
"""


def test_a_closed_instance_raises_on_every_call_and_closes_once(fmus):
    """Closing twice, or any call after close, reached the freed instance (a crash): run in a process of its
    own, so that a crash fails this test and not the test session."""
    run = subprocess.run([sys.executable, "-c", AFTER_CLOSE, str(fmus["Ship3DOF"])], capture_output=True, text=True,
                         cwd=REPOSITORY)
    assert run.returncode == 0, f"exit {run.returncode}: {run.stderr[-2000:]}"
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == ["step", "get", "set", "reset", "initialize", "with", "raw"]
    for line in lines:
        assert re.fullmatch(r"\w+ Ship3DOF\.fmu: instance 'instance' is closed", line), line


EXTRACT = """
import sys
from vesselfmu.runner import simulate, unpack
simulate(sys.argv[1], stop_time=1.0, outputs=["x"])
print(unpack(sys.argv[1])[0])
print(unpack(sys.argv[2])[0])
"""


def test_the_extracted_fmus_are_removed_when_the_process_ends(fmus):
    run = subprocess.run([sys.executable, "-c", EXTRACT, str(fmus["Ship3DOF"]), str(fmus["LOSGuidance"])],
                         capture_output=True, text=True, cwd=REPOSITORY)
    assert run.returncode == 0, run.stderr
    first, second = (Path(line) for line in run.stdout.split())
    assert first != second and first.parent == second.parent  # one folder of the process holds them all
    assert not first.exists() and not second.exists(), "an extracted FMU is left behind"
    assert not first.parent.exists(), f"{first.parent} is left behind"


def test_an_fmi3_fmu_is_refused_by_name_with_the_fmi2_fmu_to_use_instead(fmi3_fmus):
    with pytest.raises(FMUError, match=r"Ship3DOF\.fmu is an FMI 3\.0 FMU.*build/fmus/"):
        simulate(fmi3_fmus["Ship3DOF"], stop_time=1.0)
    with System(step_size=0.05) as system, pytest.raises(FMUError, match="FMI 3.0"):
        system.add("ship", fmi3_fmus["Ship3DOF"])
        system.run(1.0)
