"""A campaign as data: read from TOML (or the same tables built in Python), checked before anything runs.

    name = "weather"                       # default: the file's name
    seed = 2024                            # of every random draw
    samples = 200                          # draws per grid point
    sampling = "sobol"                     # random (default), sobol, latin-hypercube
    derive = "path_following.py:bounds"    # optional: more start values computed from a variant's values

    [system]
    build = "path_following.py:system"     # a function returning a harness System (a file relative to
    arguments = { weather = true }         #   this one, or a module: "package.module:function"), or
    # file = "demo.ssp"                    #   an .ssp or .ssd file (step_size, method override its master)
    stop_time = 600.0
    record = ["ship.x", "ship.y", "los.e_cross"]     # default: every output

    [vary]                                 # see vesselfmu.campaign.sampling
    current.speed_mean = { uniform = [0.0, 0.1] }
    "waves.seed" = { integer = [1, 100000] }
    waves.spectrum = [1, 2]

    [metrics.cross_track]                  # see vesselfmu.campaign.metrics
    kind = "max_abs"
    variable = "los.e_cross"
    [criteria]                             # see vesselfmu.campaign.verdicts
    cross_track = { max = 0.6275 }
    [report]
    path = ["ship.x", "ship.y"]            # drawn north-east, with
    waypoints = [[0, 0], [30, 0]]
    series = ["los.e_cross"]               # envelopes over time, panels of the worst variants' plots
    worst = 3

Names of varied values are "fmu.variable" (a TOML dotted key, or quoted); each must be a variable the FMU
lets a master set before initialization (a parameter, an input no connection drives, or a start value
with initial exact or approx) and of a type its values fit. Everything is checked by prepare(), which
builds the system once and refuses a bad campaign, naming the key, before any variant runs.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import math
import tempfile
import tomllib
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import ssp
from ..harness import HarnessError, System
from .metrics import Metric, UserMetric, metrics_from, variables_of
from .sampling import DISTRIBUTIONS, SAMPLINGS, Design, Value, design_from
from .tables import CampaignError, Table
from .variant import Job, Task
from .verdicts import Criterion, criteria_from

RESERVED_COLUMNS = ("id", "verdict", "failed", "error")


@dataclass(frozen=True)
class Report:
    path: tuple[str, str] | None = None
    waypoints: Sequence[tuple[float, float]] = ()
    series: Sequence[str] = ()
    worst: int = 3

    def variables(self) -> list[str]:
        return [*(self.path or ()), *self.series]


@dataclass(frozen=True)
class SystemSource:
    """Where the system comes from: a builder and its arguments, a file, or a System of the caller."""

    build: Callable[..., System] | None = None
    arguments: Mapping[str, Any] = field(default_factory=dict)
    file: Path | None = None
    system: System | None = None
    step_size: float | None = None
    method: str | None = None

    def system_to_run(self) -> tuple[System, bool]:
        """(the system, whether the caller must close it)."""
        if self.system is not None:
            return self.system, False
        if self.file is not None:
            reader = ssp.read_ssp if self.file.suffix == ".ssp" else ssp.read_ssd
            return reader(self.file, step_size=self.step_size, method=self.method), True  # type: ignore[arg-type]
        made = self.build(**self.arguments)  # type: ignore[misc]
        if not isinstance(made, System):
            raise CampaignError(f"system.build returned {type(made).__name__}, not a vesselfmu.harness.System")
        return made, True


def _function(reference: str, base: Path, key: str) -> Callable[..., Any]:
    """"file.py:name" (relative to base) or "package.module:name"."""
    module_name, sep, attribute = reference.rpartition(":")
    if not sep or not module_name or not attribute:
        raise CampaignError(f"{key} = {reference!r}: write 'file.py:function' or 'package.module:function'")
    if module_name.endswith(".py") or "/" in module_name or "\\" in module_name:
        path = (base / module_name).resolve()
        if not path.exists():
            raise CampaignError(f"{key} = {reference!r}: {path} does not exist")
        spec = importlib.util.spec_from_file_location(f"vesselfmu_campaign_{path.stem}", path)
        module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
        spec.loader.exec_module(module)  # type: ignore[union-attr]
    else:
        try:
            module = importlib.import_module(module_name)
        except ImportError as e:
            raise CampaignError(f"{key} = {reference!r}: cannot import {module_name}: {e}") from None
    if not callable(getattr(module, attribute, None)):
        raise CampaignError(f"{key} = {reference!r}: {module_name} has no function {attribute!r}")
    return getattr(module, attribute)


def _flat(data: object, where: str) -> dict[str, Any]:
    """{"fmu": {"variable": v}} (TOML dotted keys) and {"fmu.variable": v} alike, as "fmu.variable"."""
    table = Table(data, where)
    flat: dict[str, Any] = {}
    for key, value in table.data.items():
        if "." not in key and isinstance(value, Mapping) and not set(value) & set(DISTRIBUTIONS):
            flat.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            flat[key] = value
    return flat


@dataclass(frozen=True)
class Campaign:
    name: str
    source: SystemSource
    stop_time: float
    record: Sequence[str] | None
    design: Design
    metrics: Mapping[str, Metric | UserMetric]
    criteria: Sequence[Criterion]
    derive: Callable[[Mapping[str, Value]], Mapping[str, Value]] | None
    report: Report

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, base: str | Path = ".", name: str = "campaign") -> Campaign:
        """The campaign of a TOML document's tables; in Python the values may also be a System or a builder
        (system.build), callables (derive, metrics) and Criterion objects."""
        base = Path(base)
        top = Table(data, "")
        system_table = top.table("system")
        build = system_table.raw("build", None)
        file = system_table.raw("file", None)
        given = system_table.raw("object", None)
        if sum(x is not None for x in (build, file, given)) != 1:
            raise CampaignError("system: give one of build (a function returning a System), file (.ssp or .ssd) "
                                "and, from Python, object (a System)")
        if isinstance(build, str):
            build = _function(build, base, "system.build")
        if build is not None and not callable(build):
            raise CampaignError(f"system.build = {build!r}: expected 'file.py:function' or 'package.module:function'")
        if given is not None and not isinstance(given, System):
            raise CampaignError(f"system.object: expected a vesselfmu.harness.System, got {type(given).__name__}")
        if file is not None:
            file = (base / system_table.string("file")).resolve()
            if file.suffix not in (".ssp", ".ssd") or not file.exists():
                raise CampaignError(f"system.file = {str(file)!r}: expected an existing .ssp or .ssd file")
        arguments = system_table.table("arguments", None).data
        source = SystemSource(build, dict(arguments), file, given,
                              system_table.number("step_size", None, positive=True),
                              system_table.string("method", None, choices=("gauss-seidel", "jacobi")))
        if arguments and build is None:
            raise CampaignError("system.arguments: only a system.build function takes arguments")
        stop_time = system_table.number("stop_time", positive=True)
        record = system_table.strings("record", None)
        system_table.done()
        derive = top.raw("derive", None)
        if isinstance(derive, str):
            derive = _function(derive, base, "derive")
        if derive is not None and not callable(derive):
            raise CampaignError(f"derive = {derive!r}: expected 'file.py:function' or 'package.module:function'")
        design = design_from(_flat(top.raw("vary", {}), "vary"), samples=top.integer("samples", None, minimum=1),
                             sampling=top.string("sampling", "random", choices=SAMPLINGS),
                             seed=top.integer("seed", None))
        metrics = metrics_from(Table(top.raw("metrics", {}), "metrics").data)
        criteria = criteria_from(Table(top.raw("criteria", {}), "criteria").data, metrics)
        report_table = top.table("report", None)
        path = report_table.strings("path", None, length=2)
        waypoints = report_table.raw("waypoints", [])
        if not isinstance(waypoints, list | tuple):
            raise CampaignError(f"report.waypoints = {waypoints!r}: expected a list of points [north, east]")
        report = Report(tuple(path) if path else None, [report_table.point("waypoints", p) for p in waypoints],
                        report_table.strings("series", []), report_table.integer("worst", 3, minimum=0))
        report_table.done()
        campaign = cls(top.string("name", name), source, stop_time, record, design, metrics, criteria, derive, report)
        top.done()
        for column in [*design.order, *metrics]:
            if column in RESERVED_COLUMNS or (column in metrics and column in design.order):
                raise CampaignError(f"{column!r} names both a column of the results and "
                                    f"{'a metric' if column in metrics else 'a varied value'}: rename the metric")
        return campaign

    # ---- before any run: the system built once, every name checked against it ----

    def prepare(self) -> Plan:
        system, owned = self.source.system_to_run()
        try:
            record = list(self.record) if self.record is not None else [
                f"{c.name}.{v.name}" for c in system.components() for v in c.description.modelVariables
                if v.causality == "output"]
            components = {c.name: c for c in system.components()}
            for endpoint in record:
                _variable(components, endpoint, "system.record")
            recorded = set(record)
            for name, variable in variables_of(self.metrics):
                if variable not in recorded:
                    raise CampaignError(f"metrics.{name}: {variable} is not recorded (add it to system.record)")
            for variable in self.report.variables():
                if variable not in recorded:
                    raise CampaignError(f"report: {variable} is not recorded (add it to system.record)")
            connected = {c.target: c.source for c in system.connections}
            tasks = []
            for variant in self.design.variants():
                start = dict(variant.values)
                derived = dict(self.derive(variant.values)) if self.derive else {}
                for endpoint, value in [*start.items(), *derived.items()]:
                    key = f"vary.{endpoint}" if endpoint in start else f"derive: {endpoint}"
                    start[endpoint] = _settable(components, connected, endpoint, value, key)
                tasks.append(Task(variant.id, {n: start[n] for n in variant.values}, start))
            with tempfile.TemporaryDirectory(prefix="vesselfmu-campaign-") as folder:
                archive = ssp.write_ssp(system, Path(folder) / "system.ssp", name=self.name, stop_time=self.stop_time)
                data = archive.read_bytes()
        except HarnessError as e:
            raise CampaignError(f"system: {e}") from None
        finally:
            if owned:
                system.close()
        job = Job(archive=data, digest=archive_digest(data), stop_time=self.stop_time, record=record,
                  metrics=dict(self.metrics), criteria=list(self.criteria),
                  keep=list(dict.fromkeys(self.report.variables() or
                                          [v for _, v in variables_of(self.metrics)])))
        return Plan(self, job, tasks)


def _variable(components: Mapping[str, Any], endpoint: str, key: str) -> Any:
    fmu, sep, name = endpoint.partition(".")
    if not sep or fmu not in components:
        raise CampaignError(f"{key}: {endpoint!r} names no FMU of the system (it has {', '.join(components)}); "
                            "write 'fmu.variable'")
    try:
        return components[fmu].variable(name)
    except HarnessError as e:
        raise CampaignError(f"{key}: {e}") from None


def _settable(components: Mapping[str, Any], connected: Mapping[str, str], endpoint: str, value: Value,
              key: str) -> Value:
    """The value as its variable's type takes it; refuses what a master cannot set before initialization."""
    variable = _variable(components, endpoint, key)
    if variable.causality == "input" and endpoint in connected:
        raise CampaignError(f"{key}: {endpoint} is driven by {connected[endpoint]}, which overwrites its start value")
    if not (variable.causality in ("parameter", "input") or variable.initial in ("exact", "approx")):
        raise CampaignError(f"{key}: {endpoint} is computed by the FMU ({variable.causality}, no start value "
                            "to set); vary parameters, inputs or initial states")
    if variable.variability == "constant":
        raise CampaignError(f"{key}: {endpoint} is a constant")
    if variable.type in ("Integer", "Enumeration", "Boolean"):
        if isinstance(value, float) and not value.is_integer():
            raise CampaignError(f"{key}: {endpoint} is {variable.type}, {value!r} is not a whole number "
                                "(draw it with integer or choice)")
        return int(value)
    if variable.type != "Real":
        raise CampaignError(f"{key}: {endpoint} is {variable.type}; a campaign varies Real, Integer and Boolean")
    if not math.isfinite(value):
        raise CampaignError(f"{key}: {endpoint} = {value!r} is not finite")
    return float(value)


def archive_digest(data: bytes) -> str:
    """The hash of an .ssp archive's content (its members' names and bytes, not the zip's timestamps)."""
    import io

    digest = hashlib.sha256()
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        for member in sorted(archive.namelist()):
            digest.update(member.encode() + b"\0" + archive.read(member))
    return digest.hexdigest()


@dataclass(frozen=True)
class Plan:
    """A checked campaign: the workers' job and every variant's task."""

    campaign: Campaign
    job: Job
    tasks: list[Task]

    def columns(self) -> list[str]:
        return ["id", *self.campaign.design.order, *self.campaign.metrics, "verdict", "failed", "error"]


def load(path: str | Path) -> Campaign:
    """Reads a campaign file (TOML)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise CampaignError(f"{path}: no such campaign file") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: not TOML: {e}") from None
    try:
        return Campaign.from_mapping(data, base=path.resolve().parent, name=path.stem)
    except CampaignError as e:
        raise CampaignError(f"{path}: {e}") from None


def define(**data: Any) -> Campaign:
    """A campaign from Python: the keys and tables of the TOML file as keyword arguments."""
    return Campaign.from_mapping(data, base=Path.cwd(), name=str(data.get("name", "campaign")))
