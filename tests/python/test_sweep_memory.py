"""A sweep worker runs for days: its memory must not grow with the number of runs. A fresh
interpreter runs short points through the worker's code path (serial_series of
benches/memory_bench.py: run_task on reused instances) and its RSS after a warm-up and at the end
must differ by less than a bound that a per-run leak of a few kB would break (as the generated
step loop's text did when it was kept in linecache once per run). The 2 000-run series is the
benchmark's (`.venv/bin/python benches/memory_bench.py`, docs/PERFORMANCE.md)."""

import json
import os
import subprocess
import sys

from conftest import REPO

RUNS, WARMUP = 200, 30
BOUND = 1_000_000  # bytes over RUNS runs: 5 kB per run


def test_worker_memory_does_not_grow_with_runs():
    code = (
        "import json; from memory_bench import serial_series; "
        f"print(json.dumps(serial_series({RUNS}, 0.05, {WARMUP}, {RUNS // 4})))"
    )
    r = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=False,
        cwd=REPO,
        env={"PYTHONPATH": f"{REPO / 'python'}{os.pathsep}{REPO / 'benches'}", "PATH": "/usr/bin:/bin"},
    )
    assert r.returncode == 0, r.stderr
    series = json.loads(r.stdout.splitlines()[-1])
    assert [n for n, _ in series] == [0, 50, 100, 150, 200]
    growth = series[-1][1] - series[0][1]
    assert growth < BOUND, f"RSS grew by {growth / 1e3:.0f} kB over {RUNS} runs: {series}"
