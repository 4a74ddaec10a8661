"""The variable tables (modelDescription/*.toml) are checked when loaded, and what is generated
from them is deterministic and tied to their content."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import MODELS, REPOSITORY
from lxml import etree

from vesselfmu import variables
from vesselfmu.codegen.documentation import index_html
from vesselfmu.codegen.model_description import instantiation_token, model_description
from vesselfmu.variables import MODEL_DESCRIPTIONS, load_model
from vesselfmu.wind_coefficients import OFFSHORE_SUPPLY_VESSEL, blendermann_tables

SHIP = MODEL_DESCRIPTIONS / "Ship3DOF.toml"


def variant(tmp_path, old: str, new: str, model: str = "Ship3DOF"):
    text = (MODEL_DESCRIPTIONS / f"{model}.toml").read_text()
    assert old in text
    path = tmp_path / f"{model}.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize("path", sorted(MODEL_DESCRIPTIONS.rglob("*.toml")),
                         ids=lambda p: p.relative_to(MODEL_DESCRIPTIONS).as_posix())
def test_every_table_file_is_valid_toml_on_its_own(path):
    tomllib.loads(path.read_text())


def test_the_instantiation_token_changes_with_any_change_of_the_declaration(tmp_path):
    same = variant(tmp_path, 'start = 23.8', 'start = 23.8')
    assert instantiation_token(load_model(same)) == instantiation_token(load_model(SHIP))
    changed = variant(tmp_path, 'start = 23.8', 'start = 23.9')
    assert instantiation_token(load_model(changed)) != instantiation_token(load_model(SHIP))


def test_the_instantiation_token_changes_with_the_units_the_description_is_written_with(monkeypatch):
    """units.py writes the UnitDefinitions of modelDescription.xml: another version of it makes another file."""
    before = instantiation_token(load_model(SHIP))
    read_bytes = Path.read_bytes
    monkeypatch.setattr(Path, "read_bytes", lambda path: read_bytes(path) + (b"#" if path.name == "units.py" else b""))
    assert instantiation_token(load_model(SHIP)) != before


def test_generation_is_deterministic():
    spec = load_model(SHIP)
    token = instantiation_token(spec)
    assert model_description(spec, token, ["a.c"]) == model_description(load_model(SHIP), token, ["a.c"])
    assert index_html(spec, token) == index_html(load_model(SHIP), token)


STATES = '[[state]]\ninclude = "planar_vessel.toml"'
OUTPUTS = '[[output]]\ninclude = "planar_vessel.toml"'


@pytest.mark.parametrize(("old", "new", "message"), [
    ('name = "Iz"\nunit = "kg.m2"', 'name = "Iz"\nunits = "kg.m2"', "unknown keys"),
    ('name = "Iz"\nunit = "kg.m2"', 'name = "Iz"', "has no unit"),
    ('name = "Iz"\nunit = "kg.m2"', 'name = "Iz"\nunit = "stone"', "unknown unit 'stone'"),
    ('name = "Iz"', 'name = "m"', "declared twice"),
    ('name = "Xudot"\nunit = "kg"\nstart = -2.0', 'name = "Xudot"\nunit = "kg"\nstart = 2.0', "outside"),
    ('name = "m"\nunit = "kg"\nstart = 23.8', 'name = "m"\nunit = "kg"\nstart = 0.0', "must be > 0"),
    ('name = "m"\nunit = "kg"', 'name = "m"\ntunable = true\nunit = "kg"', "tunable parameters are not supported"),
    (STATES, '[[state]]\ninclude = "planar_vesel.toml"', "includes 'planar_vesel.toml', which is not in"),
    (STATES, STATES + '\nname = "x"', "has other keys ['name']"),
    (STATES, '[[state]]\ninclude = "diagonal_ship.toml"', "which has no state entries"),
    (OUTPUTS, OUTPUTS + "\n\n" + OUTPUTS, "declared twice: ['cog', 'sog']"),
    (STATES, "[start]\ntau_u = 1.0\n\n" + STATES, "has tables ['start']"),
    ("default_experiment = {", 'include = ["planar_vessel.toml"]\ndefault_experiment = {',
     "[model] has unknown keys ['include']"),
    ('name = "Iz"\nunit = "kg.m2"', 'name = "Iz"\nunit = "kg.m2"\ndisplay_unit = "deg"',
     "Iz: display_unit 'deg' is not one of kg.m2's units (kg.m2)"),
])
def test_a_bad_declaration_is_refused_with_a_message_that_names_it(tmp_path, old, new, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        load_model(variant(tmp_path, old, new))


@pytest.mark.parametrize(("new", "message"), [
    ('positive = ["d99"]', "positive names 'd99', which that file does not declare"),
    ('positive = ["m11"]', "positive names 'm11', which is already > 0"),
])
def test_an_include_requires_only_what_its_file_declares_and_allows_to_be_0(tmp_path, new, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        load_model(variant(tmp_path, 'positive = ["d22"]', new, model="TrajectoryTracker"))


def test_an_internal_state_that_model_exchange_exposes_needs_a_unit(tmp_path):
    """LOSGuidance's active segment is a continuous state of its Model Exchange, so a variable with a unit."""
    path = variant(tmp_path, 'name = "segment"\nunit = "1"\n', 'name = "segment"\n', model="LOSGuidance")
    with pytest.raises(ValueError, match="internal state segment needs a unit and a description"):
        load_model(path)


def test_model_exchange_variables_follow_the_state_vector():
    """Vessel6DOF's state vector: x .. r, then the quaternion, which its outputs quat_* show; LOSGuidance's: e_int,
    then the segment, a local variable of its own."""
    spec = load_model(MODEL_DESCRIPTIONS / "Vessel6DOF.toml")
    assert [v.name for v in spec.continuous_states()] == ["x", "y", "z", "u", "v", "w", "p", "q", "r", "quat_eta",
                                                          "quat_eps1", "quat_eps2", "quat_eps3"]
    assert [(v.name, v.value_reference, v.unit) for v in spec.derivatives()][::12] == [
        ("der(x)", 20001, "m/s"), ("der(quat_eps3)", 20013, "1/s")]
    guidance = load_model(MODEL_DESCRIPTIONS / "LOSGuidance.toml")
    assert [(v.name, v.value_reference, v.causality) for v in guidance.continuous_states()] == [
        ("e_int", 1, "output"), ("segment", 10001, "local")]
    assert load_model(MODEL_DESCRIPTIONS / "WaveGenerator.toml").continuous_states() == []


def test_the_unit_of_a_derivative_is_the_states_per_second():
    assert [variables.derivative_unit(u) for u in ("m", "m/s", "rad.s", "1", "rad/s2")] == [
        "m/s", "m/s2", "rad", "1/s", "rad/s3"]
    with pytest.raises(ValueError, match="no unit for the time derivative of 'm3'"):
        variables.derivative_unit("m3")


def test_an_include_requiring_positive_tightens_only_that_model():
    tracker = load_model(MODEL_DESCRIPTIONS / "TrajectoryTracker.toml").by_name()["d22"]
    ship = load_model(MODEL_DESCRIPTIONS / "Ship3DOFSimplified.toml").by_name()["d22"]
    assert (tracker.positive, tracker.min) == (True, None)
    assert (ship.positive, ship.min) == (False, 0.0)


def test_includes_nest_in_place_and_a_cycle_is_refused(tmp_path, monkeypatch):
    shared = tmp_path / "shared"
    shared.mkdir()
    (shared / "planar_vessel.toml").write_text(variables.SHARED_TOML.joinpath("planar_vessel.toml").read_text())
    (shared / "outer.toml").write_text('[[input]]\ninclude = "planar_vessel.toml"\n')
    monkeypatch.setattr(variables, "SHARED_TOML", shared)
    direct = load_model(SHIP)
    inputs = '[[input]]\ninclude = "planar_vessel.toml"'
    nested = load_model(variant(tmp_path, inputs, '[[input]]\ninclude = "outer.toml"'))
    assert [(v.name, v.value_reference) for v in nested.variables] == [(v.name, v.value_reference)
                                                                       for v in direct.variables]
    (shared / "outer.toml").write_text('[[input]]\ninclude = "inner.toml"\n')
    (shared / "inner.toml").write_text('[[input]]\ninclude = "outer.toml"\n')
    with pytest.raises(ValueError, match=re.escape("outer.toml includes itself through outer.toml -> inner.toml")):
        load_model(variant(tmp_path, inputs, '[[input]]\ninclude = "outer.toml"'))


def test_a_variable_may_choose_its_display_unit_among_its_units(tmp_path):
    """The container ship's shaft is in rad/s, the SI unit, and shown in rpm (60 / (2 pi) rpm per rad/s);
    a variable without its own choice keeps its unit's preferred display (deg/s for rad/s)."""
    xml = model_description(load_model(MODEL_DESCRIPTIONS / "ContainerShip.toml"), "{token}", ["a.c"])
    root = etree.fromstring(xml)
    display = {v.get("name"): v[0].get("displayUnit") for v in root.iter("ScalarVariable")}
    assert {display[n] for n in ("n", "n_c", "n_max", "n_low")} == {"rpm"}
    assert display["r"] == "deg/s" and display["u"] is None
    factors = {d.get("name"): float(d.get("factor")) for d in root.find("UnitDefinitions/Unit[@name='rad/s']")
               .iter("DisplayUnit")}
    assert factors == {"deg/s": pytest.approx(180.0 / np.pi, rel=1e-15), "rpm": pytest.approx(30.0 / np.pi, rel=1e-15)}
    in_si = variant(tmp_path, 'name = "r"\nunit = "rad/s"', 'name = "r"\nunit = "rad/s"\ndisplay_unit = "rad/s"',
                    "ContainerShip")
    root = etree.fromstring(model_description(load_model(in_si), "{token}", ["a.c"]))
    assert next(v for v in root.iter("ScalarVariable") if v.get("name") == "r")[0].get("displayUnit") is None


def test_the_default_wind_tables_are_blendermanns_offshore_supply_vessel():
    spec = load_model(SHIP)
    p = {v.name: v.start for v in spec.variables}
    tables = blendermann_tables(OFFSHORE_SUPPLY_VESSEL, A_Fw=p["A_Fw"], A_Lw=p["A_Lw"], s_L_over_L_oa=0.0)
    for name in ("CX", "CY", "CN"):
        declared = np.array([p[f"wind_{name}[{k}]"] for k in range(1, 20)])
        assert np.allclose(declared, tables[name], atol=5e-7), name


def test_the_readme_catalogue_lists_every_fmu():
    readme = (REPOSITORY / "README.md").read_text()
    for model in MODELS:
        assert f"`{model}`" in readme, model
