"""The same co-simulation as dct/cosim/runner.py, executed by the native master
(examples/native_master.rs): a measuring tool (benches/system_bench.py, scripts/bench,
scripts/bench_trees) and the other master of tests/python/test_native_master.py.

This module turns a system and a case into the master's *plan* (instances in Gauss-Seidel order,
parameters, the output and input value references and their places on the bus: the layout
dct.cosim.runner.Runner.run builds), runs the compiled master on it and reads its recorded rows
back as a dct.cosim.recording.Result with the same column names. The system definition stays in
dct/system/definition.py alone.

    .venv/bin/python benches/native_master.py balanced --step 1e-4 [--linked] [--repeat 3] [--rate INST=M ...] [--plain]

Build the master first: cargo build --release --example native_master (cargo test --release
builds it too).
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import tempfile

import numpy as np

from dct.cosim.instances import output_variables
from dct.cosim.rates import parse_rates, step_rates
from dct.cosim.recording import Result
from dct.cosim.runner import Runner
from dct.cosim.values import enum_value, parse_bool
from dct.system.definition import CASES, REPO, Case, case_parameters

MASTER = REPO / "target" / "release" / "examples" / "native_master"


def _value(variable, value):
    if variable.type == "Real":
        return "r", repr(float(value))
    if variable.type in ("Integer", "Enumeration"):
        return "i", str(enum_value(variable, value))
    if variable.type == "Boolean":
        return "b", str(int(parse_bool(value)))
    raise ValueError(f"{variable.name}: the native master sets no {variable.type} parameters")


def plan(runner: Runner, parameters, stop_time, step, start_time=0.0, rates=None, skip_unchanged=True):
    """(plan text, result column names) for runner's system and FMUs (no external FMUs, no
    Python stand-ins: the native master calls compiled FMUs only). rates, skip_unchanged: as
    Runner.run (the rates resolved by dct.cosim.rates.step_rates, so both masters make the same
    calls).
    The native master always reads and records every output (Runner.run's `outputs` subset, which
    leaves out fmi2Get* calls, has no counterpart here). The plan names the runner's extracted
    FMUs: they exist while the runner is open, unless it was made with Runner(extract_dir=...)
    (a plan run after the runner is closed, or by another process after this one exits)."""
    if runner.components or runner.external:
        raise ValueError("the native master runs the packaged FMUs only (no stand-ins, no external FMUs)")
    system = runner.system
    insts = list(system.instances)
    models = runner.instance_models
    outputs = {inst: output_variables(models[inst].md) for inst in insts}
    n_steps = int(round((stop_time - start_time) / step))
    rates = step_rates(system, models, runner.external, parameters, step, n_steps, rates)
    lines = [f"time\t{start_time!r}\t{stop_time!r}\t{step!r}", f"skip\t{int(bool(skip_unchanged))}"]
    for inst in insts:
        m = models[inst]
        library = pathlib.Path(m.unzipdir, "binaries", "linux64", f"{m.identifier}.so")
        resources = pathlib.Path(m.unzipdir, "resources").as_uri()
        lines.append(f"instance\t{inst}\t{library}\t{m.md.guid}\t{resources}")
        lines.append(f"rate\t{insts.index(inst)}\t{rates[inst]}")
    for key, value in parameters.items():
        inst, _, var = key.partition(".")
        if inst not in models:
            raise ValueError(f"unknown instance in parameter '{key}'")
        v = models[inst].variable(var, inst)
        kind, text = _value(v, value)
        lines.append(f"param\t{insts.index(inst)}\t{kind}\t{v.valueReference}\t{text}")
    # The buses: every Real output in instance order; every Integer/Enumeration output, then every
    # Boolean output, of each instance in instance order (dct/cosim/wiring.py).
    where, nr, ni = {}, 0, 0
    names_r, names_i = [], []
    for j, inst in enumerate(insts):
        real, integer, boolean = outputs[inst]
        for v in real:
            lines.append(f"out\t{j}\tr\t{v.valueReference}\t{nr}")
            where[(inst, v.name)] = ("r", nr)
            names_r.append(f"{inst}.{v.name}")
            nr += 1
    for j, inst in enumerate(insts):
        real, integer, boolean = outputs[inst]
        for kind, group in (("i", integer), ("b", boolean)):
            for v in group:
                lines.append(f"out\t{j}\t{kind}\t{v.valueReference}\t{ni}")
                where[(inst, v.name)] = ("i", ni)
                names_i.append(f"{inst}.{v.name}")
                ni += 1
    for src, sv, dst, dv in system.connections:
        bus, idx = where[(src, sv)]
        var = models[dst].variable(dv, dst)
        kind = "r" if var.type == "Real" else "b" if var.type == "Boolean" else "i"
        if (kind == "r") != (bus == "r"):
            raise ValueError(f"{dst}.{dv} ({var.type}) is connected to a source of another type")
        lines.append(f"in\t{insts.index(dst)}\t{kind}\t{var.valueReference}\t{idx}")
    return "\n".join(lines) + "\n", ["time", *names_r, *names_i]


def simulate_native(
    case: Case | str,
    overrides=None,
    stop_time=3.0,
    step=1e-4,
    runner=None,
    linked=False,
    latency=None,
    repeat=1,
    master=MASTER,
    rates=None,
    skip_unchanged=True,
):
    """Runs a case with the native master; returns a Result (info: wall_time,
    real_time_factor, do_step_allocations when linked) and, with latency=True, the wall time and
    the thread CPU time of every fmi2DoStep call as arrays (steps x instances, s; NaN for a
    multi-rate instance between its steps) in info["latency"] and info["cpu_latency"].
    rates, skip_unchanged: as Runner.run (the same default)."""
    case = CASES[case] if isinstance(case, str) else case
    params = case_parameters(case)
    params.update(overrides or {})
    own = runner is None
    runner = runner or Runner(case.system)
    try:
        text, names = plan(runner, params, stop_time, step, rates=rates, skip_unchanged=skip_unchanged)
        with tempfile.TemporaryDirectory(prefix="dct_native_") as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "plan.tsv").write_text(text)
            cmd = [str(master), str(tmp / "plan.tsv"), "--result", str(tmp / "rows.f64"), "--repeat", str(repeat)]
            if linked:
                cmd.append("--linked")
            if latency:
                cmd += ["--latency", str(tmp / "latency.f64")]
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                raise RuntimeError(f"native master failed: {done.stderr.strip()}")
            info = dict(case=case.name, step=step, stop_time=stop_time)
            for item in done.stdout.split():
                k, _, v = item.partition("=")
                info[k] = v
            info["wall_time"] = float(info.pop("wall"))
            info["set_calls"] = {f[0]: int(f[1]) for f in (p.split(":") for p in info["set_calls"].split(","))}
            info["real_time_factor"] = float(info["real_time_factor"])
            if linked:
                # instance:allocations:calls that allocated:first times
                fields = [p.split(":") for p in info["do_step_allocations"].split(",")]
                info["do_step_allocations"] = {f[0]: int(f[1]) for f in fields}
                info["allocating_do_steps"] = {f[0]: int(f[2]) for f in fields}
                info["first_allocating_times"] = {f[0]: [float(x) for x in f[3].split("/") if x] for f in fields}
            data = np.fromfile(tmp / "rows.f64", dtype="<f8").reshape(-1, len(names))
            if latency:
                lat = np.fromfile(tmp / "latency.f64", dtype="<f8").reshape(data.shape[0] - 1, -1, 2)
                info["latency"], info["cpu_latency"] = lat[:, :, 0], lat[:, :, 1]
                info["instances"] = list(runner.system.instances)
    finally:
        if own:
            runner.close()
    return Result(names, data, info)


def main(argv=None):
    p = argparse.ArgumentParser(prog="benches/native_master.py", description=__doc__.splitlines()[0])
    p.add_argument("case", choices=list(CASES))
    p.add_argument("--step", type=float, default=1e-4)
    p.add_argument("--stop", type=float, default=3.0)
    p.add_argument("--linked", action="store_true", help="FMUs linked into the master (counts allocations)")
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--rate", action="append", default=[], metavar="INST=M", help="as python -m dct simulate --rate")
    p.add_argument("--plain", action="store_true", help="as python -m dct simulate --plain")
    a = p.parse_args(argv)
    rates = {} if a.plain else parse_rates(a.rate)
    r = simulate_native(
        a.case, stop_time=a.stop, step=a.step, linked=a.linked, repeat=a.repeat, rates=rates, skip_unchanged=not a.plain
    )
    print(
        f"{a.case} step {a.step:g}: wall {r.info['wall_time']:.4f} s, {r.info['real_time_factor']:.1f}x real time"
        + (f", allocations in fmi2DoStep {r.info['do_step_allocations']}" if a.linked else "")
    )


if __name__ == "__main__":
    main()
