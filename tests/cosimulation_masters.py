"""What the tests of other co-simulation masters share: the demo and example systems, and running them in
libcosim and in ecos.

libcosim's fixed-step master is Jacobi, so a run there is compared with the harness run with
method="jacobi". Its observer sees the values after each step, from the first step on: row k of a
libcosim run is the harness's row k + 1. It hands fmi2DoStep the step as a difference of integer-
nanosecond time points, exact at h = 1/16 s (bitwise agreement) and not at h = 0.05 (round-off).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from conftest import REPOSITORY
from ecospy import EcosSimulation
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from vesselfmu.harness import System

sys.path.insert(0, str(REPOSITORY / "examples"))
import path_following  # noqa: E402
import point_to_point  # noqa: E402
import target_tracking  # noqa: E402
import trajectory_tracking  # noqa: E402

log_output_level(CosimLogLevel.ERROR)


def demo(fmus, *, step_size: float = 0.05, method: str = "jacobi", weather: bool = False) -> System:
    """The path-following example's loop, with a current across the path so that every loop acts (and a
    start value that only repr writes back bitwise)."""
    return path_following.system(0.05, 0.1 / 3, step_size=step_size, method=method, fmus=fmus["Ship3DOF"].parent,
                                 weather=weather)


# Every example's system, as its example wires it (by name, and the wave loads by hand).
EXAMPLE_SYSTEMS: dict[str, Callable[[dict[str, Path]], System]] = {
    "path following": lambda fmus: demo(fmus),
    "path following in weather": lambda fmus: demo(fmus, weather=True),
    "point to point": lambda fmus: point_to_point.system((20.0, 12.0, math.pi), 5.0, fmus["Ship3DOF"].parent),
    "target tracking": lambda fmus: target_tracking.system(fmus=fmus["Ship3DOF"].parent),
    "trajectory tracking": lambda fmus: trajectory_tracking.system(fmus=fmus["Ship3DOF"].parent),
}


def libcosim_run(execution: CosimExecution, names: list[str], steps: int) -> np.ndarray:
    """The values of the named "fmu.variable"s after each of `steps` steps of a libcosim execution."""
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer)
    variables = {}
    for slave in execution.slave_infos():
        for v in execution.slave_variables(slave.index):
            variables[f"{slave.name.decode()}.{v.name.decode()}"] = (slave.index, v.reference, v.type)
    integer = CosimVariableType.INTEGER.value
    rows = np.zeros((steps, len(names)))
    for k in range(steps):  # row k: after step k + 1 (libcosim initializes on the first step)
        assert execution.step(1)
        for j, name in enumerate(names):
            index, reference, vtype = variables[name]
            get = observer.last_integer_values if vtype == integer else observer.last_real_values
            rows[k, j] = get(index, [reference])[0]
    return rows


def assert_libcosim_agrees(result: np.ndarray, expected: np.ndarray, names: list[str], exact: bool) -> None:
    """Bitwise where the step is exact in nanoseconds; else to round-off, and then not bitwise."""
    for j, name in enumerate(names):
        if exact:
            assert np.array_equal(result[:, j], expected[name][1:]), name
        else:
            np.testing.assert_allclose(result[:, j], expected[name][1:], rtol=1e-11, atol=1e-12, err_msg=name)
    if not exact:  # round-off, not bitwise: the step libcosim hands the FMUs is not exactly 0.05 s
        assert any(not np.array_equal(result[:, j], expected[n][1:]) for j, n in enumerate(names))


def ecos_run(archive: Path, names: list[str], rows: int, parameter_set: str,
             integer: frozenset[str] = frozenset()) -> np.ndarray:
    """The named "component.variable"s of an SSP archive run in ecos at 0.05 s: the initial values, then after each
    of rows - 1 steps (ecos's rows line up with the harness's)."""
    simulation = EcosSimulation(0.05, ssp_path=str(archive))
    try:
        assert simulation.init(parameter_set=parameter_set)
        values = np.zeros((rows, len(names)))
        for k in range(rows):
            if k:
                simulation.step(1)
            for j, name in enumerate(names):
                get = simulation.get_integer if name in integer else simulation.get_real
                values[k, j] = get(name.replace(".", "::", 1))
    finally:
        simulation.terminate()
        simulation.free()
    return values
