"""`pip install .` (not editable) from a fresh copy of the repository gives a vesselfmu command that works away from
the checkout: the catalogue, a model's variables, a build into the current directory, a simulation, the
harness, and the cross-check layout.

The virtual environment sees the system's site-packages, so fmpy, numpy and the rest are not fetched again; the
wheel is built in pip's usual isolated build environment, as a user's `pip install .` builds it.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from conftest import MODELS, REPOSITORY

from vesselfmu.runner import simulate

pytestmark = pytest.mark.slow

NOT_SOURCE = shutil.ignore_patterns(".git", "build", "__pycache__", "*.egg-info", "output", ".pytest_cache",
                                    ".ruff_cache")


def _run(command: list[str], cwd: Path, env: dict[str, str]) -> str:
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, f"{' '.join(command)}\n{result.stdout}\n{result.stderr}"
    return result.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """A venv with vesselfmu pip-installed from a copy of the repository; its bin/ and a working directory."""
    tmp = tmp_path_factory.mktemp("packaging")
    source = shutil.copytree(REPOSITORY, tmp / "source", ignore=NOT_SOURCE)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VESSELFMU_BUILD_DIR", "VIRTUAL_ENV")}
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(tmp / "venv")], check=True)
    bin_dir = tmp / "venv" / "bin"
    _run([str(bin_dir / "python"), "-m", "pip", "install", "--no-input", "--disable-pip-version-check", str(source)],
         tmp, env)
    shutil.rmtree(source)  # what works below works from the installed package alone
    work = tmp / "work"
    work.mkdir()
    return bin_dir, work, env


def test_the_package_is_imported_from_the_venv_with_every_module(installed):
    bin_dir, work, env = installed
    location = Path(_run([str(bin_dir / "python"), "-c", "import vesselfmu; print(vesselfmu.__file__)"], work,
                         env).strip()).parent
    assert location.is_relative_to(bin_dir.parent), location
    modules = {p.relative_to(location) for p in location.rglob("*.py")}
    assert modules == {p.relative_to(REPOSITORY / "vesselfmu") for p in (REPOSITORY / "vesselfmu").rglob("*.py")}
    shipped = {p.relative_to(location / "data") for p in (location / "data").rglob("*") if p.is_file()}
    in_checkout = {p.relative_to(REPOSITORY) for top in ("modelDescription", "fmu_src", "docs")
                   for p in (REPOSITORY / top).rglob("*") if p.is_file() and "__pycache__" not in p.parts}
    assert shipped == in_checkout


def test_list_and_info_work_from_the_installed_package(installed):
    bin_dir, work, env = installed
    catalogue = _run([str(bin_dir / "vesselfmu"), "list"], work, env)
    assert all(model in catalogue for model in MODELS)
    info = _run([str(bin_dir / "vesselfmu"), "info", "Ship3DOF"], work, env)
    assert "tau_u" in info and " N " in info and "wind_speed" in info


def test_build_simulate_and_the_harness_work_in_the_current_directory(installed, fmus):
    bin_dir, work, env = installed
    built = _run([str(bin_dir / "vesselfmu"), "build", "Ship3DOF", "--platform", "linux64", "--cross-check"],
                 work, env)
    fmu = work / "build" / "fmus" / "Ship3DOF.fmu"
    assert str(fmu) in built and fmu.is_file()
    with zipfile.ZipFile(fmu) as ours, zipfile.ZipFile(fmus["Ship3DOF"]) as checkout:
        # the same tables and sources were shipped: the same XML, token and all, as the checkout builds
        assert ours.read("modelDescription.xml") == checkout.read("modelDescription.xml")
        assert ours.read("documentation/index.html") == checkout.read("documentation/index.html")  # docs/ travelled
        assert {n for n in ours.namelist() if not n.startswith("binaries/")} == \
            {n for n in checkout.namelist() if not n.startswith("binaries/")}
    folder = work / "build" / "cross-check" / "fmus" / "2.0" / "cs" / "linux64" / "vesselfmu"
    assert {p.name for p in next(folder.iterdir()).joinpath("Ship3DOF").iterdir()} == {
        "Ship3DOF.fmu", "Ship3DOF_ref.csv", "Ship3DOF_ref.opt", "Ship3DOF_in.csv", "README.md"}

    _run([str(bin_dir / "vesselfmu"), "simulate", "Ship3DOF", "--stop-time", "10", "--start", "tau_u=3",
          "--output", "x", "--output", "psi", "--output-file", "out.csv"], work, env)
    written = np.genfromtxt(work / "out.csv", delimiter=",", names=True)
    expected = simulate(fmus["Ship3DOF"], stop_time=10.0, step_size=0.05, start_values={"tau_u": 3.0},
                        outputs=["x", "psi"])
    assert written["x"][-1] > 0.1
    assert np.allclose(written["x"], expected["x"], rtol=1e-12) and np.allclose(written["psi"], expected["psi"],
                                                                                 rtol=1e-12)

    script = ("from vesselfmu.harness import System\n"
              "with System(step_size=0.05) as s:\n"
              "    s.add('ship', 'build/fmus/Ship3DOF.fmu', start_values={'tau_u': 3.0})\n"
              "    r = s.run(stop_time=10.0, record=['ship.x'])\n"
              "print(repr(float(r['ship.x'][-1])))\n")
    x = float(_run([str(bin_dir / "python"), "-c", script], work, env))
    assert x == pytest.approx(float(expected["x"][-1]), rel=1e-12)
