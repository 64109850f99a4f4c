"""A sweep's unit of work (sweep.py docstring, "Execution"): the Task, picklable, that names its
FMUs by SHA-256 only, and run_task, what a worker (or the serial sweep) runs for it, on the
ReusingRunner this process keeps per (system, FMU set)."""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass

from ..system.definition import CASES
from .fmustore import FmuSet


@dataclass(frozen=True)
class Task:
    """One run, everything a worker needs (picklable)."""

    key: str
    case: str
    point: dict  # the sweep's own parameters of this run (canonical)
    overrides: dict  # fixed overrides + point, applied over the case's parameters
    stop_time: float
    step: float
    fmus: FmuSet  # the FMU files by SHA-256 (their bytes are shipped apart: fmustore.py)


_RUNNERS: dict = {}  # (system, FmuSet digest) -> ReusingRunner: this process's cache (sweep.py docstring)
#: FMU sets a worker keeps runners for: a long-lived worker that serves sweeps of rebuilt FMUs
#: frees the oldest instead of holding every version for days.
RUNNER_CACHE_SIZE = 4


def _runner(system, fmus: FmuSet):
    from ..cosim.runner import ReusingRunner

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
    from ..analysis.metrics import shift_metrics
    from ..cosim.runner import simulate_case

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
