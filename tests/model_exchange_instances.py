"""Model Exchange instances driven by hand through fmpy, and the Co-Simulation trajectory a Model Exchange
integration is measured against: for tests/fmi/test_model_exchange.py, which integrates them or checks their
rules, and tests/interchange/test_omsimulator_interfaces.py, which couples two of them into one ODE."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from ctypes import POINTER, c_double

import fmpy
import numpy as np
from fmpy.fmi2 import FMU2Model

from vesselfmu.runner import unpack


def pointer(a: np.ndarray) -> POINTER(c_double):
    return a.ctypes.data_as(POINTER(c_double))


@contextmanager
def continuous_time(fmu, inputs: dict[str, float] | None = None) -> Iterator[tuple[FMU2Model, object]]:
    """A Model Exchange instance of the FMU in continuous-time mode at t = 0, its inputs set."""
    directory, md = unpack(fmu)
    model = FMU2Model(guid=md.guid, unzipDirectory=directory, modelIdentifier=md.modelExchange.modelIdentifier,
                      instanceName="model-exchange")
    model.instantiate()
    by_name = {v.name: v for v in md.modelVariables}
    model.setupExperiment(startTime=0.0)
    model.enterInitializationMode()
    for name, value in (inputs or {}).items():
        model.setReal([by_name[name].valueReference], [value])
    model.exitInitializationMode()
    while model.newDiscreteStates()[0]:
        pass
    model.enterContinuousTimeMode()
    try:
        yield model, md
    finally:
        model.terminate()
        model.freeInstance()


def states(model: FMU2Model, n: int) -> np.ndarray:
    x = np.zeros(n)
    model.getContinuousStates(pointer(x), n)
    return x


def derivatives(model: FMU2Model, n: int) -> np.ndarray:
    dx = np.zeros(n)
    model.getDerivatives(pointer(dx), n)
    return dx


def state_names(md) -> list[str]:
    return [d.variable.derivative.name for d in md.derivatives]


def scaled_error(result: np.ndarray, reference: np.ndarray, names: list[str]) -> dict[str, float]:
    """Each state's largest deviation from the reference, relative to its scale: its largest magnitude, or its
    nominal value (1, which CVODE's absolute tolerance is relative to) where that is larger."""
    return {n: float(np.max(np.abs(result[n] - reference[n])) / max(np.max(np.abs(reference[n])), 1.0))
            for n in names}


REFERENCE_MAX_STEP = 1e-3  # s: the Co-Simulation's RK4 substeps, fine enough to be a reference at 1e-6


def cosimulation(fmu, md, stop: float, step: float, schedule) -> np.ndarray:
    """The Co-Simulation trajectory of the states, RK4 at REFERENCE_MAX_STEP."""
    return fmpy.simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=stop, output_interval=step,
                             input=schedule, output=state_names(md), start_values={"max_step": REFERENCE_MAX_STEP})
