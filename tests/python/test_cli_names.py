"""A mistyped name on the command line is an error that names it and the nearest valid name,
never a silently ignored setting: `simulate --set` (instances of any system the cases run, the
parameters and inputs of our FMUs) and `sweep --param` / `--set`."""

import subprocess
import sys

import pytest

from conftest import REPO

SIMULATE = [sys.executable, "-m", "dct", "simulate", "--stop", "0.01", "--no-plot"]
SWEEP = [sys.executable, "-m", "dct", "sweep", "ideal", "--serial", "--no-progress", "--no-plot", "--stop", "0.01"]


def run(args, tmp_path):
    return subprocess.run(
        [*args, "--out", str(tmp_path)],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
        env={"PYTHONPATH": str(REPO / "python"), "PATH": "/usr/bin:/bin"},
    )


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["all", "--set", "controler.torque_estimate_gain=1"],
            "no instance 'controler' in DualClutchTransmission"
            "_ideal (instances: controller, powertrain) "
            "(did you mean 'controller'?)",
        ),
        (
            ["ideal", "--set", "controller.torque_estimate_gian=1"],
            "controller (ShiftController) has no parameter or "
            "input 'torque_estimate_gian' (did you mean "
            "'torque_estimate_gain'?)",
        ),
        (["hydraulic", "--set", "clutch1_hydraulics.piston_aera=1e-3"], "(did you mean 'piston_area'?)"),
        (
            ["ideal", "--set", "clutch1_hydraulics.piston_aera=1e-3"],
            "no instance 'clutch1_hydraulics' in DualClutchTransmission_ideal",
        ),
    ],
)
def test_simulate_set_with_an_unknown_name_fails_naming_it(args, message, tmp_path):
    r = run(SIMULATE + args, tmp_path)
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert not list(tmp_path.iterdir()), "nothing ran"


def test_simulate_all_sets_hydraulic_names_only_where_they_exist(tmp_path):
    r = run([*SIMULATE, "all", "--set", "clutch1_hydraulics.piston_area=6.5e-3"], tmp_path)
    assert r.returncode == 0, r.stderr


def test_sweep_with_an_unknown_name_fails_naming_it(tmp_path):
    r = run([*SWEEP, "--param", "controller.torque_estimate_gian=0.9,1.0"], tmp_path)
    assert r.returncode == 2 and "(did you mean 'torque_estimate_gain'?)" in r.stderr, r.stderr
    r = run(
        [*SWEEP, "--param", "controller.torque_estimate_gain=0.9,1.0", "--set", "powertrian.vehicle_mass=1500"],
        tmp_path,
    )
    assert r.returncode == 2 and "no instance 'powertrian'" in r.stderr and "did you mean 'powertrain'" in r.stderr
