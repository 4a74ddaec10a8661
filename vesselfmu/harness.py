"""A fixed-step co-simulation master on fmpy: FMUs connected into a system, run, recorded.

    system = System(step_size=0.05)
    system.add("ship", "build/fmus/Ship3DOF.fmu", start_values={"tau_u": 2.0})
    system.add("twin", "build/fmus/Ship3DOF.fmu")
    system.connect("ship.u", "twin.current_x")    # explicit (units must agree)
    system.connect_by_name("ship", "autopilot")   # every output of ship that is an input of autopilot
    result = system.run(stop_time=60.0, record=["ship.x", "ship.y", "twin.psi"])
    result["ship.x"]

Initialization follows the same order: each FMU's connected inputs start at its sources' initial
outputs, so the first recorded row is consistent.

Ordering. With method="gauss-seidel" (the default) the FMUs step in the order of the connection
graph (sources before the FMUs they feed; within a cycle, the order in which they were added), and
each FMU's inputs are set just before its step from its sources' latest outputs: an FMU fed by one
that stepped earlier in the same communication step sees that FMU's outputs at t + h. With
method="jacobi" every FMU's inputs are set from the outputs at t before any FMU steps. Either way,
each FMU gets one fmi2SetReal of its connected inputs and one fmi2Get per type of what is read of it
per communication step, and results are written into arrays allocated for the whole run before it
starts.

Engines. The communication steps run in C (vesselfmu.core, compiled at the first run into a per-user
cache with the compiler the FMUs are built with), or where that cannot be built, in Python through
fmpy's FMU2Slave calls: several times slower, and it warns once that it is the slow path.
System(engine=...) or $VESSELFMU_ENGINE chooses one. Both make the same calls in the same order and
record bitwise the same values.
"""

from __future__ import annotations

import functools
import math
import os
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.model_description import ModelDescription, ScalarVariable

from .core import DISCRETE, INDEX, VALUE_REFERENCE
from .runner import FMU, FMUError

Method = Literal["gauss-seidel", "jacobi"]
Engine = Literal["auto", "compiled", "python"]
ENGINES = ("auto", "compiled", "python")
ENGINE_VARIABLE = "VESSELFMU_ENGINE"  # compiled or python: forces the engine of every System left at "auto"
RECORDED_TYPES = {"Real": np.float64, "Integer": DISCRETE, "Enumeration": DISCRETE, "Boolean": np.bool_}


class HarnessError(ValueError):
    """A system that cannot be built as asked; the message names the variables and says why."""


class RunError(FMUError):
    """An FMU failed during System.run. The message is the FMU's; result holds what the run recorded
    before the communication step that failed (the initial row at least)."""

    def __init__(self, message: str, result: np.ndarray) -> None:
        super().__init__(message)
        self.result = result


class SlowPathWarning(UserWarning):
    """System.run steps in Python, because the compiled stepping core cannot be built or loaded here."""


@dataclass
class _Member:
    name: str
    fmu: FMU
    start_values: dict[str, float]
    inputs: list[tuple[int, str, str, str]] = field(default_factory=list)  # (vr, name, source fmu, source var)


@dataclass(frozen=True)
class Connection:
    source: str  # "fmu.variable"
    target: str


@dataclass(frozen=True)
class Component:
    """An FMU instance of a system as it was added: what an SSP file or another tool needs of it."""

    name: str
    path: Path
    start_values: Mapping[str, float]
    description: ModelDescription

    def variable(self, name: str) -> ScalarVariable:
        for v in self.description.modelVariables:
            if v.name == name:
                return v
        raise HarnessError(f"{self.name}: {self.path.name} has no variable {name!r}")


def _split(endpoint: str) -> tuple[str, str]:
    fmu, sep, variable = endpoint.partition(".")
    if not sep or not fmu or not variable:
        raise HarnessError(f"{endpoint!r} is not 'fmu.variable', for example 'ship.psi'")
    return fmu, variable


class _Block:
    """One FMU's part of a run: the value references it reads per step, its blocks of the run's value arrays
    (views), and the indices of its inputs' sources in the run's reals. The compiled core takes these arrays
    (vesselfmu.core.MemberArrays); the Python path makes the same calls on them through fmpy's FMU2Slave."""

    def __init__(self, member: _Member, names: Mapping[str, list[str]], reals: np.ndarray, integers: np.ndarray,
                 booleans: np.ndarray, all_reals: np.ndarray, input_sources: list[int]) -> None:
        self.member, self.fmu, self.slave = member, member.fmu, member.fmu.raw
        self.real_references, self.integer_references, self.boolean_references = (
            np.array([self.fmu.variable(v).valueReference for v in names[kind]], dtype=VALUE_REFERENCE)
            for kind in ("Real", "Integer", "Boolean"))
        self.reals, self.integers, self.booleans = reals, integers, booleans
        self.all_reals = all_reals
        self.input_references = np.array([vr for vr, _, _, _ in member.inputs], dtype=VALUE_REFERENCE)
        self.input_sources = np.array(input_sources, dtype=INDEX)
        self.input_values = np.zeros(len(input_sources))
        # fmpy's calls take lists
        self._input_list, self._real_list, self._integer_list, self._boolean_list = (
            a.tolist() for a in (self.input_references, self.real_references, self.integer_references,
                                 self.boolean_references))

    def failure(self, call: str, t: float, status: int, log_before: int) -> FMUError:
        """The error of a failed call (named as vesselfmu.core.CALLS names them), with the FMU's own words."""
        inputs = ", ".join(name for _, name, _, _ in self.member.inputs)
        what = {"fmi2SetReal": f"fmi2SetReal of {inputs} for the step at t = {t}",
                "fmi2DoStep": f"fmi2DoStep at t = {t}"}.get(call, call)
        return self.fmu.failure(what, log_before, f"status {status}")

    def _call(self, call: str, t: float, function: Callable[..., object], *args: object) -> object:
        before = len(self.fmu.log)
        try:
            return function(*args)
        except FMICallException as e:
            raise self.failure(call, t, e.status, before) from None

    # ---- the Python path ----

    def set_inputs(self, t: float) -> None:
        if self._input_list:
            self._call("fmi2SetReal", t, self.slave.setReal, self._input_list,
                       self.all_reals[self.input_sources].tolist())

    def do_step(self, t: float, h: float) -> None:
        self._call("fmi2DoStep", t, self.slave.doStep, t, h)

    def get_outputs(self, t: float) -> None:
        if self._real_list:
            self.reals[:] = self._call("fmi2GetReal", t, self.slave.getReal, self._real_list)
        if self._integer_list:
            self.integers[:] = self._call("fmi2GetInteger", t, self.slave.getInteger, self._integer_list)
        if self._boolean_list:
            self.booleans[:] = self._call("fmi2GetBoolean", t, self.slave.getBoolean, self._boolean_list)


class _Layout:
    """Where a run keeps its values. Every value read per step lives in one of two arrays, each FMU's in its own
    block: reals (float64) and discretes (fmi2Integer and fmi2Boolean, both C int). The FMI calls write into
    them in place, inputs are gathered from the reals by index, and each communication point's recorded values
    are gathered into a row of two tables allocated for the whole run, by either engine."""

    def __init__(self, members: Mapping[str, _Member], order: list[_Member], record: Sequence[str],
                 n_steps: int) -> None:
        # What each FMU must report per step: what others read from it, and what is recorded.
        reads: dict[str, list[str]] = {m.name: [] for m in order}
        for m in order:
            for _, _, src_fmu, src_var in m.inputs:
                if src_var not in reads[src_fmu]:
                    reads[src_fmu].append(src_var)
        self.dtypes: dict[str, type] = {}
        for endpoint in record:
            fmu_name, variable = _split(endpoint)
            if fmu_name not in members:
                raise HarnessError(f"cannot record {endpoint}: there is no FMU {fmu_name!r}")
            vtype = members[fmu_name].fmu.variable(variable).type
            if vtype not in RECORDED_TYPES:
                raise HarnessError(f"cannot record {endpoint}: it is a {vtype}; Real, Integer, Enumeration and "
                                   "Boolean variables can be recorded")
            if endpoint in self.dtypes:
                raise HarnessError(f"{endpoint} is recorded twice")
            self.dtypes[endpoint] = RECORDED_TYPES[vtype]
            if variable not in reads[fmu_name]:
                reads[fmu_name].append(variable)
        names = {m.name: {kind: [v for v in reads[m.name] if _kind(m.fmu.variable(v).type) == kind]
                          for kind in ("Real", "Integer", "Boolean")} for m in order}
        # Each FMU's block: its Real values in the reals, its Integer then its Boolean ones in the discretes.
        where: dict[str, tuple[str, int]] = {}  # "fmu.variable" -> ("Real" or "discrete", index in that array)
        starts: dict[str, tuple[int, int]] = {}
        n_reals = n_discretes = 0
        for m in order:
            starts[m.name] = (n_reals, n_discretes)
            for v in names[m.name]["Real"]:
                where[f"{m.name}.{v}"], n_reals = ("Real", n_reals), n_reals + 1
            for v in names[m.name]["Integer"] + names[m.name]["Boolean"]:
                where[f"{m.name}.{v}"], n_discretes = ("discrete", n_discretes), n_discretes + 1
        self.reals = np.zeros(n_reals)
        self.discretes = np.zeros(n_discretes, dtype=DISCRETE)
        self.blocks: list[_Block] = []
        for m in order:
            (r, d), n = starts[m.name], names[m.name]
            n_real, n_integer, n_boolean = (len(n[kind]) for kind in ("Real", "Integer", "Boolean"))
            self.blocks.append(_Block(m, n, self.reals[r:r + n_real], self.discretes[d:d + n_integer],
                                      self.discretes[d + n_integer:d + n_integer + n_boolean], self.reals,
                                      [where[f"{src}.{var}"][1] for _, _, src, var in m.inputs]))
        # Recorded column j of a kind is gathered from index columns[kind][j] of that kind's array.
        self.record = list(record)
        self.real_columns = np.array([where[e][1] for e in record if where[e][0] == "Real"], dtype=INDEX)
        self.discrete_columns = np.array([where[e][1] for e in record if where[e][0] != "Real"], dtype=INDEX)
        self.real_table = np.zeros((n_steps + 1, len(self.real_columns)))
        self.discrete_table = np.zeros((n_steps + 1, len(self.discrete_columns)), dtype=DISCRETE)
        self._kinds = [where[e][0] for e in record]

    def record_row(self, row: int) -> None:
        self.reals.take(self.real_columns, out=self.real_table[row])
        self.discretes.take(self.discrete_columns, out=self.discrete_table[row])

    def result(self, rows: int, start_time: float, step_size: float) -> np.ndarray:
        """The first rows of the recording as System.run returns it: Integer and Enumeration values as int32,
        Boolean ones as bool (any nonzero fmi2Boolean is true)."""
        result = np.zeros(rows, dtype=[("time", np.float64)] + [(e, self.dtypes[e]) for e in self.record])
        result["time"] = start_time + np.arange(rows) * step_size  # the same operations as start_time + k * h
        reals = iter(self.real_table[:rows].T)
        discretes = iter(self.discrete_table[:rows].T)
        for endpoint, kind in zip(self.record, self._kinds, strict=True):
            column = next(reals) if kind == "Real" else next(discretes)
            result[endpoint] = column != 0 if self.dtypes[endpoint] is np.bool_ else column
        return result


def _kind(vtype: str) -> str:
    """Enumerations are read with fmi2GetInteger."""
    return "Integer" if vtype == "Enumeration" else vtype


@functools.cache
def _warn_slow_path(reason: str) -> None:
    """Once per process."""
    warnings.warn(f"vesselfmu.harness: System.run steps in Python, the slow path (several times slower), because "
                  f"the compiled stepping core is unavailable: {reason}", SlowPathWarning, stacklevel=5)


class System:
    """FMUs and their connections, stepped together at a fixed communication step."""

    def __init__(self, step_size: float, method: Method = "gauss-seidel", *, engine: Engine = "auto") -> None:
        """engine: "compiled" steps in C (vesselfmu.core), "python" through fmpy's FMU2Slave calls, "auto"
        (the default) as $VESSELFMU_ENGINE says, else compiled where the core can be built, with a warning
        when it cannot. Both give bitwise the same results."""
        if not (step_size > 0 and math.isfinite(step_size)):
            raise ValueError(f"step_size = {step_size} must be a positive number")
        if method not in ("gauss-seidel", "jacobi"):
            raise ValueError(f"method = {method!r}; use 'gauss-seidel' or 'jacobi'")
        if engine not in ENGINES:
            raise ValueError(f"engine = {engine!r}; use one of {', '.join(ENGINES)}")
        self.step_size = step_size
        self.method = method
        self.engine = engine
        self._members: dict[str, _Member] = {}
        self.connections: list[Connection] = []

    # ---- building the system ----

    def add(self, name: str, path: str | Path, start_values: Mapping[str, float] | None = None) -> None:
        if name in self._members:
            raise HarnessError(f"an FMU named {name!r} is already in the system")
        if "." in name:
            raise HarnessError(f"FMU name {name!r} must not contain '.'")
        self._members[name] = _Member(name, FMU(path, name), dict(start_values or {}))

    def _variable(self, endpoint: str, causality: str | None) -> tuple[_Member, object]:
        fmu_name, variable = _split(endpoint)
        if fmu_name not in self._members:
            raise HarnessError(f"{endpoint}: there is no FMU {fmu_name!r} (the system has {list(self._members)})")
        member = self._members[fmu_name]
        try:
            var = member.fmu.variable(variable)
        except KeyError as e:
            raise HarnessError(f"{endpoint}: {e.args[0]}") from None
        if causality is not None and var.causality != causality:
            raise HarnessError(f"{endpoint} is a {var.causality}, not an {causality}: connect outputs to inputs")
        return member, var

    def connect(self, source: str, target: str, *, check_units: bool = True) -> None:
        """Connects the output `source` ("fmu.variable") to the input `target`. Their units must
        agree unless check_units is False (a wind speed is not a force)."""
        src_member, src = self._variable(source, "output")
        dst_member, dst = self._variable(target, "input")
        if src.type != dst.type:
            raise HarnessError(f"{source} is {src.type} but {target} is {dst.type}")
        if src.type != "Real":
            raise HarnessError(f"{source} -> {target}: only Real variables can be connected yet")
        if check_units and src.unit != dst.unit:
            raise HarnessError(f"{source} is in {src.unit} but {target} in {dst.unit}")
        for c in self.connections:
            if c.target == target:
                raise HarnessError(f"{target} is driven twice: by {c.source} and by {source}")
        if src_member is dst_member:
            raise HarnessError(f"{source} -> {target} connects an FMU to itself")
        self.connections.append(Connection(source, target))
        dst_member.inputs.append((dst.valueReference, dst.name, src_member.name, src.name))

    def connect_by_name(self, source: str, target: str) -> list[Connection]:
        """Connects every output of FMU `source` to the input of FMU `target` with the same name."""
        if source not in self._members or target not in self._members:
            missing = [n for n in (source, target) if n not in self._members]
            raise HarnessError(f"no FMU {missing} in the system (it has {list(self._members)})")
        outputs = {v.name for v in self._members[source].fmu.description.modelVariables if v.causality == "output"}
        inputs = [v.name for v in self._members[target].fmu.description.modelVariables if v.causality == "input"]
        made = []
        for name in inputs:
            if name in outputs:
                self.connect(f"{source}.{name}", f"{target}.{name}")
                made.append(self.connections[-1])
        if not made:
            raise HarnessError(f"no output of {source} has the name of an input of {target}")
        return made

    def connect_all_by_name(self) -> list[Connection]:
        """Every output to every input of the same name in another FMU: the controller FMUs name their
        ports after the vessels' variables, so a guidance-control-vessel loop wires itself. An input
        that two FMUs could drive is an error, not a guess."""
        outputs = {name: {v.name for v in m.fmu.description.modelVariables if v.causality == "output"}
                   for name, m in self._members.items()}
        made = []
        for target, member in self._members.items():
            for v in member.fmu.description.modelVariables:
                if v.causality != "input":
                    continue
                sources = [s for s in self._members if s != target and v.name in outputs[s]]
                if len(sources) > 1:
                    drivers = ", ".join(f"{s}.{v.name}" for s in sources)
                    raise HarnessError(f"{target}.{v.name} could be driven by {drivers}: connect it explicitly")
                if sources:
                    self.connect(f"{sources[0]}.{v.name}", f"{target}.{v.name}")
                    made.append(self.connections[-1])
        return made

    def components(self) -> list[Component]:
        """The FMU instances in the order they were added."""
        return [Component(m.name, m.fmu.path, dict(m.start_values), m.fmu.description)
                for m in self._members.values()]

    def unit(self, endpoint: str) -> str | None:
        """The unit of "fmu.variable" (None when it has none)."""
        fmu_name, variable = _split(endpoint)
        return self._members[fmu_name].fmu.variable(variable).unit

    # ---- as SSP data (vesselfmu.ssp) ----

    def to_ssd(self, path: str | Path, **options: object) -> Path:
        from . import ssp

        return ssp.write_ssd(self, path, **options)  # type: ignore[arg-type]

    def to_ssp(self, path: str | Path, **options: object) -> Path:
        from . import ssp

        return ssp.write_ssp(self, path, **options)  # type: ignore[arg-type]

    @classmethod
    def from_ssd(cls, path: str | Path, **options: object) -> System:
        """Reads an .ssd file, or an .ssp archive, into a System."""
        from . import ssp

        reader = ssp.read_ssp if Path(path).suffix == ".ssp" else ssp.read_ssd
        return reader(path, **options)  # type: ignore[arg-type]

    def order(self) -> list[str]:
        """Sources before the FMUs they feed; the order of adding breaks ties and cycles."""
        feeds: dict[str, set[str]] = {name: set() for name in self._members}
        for c in self.connections:
            feeds[_split(c.target)[0]].add(_split(c.source)[0])
        done: list[str] = []
        pending = list(self._members)
        while pending:
            ready = [n for n in pending if feeds[n] <= set(done)] or pending[:1]
            done.append(ready[0])
            pending.remove(ready[0])
        return done

    # ---- running ----

    def run(self, stop_time: float, record: Sequence[str] = (), *, start_time: float = 0.0,
            progress: bool = False) -> np.ndarray:
        """Initializes every FMU and steps the system to stop_time; returns the recorded variables (default:
        every output of every FMU) as a structured array with a 'time' field, Real variables as float64,
        Integer (and Enumeration) ones as int32, Boolean ones as bool.

        An FMU that fails in a step (fmi2Discard, fmi2Error or worse) stops the run: a RunError (an FMUError)
        with the FMU's message, whose result holds the rows recorded before that step."""
        n_steps = int(round((stop_time - start_time) / self.step_size))
        if n_steps < 1 or not math.isclose(start_time + n_steps * self.step_size, stop_time, rel_tol=1e-9):
            raise ValueError(f"stop_time - start_time = {stop_time - start_time} must be a positive multiple "
                             f"of step_size = {self.step_size}")
        order = [self._members[n] for n in self.order()]
        if not record:
            record = [f"{m.name}.{v.name}" for m in order for v in m.fmu.description.modelVariables
                      if v.causality == "output"]
        layout = _Layout(self._members, order, record, n_steps)
        steps = self._stepper(layout, start_time)
        h = self.step_size
        # Sources first: each FMU starts from the initial outputs of the FMUs that feed it.
        for block in layout.blocks:
            m = block.member
            connected = {name: float(layout.reals[src]) for (_, name, _, _), src in zip(m.inputs, block.input_sources,
                                                                                         strict=True)}
            m.fmu.initialize({**m.start_values, **connected}, start_time=start_time)
            block.get_outputs(start_time)
        layout.record_row(0)
        chunk = max(1, n_steps // 20) if progress else n_steps
        for first in range(0, n_steps, chunk):
            last = min(n_steps, first + chunk)
            failure = steps(first, last)
            if failure is not None:
                failed_step, error = failure
                raise RunError(str(error), layout.result(failed_step + 1, start_time, h)) from None
            if progress:
                print(f"\r{100 * last // n_steps:3d} % (t = {start_time + last * h:g} s)", end="", file=sys.stderr,
                      flush=True)
        if progress:
            print(file=sys.stderr)
        for m in order:
            m.fmu.time = start_time + n_steps * h
        return layout.result(n_steps + 1, start_time, h)

    def resolved_engine(self) -> Literal["compiled", "python"]:
        """The engine run() uses: the one asked for, or for "auto" $VESSELFMU_ENGINE's, else compiled where the
        core can be built (compiled at the first run of a process that finds it missing) and python elsewhere,
        which warns once per process that it is the slow path."""
        engine = self.engine if self.engine != "auto" else os.environ.get(ENGINE_VARIABLE, "auto") or "auto"
        if engine not in ENGINES:
            raise HarnessError(f"{ENGINE_VARIABLE}={engine!r}: use one of {', '.join(ENGINES)}")
        if engine == "python":
            return "python"
        from . import core

        reason = core.unavailable_reason()
        if reason is None:
            return "compiled"
        if engine == "compiled":
            raise HarnessError(f"the compiled engine was asked for, but the stepping core is unavailable: {reason}")
        _warn_slow_path(reason)
        return "python"

    def _stepper(self, layout: _Layout, start_time: float) -> Callable[[int, int], tuple[int, FMUError] | None]:
        """steps(first, last): communication steps first .. last - 1, each recorded; None, or the step that
        failed and its error."""
        h, jacobi, blocks = self.step_size, self.method == "jacobi", layout.blocks
        if self.resolved_engine() == "compiled":
            from .core import Stepper

            stepper = Stepper(blocks, jacobi=jacobi, start_time=start_time, step_size=h, reals=layout.reals,
                              discretes=layout.discretes, real_columns=layout.real_columns,
                              real_table=layout.real_table, discrete_columns=layout.discrete_columns,
                              discrete_table=layout.discrete_table)

            def compiled(first: int, last: int) -> tuple[int, FMUError] | None:
                log_before = [len(b.fmu.log) for b in blocks]
                failure = stepper.run(first, last)
                if failure is None:
                    return None
                t = start_time + failure.step * h
                return failure.step, blocks[failure.member].failure(failure.call, t, failure.status,
                                                                    log_before[failure.member])

            return compiled

        def python(first: int, last: int) -> tuple[int, FMUError] | None:
            for k in range(first, last):
                t = start_time + k * h
                try:
                    if jacobi:
                        for b in blocks:
                            b.set_inputs(t)
                        for b in blocks:
                            b.do_step(t, h)
                        for b in blocks:
                            b.get_outputs(t)
                    else:
                        for b in blocks:
                            b.set_inputs(t)
                            b.do_step(t, h)
                            b.get_outputs(t)
                except FMUError as error:
                    return k, error
                layout.record_row(k + 1)
            return None

        return python

    def close(self) -> None:
        for m in self._members.values():
            m.fmu.close()

    def __enter__(self) -> System:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- running again: one set of instances for many runs (vesselfmu.campaign) ----

    def reset(self) -> None:
        """Every FMU back to its state after instantiation (fmi2Reset), so that run() can run again
        without extracting, loading and instantiating the FMUs anew."""
        for m in self._members.values():
            m.fmu.reset()

    def set_start_values(self, values: Mapping[str, float]) -> None:
        """Start values {"fmu.variable": value} for the next run(), over those the FMUs were added with."""
        for endpoint, value in values.items():
            member, variable = self._variable(endpoint, None)
            member.start_values[variable.name] = value  # type: ignore[attr-defined]
