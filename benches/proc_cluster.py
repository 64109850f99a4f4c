"""A Dask cluster of separate programs on this machine: `dask scheduler` and N
`dask worker --no-nanny --nthreads 1`, each started in a folder of its own (its working
directory, HOME and Dask local directory), from a given venv's bin folder. What a cluster of
hosts looks like to the client, without the hosts: used by the no-shared-file-system test
(tests/python/test_cluster.py) and by the dispatch benchmark (benches/sweep_bench.py --external).
"""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import time


class ProcessCluster:
    """Start with `with ProcessCluster(bin_dir, base, workers) as c:`; c.address is the
    scheduler's, c.workers the worker processes (Popen). `wrap(cmd) -> cmd` may wrap each worker's
    command (e.g. in a mount namespace); `env` is the programs' environment (HOME is set per
    program), plus the Dask settings of dct.sweep.execution.WORKER_CONFIG for long-lived workers."""

    def __init__(self, bin_dir, base, workers=2, wrap=None, env=None):
        self.bin_dir, self.base = pathlib.Path(bin_dir), pathlib.Path(base)
        self.n_workers, self.wrap = workers, wrap or (lambda cmd: cmd)
        from dct.sweep.execution import worker_environment

        self.env = {**(os.environ if env is None else env), **worker_environment()}
        self.procs, self.logs, self.workers = [], [], []

    def __enter__(self):
        try:
            self._start_all()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()

    def _start_all(self):
        address_file = self.base / "scheduler" / "scheduler.json"
        self._start(
            "scheduler",
            [
                self.bin_dir / "dask",
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                address_file,
            ],
        )
        deadline = time.monotonic() + 60
        while not address_file.is_file():
            if time.monotonic() > deadline or self.procs[0].poll() is not None:
                raise RuntimeError(f"the scheduler did not start:\n{self.output()}")
            time.sleep(0.1)
        self.address = json.loads(address_file.read_text())["address"]
        for i in range(self.n_workers):
            folder = self.base / f"worker{i}"
            self.workers.append(
                self._start(
                    folder.name,
                    self.wrap(
                        [
                            self.bin_dir / "dask",
                            "worker",
                            self.address,
                            "--no-nanny",
                            "--nthreads",
                            "1",
                            "--name",
                            f"w{i}",
                            "--local-directory",
                            folder / "scratch",
                            "--no-dashboard",
                        ]
                    ),
                )
            )

    def _start(self, name, cmd):
        folder = self.base / name
        folder.mkdir(parents=True, exist_ok=True)
        self.logs.append(folder / "log.txt")
        with open(folder / "log.txt", "w") as log:
            proc = subprocess.Popen(
                [str(c) for c in cmd],
                cwd=folder,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=dict(self.env, HOME=str(folder)),
                start_new_session=True,
            )
        self.procs.append(proc)
        return proc

    def output(self):
        """The tail of every program's log (for a failure message)."""
        return "\n".join(f"--- {p}\n{p.read_text()[-3000:]}" for p in self.logs if p.is_file())

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
