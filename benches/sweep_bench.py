"""Benchmark of the sweep execution (not a test; run on demand, ideally on a quiet machine):

    .venv/bin/python benches/sweep_bench.py [--points 16] [--repeat 3] [--full] [--workers 2] [--external]

The same N points of the `balanced` case (torque_estimate_gain from 0.9 to 1.1), all in one
invocation so that the ratios compare like with like:

1. speed-up: a LocalCluster of 1 worker and one of W workers (processes, 1 thread each) are both
   started and warmed up (one task per worker: FMUs extracted and instantiated) before any clock
   runs; then the N points run on the 1-worker cluster, then on the W-worker one, `--repeat` times
   alternately (so slow phases of a shared machine hit both). Reported: the speed-up from the
   fastest repeat of each and from the medians, and each configuration's CPU share
   (process CPU time / wall time of the runs on the workers: 1.0 on an idle machine, lower when
   other processes take the cores). On a loaded machine the wall-clock speed-up says more about
   the other load than about the sweep, so the CPU time per run with 1 and with W workers is
   reported too (their ratio is what concurrent runs cost each other: shared caches, memory
   bandwidth, clock) and a projection for an idle machine, W (cpu_1 + d) / (cpu_W + d), with d the
   1-worker dispatch time per run.
2. per-run cost outside the FMUs: serial runs on fresh instances (Runner) and on reused ones
   (run_task: ReusingRunner, fmi2Reset between runs); one-step runs (stop = one communication
   step) through run_task with every FMI call timed give the fixed cost of a run, split into the
   time inside the FMUs (fmi2Reset, setup, parameters, initialization, read-back) and the Python
   around it; the metrics (t_metrics of the full runs) and the Dask dispatch (wall x workers minus
   the workers' busy time, per run: scheduling latency and the batch's tail, when one worker
   waits for the other's last run) are added to that. Fresh and reused runs alternate run by run.
--external instead compares the dispatch cost per run (the workers' time outside run_task) of a
LocalCluster of W workers with that of `dask scheduler` + W `dask worker` programs started from
this venv (proc_cluster.py: what a cluster looks like to the client), batches alternating.
Default scenario: shift command at 0.1 s, stop 0.95 s (as in tests/python/test_sweep.py);
--full runs the 3 s reference scenario.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import os
import pathlib
import statistics
import sys
import tempfile
import time

import numpy as np

from dct.cosim.instances import FmuInstance
from dct.cosim.runner import Runner, simulate_case
from dct.sweep.design import design_grid
from dct.sweep.execution import dask_client, execute
from dct.sweep.sweep import Sweep
from dct.sweep.task import close_runners, run_task


def _load():
    return "load average {:.2f}/{:.2f}/{:.2f}".format(*os.getloadavg())


def _warm(client, task, shipment):
    shipment.ship(client)
    addresses = list(client.scheduler_info()["workers"])
    client.gather(
        [
            client.submit(run_task, task, key=f"warm-{i}-{time.time_ns()}", workers=[a], pure=False)
            for i, a in enumerate(addresses)
        ]
    )
    return len(addresses)


def _batch(tasks, client):
    t0 = time.perf_counter()
    rows = list(execute(tasks, client))
    return time.perf_counter() - t0, rows


@contextlib.contextmanager
def _timed_fmi_calls(acc):
    """Adds the wall time of every FMI call (fmpy's wrapped calls and the runner's raw fast path)
    to acc["fmu"] while active."""
    from fmpy import fmi1

    originals = {"call": fmi1._FMU._call}

    def timed(fn):
        def wrapper(*a, **k):
            t = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                acc["fmu"] += time.perf_counter() - t

        return wrapper

    fmi1._FMU._call = timed(originals["call"])
    for name in ("get_outputs", "set_inputs"):
        originals[name] = getattr(FmuInstance, name)
        setattr(FmuInstance, name, timed(originals[name]))
    try:
        yield
    finally:
        fmi1._FMU._call = originals.pop("call")
        for name, fn in originals.items():
            setattr(FmuInstance, name, fn)


def fixed_cost(task, n=10):
    """(per-run wall, per-run time in FMI calls) of one-step runs of `task` on reused instances."""
    one_step = dataclasses.replace(task, stop_time=task.step)
    run_task(one_step)
    acc = {"fmu": 0.0}
    with _timed_fmi_calls(acc):
        t0 = time.perf_counter()
        for _ in range(n):
            row = run_task(one_step)
            if row["status"] != "ok":
                raise RuntimeError(row["error"])
        wall = time.perf_counter() - t0
    return wall / n, acc["fmu"] / n


def _overhead(wall, rows, workers):
    """Per run: the workers' time not spent in run_task (scheduling, transfers, the batch's tail)."""
    return (wall * workers - sum(x["t_run"] for x in rows)) / len(rows)


def external_comparison(tasks, shipment, workers, repeat):
    """The same batch on a LocalCluster and on separate scheduler and worker programs, one client
    at a time (a LocalCluster's scheduler runs in this process: a second client here slowed it
    by 10-40 times). The programs stay up; the LocalCluster is started anew for each repeat."""
    from dask.distributed import Client

    from proc_cluster import ProcessCluster

    over = {"LocalCluster": [], "dask scheduler + dask worker": []}

    def measure(name, client, r):
        _warm(client, tasks[0], shipment)
        wall, rows = _batch(tasks, client)
        if any(x["status"] != "ok" for x in rows):
            raise RuntimeError(next(x["error"] for x in rows if x["status"] != "ok"))
        over[name].append(_overhead(wall, rows, workers))
        print(
            f"  repeat {r + 1}: {name}: {wall:.2f} s, {1e3 * over[name][-1]:.1f} ms per run "
            f"outside run_task ({_load()})",
            flush=True,
        )

    with (
        tempfile.TemporaryDirectory() as base,
        ProcessCluster(pathlib.Path(sys.executable).parent, base, workers) as cluster,
    ):
        for r in range(repeat):
            with dask_client(workers=workers) as local:
                measure("LocalCluster", local, r)
            with Client(cluster.address) as external:
                external.wait_for_workers(workers, timeout=60)
                measure("dask scheduler + dask worker", external, r)
    print(f"\n| {workers} workers, {len(tasks)} runs | dispatch per run, median [ms] | min [ms] |")
    print("|---|---:|---:|")
    for name, values in over.items():
        print(f"| {name} | {1e3 * statistics.median(values):.1f} | {1e3 * min(values):.1f} |")
    return 0


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog="benches/sweep_bench.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--points", type=int, default=16)
    p.add_argument("--repeat", type=int, default=3, help="alternate 1-worker and W-worker batches this often")
    p.add_argument("--workers", type=int, default=2, help="workers of the parallel configuration (default 2)")
    p.add_argument("--full", action="store_true", help="the 3 s reference scenario (shift at 2 s)")
    p.add_argument(
        "--external",
        action="store_true",
        help="instead: the dispatch cost per run on a LocalCluster of W workers against `dask scheduler` + "
        "W `dask worker` programs (proc_cluster.py), alternating",
    )
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    fixed, stop = ({}, 3.0) if args.full else ({"controller.shift_start_time": 0.1}, 0.95)
    gains = [float(g) for g in np.linspace(0.9, 1.1, args.points)]
    with tempfile.TemporaryDirectory() as tmp:
        sweep = Sweep(
            "balanced", design_grid({"controller.torque_estimate_gain": gains}), tmp, fixed=fixed, stop_time=stop
        )
    tasks, shipment = sweep.tasks, sweep.shipment
    n = len(tasks)
    print(f"{n} runs of balanced, stop {stop} s, step 1e-4 s; {os.cpu_count()} cores; {_load()}", flush=True)

    W = args.workers
    if args.external:
        return external_comparison(tasks, shipment, W, args.repeat)
    walls, rows = speed_up(tasks, shipment, W, args.repeat)
    bad = [x for w in rows for batch in rows[w] for x in batch if x["status"] != "ok"]
    if bad:
        print(f"sweep_bench: {len(bad)} runs failed, e.g. {bad[0]['error']}", file=sys.stderr)
        return 1
    cost = per_run_cost(tasks, shipment, stop)
    report(walls, rows, W, cost)
    return 0


def speed_up(tasks, shipment, W, repeat):
    """1. speed-up: ({workers: [batch wall]}, {workers: [batch rows]}) of `repeat` alternating
    batches of all `tasks` on a LocalCluster of 1 and of W workers."""
    walls = {1: [], W: []}
    rows = {1: [], W: []}
    with dask_client(workers=1) as c1, dask_client(workers=W) as cw:
        _warm(c1, tasks[0], shipment)
        _warm(cw, tasks[0], shipment)
        for r in range(repeat):
            for w, client in ((1, c1), (W, cw)):
                wall, got = _batch(tasks, client)
                walls[w].append(wall)
                rows[w].append(got)
                print(f"  repeat {r + 1}: {w} worker{'s' if w > 1 else ''} {wall:.2f} s  ({_load()})", flush=True)
    return walls, rows


def per_run_cost(tasks, shipment, stop) -> dict:
    """2. per-run cost in this process [s]: fresh and reused instances alternately, run by run (a
    load change hits both), and the fixed cost of a run."""
    shipment.install_local()
    run_task(tasks[0])
    fresh_times, reused_rows = [], []
    with Runner("hydraulic") as runner:
        for t in tasks:
            t0 = time.perf_counter()
            simulate_case("balanced", t.overrides, stop_time=stop, runner=runner)
            fresh_times.append(time.perf_counter() - t0)
            reused_rows.append(run_task(t))
    fresh = statistics.mean(fresh_times)
    reused = statistics.mean(x["t_run"] for x in reused_rows)
    fixed_wall, fixed_fmu = fixed_cost(tasks[0])
    close_runners()
    return dict(
        fresh=fresh,
        reused=reused,
        fixed_wall=fixed_wall,
        fixed_fmu=fixed_fmu,
        t_metrics=statistics.mean(x["t_metrics"] for x in reused_rows),
        t_run=statistics.mean(x["t_run"] for x in reused_rows),
        t_sim=statistics.mean(x["t_sim"] for x in reused_rows),
    )


def report(walls, rows, W, cost):
    """Prints the speed-up table and the per-run cost table."""

    def cpu_share(w):
        return statistics.median(sum(x["t_cpu"] for x in b) / sum(x["t_run"] for x in b) for b in rows[w])

    def dispatch(w):  # per run: the workers' idle time within the batch
        return statistics.median(_overhead(wall, b, w) for wall, b in zip(walls[w], rows[w]))

    def cpu_per_run(w):
        return statistics.median(statistics.mean(x["t_cpu"] for x in b) for b in rows[w])

    ms = 1e3
    print()
    print("| configuration | wall, fastest / median of repeats [s] | CPU share | dispatch per run [ms] |")
    print("|---|---:|---:|---:|")
    for w in (1, W):
        print(
            f"| Dask LocalCluster, {w} worker{'s' if w > 1 else ''} | {min(walls[w]):.2f} / "
            f"{statistics.median(walls[w]):.2f} | {cpu_share(w):.2f} | {ms * dispatch(w):.1f} |"
        )
    best, med = min(walls[1]) / min(walls[W]), statistics.median(walls[1]) / statistics.median(walls[W])
    print(
        f"\nspeed-up {W} workers over 1: {best:.2f}x fastest repeats, {med:.2f}x medians "
        f"(target >= 1.7x with 2 workers on 2 cores)"
    )
    cpu1, cpuw = cpu_per_run(1), cpu_per_run(W)
    projected = W * (cpu1 + dispatch(1)) / (cpuw + dispatch(1))
    print(
        f"CPU time per run: {ms * cpu1:.0f} ms with 1 worker, {ms * cpuw:.0f} ms with {W} "
        f"(x{cpuw / cpu1:.3f}: what {W} concurrent runs cost each other); projected speed-up on an idle "
        f"machine, W (cpu_1 + dispatch_1) / (cpu_W + dispatch_1): {projected:.2f}x"
    )
    report_per_run(cost, dispatch(1))


def report_per_run(cost, dispatch1):
    """Prints the per-run cost table (per_run_cost) with the 1-worker Dask dispatch per run."""
    fresh, reused, t_metrics, t_run = cost["fresh"], cost["reused"], cost["t_metrics"], cost["t_run"]
    fixed_wall, fixed_fmu = cost["fixed_wall"], cost["fixed_fmu"]
    ms = 1e3
    outside = (fixed_wall - fixed_fmu) + t_metrics + dispatch1
    print()
    print("| per run (serial, this process) | ms |")
    print("|---|---:|")
    print(f"| whole run, fresh instances (Runner, no metrics) | {ms * fresh:.1f} |")
    print(f"| whole run, reused instances (run_task: ReusingRunner + metrics) | {ms * reused:.1f} |")
    print(f"| of which the step loop (t_sim) | {ms * cost['t_sim']:.1f} |")
    print(f"| fixed cost of a run (one-step run, reused instances) | {ms * fixed_wall:.1f} |")
    print(f"| of which inside FMI calls (reset, setup, parameters, initialization, read-back) | {ms * fixed_fmu:.1f} |")
    print(
        "| of which Python around them (runner set-up, bind, parameter handling) | "
        f"{ms * (fixed_wall - fixed_fmu):.1f} |"
    )
    print(f"| metrics (shift_metrics on the full result) | {ms * t_metrics:.1f} |")
    print(f"| Dask dispatch (1 worker, median) | {ms * dispatch1:.1f} |")
    print(
        f"\nper-run overhead outside the FMUs (Python fixed cost + metrics + dispatch): {ms * outside:.1f} ms "
        f"= {100 * outside / t_run:.1f} % of a {ms * t_run:.0f} ms run"
    )
    print(
        f"instance reuse: a run on reused instances takes {(reused - t_metrics) / fresh:.3f} of one on fresh "
        f"instances (difference {ms * (reused - t_metrics - fresh):+.1f} ms per run)"
    )
    print(f"machine: {_load()}; other processes share the cores: compare the CPU shares, rerun on a quiet machine")


if __name__ == "__main__":
    sys.exit(main())
