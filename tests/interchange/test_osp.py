"""Open Simulation Platform: every FMU has an OSP-IS model description beside it whose groups name its variables
with their units, and libcosim runs the demo system from its OspSystemStructure.xml with the harness's results.

OSP-IS 1.0.1's schema is not shipped with any installed package, so the model descriptions are checked against
its rules as written out below (element order, group contents, axes, mechanical ports, unique names) and against
the FMUs' own modelDescription.xml. The system structure is validated with the schema libcosim itself validates
with, which is embedded in the installed libcosimc library.

libcosim's fixed-step master is a Jacobi master, so it is compared with the harness run with method="jacobi";
it hands fmi2DoStep the step as a difference of integer-nanosecond time points, which is exact at h = 1/16 s
(bitwise agreement) and not at h = 0.05 (round-off). Its observer sees the values after each step, from the
first step on: row k of its run is the harness's row k + 1, and there is no other shift (no FMU here has direct
feed-through, so the masters have nothing to resolve differently).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import fmpy
import libcosimpy
import numpy as np
import pytest
from conftest import MODELS, SPECS
from cosimulation_masters import EXAMPLE_SYSTEMS, assert_libcosim_agrees, demo, libcosim_run
from libcosimpy.CosimExecution import CosimExecution
from lxml import etree

from vesselfmu import osp
from vesselfmu.codegen import osp as osp_codegen
from vesselfmu.harness import Connection, System

STOP = 120.0
MD = osp_codegen.NAMESPACE
SS = osp.NAMESPACE

# ---- OSP-IS 1.0.1, the part of it these files use ----
# VariableGroups (and Generic) are xs:sequences: each kind may repeat, but the kinds come in this order.
OSP_IS_ORDER = ["Generic", "Force", "Torque", "Voltage", "Pressure", "LinearVelocity", "AngularVelocity", "Current",
                "VolumeFlowRate", "LinearDisplacement", "AngularDisplacement", "Charge", "Volume",
                "LinearAcceleration", "AngularAcceleration", "LinearMechanicalPort", "AngularMechanicalPort"]
VECTOR_KINDS = {  # 1 to 3 Variables; the SI dimension of the quantity
    "Force": {"kg": 1, "m": 1, "s": -2}, "Torque": {"kg": 1, "m": 2, "s": -2},
    "LinearVelocity": {"m": 1, "s": -1}, "AngularVelocity": {"rad": 1, "s": -1},
    "LinearDisplacement": {"m": 1}, "AngularDisplacement": {"rad": 1},
    "LinearAcceleration": {"m": 1, "s": -2}, "AngularAcceleration": {"rad": 1, "s": -2},
}
PORT_KINDS = {"LinearMechanicalPort": ["Force", "LinearVelocity"],
              "AngularMechanicalPort": ["Torque", "AngularVelocity"]}


def _local(element: etree._Element) -> str:
    return etree.QName(element).localname


def _elements(parent: etree._Element) -> list[etree._Element]:
    return [e for e in parent if isinstance(e.tag, str)]


def check_osp_is(root: etree._Element, variables: dict[str, fmpy.model_description.ScalarVariable],
                 units: dict[str, object]) -> list[str]:
    """Every variable the file references, after checking the file against OSP-IS and the FMU (raises)."""
    assert root.tag == f"{{{MD}}}OspModelDescription" and root.get("version") == "1.0"
    assert set(root.attrib) == {"version"}
    top = _elements(root)
    assert [_local(e) for e in top] in (["UnitDefinitions", "VariableGroups"], ["VariableGroups"])
    assert all(e.tag.startswith(f"{{{MD}}}") for e in root.iter() if isinstance(e.tag, str))
    defined = {}
    if _local(top[0]) == "UnitDefinitions":
        for u in _elements(top[0]):
            base = u.find(f"{{{MD}}}BaseUnit")
            defined[u.get("name")] = {k: int(v) for k, v in base.attrib.items() if k not in ("factor", "offset")}
    names: list[str] = []
    refs: list[str] = []

    def causalities(group: etree._Element) -> set[str]:
        return {variables[v.get("ref")].causality for v in group.iter(f"{{{MD}}}Variable")}

    def check(group: etree._Element, allowed: list[str]) -> None:
        kind = _local(group)
        assert kind in allowed, kind
        assert set(group.attrib) == {"name"} and group.get("name")
        names.append(group.get("name"))
        children = _elements(group)
        if kind in VECTOR_KINDS:
            assert 1 <= len(children) <= 3 and all(_local(c) == "Variable" for c in children)
            assert len(causalities(group)) == 1, f"{group.get('name')} mixes causalities"
            axes = [c.get("axis") for c in children]
            assert len(set(axes)) == len(axes) and set(axes) <= {"x", "y", "z"}
        elif kind in PORT_KINDS:
            assert [_local(c) for c in children] == PORT_KINDS[kind]
            assert causalities(children[0]) | causalities(children[1]) == {"input", "output"}
            assert causalities(children[0]) != causalities(children[1])  # a force in, the velocity out, or back
        else:
            assert kind == "Generic"
            kinds = [_local(c) for c in children]
            assert kinds == sorted(kinds, key=lambda k: -1 if k == "Variable" else OSP_IS_ORDER.index(k))
        for child in children:
            if _local(child) == "Variable":
                assert set(child.attrib) <= {"ref", "unit", "axis"}
                ref = child.get("ref")
                assert ref in variables, f"{ref} is not a variable of the FMU"
                declared = variables[ref].unit
                assert child.get("unit") == declared, ref
                assert declared in defined and defined[declared] == units[declared], declared
                if kind in VECTOR_KINDS:
                    assert defined[declared] == VECTOR_KINDS[kind], f"{ref} in {declared} is no {kind}"
                refs.append(ref)
            else:
                check(child, OSP_IS_ORDER if kind == "Generic" else PORT_KINDS[kind])

    groups = _elements(top[-1])
    kinds = [_local(g) for g in groups]
    assert kinds == sorted(kinds, key=OSP_IS_ORDER.index), "VariableGroups out of OSP-IS order"
    for group in groups:
        check(group, OSP_IS_ORDER)
    assert len(set(names)) == len(names), "variable group names must be unique in the file"
    return refs


def fmu_units(description) -> dict[str, dict[str, int]]:
    return {u.name: {k: getattr(u.baseUnit, k) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
                     if getattr(u.baseUnit, k)} for u in description.unitDefinitions}


# ---- the model descriptions ----

@pytest.mark.parametrize("model", MODELS)
def test_every_fmu_has_an_osp_model_description_beside_it_that_osp_is_and_the_fmu_agree_with(fmus, model):
    description = fmpy.read_model_description(str(fmus[model]))
    path = fmus[model].parent / f"{description.modelName}_OspModelDescription.xml"  # where libcosim looks
    assert path.read_bytes() == osp_codegen.osp_model_description(SPECS[model])  # built from the table, not stale
    variables = {v.name: v for v in description.modelVariables}
    refs = check_osp_is(etree.parse(str(path)).getroot(), variables, fmu_units(description))
    assert all(variables[r].causality in ("input", "output") for r in refs) and len(refs) >= 2


def _groups(model: str) -> dict[str, osp_codegen.Group]:
    return {g.name: g for g in osp_codegen.variable_groups(SPECS[model])}


def _refs(group: osp_codegen.Group) -> list[tuple[str, str | None]]:
    return [(m.ref, m.axis) for m in group.members]


def test_the_groups_follow_the_naming_rules_with_their_axes():
    ship = _groups("Ship3DOF")
    assert _refs(ship["position_xy"]) == [("x", "x"), ("y", "y")] and ship["position_xy"].causality == "output"
    assert _refs(ship["attitude_z"]) == [("psi", "z")]
    assert _refs(ship["tauE_force_xy"]) == [("tauE_u", "x"), ("tauE_v", "y")]
    assert _refs(ship["current_linear_velocity_xy"]) == [("current_x", "x"), ("current_y", "y")]
    assert [m.ref for m in ship["wind"].members] == ["wind_speed", "wind_direction"]
    port = ship["tauE_linear_port_xy"]
    assert port.kind == "LinearMechanicalPort"
    assert [(c.kind, c.causality, [m.ref for m in c.members]) for c in port.children] == [
        ("Force", "input", ["tauE_u", "tauE_v"]), ("LinearVelocity", "output", ["u", "v"])]
    # the parts of a group: the surge speed of a ship that also sways, and the port it makes with the surge force
    assert _refs(ship["linear_velocity_x"]) == [("u", "x")]
    assert ship["tau_linear_port_x"].refs() == ["tau_u", "u"]
    assert "position_x" not in ship  # north alone is no motion of its own; surge is a body axis
    waves = _groups("WaveGenerator")
    assert [(c.kind, c.causality, [m.ref for m in c.members]) for c in waves["tauWave_linear_port_xy"].children] == [
        ("Force", "output", ["tauWave_u", "tauWave_v"]), ("LinearVelocity", "input", ["u", "v"])]
    vessel = _groups("Vessel6DOF")
    assert _refs(vessel["attitude"]) == [("phi", "x"), ("theta", "y"), ("psi", "z")]
    assert _refs(vessel["tau_torque"]) == [("tau_p", "x"), ("tau_q", "y"), ("tau_r", "z")]
    assert _refs(vessel["position_xy"]) == [("x", "x"), ("y", "y")] and _refs(vessel["position_z"]) == [("z", "z")]
    assert _refs(vessel["attitude_z"]) == [("psi", "z")] and _refs(vessel["angular_velocity_y"]) == [("q", "y")]
    assert _refs(_groups("Vehicle5DOF")["angular_velocity_yz"]) == [("q", "y"), ("r", "z")]
    current = _groups("CurrentGenerator")
    assert _refs(current["current_linear_velocity"]) == [("current_x", "x"), ("current_y", "y"), ("current_z", "z")]
    assert _refs(current["current_linear_velocity_xy"]) == [("current_x", "x"), ("current_y", "y")]
    # a speed error and its integral are controller signals, not motion; the desired speed is a reference
    speed = _groups("SpeedController")
    assert all(m.ref not in ("e_u", "z_u") for g in speed.values() for m in osp_codegen._all_members(g))
    assert _refs(speed["linear_velocity_d_x"]) == [("u_d", "x")] and _refs(speed["linear_velocity_ref_x"]) == [
        ("u_ref", "x")]
    reference = _groups("VirtualVessel")
    assert _refs(reference["position_d_xy"]) == [("x_d", "x"), ("y_d", "y")]
    assert _refs(reference["angular_velocity_d_z"]) == [("r_d", "z")]
    assert _refs(reference["tau_force_d_x"]) == [("tau_u_d", "x")] and _refs(reference["tau_torque_ref_z"]) == [
        ("tau_r_ref", "z")]
    tracker_ports = [g for g in _groups("TrajectoryTracker").values() if g.kind.endswith("MechanicalPort")]
    # the ship's speed and yaw rate, not the reference's
    assert [g.refs() for g in tracker_ports] == [["tau_u", "u"], ["tau_r", "r"]]
    # and every motion symbol and body-axis load of the catalogue is in a group
    for spec in SPECS.values():
        grouped = {m.ref for g in osp_codegen.variable_groups(spec) for m in osp_codegen._all_members(g)}
        for v in spec.variables:
            family, _, component = v.name.rpartition("_")
            if v.causality in ("input", "output") and (
                    v.name in ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
                    or (family.startswith("tau") and component in "uvwpqr")):
                assert v.name in grouped, f"{spec.identifier}.{v.name}"


@pytest.mark.parametrize(("name", "unit_name", "message"), [
    ("u", "m", "motion symbol of a LinearVelocity"),
    ("tauE_p", "N", "a p component is a Torque"),
])
def test_a_variable_that_breaks_the_naming_convention_is_refused(name, unit_name, message):
    spec = SPECS["Ship3DOF"]
    broken = [dataclasses.replace(v, unit=unit_name) if v.name == name else v for v in spec.variables]
    if name not in spec.by_name():
        template = spec.by_name()["tauE_r"]
        broken.append(dataclasses.replace(template, name=name, unit=unit_name, value_reference=1999))
    with pytest.raises(ValueError, match=message):
        osp_codegen.variable_groups(dataclasses.replace(spec, variables=broken))


# ---- the system structure ----

def libcosim_schema() -> etree.XMLSchema:
    """The OspSystemStructure schema libcosim validates every file with, from the library that is installed."""
    library = next((Path(libcosimpy.__file__).parent / "libcosimc").glob("*cosimc*"))
    data = library.read_bytes()
    at = data.find(f'targetNamespace="{SS}"'.encode())
    assert at > 0, f"{library.name} embeds no OspSystemStructure schema"
    start, end = data.rfind(b"<?xml", 0, at), data.find(b"</xs:schema>", at) + len(b"</xs:schema>")
    return etree.XMLSchema(etree.fromstring(data[start:end]))


@pytest.mark.external
def test_the_system_structure_is_valid_for_libcosim_and_groups_what_the_groups_allow(fmus, tmp_path):
    with demo(fmus, weather=True) as system:
        path = osp.write_osp_system_structure(system, tmp_path / "nested" / "OspSystemStructure.xml", stop_time=STOP)
        groups, plain = osp.group_connections(system)
        connections = list(system.connections)
    root = etree.parse(str(path)).getroot()
    schema = libcosim_schema()
    assert schema.validate(root), schema.error_log
    sources = [s.get("source") for s in root.iter(f"{{{SS}}}Simulator")]
    assert all(s.startswith("../") and s.endswith(".fmu") for s in sources)
    assert float(root.findtext(f"{{{SS}}}BaseStepSize")) == 0.05 and float(root.findtext(f"{{{SS}}}EndTime")) == STOP
    assert root.find(f".//{{{SS}}}Simulator[@name='los']//{{{SS}}}InitialValue[@variable='n_waypoints']/"
                     f"{{{SS}}}Integer").get("value") == "5"
    written = [(c.find(f"{{{SS}}}VariableGroup[1]").attrib, c.find(f"{{{SS}}}VariableGroup[2]").attrib)
               for c in root.iter(f"{{{SS}}}VariableGroupConnection")]
    assert ({"simulator": "ship", "name": "tauE_linear_port_xy"},
            {"simulator": "waves", "name": "tauWave_linear_port_xy"}) in [(dict(a), dict(b)) for a, b in written]
    assert len(written) == len(groups) >= 7
    # every connection of the system is written exactly once: in one group connection or on its own
    covered = [c for g in groups for c in g.connections] + plain
    assert sorted(covered, key=str) == sorted(connections, key=str)
    assert len(list(root.iter(f"{{{SS}}}VariableConnection"))) == len(plain)


def test_a_group_connection_is_written_only_where_libcosims_pairing_gives_the_systems_connections(fmus):
    with System(0.05, method="jacobi") as system:
        system.add("ship", fmus["Ship3DOF"])
        system.add("los", fmus["LOSGuidance"])
        system.add("twin", fmus["LOSGuidance"])
        system.connect("ship.x", "los.y")  # crossed: position to position would pair x with x
        system.connect("ship.y", "los.x")
        system.connect("ship.x", "twin.x")  # half of a group
        groups, plain = osp.group_connections(system)
        assert groups == [] and plain == system.connections
        system.connect("ship.y", "twin.y")
        groups, plain = osp.group_connections(system)
        assert [(g.a, g.b) for g in groups] == [(("ship", "position_xy"), ("twin", "position_xy"))]
        assert groups[0].connections == {Connection("ship.x", "twin.x"), Connection("ship.y", "twin.y")}
        assert plain == system.connections[:2]


def libcosim_osp_run(path: Path, names: list[str], steps: int) -> np.ndarray:
    return libcosim_run(CosimExecution.from_osp_config_file(str(path)), names, steps)


@pytest.mark.parametrize(("step_size", "exact", "weather"), [(0.05, False, False), (0.0625, True, False),
                                                             (0.0625, True, True)])
@pytest.mark.external
def test_libcosim_runs_the_osp_system_structure_with_the_harness_results(fmus, tmp_path, step_size, exact, weather):
    with demo(fmus, step_size=step_size, weather=weather) as system:
        path = osp.write_osp_system_structure(system, tmp_path / "OspSystemStructure.xml")
        assert len(osp.group_connections(system)[0]) >= (7 if weather else 4)
        expected = system.run(STOP)
    names = [n for n in expected.dtype.names if n != "time"]
    assert_libcosim_agrees(libcosim_osp_run(path, names, len(expected) - 1), expected, names, exact)
    assert expected["los.waypoint"][-1] >= 2 and np.ptp(expected["ship.y"]) > 1.0  # the loop went somewhere


@pytest.mark.external
@pytest.mark.parametrize("example", EXAMPLE_SYSTEMS)
def test_libcosim_runs_each_example_by_variable_groups_alone_with_the_results_of_the_scalar_wiring(
        fmus, tmp_path, example):
    with EXAMPLE_SYSTEMS[example](fmus) as system:
        groups, plain = osp.group_connections(system)
        assert plain == []  # every pairing the example makes by name is carried by a pair of groups
        grouped = osp.write_osp_system_structure(system, tmp_path / "grouped" / osp.FILE_NAME)
        flat = osp.write_osp_system_structure(system, tmp_path / "flat" / osp.FILE_NAME, variable_groups=False)
        names = [f"{c.name}.{v.name}" for c in system.components() for v in c.description.modelVariables
                 if v.causality == "output"]
        steps = round(STOP / system.step_size)
    root = etree.parse(str(grouped)).getroot()
    assert not list(root.iter(f"{{{SS}}}VariableConnection"))
    assert len(list(root.iter(f"{{{SS}}}VariableGroupConnection"))) == len(groups)
    by_groups, by_scalars = libcosim_osp_run(grouped, names, steps), libcosim_osp_run(flat, names, steps)
    for j, name in enumerate(names):
        assert np.array_equal(by_groups[:, j], by_scalars[:, j]), name
    assert np.ptp(by_groups[:, names.index("ship.x")]) > 1.0  # the loop went somewhere


def test_groups_of_one_name_hold_the_same_axes_in_every_model_so_libcosim_accepts_what_the_names_invite():
    def shape(g: osp_codegen.Group) -> tuple:
        return g.kind, tuple(m.axis for m in g.members), tuple(shape(c) for c in g.children)

    shapes: dict[str, dict[tuple, list[str]]] = {}
    for model, spec in SPECS.items():
        for g in osp_codegen.variable_groups(spec):
            shapes.setdefault(g.name, {}).setdefault(shape(g), []).append(model)
    assert {name: found for name, found in shapes.items() if len(found) > 1} == {}


@pytest.mark.external
def test_without_its_group_connections_the_weather_loop_falls_apart_in_libcosim(fmus, tmp_path):
    with demo(fmus, step_size=0.0625, weather=True) as system:
        grouped = osp.write_osp_system_structure(system, tmp_path / "grouped" / "OspSystemStructure.xml")
    names = ["ship.x", "ship.y", "ship.psi", "waves.tauWave_u", "speed.tau_u"]
    steps = 400
    root = etree.parse(str(grouped)).getroot()
    for c in list(root.iter(f"{{{SS}}}VariableGroupConnection")):
        c.getparent().remove(c)
    without = tmp_path / "grouped" / "without_groups.xml"
    without.write_bytes(etree.tostring(root))
    cut = libcosim_osp_run(without, names, steps)
    # without them the controllers and the waves lose their hold on the ship, which runs off on its start loads
    assert np.max(np.hypot(*(cut[:, :2] - libcosim_osp_run(grouped, names, steps)[:, :2]).T)) > 1.0
