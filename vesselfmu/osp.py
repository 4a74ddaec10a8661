"""A harness System as the Open Simulation Platform's OspSystemStructure.xml, which libcosim (cosim, libcosimpy,
the OSP demo applications) loads directly.

    from vesselfmu import osp
    osp.write_osp_system_structure(system, "out/OspSystemStructure.xml")   # FMUs referenced relative to it
    CosimExecution.from_osp_config_file("out/OspSystemStructure.xml")      # libcosimpy runs it

What is carried, and how:
- each FMU instance is a Simulator (source = the FMU, relative to the file), in the order of adding; its start
  values are InitialValues, typed as the FMU declares the variable (Real written with repr, so bitwise);
- the communication step is BaseStepSize, with the fixed-step algorithm; StartTime 0, EndTime if given;
- a set of connections that is exactly what one pair of variable groups implies (OSP-IS model descriptions,
  <modelName>_OspModelDescription.xml, found beside the FMUs as libcosim finds them) is one
  VariableGroupConnection: the ship's and the wave generator's mechanical ports, position into guidance,
  wind and current into the ship; every other connection is a VariableConnection. Where the groups allow
  more than one way, the one that leaves the fewest connections on their own is taken, then the one with
  the fewest group connections (a port rather than its force and velocity apart).

libcosim pairs the variables of two connected groups by position (nested groups by position too) and takes
the direction from the first one's causality, so a group connection is only written where every pair it
makes is a connection of the system, from an output to an input, and no connection is made twice.

Not carried: the harness's method. libcosim's fixed-step master is a Jacobi master (every simulator steps
from the outputs at t), so a system run with method="gauss-seidel" gives other trajectories there; with
method="jacobi" they agree (tests/interchange/test_osp.py). Nor check_units=False: libcosim does not convert units on
connections, so it passes a value as it is, like the harness.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from .codegen.osp import NAMESPACE as MODEL_NAMESPACE
from .codegen.osp import file_name
from .harness import Component, Connection, HarnessError, System
from .ssp import value_text

NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
FILE_NAME = "OspSystemStructure.xml"  # what libcosim loads when given a directory
VERSION = "0.1"  # fixed by OspSystemStructure.xsd


class OSPError(HarnessError):
    """A system or an OSP file that cannot be represented as asked."""


@dataclass(frozen=True)
class VariableGroup:
    """One group of an OspModelDescription, as libcosim reads it: its element name, its variables' names in
    order, and its nested groups in order."""

    kind: str
    name: str
    refs: tuple[str, ...]
    children: tuple[VariableGroup, ...]


def _group(element: etree._Element) -> VariableGroup:
    refs, children = [], []
    for child in element:
        if not isinstance(child.tag, str):
            continue  # comments
        if etree.QName(child).localname == "Variable":
            refs.append(child.get("ref", ""))
        else:
            children.append(_group(child))
    return VariableGroup(etree.QName(element).localname, element.get("name", ""), tuple(refs), tuple(children))


def read_variable_groups(path: str | Path) -> dict[str, VariableGroup]:
    """The top-level variable groups of an OspModelDescription file, by name."""
    root = etree.parse(str(path)).getroot()
    if etree.QName(root).localname != "OspModelDescription":
        raise OSPError(f"{path}: not an OspModelDescription (root element {root.tag})")
    groups = root.find(f"{{{MODEL_NAMESPACE}}}VariableGroups")
    if groups is None:
        groups = root.find("VariableGroups")  # the pre-1.0 files of libcosim's tests have no namespace
    return {g.name: g for g in (_group(e) for e in ([] if groups is None else groups) if isinstance(e.tag, str))}


def model_description_path(component: Component) -> Path:
    """Where libcosim looks for a component's OspModelDescription first: beside its FMU."""
    return component.path.resolve().parent / file_name(component.description.modelName)


def _pairs(a: VariableGroup, b: VariableGroup) -> list[tuple[str, str]] | None:
    """The variable pairs libcosim makes of a connection of group a to group b, or None where it would refuse
    (different sizes) or the groups are not the same quantity."""
    if a.kind != b.kind or len(a.refs) != len(b.refs) or len(a.children) != len(b.children):
        return None
    pairs = list(zip(a.refs, b.refs, strict=True))
    for ca, cb in zip(a.children, b.children, strict=True):
        nested = _pairs(ca, cb)
        if nested is None:
            return None
        pairs += nested
    return pairs


@dataclass(frozen=True)
class GroupConnection:
    a: tuple[str, str]  # (simulator, group)
    b: tuple[str, str]
    connections: frozenset[Connection]


def _implied(a: Component, ga: VariableGroup, b: Component, gb: VariableGroup) -> frozenset[Connection] | None:
    pairs = _pairs(ga, gb)
    if not pairs:
        return None
    causality = {c.name: {v.name: v.causality for v in c.description.modelVariables} for c in (a, b)}
    implied = set()
    for va, vb in pairs:
        ends = {causality[a.name].get(va), causality[b.name].get(vb)}
        if ends != {"output", "input"}:
            return None
        source, target = (f"{a.name}.{va}", f"{b.name}.{vb}")
        if causality[a.name][va] == "input":
            source, target = target, source
        implied.add(Connection(source, target))
    return frozenset(implied) if len(implied) == len(pairs) else None


def group_connections(system: System) -> tuple[list[GroupConnection], list[Connection]]:
    """The system's connections as group connections where the OSP model descriptions beside the FMUs allow,
    and the rest as they are (in the system's order): of the ways to do that, one that leaves the fewest
    connections on their own, and of those one with the fewest group connections, so a mechanical port takes
    its force and velocity together rather than as two groups."""
    components = list(system.components())
    groups = {c.name: read_variable_groups(p) if (p := model_description_path(c)).exists() else {}
              for c in components}
    order = {c: i for i, c in enumerate(system.connections)}
    between: dict[tuple[str, str], list[GroupConnection]] = {}  # a connection joins one pair of components
    for i, a in enumerate(components):
        for b in components[i + 1:]:
            for ga in groups[a.name].values():
                for gb in groups[b.name].values():
                    implied = _implied(a, ga, b, gb)
                    if implied and all(c in order for c in implied):
                        between.setdefault((a.name, b.name), []).append(
                            GroupConnection((a.name, ga.name), (b.name, gb.name), implied))
    chosen = []
    for candidates in between.values():
        candidates.sort(key=lambda g: (-len(g.connections), min(order[c] for c in g.connections)))
        chosen += _fewest_left_alone(candidates, sorted({c for g in candidates for c in g.connections}, key=order.get))
    chosen.sort(key=lambda g: min(order[c] for c in g.connections))
    carried = {c for g in chosen for c in g.connections}
    return chosen, [c for c in system.connections if c not in carried]


def _fewest_left_alone(candidates: list[GroupConnection], connections: list[Connection]) -> list[GroupConnection]:
    """Disjoint candidates that carry the most of the connections, and of those the fewest; the first such in
    the candidates' order. An exact search, connection by connection (each carried by one of the candidates
    holding it, or left alone), cut where even carrying all that is left could not do better."""
    holding = {c: [g for g in candidates if c in g.connections] for c in connections}
    best: tuple[int, int, list[GroupConnection]] = (-1, 0, [])

    def search(k: int, carried: frozenset[Connection], chosen: list[GroupConnection]) -> None:
        nonlocal best
        while k < len(connections) and connections[k] in carried:
            k += 1
        reachable = len(carried) + sum(c not in carried for c in connections[k:])
        if (reachable, -len(chosen)) <= (best[0], -best[1]):
            return
        if k == len(connections):
            best = (len(carried), len(chosen), list(chosen))
            return
        for g in holding[connections[k]]:
            if not g.connections & carried:
                search(k + 1, carried | g.connections, [*chosen, g])
        search(k + 1, carried, chosen)

    search(0, frozenset(), [])
    return best[2]


def _endpoint(parent: etree._Element, tag: str, simulator: str, name: str) -> None:
    etree.SubElement(parent, tag, simulator=simulator, name=name)


def _document(system: System, sources: dict[str, str], stop_time: float | None,
              groups: Iterable[GroupConnection], plain: Iterable[Connection]) -> etree._Element:
    root = etree.Element(f"{{{NAMESPACE}}}OspSystemStructure", nsmap={None: NAMESPACE},  # type: ignore[dict-item]
                         version=VERSION)
    # libcosim reads the elements by local name; the schema fixes their order.
    etree.SubElement(root, "StartTime").text = "0.0"
    if stop_time is not None:
        etree.SubElement(root, "EndTime").text = repr(float(stop_time))
    etree.SubElement(root, "BaseStepSize").text = repr(system.step_size)
    etree.SubElement(root, "Algorithm").text = "fixedStep"
    simulators = etree.SubElement(root, "Simulators")
    for component in system.components():
        simulator = etree.SubElement(simulators, "Simulator", name=component.name, source=sources[component.name])
        if component.start_values:
            values = etree.SubElement(simulator, "InitialValues")
            for variable, value in component.start_values.items():
                vtype = component.variable(variable).type
                initial = etree.SubElement(values, "InitialValue", variable=variable)
                etree.SubElement(initial, vtype, value=value_text(value, vtype))
    groups, plain = list(groups), list(plain)
    if groups or plain:
        connections = etree.SubElement(root, "Connections")
        for g in groups:
            connection = etree.SubElement(connections, "VariableGroupConnection")
            _endpoint(connection, "VariableGroup", *g.a)
            _endpoint(connection, "VariableGroup", *g.b)
        for c in plain:
            connection = etree.SubElement(connections, "VariableConnection")
            for endpoint in (c.source, c.target):
                _endpoint(connection, "Variable", *endpoint.split(".", 1))
    return root


def write_osp_system_structure(system: System, path: str | Path, *, stop_time: float | None = None,
                               variable_groups: bool = True) -> Path:
    """Writes the system as an OspSystemStructure.xml; each FMU is referenced by its path relative to the file.

    variable_groups=False writes every connection as a VariableConnection (for FMUs whose OSP model
    descriptions are not where libcosim will look)."""
    path = Path(path)
    base = path.resolve().parent
    sources = {c.name: Path(os.path.relpath(c.path.resolve(), base)).as_posix() for c in system.components()}
    groups, plain = group_connections(system) if variable_groups else ([], list(system.connections))
    root = _document(system, sources, stop_time, groups, plain)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))
    return path
