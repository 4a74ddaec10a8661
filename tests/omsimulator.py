"""Running OMSimulator's command line, for tests/interchange/test_ssp.py and test_omsimulator_interfaces.py.

No package installs OMSimulator here, so its tests run only where `OMSimulator` is on PATH and are skipped
otherwise, saying so (docs/tools.md says how it was built and checked).
"""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

OMSIMULATOR = shutil.which("OMSimulator")

needs_omsimulator = pytest.mark.skipif(
    OMSIMULATOR is None, reason="OMSimulator is not on PATH (no package installs it: build it from its sources, "
                                "as docs/tools.md says)")


def omsimulator(arguments: list[str], cwd: Path, *, clean: bool = True) -> str:
    """Runs OMSimulator with the arguments in cwd and returns its log; with clean, the run must end well and log
    neither a warning nor an error (OMSimulator exits with 0 after most errors)."""
    run = subprocess.run([OMSIMULATOR, *arguments], cwd=cwd, capture_output=True, text=True, timeout=600)
    log = run.stdout + run.stderr
    if clean:
        assert run.returncode == 0 and "warning:" not in log and "error:" not in log, log
    return log


def read_result(path: Path) -> dict[str, np.ndarray]:
    """OMSimulator's CSV by variable, named <component>.<variable> (without the model and the system), one row
    per communication point: it writes a row after each step and another once the inputs took the new outputs
    (the outputs are the same in both), and this keeps the first."""
    with open(path) as f:
        header, *rows = list(csv.reader(f, skipinitialspace=True))
    values = np.array(rows, dtype=float)
    _, first = np.unique(values[:, 0], return_index=True)
    return {(h if j == 0 else h.split(".", 2)[2]): values[first, j] for j, h in enumerate(header)}
