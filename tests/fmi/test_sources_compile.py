"""sources/ in every FMU compile on their own: fmpy compile rebuilds a binary that behaves the same."""

from __future__ import annotations

import subprocess
import sys
import zipfile

import numpy as np
import pytest
from conftest import MODELS

from vesselfmu.runner import simulate


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS)
def test_fmpy_compile_rebuilds_a_working_binary_from_the_packaged_sources(fmus, model, tmp_path):
    stripped = tmp_path / f"{model}.fmu"
    with zipfile.ZipFile(fmus[model]) as original, zipfile.ZipFile(stripped, "w") as copy:
        for item in original.infolist():
            if not item.filename.startswith("binaries/"):
                copy.writestr(item, original.read(item.filename))
    build = subprocess.run([sys.executable, "-m", "fmpy", "compile", str(stripped)], capture_output=True, text=True,
                           cwd=tmp_path)
    assert build.returncode == 0, build.stdout + build.stderr
    with zipfile.ZipFile(stripped) as rebuilt:
        assert f"binaries/linux64/{model}.so" in rebuilt.namelist()
    ours = simulate(fmus[model], stop_time=30.0, step_size=0.05)
    theirs = simulate(stripped, stop_time=30.0, step_size=0.05)
    for name in ours.dtype.names:
        # other compiler flags (CMake's Release is -O3) may round differently, nothing more
        assert np.allclose(theirs[name], ours[name], rtol=1e-9, atol=1e-12), name
