"""The multi-rate policy of the step loop (loop.py runs it): which instance is stepped every how
many base steps, and the `--rate` items of the command line.

An instance may take communication steps of m base steps (m >= 1, an integer). It is stepped only
at the base steps k = 0, m, 2m, ... from t_k over m h (the last one shorter when m does not divide
the number of steps), in its Gauss-Seidel turn of step k: its inputs are set from the bus as it is
then, and its outputs, read after its fmi2DoStep, stay on the bus for the m base steps. In the
other base steps it is neither set, stepped nor read; the other instances' turns are unchanged.

For our ShiftController this is the plain runner bit for bit whenever m h divides its
sample_period: it samples at t0 + j sample_period only, with the inputs set for the step that
contains the sample, and holds every output in between (src/controller/fmu.rs do_step). Each
sample then lies at the start of a rate step, i.e. in the base step whose inputs it was given in
the plain runner too, and its outputs, which the plain runner re-read unchanged in every base
step, are the same on the bus. So it is the **default for our own controller** (m = sample_period
/ h when that is a whole number, else 1). Rates that break this are refused (a continuous model
of ours, a rate whose m h does not divide the controller's sample period); an external or Python
controller is stepped at its own rate only when asked (`rates={"controller": m}`, checked against
its sample_period when it has one): the runner cannot know that a foreign FMU samples the same
way. tests/python/test_runner_fast_path.py checks the bit-identity, and that a misaligned rate
does differ.
"""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger("dct")


def _sample_period(model, inst, parameters):
    """The sample_period of an FMU instance of `model` (the case's value in `parameters`, else the
    modelDescription's start value), None when it has no such parameter or is a Python stand-in
    (model None)."""
    if model is None:
        return None
    v = model.variables.get("sample_period")
    if v is None or v.causality != "parameter" or v.type != "Real":
        return None
    value = parameters.get(f"{inst}.sample_period", v.start)
    return float(value) if value is not None else None


def step_rates(system, models, external, parameters, step, n_steps, rates=None):
    """{instance: m}: every instance's communication step as a multiple m of the base step
    (module docstring). system: the SystemDef; models: {instance: Model} of its FMU instances (a
    Python stand-in has none); external: the instances whose FMU replaces our own. rates=None: our
    own ShiftController at its sample period when that is a whole number of steps, everything
    else at 1; a dict: the rates given (an int >= 1 or "auto" = sample_period / step), everything
    else at 1. Raises ValueError for a rate that would change the results of one of our own FMUs,
    or that the instance cannot take (an m h that does not divide its sample_period, a shorter
    last step for an FMU with canHandleVariableCommunicationStepSize=false)."""
    out = dict.fromkeys(system.instances, 1)

    def own(inst):
        return inst in models and inst not in external

    def whole(x):  # x is a whole number >= 1 up to round-off
        return x >= 1 - 1e-9 and abs(x - round(x)) <= 1e-9 * x

    if rates is None:
        for inst, model in system.instances.items():
            ts = _sample_period(models[inst], inst, parameters) if model == "ShiftController" and own(inst) else None
            if ts is not None and whole(ts / step):
                out[inst] = int(round(ts / step))
        return out
    for inst, m in rates.items():
        if inst not in out:
            raise ValueError(f"rates: no instance '{inst}' in {system.name} (instances: {', '.join(out)})")
        ts = _sample_period(models.get(inst), inst, parameters)
        if m == "auto":
            if ts is None or not whole(ts / step):
                raise ValueError(
                    f"rates: {inst} has no sample_period that is a whole number of steps {step:g} s "
                    f"(sample_period {ts}); give its rate as an integer"
                )
            m = int(round(ts / step))
        if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
            raise ValueError(
                f"rates: the rate of {inst} must be an integer >= 1 (a multiple of the base step) or 'auto', not {m!r}"
            )
        m = int(m)
        if m > 1 and own(inst) and system.instances[inst] != "ShiftController":
            raise ValueError(
                f"rates: {inst} ({system.instances[inst]}) is a continuous-time model; stepping it "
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
        if m > 1 and n_steps % m and inst in models:
            md = models[inst].md
            if not md.coSimulation.canHandleVariableCommunicationStepSize:
                raise ValueError(
                    f"rates: {n_steps} steps are not a multiple of {inst}'s rate {m}, and its FMU cannot "
                    f"take the shorter last step (canHandleVariableCommunicationStepSize=false)"
                )
        out[inst] = m
    return out


def parse_rates(items):
    """['inst=M', ...] (M an integer >= 1 or 'auto') -> {'inst': M}; None when no item is given
    (the runner's default rates)."""
    if not items:
        return None
    out = {}
    for item in items:
        inst, eq, m = item.partition("=")
        m = m.strip()
        if not eq or not inst.strip() or not (m == "auto" or m.isdigit()):
            raise ValueError(f"--rate expects instance=M (M an integer >= 1 or auto), got {item!r}")
        out[inst.strip()] = m if m == "auto" else int(m)
    return out
