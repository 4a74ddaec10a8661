"""docs/ is whole: every link of its pages, and of the READMEs that point into it, leads to a file
of the repository and, with an anchor, to a heading of that file; and every FMU's documentation page
holds the sections of docs/ marked for it, so that the two cannot say different things."""

from __future__ import annotations

import html
import re
import zipfile
from pathlib import Path

import pytest
from conftest import MODELS, REPOSITORY, SPECS, VESSEL_MODELS

from vesselfmu.codegen.documentation import (
    MODEL_PAGES,
    index_html,
    marked_sections,
    page_title,
    section_html,
    sections_for,
)
from vesselfmu.variables import load_model

DOCS = REPOSITORY / "docs"
PAGES = sorted(DOCS.glob("*.md"))
LINKING = [*PAGES, REPOSITORY / "README.md", REPOSITORY / "benchmarks" / "README.md"]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def anchor(heading: str) -> str:
    """The anchor a heading gets on the repository's web pages: lower case, punctuation dropped,
    spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    text = re.sub(r"(?ms)^```.*?^```", "", page.read_text(encoding="utf-8"))  # no headings in code
    return {anchor(m.group(1)) for m in re.finditer(r"(?m)^#{1,6}\s+(.+?)\s*$", text)}


def links(page: Path) -> list[str]:
    text = re.sub(r"(?ms)^```.*?^```|`[^`\n]*`", "", page.read_text(encoding="utf-8"))
    return [target for target in LINK.findall(text) if not re.match(r"[a-z]+:", target)]


def test_the_anchor_of_a_heading_is_what_the_web_pages_make_of_it():
    assert anchor("Current (3.22)-(3.23), and the sign the FMUs use") == "current-322-323-and-the-sign-the-fmus-use"
    assert anchor("`Ship3DOF`: the standard 3-DOF model (3.41)-(3.44)") == "ship3dof-the-standard-3-dof-model-341-344"


def test_docs_has_pages_and_an_index_that_names_each_of_them():
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    assert len(PAGES) > 5
    missing = [p.name for p in PAGES if p.name != "README.md" and f"]({p.name})" not in index]
    assert not missing, f"docs/README.md does not list {missing}"


@pytest.mark.parametrize("page", LINKING, ids=lambda p: str(p.relative_to(REPOSITORY)))
def test_every_link_resolves(page):
    broken = []
    for target in links(page):
        path, _, fragment = target.partition("#")
        destination = (page.parent / path).resolve() if path else page
        if not destination.exists():
            broken.append(f"{target}: no file {destination}")
        elif fragment and destination.suffix == ".md" and fragment not in anchors(destination):
            broken.append(f"{target}: no heading with the anchor #{fragment} in {destination.name}")
    assert not broken, "\n".join(broken)


def test_the_link_check_finds_a_broken_link_and_a_broken_anchor(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](#title) [gone](missing.md) [bad](#nowhere) `[code](not-a-link.md)`\n")
    found = links(page)
    assert found == ["#title", "missing.md", "#nowhere"]
    assert "title" in anchors(page) and "nowhere" not in anchors(page)


# ---- the FMUs' pages are built from the same text ----

SECTIONS = marked_sections()


def test_every_fmu_of_the_catalogue_has_a_section_of_its_own_in_docs():
    own = {s.models[0] for s in SECTIONS if len(s.models) == 1} | {
        s.models[0] for s in SECTIONS if s.heading.startswith(f"`{s.models[0]}`")}
    assert sorted(set(MODELS) - own) == []


def test_every_marker_names_fmus_of_the_catalogue_and_stands_on_a_model_page():
    assert sorted({m for s in SECTIONS for m in s.models} - set(MODELS)) == []
    for page in PAGES:
        if page.name not in MODEL_PAGES:
            assert not re.search(r"(?m)^<!-- fmu:", page.read_text(encoding="utf-8")), \
                f"{page.name} is not read for FMU pages: move the section or add the page to MODEL_PAGES"


def test_each_vessel_page_has_its_equations_and_the_corrected_current_load():
    for model in VESSEL_MODELS:
        headings = [s.heading for s in sections_for(model)]
        assert any(h.startswith(f"`{model}`") for h in headings), (model, headings)
        assert "Current (3.22)-(3.23), and the sign the FMUs use" in headings, model


@pytest.mark.parametrize("model", MODELS)
def test_the_fmu_page_holds_every_section_marked_for_it(model):
    page = index_html(SPECS[model], "{token}")
    for section in sections_for(model):
        html_of_section = section_html(section)
        assert html_of_section in page, (model, section.heading)
        for block in re.split(r"\n[ \t]*\n", section.markdown):  # its equations: blocks indented as code
            if all(line.startswith("    ") for line in block.splitlines()):
                for line in re.findall(r"(?m)^    (\S.*)$", block):
                    assert html.escape(line, quote=False) in html_of_section, line


@pytest.mark.parametrize("model", MODELS)
def test_the_fmu_page_groups_its_sections_under_the_page_they_come_from(model):
    page = index_html(SPECS[model], "{token}")
    sections = sections_for(model)
    for section in sections:
        at = page.index(section_html(section))
        group = page.rfind("<h2>", 0, at)
        assert page.startswith(f"<h2>{html.escape(page_title(section.page))} (docs/{section.page})</h2>", group), \
            (model, section.heading)
    # the chapter's equation numbers are announced where, and only where, a section of equations.md stands
    announced = "Equation numbers are those of the chapter" in page
    assert announced == any(s.page == "equations.md" for s in sections), model


def test_a_section_ends_at_the_next_heading_of_its_level_and_its_links_name_their_file(tmp_path):
    for name in MODEL_PAGES:
        (tmp_path / name).write_text("# Page\n", encoding="utf-8")
    (tmp_path / "equations.md").write_text(
        "# Page\n\n<!-- fmu: Ship3DOF -->\n## A\n\ntext, see [B](vessels.md#b)\n\n### Sub\n\n    x = 1\n\n"
        "<!-- fmu: Vessel6DOF -->\n## B\n\nother\n\n## C\n\nnot in B\n", encoding="utf-8")
    a, b = marked_sections(tmp_path)
    assert (a.heading, a.models, b.heading, b.models) == ("A", ("Ship3DOF",), "B", ("Vessel6DOF",))
    assert "### Sub" in a.markdown and "other" not in a.markdown and "not in B" not in b.markdown
    converted = section_html(a)
    assert converted.startswith("<h3>A</h3>") and "<h4>Sub</h4>" in converted
    assert "B (docs/vessels.md)" in converted and "<code>x = 1" in converted


def test_the_built_fmu_carries_the_page(fmus):
    with zipfile.ZipFile(fmus["Ship3DOF"]) as z:
        page = z.read("documentation/index.html").decode("utf-8")
    assert "<h3>Current (3.22)-(3.23), and the sign the FMUs use</h3>" in page
    assert "<h3><code>Ship3DOF</code>: the standard 3-DOF model (3.41)-(3.44)</h3>" in page


# ---- how to add a model: its examples are what the loader and the layer take ----

ADDING_A_MODEL = (DOCS / "adding-a-model.md").read_text(encoding="utf-8")


def code_blocks(language: str) -> list[str]:
    return re.findall(rf"(?ms)^```{language}\n(.*?)^```", ADDING_A_MODEL)


def test_the_variable_table_of_adding_a_model_loads_as_the_page_says(tmp_path):
    (example,) = code_blocks("toml")
    path = tmp_path / "MyShip.toml"
    path.write_text(example, encoding="utf-8")
    spec = load_model(path)
    variables = spec.by_name()
    planar = load_model(REPOSITORY / "modelDescription" / "Ship3DOFSimplified.toml").by_name()
    # the included states and the disturbance inputs are the shared file's, with its start values
    for name in ("x", "psi", "u", "r", "sog", "tauE_u", "current_y", "m11"):
        assert variables[name].start == planar[name].start and variables[name].role == planar[name].role, name
    assert variables["d22"].positive and not planar["d22"].positive  # what the include entry adds
    assert variables["tau_u"].start == 1.0e5 and variables["d11_quadratic"].role == "parameter"


def struct_members(header: str, type_name: str) -> set[str]:
    """The member names of `typedef struct { ... } type_name;` in a C header, comments left out."""
    text = re.sub(r"/\*.*?\*/", "", header, flags=re.S)
    body = re.search(rf"typedef struct \{{([^{{}}]*)\}} {type_name};", text)
    assert body, f"no typedef struct {{...}} {type_name}"
    return set(re.findall(r"(\w+)\s*;", body.group(1)))


def test_the_model_hooks_of_adding_a_model_are_those_of_the_layer():
    (example,) = code_blocks("c")
    table = re.search(r"const fmu_model_hooks model_hooks = \{(.*?)\};", example, flags=re.S)
    assert table, "the page shows the table a model file ends with"
    named = re.findall(r"\.(\w+)\s*=", table.group(1))
    header = (REPOSITORY / "fmu_src" / "shared" / "fmu_model.h").read_text(encoding="utf-8")
    members = struct_members(header, "fmu_model_hooks")
    assert {"derived_size", "initialize", "outputs", "live_states"} <= members  # the parse found the struct
    assert named and set(named) <= members, sorted(set(named) - members)
    # and every function the page's table of functions lists is a member too
    listed = set(re.findall(r"(?m)^\| `(\w+)\(", ADDING_A_MODEL))
    assert listed == members - {"derived_size"}, listed ^ (members - {"derived_size"})


def test_the_member_check_reads_a_struct_and_its_comments_away():
    header = "typedef struct {\n    size_t a; /* b; */\n    int (*f)(void);\n    fn *g;\n} T;"
    assert struct_members(header, "T") == {"a", "g"}


def test_a_section_that_points_to_another_of_its_page_finds_it_on_each_fmu_page():
    """A link #anchor inside a marked section names a heading of the same docs page: every FMU the
    section is marked for must carry that heading's section too, or its page points at nothing."""
    missing = []
    for section in SECTIONS:
        for target in re.findall(r"\]\(#([^)\s]+)\)", section.markdown):
            for model in section.models:
                if target not in {anchor(s.heading) for s in sections_for(model) if s.page == section.page}:
                    missing.append(f"{model}: {section.heading} -> #{target}")
    assert not missing, "\n".join(missing)


@pytest.mark.parametrize(("model", "heading"), [
    ("WaveGenerator", "Waves (3.24)-(3.25)"), ("Vessel6DOF", "Rigid body (3.6)-(3.11)"),
    ("Vessel6DOF", "Hydrodynamics (3.12)-(3.18)"), ("Vessel6DOF", "Restoring forces (3.19)-(3.20)"),
    ("Vessel6DOF", "The 6-DOF model (3.31)-(3.39)"), ("Vehicle6DOF", "Kinematics (3.1)-(3.5)"),
    *((m, "Notation") for m in VESSEL_MODELS)])
def test_an_fmu_page_carries_the_equations_its_section_refers_to(model, heading):
    assert heading in [s.heading for s in sections_for(model)]


@pytest.mark.parametrize("model", MODELS)
def test_the_run_it_example_sets_a_start_value_the_fmu_has(model):
    page = index_html(SPECS[model], "{token}")
    commands = re.search(r"<h2>Run it</h2>\s*<pre>(.*?)</pre>", page, flags=re.S).group(1)
    given = re.findall(r"--start-values (\S+) (\S+)", commands)
    inputs = {v.name: v.start for v in SPECS[model].of_role("input")}
    if not any(inputs.values()):
        assert given == [], (model, given)  # nothing worth showing: no line with a made-up name
    else:
        assert len(given) == 1 and given[0][0] in inputs, (model, given)
        assert float(given[0][1]) == pytest.approx(inputs[given[0][0]], rel=1e-5)
