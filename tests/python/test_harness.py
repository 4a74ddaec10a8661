"""The co-simulation harness: the same result as a hand-written fmpy loop, and clear errors."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

from vesselfmu.harness import HarnessError, RunError, System
from vesselfmu.runner import FMUError, unpack

H = 0.05


def hand_written_loop(fmus, stop: float, jacobi: bool) -> np.ndarray:
    """Two Ship3DOF instances, the lead's surge speed feeding the follower's current_x."""
    slaves = {}
    for name in ("lead", "follower"):
        directory, md = unpack(fmus["Ship3DOF"])
        slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="Ship3DOF", instanceName=name)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slaves[name] = (slave, {v.name: v.valueReference for v in md.modelVariables})
    lead, lead_vr = slaves["lead"]
    follower, follower_vr = slaves["follower"]
    rows = []
    u = lead.getReal([lead_vr["u"]])[0]
    rows.append((0.0, lead.getReal([lead_vr["x"]])[0], follower.getReal([follower_vr["x"]])[0]))
    for k in range(int(round(stop / H))):
        t = k * H
        follower_input = u
        lead.doStep(t, H)
        u_new = lead.getReal([lead_vr["u"]])[0]
        follower.setReal([follower_vr["current_x"]], [follower_input if jacobi else u_new])
        follower.doStep(t, H)
        u = u_new
        rows.append(((k + 1) * H, lead.getReal([lead_vr["x"]])[0], follower.getReal([follower_vr["x"]])[0]))
    for slave, _ in slaves.values():
        slave.terminate()
        slave.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("method", ["gauss-seidel", "jacobi"])
def test_the_harness_gives_the_same_result_as_a_hand_written_fmpy_loop(fmus, method):
    with System(H, method=method) as system:
        system.add("follower", fmus["Ship3DOF"])  # added first: the graph, not the order of adding, decides
        system.add("lead", fmus["Ship3DOF"])
        system.connect("lead.u", "follower.current_x")
        assert system.order() == ["lead", "follower"]
        result = system.run(20.0, record=["lead.x", "follower.x"])
    expected = hand_written_loop(fmus, 20.0, jacobi=method == "jacobi")
    assert np.array_equal(result["time"], expected[:, 0])
    assert np.array_equal(result["lead.x"], expected[:, 1])
    assert np.array_equal(result["follower.x"], expected[:, 2])
    assert np.ptp(result["follower.x"]) > 1.0  # the connection carried something


def test_the_recorded_result_holds_every_output_by_default(fmus):
    with System(H) as system:
        system.add("ship", fmus["Ship3DOFSimplified"], start_values={"tau_u": 2e5})
        result = system.run(10.0)
    assert "ship.sog" in result.dtype.names and len(result) == 201
    assert result["ship.u"][-1] > 0


@pytest.mark.parametrize(("source", "target", "message"), [
    ("a.u", "b.nonsense", "has no variable 'nonsense'"),
    ("a.u", "b.x", "b.x is a output, not an input"),
    ("a.tau_u", "b.tau_u", "a.tau_u is a input, not an output"),
    ("a.psi", "b.current_x", "a.psi is in rad but b.current_x in m/s"),
    ("c.u", "b.current_x", "there is no FMU 'c'"),
    ("a.u", "a.current_x", "connects an FMU to itself"),
    ("au", "b.current_x", "is not 'fmu.variable'"),
])
def test_a_connection_that_cannot_be_made_is_refused_with_its_names(fmus, source, target, message):
    with System(H) as system:
        system.add("a", fmus["Ship3DOF"])
        system.add("b", fmus["Ship3DOF"])
        with pytest.raises(HarnessError, match=message.replace("(", r"\(").replace(")", r"\)")):
            system.connect(source, target)


def test_an_input_driven_twice_is_refused(fmus):
    with System(H) as system:
        for name in ("a", "b", "c"):
            system.add(name, fmus["Ship3DOF"])
        system.connect("a.u", "c.current_x")
        with pytest.raises(HarnessError, match="c.current_x is driven twice: by a.u and by b.u"):
            system.connect("b.u", "c.current_x")


def test_connecting_by_name_says_when_nothing_matches(fmus):
    with System(H) as system:
        system.add("a", fmus["Ship3DOF"])
        system.add("b", fmus["Vehicle6DOF"])
        with pytest.raises(HarnessError, match="no output of a has the name of an input of b"):
            system.connect_by_name("a", "b")


def test_connected_inputs_start_from_their_sources_initial_outputs(fmus):
    with System(H) as system:
        system.add("guidance", fmus["LOSGuidance"])
        system.add("ship", fmus["Ship3DOF"], start_values={"y": 0.5})
        system.connect_by_name("ship", "guidance")  # x, y
        result = system.run(1.0, record=["guidance.e_cross", "guidance.waypoint"])
    assert result["guidance.e_cross"][0] == 0.5  # the ship's own offset, not the guidance's default input
    assert result["guidance.waypoint"][0] == 2  # Integer outputs are recorded too


def test_wiring_all_by_name_refuses_an_input_two_fmus_could_drive(fmus):
    with System(H) as system:
        system.add("ship", fmus["Ship3DOF"])
        system.add("twin", fmus["Ship3DOF"])
        system.add("autopilot", fmus["HeadingAutopilot"])
        with pytest.raises(HarnessError, match="autopilot.psi could be driven by ship.psi, twin.psi"):
            system.connect_all_by_name()


def test_an_fmu_error_during_a_run_names_the_fmu_the_call_and_the_fmus_message(fmus):
    """The lead turns to port, so its heading goes negative; fed into the follower's wind speed (>= 0)
    after the lead's first step, it is refused when the harness sets it, before the follower's first step
    (Gauss-Seidel), and the harness reports it with the FMU's own words, and with what it recorded: the
    initial row."""
    with System(H) as system:
        system.add("lead", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": -0.5})
        system.add("follower", fmus["Ship3DOF"])
        system.connect("lead.psi", "follower.wind_speed", check_units=False)
        with pytest.raises(FMUError, match=r"Ship3DOF\.fmu: fmi2SetReal of wind_speed for the step at t = 0\.0 "
                                           r"failed: .*input wind_speed = -[0-9.e-]+ is outside its range") as failed:
            system.run(5.0, record=["lead.psi"])
    assert isinstance(failed.value, RunError)
    assert failed.value.result.tolist() == [(0.0, 0.0)]


def test_a_run_that_fails_late_keeps_every_row_before_the_failing_step(fmus):
    """The same, from a heading of 0.5 rad: the follower refuses the lead's heading once it has turned
    through north, 3 s in; the rows up to that step are the ones a run that stops there records."""
    def system() -> System:
        s = System(H)
        s.add("lead", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": -0.5, "psi": 0.5})
        s.add("follower", fmus["Ship3DOF"])
        s.connect("lead.psi", "follower.wind_speed", check_units=False)
        return s

    with system() as failing, pytest.raises(RunError) as failed:
        failing.run(60.0, record=["lead.psi", "follower.x"])
    kept = failed.value.result
    assert 20 < len(kept) < 1200 and kept["lead.psi"][-1] >= 0.0
    with system() as shorter:
        expected = shorter.run(kept["time"][-1], record=["lead.psi", "follower.x"])
    assert kept.tobytes() == expected.tobytes()


def test_integer_variables_are_recorded_beside_the_real_ones_of_the_same_fmu(fmus):
    """The harness keeps an FMU's Integer values after its Real ones in one block: recording both kinds
    from two FMUs must give each its own value, as fmpy's getInteger and getReal read them."""
    legs = {"n_waypoints": 3, "wp_x[1]": 0.0, "wp_y[1]": 0.0, "wp_x[2]": 10.0, "wp_y[2]": 0.0,
            "wp_x[3]": 10.0, "wp_y[3]": 30.0}
    with System(H) as system:
        system.add("ship", fmus["Ship3DOF"])
        system.add("los", fmus["LOSGuidance"], start_values=legs)
        system.add("autopilot", fmus["HeadingAutopilot"])
        system.add("speed", fmus["SpeedController"])
        system.connect_all_by_name()
        result = system.run(60.0, record=["los.waypoint", "ship.x", "los.n_waypoints", "los.u_ref", "ship.solver"])
        los = system._members["los"].fmu
        assert result["los.waypoint"][-1] == los.raw.getInteger([los.variable("waypoint").valueReference])[0]
        assert result["los.u_ref"][-1] == los.raw.getReal([los.variable("u_ref").valueReference])[0]
    assert [result.dtype[n] for n in result.dtype.names] == [np.float64, np.int32, np.float64, np.int32, np.float64,
                                                             np.int32]  # the variables' own types
    assert np.all(result["los.n_waypoints"] == 3)
    assert np.all(result["ship.solver"] == 1)  # RK4, an Integer parameter of every FMU
    waypoint = result["los.waypoint"]
    assert waypoint[0] == 2 and waypoint[-1] == 3 and np.all(np.diff(waypoint) >= 0)  # switched once, on the way
    assert np.ptp(result["ship.x"]) > 5.0


def test_a_recording_written_as_csv_by_fmpy_reads_back_exactly(fmus, tmp_path):
    """The examples write a run's recording with fmpy's write_csv: every number comes back to the bit."""
    from fmpy.util import read_csv, write_csv

    with System(0.05) as system:
        system.add("ship", fmus["Ship3DOF"], start_values={"tau_u": 2.0, "tau_r": 0.1})
        system.add("los", fmus["LOSGuidance"])
        system.connect_by_name("ship", "los")
        result = system.run(5.0, record=["ship.x", "ship.psi", "los.waypoint"])
    path = tmp_path / "run.csv"
    write_csv(path, result)
    back = read_csv(path)
    assert back.dtype.names == result.dtype.names
    for name in result.dtype.names:
        assert np.array_equal(back[name], result[name]), name
    assert {line.rsplit(",", 1)[1] for line in path.read_text().splitlines()[1:]} == {"2"}  # an integer, as such


def test_a_variable_recorded_twice_is_refused(fmus):
    with System(H) as system:
        system.add("ship", fmus["Ship3DOF"])
        with pytest.raises(HarnessError, match="ship.x is recorded twice"):
            system.run(1.0, record=["ship.x", "ship.y", "ship.x"])
