"""The system benchmarks of docs/PERFORMANCE.md (run by scripts/bench): the `balanced` case (3 s)
through the fmpy runner and through the native master, and the per-call fmi2DoStep latency
distribution of every instance, steady phase and shift apart. Prints Markdown.

    .venv/bin/python benches/system_bench.py [--repeat 3]

Wall times on a shared machine are noisy: every figure is the best of --repeat runs, and the
comparisons are ratios of figures measured in the same invocation.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess

import numpy as np

from dct.cosim.runner import Runner, simulate_case
from dct.system.definition import CASES
from native_master import simulate_native

SHIFT_START = 2.0  # COMMON["controller.shift_start_time"]
SHIFT_END = 2.7  # lock-up and its transient are over well before (docs/VALIDATION.md)


def machine():
    model = "unknown CPU"
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        model = next(line.split(":", 1)[1].strip() for line in out.splitlines() if line.startswith("Model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{model}, {os.cpu_count()} logical CPUs, {platform.system()} {platform.release()}, load average {load:.2f}"


# The runner's schemes (dct/cosim/runner.py docstring): the plain Gauss-Seidel reference, skipped sets only,
# and the default (controller at its sample period + skipped sets); all bit-identical.
PLAIN = dict(rates={}, skip_unchanged=False)
SCHEMES = {"plain": PLAIN, "skip unchanged sets": dict(rates={}), "default: multi-rate controller + skip": {}}


def best(n, fn):
    results = [fn() for _ in range(n)]
    return min(results, key=lambda r: r.info["wall_time"])


def latency_table(result, step):
    wall = result.info["latency"] * 1e6  # us
    cpu = result.info["cpu_latency"] * 1e6
    t = result.data[:-1, 0]  # start of each step
    rows = []
    for j, inst in enumerate(result.info["instances"]):
        for label, mask in (("steady", t < SHIFT_START), ("shift", (t >= SHIFT_START) & (t < SHIFT_END))):
            w, c = wall[mask, j], cpu[mask, j]
            rows.append(
                f"| {inst} | {step:g} | {label} | {w.size} | {np.median(w):.2f} | {np.percentile(w, 99):.1f} | "
                f"{w.max():.0f} | {np.median(c):.2f} | {np.percentile(c, 99):.1f} | {c.max():.0f} |"
            )
    return rows


def compare(a, n):
    """Before/after in one run: the baseline's and the current FMUs alternately, n times each,
    through both masters; best wall times and their ratio, and whether the results are equal."""
    print(f"## Before/after, same run (alternating, best of {n}): `{a.case}`, 3 s\n")
    print("| master | comm. step | baseline wall [s] | current wall [s] | speed-up | results bit-identical |")
    print("|---|---|---|---|---|---|")
    system = CASES[a.case].system
    with Runner(system, fmu_dir=a.baseline_fmus) as old, Runner(system) as new:
        for step in (1e-4, 1e-3):
            for label, run_old, run_new in (
                (
                    "fmpy runner",
                    lambda step=step: simulate_case(a.case, step=step, runner=old),
                    lambda step=step: simulate_case(a.case, step=step, runner=new),
                ),
                (
                    "native master (linked)",
                    lambda step=step: simulate_native(
                        a.case, step=step, runner=old, linked=True, master=a.baseline_master
                    ),
                    lambda step=step: simulate_native(a.case, step=step, runner=new, linked=True),
                ),
            ):
                runs = [(run_old(), run_new()) for _ in range(n)]
                w_old = min(r[0].info["wall_time"] for r in runs)
                w_new = min(r[1].info["wall_time"] for r in runs)
                same = np.array_equal(runs[0][0].data, runs[0][1].data, equal_nan=True)
                print(f"| {label} | {step:g} | {w_old:.3f} | {w_new:.3f} | {w_old / w_new:.2f} | {same} |")
    print()
    latency_comparison(a, n, system)


def latency_comparison(a, n, system, step=1e-3):
    """Shift-phase fmi2DoStep latency of the baseline's and the current FMUs, alternating n runs
    each (native master, dlopen: the same master loads either set of FMUs)."""
    print(f"## Before/after, same run: shift-phase fmi2DoStep latency [us] at {step:g} s ({n} alternating runs each)\n")
    print("| instance | FMUs | calls | wall median | wall p99 | wall max | CPU median | CPU p99 | CPU max |")
    print("|---|---|---|---|---|---|---|---|---|")
    samples = {"baseline": [], "current": []}
    with Runner(system, fmu_dir=a.baseline_fmus) as old, Runner(system) as new:
        for _ in range(n):
            for label, runner in (("baseline", old), ("current", new)):
                r = simulate_native(a.case, step=step, runner=runner, latency=True, **PLAIN)
                t = r.data[:-1, 0]
                shift = (t >= SHIFT_START) & (t < SHIFT_END)
                samples[label].append((r.info["latency"][shift] * 1e6, r.info["cpu_latency"][shift] * 1e6))
                instances = r.info["instances"]
    for j, inst in enumerate(instances):
        for label, runs in samples.items():
            w = np.concatenate([x[0][:, j] for x in runs])
            c = np.concatenate([x[1][:, j] for x in runs])
            print(
                f"| {inst} | {label} | {w.size} | {np.median(w):.2f} | {np.percentile(w, 99):.1f} | {w.max():.0f} | "
                f"{np.median(c):.2f} | {np.percentile(c, 99):.1f} | {c.max():.0f} |"
            )
    print()


def tolerance_table(case, n, runner, tolerances=(1e-6, 1e-5, 1e-4)):
    """Worst-case hydraulics fmi2DoStep at 1e-3 s against the hydraulics' solver_tolerance (the
    knob a HIL user has), with the shift metrics at 1e-4 s to show what the looser tolerance costs."""
    from dct.analysis.metrics import shift_metrics

    print(
        f"\n## ClutchHydraulics solver_tolerance vs worst-case fmi2DoStep at 1e-3 s (native master, {n} whole runs, "
        "CPU time of the thread [us]) and the shift metrics at 1e-4 s\n"
    )
    print(
        "| solver_tolerance | clutch1 max / p99 | clutch2 max / p99 | shift duration [ms] "
        "| post-lock-up p-p [rad/s²] | torque hole [%] |"
    )
    print("|---|---|---|---|---|---|")
    for tol in tolerances:
        ov = {"clutch1_hydraulics.solver_tolerance": tol, "clutch2_hydraulics.solver_tolerance": tol}
        runs = [simulate_native(case, overrides=ov, step=1e-3, runner=runner, latency=True, **PLAIN) for _ in range(n)]
        cpu = np.vstack([r.info["cpu_latency"] for r in runs]) * 1e6
        inst = runs[0].info["instances"]
        cells = [
            f"{cpu[:, inst.index(i)].max():.0f} / {np.percentile(cpu[:, inst.index(i)], 99):.1f}"
            for i in ("clutch1_hydraulics", "clutch2_hydraulics")
        ]
        m = shift_metrics(simulate_native(case, overrides=ov, step=1e-4, runner=runner))
        print(
            f"| {tol:g} | {cells[0]} | {cells[1]} | {1e3 * m['shift_duration']:.3f} | "
            f"{m['post_lockup_pp_wheel']:.4f} | {m['torque_hole_pct']:.3f} |"
        )


def main(argv=None):
    p = argparse.ArgumentParser(prog="benches/system_bench.py")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--case", default="balanced", choices=list(CASES))
    p.add_argument("--baseline-fmus", help="FMUs of an earlier revision (scripts/bench --baseline REV)")
    p.add_argument("--baseline-master", help="the native master built against that revision")
    a = p.parse_args(argv)
    n = a.repeat
    print(f"machine: {machine()}\n")
    if a.baseline_fmus:
        compare(a, n)
    print(f"## System: `{a.case}`, 3 s (best of {n}, the schemes alternating)\n")
    print(
        "Python side = fmpy wall minus native wall of the same scheme (the same FMU calls), per communication step.\n"
    )
    print(
        "| master | scheme | comm. step | wall [s] | real-time factor | Python side [us/step] | "
        "results bit-identical to plain fmpy |"
    )
    print("|---|---|---|---|---|---|---|")
    with Runner(CASES[a.case].system) as runner:
        for step in (1e-4, 1e-3):
            runs = {name: [] for name in SCHEMES}
            for _ in range(n):
                for name, kw in SCHEMES.items():
                    runs[name].append(
                        (
                            simulate_case(a.case, step=step, runner=runner, **kw),
                            simulate_native(a.case, step=step, runner=runner, **kw),
                        )
                    )
            reference = runs["plain"][0][0].data
            n_steps = reference.shape[0] - 1
            for name, pairs in runs.items():
                fm = min((r[0] for r in pairs), key=lambda r: r.info["wall_time"])
                nat = min((r[1] for r in pairs), key=lambda r: r.info["wall_time"])
                python_side = (fm.info["wall_time"] - nat.info["wall_time"]) / n_steps * 1e6
                for label, r in (("fmpy runner", fm), ("native master (dlopen)", nat)):
                    same = np.array_equal(r.data, reference, equal_nan=True)
                    print(
                        f"| {label} | {name} | {step:g} | {r.info['wall_time']:.3f} | "
                        f"{r.info['real_time_factor']:.1f} | {python_side:.2f} | {same} |"
                    )
        print(
            f"\n## fmi2DoStep latency per call [us] (native master, dlopen, plain scheme, {n} whole 3 s runs, "
            f"steady: t < {SHIFT_START} s, shift: {SHIFT_START} <= t < {SHIFT_END} s; wall clock and "
            "CPU time of the thread, which leaves out the time the thread was preempted)\n"
        )
        print(
            "| instance | comm. step | phase | calls | wall median | wall p99 | wall max "
            "| CPU median | CPU p99 | CPU max |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        for step in (1e-3, 1e-4):
            # every call of all n runs (more samples for the tail)
            runs = [simulate_native(a.case, step=step, runner=runner, latency=True, **PLAIN) for _ in range(n)]
            r = runs[0]
            r.info["latency"] = np.vstack([x.info["latency"] for x in runs])
            r.info["cpu_latency"] = np.vstack([x.info["cpu_latency"] for x in runs])
            r.data = np.vstack([x.data[:-1] for x in runs] + [r.data[-1:]])
            for row in latency_table(r, step):
                print(row)
        tolerance_table(a.case, n, runner)
        alloc = simulate_native(a.case, step=1e-4, runner=runner, linked=True, **PLAIN)  # every call
        print(
            "\n## Heap allocations inside fmi2DoStep "
            "(native master, FMUs linked, counting allocator, 1e-4 s, plain scheme)\n"
        )
        for inst, k in alloc.info["do_step_allocations"].items():
            print(
                f"- {inst}: {k} allocations in {alloc.info['allocating_do_steps'][inst]} of "
                f"{alloc.data.shape[0] - 1} calls (first at t = {alloc.info['first_allocating_times'][inst]})"
            )


if __name__ == "__main__":
    main()
