"""Faults lose nothing: a failing FMU is a row with its message, a killed worker's variants run again, an
interrupted campaign continues with --resume; every variant is in the results exactly once."""

from __future__ import annotations

import csv
import dataclasses
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from vesselfmu import campaign, cli
from vesselfmu.campaign.store import ResultStore
from vesselfmu.campaign.variant import first_non_finite

KILL = getattr(signal, "SIGKILL", signal.SIGTERM)  # kill -9; TerminateProcess on Windows


def rows_of(folder):
    with (folder / "results.csv").open(newline="") as f:
        return sorted(list(csv.reader(f))[1:], key=lambda r: int(r[0]))


def count_rows(folder):
    path = folder / "results.csv"
    return max(0, len(path.read_bytes().splitlines()) - 1) if path.exists() else 0


def wait_for_rows(folder, n, timeout=120.0):
    deadline = time.monotonic() + timeout
    while count_rows(folder) < n:
        assert time.monotonic() < deadline, f"no {n} rows in {folder} after {timeout} s"
        time.sleep(0.005)
    return count_rows(folder)


def test_a_failing_fmu_is_an_error_row_with_its_message_and_the_campaign_goes_on(write_campaign, tmp_path,
                                                                                   capsys):
    # the ship is the first of two FMUs: its message must not end up in the autopilot's log
    path = write_campaign(samples=2, extra_vary="ship.m = [23.8, -1.0]")
    code = cli.main(["campaign", str(path), "--out", str(tmp_path / "out")])
    assert code == 1
    rows = rows_of(tmp_path / "out")
    columns = (tmp_path / "out" / "results.csv").read_text().splitlines()[0].split(",")
    by_name = [dict(zip(columns, r, strict=True)) for r in rows]
    assert len(by_name) == 8
    for row in by_name:
        if row["ship.m"] == "-1.0":
            assert row["verdict"] == "error"
            assert "Ship3DOF.fmu: fmi2ExitInitializationMode failed: fmi2ExitInitializationMode: parameter m = -1 " \
                   "must be > 0" in row["error"]
            assert row["overshoot"] == "nan"
        else:
            assert row["verdict"] == "pass" and row["error"] == ""
    assert "4 errors" in capsys.readouterr().out


def test_a_non_finite_recorded_value_is_named_with_its_time():
    recording = np.zeros(4, dtype=[("time", float), ("ship.x", float), ("ship.u", float)])
    recording["time"] = [0.0, 0.5, 1.0, 1.5]
    assert first_non_finite(recording) is None
    recording["ship.u"][2:] = np.inf
    assert first_non_finite(recording) == "ship.u = inf at t = 1 s: not finite"


def test_a_metric_that_raises_makes_its_variant_an_error(write_campaign, tmp_path):
    """The Python API takes callables as metrics; one that raises fails its variant only."""
    loaded = campaign.load(write_campaign(samples=3))

    def heading_ratio(result):
        if result["ship.psi"][-1] > 0.45:
            raise ZeroDivisionError("made to fail")
        return float(result["ship.psi"][-1] / 0.45)

    metrics = {**loaded.metrics, "ratio": campaign.UserMetric(heading_ratio)}
    changed = dataclasses.replace(loaded, metrics=metrics)
    outcome = campaign.run(changed, tmp_path / "out", report=False)
    errors = [r for r in outcome.rows if r["verdict"] == "error"]
    assert errors and len(errors) < len(outcome.rows)
    assert all(r["error"] == "a metric raised ZeroDivisionError: made to fail" for r in errors)
    assert all(0 < r["ratio"] <= 1 for r in outcome.rows if r["verdict"] == "pass")


def _run_in_thread(target):
    box = {}

    def work():
        box["outcome"] = target()

    thread = threading.Thread(target=work)
    thread.start()
    return thread, box


@pytest.mark.slow
def test_a_killed_pool_worker_loses_no_variant(write_campaign, tmp_path):
    import multiprocessing

    c = campaign.load(write_campaign(samples=10, stop_time=400.0))
    plan = c.prepare()
    thread, box = _run_in_thread(lambda: campaign.run(plan, tmp_path / "pool", workers=2, report=False))
    done_at_kill = wait_for_rows(tmp_path / "pool", 4)
    victim = multiprocessing.active_children()[0]
    os.kill(victim.pid, KILL)
    thread.join()
    outcome = box["outcome"]
    assert done_at_kill < len(plan.tasks) and outcome.restarts >= 1
    campaign.run(plan, tmp_path / "serial", report=False)
    assert [r[0] for r in rows_of(tmp_path / "pool")] == [str(i) for i in range(len(plan.tasks))]
    assert rows_of(tmp_path / "pool") == rows_of(tmp_path / "serial")


@pytest.mark.slow
def test_a_killed_dask_worker_loses_no_variant(write_campaign, tmp_path):
    from distributed import Client, LocalCluster

    plan = campaign.load(write_campaign(samples=10, stop_time=400.0)).prepare()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        before = set(client.run(os.getpid).values())
        thread, box = _run_in_thread(lambda: campaign.run(plan, tmp_path / "dask",
                                                          scheduler=cluster.scheduler_address, report=False))
        done_at_kill = wait_for_rows(tmp_path / "dask", 4)
        os.kill(sorted(before)[0], KILL)
        thread.join()
        client.wait_for_workers(2, timeout=60)
        after = set(client.run(os.getpid).values())
    assert done_at_kill < len(plan.tasks) and sorted(before)[0] not in after
    assert box["outcome"].count("error") == 0
    campaign.run(plan, tmp_path / "serial", report=False)
    assert [r[0] for r in rows_of(tmp_path / "dask")] == [str(i) for i in range(len(plan.tasks))]
    assert rows_of(tmp_path / "dask") == rows_of(tmp_path / "serial")


@pytest.mark.slow
def test_resume_continues_a_killed_campaign_and_loses_nothing(write_campaign, tmp_path):
    path = write_campaign(samples=10, stop_time=300.0)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "vesselfmu", "campaign", str(path), "--out", str(out)]
    repository = str(Path(__file__).resolve().parent.parent.parent)  # this checkout's vesselfmu, not another
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=repository,
                               env={**os.environ, "PYTHONPATH": repository})
    try:
        wait_for_rows(out, 3)
    finally:
        process.send_signal(KILL)
        process.wait()
    kept = (out / "results.csv").read_bytes()
    assert 3 <= count_rows(out) < 20
    with (out / "results.csv").open("ab") as f:  # as if killed while writing a line
        f.write(b"19,0.31")
    # without --resume the folder is refused, and left as it is
    assert cli.main(["campaign", str(path), "--out", str(out)]) == 2
    assert (out / "results.csv").read_bytes() == kept + b"19,0.31"
    outcome = campaign.run(campaign.load(path), out, resume=True, report=False)
    assert outcome.ran == 20 - len(kept.splitlines()) + 1
    assert (out / "results.csv").read_bytes().startswith(kept)
    campaign.run(campaign.load(path), tmp_path / "whole", report=False)
    assert rows_of(out) == rows_of(tmp_path / "whole")
    assert [r[0] for r in rows_of(out)] == [str(i) for i in range(20)]


def test_resume_refuses_results_of_another_campaign(write_campaign, tmp_path):
    path = write_campaign(samples=2)
    campaign.run(campaign.load(path), tmp_path / "out", report=False)
    path.write_text(path.read_text().replace("seed = 7", "seed = 8"))
    with pytest.raises(campaign.CampaignError, match="row id 0 has other values"):
        ResultStore.in_folder(tmp_path / "out", campaign.load(path).prepare(), resume=True)
