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
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import logging
import math
import os
import pathlib
import socket
import sys
import time
import uuid
from dataclasses import dataclass, field

import numpy as np

from .fmustore import FmuSet, FmuShipment
from .system import CASES, REPO, SYSTEMS, case_parameters, did_you_mean, fmu_path

log = logging.getLogger("dct.sweep")

#: Columns that measure time or place, not the model: excluded when runs are compared.
TIMING_COLUMNS = ("wall_time", "real_time_factor", "t_run", "t_cpu", "t_sim", "t_metrics", "worker")
#: Metrics plotted by default.
PLOT_METRICS = (
    "shift_duration",
    "inertia_phase_duration",
    "torque_hole_pct",
    "max_abs_jerk",
    "post_lockup_pp_wheel",
    "post_lockup_pp_vehicle",
    "clutch1_friction_energy",
    "clutch2_friction_energy",
)
SIGNIFICANT_DIGITS = 12


# ---- parameter names and canonical values ---------------------------------------------------------


class ParameterSpace:
    """The settable variables of a system's FMUs (parameters and input start values), read from the
    FMU files' model descriptions, and the canonical form of a value for each."""

    def __init__(self, system: str, fmu_dir=None):
        from fmpy import read_model_description

        self.system = SYSTEMS[system]
        self.files = {model: fmu_path(model, fmu_dir) for model in set(self.system.instances.values())}
        self.variables = {}
        for inst, model in self.system.instances.items():
            if not self.files[model].is_file():
                raise FileNotFoundError(
                    f"{self.files[model]} does not exist (build it: cargo run --release --bin package)"
                )
            md = read_model_description(str(self.files[model]))
            for v in md.modelVariables:
                if v.causality in ("parameter", "input"):
                    self.variables[f"{inst}.{v.name}"] = v

    def shipment(self) -> FmuShipment:
        """The FMU files' bytes and SHA-256, read once (what a sweep hashes and ships)."""
        if not hasattr(self, "_shipment"):
            self._shipment = FmuShipment.read(self.files)
        return self._shipment

    def fmu_digest(self) -> str:
        return self.shipment().fmus.digest

    def variable(self, name):
        try:
            return self.variables[name]
        except KeyError:
            inst, _, var = name.partition(".")
            if inst not in self.system.instances:
                known = self.system.instances
                raise KeyError(
                    f"'{name}': no instance '{inst}' in {self.system.name} (instances: "
                    f"{', '.join(known)}){did_you_mean(inst, known)}"
                ) from None
            own = [n.partition(".")[2] for n in self.variables if n.partition(".")[0] == inst]
            raise KeyError(
                f"'{name}' is not a parameter or input of {inst} ({self.system.instances[inst]})"
                f"{did_you_mean(var, own)}"
            ) from None

    def canonical(self, name, value):
        """The value as it is keyed and stored. Range checks are left to the FMU (a value outside
        [min, max] is a failed run, recorded like any other)."""
        from .runner import enum_value, parse_bool

        v = self.variable(name)
        if v.type == "Real":
            x = float(value)
            return float(f"{x:.{SIGNIFICANT_DIGITS}g}") if math.isfinite(x) else x
        if v.type == "Integer":
            return enum_value(v, value)
        if v.type == "Enumeration":
            number = enum_value(v, value)
            names = {int(i.value): i.name for i in v.declaredType.items}
            return names.get(number, number)  # an unknown number stays a number: the FMU rejects it
        if v.type == "Boolean":
            return parse_bool(value)
        return str(value)

    def numeric_nominal(self, name, case):
        """The value `name` has in `case` (its case parameter, else the FMU's start value)."""
        params = case_parameters(CASES[case])
        if name in params:
            return float(params[name])
        return float(self.variable(name).start)


def _expand(name):
    """'a.x+b.x' (linked: one axis, the same value for both) -> ['a.x', 'b.x']."""
    return [n.strip() for n in name.split("+") if n.strip()]


# ---- designs ------------------------------------------------------------------------------------------


def design_grid(axes: dict) -> list[dict]:
    """Full factorial: {name: [values]} -> every combination (the last axis varies fastest)."""
    names = list(axes)
    return [
        {n: v for name, v in zip(names, combo) for n in _expand(name)}
        for combo in itertools.product(*(axes[n] for n in names))
    ]


def design_list(axes: dict) -> list[dict]:
    """Explicit points: the value lists zipped (all the same length)."""
    lengths = {len(v) for v in axes.values()}
    if len(lengths) > 1:
        raise ValueError(f"a list design needs value lists of one length, got {sorted(lengths)}")
    names = list(axes)
    return [{n: v for name, v in zip(names, row) for n in _expand(name)} for row in zip(*(axes[n] for n in names))]


def design_monte_carlo(distributions: dict, samples: int, seed: int) -> list[dict]:
    """Seeded Monte Carlo: {name: ("uniform", lo, hi) | ("normal", mean, sd)}; numpy's PCG64 with
    `seed`, one draw per axis per sample in axis order, so the same seed gives the same points."""
    rng = np.random.Generator(np.random.PCG64(seed))
    draws = {}
    for name, (kind, a, b) in distributions.items():
        if kind == "uniform":
            draws[name] = rng.uniform(a, b, samples)
        elif kind == "normal":
            draws[name] = rng.normal(a, b, samples)
        else:
            raise ValueError(f"{name}: unknown distribution '{kind}' (uniform, normal)")
    return [{n: float(draws[name][i]) for name in distributions for n in _expand(name)} for i in range(samples)]


def parse_axis(spec: str):
    """'a:b:n' -> n values from a to b (linspace); 'v1,v2,...' -> the list (numbers or enumeration
    item names); 'uniform:lo:hi' / 'normal:mean:sd' -> a Monte Carlo distribution."""
    parts = spec.split(":")
    if parts[0] in ("uniform", "normal"):
        if len(parts) != 3:
            raise ValueError(f"'{spec}': expected {parts[0]}:A:B")
        return (parts[0], float(parts[1]), float(parts[2]))
    if len(parts) == 3:
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
        if n < 1:
            raise ValueError(f"'{spec}': the count must be at least 1")
        return [float(x) for x in np.linspace(a, b, n)]
    if len(parts) != 1:
        raise ValueError(f"'{spec}': expected A:B:N, a comma-separated list, uniform:A:B or normal:MEAN:SD")
    return [s.strip() for s in spec.split(",") if s.strip()]


def read_points_csv(path) -> list[dict]:
    """A list design from a CSV file: the header names the parameters, each row is a point, a blank
    cell leaves that parameter at the case's value."""
    import csv

    with open(path, newline="") as f:
        return [
            {n: v for name, v in row.items() if v not in ("", None) for n in _expand(name)} for row in csv.DictReader(f)
        ]


# ---- tasks and the worker side ---------------------------------------------------------------------


@dataclass(frozen=True)
class Task:
    """One run, everything a worker needs (picklable)."""

    key: str
    case: str
    point: dict  # the sweep's own parameters of this run (canonical)
    overrides: dict  # fixed overrides + point, applied over the case's parameters
    stop_time: float
    step: float
    fmus: FmuSet  # the FMU files by SHA-256 (their bytes are shipped apart: dct/fmustore.py)


_RUNNERS: dict = {}  # (system, FmuSet digest) -> ReusingRunner: this process's cache (module docstring)
#: FMU sets a worker keeps runners for: a long-lived worker that serves sweeps of rebuilt FMUs
#: frees the oldest instead of holding every version for days.
RUNNER_CACHE_SIZE = 4


def _runner(system, fmus: FmuSet):
    from .runner import ReusingRunner

    key = (system, fmus.digest)
    if key not in _RUNNERS:
        runner = ReusingRunner(system, files=fmus.paths())
        while len(_RUNNERS) >= RUNNER_CACHE_SIZE:
            _RUNNERS.pop(next(iter(_RUNNERS))).close()
        _RUNNERS[key] = runner
    return _RUNNERS[key]


def close_runners():
    """Frees this process's cached runners (their instances and extracted FMUs)."""
    while _RUNNERS:
        _RUNNERS.popitem()[1].close()


def cache_info():
    """{"system fmu-digest": instances created} of this process's cache (to check FMUs load once)."""
    return {f"{s} {d[:12]}": r.instances_created for (s, d), r in _RUNNERS.items()}


def run_task(task: Task) -> dict:
    """Runs one point; never raises: a failure is a row with status "error"."""
    from .metrics import shift_metrics
    from .runner import simulate_case

    t0, cpu0 = time.perf_counter(), time.process_time()
    row = dict(key=task.key, case=task.case, status="ok", error="", point=task.point, metrics={})
    try:
        runner = _runner(CASES[task.case].system, task.fmus)
        res = simulate_case(task.case, task.overrides, stop_time=task.stop_time, step=task.step, runner=runner)
        t1 = time.perf_counter()
        row["metrics"] = shift_metrics(res)
        row["t_metrics"] = time.perf_counter() - t1
        row["t_sim"] = res.info["wall_time"]
    except Exception as e:
        row["status"] = "error"
        row["error"] = f"{type(e).__name__}: {e}"
    row["t_run"] = time.perf_counter() - t0
    row["t_cpu"] = time.process_time() - cpu0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# ---- the sweep ------------------------------------------------------------------------------------------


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


@contextlib.contextmanager
def _progress(total, enabled, desc):
    from tqdm import tqdm

    bar = tqdm(
        total=total,
        disable=not enabled or total == 0,
        file=sys.stderr,
        unit="run",
        desc=desc,
        dynamic_ncols=True,
        smoothing=0.1,
    )
    try:
        yield bar
    finally:
        bar.close()


def execute(tasks, client=None, shipment: FmuShipment | None = None):
    """Yields the row of each task as it finishes: in order in this process without a client,
    in completion order on a Dask client. `shipment` holds the bytes of the tasks' FMUs: installed
    in this process, or shipped to every worker of the cluster (dct/fmustore.py) before the first
    task. A task the cluster lost (its worker died...) is a row of status "lost"."""
    if client is None:
        if shipment is not None:
            shipment.install_local()
        for t in tasks:
            yield run_task(t)
        return
    from dask.distributed import as_completed

    if shipment is not None:
        shipment.ship(client)

    nonce = uuid.uuid4().hex[:8]  # a fresh Dask key per submission: a long-lived cluster keeps none stale
    futures = {client.submit(run_task, t, key=f"dct-sweep-{t.key}-{nonce}", pure=False): t for t in tasks}
    try:
        for future in as_completed(futures):
            t = futures[future]
            try:
                row = future.result()
            except Exception as e:
                row = dict(
                    key=t.key, case=t.case, status="lost", error=f"{type(e).__name__}: {e}", point=t.point, metrics={}
                )
            future.release()
            yield row
    finally:
        for future in futures:  # Ctrl-C or a closed generator: cancel what has not run
            if not future.done():
                future.cancel()


def _worker_env():
    """The environment LocalCluster's worker processes inherit: this package's folder on
    PYTHONPATH, so that they import dct.sweep for run_task even when this process put it on
    sys.path itself (an installed package needs nothing)."""
    here = str(pathlib.Path(__file__).resolve().parents[1])
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if here not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join([here, *paths])


class DaskMissing(ImportError):
    """A sweep needs Dask (the [sweep] extra) and it is not installed."""


#: Dask settings for workers that run thousands of tasks (measured: docs/SWEEPS.md "Figures").
#: Dask's statistical profiler samples each worker's stack every 10 ms and keeps the call trees:
#: with it a worker grew ≈ 7.6 kB per short run, without it ≈ 1 kB (a sweep has no use for it;
#: it costs CPU too). Dask also keeps a debugging log of every task's transitions per worker,
#: bounded by log-length (default 10 000 entries, full only after ~2 000 tasks); 1 000 still
#: serves `worker.story(key)`. LocalCluster's workers get these (the nanny hands them the
#: config); a cluster's workers take them from their environment
#: (DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False, DASK_DISTRIBUTED__ADMIN__LOG_LENGTH=1000,
#: DASK_DISTRIBUTED__ADMIN__LOW_LEVEL_LOG_LENGTH=100) or a Dask config file.
WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.log-length": 1000,
    "distributed.admin.low-level-log-length": 100,
}


def worker_environment() -> dict:
    """WORKER_CONFIG as the environment variables Dask reads (DASK_DISTRIBUTED__...)."""
    return {
        "DASK_" + key.upper().replace(".", "__").replace("-", "_"): str(value) for key, value in WORKER_CONFIG.items()
    }


@contextlib.contextmanager
def dask_client(scheduler=None, workers=None):
    """A Dask client: on the running cluster at `scheduler` (its scheduler and workers need this
    package installed, `pip install dct-fmu[sweep]`; the FMUs travel with the work), else on a
    LocalCluster of `workers` processes (default: the cores), one thread each."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise DaskMissing(f"Dask is not installed ({e}): pip install 'dct-fmu[sweep]', or run with --serial") from e

    if scheduler:
        with Client(scheduler) as client:
            yield client
        return
    import dask

    _worker_env()
    logging.getLogger("distributed").setLevel(logging.WARNING)  # the scheduler runs in this process
    n = workers or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()) or 1
    with (
        dask.config.set(WORKER_CONFIG),
        LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


# ---- the table and the plot -------------------------------------------------------------------------


def flatten(row, columns):
    """A journal row as one flat record: parameters (None when the point does not set it), metrics."""
    out = dict(key=row["key"], case=row["case"], status=row["status"])
    for c in columns:
        out[c] = row["point"].get(c)
    out.update(row.get("metrics", {}))
    for c in ("t_run", "t_cpu", "t_sim", "t_metrics", "worker", "error"):
        out[c] = row.get(c, "")
    return out


def write_table(path, rows, columns):
    """results.csv at `path`, and results.parquet beside it when pyarrow is installed."""
    import csv

    flat = [flatten(r, columns) for r in rows]
    header = list(dict.fromkeys(k for r in flat for k in r))
    tmp = pathlib.Path(str(path) + ".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header, restval="")
        w.writeheader()
        for r in flat:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
    os.replace(tmp, path)
    write_parquet(pathlib.Path(path).with_suffix(".parquet"), flat, header)


def write_parquet(path, flat, header):
    """The table as Parquet (pyarrow, the [parquet] extra; nothing without it). A column is
    float64 when its values are numbers (Integers of a point included), bool when they are
    booleans, else string; a blank (a parameter the point leaves at the case's value, a metric of
    a failed run) is null, so pandas reads NaN/None where the CSV has an empty cell."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return
    arrays = {}
    for name in header:
        values = [None if r.get(name) in ("", None) else r[name] for r in flat]
        present = [v for v in values if v is not None]
        if present and all(isinstance(v, bool) for v in present):
            arrays[name] = pa.array(values, pa.bool_())
        elif present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
            arrays[name] = pa.array([None if v is None else float(v) for v in values], pa.float64())
        else:
            arrays[name] = pa.array([None if v is None else str(v) for v in values], pa.string())
    tmp = pathlib.Path(str(path) + ".tmp")
    pq.write_table(pa.table(arrays), tmp)
    os.replace(tmp, path)


def varying(rows, columns):
    """The parameter columns that take more than one value among the rows, less those equal to
    an earlier one in every row (the second column of a linked axis a+b)."""
    out = []
    for c in columns:
        values = [json.dumps(r["point"].get(c)) for r in rows]
        if len(set(values)) > 1 and not any(values == [json.dumps(r["point"].get(o)) for r in rows] for o in out):
            out.append(c)
    return out


def _is_grid(rows, var):
    """Two parameters set in every row, every combination once: a full-factorial grid."""
    if len(var) != 2 or any(r["point"].get(v) is None for r in rows for v in var):
        return False
    xs, ys = ({json.dumps(r["point"][v]) for r in rows} for v in var)
    pairs = {(json.dumps(r["point"][var[0]]), json.dumps(r["point"][var[1]])) for r in rows}
    return len(pairs) == len(rows) == len(xs) * len(ys)


def plot(path, rows, columns, metrics=PLOT_METRICS, title=None):
    """One parameter: each metric against it (failed points as red crosses on the axis). Two
    parameters of a full grid: a heat map per metric. Otherwise each metric against each varying
    parameter (scatter)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    var = varying(rows, columns) or columns[:1]
    ok = [r for r in rows if r["status"] == "ok"]
    metrics = [m for m in metrics if any(m in r["metrics"] for r in ok)] or list(PLOT_METRICS)
    grid2 = _is_grid(rows, var)
    ncol = 2 if len(metrics) > 1 else 1
    nrow = math.ceil(len(metrics) / ncol)
    if len(var) == 1 or grid2:
        fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.0 * nrow), squeeze=False)
        for ax, m in zip(axes.flat, metrics):
            (_heatmap if grid2 else _curve)(ax, rows, var, m)
    else:
        fig, axes = plt.subplots(len(metrics), len(var), figsize=(3.2 * len(var), 2.4 * len(metrics)), squeeze=False)
        for i, m in enumerate(metrics):
            for j, p in enumerate(var):
                _curve(axes[i, j], rows, [p], m, line=False)
    for ax in list(axes.flat)[len(metrics) :] if (len(var) == 1 or grid2) else []:
        ax.set_visible(False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _positions(values):
    """Numeric axis positions of parameter values (enumeration names -> 0, 1, ...) and tick labels."""
    try:
        return [float(v) for v in values], None
    except (TypeError, ValueError):
        labels = sorted({str(v) for v in values})
        return [labels.index(str(v)) for v in values], labels


def _curve(ax, rows, var, metric, line=True):
    p = var[0]
    pts = sorted(
        ((r["point"].get(p), r) for r in rows if r["point"].get(p) is not None),
        key=lambda x: str(x[0]) if isinstance(x[0], str) else x[0],
    )
    xs, labels = _positions([v for v, _ in pts])
    good = [(x, r["metrics"].get(metric)) for x, (_, r) in zip(xs, pts) if r["status"] == "ok"]
    bad = [x for x, (_, r) in zip(xs, pts) if r["status"] != "ok"]
    if good:
        gx, gy = zip(*[(x, float(y)) for x, y in good if y is not None])
        ax.plot(gx, gy, "o-" if line else "o", ms=3, lw=1)
    if bad:
        ax.plot(bad, [ax.get_ylim()[0]] * len(bad), "rx", ms=6, label="failed")
        ax.legend(fontsize=7)
    if labels:
        ax.set_xticks(range(len(labels)), labels)
    else:
        from matplotlib.ticker import MaxNLocator

        ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.tick_params(labelsize=7)
    ax.set_xlabel(p, fontsize=8)
    ax.set_ylabel(metric, fontsize=8)
    ax.grid(True, alpha=0.3)


def _heatmap(ax, rows, var, metric):
    xs = sorted({r["point"][var[0]] for r in rows}, key=lambda v: (isinstance(v, str), v))
    ys = sorted({r["point"][var[1]] for r in rows}, key=lambda v: (isinstance(v, str), v))
    z = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        if r["status"] == "ok" and r["metrics"].get(metric) is not None:
            z[ys.index(r["point"][var[1]]), xs.index(r["point"][var[0]])] = float(r["metrics"][metric])
    im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
    ax.figure.colorbar(im, ax=ax)
    step_x, step_y = max(1, len(xs) // 8), max(1, len(ys) // 8)
    ax.set_xticks(
        range(0, len(xs), step_x), [f"{v:g}" if not isinstance(v, str) else v for v in xs[::step_x]], fontsize=7
    )
    ax.set_yticks(
        range(0, len(ys), step_y), [f"{v:g}" if not isinstance(v, str) else v for v in ys[::step_y]], fontsize=7
    )
    ax.set_xlabel(var[0], fontsize=8)
    ax.set_ylabel(var[1], fontsize=8)
    ax.set_title(metric, fontsize=9)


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
