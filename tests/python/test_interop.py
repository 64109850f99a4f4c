"""Interoperability: the packaged FMUs and SSP files in three third-party importers, against fmpy.

Users import the FMUs and the SSPs into other tools; these tests check that they get fmpy's numbers.

* Each FMU alone (fmus/<Model>.fmu), inputs at their start values, runs its DefaultExperiment
  (stop time, communication step = stepSize, tolerance) in fmusim (Reference-FMUs, co-simulation),
  in OMSimulator (--mode=cs) and in the FMI Compliance Checker (fmuCheck, -k cs: it checks the
  model description against the standard, then simulates; it must report no error and no
  warning of its own, and the FMU must log no error: the ShiftController alone warns, rightly,
  that its plant inputs are not connected), and in fmpy's simulate_fmu with the same settings.
  Compared: the
  exit status, the last row's time (= the stop time) and, at every output point, every column the
  tool's CSV shares with fmpy's result (the FMU's outputs).
  - fmusim places the communication points like fmpy (t_n = t_0 + n h) and prints 16 significant
    digits: its values must equal fmpy's rounded to 16 digits, exactly.
  - fmuCheck, like OMSimulator, advances its time by accumulation (t += h; 1.9e-12 s off n h at
    3 s): the same bound as OMSimulator's.
  - OMSimulator advances its time by accumulation (t += h), so its step sizes differ from fmpy's in
    the last bit (a run of fmpy with accumulated time matches OMSimulator to all its digits), and it
    prints 12 significant digits: |difference| <= 1e-9 max |column| + 1e-10 (SI units; the second
    term for columns that are 0 up to round-off, as a locked clutch's slip). Measured: at most
    9e-11 of a column's largest magnitude, 3e-12 on the round-off columns.
* The SSPs (fmus/DualClutchTransmission*.ssp), with the parameter set of their ParameterBinding,
  in OMSimulator (which applies the binding itself) and in fmpy.ssp (given the set, at the step
  test_system.py uses, 1e-4 s), 0 to 3 s through the 3-4 upshift: both reach 3 s with the shift
  complete (clutch 1 open, clutch 2 locked), and clutch 2 locks (first sample with
  powertrain.clutch2_locked true) within 2 ms in OMSimulator of fmpy.ssp's lock. Both are Jacobi
  masters at the same step, but they start differently (the 2 ms allow for that): OMSimulator feeds
  the connected outputs' initial values to the inputs in initialization, fmpy.ssp initializes every
  FMU with the SSV's operating point and then feeds 0 to every input in its first step.
* Without a tool: the SSPs still carry what OMSimulator needs (typed connectors, the enumerations,
  its fixed-step master annotation) and stay valid SSP 1.0 for fmpy.

The tools come from $DCT_OMSIMULATOR / $DCT_FMUSIM / $DCT_FMUCHECK, else from PATH; a missing tool
skips its tests (.ci/run points the variables at ../shared/tools/bin).
Everything runs in tmp_path (fmusim leaves fmusim.XXXXXX folders in TMPDIR: TMPDIR is tmp_path).
"""

import csv
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

REPO = Path(__file__).resolve().parents[2]
FMU_DIR = REPO / "fmus"
SSPS = {
    "hydraulic": FMU_DIR / "DualClutchTransmission.ssp",  # docs/INTERFACES.md; written by dct.ssp
    "ideal": FMU_DIR / "DualClutchTransmission_ideal.ssp",
}
SSP_STOP = 3.0  # s: the SSDs' DefaultExperiment
SSP_STEP = 1e-4  # s: the step test_system.py runs fmpy.ssp with, and the SSPs' OMSimulator master step
LOCK_TOLERANCE = 2e-3  # s
OMS_RTOL, OMS_ATOL = 1e-9, 1e-10  # OMSimulator's accumulated time and 12 printed digits (docstring)
NS = {
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}


# ---- the tools ------------------------------------------------------------------------------------


def _tool(env: str, name: str) -> str:
    """The tool's path from $env, else from PATH; skip when neither has it."""
    path = os.environ.get(env)
    if path:
        if not os.access(path, os.X_OK):
            pytest.fail(f"${env}={path} is not an executable")
        return path
    path = shutil.which(name)
    if not path:
        pytest.skip(f"{name} not found: set {env} to its path or put it on PATH")
    return path


@pytest.fixture(scope="module")
def omsimulator():
    return _tool("DCT_OMSIMULATOR", "OMSimulator")


@pytest.fixture(scope="module")
def fmusim():
    return _tool("DCT_FMUSIM", "fmusim")


@pytest.fixture(scope="module")
def fmucheck():
    return _tool("DCT_FMUCHECK", "fmuCheck.linux64")


def _start(cmd, cwd: Path, env=None) -> subprocess.Popen:
    """The tool started; its log (stdout and stderr interleaved) goes to a pipe."""
    return subprocess.Popen(
        [str(c) for c in cmd], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


def _finish(popen: subprocess.Popen) -> subprocess.CompletedProcess:
    log, _ = popen.communicate(timeout=600)
    return subprocess.CompletedProcess(popen.args, popen.returncode, log)


def _run(cmd, cwd: Path, env=None) -> subprocess.CompletedProcess:
    return _finish(_start(cmd, cwd, env))


def _assert_ran(proc: subprocess.CompletedProcess, tool: str, hint: str = ""):
    """Exit code 0 and no error in the log (OMSimulator exits 0 after a failed initialization)."""
    lines = proc.stdout.splitlines()
    if proc.returncode != 0 or any(line.startswith("error:") for line in lines):
        pytest.fail(f"{tool} failed (exit code {proc.returncode}){hint}:\n" + "\n".join(lines[-25:]))


# ---- result files ---------------------------------------------------------------------------------


def _read_csv(path: Path, columns=None) -> dict:
    """name -> float array. Quotes are stripped, and OMSimulator's '<model>.<system>.' prefix of an
    SSP's signals ('powertrain.engine_speed' stays). With `columns`, only those (and time)."""
    with open(path, newline="") as f:
        header = [h.strip().strip('"') for h in next(csv.reader(f))]
    names = [".".join(h.split(".")[-2:]) for h in header]
    wanted = [i for i, n in enumerate(names) if columns is None or n == "time" or n in columns]
    data = np.loadtxt(path, delimiter=",", skiprows=1, usecols=wanted, ndmin=2)
    return {names[i]: data[:, k] for k, i in enumerate(wanted)}


def _last_per_time(result: dict) -> dict:
    """OMSimulator writes every communication point twice (after the step, after updating the
    inputs): the last row of each time."""
    t = result["time"]
    keep = np.append(t[1:] != t[:-1], True)
    return {k: v[keep] for k, v in result.items()}


# ---- each FMU alone -------------------------------------------------------------------------------


@dataclass(frozen=True)
class Experiment:
    stop: float
    step: float
    tolerance: float

    @property
    def points(self) -> int:
        return round(self.stop / self.step)


def _experiment(fmu: Path) -> Experiment:
    de = read_model_description(str(fmu)).defaultExperiment
    assert float(de.startTime) == 0.0, fmu.name
    return Experiment(float(de.stopTime), float(de.stepSize), float(de.tolerance))


_REFERENCES = {}


def _reference(fmu: Path) -> np.ndarray:
    """fmpy's simulate_fmu of the DefaultExperiment (once per FMU)."""
    if fmu not in _REFERENCES:
        e = _experiment(fmu)
        _REFERENCES[fmu] = simulate_fmu(
            str(fmu), stop_time=e.stop, output_interval=e.step, relative_tolerance=e.tolerance
        )
    return _REFERENCES[fmu]


def _shared(ref: np.ndarray, got: dict) -> list[str]:
    names = [n for n in ref.dtype.names if n != "time" and n in got]
    assert names, "no column shared with fmpy's result"
    return names


def _assert_reaches_stop(ref: np.ndarray, got: dict, e: Experiment, tool: str):
    assert len(got["time"]) == len(ref) == e.points + 1, f"{tool}: {len(got['time'])} rows, fmpy {len(ref)}"
    assert got["time"][-1] == pytest.approx(e.stop, abs=1e-12), f"{tool} stopped at {got['time'][-1]} s"


def _assert_equal_to_printed_digits(ref: np.ndarray, got: dict, digits: int):
    """Every value is fmpy's printed with `digits` significant digits (formatted where they differ)."""
    bad = []
    for name in _shared(ref, got):
        y, x = ref[name].astype(float), got[name]
        rows = [i for i in np.flatnonzero(x != y) if float(f"{y[i]:.{digits}g}") != x[i]]
        if rows:
            i = rows[0]
            bad.append(f"{name}: {len(rows)} rows, first t={ref['time'][i]}: {x[i]!r} vs fmpy {y[i]!r}")
    assert not bad, "; ".join(bad)


def _assert_close(ref: np.ndarray, got: dict, rtol: float, atol: float):
    """|difference| <= rtol max |column| + atol, column by column."""
    bad = []
    for name in _shared(ref, got):
        y = ref[name].astype(float)
        diff = np.abs(got[name] - y)
        limit = rtol * np.abs(y).max() + atol
        if diff.max() > limit:
            i = int(diff.argmax())
            bad.append(f"{name}: |diff| {diff[i]:.3g} > {limit:.3g} at t={ref['time'][i]}")
    assert not bad, "; ".join(bad)


# `model` (and with it fmu_path) is parametrized by conftest.py: every FMU of modelDescription/.


def test_fmu_alone_in_fmusim(fmusim, fmu_path, tmp_path):
    e = _experiment(fmu_path)
    out = tmp_path / "out.csv"
    proc = _run(
        [
            fmusim,
            "--interface-type",
            "cs",
            "--stop-time",
            repr(e.stop),
            "--output-interval",
            repr(e.step),
            "--tolerance",
            repr(e.tolerance),
            "--output-file",
            out,
            fmu_path,
        ],
        cwd=tmp_path,
        env=dict(os.environ, TMPDIR=str(tmp_path)),
    )
    _assert_ran(proc, "fmusim")
    got, ref = _read_csv(out), _reference(fmu_path)
    _assert_reaches_stop(ref, got, e, "fmusim")
    _assert_equal_to_printed_digits(ref, got, digits=16)


def _checker_counts(log: str) -> dict:
    """fmuCheck's summary of what it found itself: {"Warning": n, "Error": n}."""
    checker = log.split("Checker reported:", 1)[1]
    return {kind: int(re.search(rf"(\d+) {kind}\(s\)", checker).group(1)) for kind in ("Warning", "Error")}


def test_fmu_alone_in_the_compliance_checker(fmucheck, fmu_path, tmp_path):
    e = _experiment(fmu_path)
    out = tmp_path / "out.csv"
    # -l 3: log warnings and errors; -n 0: output at every communication step (as fmpy's result).
    # fmuCheck exits 0 even when it reports errors: its summary says.
    cmd = [fmucheck, "-k", "cs", "-h", repr(e.step), "-s", repr(e.stop), "-n", "0", "-l", "3", "-t", tmp_path]
    proc = _run([*cmd, "-o", out, fmu_path], cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert _checker_counts(proc.stdout) == {"Warning": 0, "Error": 0}, proc.stdout[-3000:]
    fmu_errors = [line for line in proc.stdout.splitlines() if "FMU status:Error" in line or "FMU status:Fatal" in line]
    assert not fmu_errors, fmu_errors
    got, ref = _read_csv(out), _reference(fmu_path)
    _assert_reaches_stop(ref, got, e, "fmuCheck")
    _assert_close(ref, got, OMS_RTOL, OMS_ATOL)


def test_fmu_alone_in_omsimulator(omsimulator, fmu_path, tmp_path):
    e = _experiment(fmu_path)
    out = tmp_path / "out.csv"
    proc = _run(
        [
            omsimulator,
            fmu_path,
            "--mode=cs",
            f"--stopTime={e.stop!r}",
            f"--stepSize={e.step!r}",
            f"--intervals={e.points}",
            f"--tolerance={e.tolerance!r}",
            f"--resultFile={out}",
            f"--tempDir={tmp_path}",
        ],
        cwd=tmp_path,
    )
    _assert_ran(proc, "OMSimulator")
    got, ref = _last_per_time(_read_csv(out)), _reference(fmu_path)
    _assert_reaches_stop(ref, got, e, "OMSimulator")
    _assert_close(ref, got, OMS_RTOL, OMS_ATOL)


# ---- the SSPs -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Shift:
    lock_time: float  # first time powertrain.clutch2_locked is true (nan: never)
    end_time: float
    end_clutch1_locked: bool
    end_clutch2_locked: bool


def _shift(time, clutch1_locked, clutch2_locked) -> Shift:
    locked = np.flatnonzero(np.asarray(clutch2_locked, dtype=float) > 0.5)
    return Shift(
        float(time[locked[0]]) if locked.size else float("nan"),
        float(time[-1]),
        bool(clutch1_locked[-1] > 0.5),
        bool(clutch2_locked[-1] > 0.5),
    )


_FMPY_SHIFTS = {}


def _fmpy_ssp_shift(system: str) -> Shift:
    """fmpy.ssp with the SSD's default parameter set (once per system). fmpy.ssp stamps each row
    with the start of its step but records the values at its end: the row times + one step."""
    if system not in _FMPY_SHIFTS:
        from fmpy.ssp.simulation import simulate_ssp
        from fmpy.ssp.ssd import read_ssd, read_ssv

        path = str(SSPS[system])
        pset = read_ssv(path, resource=read_ssd(path).system.parameterBindings[0].source)
        r = simulate_ssp(path, stop_time=SSP_STOP, step_size=SSP_STEP, parameter_set=pset)
        _FMPY_SHIFTS[system] = _shift(
            r["time"] + SSP_STEP, r["powertrain.clutch1_locked"], r["powertrain.clutch2_locked"]
        )
    return _FMPY_SHIFTS[system]


def _omsimulator_hint(proc: subprocess.CompletedProcess) -> str:
    """The known cause of an initialization failure, named in the failure message."""
    if "Alg. loop" in proc.stdout and "[getReal] Unknown signal" in proc.stdout:
        return (
            " -- OMSimulator found an algebraic loop in initialization through every connection: an "
            "InitialUnknown without `dependencies` depends on all inputs (FMI 2.0), and its loop "
            "solver reads the Boolean clutchK_locked as Real. The ShiftController's initial outputs "
            "do not read the connected inputs: give its ModelStructure/InitialUnknowns their dependencies"
        )
    return ""


def _assert_shift_complete(shift: Shift, tool: str):
    assert shift.end_time == pytest.approx(SSP_STOP, abs=1e-9), f"{tool} stopped at {shift.end_time} s"
    assert np.isfinite(shift.lock_time), f"{tool}: clutch 2 never locked"
    assert shift.end_clutch2_locked and not shift.end_clutch1_locked, f"{tool}: shift not complete at the end"


@pytest.mark.parametrize("system", list(SSPS))
def test_ssp_in_omsimulator(omsimulator, system, tmp_path):
    out = tmp_path / "out.csv"
    # cwd: this OMSimulator build puts its temp folder in the working directory, whatever --tempDir says
    popen = _start(
        [
            omsimulator,
            SSPS[system],
            f"--stopTime={SSP_STOP!r}",
            f"--stepSize={SSP_STEP!r}",
            f"--intervals={round(SSP_STOP / SSP_STEP)}",
            f"--resultFile={out}",
            f"--tempDir={tmp_path}",
        ],
        cwd=tmp_path,
    )
    try:
        ref = _fmpy_ssp_shift(system)  # while OMSimulator runs
    except BaseException:
        popen.kill()
        popen.communicate()
        raise
    proc = _finish(popen)
    _assert_ran(proc, "OMSimulator", _omsimulator_hint(proc))
    r = _read_csv(out, columns={"powertrain.clutch1_locked", "powertrain.clutch2_locked"})
    got = _shift(r["time"], r["powertrain.clutch1_locked"], r["powertrain.clutch2_locked"])
    _assert_shift_complete(ref, "fmpy.ssp")
    _assert_shift_complete(got, "OMSimulator")
    assert abs(got.lock_time - ref.lock_time) <= LOCK_TOLERANCE, (
        f"clutch 2 locks at {got.lock_time:.4f} s in OMSimulator, {ref.lock_time:.4f} s in fmpy.ssp"
    )


def _bound_parameters(system: str) -> dict:
    """{instance.parameter: value} of the default parameter set, parameters only (the set also
    carries the connected inputs' operating point, which OMSimulator's initialization overwrites)."""
    from fmpy.ssp.ssd import read_ssd, read_ssv

    path = str(SSPS[system])
    kinds = {
        f"{comp.get('name')}.{conn.get('name')}": conn.get("kind")
        for comp in _ssd(system).findall("ssd:System/ssd:Elements/ssd:Component", NS)
        for conn in comp.findall("ssd:Connectors/ssd:Connector", NS)
    }
    pset = read_ssv(path, resource=read_ssd(path).system.parameterBindings[0].source)
    return {p.name: float(p.value) for p in pset.parameters if kinds[p.name] == "parameter"}


@pytest.mark.parametrize("system", list(SSPS))
def test_ssp_parameter_set_reaches_omsimulator(omsimulator, system, tmp_path):
    """OMSimulator applies the SSD's ParameterBinding (resources/<case>.ssv) itself, enumeration
    values given as ssv:Integer included: a 1 ms run reports the set's values."""
    out = tmp_path / "out.csv"
    proc = _run(
        [
            omsimulator,
            SSPS[system],
            "--stopTime=0.001",
            f"--stepSize={SSP_STEP!r}",
            "--intervals=10",
            "--addParametersToCSV=true",
            f"--resultFile={out}",
            f"--tempDir={tmp_path}",
        ],
        cwd=tmp_path,
    )
    _assert_ran(proc, "OMSimulator", _omsimulator_hint(proc))
    expected = _bound_parameters(system)
    got = _read_csv(out, columns=set(expected))
    assert {name: float(got[name][0]) for name in expected} == pytest.approx(expected, rel=1e-11)


def _ssd(system: str) -> ET.Element:
    with zipfile.ZipFile(SSPS[system]) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


@pytest.mark.parametrize("system", list(SSPS))
def test_ssd_carries_what_omsimulator_needs(system):
    """Valid SSP 1.0 for fmpy (read_ssd validates against the schema); every connector typed, every
    enumeration connector naming an ssd:Enumerations entry with its FMU's items; OMSimulator's
    fixed-step master at the fmpy.ssp step on the root system; DefaultExperiment 0..3 s."""
    from fmpy.ssp.ssd import read_ssd

    read_ssd(str(SSPS[system]))
    root = _ssd(system)
    enums = {
        e.get("name"): [(i.get("name"), int(i.get("value"))) for i in e.findall("ssc:Item", NS)]
        for e in root.findall("ssd:Enumerations/ssc:Enumeration", NS)
    }
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        md = read_model_description(str(FMU_DIR / Path(comp.get("source")).name))
        variables = {v.name: v for v in md.modelVariables}
        for conn in comp.findall("ssd:Connectors/ssd:Connector", NS):
            assert len(conn) == 1, f"{comp.get('name')}.{conn.get('name')}: no type"
            var = variables[conn.get("name")]
            if var.type == "Enumeration":
                assert enums[conn[0].get("name")] == [(i.name, int(i.value)) for i in var.declaredType.items]
    master = root.find(
        "ssd:System/ssd:Annotations/ssc:Annotation[@type='org.openmodelica']/oms:Annotations/"
        "oms:SimulationInformation/oms:FixedStepMaster",
        NS,
    )
    assert master is not None and float(master.get("stepSize")) == SSP_STEP
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert (float(experiment.get("startTime")), float(experiment.get("stopTime"))) == (0.0, SSP_STOP)
