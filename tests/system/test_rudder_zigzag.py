"""System-level: CyberShip II (Ship3DOF) steered by a rudder (RudderForce) through the 20/20
zig-zag of examples/ship3dof_zigzag.py: the manoeuvre as runs of the coupled system, one per rudder
order, and the overshoot angles it reports."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import ship3dof_zigzag as example  # noqa: E402


def test_a_run_restarted_from_its_recorded_state_goes_on_as_the_uninterrupted_run(fmus):
    """What the example's legs rely on: the recorded states are the whole state of ship and rudder."""
    start = {name: 0.0 for name in example.RECORD}
    start["ship.u"] = 0.5
    order = math.radians(20.0)
    with example.system(start, order, fmus["Ship3DOF"].parent) as pair:
        whole = pair.run(40.0, record=example.RECORD)
    with example.system(start, order, fmus["Ship3DOF"].parent) as pair:
        first = pair.run(20.0, record=example.RECORD)
    middle = {name: float(first[name][-1]) for name in example.RECORD}
    with example.system(middle, order, fmus["Ship3DOF"].parent) as pair:
        second = pair.run(40.0, record=example.RECORD, start_time=20.0)
    for name in example.RECORD:
        assert np.allclose(second[name], whole[name][400:], rtol=1e-12, atol=1e-12), name
    assert np.ptp(whole["ship.psi"]) > 1.0  # it turned


def test_the_example_runs_as_a_user_runs_it_and_reverses_at_the_switching_heading(fmus, tmp_path, monkeypatch,
                                                                                  capsys):
    monkeypatch.setattr(sys, "argv", ["ship3dof_zigzag.py", "--fmus", str(fmus["Ship3DOF"].parent),
                                      "--out", str(tmp_path)])
    assert example.main() == 0
    assert (tmp_path / "ship3dof_zigzag.png").stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "first overshoot" in printed and "second" in printed
    result = example.run(fmus["Ship3DOF"].parent)
    assert np.allclose(np.diff(result["time"]), example.STEP)  # the legs join without a gap or a repeat
    order, psi = result["rudder.delta_c"], np.degrees(result["ship.psi"])
    reversals = [k for k in range(1, len(order)) if order[k] * order[k - 1] < 0.0]
    assert len(reversals) >= 4
    for k in reversals:  # at the first communication point past 20 deg, on the side the rudder was ordered
        side = math.copysign(1.0, order[k - 1])
        assert side * psi[k - 1] > 20.0 >= side * psi[k - 2]
    first, second = example.overshoots(result)
    assert first > 0.0 and second > 0.0  # it comes round, past 20 deg each time
    peaks = [np.max(psi[reversals[0]:reversals[1]]), -np.min(psi[reversals[1]:reversals[2]])]
    assert [first, second] == pytest.approx([p - 20.0 for p in peaks], abs=0.05)  # between the samples' peaks
    again = example.run(fmus["Ship3DOF"].parent)
    for name in result.dtype.names:  # the same run, to the last bit
        assert np.array_equal(again[name], result[name]), name
