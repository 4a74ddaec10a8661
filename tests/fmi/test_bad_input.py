"""Bad input gets a clear error and loses nothing: never a crash, never NaN in the outputs."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from conftest import MODELS, MODELS_WITH_INPUTS
from fmpy.fmi1 import FMICallException

from vesselfmu.runner import FMU, FMUError

STATES = ["x", "y", "psi", "u", "v", "r"]

NON_PHYSICAL = [
    ("Ship3DOF", {"m": 0.0}, "parameter m = 0 must be > 0"),
    ("Ship3DOF", {"m": -23.8}, "parameter m = -23.8 must be > 0"),
    ("Ship3DOF", {"Yrdot": -40.0}, "mass matrix M"),  # m22 m33 < m23^2: M is not positive definite
    ("Ship3DOF", {"Xudot": 5.0}, "parameter Xudot = 5 is outside its range"),
    ("Ship3DOF", {"Xu": 1.0}, "parameter Xu = 1 is outside its range"),
    ("Ship3DOF", {"max_step": 0.0}, "parameter max_step = 0 must be > 0"),
    ("Ship3DOF", {"m": math.nan}, "parameter m = nan is not finite"),
    ("Ship3DOF", {"wind_CX[3]": math.inf}, "parameter wind_CX[3] = inf is not finite"),
    ("Ship3DOF", {"wind_CN[19]": 0.01}, "wind_CN[1] = 0 and wind_CN[19] = 0.01 must be 0: an odd wind coefficient"),
    ("Vessel6DOF", {"wind_CK[1]": -0.2}, "wind_CK[1] = -0.2 and wind_CK[19] = 0 must be 0"),
    ("Ship3DOF", {"u": math.nan}, "output u = nan is not finite"),
    ("Ship3DOFSimplified", {"m22": -1.0}, "parameter m22 = -1 must be > 0"),
    ("Ship3DOFSimplified", {"d11": -5.0}, "parameter d11 = -5 is outside its range"),
    ("Spherical3DOF", {"m_xy": 0.0}, "parameter m_xy = 0 must be > 0"),
    ("Spherical3DOF", {"d33": -math.inf}, "parameter d33 = -inf is not finite"),
    ("WaveGenerator", {"Hs": -0.1}, "parameter Hs = -0.1 is outside its range"),
    ("WaveGenerator", {"Tp": 0.0}, "parameter Tp = 0 must be > 0"),
    ("WaveGenerator", {"gamma": 0.9}, "parameter gamma = 0.9 is outside its range"),
    ("WaveGenerator", {"n_components": 0}, "parameter n_components = 0 is outside its range"),
    ("WaveGenerator", {"omega_min": 6.0, "omega_max": 6.0}, "[omega_min, omega_max] = [6, 6] rad/s is empty"),
    ("WaveGenerator", {"spectrum": 3, "n_components": 40}, "n_components = 40, but spectrum = 3 has 32 given"),
    ("WaveGenerator", {"spectrum": 3, "n_components": 1, "component_omega[1]": -1.0},
     "component_omega[1] = -1 must be > 0"),
    ("WindGenerator", {"omega_min": 2.0, "omega_max": 1.0}, "[omega_min, omega_max] = [2, 1] rad/s is empty"),
    ("WindGenerator", {"n_components": 0}, "parameter n_components = 0 is outside its range"),
    ("CurrentGenerator", {"speed_mean": 0.01, "speed_deviation_max": 0.02}, "make speed_deviation_max <= speed_mean"),
    ("CurrentGenerator", {"direction_time_constant": 0.0}, "parameter direction_time_constant = 0 must be > 0"),
    ("CurrentGenerator", {"sample_time": -0.1}, "parameter sample_time = -0.1 must be > 0"),
]


@pytest.mark.parametrize(("model", "values", "message"), NON_PHYSICAL)
def test_a_non_physical_parameter_is_refused_at_initialization_with_its_name(fmus, model, values, message):
    with FMU(fmus[model]) as fmu:
        with pytest.raises(FMUError) as refused:
            fmu.initialize(values)
        assert "fmi2ExitInitializationMode" in str(refused.value)
        assert message in str(refused.value)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("model", MODELS_WITH_INPUTS)
def test_a_non_finite_input_is_refused_where_it_is_set_and_the_outputs_keep_their_last_values(fmus, model, bad):
    with FMU(fmus[model]) as fmu:
        fmu.initialize()
        for k in range(10):
            fmu.step(0.1, at=0.1 * k)
        outputs = [v.name for v in fmu.description.modelVariables if v.causality == "output"]
        before = fmu.get(outputs)
        driven = next(v.name for v in fmu.description.modelVariables if v.causality == "input")
        with pytest.raises(FMUError, match=rf"fmi2SetReal: input {driven} = {bad} is not finite"):
            fmu.set({driven: bad})
        with pytest.raises(FMUError):
            fmu.step(0.1, at=1.0)  # the instance is in the error state
        after = fmu.get(outputs)
    assert after == before and all(math.isfinite(x) for x in after)


@pytest.mark.parametrize("initialized", [False, True])
def test_an_input_outside_its_range_is_refused_in_every_state(fmus, initialized):
    with FMU(fmus["Ship3DOF"]) as fmu:
        if initialized:
            fmu.initialize()
        with pytest.raises(FMUError, match="fmi2SetReal: input wind_speed = -3 is outside its range"):
            fmu.set({"wind_speed": -3.0})


# Settings (and parameters) under which one default step of 0.05 s would take millions of internal steps:
# the step is refused with a message naming them, after at most 1e5 internal steps.
SETTINGS_THAT_WOULD_GRIND = [
    ({"solver": 2, "max_step": 1e-300}, r"more than the 100000 one step may take.*max_step"),  # issue 12's
    ({"solver": 1, "max_step": 1e-8}, r"5e\+06 internal steps of at most max_step = 1e-08, more than the 100000"),
    ({"solver": 2, "Nr": -1e12}, r"needed more than 100000 steps .* rtol = 1e-08, atol = 1e-10 \(max_step = 0.01\)"),
]


@pytest.mark.parametrize(("settings", "message"), SETTINGS_THAT_WOULD_GRIND)
def test_a_step_that_would_take_too_many_internal_steps_is_refused_naming_the_settings(fmus, settings, message):
    """Nr = -1e12 makes the yaw dynamics stiff: the adaptive solver's stable steps are about 1e-11 s."""
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize(settings)
        saved = fmu.raw.getFMUstate()
        before = fmu.get(STATES)
        with pytest.raises(FMUError, match="fmi2DoStep: .*" + message):
            fmu.step(0.05, at=0.0)
        assert fmu.get(STATES) == before
        fmu.raw.setFMUstate(saved)  # and the instance goes on from where it was
        fmu.raw.freeFMUstate(saved)


@pytest.mark.parametrize(("model", "settings", "h", "what"), [
    ("CurrentGenerator", {"sample_time": 1e-9}, 0.1, "sample_time steps"),  # the default step
    ("WindGenerator", {"sample_time": 2.2250738585072014e-308}, 1e-300, "sample_time steps"),
    ("NavigationSensors", {"gyro_period": 1e-9}, 0.1, "samples of gyro_period"),
    ("NavigationSensors", {"gnss_period": 1e-9, "gnss_latency": 0.0}, 0.1, "samples of gnss_period")])
def test_a_step_that_would_span_too_many_samples_of_a_grid_is_refused(fmus, model, settings, h, what):
    """1e8 grid steps took 5.7 s in one step of CurrentGenerator, 1e8 gyro samples (gyro_period = 1e-9 s) as
    long in NavigationSensors; the bound is the layer's, 1e5 per step."""
    with FMU(fmus[model]) as fmu:
        fmu.initialize(settings)
        with pytest.raises(FMUError, match=rf"fmi2DoStep: a step of .* spans more than 100000 {what}"):
            fmu.step(h, at=0.0)


def test_a_state_that_would_become_non_finite_is_an_error_not_nan_outputs(fmus):
    """A thrust of 1e308 N carries the ship past the largest double within one step of 1000 s."""
    with FMU(fmus["Ship3DOFSimplified"]) as fmu:
        fmu.initialize()
        fmu.step(1.0, at=0.0)
        before = fmu.get(STATES + ["sog", "cog"])
        fmu.set({"tau_u": 1e308})
        with pytest.raises(FMUError, match="non-finite"):
            fmu.step(1000.0, at=1.0)
        after = fmu.get(STATES + ["sog", "cog"])
    assert after == before


def test_the_instance_recovers_from_a_refused_call_through_its_saved_state(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize()
        fmu.step(0.5, at=0.0)
        saved = fmu.raw.getFMUstate()
        expected = fmu.get(STATES)
        with pytest.raises(FMUError):
            fmu.set({"tau_r": math.nan})
        with pytest.raises(FMUError):
            fmu.step(0.5, at=0.5)
        fmu.raw.setFMUstate(saved)
        assert fmu.get(STATES) == expected
        fmu.set({"tau_r": 0.0})
        fmu.step(0.5, at=0.5)  # goes on from where it was


def test_unknown_names_and_value_references_are_named_in_the_error(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        with pytest.raises(KeyError, match="did you mean 'tau_u'"):
            fmu.set({"TAU_U": 1.0})
        fmu.initialize()
        with pytest.raises(FMICallException):
            fmu.raw.getReal([4242])
        assert any("unknown value reference 4242" in r.message for r in fmu.log)


def test_a_variable_read_with_the_wrong_type_is_an_error(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize()
        with pytest.raises(FMICallException):
            fmu.raw.getInteger([fmu.variable("u").valueReference])
        assert any("is of type Real, not Integer" in r.message for r in fmu.log)


def test_values_refused_by_a_set_call_leave_every_value_as_it_was(fmus):
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize()
        tau_u, m = fmu.variable("tau_u").valueReference, fmu.variable("m").valueReference
        with pytest.raises(FMICallException):
            fmu.raw.setReal([tau_u, m], [7.0, 99.0])  # m is fixed: the whole call is refused
        fmu.reset()
        fmu.initialize()
        assert fmu.get(["tau_u", "m"]) == [2.0, 23.8]


def test_no_nan_ever_reaches_the_outputs_under_random_abuse(fmus):
    rng = np.random.default_rng(3)
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize()
        saved = fmu.raw.getFMUstate()
        t = 0.0
        outputs = [v.name for v in fmu.description.modelVariables if v.causality == "output"]
        for _ in range(300):
            value = rng.choice([math.nan, math.inf, 1e308, -1e308, 0.0, float(rng.normal())])
            name = rng.choice(["tau_u", "tau_r", "tauE_v", "current_x", "wind_speed", "wind_direction"])
            try:
                fmu.set({name: float(value)})
                fmu.step(float(rng.choice([0.01, 1.0, 100.0])), at=t)
                t = fmu.time
            except FMUError:
                fmu.raw.setFMUstate(saved)
                t = 0.0
                fmu.set({name: 0.0})
            assert all(math.isfinite(x) for x in fmu.get(outputs))



def test_a_non_finite_start_of_a_state_is_never_read_back_as_a_result(fmus):
    """Before initialization a state holds its start value as set (it is judged at fmi2ExitInitializationMode),
    and an FMU state taken then holds it too: reading it, or restoring that FMU state elsewhere and reading it, is
    an error naming the output, never inf with fmi2OK. Found by the fuzzer (Vehicle6DOF's quat_eps3 = inf)."""
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.raw.setupExperiment(startTime=0.0)
        fmu.raw.enterInitializationMode()
        fmu.set({"x": math.inf})
        with pytest.raises(FMUError, match=r"fmi2GetReal: output x = inf is not finite"):
            fmu.get(["x"])
        blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())  # taken in the error state, x = inf inside
    with FMU(fmus["Ship3DOF"], "restored") as other:
        other.raw.setFMUstate(other.raw.deSerializeFMUstate(blob))
        with pytest.raises(FMUError, match=r"fmi2GetReal: output x = inf is not finite"):
            other.get(["x", "y"])
    with FMU(fmus["Ship3DOF"], "finite") as fine:  # control: a finite start reads back as set
        fine.raw.setupExperiment(startTime=0.0)
        fine.raw.enterInitializationMode()
        fine.set({"x": 12.5})
        assert fine.get(["x"]) == [12.5]

# ---- crafted FMU states: a correct checksum does not make the contents possible ----

SERIAL_HEADER = 96  # magic[16] | version u32 | byte order u32 | token[64] | block size u64; then the block
CLOCK = {"time": (0, "d"), "stop_time": (8, "d"), "last_successful_time": (16, "d"), "next_step": (24, "d"),
         "stop_time_defined": (32, "i"), "terminated": (36, "i"), "phase": (40, "i"), "initialized": (44, "i")}


def fnv1a(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def rewritten(blob: bytes, offset: int, value: bytes) -> bytes:
    """The serialized state with `value` at `offset`, its checksum recomputed as the FMU computes it."""
    data = blob[:offset] + value + blob[offset + len(value):-8]
    return data + struct.pack("=Q", fnv1a(data))


def refusals(fmu: FMU) -> list[str]:
    return [r.message for r in fmu.log if r.status == "ERROR" and r.message.startswith("fmi2DeSerializeFMUstate: ")]


def deserialize_status(fmu: FMU, blob: bytes) -> int:
    try:
        fmu.raw.deSerializeFMUstate(blob)
    except FMICallException as e:
        return e.status
    return 0


IMPOSSIBLE_CLOCKS = [
    ("time", math.nan), ("time", math.inf), ("last_successful_time", 0.5),  # the time and its last step's end
    ("stop_time", 0.5), ("stop_time", math.nan), ("stop_time_defined", 2), ("stop_time_defined", 0),
    ("terminated", 1), ("terminated", 2),  # terminated before the stop time of 100 s
    ("phase", 0), ("phase", 3), ("next_step", -0.01), ("next_step", math.nan), ("next_step", 0.02),
    ("initialized", 0), ("initialized", 2),  # a stepComplete state says that initialization has ended
]


@pytest.mark.parametrize(("field", "value"), IMPOSSIBLE_CLOCKS)
def test_a_state_whose_clock_the_fmu_could_not_have_reached_is_refused(fmus, field, value):
    """At t = 1 s of a run to stopTime = 100 s by the adaptive solver, whose proposed step is at most max_step."""
    with FMU(fmus["Ship3DOF"]) as fmu:
        fmu.initialize({"solver": 2, "max_step": 0.01}, stop_time=100.0)
        for k in range(20):
            fmu.step(0.05, at=0.05 * k)
        blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())
        offset, kind = CLOCK[field]
        assert deserialize_status(fmu, rewritten(blob, SERIAL_HEADER, blob[SERIAL_HEADER:SERIAL_HEADER + 8])) == 0
        kept = struct.unpack_from("=" + kind, blob, SERIAL_HEADER + offset)[0]
        assert kept != value or math.isnan(value)
        assert deserialize_status(fmu, rewritten(blob, SERIAL_HEADER + offset, struct.pack("=" + kind, value))) == 3
        assert any("the serialized state holds" in m for m in refusals(fmu)), refusals(fmu)


def _the_only_place(blob: bytes, value: float) -> int | None:
    """Where the double `value` stands in the serialized block, if it stands there once."""
    pattern = struct.pack("=d", value)
    first = blob.find(pattern, SERIAL_HEADER)
    return None if first < 0 or blob.find(pattern, first + 1) >= 0 else first


@pytest.mark.parametrize("after_an_error", [False, True])
@pytest.mark.parametrize("model", MODELS)
def test_a_crafted_state_with_a_value_the_fmu_would_refuse_is_refused(fmus, model, after_an_error):
    """Every input (not finite, or outside its range) and every output (not finite) that can be told apart in
    the bytes of a state after a few steps (and then a refused one), written with a correct checksum: the state
    is refused, naming it."""
    with FMU(fmus[model]) as fmu:
        variables = fmu.description.modelVariables
        inputs = [v for v in variables if v.causality == "input" and v.type == "Real"]
        outputs = [v for v in variables if v.causality == "output" and v.type == "Real"]
        # The steps run on inputs a little off their starts, so that outputs computed from them move (a rudder
        # whose order and inflow start at 0 gives no force)...
        fmu.initialize({v.name: min(float(v.start) + 0.5, float(v.max)) if v.max is not None else float(v.start) + 0.5
                        for v in inputs})
        for k in range(5):
            fmu.step(0.05, at=0.05 * k)
        # ...and then the inputs are given values no other byte of the state holds, so that each can be found.
        unique = {v.name: float(v.start) + (k + 1) * 2.0 ** -21 * (abs(float(v.start)) + 1.0)
                  for k, v in enumerate(inputs)}
        fmu.set({name: min(value, float(v.max)) if v.max is not None else value
                 for (name, value), v in zip(unique.items(), inputs, strict=True)})
        if after_an_error:
            with pytest.raises(FMUError):
                fmu.step(-1.0, at=fmu.time)
        blob = fmu.raw.serializeFMUstate(fmu.raw.getFMUstate())
        crafted: list[tuple[str, int, float]] = []
        for v, value in zip(inputs + outputs, fmu.get([v.name for v in inputs + outputs]), strict=True):
            offset = _the_only_place(blob, value) if value != 0.0 else None
            assert offset is not None or v in outputs, f"input {v.name} not found in the state"
            if offset is None:
                continue  # an output whose value another variable shares
            crafted += [(v.name, offset, math.nan), (v.name, offset, -math.inf)]
            if v in inputs and v.min is not None:
                crafted.append((v.name, offset, float(v.min) - 1.0))
        if not any(name in (v.name for v in outputs) for name, _, _ in crafted):
            # No output stands in the bytes alone only where each is held as a state too (NavigationSensors keeps
            # each sample), which the refusal of a crafted state's states covers.
            values = [value for value in fmu.get([v.name for v in outputs]) if value != 0.0]
            assert values and all(blob.count(struct.pack("=d", value)) >= 2 for value in values), \
                "no output found in the state"
        for name, offset, bad in crafted:
            before = len(refusals(fmu))
            refused = deserialize_status(fmu, rewritten(blob, offset, struct.pack("=d", bad))) == 3
            assert refused, f"a state with {name} = {bad} was accepted"
            assert any(name in m for m in refusals(fmu)[before:]), (name, bad, refusals(fmu)[before:])
