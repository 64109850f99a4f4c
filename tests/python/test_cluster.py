"""A sweep on a real Dask cluster that shares no file system with the client (docs/SWEEPS.md,
"On a cluster"): a scheduler and two workers started as programs of their own (`dask scheduler`,
`dask worker --no-nanny`) from a venv that has the package installed and not the checkout, each
with a working directory and HOME of its own. Where mount namespaces are available (`unshare -m`,
root here), each worker runs in one with an empty tmpfs over the whole checkout and over the
client's FMU folder, so it cannot read either; in any case the client deletes its FMU folder once
the sweep has read it. The results must be bit-identical to the serial sweep's, and a worker
killed mid-sweep must lose no point: its task runs again on the other worker.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import REPO, clean_env

sys.path.insert(0, str(REPO / "python"))
sys.path.insert(0, str(REPO / "benches"))

from dct.sweep.design import design_grid
from dct.sweep.sweep import Sweep
from dct.sweep.task import close_runners
from proc_cluster import ProcessCluster
from test_sweep import model_part

SHORT = {"controller.shift_start_time": 0.1}
STOP = 0.95
AXES = {
    "controller.torque_estimate_gain": [0.9, 0.95, 1.0, 10.5, 1.05, 1.1],
    "controller.strategy": ["speed", "speed_torque"],
}  # 12 points, 2 of them failing (10.5 > max 10)


def _namespaces_work():
    if shutil.which("unshare") is None:
        return False
    probe = subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs none /mnt"], capture_output=True, check=False)
    return probe.returncode == 0


def _hidden(cmd, hide):
    """`cmd` in a mount namespace of its own with an empty tmpfs over each folder of `hide`."""
    mounts = " && ".join(f"mount -t tmpfs -o size=1m none '{p}'" for p in hide)
    return ["unshare", "-m", "sh", "-c", f'{mounts} && exec "$@"', "sh", *map(str, cmd)]


@pytest.fixture(scope="module")
def serial_rows(tmp_path_factory):
    s = Sweep("balanced", design_grid(AXES), tmp_path_factory.mktemp("serial"), fixed=SHORT, stop_time=STOP)
    try:
        return s.run(None, progress=False)
    finally:
        close_runners()


def test_sweep_on_workers_without_shared_files_equals_serial_and_survives_a_killed_worker(
    installed, serial_rows, tmp_path
):
    from dask.distributed import Client

    def worker_view(checkout, client_fmus):
        """What a worker sees: where its dct comes from, whether the checkout and the client's
        FMU folder are readable, its FMU files (by SHA-256), its cwd and HOME. (A local function:
        cloudpickle sends it by value, the workers cannot import this test module.)"""
        import dask

        import dct
        from dct.sweep import fmustore

        return dict(
            dct=dct.__file__,
            checkout=os.path.exists(os.path.join(checkout, "Cargo.toml")),
            client_fmus=os.path.exists(client_fmus),
            store=fmustore.store(),
            cwd=os.getcwd(),
            home=os.environ.get("HOME"),
            profiler=dask.config.get("distributed.worker.profile.enabled"),
        )

    _, bin_dir = installed
    client_fmus = tmp_path / "client_fmus"
    shutil.copytree(REPO / "fmus", client_fmus, ignore=shutil.ignore_patterns("*.ssp", "*.md"))
    hide = [REPO, client_fmus] if _namespaces_work() else []
    cluster = ProcessCluster(
        bin_dir, tmp_path, workers=2, wrap=(lambda cmd: _hidden(cmd, hide)) if hide else None, env=clean_env()
    )
    with cluster, Client(cluster.address, timeout=60) as client:
        client.wait_for_workers(2, timeout=60)
        sweep = Sweep("balanced", design_grid(AXES), tmp_path / "out", fixed=SHORT, stop_time=STOP, fmu_dir=client_fmus)
        shutil.rmtree(client_fmus)  # read once by the client: from here on nobody can open it
        result = {}
        runner = threading.Thread(target=lambda: result.update(rows=sweep.run(client, progress=False)))
        runner.start()
        deadline = time.monotonic() + 120
        while not (sweep.journal.is_file() and len(sweep.journal.read_text().splitlines()) >= 2):
            assert time.monotonic() < deadline, cluster.output()
            time.sleep(0.05)
        views = client.run(worker_view, str(REPO), str(client_fmus))
        cluster.workers[0].send_signal(signal.SIGKILL)  # mid-sweep: it holds a task now
        at_kill = len(sweep.journal.read_text().splitlines())
        runner.join(timeout=300)
        assert not runner.is_alive()

    for view in views.values():
        assert not Path(view["dct"]).resolve().is_relative_to(REPO), view
        assert not view["client_fmus"], view
        assert set(view["store"]) == {sha for _, sha in sweep.shipment.fmus.files}, view
        assert all(Path(p).is_relative_to(Path(view["cwd"])) for p in view["store"].values()), view
        assert view["home"] == view["cwd"], view
        assert view["profiler"] is False, "the workers run with dct.sweep.execution.WORKER_CONFIG"
        if hide:
            assert not view["checkout"], view
    rows = result["rows"]
    assert [model_part(r) for r in rows] == [model_part(r) for r in serial_rows]
    assert sorted(r["status"] for r in rows).count("error") == 2
    journal = [json.loads(line) for line in sweep.journal.read_text().splitlines()]
    assert sorted(r["key"] for r in journal) == sorted(t.key for t in sweep.tasks), "one journal line per point"
    assert cluster.workers[0].returncode == -signal.SIGKILL, "the first worker was killed mid-sweep"
    # after the kill (allowing for two results already on their way) only the survivor delivers
    survivor = journal[-1]["worker"]
    assert len(journal) - at_kill >= 4 and all(r["worker"] == survivor for r in journal[at_kill + 2 :])
