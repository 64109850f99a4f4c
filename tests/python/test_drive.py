"""The drive (`python -m dct simulate drive`, dct/simulate/drive.py): ~30 s from 40 km/h in 3rd with the
hydraulic system and the real ShiftController FMU, the shift schedule in the master's driver
block. It must hold upshifts, a kickdown and a coast downshift; each downshift completes within
0.8 s of its request; the Powertrain's energy balance closes over the whole drive; the CLI writes
the CSV, the per-shift metrics and a plot of the drive and of every shift."""

import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct import cli  # noqa: E402
from dct.analysis.metrics import every_shift  # noqa: E402
from dct.cosim.recording import Result  # noqa: E402
from dct.simulate.drive import STOP_TIME  # noqa: E402
from dct.system.definition import FMU_DIR  # noqa: E402

UPSHIFT, POWER_ON_DOWNSHIFT, COAST_DOWNSHIFT = 1, 2, 3  # ShiftController.xml, type ShiftType


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """(Result read back from drive.csv, the metrics of every shift, the output folder)."""
    for m in ("Powertrain", "ClutchHydraulics", "ShiftController"):
        if not (FMU_DIR / f"{m}.fmu").is_file():
            pytest.fail(f"fmus/{m}.fmu missing: package the FMUs first (scripts/package)")
    out = tmp_path_factory.mktemp("drive")
    assert cli.main(["simulate", "drive", "--out", str(out)]) == 0
    names = (out / "drive.csv").read_text().splitlines()[0].split(",")
    res = Result(names, np.loadtxt(out / "drive.csv", delimiter=",", skiprows=1), {})
    return res, every_shift(res), out


def test_the_drive_holds_upshifts_a_kickdown_and_a_coast_downshift(drive):
    res, shifts, _ = drive
    assert res["time"][-1] == pytest.approx(STOP_TIME)
    kinds = [m["shift_type"] for m in shifts]
    assert kinds.count(UPSHIFT) >= 2, kinds
    assert POWER_ON_DOWNSHIFT in kinds and COAST_DOWNSHIFT in kinds, kinds
    assert not np.isnan(res.data).any()
    assert int(res["controller.warning_count"][-1]) == 0, "the controller warned"


def test_every_shift_completes_and_downshifts_within_0_8_s(drive):
    """The on-coming clutch locked within 0.8 s of the command (0.6 s for an upshift), the
    off-going clutch open at the end of the shift's window, the gear reached."""
    _, shifts, _ = drive
    for m in shifts:
        name = f"{m['from_gear']}->{m['to_gear']} at {m['t_command']:.2f} s"
        limit = 0.6 if m["to_gear"] > m["from_gear"] else 0.8
        assert m["shift_duration"] <= limit, f"{name}: {m['shift_duration']:.3f} s"
        off = 1 if m["to_gear"] == 4 else 2
        assert not m[f"end_clutch{off}_locked"] and abs(m[f"end_clutch{off}_torque"]) < 1.0, name
        assert m["end_gear"] == m["to_gear"] == m["end_engaged_gear"], name
        assert m["tie_up_torque"] <= 10.0, f"{name}: tie-up {m['tie_up_torque']:.1f} N.m"


def test_powertrain_energy_balance_over_the_drive(drive):
    """Engine work = road-load work + friction and damper losses + the change of kinetic and
    spring energy, over 30 s and five shifts, within the tolerance of the single handover
    (test_powertrain_fmu.py: 1e-3 of the engine work)."""
    res, _, _ = drive

    def change(name):
        x = res[f"powertrain.{name}"]
        return float(x[-1] - x[0])

    work_in = change("engine_work")
    losses = sum(
        change(n) for n in ("road_load_work", "clutch1_friction_energy", "clutch2_friction_energy", "damper_energy")
    )
    stored = change("kinetic_energy") + change("spring_energy")
    residual = work_in - losses - stored
    assert abs(residual) < 1e-3 * abs(work_in), f"residual {residual:.3e} J of {work_in:.3e} J"


def test_the_cli_writes_the_metrics_and_a_plot_per_shift(drive):
    _, shifts, out = drive
    table = (out / "drive.md").read_text()
    assert table.count("\n| ") == len(shifts) + 1, table  # header + one row per shift
    assert "kickdown" in table and "coast downshift" in table
    assert (out / "drive.png").stat().st_size > 10_000
    for k in range(1, len(shifts) + 1):
        assert (out / f"drive_shift{k}.png").is_file()
