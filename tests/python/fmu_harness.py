"""A thin test harness over fmpy's FMU2Slave: typed get/set by variable name, a logger that
records every message the FMU sends (formatted, and the raw format string), and a simple
fixed-step co-simulation loop with inputs given as functions of time (zero-order hold: the
value at the start of each communication step, which is what an FMI master does)."""

from __future__ import annotations

import contextlib
import math
import pathlib
import shutil
import sys
import tempfile
from dataclasses import dataclass

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "fmus"
sys.path.insert(0, str(ROOT / "python"))
from dct.cosim.fmilog import ALLOCATE, FREE, Callbacks  # noqa: E402  (the process-wide logger fmpy's proxy needs)

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


@dataclass
class LogRecord:
    instance: str
    status: int
    category: str
    message: str


class Fmu:
    """An unpacked FMU: model description, name → variable, and a factory for instances."""

    def __init__(self, path: pathlib.Path):
        self.path = pathlib.Path(path)
        self.md = read_model_description(str(self.path))
        self._tmp = tempfile.mkdtemp(prefix=self.md.coSimulation.modelIdentifier + "_")
        self.unzipdir = extract(str(self.path), unzipdir=self._tmp)
        self.variables = {v.name: v for v in self.md.modelVariables}

    def cleanup(self):
        shutil.rmtree(self._tmp, ignore_errors=True)

    def instance(self, name="instance", logging=False, raw_logger=False) -> Instance:
        return Instance(self, name, logging, raw_logger)


class Instance:
    """One FMU2Slave with a recording logger."""

    def __init__(self, fmu: Fmu, name: str, logging: bool, raw_logger: bool):
        self.fmu = fmu
        self.log: list[LogRecord] = []
        self.format_strings: list[bytes] = []
        self.slave = FMU2Slave(
            guid=fmu.md.guid,
            unzipDirectory=fmu.unzipdir,
            modelIdentifier=fmu.md.coSimulation.modelIdentifier,
            instanceName=name,
        )

        def sink(instance, status, category, message):
            self.log.append(LogRecord(instance, status, category, message))

        if raw_logger:
            # No formatting proxy: ctypes hands this logger the format string itself, which
            # must always be "%s" (the message is the variadic argument).
            def raw(env, instance, status, category, message):
                self.format_strings.append(message)
                sink(instance.decode() if instance else "", status, category.decode() if category else "", "")

            self._raw_logger = fmi2CallbackLoggerTYPE(raw)
            self.callbacks = fmi2CallbackFunctions()
            self.callbacks.logger = self._raw_logger
            self.callbacks.allocateMemory = ALLOCATE
            self.callbacks.freeMemory = FREE
            struct = self.callbacks
        else:
            self.callbacks = Callbacks(sink)
            struct = self.callbacks.struct
        self.slave.instantiate(callbacks=struct, loggingOn=logging)
        self.time = 0.0

    # ---- values by name -------------------------------------------------------------------
    def _var(self, name):
        try:
            return self.fmu.variables[name]
        except KeyError:
            raise KeyError(f"{self.fmu.md.modelName} has no variable {name}") from None

    def set(self, **values):
        for name, value in values.items():
            v = self._var(name)
            if v.type == "Real":
                self.slave.setReal([v.valueReference], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                self.slave.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.slave.setBoolean([v.valueReference], [bool(value)])
            else:
                self.slave.setString([v.valueReference], [str(value)])

    def get(self, name):
        v = self._var(name)
        if v.type == "Real":
            return self.slave.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return bool(self.slave.getBoolean([v.valueReference])[0])
        return self.slave.getString([v.valueReference])[0].decode()

    def get_all(self, names):
        return {n: self.get(n) for n in names}

    # ---- lifecycle --------------------------------------------------------------------------
    def initialize(self, start_time=0.0, tolerance=None, stop_time=None, **values):
        self.slave.setupExperiment(tolerance=tolerance, startTime=start_time, stopTime=stop_time)
        self.set(**values)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = start_time
        return self

    def step(self, h):
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time = self.time + h

    def free(self):
        with contextlib.suppress(FMICallException):
            self.slave.terminate()
        self.slave.freeInstance()

    def messages(self, min_status=0):
        return [r.message for r in self.log if r.status >= min_status]


def expect_status(call, status: int):
    """Runs `call`; returns normally if it returned `status` (fmpy raises for > warning)."""
    try:
        call()
    except FMICallException as e:
        assert e.status == status, f"{e.function} returned {STATUS[e.status]}, expected {STATUS[status]}"
        return
    assert status <= 1, f"call succeeded, expected {STATUS[status]}"


def run(instance: Instance, stop_time: float, h: float, inputs=None, record=()):
    """Fixed-step loop from the instance's current time: before each step the inputs are set to
    inputs[name](t) at the step's start (ZOH). Returns {name: [values]} with 'time' sampled at
    every communication point, the initial one included."""
    inputs = inputs or {}
    out = {"time": [instance.time]}
    for name in record:
        out[name] = [instance.get(name)]
    n = int(round((stop_time - instance.time) / h))
    t0 = instance.time
    for k in range(n):
        t = t0 + k * h
        for name, f in inputs.items():
            instance.set(**{name: f(t)})
        instance.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        instance.time = t0 + (k + 1) * h
        out["time"].append(instance.time)
        for name in record:
            out[name].append(instance.get(name))
    return out


def ramp(t, t_start, duration, v0, v1):
    """Linear ramp from v0 to v1 over [t_start, t_start + duration], constant outside."""
    if t <= t_start:
        return v0
    if t >= t_start + duration:
        return v1
    return v0 + (v1 - v0) * (t - t_start) / duration


def isfinite_all(values):
    return all(math.isfinite(x) for x in values)
