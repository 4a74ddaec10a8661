"""documentation/index.html of an FMU; its variable table also serves `vesselfmu info`.

The page includes the sections of docs/ that are marked for the FMU (`<!-- fmu: Model ... -->` on the
line before a heading), converted from Markdown and grouped under the title of their page, so that the
repository's documentation and the FMU's say the same: the model family's equations, the conventions,
the default vessel.
"""

from __future__ import annotations

import html
import posixpath
import re
from dataclasses import dataclass
from pathlib import Path

import markdown

from ..variables import DATA, ModelSpec, Variable

DOCS = DATA / "docs"
# The pages whose marked sections go into the FMUs' pages, in the order they appear there.
MODEL_PAGES = ("conventions.md", "equations.md", "default-vessels.md", "vessels.md", "controllers.md",
               "generators.md")
_MARKER = re.compile(r"^<!-- fmu: ([A-Za-z0-9_ ]+) -->$")
_HEADING = re.compile(r"^(#{1,6}) ")
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")


@dataclass(frozen=True)
class TableRow:
    name: str
    causality: str
    variability: str
    unit: str
    start: str
    range: str
    value_references: str
    description: str


INTEGRATION_SOLVER = ("Between communication points the FMU integrates its state by the solver the parameter "
                      "<code>solver</code> chooses: the classical 4th-order Runge-Kutta method in equal substeps no "
                      "longer than <code>max_step</code> (1), or the adaptive Dormand-Prince 5(4) method within "
                      "<code>rtol</code> and <code>atol</code> (2); either way every <code>fmi2DoStep</code> ends "
                      "exactly at t + h.")
INTEGRATION_EXACT = ("The FMU moves its state by the exact solution over each communication step, so it has no "
                     "solver settings, and the result does not depend on the step size beyond the inputs' hold.")

@dataclass(frozen=True)
class DocSection:
    """A section of a docs/ page, from its heading to the next heading of the same or a higher level."""

    page: str
    heading: str
    models: tuple[str, ...]
    markdown: str  # heading included


def _outside_code(lines: list[str]) -> list[bool]:
    """For each line: True unless it is code (fenced, or indented by four spaces)."""
    fenced, outside = False, []
    for line in lines:
        if line.startswith("```"):
            fenced = not fenced
        outside.append(not fenced and not line.startswith(("```", "    ")))
    return outside


def marked_sections(docs: Path = DOCS) -> list[DocSection]:
    """Every section of the model pages that a marker names FMUs for, in page order."""
    sections = []
    for page in MODEL_PAGES:
        lines = (docs / page).read_text(encoding="utf-8").splitlines()
        outside = _outside_code(lines)
        for i, line in enumerate(lines):
            marker = _MARKER.match(line)
            if not (marker and outside[i]):
                continue
            heading = _HEADING.match(lines[i + 1]) if i + 1 < len(lines) else None
            if not heading:
                raise ValueError(f"docs/{page}:{i + 1}: an fmu marker must stand on the line before a heading")
            level, end = len(heading.group(1)), i + 2
            while end < len(lines) and not (outside[end] and (_MARKER.match(lines[end]) or (
                    (h := _HEADING.match(lines[end])) and len(h.group(1)) <= level))):
                end += 1
            sections.append(DocSection(page, lines[i + 1][level + 1:].strip(), tuple(marker.group(1).split()),
                                       "\n".join(lines[i + 1:end]).strip() + "\n"))
    return sections


def _link_as_text(match: re.Match[str]) -> str:
    """A link into the repository cannot work inside an FMU: it names the file instead."""
    text, target = match.group(1), match.group(2)
    if re.match(r"[a-z]+:", target):
        return match.group(0)
    path = target.split("#")[0]
    return f"{text} ({posixpath.normpath('docs/' + path)})" if path else text


def section_html(section: DocSection, top_level: int = 3) -> str:
    """The section as HTML, its headings moved down so that its own is an h<top_level>."""
    lines = section.markdown.splitlines()
    heading = _HEADING.match(lines[0])
    assert heading, section
    shift = top_level - len(heading.group(1))
    text = "\n".join(("#" * shift + _LINK.sub(_link_as_text, line)) if keep and _HEADING.match(line) else
                     _LINK.sub(_link_as_text, line) if keep else line
                     for line, keep in zip(lines, _outside_code(lines), strict=True))
    return markdown.markdown(text, extensions=["tables", "fenced_code"], output_format="html")


def sections_for(identifier: str, docs: Path = DOCS) -> list[DocSection]:
    return [s for s in marked_sections(docs) if identifier in s.models]


def page_title(page: str, docs: Path = DOCS) -> str:
    """The title of a docs/ page: the text of its first heading."""
    for line in (docs / page).read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].strip()
    raise ValueError(f"docs/{page} has no title (a heading '# ...')")


DOCS_SECTIONS = ("<p>The sections from here to the FMU's own equations are those of the vesselfmu documentation "
                 "(docs/ in its repository) that concern this FMU, under the title of the page each stands on.</p>")
EQUATION_NUMBERS = ("<p>Equation numbers are those of the chapter \"Modeling of Ocean Vessels\" that the vesselfmu "
                    "models implement (SNAME notation: x north, y east, z down; SI units, angles in radians).</p>")


def sections_html(identifier: str, docs: Path = DOCS) -> str:
    """The sections of docs/ marked for the FMU, under an h2 of the page each comes from, in page order."""
    sections = sections_for(identifier, docs)
    parts = [DOCS_SECTIONS] if sections else []
    for page in dict.fromkeys(s.page for s in sections):
        parts.append(f"<h2>{html.escape(page_title(page, docs))} (docs/{page})</h2>")
        if page == "equations.md":
            parts.append(EQUATION_NUMBERS)
        parts += [section_html(s) for s in sections if s.page == page]
    return "\n".join(parts)


def _number(x: float | None) -> str:
    return "" if x is None else f"{x:.6g}"


def table_rows(spec: ModelSpec) -> list[TableRow]:
    """One row per declared member: an array shows as name[1..n] with its start values."""
    groups: dict[tuple[str, str], list[Variable]] = {}
    for v in sorted(spec.variables, key=lambda v: v.value_reference):
        groups.setdefault((v.role, v.c_name), []).append(v)
    rows = []
    for elements in groups.values():
        first, last = elements[0], elements[-1]
        if len(elements) == 1:
            name, start = first.name, _number(first.start)
            vrs = str(first.value_reference)
        else:
            name = f"{first.c_name}[{','.join('1' for _ in first.c_index)}..{last.name[len(first.c_name) + 1:-1]}]"
            columns = len({v.c_index[-1] for v in elements})
            values = [_number(v.start) for v in elements]
            start = "; ".join(", ".join(values[i:i + columns]) for i in range(0, len(values), columns))
            vrs = f"{first.value_reference}-{last.value_reference}"
        low = ">0" if first.positive else _number(first.min)
        bounds = "" if not (low or first.max is not None) else f"[{low or '-inf'}, {_number(first.max) or 'inf'}]"
        role = "output (state)" if first.role == "state" else first.causality
        units = list(dict.fromkeys(v.unit or "" for v in elements))  # a 6-DOF matrix has one per block
        rows.append(TableRow(name, role, first.variability, " | ".join(units), start, bounds, vrs, first.description))
    return rows


_CSS = """body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;line-height:1.4}
table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #bbb;padding:.2em .5em;vertical-align:top}
th{background:#eee}pre{background:#f6f6f6;padding:.8em;overflow-x:auto}code{background:#f6f6f6}"""


def run_commands(spec: ModelSpec) -> list[str]:
    """fmpy's command lines that run the FMU: its default experiment, and one with a start value for the
    first input whose start is not 0 (none for an FMU without such an input)."""
    commands = [f"fmpy simulate {spec.identifier}.fmu --show-plot"]
    example = next((v for v in spec.of_role("input") if v.start), None)
    if example is not None:
        commands.append(f"fmpy simulate {spec.identifier}.fmu --start-values {example.name} {example.start:g} "
                        "--output-file result.csv")
    return commands


def interfaces(spec: ModelSpec) -> str:
    """The interfaces the model's FMUs offer: its FMI 2.0 FMU and its FMI 3.0 FMU, built from the same sources."""
    kinds = "Co-Simulation and Model Exchange" if spec.model_exchange else "Co-Simulation"
    return f"FMI 2.0 and FMI 3.0 {kinds}"


def index_html(spec: ModelSpec, token: str) -> str:
    e = html.escape
    doc = spec.documentation
    rows = "\n".join(
        "<tr>" + "".join(f"<td>{e(c)}</td>" for c in (r.name, r.causality, r.variability, r.unit, r.start,
                                                         r.range, r.value_references, r.description)) + "</tr>"
        for r in table_rows(spec))
    notes = "".join(f"<p>{e(p.strip())}</p>" for p in doc.get("doc_notes", "").strip().split("\n") if p.strip())
    shared = sections_html(spec.identifier)
    de = spec.default_experiment
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{e(spec.identifier)}</title><style>{_CSS}</style></head>
<body>
<h1>{e(spec.identifier)}: {e(spec.title)}</h1>
<p>{e(spec.description)}</p>
<p>{e(interfaces(spec))}, instantiation token <code>{e(token)}</code>. Generated by vesselfmu from
<code>modelDescription/{e(spec.identifier)}.toml</code>, the one place this FMU's variables are declared.</p>
{shared}
<h2>Equations as this FMU implements them</h2>
<pre>{e(doc.get("doc_equations", "").strip())}</pre>
<h2>Default vessel</h2>
<p>{e(doc.get("doc_vessel", ""))}</p>
<p>Source: {e(doc.get("doc_source", ""))}</p>
<h2>Notes</h2>
{notes}
<h2>Integration</h2>
<p>{INTEGRATION_EXACT if spec.exact_flow else INTEGRATION_SOLVER} Inputs are held constant over a communication
step (zero-order hold). The default experiment runs from {de["start"]:g} s to {de["stop"]:g} s with a
communication step of {de["step"]:g} s.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th>
<th>value reference</th><th>description</th></tr>
{rows}
</table>
<h2>Run it</h2>
<pre>{e(chr(10).join(run_commands(spec)))}</pre>
</body></html>
"""

