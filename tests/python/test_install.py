"""The Python side as an installed package (pyproject.toml): `pip install .[sweep,parquet]` into
a fresh venv outside the checkout gives a `dct` command that simulates and sweeps with no
PYTHONPATH and no checkout, with the results of the checkout's own `python -m dct`."""

import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO, clean_env

FMUS = REPO / "fmus"
SWEEP = [
    "sweep",
    "balanced",
    "--serial",
    "--no-progress",
    "--no-plot",
    "--stop",
    "0.3",
    "--set",
    "controller.shift_start_time=0.1",
    "--param",
    "controller.torque_estimate_gain=0.9,1.1",
]


def run(cmd, cwd, **env):
    return subprocess.run(
        [str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, check=False, env=clean_env(**env)
    )


def test_version_is_the_crates(installed):
    _, bin_dir = installed
    cargo = re.search(r'^version = "([^"]+)"', (REPO / "Cargo.toml").read_text(), re.M).group(1)
    code = "import importlib.metadata as m, dct; print(m.version('dct-fmu'), dct.__file__)"
    r = run([bin_dir / "python", "-c", code], cwd=REPO.parent)
    assert r.returncode == 0, r.stderr
    version, location = r.stdout.split()
    assert version == cargo
    assert not Path(location).resolve().is_relative_to(REPO), "the installed package is a copy, not the checkout"
    r = run([bin_dir / "dct", "--version"], cwd=REPO.parent)
    assert r.returncode == 0 and r.stdout.strip() == f"dct {cargo}", r.stdout + r.stderr


def test_dct_simulate_equals_the_checkouts(installed, tmp_path):
    _, bin_dir = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    r = run(
        [
            bin_dir / "dct",
            "simulate",
            "ideal",
            "--stop",
            "0.5",
            "--no-plot",
            "--fmu-dir",
            FMUS,
            "--out",
            work / "installed",
        ],
        cwd=work,
        HOME=str(work),
    )
    assert r.returncode == 0, r.stderr
    assert "ideal: shift" in r.stdout
    ours = run(
        [
            sys.executable,
            "-m",
            "dct",
            "simulate",
            "ideal",
            "--stop",
            "0.5",
            "--no-plot",
            "--out",
            tmp_path / "checkout",
        ],
        cwd=REPO,
        PYTHONPATH=str(REPO / "python"),
    )
    assert ours.returncode == 0, ours.stderr
    assert (work / "installed" / "ideal.csv").read_bytes() == (tmp_path / "checkout" / "ideal.csv").read_bytes()


def test_fmus_are_found_through_dct_fmu_dir_or_a_clear_error(installed, tmp_path):
    _, bin_dir = installed
    r = run(
        [bin_dir / "dct", "simulate", "ideal", "--stop", "0.01", "--no-plot", "--out", tmp_path / "a"], cwd=tmp_path
    )
    assert r.returncode == 1 and "fmus/ShiftController.fmu does not exist" in r.stderr
    r = run(
        [bin_dir / "dct", "simulate", "ideal", "--stop", "0.01", "--no-plot", "--out", tmp_path / "b"],
        cwd=tmp_path,
        DCT_FMU_DIR=str(FMUS),
    )
    assert r.returncode == 0, r.stderr


def test_dct_sweep_serial_writes_csv_and_parquet(installed, tmp_path):
    _, bin_dir = installed
    r = run([bin_dir / "dct", *SWEEP, "--fmu-dir", FMUS, "--out", tmp_path / "sweep"], cwd=tmp_path, HOME=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "2 of 2 points" in r.stdout
    assert (tmp_path / "sweep" / "results.csv").is_file() and (tmp_path / "sweep" / "results.parquet").is_file()


def test_dct_sweep_without_dask_says_what_to_install(installed, tmp_path):
    """The package without its [sweep] extra: `dct sweep` on a LocalCluster says what is missing
    (simulated by a `dask` that cannot be imported ahead of the installed one)."""
    _, bin_dir = installed
    shadow = tmp_path / "shadow"
    shadow.mkdir()
    (shadow / "dask.py").write_text("raise ImportError('no dask here')\n")
    r = run(
        [bin_dir / "dct", *[a for a in SWEEP if a != "--serial"], "--fmu-dir", FMUS, "--out", tmp_path / "s"],
        cwd=tmp_path,
        PYTHONPATH=str(shadow),
    )
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Dask is not installed" in r.stderr and "pip install 'dct-fmu[sweep]'" in r.stderr
