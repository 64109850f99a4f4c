"""Sweeps (python/dct/sweep/): instance reuse after fmi2Reset equals fresh instances bit for bit;
a sweep on a 2-worker Dask LocalCluster gives exactly the serial results; a re-run computes
nothing; failed points are recorded and leave the other points intact; keys are stable.

Short scenario to stay cheap: the shift command at 0.1 s instead of 2 s (the start is a steady
state, docs/MODEL.md §1.10), stop at 0.95 s (lock-up near 0.6 s plus the 0.3 s metric window).
"""

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.cosim.runner import ReusingRunner, Runner, simulate_case  # noqa: E402
from dct.sweep.design import ParameterSpace, design_grid, design_list, design_monte_carlo, parse_axis  # noqa: E402
from dct.sweep.execution import dask_client  # noqa: E402
from dct.sweep.plot import _is_grid, varying  # noqa: E402
from dct.sweep.sweep import Sweep  # noqa: E402
from dct.sweep.table import TIMING_COLUMNS  # noqa: E402
from dct.sweep.task import cache_info, close_runners, run_task  # noqa: E402
from dct.system.definition import FMU_DIR  # noqa: E402

SHORT = {"controller.shift_start_time": 0.1}
STOP = 0.95
GAIN = "controller.torque_estimate_gain"
# 4 gains x 2 strategies = 8 points; gain 10.5 is above the FMU's max (10): 2 failures.
AXES = {GAIN: [0.9, 1.0, 10.5, 1.1], "controller.strategy": ["speed", "speed_torque"]}


@pytest.fixture(scope="module", autouse=True)
def _built():
    missing = [m for m in ("Powertrain", "ClutchHydraulics", "ShiftController") if not (FMU_DIR / f"{m}.fmu").is_file()]
    if missing:
        pytest.fail(f"{', '.join(missing)} FMUs missing: run `cargo run --release --bin package` first")


def model_part(row):
    """A row without what measures time or place; floats compared through their exact repr."""
    m = {k: v for k, v in row["metrics"].items() if k not in TIMING_COLUMNS}
    return json.dumps(
        dict(key=row["key"], status=row["status"], error=row["error"], point=row["point"], metrics=m), sort_keys=True
    )


def new_sweep(out, axes=AXES):
    return Sweep("balanced", design_grid(axes), out, fixed=SHORT, stop_time=STOP)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    s = new_sweep(out)
    try:
        rows = s.run(None, progress=False)
    finally:
        close_runners()
    return out, s, rows


# ---- instance reuse ------------------------------------------------------------------------------------


def test_reset_and_rerun_is_bit_identical_to_fresh_instances():
    """Run B after run A (which changes parameters B leaves at their defaults, in every FMU) and
    after a run that failed while setting a parameter equals run B on fresh instances, every
    output at every step; and A again equals A fresh."""
    a = {
        **SHORT,
        GAIN: 1.07,
        "controller.fast_fill_time": 0.03,
        "clutch2_hydraulics.piston_area": 7e-3,
        "clutch1_hydraulics.supply_pressure": 2.2e6,
        "powertrain.vehicle_mass": 1800.0,
        "powertrain.damper_stiffness": 900.0,
    }
    b = dict(SHORT)
    bad = {**SHORT, "clutch1_hydraulics.bulk_modulus": -1.0}  # below its min: fails at fmi2SetReal
    fresh = {}
    for name, params in (("A", a), ("B", b)):
        with Runner("hydraulic") as r:
            fresh[name] = simulate_case("balanced", params, stop_time=STOP, runner=r)
    with ReusingRunner("hydraulic") as r:
        ra = simulate_case("balanced", a, stop_time=STOP, runner=r)
        with pytest.raises(Exception, match="bulk_modulus"):
            simulate_case("balanced", bad, stop_time=STOP, runner=r)
        rb = simulate_case("balanced", b, stop_time=STOP, runner=r)
        ra2 = simulate_case("balanced", a, stop_time=STOP, runner=r)
        assert r.instances_created == 4  # one per instance, for all four runs
    assert not np.array_equal(fresh["A"].data, fresh["B"].data, equal_nan=True)  # A really differs
    for got, want in ((ra, fresh["A"]), (rb, fresh["B"]), (ra2, fresh["A"])):
        assert got.names == want.names
        assert got.data.tobytes() == want.data.tobytes()
        assert got.info["parameters"] == want.info["parameters"]  # every parameter read back after the run


# ---- Dask against serial ---------------------------------------------------------------------------------


def test_dask_localcluster_matches_serial_bit_for_bit(serial, tmp_path):
    _, _s_serial, rows_serial = serial
    assert len(rows_serial) == 8
    d = new_sweep(tmp_path)
    with dask_client(workers=2) as client:
        rows = d.run(client, progress=False)
        loaded = client.run(cache_info)
    assert d.computed == 8
    assert [model_part(r) for r in rows] == [model_part(r) for r in rows_serial]
    assert len({r["worker"] for r in rows}) == 2, "both workers ran points"
    # each worker extracted and instantiated the FMUs once (4 instances) for all its runs
    assert sorted(v for info in loaded.values() for v in info.values()) == [4, 4]
    # the tables agree too, timing columns aside
    assert _table(tmp_path / "results.csv") == _table(serial[0] / "results.csv")


def _table(path):
    import csv

    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in csv.DictReader(f)]


def test_failed_points_are_recorded_and_do_not_sink_the_sweep(serial):
    _, _, rows = serial
    failed = [r for r in rows if r["status"] != "ok"]
    assert sorted(r["point"][GAIN] for r in failed) == [10.5, 10.5]
    for r in failed:
        assert "torque_estimate_gain = 10.5 is outside its range [0, 10]" in r["error"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 6
    for r in ok:  # the shift completed in every good point, after a failure on the same instances too
        assert math.isfinite(r["metrics"]["shift_duration"]) and r["metrics"]["end_gear"] == 4
    # a point after a failure equals the same point run alone on fresh instances
    after = next(r for r in rows if r["point"] == {GAIN: 1.1, "controller.strategy": "speed"})
    from dct.analysis.metrics import shift_metrics

    with Runner("hydraulic") as runner:
        res = simulate_case(
            "balanced", {**SHORT, GAIN: 1.1, "controller.strategy": "speed"}, stop_time=STOP, runner=runner
        )
    m = {k: v for k, v in shift_metrics(res).items() if k not in TIMING_COLUMNS}
    assert json.dumps(m, sort_keys=True) == json.dumps(
        {k: v for k, v in after["metrics"].items() if k not in TIMING_COLUMNS}, sort_keys=True
    )


# ---- resume and keys ------------------------------------------------------------------------------------


def test_rerun_computes_nothing_and_extension_computes_only_new_points(serial):
    out, _, rows = serial
    again = new_sweep(out)
    assert [model_part(r) for r in again.run(None, progress=False)] == [model_part(r) for r in rows]
    assert again.computed == 0
    # the journal's last line cut by a kill is ignored
    with open(again.journal, "a") as f:
        f.write('{"key": "dead')
    more = new_sweep(out, {GAIN: [0.9, 1.0, 10.5, 1.1, 0.95], "controller.strategy": ["speed", "speed_torque"]})
    try:
        rows_more = more.run(None, progress=False)
    finally:
        close_runners()
    assert more.computed == 2 and len(rows_more) == 10
    assert (
        new_sweep(out, {GAIN: [0.9, 1.0, 10.5, 1.1, 0.95], "controller.strategy": ["speed", "speed_torque"]}).pending()
        == []
    )  # the rows after the cut line are in the journal
    retry = new_sweep(out)
    try:
        retry.run(None, progress=False, retry_failed=True)
    finally:
        close_runners()
    assert retry.computed == 2  # only the two failed points


def test_keys_are_stable_under_how_a_value_is_written(tmp_path):
    def key(point, **kw):
        return Sweep("balanced", [point], tmp_path, stop_time=STOP, **kw).tasks[0].key

    linspace_095 = float(np.linspace(0.9, 1.1, 5)[1])
    assert linspace_095 != 0.95  # 0.9500000000000001
    k = key({GAIN: 0.95})
    assert key({GAIN: linspace_095}) == key({GAIN: "0.95"}) == k
    # the key covers the full parameter vector: the case's own value given explicitly is the same run
    assert key({GAIN: 0.95}, fixed={"controller.shift_start_time": 2.0}) == k
    assert key({GAIN: 0.95}, fixed={"controller.shift_start_time": 1.5}) != k
    assert key({"controller.strategy": 2}) == key({"controller.strategy": "speed_torque"})
    assert key({"powertrain.initial_gear": 3.0}) == key({"powertrain.initial_gear": "3"})
    assert key({GAIN: 0.95}, step=5e-5) != k
    with pytest.raises(KeyError, match="no instance"):
        key({"clutch3_hydraulics.piston_area": 1.0})
    with pytest.raises(KeyError, match="not a parameter or input"):
        key({"powertrain.engine_speed": 1.0})


def test_designs():
    g = design_grid({"a.x": [1, 2], "b.y+c.y": [3, 4, 5]})
    assert len(g) == 6 and g[1] == {"a.x": 1, "b.y": 4, "c.y": 4}
    assert design_list({"a.x": [1, 2], "b.y": [3, 4]}) == [{"a.x": 1, "b.y": 3}, {"a.x": 2, "b.y": 4}]
    mc = design_monte_carlo({"a.x": ("uniform", 0.9, 1.1), "b.y": ("normal", 10.0, 1.0)}, 200, seed=7)
    assert mc == design_monte_carlo({"a.x": ("uniform", 0.9, 1.1), "b.y": ("normal", 10.0, 1.0)}, 200, seed=7)
    assert mc != design_monte_carlo({"a.x": ("uniform", 0.9, 1.1), "b.y": ("normal", 10.0, 1.0)}, 200, seed=8)
    x = np.array([p["a.x"] for p in mc])
    y = np.array([p["b.y"] for p in mc])
    assert x.min() >= 0.9 and x.max() < 1.1 and abs(x.mean() - 1.0) < 0.01  # 3 sigma of the mean: 0.0049
    assert abs(y.mean() - 10.0) < 0.25 and abs(y.std() - 1.0) < 0.15
    assert parse_axis("0.9:1.1:3") == [0.9, 1.0, 1.1]
    assert parse_axis("speed,speed_torque") == ["speed", "speed_torque"]
    assert parse_axis("normal:1:0.1") == ("normal", 1.0, 0.1)


def test_command_line_writes_table_and_heat_map(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO / "python"))
    cmd = [
        sys.executable,
        "-m",
        "dct",
        "sweep",
        "balanced",
        "--serial",
        "--no-progress",
        "--stop",
        "0.3",
        "--set",
        "controller.shift_start_time=0.1",
        "--param",
        f"{GAIN}=0.9,1.1",
        "--param",
        "powertrain.vehicle_mass=1500:1700:2",
        "--out",
        str(tmp_path),
    ]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=REPO, check=False)
    assert r.returncode == 0, r.stderr
    assert "4 of 4 points" in r.stdout and "4 computed now" in r.stdout
    assert (tmp_path / "sweep.png").stat().st_size > 10_000
    bad = subprocess.run(
        [*cmd[:-4], "--param", "powertrain.nonexistent=1,2", "--out", str(tmp_path / "x")],
        env=env,
        capture_output=True,
        text=True,
        cwd=REPO,
        check=False,
    )
    assert bad.returncode == 2 and "not a parameter or input" in bad.stderr


def test_a_task_runs_only_on_the_fmus_it_names(serial):
    """A task names its FMUs by SHA-256 (part of its key); a process that was not shipped those
    bytes (a worker the plugin did not reach, a client that did not install them) records an
    error instead of results from whatever FMUs it has; corrupted bytes are never installed."""
    import dataclasses

    from dct.sweep.fmustore import FmuSet, FmuShipment

    task = serial[1].tasks[0]
    stale = FmuSet(tuple((m, "0" * 64) for m, _ in task.fmus.files))
    try:
        row = run_task(dataclasses.replace(task, fmus=stale))
    finally:
        close_runners()
    assert row["status"] == "error" and "the client did not ship it" in row["error"]
    assert task.fmus.digest == ParameterSpace("hydraulic").fmu_digest()
    good = serial[1].shipment
    sha = next(iter(good.blobs))
    with pytest.raises(ValueError, match="do not match their SHA-256"):
        FmuShipment(good.fmus, {sha: good.blobs[sha][:-1]}).install_local()


def test_parquet_holds_the_csv_values(serial):
    """results.parquet (pyarrow is in the dev venv): the CSV's table with types, floats equal to
    the CSV's round-trip reprs bit for bit, blank cells as nulls."""
    import csv

    import pyarrow.parquet as pq

    out = serial[0]
    with open(out / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    table = pq.read_table(out / "results.parquet").to_pylist()
    assert len(table) == len(rows) == 8 and list(table[0]) == list(rows[0])
    for got, want in zip(table, rows):
        for name, text in want.items():
            value = got[name]
            if text == "":
                assert value is None, name
            elif isinstance(value, float):
                assert value == float(text) or (math.isnan(value) and text == "nan"), name
            elif isinstance(value, bool):
                assert str(value) == text, name
            else:
                assert value == text, name
    assert {type(r["controller.torque_estimate_gain"]) for r in table} == {float}
    assert {r["controller.strategy"] for r in table} == {"speed", "speed_torque"}


def test_points_the_cluster_lost_run_again(tmp_path):
    """A row of status "lost" (the worker died, the scheduler could not unpickle the task: see
    sweep.execute) is not a finished point, unlike a model error."""
    s = new_sweep(tmp_path, {GAIN: [1.0, 10.5]})
    lost = dict(
        key=s.tasks[0].key,
        case="balanced",
        status="lost",
        error="KilledWorker: ...",
        point=s.tasks[0].point,
        metrics={},
    )
    failed = dict(lost, key=s.tasks[1].key, status="error", point=s.tasks[1].point)
    s.journal.parent.mkdir(parents=True, exist_ok=True)
    s.journal.write_text(json.dumps(lost) + "\n" + json.dumps(failed) + "\n")
    assert [t.key for t in s.pending()] == [s.tasks[0].key]
    try:
        rows = s.run(None, progress=False)
    finally:
        close_runners()
    assert s.computed == 1 and [r["status"] for r in rows] == ["ok", "error"]


def test_plot_kind_follows_the_design():
    def rows(points):
        return [dict(point=p, status="ok", metrics={}) for p in points]

    grid = rows(design_grid({"a.x": [1, 2, 3], "b.y": [4, 5]}))
    assert varying(grid, ["a.x", "b.y"]) == ["a.x", "b.y"] and _is_grid(grid, ["a.x", "b.y"])
    linked = rows(design_grid({"a.x+b.x": [1, 2, 3]}))
    assert varying(linked, ["a.x", "b.x"]) == ["a.x"]  # one curve, not a diagonal heat map
    partial = rows([{"a.x": 1, "b.y": 4}, {"a.x": 2}])  # a list design leaving b.y at its case value
    assert not _is_grid(partial, ["a.x", "b.y"])
    mc = rows(design_monte_carlo({"a.x": ("uniform", 0, 1), "b.y": ("uniform", 0, 1)}, 4, seed=0))
    assert not _is_grid(mc, ["a.x", "b.y"])
