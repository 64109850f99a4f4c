"""Benchmark of a sweep worker's memory over many runs (not a test; run on demand):

    .venv/bin/python benches/memory_bench.py [--runs 2000] [--stop 0.3] [--serial]

Runs `--runs` points of the `balanced` case (torque_estimate_gain spread over 0.9..1.1, shift
command at 0.1 s, stop `--stop`) as a sweep does: by default as Dask tasks on a LocalCluster of one
worker process (the journal-less core of Sweep.run: execute), with --serial through run_task in
this process. The worker's resident set size (RSS, /proc/self/statm) is read after a warm-up of
`--warmup` runs and then every `--every` runs; reported: RSS after warm-up, at the end, the growth
and the growth per run. Target (docs/PERFORMANCE.md, "Sweeps"): < 5 MB growth over 2 000 runs.
tests/python/test_sweep_memory.py asserts a bound on a shorter serial series in CI.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import numpy as np

from dct.sweep.design import design_grid
from dct.sweep.execution import dask_client, execute
from dct.sweep.sweep import Sweep
from dct.sweep.task import close_runners


def rss_bytes() -> int:
    """This process's resident set size (Linux /proc/self/statm)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def tasks(runs, stop):
    gains = [float(g) for g in np.linspace(0.9, 1.1, runs)]
    with tempfile.TemporaryDirectory() as tmp:
        sweep = Sweep(
            "balanced",
            design_grid({"controller.torque_estimate_gain": gains}),
            tmp,
            fixed={"controller.shift_start_time": 0.1},
            stop_time=stop,
        )
    return sweep.tasks, sweep.shipment


def serial_series(runs, stop, warmup, every):
    """[(runs done, RSS bytes)] of `runs` serial runs in this process, from the end of the warm-up."""
    todo, shipment = tasks(runs + warmup, stop)
    samples = []
    for i, row in enumerate(execute(todo, None, shipment), start=1):
        if row["status"] != "ok":
            raise RuntimeError(row["error"])
        if i >= warmup and (i - warmup) % every == 0:
            samples.append((i - warmup, rss_bytes()))
    close_runners()
    return samples


def dask_series(runs, stop, warmup, every):
    """The same as Dask tasks on one LocalCluster worker process; its RSS read through client.run."""
    todo, shipment = tasks(runs + warmup, stop)
    samples = []
    with dask_client(workers=1) as client:
        for i, row in enumerate(execute(todo, client, shipment), start=1):
            if row["status"] != "ok":
                raise RuntimeError(row["error"])
            if i >= warmup and (i - warmup) % every == 0:
                samples.append((i - warmup, next(iter(client.run(rss_bytes).values()))))
    return samples


def main(argv=None):
    p = argparse.ArgumentParser(prog="benches/memory_bench.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=2000, help="runs after the warm-up (default 2000)")
    p.add_argument("--warmup", type=int, default=50, help="runs before the first reading (default 50)")
    p.add_argument("--every", type=int, default=250, help="read the RSS every this many runs (default 250)")
    p.add_argument("--stop", type=float, default=0.3, help="stop time of a run [s] (default 0.3)")
    p.add_argument("--serial", action="store_true", help="in this process instead of a Dask worker")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    series = (serial_series if args.serial else dask_series)(args.runs, args.stop, args.warmup, args.every)
    wall = time.perf_counter() - t0
    print(
        f"{args.runs} runs of balanced (stop {args.stop} s) after {args.warmup} warm-up runs, "
        f"{'in this process' if args.serial else 'on one Dask worker process'}, {wall:.0f} s"
    )
    print("| runs after warm-up | RSS [MB] |")
    print("|---:|---:|")
    for n, rss in series:
        print(f"| {n} | {rss / 1e6:.1f} |")
    growth = series[-1][1] - series[0][1]
    print(
        f"\nRSS after warm-up {series[0][1] / 1e6:.1f} MB, at the end {series[-1][1] / 1e6:.1f} MB: growth "
        f"{growth / 1e6:+.2f} MB ({growth / max(series[-1][0], 1) / 1e3:+.2f} kB per run; target < 5 MB)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
