"""SSP: a System written as .ssd/.ssp reads back as the same system, and fmpy, libcosim and ecos run the
archive with the harness's results.

The other tools are Jacobi masters (every FMU steps from the outputs at t), so they are compared with the
harness run with method="jacobi". How each one differs, and what the tests check for it:
- libcosim hands fmi2DoStep the step as the difference of two time points converted from integer
  nanoseconds, (t + h) - t, which is not h for h = 0.05: the results agree to round-off, and bitwise at
  h = 1/16 s, where those differences are exact.
- fmpy's simulate_ssp labels each row with the time before the step whose result it holds (a one-row
  shift), and starts every connection at 0.0 instead of at its source's initial output. It ignores the
  file's ParameterBindings (it applies only the parameter_set argument, with names prefixed by the
  component), so the test hands it the file's bindings as read by fmpy's own read_ssd.
- ecos agrees bitwise, the initial row included, once told the parameter set's name.
- OMSimulator (run only where it is on PATH: no package of it installs here) adds up its time, t += h,
  and hands fmi2DoStep the step (t + h) - t: every output equals the harness's to the 12 digits of its
  CSV at h = 1/16 s, and to round-off at h = 0.05. It writes a row after each step and another once the
  inputs took the new outputs (the outputs are the same in both; the test takes the first), and, at
  h = 0.05, takes a last sliver of a step to meet the stop time, which the test leaves out.
"""

from __future__ import annotations

import re
import zipfile

import numpy as np
import pytest
from cosimulation_masters import assert_libcosim_agrees, demo, ecos_run, libcosim_run
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import ParameterSet
from fmpy.ssp.ssd import read_ssd as fmpy_read_ssd
from libcosimpy.CosimExecution import CosimExecution
from lxml import etree
from omsimulator import needs_omsimulator, omsimulator, read_result

from vesselfmu import ssp
from vesselfmu.harness import HarnessError, System

STOP = 120.0  # long enough for the first waypoint switch and turn


def harness_run(system: System) -> np.ndarray:
    with system:
        return system.run(STOP)


def outputs(result: np.ndarray) -> list[str]:
    return [n for n in result.dtype.names if n != "time"]


def assert_same_system(a: System, b: System) -> None:
    assert [(d.name, d.description.guid, d.path.read_bytes()) for d in b.components()] == \
           [(c.name, c.description.guid, c.path.read_bytes()) for c in a.components()]
    for c, d in zip(a.components(), b.components(), strict=True):
        assert d.start_values == c.start_values
        assert [type(v) for v in d.start_values.values()] == [type(v) for v in c.start_values.values()]
    assert b.connections == a.connections
    assert (b.step_size, b.method) == (a.step_size, a.method)


# ---- our own reading and writing ----

@pytest.mark.parametrize("method", ["gauss-seidel", "jacobi"])
def test_an_ssp_archive_reads_back_into_the_same_system_with_bitwise_the_same_trajectories(fmus, tmp_path, method):
    original = demo(fmus, method=method)
    path = ssp.write_ssp(original, tmp_path / "demo.ssp")
    assert sorted(zipfile.ZipFile(path).namelist()) == sorted(
        ["SystemStructure.ssd"] + [f"resources/{m}.fmu" for m in
                                   ("Ship3DOF", "LOSGuidance", "HeadingAutopilot", "SpeedController")])
    again = System.from_ssd(path)
    assert_same_system(original, again)
    expected, result = harness_run(original), harness_run(again)
    assert result.dtype == expected.dtype
    for name in result.dtype.names:
        assert np.array_equal(result[name], expected[name]), name
    assert result["los.waypoint"][-1] >= 3 and np.ptp(result["ship.y"]) > 1.0  # the loop went somewhere


def test_an_ssd_file_references_the_fmus_where_they_are(fmus, tmp_path):
    with demo(fmus) as original:
        (tmp_path / "nested").mkdir()
        path = original.to_ssd(tmp_path / "nested" / "SystemStructure.ssd")
        sources = [c.get("source") for c in etree.parse(str(path)).getroot().iter(f"{{{ssp.SSD}}}Component")]
        assert all(s.startswith("../") and s.endswith(".fmu") and not s.startswith("/") for s in sources)
        with ssp.read_ssd(path) as again:
            assert_same_system(original, again)


def test_the_written_ssd_is_valid_ssp_1_0_and_carries_the_step_size_for_libcosim(fmus, tmp_path):
    with demo(fmus) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp", stop_time=STOP)
    description = fmpy_read_ssd(str(path), validate=True)  # against the SSP 1.0 schema fmpy ships
    assert [e.name for e in description.system.elements] == ["ship", "los", "autopilot", "speed"]
    root = etree.fromstring(zipfile.ZipFile(path).read("SystemStructure.ssd"))
    algorithm = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                          "osp:FixedStepAlgorithm", ssp.NSMAP)
    assert float(algorithm.get("baseStepSize")) == 0.05
    assert float(root.find("ssd:DefaultExperiment", ssp.NSMAP).get("stopTime")) == STOP
    # An unconnected input with a start value is bound but not a connector (fmpy would zero it each step).
    ship = root.find("ssd:System/ssd:Elements/ssd:Component[@name='ship']", ssp.NSMAP)
    assert ship.find("ssd:Connectors/ssd:Connector[@name='current_x']", ssp.NSMAP) is None
    assert ship.find(".//ssv:Parameter[@name='current_x']/ssv:Real", ssp.NSMAP).get("value") == "0.05"
    assert ship.find("ssd:Connectors/ssd:Connector[@name='tau_u']", ssp.NSMAP).get("kind") == "input"


def test_the_system_carries_omsimulators_annotation_with_the_master_and_the_step_size(fmus, tmp_path):
    """OMSimulator takes a system's type only from the first ssc:Annotation of ssd:System, when it is of type
    org.openmodelica and holds oms:Annotations/oms:SimulationInformation with an oms:FixedStepMaster whose
    description names the master; it matches elements by their prefixed names. Its schema types stepSize
    and relativeTolerance as xs:decimal and requires both and the description."""
    with demo(fmus, step_size=0.0125) as system:
        path = ssp.write_ssd(system, tmp_path / "SystemStructure.ssd")
    root = etree.parse(str(path)).getroot()
    annotations = root.find("ssd:System/ssd:Annotations", ssp.NSMAP)
    assert annotations.getparent()[-1] is annotations  # last in ssd:System, where SSP 1.0 puts it
    first = annotations.find("ssc:Annotation", ssp.NSMAP)
    assert first.get("type") == "org.openmodelica"
    master = first.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", ssp.NSMAP)
    assert [(e.prefix, etree.QName(e).localname) for e in master.iterancestors()][:3] == [
        ("oms", "SimulationInformation"), ("oms", "Annotations"), ("ssc", "Annotation")]
    assert master.prefix == "oms" and master.get("description") == "oms-ma"
    decimal = r"[+-]?(\d+(\.\d*)?|\.\d+)"
    assert re.fullmatch(decimal, master.get("stepSize")) and float(master.get("stepSize")) == 0.0125
    assert re.fullmatch(decimal, master.get("relativeTolerance")) and float(master.get("relativeTolerance")) > 0


def test_a_file_that_gives_its_step_only_to_omsimulator_reads_back_with_that_step(fmus, tmp_path):
    with demo(fmus, step_size=0.0125) as system:
        path = ssp.write_ssd(system, tmp_path / "SystemStructure.ssd")
    root = etree.parse(str(path)).getroot()
    experiment = root.find("ssd:DefaultExperiment", ssp.NSMAP)
    experiment.remove(experiment.find("ssd:Annotations", ssp.NSMAP))  # ours and OSP's
    path.write_bytes(etree.tostring(root))
    with ssp.read_ssd(path) as again:
        assert again.step_size == 0.0125


def test_a_connection_made_without_a_unit_check_reads_back_as_one(fmus, tmp_path):
    with System(0.05) as system:
        system.add("a", fmus["Ship3DOF"], start_values={"tau_r": 0.3})
        system.add("b", fmus["Ship3DOF"])
        system.connect("a.psi", "b.current_x", check_units=False)
        system.connect("a.u", "b.current_y")
        path = ssp.write_ssd(system, tmp_path / "SystemStructure.ssd")
        connections = etree.parse(str(path)).getroot().findall(".//ssd:Connection", ssp.NSMAP)
        assert [c.get("suppressUnitConversion") for c in connections] == ["true", None]
        with ssp.read_ssd(path) as again:
            assert_same_system(system, again)
    text = path.read_text().replace(' suppressUnitConversion="true"', "")
    path.write_text(text)
    with pytest.raises(HarnessError, match="a.psi is in rad but b.current_x in m/s"):
        ssp.read_ssd(path)


@pytest.mark.parametrize(("edit", "message"), [
    (lambda x: x.replace('endConnector="tau_u"/>', 'endConnector="tau_u"><ssc:LinearTransformation factor="2"/>'
                         '</ssd:Connection>'), "transformations on connections are not supported"),
    (lambda x: x.replace('startElement="speed"', ""), "connections to the system's own connectors"),
    (lambda x: x.replace('method="jacobi"', 'method="newton"'),
     "names method 'newton'"),
    (lambda x: x.replace("resources/SpeedController.fmu", "http://example.com/SpeedController.fmu"),
     "only files are supported"),
])
def test_what_the_harness_cannot_represent_is_refused_with_a_reason(fmus, tmp_path, edit, message):
    with demo(fmus) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp")
    with zipfile.ZipFile(path) as archive:
        archive.extractall(tmp_path / "x")
    ssd = tmp_path / "x" / "SystemStructure.ssd"
    edited = edit(ssd.read_text())
    assert edited != ssd.read_text()
    ssd.write_text(edited)
    with pytest.raises(HarnessError, match=message):
        ssp.read_ssd(ssd)


def test_a_start_value_of_no_variable_is_refused_when_writing(fmus, tmp_path):
    with System(0.05) as system:
        system.add("ship", fmus["Ship3DOF"], start_values={"tau_uu": 1.0})
        with pytest.raises(HarnessError, match="ship: Ship3DOF.fmu has no variable 'tau_uu'"):
            ssp.write_ssd(system, tmp_path / "SystemStructure.ssd")


# ---- other tools running the archive ----

def fmpy_run(path, step_size: float) -> np.ndarray:
    description = fmpy_read_ssd(str(path))
    bound = ParameterSet(name="bindings")
    for component in description.system.elements:
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    p.name = f"{component.name}.{p.name}"
                    bound.parameters.append(p)
    return simulate_ssp(str(path), stop_time=STOP, step_size=step_size, parameter_set=bound)


def test_fmpy_runs_the_archive_and_agrees_bitwise_one_row_shifted_when_every_connection_starts_at_zero(
        fmus, tmp_path):
    # The demo less its one connection whose source starts non-zero (los.u_ref = 0.4, a constant), which
    # becomes a start value: fmpy's zero start of every connection is then no difference.
    with demo(fmus) as system:
        components = system.components()
        connections = [c for c in system.connections if c.target != "speed.u_ref"]
    variant = System(0.05, method="jacobi")
    for c in components:
        variant.add(c.name, c.path, start_values={**c.start_values, **({"u_ref": 0.4} if c.name == "speed" else {})})
    for c in connections:
        variant.connect(c.source, c.target)
    path = ssp.write_ssp(variant, tmp_path / "variant.ssp")
    expected = harness_run(variant)
    result = fmpy_run(path, 0.05)
    n = len(expected) - 1
    assert len(result) >= n  # fmpy adds up its time and may take one step past the stop time
    assert np.allclose(result["time"][:n], expected["time"][:-1], rtol=0, atol=1e-9)  # the label is t_k ...
    for name in outputs(expected):
        assert np.array_equal(result[name][:n], expected[name][1:]), name  # ... of the values at t_k+1
    assert np.ptp(expected["ship.y"]) > 1.0


def test_fmpy_on_the_demo_differs_only_by_starting_u_ref_at_zero(fmus, tmp_path):
    with demo(fmus) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp")
    expected = harness_run(System.from_ssd(path))
    result = fmpy_run(path, 0.05)
    n = len(expected) - 1
    # The speed controller's first step sees u_ref = 0 in fmpy, 0.4 in the harness ...
    assert expected["speed.tau_u"][1] > 0.05 and result["speed.tau_u"][0] == 0.0
    # ... which the PI loop then works off: the ship ends up a few cm off, on the same path.
    gap = np.hypot(result["ship.x"][:n] - expected["ship.x"][1:], result["ship.y"][:n] - expected["ship.y"][1:])
    assert 0.005 < gap.max() < 0.05
    # 2.6 cm is about one step's run at 0.4 m/s: the waypoint switches at most one step later.
    switches = [np.flatnonzero(np.diff(w)) for w in (result["los.waypoint"][:n], expected["los.waypoint"][1:])]
    assert len(switches[0]) == len(switches[1]) >= 1
    assert np.all(np.abs(switches[0] - switches[1]) <= 1)


@pytest.mark.external
@pytest.mark.parametrize(("step_size", "exact"), [(0.05, False), (0.0625, True)])
def test_libcosim_runs_the_archive_with_the_harness_results(fmus, tmp_path, step_size, exact):
    with demo(fmus, step_size=step_size) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp")
    expected = harness_run(System.from_ssd(path))
    names = outputs(expected)
    execution = CosimExecution.from_ssp_file(str(path))  # no step size given: libcosim takes the file's
    result = libcosim_run(execution, names, len(expected) - 1)
    assert execution.status().current_time == (len(expected) - 1) * round(step_size * 1e9)  # nanoseconds
    assert_libcosim_agrees(result, expected, names, exact)


@pytest.mark.external
def test_ecos_runs_the_archive_with_bitwise_the_harness_results(fmus, tmp_path):
    with demo(fmus) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp")
    expected = harness_run(System.from_ssd(path))
    names = outputs(expected)
    rows = ecos_run(path, names, len(expected), ssp.PARAMETER_SET, integer=frozenset({"los.waypoint"}))
    for j, name in enumerate(names):
        assert np.array_equal(rows[:, j], expected[name]), name


def test_a_start_value_of_a_type_the_harness_does_not_set_is_refused_not_written_as_a_boolean():
    with pytest.raises(ssp.SSPError, match="String"):
        ssp.value_text("fast", "String")


def omsimulator_run(path, tmp_path) -> dict[str, np.ndarray]:
    """OMSimulator's command line on the archive: its CSV, one row per communication point, by output name."""
    omsimulator([str(path), f"--stopTime={STOP}", "--resultFile=result.csv", f"--tempDir={tmp_path}"], tmp_path)
    return read_result(tmp_path / "result.csv")


@needs_omsimulator
@pytest.mark.parametrize(("step_size", "exact", "weather"), [(0.05, False, False), (0.0625, True, False),
                                                             (0.0625, True, True)])
@pytest.mark.external
def test_omsimulator_runs_the_archive_with_the_harness_results(fmus, tmp_path, step_size, exact, weather):
    with demo(fmus, step_size=step_size, weather=weather) as system:
        path = ssp.write_ssp(system, tmp_path / "demo.ssp")
    expected = harness_run(System.from_ssd(path))
    result = omsimulator_run(path, tmp_path)
    assert np.allclose(result["time"], expected["time"], rtol=0, atol=1e-9)
    names = outputs(expected)
    for name in names:
        if exact:  # to every digit OMSimulator writes
            assert np.array_equal(result[name], [float(f"{x:.12g}") for x in expected[name]]), name
        else:
            np.testing.assert_allclose(result[name], expected[name], rtol=1e-10, atol=1e-10, err_msg=name)
    if not exact:  # the step OMSimulator hands the FMUs is not exactly 0.05 s
        assert any(not np.array_equal(result[n], [float(f"{x:.12g}") for x in expected[n]]) for n in names)
    assert expected["los.waypoint"][-1] >= 2 and np.ptp(expected["ship.y"]) > 1.0
