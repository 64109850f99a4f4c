"""Fixed-step co-simulation master for the DualClutchTransmission systems, on fmpy's FMU2Slave.

Scheme: **Gauss-Seidel** (sequential) at a fixed communication step h (default 1e-4 s), in the
order of the system definition:

    controller -> clutch1_hydraulics -> clutch2_hydraulics -> powertrain

Each instance, when its turn comes in the step [t, t+h], is given the freshest outputs of the
instances it reads: the controller reads the powertrain/hydraulics outputs at t; the hydraulics
read the controller's currents the controller has just produced for this step; the powertrain
reads the clamp forces the hydraulics have just produced at t+h. Why this order: it follows the
forward signal path (command -> actuator -> plant), so the only one-step delay sits in the
feedback path (plant -> controller), where it acts as a sensor delay of h = 0.1 ms, ten times
shorter than the controller's 1 ms sample period, i.e. the controller sees what a real TCU sees.
In the reverse order the commands would reach the plant one step late on *every* link (two steps
for controller -> hydraulics -> powertrain), and the powertrain's direct feedthrough of the clamp
forces to the clutch torques (ModelStructure) would see stale forces. The hydraulics outputs are
states (no feedthrough), so the graph is acyclic through states and no iteration is needed inside
a step.

Initialization: setupExperiment, parameters set (instantiated mode), enterInitializationMode,
then outputs are copied to the connected inputs in passes until nothing changes (a few passes:
the graph is acyclic through states), exitInitializationMode, and the outputs once more to the
inputs before the first step. The hydraulics start at the steady state of the currents the
controller outputs at initialization (their `initial_state = steady`).

Multi-rate (`rates`, Runner.step_rates): an instance may take communication steps of m base steps
(m >= 1, an integer). It is stepped only at the base steps k = 0, m, 2m, ... from t_k over m h (the
last one shorter when m does not divide the number of steps), in its Gauss-Seidel turn of step k:
its inputs are set from the bus as it is then, and its outputs, read after its fmi2DoStep, stay on
the bus for the m base steps. In the other base steps it is neither set, stepped nor read; the
other instances' turns are unchanged. For our ShiftController this is the plain runner bit for bit
whenever m h divides its sample_period: it samples at t0 + j sample_period only, with the inputs
set for the step that contains the sample, and holds every output in between
(src/controller/fmu.rs do_step). Each sample then lies at the start of a rate step, i.e. in the
base step whose inputs it was given in the plain runner too, and its outputs, which the plain
runner re-read unchanged in every base step, are the same on the bus. So it is the **default for
our own controller** (m = sample_period / h when that is a whole number, else 1). Rates that break
this are refused (a continuous model of ours, a rate whose m h does not divide the controller's
sample period); an external or Python controller is stepped at its own rate only when asked
(`rates={"controller": m}`, checked against its sample_period when it has one): the runner cannot
know that a foreign FMU samples the same way. tests/python/test_runner_fast_path.py checks the
bit-identity, and that a misaligned rate does differ.

Skipped sets (`skip_unchanged`, default on): an fmi2Set* is left out when every value it would set
is bitwise the value last set on that instance for those references (Reals compared as their bit
patterns, so -0.0 and NaN payloads count as changes). Exact for any FMI-conforming FMU: an input
keeps its value until it is set (FMI 2.0 section 4.2.4). The hydraulics' only input, the solenoid
current, changes only when the controller takes a sample.

Per-step loop: all value references, buffers and bound functions are precomputed per instance
(FmuInstance.step_plan) and the loop is generated for the run as straight-line code, one local
variable per buffer and function, every call argument a ready-made ctypes argument object
(steploop.py, why: its docstring). All Real outputs of all instances live in one contiguous
buffer (the "bus"), all Integer/Boolean outputs in another, both in one allocation; each fmi2Get*
writes straight into its slice, a single input is passed to its fmi2Set* as a pointer into the
bus, several are gathered into a small buffer (one struct unpack), and a result row is one copy of
the allocation holding both buses. Any FMU status above fmi2Warning stops the run with
a SimulationError naming the instance, the call, the time and the FMU's last log messages.

Code: the master is split by phase. fmu_instance.py: one FMU file (Model) and one instance
(FmuInstance, its step plan); wiring.py: the buses and the connections; run_loop.py: the
initialization passes and the generated step loop (steploop.py); recording.py: the Result and its
columns; values.py: values as users give them (enumeration items, --set, --rate). This module:
the Runner (its FMUs, the rates, run() as those phases in order), ReusingRunner and
simulate_case. Every name these modules had here is still importable from dct.runner.
"""

from __future__ import annotations

import logging
import math
import pathlib

import numpy as np

from .fmu_instance import INT_TYPES, STATUS, FmuInstance, Model, SimulationError, _PooledFmuInstance, output_variables
from .recording import Result, parameter_values, recorded, result_table
from .run_loop import initialize, run_step_loop, whole_steps
from .system import CASES, SYSTEMS, Case, SystemDef, case_parameters, did_you_mean, fmu_path
from .values import _external_value, enum_value, parse_bool, parse_rates, parse_set
from .wiring import wire

__all__ = [
    "INT_TYPES",
    "STATUS",
    "FmuInstance",
    "Model",
    "Result",
    "ReusingRunner",
    "Runner",
    "SimulationError",
    "enum_value",
    "output_variables",
    "parse_bool",
    "parse_rates",
    "parse_set",
    "simulate_case",
]

# Private helpers that lived here before the split, still reachable as dct.runner.<name>.
from .fmu_instance import _raw  # noqa: F401
from .values import _OWN_ENUMS  # noqa: F401

log = logging.getLogger("dct")


class Runner:
    """Loads the FMUs of a system once; run() may be called repeatedly (new instances each run).

    components: optional {instance: object} replacing FMU instances (e.g. a Python stand-in
    controller with the same interface as FmuInstance).
    fmus: optional {instance: path} replacing the FMU file of an instance by another FMU with the
    same connected variables (docs/CONTROLLER_CONTRACT.md); `controller=path` is short for
    fmus={"controller": path}. Parameters the replacement lacks are skipped with a warning (and
    listed in Result.info["skipped_parameters"]); enumeration item names given for a plain Integer
    of the replacement are translated with the enumeration of our own modelDescription/<Model>.xml.
    extract_dir: where the FMUs are extracted and left (Model); default temporary folders that
    close() removes (or garbage collection, or interpreter exit, for a Runner never closed).
    files: optional {modelIdentifier: path} of our own FMUs in place of fmu_dir/<model>.fmu (a
    sweep worker's cache, dct/fmustore.py)."""

    def __init__(
        self,
        system: SystemDef | str = "hydraulic",
        fmu_dir=None,
        components=None,
        logging_on=False,
        fmus=None,
        controller=None,
        extract_dir=None,
        files=None,
    ):
        self.system = SYSTEMS[system] if isinstance(system, str) else system
        self.components = components or {}
        self.logging_on = logging_on
        self.external = dict(fmus or {})
        if controller is not None:
            self.external["controller"] = controller
        for inst in self.external:
            if inst not in self.system.instances:
                raise ValueError(
                    f"no instance '{inst}' in {self.system.name} (instances: {', '.join(self.system.instances)})"
                )
        self.models = {}
        self._model_key = {}
        try:
            for inst, model in self.system.instances.items():
                if inst in self.components:
                    continue
                key = f"{inst}@external" if inst in self.external else model
                self._model_key[inst] = key
                if inst in self.external and not pathlib.Path(self.external[inst]).is_file():
                    raise FileNotFoundError(f"{inst}: the external FMU {self.external[inst]} does not exist")
                if key not in self.models:
                    own = files[model] if files and model in files else fmu_path(model, fmu_dir)
                    self.models[key] = Model(self.external.get(inst, own), extract_dir)
        except Exception:
            self.close()
            raise

    def close(self):
        for m in self.models.values():
            m.cleanup()
        self.models = {}

    def check_parameters(self, names):
        """Raises ValueError naming the first `instance.variable` of `names` that this system
        cannot set: an unknown instance, or a variable that is not a parameter or input of our own
        FMU (an external FMU's missing parameters are skipped at run time instead, with a
        warning), with the nearest valid name."""
        for key in names:
            inst, _, var = key.partition(".")
            if inst not in self.system.instances:
                raise ValueError(
                    f"'{key}': no instance '{inst}' in {self.system.name} (instances: "
                    f"{', '.join(self.system.instances)}){did_you_mean(inst, self.system.instances)}"
                )
            if inst in self.external or inst in self.components:
                continue
            model = self.models[self._model_key[inst]]
            settable = [v.name for v in model.md.modelVariables if v.causality in ("parameter", "input")]
            if var not in settable:
                raise ValueError(
                    f"'{key}': {inst} ({model.identifier}) has no parameter or input '{var}'"
                    f"{did_you_mean(var, settable)}"
                )

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _instances(self):
        out = {}
        try:
            for inst, _model in self.system.instances.items():
                if inst in self.components:
                    out[inst] = self.components[inst].new_instance(inst)
                else:
                    out[inst] = FmuInstance(inst, self.models[self._model_key[inst]], self.logging_on)
        except Exception:
            for i in out.values():
                i.free()
            raise
        return out

    def _sample_period(self, inst, parameters):
        """The sample_period of an FMU instance (the case's value or the modelDescription's start
        value), None when it has no such parameter (or is a Python stand-in)."""
        if inst in self.components:
            return None
        v = self.models[self._model_key[inst]].variables.get("sample_period")
        if v is None or v.causality != "parameter" or v.type != "Real":
            return None
        value = parameters.get(f"{inst}.sample_period", v.start)
        return float(value) if value is not None else None

    def step_rates(self, parameters, step, n_steps, rates=None):
        """{instance: m}: every instance's communication step as a multiple m of the base step
        (module docstring, "Multi-rate"). rates=None: our own ShiftController at its sample period
        when that is a whole number of steps, everything else at 1; a dict: the rates given (an
        int >= 1 or "auto" = sample_period / step), everything else at 1. Raises ValueError for a
        rate that would change the results of one of our own FMUs, or that the instance cannot
        take (an m h that does not divide its sample_period, a shorter last step for an FMU with
        canHandleVariableCommunicationStepSize=false)."""
        out = dict.fromkeys(self.system.instances, 1)

        def own(inst):
            return inst not in self.components and inst not in self.external

        def whole(x):  # x is a whole number >= 1 up to round-off
            return x >= 1 - 1e-9 and abs(x - round(x)) <= 1e-9 * x

        if rates is None:
            for inst, model in self.system.instances.items():
                ts = self._sample_period(inst, parameters) if model == "ShiftController" and own(inst) else None
                if ts is not None and whole(ts / step):
                    out[inst] = int(round(ts / step))
            return out
        for inst, m in rates.items():
            if inst not in out:
                raise ValueError(f"rates: no instance '{inst}' in {self.system.name} (instances: {', '.join(out)})")
            ts = self._sample_period(inst, parameters)
            if m == "auto":
                if ts is None or not whole(ts / step):
                    raise ValueError(
                        f"rates: {inst} has no sample_period that is a whole number of steps {step:g} s "
                        f"(sample_period {ts}); give its rate as an integer"
                    )
                m = int(round(ts / step))
            if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
                raise ValueError(
                    f"rates: the rate of {inst} must be an integer >= 1 (a multiple of the base step) "
                    f"or 'auto', not {m!r}"
                )
            m = int(m)
            if m > 1 and own(inst) and self.system.instances[inst] != "ShiftController":
                raise ValueError(
                    f"rates: {inst} ({self.system.instances[inst]}) is a continuous-time model; stepping it "
                    f"every {m} steps would change its results. Only a sampled instance (the controller) "
                    f"may take a rate > 1"
                )
            if m > 1 and ts is not None and not whole(ts / (m * step)):
                raise ValueError(
                    f"rates: {inst} at rate {m} takes steps of {m * step:g} s, which do not divide its "
                    f"sample_period {ts:g} s: a sample inside a step would see inputs up to {m - 1} base "
                    f"steps old. Use a rate that divides sample_period / step = {ts / step:g}"
                )
            if m > 1 and ts is None:
                log.info(
                    "%s: stepped every %d base steps at the user's request (no sample_period to check it against)",
                    inst,
                    m,
                )
            if m > 1 and n_steps % m and inst not in self.components:
                md = self.models[self._model_key[inst]].md
                if not md.coSimulation.canHandleVariableCommunicationStepSize:
                    raise ValueError(
                        f"rates: {n_steps} steps are not a multiple of {inst}'s rate {m}, and its FMU cannot "
                        f"take the shorter last step (canHandleVariableCommunicationStepSize=false)"
                    )
            out[inst] = m
        return out

    def run(
        self,
        parameters=None,
        stop_time=3.0,
        step=1e-4,
        start_time=0.0,
        progress=False,
        rates=None,
        skip_unchanged=True,
        outputs=None,
    ):
        """Simulates from start_time to stop_time at the base communication step `step`.
        rates: {instance: m} (step_rates; None = the default: our own controller at its sample
        period); skip_unchanged: leave out fmi2Set* calls that would set the values already set
        (module docstring). Both leave the results bit-identical to rates={}, skip_unchanged=False.
        Result.info gets the rates used, skip_unchanged and set_calls (fmi2Set* calls of the step
        loop per instance). outputs: the `instance.variable` columns to record (None: every output);
        an instance's outputs of one kind (Real, Integer, Boolean) that are neither recorded nor
        connected are then not read in the step loop (one fmi2Get* fewer per step), which changes
        no recorded value."""
        parameters = dict(parameters or {})
        parameters = dict(parameters or {})
        n_steps = whole_steps(start_time, stop_time, step)
        rates = self.step_rates(parameters, step, n_steps, rates)
        insts = self._instances()
        order = list(insts.values())
        try:
            buses = wire(order, insts, self.system.connections)
            columns, output_kinds = recorded(self.system, order, buses.names, outputs)
            per_inst, skipped = self._parameters_by_instance(parameters, insts)
            initialize(order, per_inst, buses, start_time, stop_time)
            skip = bool(skip_unchanged)
            records, set_calls, wall = run_step_loop(order, rates, step, output_kinds, buses, skip, start_time, n_steps)
            data, names = result_table(records, buses, n_steps, start_time, step), buses.names
            del records
            if columns is not None:
                data, names = data[:, columns], [names[j] for j in columns]
            info = dict(
                system=self.system.name,
                actuation=self.system.actuation,
                step=step,
                rates=rates,
                skip_unchanged=skip,
                set_calls={inst.name: set_calls.get(inst.name, 0) for inst in order},
                start_time=start_time,
                stop_time=stop_time,
                wall_time=wall,
                real_time_factor=(stop_time - start_time) / wall if wall > 0 else math.inf,
                parameters=parameter_values(order),
                overrides=parameters,
                skipped_parameters=skipped,
                external={k: str(v) for k, v in self.external.items()},
            )
            for inst in order:
                inst.terminate()
            return Result(names, data, info)
        finally:
            for inst in order:
                inst.free()

    def _parameters_by_instance(self, parameters, insts):
        """({instance: {variable: value}}, [skipped keys]) from {'instance.variable': value}. An
        external FMU's missing variables are skipped with a warning, enumeration item names for
        its plain Integers translated (values._external_value)."""
        per_inst = {name: {} for name in insts}
        skipped = []
        for key, value in parameters.items():
            inst, _, var = key.partition(".")
            if inst not in per_inst or not var:
                raise SimulationError(inst, f"unknown instance in parameter '{key}' (instances: {', '.join(per_inst)})")
            if inst in self.external:
                model = insts[inst].model
                if var not in model.variables:
                    log.warning(
                        "%s: the external FMU %s has no variable '%s'; parameter %s = %r skipped",
                        inst,
                        model.path.name,
                        var,
                        key,
                        value,
                    )
                    skipped.append(key)
                    continue
                value = _external_value(self.system.instances[inst], model.variables[var], var, value)
            per_inst[inst][var] = value
        return per_inst, skipped


def simulate_case(
    case: Case | str,
    overrides=None,
    stop_time=3.0,
    step=1e-4,
    fmu_dir=None,
    components=None,
    runner=None,
    controller=None,
    rates=None,
    skip_unchanged=True,
    outputs=None,
):
    """Runs a case of system.CASES; overrides ({'inst.var': value}) win over the case's parameters.
    controller: path of an external controller FMU replacing ShiftController.fmu (Runner);
    rates, skip_unchanged, outputs: Runner.run."""
    case = CASES[case] if isinstance(case, str) else case
    params = case_parameters(case)
    params.update(overrides or {})
    if components:  # a Python stand-in takes no FMU parameters
        for inst in components:
            params = {k: v for k, v in params.items() if not k.startswith(inst + ".")}
    own = runner is None
    runner = runner or Runner(case.system, fmu_dir=fmu_dir, components=components, controller=controller)
    try:
        res = runner.run(
            params, stop_time=stop_time, step=step, rates=rates, skip_unchanged=skip_unchanged, outputs=outputs
        )
    finally:
        if own:
            runner.close()
    res.info["case"] = case.name
    return res


class ReusingRunner(Runner):
    """A Runner that creates its FMU instances once and re-runs them after fmi2Reset (fmpy unloads
    the shared library at fmi2FreeInstance, so a fresh instance per run reloads it). Each run sets
    its own parameters on top of the start values fmi2Reset restored, so a run does not depend on
    the runs before it: tests/python/test_sweep.py checks, bit for bit, that run B after run A
    equals run B on fresh instances. Not thread-safe: one ReusingRunner per process or thread
    (the sweep workers keep one per system in a module-level cache, dct/sweep.py)."""

    def __init__(self, *args, **kwargs):
        self._pool = {}
        self.instances_created = 0
        super().__init__(*args, **kwargs)

    def _instances(self):
        out = {}
        for inst in self.system.instances:
            if inst in self.components:  # Python stand-ins are cheap: a new one each run
                out[inst] = self.components[inst].new_instance(inst)
                continue
            pooled = self._pool.get(inst)
            if pooled is None or pooled.broken:
                if pooled is not None:
                    pooled.release()
                pooled = self._pool[inst] = _PooledFmuInstance(
                    inst, self.models[self._model_key[inst]], self.logging_on
                )
                self.instances_created += 1
            out[inst] = pooled
        return out

    def close(self):
        for pooled in self._pool.values():
            pooled.release()
        self._pool = {}
        super().close()
