"""Run one FMU from Python on fmpy's FMU2Slave, with its log captured and errors that say what to fix.

    from vesselfmu.runner import simulate
    result = simulate("build/fmus/Ship3DOF.fmu", stop_time=60,     # step_size: the DefaultExperiment's
                      start_values={"tau_u": 3.0}, inputs=[(0.0, {"tau_r": 0.0}), (20.0, {"tau_r": 0.2})])
    result["x"], result["psi"]   # NumPy structured array, one row per communication point

The co-simulation harness that connects several FMUs is built on the same FMU class.
"""

from __future__ import annotations

import atexit
import ctypes
import functools
import itertools
import math
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import fmpy
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription, ScalarVariable
from fmpy.simulation import Input
from fmpy.util import read_csv

from .spelling import closest

_STATUS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]
DTYPES = {"Real": np.float64, "Integer": np.int32, "Boolean": np.bool_}  # a result's columns, as fmpy records them


class FMUError(RuntimeError):
    """An FMI call failed; the message holds the FMU's own log lines, which name the variable. Raised by
    simulate() part way through a run, it carries the rows finished before the fault as `result`."""

    result: np.ndarray | None = None


INTEGER_RANGE = (-(2**31), 2**31 - 1)  # fmi2Integer is a C int


def typed_value(fmu_name: str, variable: ScalarVariable, value: object) -> float | int | bool:
    """A value as the fmi2Set function of the variable's type takes it, converted as fmpy converts start values:
    a Real as float, an Integer as int (a whole number: 3.0 is 3, 2.5 is refused), a Boolean by its truth."""
    if variable.type == "Boolean":
        return bool(value)
    what = f"{fmu_name}: {variable.name} is {'an' if variable.type == 'Integer' else 'a'} {variable.type}"
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{what}; {value!r} is not a number") from None
    if variable.type != "Integer":
        return number
    if not (number.is_integer() and INTEGER_RANGE[0] <= number <= INTEGER_RANGE[1]):
        raise ValueError(f"{what}; {value!r} is not a whole number in [{INTEGER_RANGE[0]}, {INTEGER_RANGE[1]}]")
    return int(number)


def _reports_fmi_failure(error: Exception) -> bool:
    """Whether fmpy raised the error for an FMI function's failure: FMICallException for a status of error or
    fatal, and a bare Exception when fmi2Instantiate returns NULL."""
    return isinstance(error, FMICallException) or type(error) is Exception


@dataclass(frozen=True)
class LogRecord:
    status: str
    category: str
    message: str


def _log_line(env: int | None, name: bytes, status: int, category: bytes, message: bytes) -> None:
    log = _LOGS.get(env or 0)
    if log is not None:
        log.append(LogRecord(_STATUS[status] if 0 <= status < len(_STATUS) else str(status),
                             category.decode(errors="replace"), message.decode(errors="replace")))


# fmpy's logger proxy, which formats the FMU's printf-style message, forwards every instance's lines to the
# logger of the instance made last (it keeps one logger per process), passing each instance's own
# componentEnvironment through. So every instance gets the same logger and a componentEnvironment of its own,
# by which the line goes to that instance's log: a failure then reports its own FMU's message.
_LOGS: dict[int, list[LogRecord]] = {}
_LOGGER = fmi2CallbackLoggerTYPE(_log_line)
_next_environment = itertools.count(1)


@functools.cache
def _extraction_root() -> str:
    """The one temporary folder of this process that holds the extracted FMUs, removed when the process exits
    (on Windows a binary still loaded then cannot be deleted, and stays in the system's temporary folder)."""
    root = tempfile.TemporaryDirectory(prefix="vesselfmu-", ignore_cleanup_errors=True)
    atexit.register(root.cleanup)
    return root.name


@functools.lru_cache(maxsize=64)
def _unpacked(path: str, mtime_ns: int) -> tuple[str, ModelDescription]:
    directory = tempfile.mkdtemp(prefix=Path(path).stem + "-", dir=_extraction_root())
    fmpy.extract(path, directory)
    return directory, fmpy.read_model_description(directory)


def unpack(path: str | Path) -> tuple[str, ModelDescription]:
    """Extracts an FMU once per version of the file and returns (directory, model description)."""
    p = Path(path).resolve()
    if not p.exists():
        raise FileNotFoundError(f"{p} does not exist; build the FMUs first: python build_scripts/build_fmus.py")
    return _unpacked(str(p), p.stat().st_mtime_ns)


def _require_fmi2_cosimulation(path: Path, description: ModelDescription) -> None:
    """The runner and the harness drive FMI 2.0 Co-Simulation; say so, and where the model's FMU of that kind is,
    rather than fail in fmpy's loader."""
    if description.fmiVersion == "2.0" and description.coSimulation is not None:
        return
    if description.fmiVersion.startswith("3."):
        raise FMUError(f"{path.name} is an FMI {description.fmiVersion} FMU; vesselfmu's runner and harness drive "
                       "FMI 2.0 Co-Simulation: use the model's FMI 2.0 FMU (build/fmus/ beside build/fmi3/), or "
                       "run this one with fmpy.simulate_fmu")
    raise FMUError(f"{path.name} (FMI {description.fmiVersion}) has no FMI 2.0 Co-Simulation interface, which "
                   "vesselfmu's runner and harness drive")


class FMU:
    """One instance of a co-simulation FMU."""

    def __init__(self, path: str | Path, instance_name: str = "instance", *, logging_on: bool = False) -> None:
        self.path = Path(path)
        self.directory, self.description = unpack(path)
        _require_fmi2_cosimulation(self.path, self.description)
        self.variables: dict[str, ScalarVariable] = {v.name: v for v in self.description.modelVariables}
        self.log: list[LogRecord] = []
        self.instance_name = instance_name
        self._closed = False
        self._slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.directory,
                                modelIdentifier=self.description.coSimulation.modelIdentifier,
                                instanceName=instance_name)
        self._setters = {"Real": self._slave.setReal, "Integer": self._slave.setInteger,
                         "Boolean": self._slave.setBoolean}
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _LOGGER
        self._environment = next(_next_environment)
        self._callbacks.componentEnvironment = self._environment
        _LOGS[self._environment] = self.log
        # fmpy's calloc and free: the C runtime's on every platform (msvcrt on Windows, libc elsewhere), as in
        # the default callbacks of fmpy's own instantiate
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        addLoggerProxy(ctypes.byref(self._callbacks))
        self._call("fmi2Instantiate", self._slave.instantiate, callbacks=self._callbacks, loggingOn=logging_on)
        self.time = 0.0

    # ---- plumbing ----

    def _open(self) -> FMU2Slave:
        """fmpy's slave, while the instance lives: a call on a freed one would reach freed memory."""
        if self._closed:
            raise FMUError(f"{self.path.name}: instance {self.instance_name!r} is closed")
        return self._slave

    def _call(self, what: str, function: object, *args: object, **kwargs: object) -> object:
        """Calls an FMI function through fmpy; a failure it reports becomes an FMUError with the FMU's log lines,
        while an error of the Python code stays what it is, not blamed on the FMU."""
        self._open()
        before = len(self.log)
        try:
            return function(*args, **kwargs)  # type: ignore[operator]
        except Exception as e:
            if not _reports_fmi_failure(e):
                raise
            raise self.failure(what, before, str(e)) from e

    def failure(self, what: str, log_before: int, fallback: str) -> FMUError:
        """The error of a failed call: the FMU's error lines logged since log_before, or the fallback."""
        lines = [r.message for r in self.log[log_before:] if r.status in ("ERROR", "FATAL")]
        return FMUError(f"{self.path.name}: {what} failed: {'; '.join(lines) if lines else fallback}")

    def variable(self, name: str) -> ScalarVariable:
        try:
            return self.variables[name]
        except KeyError:
            close = closest(name, self.variables)
            hint = f" (did you mean {close!r}?)" if close else ""
            raise KeyError(f"{self.path.name} has no variable {name!r}{hint}; "
                           "see its documentation/index.html") from None

    @property
    def raw(self) -> FMU2Slave:
        """fmpy's slave object, for calls this class does not wrap."""
        return self._open()

    # ---- values ----

    def set(self, values: Mapping[str, float | int | bool]) -> None:
        """Sets values by name, one fmi2Set call per type, each converted to its variable's type (typed_value)."""
        by_type: dict[str, tuple[list[int], list[object]]] = {}
        for name, value in values.items():
            var = self.variable(name)
            refs, vals = by_type.setdefault(var.type, ([], []))
            refs.append(var.valueReference)
            vals.append(typed_value(self.path.name, var, value))
        for vtype, (refs, vals) in by_type.items():
            self._call(f"fmi2Set{vtype} of {', '.join(values)}", self._setters[vtype], refs, vals)

    def set_by_reference(self, groups: Sequence[tuple[str, Sequence[int], Sequence[object]]]) -> None:
        """Sets (type, value references, values) groups, one fmi2Set call each: the fast path of a table."""
        for vtype, refs, values in groups:
            self._call(f"fmi2Set{vtype} of the input table", self._setters[vtype], list(refs), list(values))

    def get_reals(self, refs: Sequence[int]) -> list[float]:
        """One fmi2GetReal of these value references: the fast path of a recording of Reals only."""
        return list(self._call("fmi2GetReal", self._slave.getReal, list(refs)))  # type: ignore[call-overload]

    def get(self, names: Sequence[str]) -> list[float | int | bool]:
        """Values by name, in the order given, one fmi2Get call per type: a Real as float, an Integer as int,
        a Boolean as bool."""
        getters = {"Real": self._slave.getReal, "Integer": self._slave.getInteger, "Boolean": self._slave.getBoolean}
        by_type: dict[str, list[int]] = {}
        for k, name in enumerate(names):
            by_type.setdefault(self.variable(name).type, []).append(k)
        values: list[float | int | bool] = [0.0] * len(names)
        for vtype, positions in by_type.items():
            refs = [self.variable(names[k]).valueReference for k in positions]
            for k, value in zip(positions, self._call(f"fmi2Get{vtype}", getters[vtype], refs), strict=True):
                values[k] = value
        return values

    # ---- life cycle ----

    def initialize(self, start_values: Mapping[str, float] | None = None, *, start_time: float = 0.0,
                   stop_time: float | None = None,
                   inputs: Sequence[tuple[str, Sequence[int], Sequence[object]]] = ()) -> None:
        """Sets up the experiment and the start values, then initializes; `inputs` are groups as
        set_by_reference takes them, set in Initialization Mode as fmpy sets its input table's first values."""
        self._call("fmi2SetupExperiment", self._slave.setupExperiment, startTime=start_time, stopTime=stop_time)
        if start_values:
            self.set(start_values)
        self._call("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        self.set_by_reference(inputs)
        self._call("fmi2ExitInitializationMode", self._slave.exitInitializationMode)
        self.time = start_time

    def step(self, h: float, *, at: float | None = None) -> None:
        """One communication step from `at` (default: where the last step ended)."""
        t = self.time if at is None else at
        self._call(f"fmi2DoStep at t = {t}", self._slave.doStep, t, h)
        self.time = t + h

    def reset(self) -> None:
        self._call("fmi2Reset", self._slave.reset)
        self.time = 0.0

    def close(self) -> None:
        """Frees the instance; closing a closed one does nothing, any other call on it raises FMUError."""
        if not self._closed:
            self._closed = True
            self._slave.freeInstance()
            _LOGS.pop(self._environment, None)

    def __enter__(self) -> FMU:
        self._open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _InputTable:
    """Inputs given as fmpy gives them: a structured array whose 'time' field is the time grid, one field per
    input. Between rows, as fmpy.simulate_fmu applies them, a continuous Real input is interpolated linearly and a
    discrete one (Integer, Boolean) holds the value of the last row; two rows at the same time make a step;
    before the first row the first value holds, after the last the last. The FMU holds each value over a
    communication step, so what it sees is the table sampled at the start of each step."""

    def __init__(self, fmu: FMU, signals: np.ndarray) -> None:
        names = signals.dtype.names or ()
        if "time" not in names:
            raise ValueError(f"input needs a 'time' field and one field per input; it has {list(names)}")
        self.time = np.asarray(signals["time"], dtype=float)
        if self.time.size == 0 or not np.all(np.isfinite(self.time)) or np.any(np.diff(self.time) < 0):
            raise ValueError("input's 'time' must be finite and non-decreasing, with at least one row")
        self.fmu_name = fmu.path.name
        self.groups: list[tuple[list[ScalarVariable], bool, np.ndarray]] = []  # (variables of a type, discrete, table)
        by_kind: dict[tuple[str, bool], list[ScalarVariable]] = {}
        for name in names:
            if name == "time":
                continue
            var = fmu.variable(name)
            if var.causality != "input":
                raise ValueError(f"{fmu.path.name}: {name!r} is a {var.causality}, not an input: "
                                 "give parameters and initial states as start_values")
            by_kind.setdefault((var.type, var.type != "Real" or var.variability == "discrete"), []).append(var)
        for (_, discrete), variables in by_kind.items():
            table = np.stack([np.asarray(signals[v.name], dtype=float) for v in variables])
            self.groups.append((variables, discrete, table))

    def values_at(self, t: float, *, after_event: bool) -> list[tuple[str, list[int], list[object]]]:
        out = []
        for variables, discrete, table in self.groups:
            values, _ = Input.interpolate(time=t, t=self.time, table=table, discrete=discrete, after_event=after_event)
            values = np.ravel(values)  # a table of one row comes back as that row, a column per input
            out.append((variables[0].type, [v.valueReference for v in variables],
                        [typed_value(self.fmu_name, v, x) for v, x in zip(variables, values, strict=True)]))
        return out


def _experiment_value(fmu: FMU, attribute: str, argument: str, otherwise: float | None = None) -> float:
    """A value of the FMU's DefaultExperiment, as fmpy.simulate_fmu takes it when the argument is not given."""
    experiment = fmu.description.defaultExperiment
    value = getattr(experiment, attribute, None) if experiment is not None else None
    if value is None and otherwise is None:
        raise ValueError(f"{fmu.path.name} has no DefaultExperiment {attribute}: give {argument}")
    return float(otherwise if value is None else value)


def simulate(fmu_path: str | Path, *, stop_time: float | None = None, step_size: float | None = None,
             start_values: Mapping[str, float] | None = None,
             inputs: Sequence[tuple[float, Mapping[str, float]]] = (),
             input: np.ndarray | str | Path | None = None,  # fmpy.simulate_fmu's name, though a builtin's
             output: Sequence[str] | None = None, outputs: Sequence[str] | None = None,
             start_time: float | None = None, output_interval: float | None = None) -> np.ndarray:
    """Runs one FMU and records its outputs at every communication point.

    Inputs come either as a schedule of changes, inputs[k] = (t_k, values), each holding from t_k on
    (piecewise constant), or as fmpy takes them, `input`: a structured array with a 'time' field, or the
    path of a CSV file in the format `fmpy simulate --input-file` reads, applied as fmpy applies them
    (continuous inputs interpolated linearly between rows, discrete ones held, a repeated time a step;
    see _InputTable).

    start_time, stop_time and step_size default to the FMU's DefaultExperiment, as in fmpy.simulate_fmu
    (which takes its stepSize as the output interval; `output_interval`, fmpy's name, is taken for step_size);
    the communication step is exactly step_size.
    Communication points are start_time + n * step_size, computed without accumulating error.
    Returns a structured array with a 'time' field and one field per recorded variable (`output`, fmpy's
    name, or `outputs`; default: every output), preallocated for all points, with fmpy's dtypes: float64
    for a Real, int32 for an Integer, bool for a Boolean. A fault part way raises FMUError with the rows
    finished before it as its `result`.
    """
    if input is not None and inputs:
        raise ValueError("give the inputs either as a schedule (inputs=) or as a table (input=), not both")
    if output is not None and outputs is not None:
        raise ValueError("give the variables to record as output= (fmpy's name) or outputs=, not both")
    recorded = output if output is not None else outputs
    if output_interval is not None and step_size is not None:
        raise ValueError("give the communication step as step_size or output_interval (fmpy's name), not both")
    step_size = output_interval if output_interval is not None else step_size
    if input is not None and not isinstance(input, str | Path | np.ndarray):
        raise TypeError(f"input must be a structured array with a 'time' field or a CSV path; "
                        f"got {type(input).__name__}")
    with FMU(fmu_path) as fmu:
        table = None if input is None else _InputTable(
            fmu, read_csv(str(input)) if isinstance(input, str | Path) else input)
        start_time = _experiment_value(fmu, "startTime", "start_time", 0.0) if start_time is None else start_time
        stop_time = _experiment_value(fmu, "stopTime", "stop_time") if stop_time is None else stop_time
        step_size = _experiment_value(fmu, "stepSize", "step_size") if step_size is None else step_size
        if not step_size > 0 or not math.isfinite(step_size):
            raise ValueError(f"step_size = {step_size} must be a positive number")
        if not stop_time > start_time:
            raise ValueError(f"stop_time = {stop_time} must be after start_time = {start_time}")
        n_steps = int(round((stop_time - start_time) / step_size))
        if not math.isclose(start_time + n_steps * step_size, stop_time, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"stop_time - start_time = {stop_time - start_time} "
                             f"is not a multiple of step_size = {step_size}")
        schedule = sorted(inputs, key=lambda entry: entry[0])
        names = list(recorded) if recorded is not None else [
            v.name for v in fmu.description.modelVariables if v.causality == "output"]
        refs = [fmu.variable(n).valueReference for n in names]
        columns = [("time", np.float64)] + [(n, DTYPES[fmu.variable(n).type]) for n in names]
        result = np.zeros(n_steps + 1, dtype=columns)
        pending = list(schedule)
        initial = dict(start_values or {})
        while pending and pending[0][0] <= start_time:
            initial.update(pending.pop(0)[1])
        fmu.initialize(initial, start_time=start_time,
                       inputs=[] if table is None else table.values_at(start_time, after_event=False))
        all_real = all(fmu.variable(n).type == "Real" for n in names)

        def read() -> list[float | int | bool]:  # one fmi2GetReal when it can, else one call per type
            return fmu.get_reals(refs) if all_real else fmu.get(names)

        finished = 0  # rows recorded
        try:
            result[0] = (start_time, *read())
            finished = 1
            for k in range(n_steps):
                t = start_time + k * step_size
                while pending and pending[0][0] <= t + 1e-9 * step_size:
                    fmu.set(pending.pop(0)[1])
                if table is not None:
                    fmu.set_by_reference(table.values_at(t, after_event=True))
                fmu.step(step_size, at=t)
                result[k + 1] = (start_time + (k + 1) * step_size, *read())
                finished = k + 2
        except FMUError as fault:  # a long run that meets a fault keeps what it finished
            fault.result = result[:finished]
            raise
    return result
