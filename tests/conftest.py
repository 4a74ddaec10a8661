"""Shared fixtures: the built FMUs of the catalogue, built on demand when missing or stale.

What is built follows from the tests a run selects: every run gets this machine's release binaries; a
run with tests marked `fmu_builds("every platform")` (the cross-compiled win64 and darwin64 binaries,
tests marked `external`) also gets those, and one with tests marked `fmu_builds("sanitizers")` the
AddressSanitizer + UBSan binaries. So the quick suite, `pytest -m "not slow and not external"`, compiles
only what it runs, and only after a change to what goes into an FMU (not after an edit of the harness).
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPOSITORY))

import fmpy  # noqa: E402

from vesselfmu.build import FMI3_DIR, FMU_DIR, SANITIZE_DIRS, build_all, default_platforms  # noqa: E402
from vesselfmu.variables import load_all  # noqa: E402

# The fixtures users get for their own system tests (tests/system uses them as a user would).
pytest_plugins = ["vesselfmu.testing"]

SPECS = {spec.identifier: spec for spec in load_all()}
MODELS = list(SPECS)
PLANAR_MODELS = ["Ship3DOF", "Ship3DOFSimplified", "Spherical3DOF"]  # horizontal plane: x y psi u v r
SPATIAL_MODELS = ["Vessel6DOF", "Vehicle6DOF", "Vehicle5DOF"]
VESSEL_MODELS = PLANAR_MODELS + SPATIAL_MODELS
GENERATOR_MODELS = [m for m in MODELS if SPECS[m].exact_flow]  # disturbances, seeded, moved by their exact flow
SOLVER_MODELS = [m for m in MODELS if m not in GENERATOR_MODELS]  # integrated by the shared solvers
CONTROLLER_MODELS = [m for m in SOLVER_MODELS if m not in VESSEL_MODELS]
MODELS_WITH_INPUTS = [m for m in MODELS if SPECS[m].of_role("input")]

EVERY_PLATFORM, SANITIZERS = "every platform", "sanitizers"
# What goes into an FMU: its sources, its tables, the documentation pages it includes, and the Python that
# generates and packages it. An edit anywhere else in vesselfmu/ rebuilds nothing.
BUILD_INPUTS = ("fmu_src/**/*", "modelDescription/**/*.toml", "docs/*.md", "vesselfmu/codegen/*.py",
                "vesselfmu/build.py", "vesselfmu/variables.py", "vesselfmu/units.py", "vesselfmu/binary_formats.py")
_needs: set[str] = set()


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "fmu_builds(kind): the test needs the FMUs' binaries of that kind: "
                                       f"{EVERY_PLATFORM!r} or {SANITIZERS!r}")


def pytest_collection_finish(session: pytest.Session) -> None:
    """Notes which kinds of binaries the selected tests need, before any fixture builds."""
    for item in session.items:
        for mark in item.iter_markers("fmu_builds"):
            _needs.update(mark.args)


def _newest_build_input() -> float:
    return max(p.stat().st_mtime for pattern in BUILD_INPUTS for p in REPOSITORY.glob(pattern) if p.is_file())


def _platforms_in(fmu: Path) -> set[str]:
    with zipfile.ZipFile(fmu) as archive:
        return {name.split("/")[1] for name in archive.namelist() if name.startswith("binaries/") and
                name.count("/") == 2 and not name.endswith("/")}


def _stale(identifier: str, platforms: tuple[str, ...], sanitizers: bool, newest: float) -> bool:
    """The FMU of either standard (or, where asked for, its sanitizer binaries, which tests/fmi/test_sanitizers.py
    runs against the FMU's staged modelDescription) is missing, older than a build input, or lacks a platform
    asked for (both standards are built together, so the FMI 2.0 FMU's folders say)."""
    built = [FMU_DIR / f"{identifier}.fmu", FMI3_DIR / f"{identifier}.fmu"]
    built += [d / f"{identifier}.so" for d in SANITIZE_DIRS.values()] if sanitizers else []
    if not all(b.exists() for b in built) or min(b.stat().st_mtime for b in built) < newest:
        return True
    return not set(platforms) <= _platforms_in(built[0])


@pytest.fixture(scope="session")
def fmus() -> dict[str, Path]:
    """Path of every FMI 2.0 FMU, by model identifier (built, with the FMI 3.0 ones, when stale)."""
    platforms = default_platforms() if EVERY_PLATFORM in _needs else (fmpy.platform,)
    sanitizers = SANITIZERS in _needs
    newest = _newest_build_input()
    stale = [m for m in MODELS if _stale(m, platforms, sanitizers, newest)]
    if stale:
        build_all(stale, sanitize=sanitizers, platforms=platforms)
    return {m: FMU_DIR / f"{m}.fmu" for m in MODELS}


@pytest.fixture(scope="session")
def fmi3_fmus(fmus) -> dict[str, Path]:
    """Path of every FMI 3.0 FMU, by model identifier."""
    return {m: FMI3_DIR / f"{m}.fmu" for m in MODELS}
