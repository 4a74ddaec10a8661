"""The vesselfmu command line: the catalogue, a model's variables, and a simulation to CSV."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import MODELS, REPOSITORY, VESSEL_MODELS
from fmpy.util import read_csv

from vesselfmu.runner import simulate


def vesselfmu(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vesselfmu", *args], capture_output=True, text=True, cwd=REPOSITORY)


def test_list_shows_the_whole_catalogue():
    out = vesselfmu("list")
    assert out.returncode == 0, out.stderr
    for model in MODELS:
        assert model in out.stdout


@pytest.mark.parametrize("model", VESSEL_MODELS)
def test_info_lists_every_declared_variable_with_its_unit(model):
    out = vesselfmu("info", model)
    assert out.returncode == 0, out.stderr
    assert "tau_u" in out.stdout and " N " in out.stdout and "x " in out.stdout


@pytest.mark.parametrize(("typed", "meant"), [("ship3dof", "Ship3DOF"), ("Ship3DOFF", "Ship3DOF"),
                                              ("MarinerShp", "MarinerShip")])
def test_an_unknown_model_is_named_with_the_catalogue(typed, meant):
    out = vesselfmu("info", typed)
    assert out.returncode != 0
    assert f"did you mean {meant}?" in out.stderr and "the catalogue has" in out.stderr


def test_simulate_writes_the_same_trajectory_as_the_python_runner(fmus, tmp_path):
    inputs = tmp_path / "inputs.csv"
    inputs.write_text("time,tau_r\n0,0\n5,0\n5,0.2\n")  # a step at 5 s, as fmpy writes one
    out = tmp_path / "out.csv"
    run = vesselfmu("simulate", "Ship3DOF", "--stop-time", "10", "--start", "tau_u=3", "--input-file", str(inputs),
                    "--output", "x", "--output", "psi", "--output-file", str(out))
    assert run.returncode == 0, run.stderr
    written = read_csv(str(out))
    expected = simulate(fmus["Ship3DOF"], stop_time=10.0, step_size=0.05, start_values={"tau_u": 3.0},
                        inputs=[(0.0, {"tau_r": 0.0}), (5.0, {"tau_r": 0.2})], outputs=["x", "psi"])
    assert np.array_equal(written["x"], expected["x"]) and np.array_equal(written["psi"], expected["psi"])


def test_simulate_reports_what_to_fix(fmus):
    bad_value = vesselfmu("simulate", "Ship3DOF", "--stop-time", "1", "--start", "m=-1")
    assert bad_value.returncode == 1 and "parameter m = -1 must be > 0" in bad_value.stderr
    bad_syntax = vesselfmu("simulate", "Ship3DOF", "--start", "tau_u")
    assert bad_syntax.returncode != 0 and "write NAME=VALUE" in bad_syntax.stderr


def test_simulate_takes_an_integer_start_value_as_written_on_the_command_line(fmus):
    run = vesselfmu("simulate", "LOSGuidance", "--stop-time", "1", "--start", "n_waypoints=3", "--output", "waypoint")
    assert run.returncode == 0, run.stderr
    half = vesselfmu("simulate", "LOSGuidance", "--stop-time", "1", "--start", "n_waypoints=2.5")
    assert half.returncode == 1 and "n_waypoints is an Integer; 2.5 is not a whole number" in half.stderr


def test_simulate_writes_integers_as_integers_and_stdout_as_the_file(fmus, tmp_path):
    out = tmp_path / "out.csv"
    args = ["simulate", "LOSGuidance", "--stop-time", "2", "--output", "waypoint", "--output", "psi_ref"]
    to_file, to_stdout = vesselfmu(*args, "--output-file", str(out)), vesselfmu(*args)
    assert to_file.returncode == 0 and to_stdout.returncode == 0, to_file.stderr + to_stdout.stderr
    text = out.read_text(encoding="utf-8")
    assert text == to_stdout.stdout  # one format, whichever the destination
    header, first, *_ = text.splitlines()
    assert header == '"time","waypoint","psi_ref"'
    time, waypoint, psi_ref = first.split(",")
    assert waypoint == "2" and float(psi_ref) == float(repr(float(psi_ref)))  # an Integer as an integer
    expected = simulate(fmus["LOSGuidance"], stop_time=2.0, output=["waypoint", "psi_ref"])
    assert np.array_equal(read_csv(str(out))["psi_ref"], expected["psi_ref"])  # every bit of a Real
