"""The FMI behaviour a master relies on, for every FMU (parametrized over `model`, see
conftest.py): determinism, independent instances, rollback with get/set FMU state, a serialized
state continued in a fresh instance, rejected corrupt state bytes, reset, direct feedthrough as
ModelStructure declares it, illegal calls and bad values rejected with a message, the fixed "%s"
logger format, and the last successful time. Each FMU is driven by its scenario (scenarios.py);
the variables of the bad-value cases are derived from its model description."""

from __future__ import annotations

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime

from fmu_harness import Fmu, expect_status, run
from scenarios import scenario_for

ERROR = 3
H = 1e-3


@pytest.fixture(scope="module")
def fmu_cache():
    cache = {}
    yield cache
    for f in cache.values():
        f.cleanup()


@pytest.fixture
def fmu(model, fmu_path, fmu_cache):
    if model not in fmu_cache:
        fmu_cache[model] = Fmu(fmu_path)
    return fmu_cache[model]


@pytest.fixture
def scenario(model, fmu):
    return scenario_for(model, fmu.md)


def trajectory(fmu, sc, name="traj"):
    inst = fmu.instance(name)
    inst.initialize()
    r = run(inst, sc.stop, H, sc.inputs(inst), record=sc.observed)
    inst.free()
    return r


def _steps(t0, t1):
    return int(round((t1 - t0) / H))


# ------------------------------------------------------------------------------------------
# Variables for the bad-value cases, from the model description
# ------------------------------------------------------------------------------------------


def _num(s):
    return None if s is None else float(s)


def variables(md, causality, types=None, variability=None):
    return [
        v
        for v in md.modelVariables
        if v.causality == causality
        and (types is None or v.type in types)
        and (variability is None or v.variability == variability)
    ]


def other_value(v):
    """A value of `v` inside its range, different from its start value."""
    if v.type == "Boolean":
        return v.start != "true"
    if v.type == "Enumeration":
        items = [int(i.value) for i in v.declaredType.items]
        return next(i for i in items if i != int(v.start))
    if v.type == "String":
        return "x.csv"
    start = _num(v.start) or 0.0
    lo, hi = _num(v.min), _num(v.max)
    value = start * 1.1 + (1 if v.type == "Integer" else 0.1) if start else 1.0
    if hi is not None and value > hi:
        value = (start + hi) / 2 if v.type == "Real" else hi
    if lo is not None and value < lo:
        value = lo
    return int(value) if v.type == "Integer" else value


def bad_value_cases(inst, md):
    """(call, text the error message must contain) for every bad value the model description
    lets us derive."""
    s = inst.slave
    inputs = variables(md, "input", ("Real",))
    bounded = next(v for v in inputs if v.min is not None and v.max is not None)  # every model here has one
    vr = lambda v: [v.valueReference]  # noqa: E731
    cases = [
        (lambda: s.setReal(vr(bounded), [float("nan")]), bounded.name),
        (lambda: s.setReal(vr(bounded), [float("inf")]), bounded.name),
        (lambda: s.setReal(vr(bounded), [float(bounded.max) + 0.5 * (1.0 + abs(float(bounded.max)))]), bounded.name),
    ]
    for v in inputs:
        if v.min is not None:
            cases.append((lambda v=v: s.setReal(vr(v), [float(v.min) - 1.0]), v.name))
    out = next(u.variable for u in md.outputs if u.variable.type == "Real")
    cases.append((lambda: s.setReal(vr(out), [100.0]), out.name))
    # fixed parameters may not be set after initialization, of every type the model has
    setters = {"Real": s.setReal, "Integer": s.setInteger, "Enumeration": s.setInteger, "String": s.setString}
    seen = set()
    for v in variables(md, "parameter", variability="fixed"):
        kind = "Integer" if v.type == "Enumeration" else v.type
        if kind in seen or v.type not in setters:
            continue
        seen.add(kind)
        cases.append((lambda v=v: setters[v.type](vr(v), [other_value(v)]), v.name))
    used = {v.valueReference for v in md.modelVariables}
    unknown = next(n for n in (9999, 99999, 999999) if n not in used)
    cases += [
        (lambda: s.setReal([unknown], [1.0]), str(unknown)),
        (lambda: s.getInteger(vr(inputs[0])), inputs[0].name),  # wrong type
        (lambda: s.doStep(0.0, 0.0), "fmi2DoStep"),
        (lambda: s.doStep(0.0, -1e-3), "fmi2DoStep"),
        (lambda: s.doStep(0.5, 1e-3), "fmi2DoStep"),  # not the current time
        (lambda: s.doStep(0.0, 2.0), "fmi2DoStep"),  # past the stop time
        (s.enterInitializationMode, "fmi2EnterInitializationMode"),
    ]
    return cases, bounded


# ------------------------------------------------------------------------------------------
# Tests
# ------------------------------------------------------------------------------------------


def test_deterministic(fmu, scenario):
    assert trajectory(fmu, scenario) == trajectory(fmu, scenario)


def test_two_instances_are_independent(fmu, scenario):
    alone = trajectory(fmu, scenario)
    a, b = fmu.instance("a"), fmu.instance("b")
    a.initialize()
    b.initialize(**scenario.other_start)
    inputs = scenario.inputs(a)
    out = {n: [a.get(n)] for n in scenario.observed}
    other = {n: [b.get(n)] for n in scenario.observed}
    for k in range(_steps(0.0, scenario.stop)):
        t = k * H
        for name, f in inputs.items():
            a.set(**{name: f(t)})
        for name, f in scenario.other_inputs.items():
            b.set(**{name: f(t)})
        a.slave.doStep(t, H)
        b.slave.doStep(t, H)
        for n in scenario.observed:
            out[n].append(a.get(n))
            other[n].append(b.get(n))
    b.free()
    a.free()
    for n in scenario.observed:
        assert out[n] == alone[n], n
    if scenario.other_start or scenario.other_inputs:
        assert other != {n: alone[n] for n in scenario.observed}, "the second instance did not run differently"


def test_rollback_with_get_set_fmu_state(fmu, scenario):
    inst = fmu.instance("rollback")
    inst.initialize()
    inputs = scenario.inputs(inst)
    run(inst, scenario.rollback_at, H, inputs)
    state = inst.slave.getFMUstate()
    first = run(inst, scenario.stop, H, inputs, record=scenario.observed)
    inst.slave.setFMUstate(state)
    inst.time = scenario.rollback_at
    again = run(inst, scenario.stop, H, inputs, record=scenario.observed)
    assert first == again
    for n in scenario.crossed:
        assert first[n][-1] != first[n][0], f"{n} does not change after the checkpoint"
    inst.slave.freeFMUstate(state)
    inst.free()


def test_serialized_state_continues_in_a_fresh_instance(fmu, scenario):
    inst = fmu.instance("source")
    inst.initialize()
    inputs = scenario.inputs(inst)
    run(inst, scenario.serialize_at, H, inputs)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    reference = run(inst, scenario.stop, H, inputs, record=scenario.observed)
    inst.free()

    fresh = fmu.instance("target")
    fresh.slave.setupExperiment(startTime=0.0)
    fresh.slave.enterInitializationMode()
    fresh.slave.exitInitializationMode()
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    fresh.slave.freeFMUstate(restored)
    fresh.time = scenario.serialize_at
    continued = run(fresh, scenario.stop, H, inputs, record=scenario.observed)
    fresh.free()
    assert continued == reference
    for n in scenario.crossed:
        assert reference[n][-1] != reference[n][0], f"{n} does not change after the checkpoint"


@pytest.mark.parametrize("corrupt", ["truncate", "flip", "empty_tail", "garbage"])
def test_corrupt_state_bytes_are_rejected(fmu, corrupt):
    inst = fmu.instance("corrupt")
    inst.initialize()
    inst.step(H)
    state = inst.slave.getFMUstate()
    blob = bytearray(inst.slave.serializeFMUstate(state))
    if corrupt == "truncate":
        blob = blob[: len(blob) // 2]
    elif corrupt == "flip":
        blob[len(blob) // 2] ^= 0x40
    elif corrupt == "empty_tail":
        blob = blob + b"\0\0\0\0"
    else:
        blob = bytearray(b"not an FMU state at all" * 3)
    with pytest.raises(FMICallException) as e:
        inst.slave.deSerializeFMUstate(bytes(blob))
    assert e.value.status == ERROR
    assert inst.messages(ERROR), "no log message for a rejected state"
    # The instance is still usable after the rejected call.
    inst.step(H)
    inst.free()


def test_reset_gives_an_identical_rerun(fmu, scenario):
    inst = fmu.instance("reset")

    def one_run():
        inst.initialize()
        return run(inst, scenario.reset_stop, H, scenario.inputs(inst), record=scenario.observed)

    first = one_run()
    inst.slave.reset()
    second = one_run()
    assert first == second
    inst.free()


def test_direct_feedthrough_matches_model_structure(fmu, scenario):
    """Perturbing one input in step-complete state changes exactly the outputs that
    ModelStructure lists as depending on it (no hidden feedthrough, no false claims)."""
    md = fmu.md
    deps = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}
    reals = [u.variable.name for u in md.outputs if u.variable.type == "Real"]
    perturb = scenario.perturb or {v.name: other_value(v) for v in variables(md, "input", ("Real",))}
    for name, value in perturb.items():
        inst = fmu.instance("feedthrough")
        inst.initialize()
        inst.step(H)
        before = inst.get_all(reals)
        inst.set(**{name: value})
        after = inst.get_all(reals)
        changed = {n for n in reals if after[n] != before[n]}
        declared = {n for n in reals if name in deps[n]}
        assert changed <= declared, f"{name} changes undeclared outputs {changed - declared}"
        # The perturbation is real: it changes the outputs after the next step.
        inst.step(H)
        stepped = inst.get_all(reals)
        inst.free()
        reference = fmu.instance("feedthrough-ref")
        reference.initialize()
        reference.step(H)
        reference.step(H)
        unperturbed = reference.get_all(reals)
        reference.free()
        assert stepped != unperturbed, f"perturbing {name} has no effect even after a step"
    # Each declared dependency is real: in an operating point where every listed output
    # responds, some declared dependent output changes at once.
    inst = fmu.instance("feedthrough2")
    inst.initialize(**scenario.responsive_start)
    inst.step(H)
    for name, value in perturb.items():
        before = inst.get_all(reals)
        inst.set(**{name: value})
        after = inst.get_all(reals)
        declared = {n for n in reals if name in deps[n]}
        if declared:
            assert any(after[n] != before[n] for n in declared), f"{name}: no declared dependent output responds"
        else:
            assert after == before, f"{name} has no declared dependents but changes outputs"
    inst.free()


def test_initial_unknowns_depend_on_the_inputs_model_structure_lists(fmu, scenario):
    """In initialization mode, perturbing an input changes only the initial unknowns that
    ModelStructure/InitialUnknowns lists as depending on it (no attribute: on every input), and
    each listed input dependency is real. Importers that do not iterate in initialization mode
    (OMSimulator) cut the system's algebraic loops where the XML says there is none."""
    md = fmu.md
    unknowns = [u for u in md.initialUnknowns if u.variable.causality == "output"]
    names = [u.variable.name for u in unknowns]
    every_input = {v.name for v in variables(md, "input")}
    declared = {
        u.variable.name: (every_input if u.dependencies is None else {d.name for d in u.dependencies}) for u in unknowns
    }
    for v in variables(md, "input"):
        inst = fmu.instance("initial-unknowns")
        inst.slave.setupExperiment(startTime=0.0)
        inst.set(**scenario.operating_point)
        inst.slave.enterInitializationMode()
        before = inst.get_all(names)
        inst.set(**{v.name: other_value(v)})
        after = inst.get_all(names)
        inst.free()
        changed = {n for n in names if after[n] != before[n]}
        undeclared = {n for n in changed if v.name not in declared[n]}
        assert not undeclared, f"{v.name} changes initial unknowns that do not list it: {undeclared}"
        listed = {
            u.variable.name for u in unknowns if u.dependencies is not None and v.name in declared[u.variable.name]
        }
        assert listed <= changed, f"{v.name} is listed but does not change {listed - changed}"


def test_illegal_calls_and_bad_values_are_rejected_with_a_message(fmu):
    inst = fmu.instance("bad")
    # doStep before initialization
    expect_status(lambda: inst.slave.doStep(0.0, H), ERROR)
    assert any("fmi2DoStep" in m for m in inst.messages(ERROR))
    inst.slave.setupExperiment(startTime=0.0, stopTime=1.0)
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    cases, bounded = bad_value_cases(inst, fmu.md)
    named = {n for _, n in cases}
    assert len(cases) >= 12 and bounded.name in named
    for call, name in cases:
        before = len(inst.log)
        expect_status(call, ERROR)
        new = [r.message for r in inst.log[before:] if r.status >= ERROR]
        assert new and any(name in m for m in new), f"no error message naming {name}: {new}"
    # A rejected call leaves the instance usable and the value unchanged.
    assert inst.get(bounded.name) == pytest.approx(float(bounded.start))
    inst.step(H)
    inst.slave.terminate()
    expect_status(lambda: inst.slave.doStep(H, H), ERROR)
    inst.slave.freeInstance()


def test_logger_always_gets_a_fixed_format(fmu, scenario):
    inst = fmu.instance("%s%n%d", logging=True, raw_logger=True)
    expect_status(lambda: inst.slave.doStep(0.0, H), ERROR)
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    inst.slave.setDebugLogging(True, ["logEvents", "logCalls"])
    run(inst, 5 * H, H, scenario.inputs(inst))
    assert inst.format_strings and all(f == b"%s" for f in inst.format_strings), set(inst.format_strings)
    inst.slave.freeInstance()


def test_last_successful_time_is_reported(fmu):
    inst = fmu.instance("status")
    inst.initialize()
    inst.step(H)
    assert inst.slave.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(H)
    inst.free()
