"""A sweep worker runs for days: its memory must not grow with the number of runs. A fresh
interpreter runs short points through the worker's code path (dct.memory_bench.serial_series:
run_task on reused instances) and its RSS after a warm-up and at the end must differ by less than
a bound that a per-run leak of a few kB would break (the generated step loop's text kept in
linecache once per run left ≈ 37 kB per run). The 2 000-run figure is the benchmark's
(`python -m dct.memory_bench`, docs/SWEEPS.md)."""

import json
import subprocess
import sys

from conftest import REPO

RUNS, WARMUP = 200, 30
BOUND = 1_000_000  # bytes over RUNS runs: 5 kB per run


def test_worker_memory_does_not_grow_with_runs():
    code = (
        "import json; from dct.memory_bench import serial_series; "
        f"print(json.dumps(serial_series({RUNS}, 0.05, {WARMUP}, {RUNS // 4})))"
    )
    r = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=False,
        cwd=REPO,
        env={"PYTHONPATH": str(REPO / "python"), "PATH": "/usr/bin:/bin"},
    )
    assert r.returncode == 0, r.stderr
    series = json.loads(r.stdout.splitlines()[-1])
    assert [n for n, _ in series] == [0, 50, 100, 150, 200]
    growth = series[-1][1] - series[0][1]
    assert growth < BOUND, f"RSS grew by {growth / 1e3:.0f} kB over {RUNS} runs: {series}"
