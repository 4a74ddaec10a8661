"""Restructuring changes no behaviour: the FMUs built from a baseline revision and from this tree give the
same outputs bit for bit, under inputs that change, with both solvers.

The baseline is the git revision VESSELFMU_BASELINE, by default the last commit that changed what an FMU
computes on purpose; the comparison covers the models the baseline has, driven through the inputs both
builds declare. Both trees are built into a temporary folder with the same compiler and flags (linux64
where the tests run on Linux), so that only the sources differ. The module is marked `baseline`: it builds
every FMU twice, and it is left out only when asked (-m "not baseline"); a missing git or an unknown
revision fails it. (While the model hooks and the variable tables were restructured it also compared the
composed tables and every file of the FMUs but for the instantiation token; documentation and tables
have changed on purpose since.)
"""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import tarfile
import zlib
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import MODELS, REPOSITORY, SOLVER_MODELS
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

pytestmark = [pytest.mark.baseline, pytest.mark.slow]

BASELINE = os.environ.get("VESSELFMU_BASELINE", "8d438b2")
BUILD = "import sys; from vesselfmu.build import build_all; build_all(platforms=[sys.argv[1]], reference=False)"
SEGMENTS = 12  # input changes over the default experiment, each at a random communication point
# Spread of a random input about its start value, by unit, where the model gives no scale of its own: wide
# enough to turn and reverse each vessel, short of the singularities (Vehicle5DOF's theta = 90 deg).
SPREAD = {"m": 20.0, "rad": 1.0, "rad/s": 0.05, "m/s": 0.5}


def _python(tree: Path, code: str, *args: str, env: dict[str, str] | None = None) -> str:
    """Runs code with the vesselfmu of tree (not the installed one); returns what it prints."""
    run = subprocess.run([sys.executable, "-c", code, *args], cwd=tree, capture_output=True, text=True,
                         env={**os.environ, **(env or {}), "PYTHONPATH": str(tree)})
    assert run.returncode == 0, f"in {tree}:\n{run.stdout}{run.stderr}"
    return run.stdout


def _build(tree: Path, build_dir: Path) -> Path:
    _python(tree, BUILD, fmpy.platform, env={"VESSELFMU_BUILD_DIR": str(build_dir)})
    return build_dir / "fmus"


def _baseline_tree(destination: Path) -> Path:
    git = shutil.which("git")
    assert git, "git is needed to check out the baseline revision"
    archive = subprocess.run([git, "-C", str(REPOSITORY), "archive", "--format=tar", BASELINE], capture_output=True)
    assert archive.returncode == 0, f"VESSELFMU_BASELINE={BASELINE}: {archive.stderr.decode()}"
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(destination, filter="data")
    return destination


@pytest.fixture(scope="module")
def baseline_tree(tmp_path_factory) -> Path:
    return _baseline_tree(tmp_path_factory.mktemp("baseline"))


@pytest.fixture(scope="module")
def builds(baseline_tree, tmp_path_factory) -> tuple[Path, Path]:
    """The FMU folders of the baseline and of this tree."""
    root = tmp_path_factory.mktemp("builds")
    return _build(baseline_tree, root / "baseline"), _build(REPOSITORY, root / "current")


def _baseline_models() -> list[str]:
    """The catalogue models whose variable table the baseline revision has."""
    listing = subprocess.run(["git", "-C", str(REPOSITORY), "ls-tree", "--name-only", f"{BASELINE}:modelDescription"],
                             capture_output=True, text=True)
    if listing.returncode != 0:  # reported by the baseline_tree fixture, which names the revision
        return list(MODELS)
    return [m for m in MODELS if f"{m}.toml" in listing.stdout.split()]


BASELINE_MODELS = _baseline_models()


def test_every_model_of_the_baseline_is_still_built(builds):
    baseline, current = builds
    assert {p.stem for p in baseline.glob("*.fmu")} <= {p.stem for p in current.glob("*.fmu")}


def _scale(variable, model_description) -> float:
    """How far a random input strays from its start: a force or moment as far as the model's largest default
    force or moment (the vessels span 24 kg to 10^6 kg), anything else by its unit."""
    unit = variable.unit
    if unit in SPREAD:
        return SPREAD[unit]
    alike = [abs(float(v.start)) for v in model_description.modelVariables
             if v.causality == "input" and v.unit == unit and v.start is not None]
    return max([*alike, 1.0])


def _schedule(model_description, stop_steps: int, seed: int, names: set[str]) -> dict[int, dict[str, float]]:
    """Piecewise-constant inputs: at step 0 and at SEGMENTS - 1 other random steps every input takes a new
    random value about its start, inside its bounds. Also random initial values of the outputs a user
    starts from (the Euler angles of the 6-DOF models), set before initialization."""
    rng = np.random.default_rng(seed)
    inputs = [v for v in model_description.modelVariables if v.causality == "input" and v.name in names]
    steps = sorted({0, *rng.choice(np.arange(1, stop_steps), size=SEGMENTS - 1, replace=False).tolist()})
    schedule: dict[int, dict[str, float]] = {}
    for k in steps:
        values = {}
        for v in inputs:
            value = float(v.start) + _scale(v, model_description) * rng.uniform(-1.0, 1.0)
            low = float(v.min) if v.min is not None else -np.inf
            high = float(v.max) if v.max is not None else np.inf
            values[v.name] = float(np.clip(value, low, high))
        schedule[k] = values
    return schedule


def _exact_outputs(model_description, seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed + 1)
    return {v.name: float(rng.uniform(-0.5, 0.5)) for v in model_description.modelVariables
            if v.causality == "output" and v.initial == "exact"}


def _set(slave: FMU2Slave, by_name: dict, values: dict[str, float]) -> None:
    reals = [(by_name[n].valueReference, x) for n, x in values.items() if by_name[n].type == "Real"]
    integers = [(by_name[n].valueReference, int(x)) for n, x in values.items() if by_name[n].type == "Integer"]
    if reals:
        slave.setReal(*map(list, zip(*reals, strict=True)))
    if integers:
        slave.setInteger(*map(list, zip(*integers, strict=True)))


def _run(fmu: Path, start_values: dict[str, float], schedule: dict[int, dict[str, float]]) -> np.ndarray:
    """Every output at every communication point of the default experiment, one row per point, as the bits
    of each value (Reals as IEEE doubles, then the Integers)."""
    md = read_model_description(fmu)
    experiment = md.defaultExperiment
    h, stop = float(experiment.stepSize), float(experiment.stopTime)
    by_name = {v.name: v for v in md.modelVariables}
    reals, others = _outputs(md)
    unzipped = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="bitwise")
    rows = []
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0, stopTime=stop)
        _set(slave, by_name, start_values)
        slave.enterInitializationMode()
        _set(slave, by_name, schedule.get(0, {}))
        slave.exitInitializationMode()

        def record() -> None:
            real = np.array(slave.getReal([v.valueReference for v in reals]), dtype=np.float64).view(np.uint64)
            integer_refs = [v.valueReference for v in others if v.type == "Integer"]
            boolean_refs = [v.valueReference for v in others if v.type == "Boolean"]
            integers = slave.getInteger(integer_refs) if integer_refs else []
            booleans = slave.getBoolean(boolean_refs) if boolean_refs else []
            other = np.array([*integers, *booleans], dtype=np.int64)
            rows.append(np.concatenate([real, other.view(np.uint64)]))

        record()
        for k in range(int(round(stop / h))):
            if k and k in schedule:
                _set(slave, by_name, schedule[k])
            slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            record()
        slave.terminate()
    finally:
        slave.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return np.array(rows)


def _outputs(md) -> tuple[list, list]:
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    integers = [v for v in outputs if v.type == "Integer"]
    return [v for v in outputs if v.type == "Real"], integers + [v for v in outputs if v.type == "Boolean"]


def _first_difference(md, old: np.ndarray, new: np.ndarray) -> str:
    reals, others = _outputs(md)
    names = [v.name for v in reals + others]
    step, column = np.argwhere(old != new)[0]
    which = sorted({names[j] for j in np.flatnonzero(old[step] != new[step])})
    return f"first difference at communication point {step}, in {which} (first {names[column]})"


# a generator has no solver
SCENARIOS = [(m, "rk4") for m in BASELINE_MODELS] + [(m, "dopri5") for m in BASELINE_MODELS if m in SOLVER_MODELS]


@pytest.mark.parametrize(("model", "solver"), SCENARIOS)
def test_every_output_is_bitwise_the_same_under_varied_inputs(builds, model, solver):
    baseline, current = builds
    md = read_model_description(current / f"{model}.fmu")
    h, stop = float(md.defaultExperiment.stepSize), float(md.defaultExperiment.stopTime)
    seed = zlib.crc32(model.encode())
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    inputs &= {v.name for v in read_model_description(baseline / f"{model}.fmu").modelVariables}
    schedule = _schedule(md, int(round(stop / h)), seed, inputs)
    start_values = {**_exact_outputs(md, seed), **({"solver": 2} if solver == "dopri5" else {})}
    old = _run(baseline / f"{model}.fmu", start_values, schedule)
    new = _run(current / f"{model}.fmu", start_values, schedule)
    assert old.shape == new.shape == (int(round(stop / h)) + 1, sum(map(len, _outputs(md))))
    assert np.array_equal(old, new), _first_difference(md, old, new)
    assert len(np.unique(new, axis=0)) > SEGMENTS, "the outputs hardly move: the comparison would prove little"
