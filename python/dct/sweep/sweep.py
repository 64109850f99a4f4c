"""Parameter sweeps of the DualClutchTransmission systems, serial or on Dask.

A sweep runs one case of dct/system/definition.py's CASES at many points; a point is {`instance.variable`: value}
over any FMU parameter (the names of `python -m dct simulate --set`), applied on top of the case's
parameters and the sweep's fixed overrides. Every run reports the docs/MODEL.md §5 metrics
(dct/analysis/metrics.py, shift_metrics).

Designs (design.py): full factorial (`grid`), explicit points (`list`), seeded Monte Carlo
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
worker's local directory (fmustore.py: no worker opens a client path, no shared file system).
Each worker process keeps one ReusingRunner per (system, FMU set) in the module-level cache
_RUNNERS (the last few FMU sets only): the FMUs are extracted and instantiated once per process
and re-run after fmi2Reset. The cache is per process by construction (module
state of the worker's interpreter); Dask workers are processes with one thread each (the FMUs hold
the GIL for most of a step's ctypes calls, and fmpy's logger proxy is process-global), so a
runner is never used by two threads. Serial execution uses the same function in this process.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import pathlib
import sys
from dataclasses import dataclass, field

from ..system.definition import CASES, case_parameters
from .design import ParameterSpace
from .execution import execute, progress_bar
from .table import write_table
from .task import Task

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
            with open(self.journal, "a") as journal, progress_bar(len(todo), progress, self.case) as bar:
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
