"""The summary of a campaign, printed and as a self-contained HTML report (report.html in the output
folder, its figures embedded as base64 PNG): the pass rate, each metric's distribution, the worst
variants; histograms of the metrics, the envelope of the trajectories, and plots of the worst variants,
which are run again alone in this process for their whole recording (vesselfmu.plots draws them)."""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .verdicts import ERROR, FAIL, PASS, margin

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .coordinator import Outcome
    from .spec import Plan
    from .store import ResultStore

REPORT = "report.html"


def worst(outcome: Outcome, most: int) -> list[dict[str, object]]:
    """The variants that failed worst (errors first, then by margin), at most `most`; passing ones only
    when there are criteria and fewer failures than `most`, the narrowest passes first."""
    criteria = list(outcome.plan.campaign.criteria)
    if not criteria:
        return [r for r in outcome.rows if r["verdict"] == ERROR][:most]

    def badness(row: dict[str, object]) -> float:
        if row["verdict"] == ERROR:
            return math.inf
        return margin(criteria, {c.metric: row[c.metric] for c in criteria})  # type: ignore[misc]

    return sorted(outcome.rows, key=lambda r: (-badness(r), r["id"]))[:most]


def _distribution(values: np.ndarray) -> list[str]:
    finite = values[np.isfinite(values)]
    if not len(finite):
        return ["-"] * 5 + [str(len(values))]
    quantiles = np.quantile(finite, [0.0, 0.05, 0.5, 0.95, 1.0])
    return [f"{q:.4g}" for q in quantiles] + [str(len(values) - len(finite))]


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(str(x)) for x in column) for column in zip(header, *rows, strict=True)]
    return "\n".join("  ".join(str(x).ljust(w) for x, w in zip(row, widths, strict=True)).rstrip()
                     for row in [header, ["-" * w for w in widths], *rows])


def _tables(outcome: Outcome) -> tuple[str, list[str], list[list[str]], list[str], list[list[str]]]:
    campaign = outcome.plan.campaign
    n = len(outcome.rows)
    passed = outcome.count(PASS)
    headline = (f"campaign {campaign.name}: {n} variants: {passed} passed, {outcome.count(FAIL)} failed, "
                f"{outcome.count(ERROR)} errors ({100.0 * passed / n if n else 0.0:.1f} % passed); "
                f"{outcome.ran} run in {outcome.seconds:.1f} s on {outcome.engine}")
    metric_header = ["metric", "min", "5 %", "median", "95 %", "max", "inf/nan", "criterion"]
    criteria = {c.metric: c.text() for c in campaign.criteria}
    metric_rows = [[name, *_distribution(np.array([r[name] for r in outcome.rows if r["verdict"] != ERROR],
                                                  dtype=float)), criteria.get(name, "")]
                   for name in campaign.metrics]
    names = list(campaign.design.order)
    worst_header = ["id", "verdict", *names, *campaign.metrics, "why"]
    worst_rows = [[str(r["id"]), str(r["verdict"]), *(f"{r[v]:.6g}" if isinstance(r[v], float) else str(r[v])
                                                       for v in names),
                   *(f"{r[m]:.4g}" for m in campaign.metrics), str(r["error"] or r["failed"])]
                  for r in worst(outcome, max(campaign.report.worst, 5))]
    return headline, metric_header, metric_rows, worst_header, worst_rows


def summary(outcome: Outcome) -> str:
    """The printed summary: pass rate, each metric's distribution, the worst variants."""
    headline, metric_header, metric_rows, worst_header, worst_rows = _tables(outcome)
    parts = [headline]
    if metric_rows:
        parts.append(_table(metric_header, metric_rows))
    if worst_rows:
        parts.append("worst variants:\n" + _table(worst_header, worst_rows))
    return "\n\n".join(parts)


# ---- figures ----

def _png(figure: Figure) -> str:
    from matplotlib import pyplot as plt

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90)
    plt.close(figure)
    return base64.b64encode(buffer.getvalue()).decode()


def _histograms(outcome: Outcome) -> Figure | None:
    from ..plots import _pyplot

    campaign = outcome.plan.campaign
    if not campaign.metrics or not outcome.rows:
        return None
    plt = _pyplot()
    columns = min(3, len(campaign.metrics))
    rows = math.ceil(len(campaign.metrics) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.0 * rows), layout="constrained",
                                squeeze=False)
    criteria = {c.metric: c for c in campaign.criteria}
    for ax, name in zip(axes.flat, campaign.metrics, strict=False):
        values = np.array([r[name] for r in outcome.rows if r["verdict"] != ERROR], dtype=float)
        finite = values[np.isfinite(values)]
        ax.hist(finite, bins=min(30, max(5, len(finite) // 4)), color="tab:blue", alpha=0.8)
        criterion = criteria.get(name)
        for limit in (criterion.minimum, criterion.maximum) if criterion else ():
            if math.isfinite(limit):
                ax.axvline(limit, color="tab:red", lw=1.5, label="criterion")
        off = len(values) - len(finite)
        ax.set(title=name + (f" ({off} inf/nan)" if off else ""), ylabel="variants")
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(campaign.metrics):]:
        ax.set_visible(False)
    return figure


def _envelopes(outcome: Outcome, store: ResultStore) -> Figure | None:
    from ..plots import _pyplot

    report = outcome.plan.campaign.report
    keep = list(outcome.plan.job.keep)
    trajectories = {r["id"]: store.trajectory(r["id"]) for r in outcome.rows if r["verdict"] != ERROR}  # type: ignore[arg-type]
    trajectories = {k: v for k, v in trajectories.items() if v is not None}
    if not trajectories:
        return None
    verdicts = {r["id"]: r["verdict"] for r in outcome.rows}
    series = list(report.series) or [v for v in keep if v not in (report.path or ())]
    plt = _pyplot()
    panels = len(series) + (1 if report.path else 0)
    figure, axes = plt.subplots(1, panels, figsize=(5.0 * panels, 4.2), layout="constrained", squeeze=False)
    axes = list(axes.flat)
    if report.path:
        ax = axes.pop(0)
        x, y = (1 + keep.index(v) for v in report.path)
        for k, t in trajectories.items():
            failed = verdicts[k] != PASS
            ax.plot(t[:, y], t[:, x], color="tab:red" if failed else "tab:blue", lw=0.6 if failed else 0.4,
                    alpha=0.8 if failed else 0.25, zorder=3 if failed else 2)
        if report.waypoints:
            wx, wy = zip(*report.waypoints, strict=True)
            ax.plot(wy, wx, "ks--", ms=4, lw=0.8, zorder=4)
        ax.set(xlabel="east y [m]", ylabel="north x [m]", title="paths (red: not passed)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    for ax, name in zip(axes, series, strict=True):
        column = 1 + keep.index(name)
        length = min(len(t) for t in trajectories.values())
        time = next(iter(trajectories.values()))[:length, 0]
        stack = np.array([t[:length, column] for t in trajectories.values()])
        ax.fill_between(time, stack.min(axis=0), stack.max(axis=0), color="tab:blue", alpha=0.2, label="min-max")
        ax.fill_between(time, *np.quantile(stack, [0.05, 0.95], axis=0), color="tab:blue", alpha=0.35,
                        label="5-95 %")
        ax.plot(time, np.median(stack, axis=0), color="tab:blue", lw=1.0, label="median")
        ax.set(title=f"{name}: envelope of {len(stack)} variants", xlabel="time [s]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    return figure


def variant_figure(plan: Plan, row: dict[str, object], recording: np.ndarray) -> Figure:
    """One variant's whole recording: the standard plot with the report's path and series, or the
    series alone when the report names no path."""
    from .. import plots

    report = plan.campaign.report
    series = list(report.series) or [v for v in plan.job.keep if v not in (report.path or ())]
    title = f"variant {row['id']}: {row['verdict']}" + (f" ({row['failed']})" if row.get("failed") else "")
    if report.path:
        return plots.standard(recording, path=report.path, waypoints=report.waypoints,
                              extra={name: [name] for name in series}, title=title)
    plt = plots._pyplot()
    figure, axes = plt.subplots(len(series), 1, figsize=(8, 2.2 * len(series)), layout="constrained",
                                squeeze=False, sharex=True)
    for ax, name in zip(axes.flat, series, strict=True):
        plots.draw_series(ax, recording, [name], title=name)
    figure.suptitle(title)
    return figure


def write_html(outcome: Outcome, store: ResultStore) -> Path:
    """report.html in the output folder: the summary's tables and the figures, in one file."""
    from .coordinator import rerun

    headline, metric_header, metric_rows, worst_header, worst_rows = _tables(outcome)
    sections = [f"<h1>Campaign {html.escape(outcome.plan.campaign.name)}</h1>", f"<p>{html.escape(headline)}</p>"]

    def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
        return f"<table><tr>{head}</tr>{body}</table>"

    if metric_rows:
        sections += ["<h2>Metrics</h2>", table(metric_header, metric_rows)]
    if worst_rows:
        sections += ["<h2>Worst variants</h2>", table(worst_header, worst_rows)]
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        sections.append("<p>No figures: matplotlib is not installed (pip install vesselfmu[demo]).</p>")
    else:
        for title, figure in (("Histograms of the metrics", _histograms(outcome)),
                              ("Envelope of the trajectories", _envelopes(outcome, store))):
            if figure is not None:
                sections += [f"<h2>{title}</h2>", f'<img alt="{title}" src="data:image/png;base64,{_png(figure)}">']
        shown = [r for r in worst(outcome, outcome.plan.campaign.report.worst) if r["verdict"] != ERROR]
        if shown:
            sections.append("<h2>Worst variants, run again alone</h2>")
        for row in shown:
            _, recording = rerun(outcome.plan, row["id"])  # type: ignore[arg-type]
            if recording is not None:
                sections.append(f'<img alt="variant {row["id"]}" src="data:image/png;base64,'
                                f'{_png(variant_figure(outcome.plan, row, recording))}">')
    style = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:90%}"
             "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}img{max-width:100%}")
    path = outcome.folder / REPORT
    name = html.escape(outcome.plan.campaign.name)
    path.write_text(f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{name}</title><style>{style}"
                    "</style></head><body>\n" + "\n".join(sections) + "\n</body></html>\n", encoding="utf-8")
    return path
