"""Parameter sweeps of the DualClutchTransmission systems, serial or on Dask.

A sweep runs one case of system.CASES at many points; a point is {`instance.variable`: value}
over any FMU parameter (the names of `python -m dct simulate --set`), applied on top of the case's
parameters and the sweep's fixed overrides. Every run reports the docs/MODEL.md §5 metrics
(metrics.shift_metrics).

Designs (design_* below): full factorial (`grid`), explicit points (`list`), seeded Monte Carlo
(`mc`).

Keys and resume. Values are made canonical when the design is made: Reals rounded to 12
significant digits (so np.linspace's 0.9500000000000001 is 0.95, the value a user would type),
Integers as int, Enumerations by item name, Booleans as bool. A point's key is the first 16 hex
digits of the SHA-256 of the canonical JSON (sorted keys; floats in Python's shortest round-trip
repr, so float -> text -> float is exact) of: the full parameter vector (case parameters, fixed
overrides, the point), stop time, step and the SHA-256 of every FMU file the system loads. So a
re-run skips exactly the points whose inputs and FMUs are unchanged; rebuilding byte-identical
FMUs (the packager is deterministic) keeps the results, changed physics recomputes them.

Files in the output folder:
  journal.jsonl  one JSON line per finished run, appended and flushed as results arrive (a killed
                 sweep loses nothing); the resume reads it (the last line of a key wins);
  results.csv    the table: key, case, status, the parameters (blank = not set by the point),
                 the metrics, timings [s] (t_run: the whole run on the worker, t_cpu: its process
                 CPU time, t_sim: the step loop, t_metrics), worker, error;
  sweep.png      metric vs parameter, a heat map per metric for a two-parameter grid.
  results.parquet the same table as Parquet, when pyarrow is installed (write_parquet).
The CSV needs no package and writes floats in round-trip repr (exact); Parquet keeps the types
(float64, bool, string, nulls for blanks) for pandas users of large sweeps.

A failed run (an FMU error, a value outside [min, max], a non-converging initialization) becomes
a row with status "error" and the message; the sweep goes on. Failed points count as finished (a
deterministic failure would fail again); `retry_failed` runs them again. A run the cluster lost
(its worker died, the connection broke, the scheduler could not unpickle the task) is a row with
status "lost" and the error, and runs again at the next invocation.

Execution. `run_task` is what a worker runs. A task names its FMUs by SHA-256 only; their bytes,
read once by the client, reach the workers through a Dask worker plugin that writes them into the
worker's local directory (dct/fmustore.py: no worker opens a client path, no shared file system).
Each worker process keeps one ReusingRunner per (system, FMU set) in the module-level cache
_RUNNERS (the last few FMU sets only): the FMUs are extracted and instantiated once per process
and re-run after fmi2Reset. The cache is per process by construction (module
state of the worker's interpreter); Dask workers are processes with one thread each (the FMUs hold
the GIL for most of a step's ctypes calls, and fmpy's logger proxy is process-global), so a
runner is never used by two threads. Serial execution uses the same function in this process.

Code: sweep_design.py (parameter names, canonical values, the designs), sweep_task.py (the Task
and run_task, the worker's runner cache), sweep_exec.py (execute: serially or on Dask;
dask_client, WORKER_CONFIG), sweep_table.py (results.csv, results.parquet), sweep_plot.py
(sweep.png). This module: the Sweep (its tasks and keys, the journal, the resume) and the command
line. Every name those modules had here is still importable from dct.sweep.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import pathlib
import sys
from dataclasses import dataclass, field

# Every name below was defined here before the split and stays importable from dct.sweep (the
# underscore ones too, marked noqa: F401).
from .sweep_design import (
    SIGNIFICANT_DIGITS,
    ParameterSpace,
    _expand,  # noqa: F401
    design_grid,
    design_list,
    design_monte_carlo,
    parse_axis,
    read_points_csv,
)
from .sweep_exec import (
    WORKER_CONFIG,
    DaskMissing,
    _progress,
    _worker_env,  # noqa: F401
    dask_client,
    execute,
    worker_environment,
)
from .sweep_plot import PLOT_METRICS, _curve, _heatmap, _is_grid, _positions, plot, varying  # noqa: F401
from .sweep_table import TIMING_COLUMNS, flatten, write_parquet, write_table
from .sweep_task import _RUNNERS, RUNNER_CACHE_SIZE, Task, _runner, cache_info, close_runners, run_task  # noqa: F401
from .system import CASES, REPO, case_parameters

__all__ = [
    "PLOT_METRICS",
    "RUNNER_CACHE_SIZE",
    "SIGNIFICANT_DIGITS",
    "TIMING_COLUMNS",
    "WORKER_CONFIG",
    "DaskMissing",
    "ParameterSpace",
    "Sweep",
    "Task",
    "add_arguments",
    "add_execution_arguments",
    "cache_info",
    "close_runners",
    "dask_client",
    "design_grid",
    "design_list",
    "design_monte_carlo",
    "execute",
    "flatten",
    "main",
    "parse_axis",
    "plot",
    "points_from_args",
    "read_points_csv",
    "run_sweep",
    "run_sweeps",
    "run_task",
    "summary",
    "varying",
    "worker_environment",
    "write_parquet",
    "write_table",
]

log = logging.getLogger("dct.sweep")


def _canonical_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


@dataclass
class Sweep:
    case: str
    points: list
    out: pathlib.Path
    fixed: dict = field(default_factory=dict)
    stop_time: float = 3.0
    step: float = 1e-4
    fmu_dir: str | None = None

    def __post_init__(self):
        if self.case not in CASES:
            raise ValueError(f"unknown case '{self.case}' (cases: {', '.join(CASES)})")
        self.out = pathlib.Path(self.out)
        self.space = ParameterSpace(CASES[self.case].system, self.fmu_dir)
        self.fixed = {n: self.space.canonical(n, v) for n, v in self.fixed.items()}
        self.points = [{n: self.space.canonical(n, v) for n, v in p.items()} for p in self.points]
        self.columns = list(dict.fromkeys(n for p in self.points for n in p))
        base = {n: self.space.canonical(n, v) for n, v in case_parameters(CASES[self.case]).items()}
        self.shipment = self.space.shipment()
        digest = self.shipment.fmus.digest
        self.tasks, seen = [], set()
        for p in self.points:
            overrides = {**self.fixed, **p}
            full = {**base, **overrides}
            key = hashlib.sha256(
                _canonical_json(dict(parameters=full, stop_time=self.stop_time, step=self.step, fmus=digest)).encode()
            ).hexdigest()[:16]
            if key in seen:  # a design may repeat a point (e.g. a list design); run it once
                continue
            seen.add(key)
            self.tasks.append(Task(key, self.case, p, overrides, self.stop_time, self.step, self.shipment.fmus))

    @property
    def journal(self):
        return self.out / "journal.jsonl"

    def finished(self) -> dict:
        """key -> the last journal row of that key."""
        rows = {}
        if self.journal.is_file():
            with open(self.journal) as f:
                for line in f:
                    line = line.strip()
                    if line:
                        try:
                            row = json.loads(line)
                        except json.JSONDecodeError:  # a line cut by a kill mid-write
                            continue
                        rows[row["key"]] = row
        return rows

    def pending(self, retry_failed=False, done=None) -> list[Task]:
        """The tasks to run: never run, lost by the cluster, or (retry_failed) failed."""
        done = self.finished() if done is None else done
        return [
            t
            for t in self.tasks
            if t.key not in done or done[t.key]["status"] == "lost" or (retry_failed and done[t.key]["status"] != "ok")
        ]

    def run(self, client=None, progress=True, retry_failed=False) -> list[dict]:
        """Runs the points not finished yet (serially when `client` is None, else on the Dask
        client), appends them to the journal, writes results.csv; returns this sweep's rows in
        design order (points that did not finish, e.g. after Ctrl-C, are missing)."""
        self.out.mkdir(parents=True, exist_ok=True)
        done = self.finished()
        todo = self.pending(retry_failed, done)
        self.computed = 0
        if todo:
            log.info(
                "%d of %d points to run (%d finished before)", len(todo), len(self.tasks), len(self.tasks) - len(todo)
            )
        if self.journal.is_file() and self.journal.stat().st_size:
            with open(self.journal, "rb") as f:
                f.seek(-1, os.SEEK_END)
                cut = f.read(1) != b"\n"
            if cut:  # a line cut by a kill: end it, so that the next row starts on a line of its own
                with open(self.journal, "a") as f:
                    f.write("\n")
        try:
            with open(self.journal, "a") as journal, _progress(len(todo), progress, self.case) as bar:
                for row in execute(todo, client, self.shipment):
                    journal.write(_canonical_json(row) + "\n")
                    journal.flush()
                    done[row["key"]] = row
                    self.computed += 1
                    bar.update(1)
                    if row["status"] != "ok":
                        bar.write(
                            f"sweep: point {row['point']} {'failed' if row['status'] == 'error' else 'lost'}: "
                            f"{row['error'].splitlines()[0]}",
                            file=sys.stderr,
                        )
        finally:
            rows = [done[t.key] for t in self.tasks if t.key in done]
            write_table(self.out / "results.csv", rows, self.columns)
        return rows


# ---- command line -----------------------------------------------------------------------------------------


def add_execution_arguments(p):
    g = p.add_mutually_exclusive_group()
    g.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    g.add_argument("--scheduler", metavar="ADDRESS", help="use a running Dask cluster (e.g. tcp://host:8786)")
    g.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: the cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--retry-failed", action="store_true", help="run the points that failed before again")
    p.add_argument("--fmu-dir", default=None, help="folder of the FMUs (default fmus/)")


def add_arguments(p):
    p.add_argument("case", choices=list(CASES))
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="a sweep axis, repeatable: NAME is instance.variable (or a+b linked: one axis setting both); "
        "SPEC is A:B:N (N values from A to B), v1,v2,... (a list, enumeration item names allowed), "
        "or uniform:A:B / normal:MEAN:SD with --design mc",
    )
    p.add_argument(
        "--design",
        choices=("grid", "list", "mc"),
        default="grid",
        help="grid: full factorial (default); list: the value lists zipped; mc: Monte Carlo",
    )
    p.add_argument("--points", metavar="CSV", help="a list design from a CSV file (header: parameter names)")
    p.add_argument("--samples", type=int, default=100, help="Monte Carlo samples (default 100)")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="INST.PARAM=VALUE",
        help="a fixed override for every point (as in simulate), repeatable",
    )
    p.add_argument("--stop", type=float, default=3.0, help="stop time [s] (default 3)")
    p.add_argument("--step", type=float, default=1e-4, help="communication step [s] (default 1e-4)")
    p.add_argument("--out", default=str(REPO / "results" / "sweep"), help="output folder (default results/sweep)")
    p.add_argument("--metrics", default=",".join(PLOT_METRICS), help="metrics to plot, comma-separated")
    p.add_argument("--no-plot", action="store_true")
    add_execution_arguments(p)


def points_from_args(args) -> list[dict]:
    if args.points:
        if args.param:
            raise ValueError("give either --points or --param")
        return read_points_csv(args.points)
    axes = {}
    for item in args.param:
        name, sep, spec = item.partition("=")
        if not sep or "." not in name:
            raise ValueError(f"--param expects instance.variable=SPEC, got {item!r}")
        axes[name.strip()] = parse_axis(spec.strip())
    if not axes:
        raise ValueError("no sweep axis: give --param NAME=SPEC (or --points CSV)")
    dist = {n: a for n, a in axes.items() if isinstance(a, tuple)}
    if args.design == "mc":
        if len(dist) != len(axes):
            raise ValueError("--design mc needs every --param as uniform:A:B or normal:MEAN:SD")
        return design_monte_carlo(dist, args.samples, args.seed)
    if dist:
        raise ValueError(f"{', '.join(dist)}: a distribution needs --design mc")
    return (design_grid if args.design == "grid" else design_list)(axes)


def run_sweep(sweep: Sweep, args):
    """Runs `sweep` the way the execution arguments say; returns its rows."""
    return run_sweeps([sweep], args)[0]


def run_sweeps(sweeps: list, args) -> list:
    """Runs the sweeps one after the other on one Dask client (or serially) the way the execution
    arguments say; returns the rows of each."""
    progress = not args.no_progress
    if args.serial:
        try:
            return [s.run(None, progress=progress, retry_failed=args.retry_failed) for s in sweeps]
        finally:
            close_runners()
    if not any(s.pending(args.retry_failed) for s in sweeps):  # nothing to run: no cluster to start
        return [s.run(None, progress=False) for s in sweeps]
    with dask_client(args.scheduler, args.workers) as client:
        return [s.run(client, progress=progress, retry_failed=args.retry_failed) for s in sweeps]


def summary(sweep, rows):
    failed = sum(r["status"] == "error" for r in rows)
    lost = sum(r["status"] == "lost" for r in rows)
    return (
        f"sweep {sweep.case}: {len(rows)} of {len(sweep.tasks)} points in {sweep.out}/results.csv "
        f"({sweep.computed} computed now, {len(rows) - sweep.computed} from before, {failed} failed"
        + (f", {lost} lost by the cluster: they run again next time)" if lost else ")")
    )


def main(args) -> int:
    from .runner import parse_set

    try:
        sweep = Sweep(
            args.case,
            points_from_args(args),
            args.out,
            fixed=parse_set(args.set),
            stop_time=args.stop,
            step=args.step,
            fmu_dir=args.fmu_dir,
        )
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"dct sweep: {e}", file=sys.stderr)
        return 2
    rows = run_sweep(sweep, args)
    if not args.no_plot and rows:
        plot(
            sweep.out / "sweep.png",
            rows,
            sweep.columns,
            [m for m in args.metrics.split(",") if m],
            title=f"{args.case}: {len(rows)} points",
        )
    print(summary(sweep, rows))
    return 0
