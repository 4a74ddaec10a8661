"""The coordinating process: checks the campaign, sends the variants out, writes each row as it comes
back, and sums up. Only this process writes the results, so rows are never written twice."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .engines import engine as make_engine
from .spec import Campaign, Plan
from .store import ResultStore
from .tables import CampaignError
from .variant import Task, VariantResult, VariantRunner
from .verdicts import ERROR, FAIL, PASS


@dataclass
class Outcome:
    """What a campaign (or its continuation) came to."""

    plan: Plan
    folder: Path
    rows: list[dict[str, object]]  # of the variants asked for (all, or those of ids), finished
    asked: int  # how many variants were asked for
    ran: int  # variants run by this call (not those found done by --resume)
    seconds: float
    engine: str
    restarts: int = 0  # broken process pools made anew
    interrupted: bool = False

    def count(self, verdict: str) -> int:
        return sum(row["verdict"] == verdict for row in self.rows)

    @property
    def passed(self) -> bool:
        """Every variant asked for finished and passed."""
        return not self.interrupted and len(self.rows) == self.asked and self.count(PASS) == len(self.rows)

    def failing(self) -> list[dict[str, object]]:
        return [row for row in self.rows if row["verdict"] != PASS]

    def failure_message(self, most: int = 10) -> str:
        """Names the failing variants, their values and what they failed (or the error)."""
        bad = self.failing()
        names = self.plan.campaign.design.order
        lines = [f"campaign {self.plan.campaign.name}: {len(bad)} of {len(self.rows)} variants did not pass "
                 f"({self.count(FAIL)} failed their criteria, {self.count(ERROR)} errors)"]
        for row in bad[:most]:
            values = ", ".join(f"{n} = {row[n]!r}" for n in names)
            why = row["error"] if row["verdict"] == ERROR else row["failed"]
            lines.append(f"  variant {row['id']} ({values}): {row['verdict']}: {why}")
        if len(bad) > most:
            lines.append(f"  ... and {len(bad) - most} more in {self.folder / 'results.csv'}")
        return "\n".join(lines)


def run(campaign: Campaign | Plan, out: str | Path, *, workers: int = 1, scheduler: str | None = None,
        resume: bool = False, ids: Iterable[int] | None = None, progress: bool | None = False,
        report: bool = True) -> Outcome:
    """Runs the campaign's variants (all, or those of `ids`) into the folder `out`; with resume, only those
    not finished there. A Campaign is prepared (checked, its system built once) first; a Plan, what
    Campaign.prepare() made, runs as it is. progress: a bar with ETA on standard error (None: when it is a
    terminal)."""
    from tqdm import tqdm

    plan = campaign if isinstance(campaign, Plan) else campaign.prepare()
    tasks = _selected(plan, ids)
    store = ResultStore.in_folder(out, plan, resume=resume)
    pending = store.pending(tasks)
    chosen = make_engine(workers, scheduler)
    started = time.perf_counter()
    ran, interrupted = 0, False
    results = chosen.results(plan.job, pending) if pending else (r for r in ())
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(pending), unit="variant",
               disable=None if progress is None else not progress, desc=plan.campaign.name, dynamic_ncols=True)
    try:
        for result in results:
            if store.write(result):
                ran += 1
                bar.update()
                if result.verdict != PASS:
                    bar.set_postfix_str(f"{sum(r['verdict'] != PASS for r in store.rows.values())} not passed")
    except KeyboardInterrupt:
        interrupted = True
    finally:
        results.close()  # type: ignore[attr-defined]
        bar.close()
    wanted = {t.id for t in tasks}
    outcome = Outcome(plan, Path(out), [r for r in store.ordered_rows() if r["id"] in wanted], len(tasks), ran,
                      time.perf_counter() - started, chosen.name, getattr(chosen, "restarts", 0), interrupted)
    if report and not interrupted:
        from .report import write_html

        write_html(outcome, store)
    return outcome


def _selected(plan: Plan, ids: Iterable[int] | None) -> list[Task]:
    if ids is None:
        return plan.tasks
    by_id = {t.id: t for t in plan.tasks}
    wanted = list(ids)
    unknown = [i for i in wanted if i not in by_id]
    if unknown:
        raise CampaignError(f"no variant {unknown[0]}: the campaign has ids 0 to {len(plan.tasks) - 1}")
    return [by_id[i] for i in wanted]


def rerun(plan: Plan, variant_id: int) -> tuple[VariantResult, np.ndarray | None]:
    """One variant again, alone in this process: its row and its full recording (None if it failed)."""
    task = _selected(plan, [variant_id])[0]
    runner = VariantRunner(plan.job)
    try:
        result = runner.run(task, keep_recording=True)
        return result, result.recording
    finally:
        runner.close()
