"""vesselfmu.plots: the standard figures of a run, drawn from the harness's result array."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import matplotlib  # in the test extra: a missing matplotlib fails here, it is not skipped
import numpy as np
import pytest

matplotlib.use("Agg")

from vesselfmu import plots  # noqa: E402

REPOSITORY = Path(__file__).resolve().parents[2]
WAYPOINTS = [(0.0, 0.0), (30.0, 0.0), (30.0, 40.0)]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def harness_like_result(names: list[str], n: int = 201) -> np.ndarray:
    """A result shaped as vesselfmu.harness returns it, with values that tell the fields apart."""
    result = np.zeros(n, dtype=[("time", float)] + [(name, float) for name in names])
    t = np.linspace(0.0, 100.0, n)
    result["time"] = t
    for k, name in enumerate(names):
        result[name] = np.sin(0.05 * t + k) * (k + 1)
    if "ship.x" in names:
        result["ship.x"] = 0.3 * t  # north grows ...
        result["ship.y"] = 4.0 * np.sin(0.1 * t)  # ... while east oscillates, so a swap shows
    if "ship.psi" in names:
        result["ship.psi"] = np.linspace(0.0, 3 * math.pi, n)  # unwrapped, as Ship3DOF's psi is
    return result


def line(ax, gid: str):
    found = [artist for artist in ax.get_lines() if artist.get_gid() == gid]
    assert len(found) == 1, f"expected one line {gid!r}, found {[a.get_gid() for a in ax.get_lines()]}"
    return found[0]


NAMES = ["ship.x", "ship.y", "ship.psi", "ship.u", "ship.sog", "autopilot.psi_d", "autopilot.tau_r", "speed.tau_u"]


def test_the_standard_figure_has_the_path_north_up_east_right_and_one_panel_per_group(tmp_path):
    result = harness_like_result(NAMES)
    fig = plots.standard(result, path=("ship.x", "ship.y"), waypoints=WAYPOINTS,
                         heading=["ship.psi", "autopilot.psi_d"], speed=["ship.sog", "ship.u"],
                         controls=["autopilot.tau_r", "speed.tau_u"], title="demo")
    path_ax, heading_ax, speed_ax, controls_ax = fig.axes
    assert [heading_ax.get_title(), speed_ax.get_title(), controls_ax.get_title()] == ["Heading", "Speed", "Controls"]
    path_line = line(path_ax, "path")
    np.testing.assert_array_equal(path_line.get_xdata(), result["ship.y"])  # east along the horizontal axis
    np.testing.assert_array_equal(path_line.get_ydata(), result["ship.x"])  # north up
    assert path_ax.get_xlabel().startswith("east") and path_ax.get_ylabel().startswith("north")
    marks = line(path_ax, "waypoints")
    np.testing.assert_array_equal(marks.get_xdata(), [wp[1] for wp in WAYPOINTS])
    np.testing.assert_array_equal(marks.get_ydata(), [wp[0] for wp in WAYPOINTS])
    assert path_ax.get_aspect() == 1.0  # equal scales: a chart, not a stretched curve
    psi = line(heading_ax, "ship.psi")
    np.testing.assert_array_equal(psi.get_xdata(), result["time"])
    assert np.all(np.abs(psi.get_ydata()) <= 180.0)  # degrees, wrapped
    np.testing.assert_allclose(np.radians(psi.get_ydata()) % (2 * math.pi), result["ship.psi"] % (2 * math.pi),
                               atol=1e-9)
    np.testing.assert_array_equal(line(speed_ax, "ship.sog").get_ydata(), result["ship.sog"])
    np.testing.assert_array_equal(line(controls_ax, "speed.tau_u").get_ydata(), result["speed.tau_u"])
    assert heading_ax.get_shared_x_axes().joined(heading_ax, controls_ax)
    assert controls_ax.get_xlabel() == "time [s]"
    png = tmp_path / "standard.png"
    fig.savefig(png)
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_writing_a_file_renders_a_png_and_closes_the_figure(tmp_path):
    import matplotlib.pyplot as plt

    before = len(plt.get_fignums())
    png = tmp_path / "run.png"
    plots.standard(harness_like_result(NAMES), png, path=("ship.x", "ship.y"), heading=["ship.psi"])
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 10_000
    assert len(plt.get_fignums()) == before


@pytest.mark.parametrize(("groups", "missing"), [
    ({"path": ("ship.x", "ship.north")}, "ship.north"),
    ({"path": ("ship.x", "ship.y"), "heading": ["ship.psi", "autopilot.psi_dd"]}, "autopilot.psi_dd"),
    ({"path": ("ship.x", "ship.y"), "controls": [("autopilot.tau_q", "pitch moment")]}, "autopilot.tau_q"),
])
def test_a_missing_variable_is_named_before_anything_is_drawn(tmp_path, groups, missing):
    png = tmp_path / "never.png"
    with pytest.raises(KeyError, match=missing.replace(".", r"\.")):
        plots.standard(harness_like_result(NAMES), png, **groups)
    assert not png.exists()


def _example(name: str):
    spec = importlib.util.spec_from_file_location(name, REPOSITORY / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(name, module)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(("example", "x", "y"), [("path_following", "ship.x", "ship.y"),
                                                 ("ship3dof_zigzag", "ship.x", "ship.y")])
def test_both_examples_draw_through_the_api(tmp_path, monkeypatch, example, x, y):
    module = _example(example)
    names = module.RECORD
    result = harness_like_result(names)
    result[x], result[y] = 0.3 * result["time"], np.cos(0.1 * result["time"])
    drawn = []
    original = plots.standard
    monkeypatch.setattr(plots, "standard", lambda *a, **k: drawn.append(original(*a, **k)) or drawn[-1])
    png = tmp_path / f"{example}.png"
    module.plot(result, png)
    assert png.read_bytes()[:8] == PNG_MAGIC
    assert len(drawn) == 1
    path_line = line(drawn[0].axes[0], "path")
    np.testing.assert_array_equal(path_line.get_xdata(), result[y])
    np.testing.assert_array_equal(path_line.get_ydata(), result[x])
    if example == "path_following":
        np.testing.assert_array_equal(line(drawn[0].axes[0], "waypoints").get_ydata(),
                                      [wp[0] for wp in module.WAYPOINTS])
