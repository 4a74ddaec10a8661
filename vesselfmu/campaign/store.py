"""The results of a campaign in its output folder, written by the coordinating process only:

    results.csv        one row per finished variant, appended and flushed as each one finishes:
                       id, the varied values, every metric, verdict, failed (the criteria it failed), error
    system.ssp         the system that ran, with its FMUs (what --resume checks it continues)
    trajectories/      per variant, time and the report's variables, thinned (numpy .npy)

CSV rather than Parquet: a CSV file grows by appending a line, so a row is on disk as soon as its variant
finishes and a campaign killed at any moment keeps every row but at most a partial last line, which
--resume drops. A Parquet file is readable only once its footer is written at the end, so an
interrupted campaign would lose everything (or it would need a file per row). Numbers are written with
repr, which reads back bitwise, and any tool reads CSV (pandas.read_csv, a spreadsheet) with no extra
dependency here.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .spec import Plan, archive_digest
from .tables import CampaignError
from .variant import Task, VariantResult

RESULTS = "results.csv"
SYSTEM = "system.ssp"
TRAJECTORIES = "trajectories"


def _text(value: object) -> str:
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _number(text: str) -> float:
    return float(text) if text else math.nan


class ResultStore:
    def __init__(self, folder: Path, plan: Plan) -> None:
        self.folder = folder
        self.plan = plan
        self.columns = plan.columns()
        self.path = folder / RESULTS
        self.rows: dict[int, dict[str, object]] = {}
        first = plan.tasks[0].values if plan.tasks else {}
        self.whole = {n for n, v in first.items() if isinstance(v, int)}  # Integer variables

    @classmethod
    def in_folder(cls, folder: str | Path, plan: Plan, *, resume: bool = False) -> ResultStore:
        """The store of `folder`: new, or with --resume the rows already there, checked against the plan."""
        store = cls(Path(folder), plan)
        store.folder.mkdir(parents=True, exist_ok=True)
        system = store.folder / SYSTEM
        if store.path.exists() and not resume:
            raise CampaignError(f"{store.path} holds results already: continue that campaign with --resume, "
                                "or give another --out")
        if resume and store.path.exists():
            if system.exists() and archive_digest(system.read_bytes()) != plan.job.digest:
                raise CampaignError(f"{system}: the system (its FMUs, connections or start values) changed "
                                    "since the campaign began; give another --out to run the new one")
            store._read()
        else:
            with store.path.open("w", newline="", encoding="utf-8") as f:
                csv.writer(f).writerow(store.columns)
        if not system.exists() or archive_digest(system.read_bytes()) != plan.job.digest:
            partial = system.with_suffix(".ssp.part")
            partial.write_bytes(plan.job.archive)
            os.replace(partial, system)
        (store.folder / TRAJECTORIES).mkdir(exist_ok=True)
        return store

    def _read(self) -> None:
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):  # the line being written when the coordinator was killed
            data = data[:data.rfind(b"\n") + 1]
            self.path.write_bytes(data)
        lines = data.decode().splitlines()
        reader = csv.reader(lines)
        header = next(reader, None)
        if header != self.columns:
            raise CampaignError(f"{self.path} has the columns {header}, this campaign {self.columns}: it holds "
                                "another campaign's results; give another --out")
        tasks = {t.id: t for t in self.plan.tasks}
        for cells in reader:
            row = self._parse(cells)
            task = tasks.get(row["id"])  # type: ignore[arg-type]
            if task is None or any(_text(task.values[n]) != cells[1 + k]
                                   for k, n in enumerate(self.plan.campaign.design.order)):
                raise CampaignError(f"{self.path}: row id {cells[0]} has other values than this campaign's "
                                    "variant of that id (the campaign changed?); give another --out")
            self.rows[row["id"]] = row  # type: ignore[index]

    def _parse(self, cells: Sequence[str]) -> dict[str, object]:
        row: dict[str, object] = dict(zip(self.columns, cells, strict=True))
        row["id"] = int(cells[0])
        for name in self.plan.campaign.design.order:
            row[name] = int(row[name]) if name in self.whole else float(row[name])  # type: ignore[arg-type]
        for name in self.plan.campaign.metrics:
            row[name] = _number(row[name])  # type: ignore[arg-type]
        return row

    def pending(self, tasks: Sequence[Task]) -> list[Task]:
        return [t for t in tasks if t.id not in self.rows]

    def write(self, result: VariantResult) -> bool:
        """Appends the variant's row (once: a variant that comes back twice is written once)."""
        if result.id in self.rows:
            return False
        if result.trajectory is not None:
            path = self.folder / TRAJECTORIES / f"{result.id}.npy"
            partial = path.with_suffix(".part.npy")
            np.save(partial, result.trajectory)
            os.replace(partial, path)
        cells = [str(result.id), *(_text(result.values[n]) for n in self.plan.campaign.design.order),
                 *(_text(result.metrics.get(n, math.nan)) for n in self.plan.campaign.metrics),
                 result.verdict, "; ".join(result.failed), result.error]
        with self.path.open("a", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow(cells)
        self.rows[result.id] = self._parse(cells)
        return True

    def trajectory(self, variant_id: int) -> np.ndarray | None:
        path = self.folder / TRAJECTORIES / f"{variant_id}.npy"
        return np.load(path) if path.exists() else None

    def ordered_rows(self) -> list[dict[str, object]]:
        return [self.rows[k] for k in sorted(self.rows)]
