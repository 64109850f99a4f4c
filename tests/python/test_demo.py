"""python/demo_open_loop.py: the input schedule, and the whole run once the FMU can run."""

import csv
import ctypes
import sys
import zipfile

import pytest
from fmpy import platform, read_model_description

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[2] / "python"))
import demo_open_loop as demo


def test_handover_forces():
    f = lambda t: demo.handover_forces(t, 10135.0, 3000.0, t_shift=1.0, ramp=0.05)  # noqa: E731
    assert f(0.0) == (10135.0, 0.0)
    assert f(1.0) == (10135.0, 0.0)
    assert f(1.025) == pytest.approx((5067.5, 1500.0))
    assert f(1.05) == pytest.approx((0.0, 3000.0))
    assert f(3.0) == (0.0, 3000.0)


class FakeSlave:
    """Stands in for fmpy's FMU2Slave: holds the start values, records the inputs it is given."""

    R_EFF = 0.0881

    def __init__(self, guid, unzipDirectory, modelIdentifier, instanceName):
        md = read_model_description(FakeSlave.fmu)
        assert guid == md.guid
        self.values = {
            v.valueReference: (float(v.start) if v.start not in (None, "") and v.type != "String" else 0.0)
            for v in md.modelVariables
        }
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.values[vr["clutch_effective_radius"]] = self.R_EFF
        self.forces = (vr["clutch1_clamp_force"], vr["clutch2_clamp_force"])
        self.calls, self.inputs = [], []

    def __getattr__(self, name):  # instantiate, setupExperiment, enterInitializationMode, ...
        return lambda *args, **kwargs: self.calls.append(name)

    def setReal(self, vrs, values):
        self.values.update(zip(vrs, values))
        if tuple(vrs) == self.forces:
            self.inputs.append(tuple(values))

    setInteger = setReal

    def getReal(self, vrs):
        return [self.values[v] for v in vrs]

    def getInteger(self, vrs):
        return [int(self.values[v]) for v in vrs]

    def getBoolean(self, vrs):
        return [bool(self.values[v]) for v in vrs]

    def doStep(self, currentCommunicationPoint, communicationStepSize):
        self.calls.append("doStep")


def test_demo_drives_the_fmu_interface(powertrain_fmu, tmp_path):
    FakeSlave.fmu = str(powertrain_fmu)
    slaves = []

    def factory(**kwargs):
        slaves.append(FakeSlave(**kwargs))
        return slaves[-1]

    columns, info = demo.simulate(str(powertrain_fmu), step=1e-3, slave_class=factory, unzipdir=str(tmp_path))
    slave = slaves[0]
    assert info["f2_target"] == pytest.approx(300.0 / (8 * 0.12 * FakeSlave.R_EFF))
    assert slave.calls[:3] == ["instantiate", "setupExperiment", "enterInitializationMode"]
    assert slave.calls[-2:] == ["terminate", "freeInstance"] and slave.calls.count("doStep") == 3000
    assert slave.inputs[0] == (10135.0, 0.0) and slave.inputs[999] == (10135.0, 0.0)
    assert slave.inputs[-1] == pytest.approx((0.0, info["f2_target"]))
    md = read_model_description(str(powertrain_fmu))
    assert {v.name for v in md.modelVariables if v.causality == "output"} <= set(columns)
    assert len(columns["time"]) == 3001 and columns["time"][-1] == pytest.approx(3.0)

    demo.write_csv(tmp_path / "out.csv", columns)
    demo.plot(tmp_path / "out.png", columns, info)
    with open(tmp_path / "out.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == list(columns) and len(rows) == 3002
    assert (tmp_path / "out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def binary_can_run(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as z:
        z.extract(f"binaries/{platform}/Powertrain.so", tmp_path)
    return hasattr(ctypes.CDLL(str(tmp_path / "binaries" / platform / "Powertrain.so")), "fmi2Instantiate")


def test_demo_runs_the_handover(powertrain_fmu, tmp_path):
    if not binary_can_run(powertrain_fmu, tmp_path):
        pytest.skip("the library exports no fmi2Instantiate yet (FMI layer not built)")
    assert demo.main(["--fmu", str(powertrain_fmu), "--out", str(tmp_path / "results"), "--step", "1e-3"]) == 0
    assert (tmp_path / "results" / "powertrain_open_loop.png").is_file()
    with open(tmp_path / "results" / "powertrain_open_loop.csv") as f:
        rows = list(csv.DictReader(f))
    first, last = rows[0], rows[-1]
    assert float(first["clutch1_locked"]) == 1.0 and float(first["clutch2_locked"]) == 0.0
    # 300 N.m kinetic on clutch 2 against ~205 N.m of engine torque: the drum pulls down to 4th and locks.
    assert float(last["clutch1_locked"]) == 0.0 and float(last["clutch2_locked"]) == 1.0
