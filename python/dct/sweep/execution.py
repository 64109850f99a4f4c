"""Running a sweep's tasks (sweep.py docstring, "Execution"): in this process, or on a Dask client
(a running cluster or a LocalCluster), with the progress bar and the Dask settings for workers
that run thousands of tasks."""

from __future__ import annotations

import contextlib
import logging
import os
import pathlib
import sys
import uuid

from .fmustore import FmuShipment
from .task import run_task


@contextlib.contextmanager
def progress_bar(total, enabled, desc):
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
    in this process, or shipped to every worker of the cluster (fmustore.py) before the first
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
    PYTHONPATH, so that they import dct.sweep.task for run_task even when this process put it on
    sys.path itself (an installed package needs nothing)."""
    here = str(pathlib.Path(__file__).resolve().parents[2])  # python/dct/sweep/execution.py: python/
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if here not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join([here, *paths])


class DaskMissing(ImportError):
    """A sweep needs Dask (the [sweep] extra) and it is not installed."""


#: Dask settings for workers that run thousands of tasks (docs/PERFORMANCE.md, "Sweeps": a worker's
#: memory with and without them). Dask's statistical profiler samples each worker's stack every
#: 10 ms and keeps the call trees, so a worker's memory grows with every task (a sweep has no use
#: for it; it costs CPU too). Dask also keeps a debugging log of every task's transitions per worker,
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
