"""Swapping the controller FMU for an external one (docs/CONTROLLER_CONTRACT.md): the contract
names exist in our ShiftController.xml, dct.check_controller accepts our FMU and an external one
built with pythonfmu (tests/external_controller/controller.py), rejects candidates with a missing
input, a wrong unit or a wrong type, and the ideal system runs and shifts with the external one."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.check_controller import checks as cc  # noqa: E402
from dct.cosim.runner import Runner, simulate_case  # noqa: E402
from dct.system.contract import (  # noqa: E402
    CONTROLLER_CONTRACT,
    CONTROLLER_CONTRACT_PARAMETERS,
    CONTROLLER_MODEL_DESCRIPTION,
    controller_contract,
)
from dct.system.definition import FMU_DIR, SYSTEMS  # noqa: E402

OURS = FMU_DIR / "ShiftController.fmu"
EXTERNAL_SRC = REPO / "tests" / "external_controller" / "controller.py"


@pytest.fixture(scope="session")
def external_fmu(tmp_path_factory):
    """The pythonfmu controller, built with the venv's pythonfmu (it bundles its own binaries)."""
    out = tmp_path_factory.mktemp("external_controller")
    pythonfmu = Path(sys.executable).with_name("pythonfmu")
    cmd = [str(pythonfmu)] if pythonfmu.is_file() else [sys.executable, "-m", "pythonfmu"]
    r = subprocess.run(
        [*cmd, "build", "-f", str(EXTERNAL_SRC), "-d", str(out)], capture_output=True, text=True, check=False
    )
    assert r.returncode == 0, r.stdout + r.stderr
    fmu = out / "ExternalShiftController.fmu"
    assert fmu.is_file(), r.stdout + r.stderr
    return fmu


@pytest.fixture(scope="session")
def ours():
    if not OURS.is_file():
        pytest.fail("fmus/ShiftController.fmu missing: run `cargo run --release --bin package` first")
    return OURS


def rewritten(src, dst, edit):
    """A copy of the FMU `src` whose modelDescription.xml is edit(text)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                new = edit(data.decode())
                assert new != data.decode(), "the edit changed nothing"
                data = new.encode()
            zout.writestr(item, data)
    return dst


def errors(findings):
    return [f for f in findings if f.level == cc.ERROR]


# ---- the contract ----------------------------------------------------------------------------


def test_contract_names_exist_in_our_model_description():
    from fmpy import read_model_description

    ours = {v.name: v for v in read_model_description(str(CONTROLLER_MODEL_DESCRIPTION), validate=False).modelVariables}
    for name in list(CONTROLLER_CONTRACT) + CONTROLLER_CONTRACT_PARAMETERS:
        assert name in ours, name
    for name in CONTROLLER_CONTRACT:
        assert ours[name].causality in ("input", "output"), name
    for name in CONTROLLER_CONTRACT_PARAMETERS:
        assert ours[name].causality == "parameter", name


@pytest.mark.parametrize("actuation", ["hydraulic", "ideal", "drive"])
def test_contract_covers_the_connections(actuation):
    """Every controller variable the system connects is required for that actuation (the drive:
    the hydraulic system plus the driver block's pedal and requested gear)."""
    from dct.simulate.drive import DRIVE_SYSTEM

    system = DRIVE_SYSTEM if actuation == "drive" else next(s for s in SYSTEMS.values() if s.actuation == actuation)
    need = set(controller_contract(system.actuation))
    for src, sv, dst, dv in system.connections:
        if src == "controller":
            assert sv in need, sv
        if dst == "controller":
            assert dv in need, dv


# ---- the checker ------------------------------------------------------------------------------


@pytest.mark.parametrize("actuation", ["hydraulic", "ideal"])
def test_checker_accepts_our_controller(ours, actuation):
    findings = cc.check_controller(ours, actuation)
    assert findings == [], [str(f) for f in findings]
    assert cc.main([str(ours), "--actuation", actuation]) == 0


def test_checker_accepts_the_external_controller(external_fmu, capsys):
    findings = cc.check_controller(external_fmu, "ideal")
    assert not errors(findings), [str(f) for f in findings]
    # it lacks our strategy/actuation/torque_estimate_gain parameters: warnings only
    assert {f.variable for f in findings if f.kind == "missing"} == {"strategy", "actuation", "torque_estimate_gain"}
    # and the optional outputs the per-shift metrics use: information only
    assert {(f.level, f.variable) for f in findings if f.kind == "optional"} == {
        (cc.INFO, "target_gear"),
        (cc.INFO, "shift_type"),
    }
    assert cc.main([str(external_fmu), "--actuation", "ideal"]) == 0
    assert "FITS" in capsys.readouterr().out


def test_checker_rejects_a_missing_input(ours, tmp_path, capsys):
    bad = rewritten(
        ours,
        tmp_path / "no_clutch2_locked.fmu",
        lambda x: x.replace('name="clutch2_locked"', 'name="clutch2_is_locked"'),
    )
    findings = cc.check_controller(bad, "ideal")
    assert [(f.variable, f.kind) for f in errors(findings)] == [("clutch2_locked", "missing")]
    assert cc.main([str(bad), "--actuation", "ideal"]) == 1
    out = capsys.readouterr().out
    assert "clutch2_locked" in out and "missing" in out and "DOES NOT FIT" in out


def _edit_variable(name, fn):
    """An edit of the ScalarVariable element `name` only."""

    def edit(text):
        pat = re.compile(rf'<ScalarVariable name="{re.escape(name)}".*?</ScalarVariable>', re.S)
        return pat.sub(lambda m: fn(m.group(0)), text, count=1)

    return edit


def test_checker_rejects_a_wrong_unit_and_type(ours, tmp_path, capsys):
    step1 = rewritten(
        ours, tmp_path / "a.fmu", _edit_variable("engine_speed", lambda s: s.replace('unit="rad/s"', 'unit="rpm"'))
    )
    bad = rewritten(
        step1,
        tmp_path / "wrong.fmu",
        _edit_variable("clutch1_locked", lambda s: s.replace('<Boolean start="false"/>', '<Integer start="0"/>')),
    )
    findings = cc.check_controller(bad, "hydraulic")
    assert {(f.variable, f.kind) for f in errors(findings)} == {("engine_speed", "unit"), ("clutch1_locked", "type")}
    assert cc.main([str(bad)]) == 1
    out = capsys.readouterr().out
    assert "'rpm'" in out and "'rad/s'" in out and "Boolean" in out


def test_checker_unit_warning_feedthrough_and_fmi_level(ours, tmp_path):
    """A Real without a unit and an output with direct feedthrough are warnings; no CoSimulation
    or another FMI version are errors; Integer for an Enumeration is accepted."""
    from fmpy import read_model_description

    cand = rewritten(
        ours,
        tmp_path / "c.fmu",
        lambda x: _edit_variable("throttle", lambda s: s.replace('<Real unit="1"/>', "<Real/>"))(
            _edit_variable("strategy", lambda s: re.sub(r'<Enumeration declaredType="Strategy"', "<Integer", s))(
                x
            ).replace('<Unknown index="17" dependencies=""/>', '<Unknown index="17" dependencies="1 3"/>', 1)
        ),
    )
    findings = cc.check_controller(cand, "ideal")
    assert not errors(findings), [str(f) for f in findings]
    got = {(f.variable, f.kind, f.level) for f in findings}
    assert ("throttle", "unit", cc.WARNING) in got
    assert ("strategy", "type", cc.INFO) in got
    fts = [f for f in findings if f.kind == "feedthrough"]
    assert len(fts) == 1 and fts[0].level == cc.WARNING and "accelerator_pedal" in fts[0].message
    md = read_model_description(str(ours), validate=False)
    md.fmiVersion, md.coSimulation = "1.0", None
    kinds = {f.kind for f in errors(cc.check_model_description(md, "ideal"))}
    assert kinds == {"fmi_version", "cosimulation"}


# ---- the system with the external controller -----------------------------------------------------


def test_ideal_system_shifts_with_the_external_controller(external_fmu):
    with Runner("ideal", controller=external_fmu) as runner:
        res = simulate_case("ideal", {"controller.shift_start_time": 0.5}, stop_time=1.5, step=1e-4, runner=runner)
    assert np.all(np.isfinite(res.data))
    # the ideal case's parameters that the external controller lacks are skipped (with a warning)
    assert set(res.info["skipped_parameters"]) >= {
        "controller.actuation",
        "controller.fixed_target_torque",
        "controller.torque_restoration_rate",
    }
    t = res["time"]
    locked2 = res["powertrain.clutch2_locked"] > 0.5
    assert not locked2[t < 0.5].any()
    assert locked2[-1] and not res["powertrain.clutch1_locked"][-1] > 0.5
    assert res["controller.clutch1_force_command"][-1] == 0.0
    assert abs(res["powertrain.clutch1_torque"][-1]) < 1e-6
    assert res["controller.current_gear"][-1] == 4 and res["controller.shift_phase"][-1] == 4
    t_lock = t[np.argmax(locked2)]
    assert 0.55 < t_lock < 1.4
    # in 4th: engine speed = gamma_2 * transmission speed
    assert res["powertrain.engine_speed"][-1] == pytest.approx(
        3.3912 * res["powertrain.transmission_speed"][-1], rel=0.01
    )


def test_cli_runs_with_the_external_controller(external_fmu, tmp_path, capsys):
    from dct.cli import main

    rc = main(
        [
            "simulate",
            "ideal",
            "--controller",
            str(external_fmu),
            "--stop",
            "1.2",
            "--no-plot",
            "--set",
            "controller.shift_start_time=0.5",
            "--out",
            str(tmp_path),
        ]
    )
    assert rc == 0
    assert "ideal: shift" in capsys.readouterr().out
    assert (tmp_path / "ideal.csv").is_file()
    assert main(["simulate", "ideal", "--controller", str(tmp_path / "none.fmu"), "--out", str(tmp_path)]) == 1
    assert "does not exist" in capsys.readouterr().err
