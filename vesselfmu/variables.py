"""The one source of truth of an FMU: its variable table in modelDescription/<Model>.toml.

Everything else about a variable (modelDescription.xml, the C structs and value-reference
table, the documentation) is derived from what this module loads, so nothing can drift.

A model's file may include what several models share, from modelDescription/shared/: an entry
{ include = "planar_vessel.toml" } of its [[input]] table stands for that file's inputs, in its place,
and so for each table. Every file is valid TOML on its own and each variable is declared in one file.

Value references are banded by role and unique across types: states and other outputs from 1,
inputs from 1001, model parameters from 2001, solver settings common to all FMUs from 9001. A model
integrated by a solver also has Model Exchange, whose continuous-state vector is the layer's state
vector ([[state]] variables, then [[internal_state]] elements), and every continuous state must be a
variable: its internal states are local variables from 10001 (the j-th element 10001 + j) and the
derivative of state-vector element k is der(<state>) at 20001 + k. Those are derived here, not declared.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .units import derivative_unit, unit

PACKAGE = Path(__file__).resolve().parent
REPOSITORY = PACKAGE.parent
# A checkout keeps the variable tables and the C sources at its top, beside the package; an installed wheel
# carries the same two folders inside the package as package data (pyproject.toml maps them to vesselfmu/data/).
IN_CHECKOUT = not (PACKAGE / "data").is_dir()
DATA = REPOSITORY if IN_CHECKOUT else PACKAGE / "data"
MODEL_DESCRIPTIONS = DATA / "modelDescription"
FMU_SOURCES = DATA / "fmu_src"
SHARED_TOML = MODEL_DESCRIPTIONS / "shared"
COMMON_TOML = SHARED_TOML / "common.toml"

BANDS = {"state": 1, "output": 1, "input": 1001, "parameter": 2001, "solver": 9001, "internal": 10001,
         "derivative": 20001}
ROLES = ("state", "output", "input", "parameter")  # table names in a model's TOML, in value-reference order


@dataclass(frozen=True)
class Variable:
    """One FMI ScalarVariable."""

    name: str  # FMI name; array elements use structured names, e.g. wind_CX[3] or MA[1,2]
    value_reference: int
    role: str  # state | output | input | parameter | solver | internal | derivative
    type: str  # Real | Integer | Boolean
    unit: str | None
    description: str
    start: float | None
    min: float | None
    max: float | None
    positive: bool  # strictly > 0, checked at initialization
    tunable: bool
    depends_on: tuple[str, ...] | None  # knowns an initial unknown is computed from; None: all of them
    exact_output: bool  # an output whose start value is given (and seeds internal states)
    c_name: str  # the C struct member (or state index) that holds it
    c_index: tuple[int, ...]  # element of an array member, 0-based
    display_unit: str | None = None  # what tools show it in, when not its unit's preferred display
    derivative_of: str | None = None  # a state derivative's state

    @property
    def causality(self) -> str:
        return {"state": "output", "output": "output", "input": "input", "internal": "local",
                "derivative": "local"}.get(self.role, "parameter")

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "tunable" if self.tunable else "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    @property
    def initial(self) -> str | None:
        if self.role in ("state", "parameter", "solver"):
            return "exact"
        if self.role == "output":
            return "exact" if self.exact_output else "calculated"
        if self.role in ("internal", "derivative"):
            return "calculated"  # an internal state is seeded from exact outputs (or 0), not set
        return None  # inputs carry a start value but no initial attribute

    @property
    def c_section(self) -> str:
        return {
            "state": "FMU_SECTION_STATES",
            "output": "FMU_SECTION_OUTPUTS",
            "input": "FMU_SECTION_INPUTS",
            "parameter": "FMU_SECTION_PARAMETERS",
            "solver": "FMU_SECTION_SOLVER",
            "internal": "FMU_SECTION_STATES",
        }[self.role]


@dataclass(frozen=True)
class Member:
    """A C struct member: one scalar variable or an array of them."""

    role: str
    c_name: str
    c_type: str
    shape: tuple[int, ...]


@dataclass
class ModelSpec:
    identifier: str
    title: str
    description: str
    physics_sources: list[str]
    default_experiment: dict[str, float]
    documentation: dict[str, str]
    variables: list[Variable]
    members: list[Member]
    internal_states: list[tuple[str, int]] = field(default_factory=list)  # (name, size): in the state vector
    toml_paths: list[Path] = field(default_factory=list)
    exact_flow: bool = False  # the model advances its state exactly; no solver, so no solver settings
    # Model Exchange's extra variables, in value-reference order: the internal states, then der(<state>) of every
    # element of the state vector. Empty for an exact-flow model, which has no Model Exchange.
    local_variables: list[Variable] = field(default_factory=list)

    @property
    def model_exchange(self) -> bool:
        """A solver integrates the model, so a foreign solver can: it offers Model Exchange too."""
        return not self.exact_flow

    def by_name(self) -> dict[str, Variable]:
        return {v.name: v for v in self.variables}

    def of_role(self, *roles: str) -> list[Variable]:
        return [v for v in self.variables if v.role in roles]

    @property
    def n_states(self) -> int:
        return len(self.of_role("state")) + sum(size for _, size in self.internal_states)

    def continuous_states(self) -> list[Variable]:
        """The variables of the state vector, in its order (Model Exchange's continuous states): the states, then
        each internal-state element as the output of its name that shows it (the 6-DOF quaternion) or else as
        a local variable. None without Model Exchange."""
        if not self.model_exchange:
            return []
        shown = {v.name: v for v in [*self.of_role("output"), *self.local_variables] if v.role != "derivative"}
        internal = [shown[name] for name, size in self.internal_states
                    for name, _ in _element_names(name, (size,) if size > 1 else ())]
        return sorted(self.of_role("state"), key=lambda v: v.value_reference) + internal

    def derivatives(self) -> list[Variable]:
        """der(<state>) of each continuous state, in state-vector order."""
        return [v for v in self.local_variables if v.role == "derivative"]


C_TYPES = {"Real": "double", "Integer": "int", "Boolean": "int"}
_KNOWN_KEYS = {"name", "type", "unit", "description", "start", "min", "max", "positive", "tunable", "size",
               "depends_on", "initial", "display_unit"}


def _element_names(name: str, shape: tuple[int, ...]) -> list[tuple[str, tuple[int, ...]]]:
    if not shape:
        return [(name, ())]
    out = []
    for index in itertools.product(*(range(n) for n in shape)):
        label = ",".join(str(i + 1) for i in index)
        out.append((f"{name}[{label}]", index))
    return out


def _element_unit(spec: str | list[str] | None, shape: tuple[int, ...], index: tuple[int, ...],
                  where: str) -> str | None:
    """A generalised 6-DOF vector or matrix mixes linear and angular axes: its unit is given per
    block, [linear, angular] for a vector of 6 and [linear-linear, mixed, angular-angular] for a
    6 x 6 matrix (the two mixed blocks share a unit: N/rad = N.m/m)."""
    if not isinstance(spec, list):
        return spec
    if shape == (6,) and len(spec) == 2:
        return spec[index[0] >= 3]
    if shape == (6, 6) and len(spec) == 3:
        return spec[(index[0] >= 3) + (index[1] >= 3)]
    raise ValueError(f"{where}: a list of units is for 6-vectors (2 units) and 6 x 6 matrices (3 units)")


def _flatten_start(start: Any, shape: tuple[int, ...], where: str) -> list[float | None]:
    count = math.prod(shape) if shape else 1
    if start is None:
        return [None] * count
    if not shape:
        if isinstance(start, list):
            raise ValueError(f"{where}: a scalar variable has a list as start")
        return [float(start)]
    values: list[Any] = start
    for _ in range(len(shape) - 1):
        values = [x for row in values for x in row]
    if not isinstance(start, list):
        return [float(start)] * count
    if len(values) != count:
        raise ValueError(f"{where}: start has {len(values)} values, shape {shape} needs {count}")
    return [float(x) for x in values]


def _load_entries(entries: list[dict[str, Any]], role: str, band_start: int, where: str,
                  variables: list[Variable], members: list[Member]) -> None:
    vr = band_start
    for entry in entries:
        unknown = set(entry) - _KNOWN_KEYS
        if unknown:
            raise ValueError(f"{where}: variable {entry.get('name')!r} has unknown keys {sorted(unknown)}")
        name = entry["name"]
        vtype = entry.get("type", "Real")
        if vtype not in C_TYPES:
            raise ValueError(f"{where}: {name}: type must be one of {sorted(C_TYPES)}")
        size = entry.get("size", ())
        shape = (size,) if isinstance(size, int) else tuple(size)
        unit_spec = entry.get("unit")
        if vtype == "Real":
            if unit_spec is None:
                raise ValueError(f"{where}: Real variable {name} has no unit (use \"1\" for a dimensionless one)")
            for u in unit_spec if isinstance(unit_spec, list) else [unit_spec]:
                shown = unit(u).display_names()
                if "display_unit" in entry and entry["display_unit"] not in shown:
                    raise ValueError(f"{where}: {name}: display_unit {entry['display_unit']!r} is not one of {u}'s "
                                     f"units ({', '.join(shown)})")
        elif "display_unit" in entry:
            raise ValueError(f"{where}: {name}: only a Real has a display unit")
        if "description" not in entry:
            raise ValueError(f"{where}: variable {name} has no description")
        if role in ("state", "input", "parameter", "solver") and "start" not in entry:
            raise ValueError(f"{where}: {role} {name} needs a start value")
        if entry.get("tunable"):
            # The shared layer derives data (a factorised mass matrix) from the parameters once, at
            # initialization; a tunable parameter would need that redone after each change.
            raise ValueError(f"{where}: {name}: tunable parameters are not supported yet")
        exact_output = role == "output" and entry.get("initial") == "exact"
        if "initial" in entry and not exact_output:
            raise ValueError(f"{where}: {name}: only an output can declare initial = \"exact\"")
        if exact_output and "start" not in entry:
            raise ValueError(f"{where}: output {name} has initial = \"exact\" but no start value")
        if role == "output" and not exact_output and "depends_on" not in entry:
            raise ValueError(f"{where}: output {name} must say what it is computed from (depends_on)")
        if role == "state" and (shape or vtype != "Real"):
            raise ValueError(f"{where}: state {name} must be a scalar Real")
        starts = _flatten_start(entry.get("start"), shape, f"{where}: {name}")
        members.append(Member(role, name, C_TYPES[vtype], shape))
        for (element, index), start in zip(_element_names(name, shape), starts, strict=True):
            variables.append(Variable(
                name=element, value_reference=vr, role=role, type=vtype,
                unit=_element_unit(unit_spec, shape, index, f"{where}: {name}"),
                description=entry["description"], start=start, min=entry.get("min"), max=entry.get("max"),
                positive=bool(entry.get("positive", False)), tunable=bool(entry.get("tunable", False)),
                depends_on=None if entry.get("depends_on") == "all" else tuple(entry.get("depends_on", ())),
                c_name=name, c_index=index,
                exact_output=exact_output, display_unit=entry.get("display_unit"),
            ))
            vr += 1


_MODEL_KEYS = {"identifier", "title", "description", "physics", "default_experiment", "integration"}
TABLES = (*ROLES, "internal_state")  # the arrays of tables a variable file holds; a model's file also has [model]


def _parse(path: Path, where: str, allowed: tuple[str, ...]) -> dict[str, Any]:
    """One TOML file, as it is: every file in modelDescription/ is valid TOML on its own."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ValueError(f"{where}: {path.name} has tables {unknown}; a variable file holds only "
                         f"{', '.join(allowed)} (a start value is given where its variable is declared)")
    return data


def _entries(table: dict[str, Any], role: str, where: str, included: list[Path],
             within: tuple[Path, ...] = ()) -> list[dict[str, Any]]:
    """The entries of one role in declaration order, an entry { include = "<file>" } standing for that
    file's entries of the same role (from modelDescription/shared/, which may include further). The
    include entry may add positive = [names]: included variables that this model requires > 0, where
    the file that declares them allows 0 (the one thing an includer may say about them)."""
    out: list[dict[str, Any]] = []
    for entry in table.get(role, []):
        if "include" not in entry:
            out.append(dict(entry))
            continue
        if set(entry) - {"include", "positive"}:
            raise ValueError(f"{where}: an entry of [[{role}]] that includes {entry['include']!r} has other keys "
                             f"{sorted(set(entry) - {'include', 'positive'})}: declare variables in entries of "
                             "their own")
        path = SHARED_TOML / entry["include"]
        if not path.is_file():
            raise ValueError(f"{where}: [[{role}]] includes {entry['include']!r}, which is not in {SHARED_TOML}")
        if path in within:
            raise ValueError(f"{where}: {path.name} includes itself through {' -> '.join(p.name for p in within)}")
        fragment = _entries(_parse(path, where, TABLES), role, where, included, (*within, path))
        if not fragment:
            raise ValueError(f"{where}: [[{role}]] includes {entry['include']!r}, which has no {role} entries")
        _require_positive(fragment, entry.get("positive", []), f"{where}: including {entry['include']}")
        if path not in included:
            included.append(path)
        out += fragment
    return out


def _require_positive(entries: list[dict[str, Any]], names: list[str], where: str) -> None:
    by_name = {e["name"]: e for e in entries}
    for name in names:
        entry = by_name.get(name)
        if entry is None:
            raise ValueError(f"{where}: positive names {name!r}, which that file does not declare")
        if entry.get("positive") or entry.get("min", 0.0) > 0.0:
            raise ValueError(f"{where}: positive names {name!r}, which is already > 0")
        entry.pop("min", None)  # > 0 is the stricter bound
        entry["positive"] = True


def load_model(path: Path) -> ModelSpec:
    """Reads modelDescription/<Model>.toml, the shared files it includes and common.toml, and checks them."""
    where = str(path)
    data = _parse(path, where, ("model", *TABLES))
    common = tomllib.loads(COMMON_TOML.read_text(encoding="utf-8"))
    model = data["model"]
    unknown = sorted(k for k in set(model) - _MODEL_KEYS if not k.startswith("doc_"))
    if unknown:
        raise ValueError(f"{where}: [model] has unknown keys {unknown} (a shared file is included as an entry of "
                         "each table it adds to, for example [[input]] include = \"planar_vessel.toml\")")
    included: list[Path] = []
    variables: list[Variable] = []
    members: list[Member] = []
    band_next = dict(BANDS)
    for role in ROLES:
        start_vr = band_next["output"] if role in ("state", "output") else band_next[role]
        _load_entries(_entries(data, role, where, included), role, start_vr, where, variables, members)
        if role in ("state", "output"):
            band_next["output"] = BANDS["output"] + len([v for v in variables if v.role in ("state", "output")])
    integration = model.get("integration", "solver")
    if integration not in ("solver", "exact"):
        raise ValueError(f"{where}: [model] integration must be \"solver\" or \"exact\", not {integration!r}")
    if integration == "solver":
        _load_entries(common.get("solver", []), "solver", BANDS["solver"], str(COMMON_TOML), variables, members)

    internal_entries = _entries(data, "internal_state", where, included)
    internal = [(e["name"], int(e.get("size", 1))) for e in internal_entries]
    spec = ModelSpec(
        identifier=model["identifier"], title=model["title"], description=model["description"],
        physics_sources=list(model["physics"]), default_experiment=dict(model["default_experiment"]),
        documentation={k: v for k, v in model.items() if k.startswith("doc_")},
        variables=variables, members=members, internal_states=internal, toml_paths=[path, *included, COMMON_TOML],
        exact_flow=integration == "exact",
    )
    if spec.model_exchange:
        spec.local_variables = _local_variables(spec, internal_entries, where)
    _check(spec, where)
    return spec


_INTERNAL_KEYS = {"name", "size", "unit", "description"}


def _local_variables(spec: ModelSpec, internal_entries: list[dict[str, Any]], where: str) -> list[Variable]:
    """Model Exchange's variables beyond the table: each internal state that no output of its name shows, as a
    local variable, and der(<state>) of the whole state vector."""
    outputs = {v.name for v in spec.of_role("output")}
    internal: list[Variable] = []
    for entry in internal_entries:
        unknown = set(entry) - _INTERNAL_KEYS
        if unknown:
            raise ValueError(f"{where}: internal state {entry.get('name')!r} has unknown keys {sorted(unknown)}")
        name = entry["name"]
        size = int(entry.get("size", 1))
        elements = _element_names(name, (size,) if size > 1 else ())
        if all(element in outputs for element, _ in elements):
            continue
        if "unit" not in entry or "description" not in entry:
            raise ValueError(f"{where}: internal state {name} needs a unit and a description: Model Exchange "
                             "exposes it as a variable")
        unit(entry["unit"])
        for element, index in elements:
            internal.append(Variable(
                name=element, value_reference=BANDS["internal"] + len(internal), role="internal", type="Real",
                unit=entry["unit"], description=entry["description"], start=None, min=None, max=None,
                positive=False, tunable=False, depends_on=None, exact_output=False, c_name=name, c_index=index))
    spec.local_variables = internal
    derivatives = [Variable(
        name=f"der({state.name})", value_reference=BANDS["derivative"] + k, role="derivative", type="Real",
        unit=derivative_unit(state.unit or "1"), description=f"Time derivative of {state.name}", start=None,
        min=None, max=None, positive=False, tunable=False, depends_on=None, exact_output=False, c_name=state.c_name,
        c_index=state.c_index, derivative_of=state.name) for k, state in enumerate(spec.continuous_states())]
    return internal + derivatives


def _check(spec: ModelSpec, where: str) -> None:
    every = [*spec.variables, *spec.local_variables]
    names = [v.name for v in every]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise ValueError(f"{where}: variables declared twice: {sorted(duplicates)}")
    vrs = [v.value_reference for v in every]
    if len(set(vrs)) != len(vrs):
        raise ValueError(f"{where}: value references collide; a band overflowed")
    for band, nxt in (("output", "input"), ("input", "parameter"), ("parameter", "solver"),
                      ("solver", "internal"), ("internal", "derivative")):
        roles = ("state", "output") if band == "output" else (band,)
        top = max((v.value_reference for v in every if v.role in roles), default=0)
        if top >= BANDS[nxt]:
            raise ValueError(f"{where}: the {band} band overflows into the {nxt} band")
    by_name = spec.by_name()
    for v in spec.variables:
        for d in v.depends_on or ():
            known = by_name.get(d)
            if known is None or (known.initial != "exact" and known.causality != "input"):
                raise ValueError(f"{where}: {v.name} depends on {d!r}, which is neither an input nor a variable "
                                 "with initial=exact (the knowns of FMI 2.0 InitialUnknowns)")
        if v.start is not None and not math.isfinite(v.start):
            raise ValueError(f"{where}: {v.name} has a non-finite start value")
        if v.start is not None and ((v.min is not None and v.start < v.min) or
                                    (v.max is not None and v.start > v.max)):
            raise ValueError(f"{where}: start of {v.name} = {v.start} is outside [{v.min}, {v.max}]")
        if v.positive and v.start is not None and not v.start > 0:
            raise ValueError(f"{where}: start of {v.name} = {v.start} must be > 0")


def model_paths() -> list[Path]:
    """Every FMU of the catalogue, in the order of its TOML file names."""
    return sorted(p for p in MODEL_DESCRIPTIONS.glob("*.toml") if p.name != COMMON_TOML.name)


def load_all() -> list[ModelSpec]:
    return [load_model(p) for p in model_paths()]


def parameter_defaults(model: str) -> dict[str, float]:
    """The start values of a catalogue model's parameters, by name, from its variable table."""
    spec = load_model(MODEL_DESCRIPTIONS / f"{model}.toml")
    return {v.name: float(v.start) for v in spec.of_role("parameter") if v.start is not None}
