"""The phases of Runner.run after the wiring (runner.py docstring): the initialization passes,
then the generated step loop (steploop.py) over the instances' step plans at the rates of
rates.py, in segments between the changes of a step size (a last step shorter than an instance's
rate)."""

from __future__ import annotations

import math
import time as _time
from ctypes import c_double

import numpy as np

from .instances import SimulationError
from .steploop import Stepped, common_names, compile_loop
from .wiring import Buses, assign_writers

#: Gauss-Seidel passes at initialization before it counts as not converging.
INIT_PASSES = 10


def whole_steps(start_time, stop_time, step) -> int:
    """The number of base steps from start_time to stop_time; ValueError when that is not a whole
    number."""
    n_steps = int(round((stop_time - start_time) / step))
    if n_steps < 1 or not math.isclose(n_steps * step, stop_time - start_time, rel_tol=1e-9, abs_tol=1e-12):
        raise ValueError(f"the stop time {stop_time} is not a whole number of steps {step} from {start_time}")
    return n_steps


def initialize(order, per_inst, buses: Buses, start_time, stop_time):
    """setupExperiment, the parameters (per_inst: {instance: {variable: value}}),
    enterInitializationMode, the outputs passed to the inputs until nothing changes,
    exitInitializationMode, and the outputs once more (runner.py docstring, "Initialization")."""
    for inst in order:
        inst.setup(start_time, stop_time)
    for inst in order:
        for var, value in per_inst[inst.name].items():
            inst.set_value(var, value)
    for inst in order:
        inst.enter_init()
    # Outputs at the start values of the inputs first, then Gauss-Seidel passes in the
    # step order (each instance reads the freshest outputs) until nothing changes.
    for inst in order:
        inst.get_outputs(start_time)
    rnp, inp = buses.rnp, buses.inp
    prev = None
    for _ in range(INIT_PASSES):
        for inst in order:
            inst.set_inputs(rnp, inp, start_time)
            inst.get_outputs(start_time)
        cur = (rnp.copy(), inp.copy())
        if prev is not None and np.array_equal(prev[0], cur[0], equal_nan=True) and np.array_equal(prev[1], cur[1]):
            break
        prev = cur
    else:
        raise SimulationError("system", "initialization did not converge in 10 passes (algebraic loop?)")
    for inst in order:
        inst.exit_init()
    for inst in order:
        inst.get_outputs(start_time)


def step_plans(order, rates, step, output_kinds) -> list:
    """Each instance in the generated loop: an FMU's FmuInstance.step_plan, a Python stand-in as a
    plain steploop.Stepped."""
    return [
        inst.step_plan(rates[inst.name], step, output_kinds[inst.name])
        if inst.kind == "fmu"
        else Stepped(inst, rates[inst.name], c_double(rates[inst.name] * step))
        for inst in order
    ]


def segments(stepped, n_steps, step) -> list:
    """[(k, [(h argument, new step size)]), ..., (n_steps, [])]: the base steps k at which an
    instance's step size changes, and the run's end. The last step of an instance whose rate does
    not divide n_steps is shorter: its step size changes at k_last (run_steps runs in segments
    between such changes)."""
    changes = {}
    for s in stepped:
        if n_steps % s.rate:
            changes.setdefault(n_steps - n_steps % s.rate, []).append((s.h, (n_steps % s.rate) * step))
    return [*sorted(changes.items()), (n_steps, [])]


def run_step_loop(order, rates, step, output_kinds, buses: Buses, skip, start_time, n_steps):
    """Generates the step loop and runs it; returns (records, set_calls, wall): records row k
    holds the buses after step k, set_calls the fmi2Set* calls per instance, wall the loop's wall
    time [s]."""
    records = (type(buses.buffer) * (n_steps + 1))()  # row k: the buses after step k
    records[0] = buses.buffer
    stepped = step_plans(order, rates, step, output_kinds)
    period = math.lcm(*rates.values())
    assign_writers(stepped, order, buses)
    segs = segments(stepped, n_steps, step)
    run_steps = compile_loop(
        stepped, skip, period, common_names(start_time, step, buses.buffer, buses.rbus, buses.ibus, records)
    )
    wall = _time.perf_counter()
    set_calls = run_steps(segs)
    wall = _time.perf_counter() - wall
    return records, set_calls, wall
