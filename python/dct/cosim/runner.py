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

Multi-rate (`rates`): an instance may take communication steps of m base steps, stepped only at
the base steps k = 0, m, 2m, ... in its Gauss-Seidel turn, its outputs held on the bus in between.
The default steps our own ShiftController once per sample period, bit-identical to the plain
runner; rates that would change the results of our own FMUs are refused (the policy and why it is
exact: rates.py).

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

Code: the master is split by phase. instances.py: one FMU file (Model) and one instance
(FmuInstance, its step plan); wiring.py: the buses and the connections; rates.py: the multi-rate
policy; loop.py: the initialization passes and the step loop (steploop.py: the loop generated for
the run); recording.py: the Result and its columns; values.py: values as users give them
(enumeration items, --set). This module: the Runner (its FMUs, run() as those phases in order),
ReusingRunner and simulate_case.
"""

from __future__ import annotations

import logging
import math
import pathlib

from ..system.definition import CASES, SYSTEMS, Case, SystemDef, case_parameters, did_you_mean, fmu_path
from .instances import FmuInstance, Model, PooledFmuInstance, SimulationError
from .loop import initialize, run_step_loop, whole_steps
from .rates import step_rates
from .recording import Result, parameter_values, recorded, result_table
from .values import external_value
from .wiring import wire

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
    sweep worker's cache, dct/sweep/fmustore.py).
    models: {key: Model} of the FMU files loaded (an external FMU apart from our own);
    instance_models: {instance: Model} of the instances that are FMUs (not the Python stand-ins)."""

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
        self.instance_models = {}
        try:
            for inst, model in self.system.instances.items():
                if inst in self.components:
                    continue
                key = f"{inst}@external" if inst in self.external else model
                if inst in self.external and not pathlib.Path(self.external[inst]).is_file():
                    raise FileNotFoundError(f"{inst}: the external FMU {self.external[inst]} does not exist")
                if key not in self.models:
                    own = files[model] if files and model in files else fmu_path(model, fmu_dir)
                    self.models[key] = Model(self.external.get(inst, own), extract_dir)
                self.instance_models[inst] = self.models[key]
        except Exception:
            self.close()
            raise

    def close(self):
        for m in self.models.values():
            m.cleanup()
        self.models = {}
        self.instance_models = {}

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
            model = self.instance_models[inst]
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
                    out[inst] = FmuInstance(inst, self.instance_models[inst], self.logging_on)
        except Exception:
            for i in out.values():
                i.free()
            raise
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
        rates: {instance: m} (rates.step_rates; None = the default: our own controller at its
        sample period); skip_unchanged: leave out fmi2Set* calls that would set the values already
        set (module docstring). Both leave the results bit-identical to rates={},
        skip_unchanged=False.
        Result.info gets the rates used, skip_unchanged and set_calls (fmi2Set* calls of the step
        loop per instance). outputs: the `instance.variable` columns to record (None: every output);
        an instance's outputs of one kind (Real, Integer, Boolean) that are neither recorded nor
        connected are then not read in the step loop (one fmi2Get* fewer per step), which changes
        no recorded value."""
        parameters = dict(parameters or {})
        n_steps = whole_steps(start_time, stop_time, step)
        rates = step_rates(self.system, self.instance_models, self.external, parameters, step, n_steps, rates)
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
        its plain Integers translated (values.external_value)."""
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
                value = external_value(self.system.instances[inst], model.variables[var], var, value)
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
    """Runs a case of CASES (dct/system/definition.py); overrides ({'inst.var': value}) win over
    the case's parameters. controller: path of an external controller FMU replacing
    ShiftController.fmu (Runner); rates, skip_unchanged, outputs: Runner.run."""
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
    (the sweep workers keep one per system in a module-level cache, dct/sweep/task.py)."""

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
                pooled = self._pool[inst] = PooledFmuInstance(inst, self.instance_models[inst], self.logging_on)
                self.instances_created += 1
            out[inst] = pooled
        return out

    def close(self):
        for pooled in self._pool.values():
            pooled.release()
        self._pool = {}
        super().close()
