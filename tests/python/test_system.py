"""The assembled systems: fmus/DualClutchTransmission.ssp and fmus/DualClutchTransmission_ideal.ssp
under fmpy.ssp and under the dct runner, and the four cases of docs/MODEL.md §4 with the real
ShiftController FMU: the shift completes, the results are clean, and the metrics have converged
in the communication step. W2011's findings are orderings of distributions, not of single runs:
test_findings.py.

Every case runs once per step size (1e-4 and 5e-5 s); the results are shared through
module-scoped fixtures.
"""

import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

from dct.analysis.metrics import shift_metrics  # noqa: E402
from dct.cosim.runner import Runner, simulate_case  # noqa: E402
from dct.ssp.reader import load_ssp  # noqa: E402
from dct.system.definition import CASES, FMU_DIR, SYSTEMS  # noqa: E402

HYDRAULIC_CASES = [c for c, case in CASES.items() if case.system == "hydraulic"]
# The upshift cases of W2011 (from 3rd); the downshift cases start in 4th (docs/MODEL.md §3, "Downshifts").
UPSHIFTS = [c for c, case in CASES.items() if case.parameters.get("controller.initial_gear", 3) == 3]
DOWNSHIFTS = [c for c in CASES if c not in UPSHIFTS]
#: The flare this controller holds in the hydraulic system (tests/downshifts.rs: 30 rpm, ideal).
FLARE_LIMIT_RPM = 50.0
REQUIRED = [FMU_DIR / f"{m}.fmu" for m in ("Powertrain", "ClutchHydraulics", "ShiftController")] + [
    s.ssp_path for s in SYSTEMS.values()
]


@pytest.fixture(scope="module", autouse=True)
def _built():
    missing = [str(p.relative_to(REPO)) for p in REQUIRED if not p.is_file()]
    if missing:
        pytest.fail(f"{', '.join(missing)} missing: package the FMUs and run `PYTHONPATH=python python -m dct.ssp`")


@pytest.fixture(scope="module")
def runs():
    """case -> {step: (Result, metrics)}; each case once per step size."""
    out = {}
    runners = {name: Runner(name) for name in SYSTEMS}
    try:
        for name, case in CASES.items():
            out[name] = {}
            for step in (1e-4, 5e-5):
                res = simulate_case(case, step=step, runner=runners[case.system])
                out[name][step] = (res, shift_metrics(res))
    finally:
        for r in runners.values():
            r.close()
    return out


def metrics(runs, case, step=1e-4):
    return runs[case][step][1]


# ---- the SSP files ---------------------------------------------------------------------------


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_ssp_under_fmpy(system):
    """fmpy.ssp.simulate_ssp runs the SSP with its default parameter set. fmpy does not apply the
    SSD's ParameterBindings itself, so the set is read and passed explicitly; it is a Jacobi
    master that starts every connector at 0.0, so only a short run is checked for sanity."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd, read_ssv

    path = SYSTEMS[system].ssp_path
    ssd = read_ssd(str(path))  # validates against the SSP 1.0 schema
    binding = ssd.system.parameterBindings[0].source
    result = simulate_ssp(
        str(path), stop_time=0.05, step_size=1e-4, parameter_set=read_ssv(str(path), resource=binding)
    )
    assert len(result) >= 499
    names = result.dtype.names
    assert "powertrain.engine_speed" in names
    for n in names:
        assert np.all(np.isfinite(result[n].astype(float))), n
    speed = result["powertrain.engine_speed"]
    assert speed[-1] == pytest.approx(80 / 3.6 / 0.32 * 4.443, rel=0.02)  # still in 3rd at 80 km/h


@pytest.mark.parametrize("system", list(SYSTEMS))
def test_ssp_under_runner(system):
    """The runner reads the SSP (its components, connections and default parameter set) and the
    connections are exactly the ones of dct/system/definition.py; a short run starts steady in 3rd."""
    sysdef, fmu_dir, params = load_ssp(SYSTEMS[system].ssp_path)
    try:
        assert sysdef.instances == SYSTEMS[system].instances
        assert sorted(sysdef.connections) == sorted(SYSTEMS[system].connections)
        with Runner(sysdef, fmu_dir=fmu_dir) as r:
            res = r.run(params, stop_time=0.05, step=1e-4)
        assert not np.isnan(res.data).any()
        assert np.all(res["powertrain.clutch1_locked"] == 1)
        assert np.ptp(res["powertrain.vehicle_acceleration"]) < 1e-2  # no start-up transient (measured 0.0044 m/s2)
    finally:
        shutil.rmtree(fmu_dir.parent, ignore_errors=True)


# ---- every case --------------------------------------------------------------------------------


@pytest.mark.parametrize("case", list(CASES))
def test_shift_completes(runs, case):
    """Upshifts within 0.6 s, downshifts within 0.8 s of the command (issue: the on-coming clutch
    locked, the off-going one open and carrying nothing)."""
    m = metrics(runs, case)
    up = case in UPSHIFTS
    on, off = (2, 1) if up else (1, 2)
    assert not m["has_nan"]
    assert math.isfinite(m["t_lockup"]), f"clutch {on} never locked"
    assert m["shift_duration"] <= (0.6 if up else 0.8), f"shift took {m['shift_duration']:.3f} s"
    assert m[f"end_clutch{on}_locked"] and not m[f"end_clutch{off}_locked"]
    assert abs(m[f"end_clutch{off}_torque"]) < 1.0, f"clutch {off} still carries torque"
    gear = 4 if up else 3
    assert m["end_gear"] == gear and m["end_engaged_gear"] == gear


@pytest.mark.parametrize("case", list(CASES))
def test_no_chatter_after_lockup(runs, case):
    assert metrics(runs, case)["lock_chatter"] == 0


@pytest.mark.parametrize("case", [c for c in CASES if c != "downshift"])
def test_no_offgoing_slip_before_torque_phase(runs, case):
    """(A power-on downshift slips the off-going clutch in its inertia phase, before the torque
    phase, on purpose.)"""
    m = metrics(runs, case)
    assert not m["offgoing_slip_before_torque_phase"], (
        f"clutch 1 slipped before the torque phase (max |slip| {m['offgoing_max_slip_before_torque_phase']:.3g} rad/s)"
    )


@pytest.mark.parametrize("case", [c for c in HYDRAULIC_CASES if c in UPSHIFTS])
def test_torque_hole(runs, case):
    assert metrics(runs, case)["torque_hole_pct"] <= 20.0


@pytest.mark.parametrize("case", DOWNSHIFTS)
def test_downshift_flare_and_tie_up(runs, case):
    """The engine at most FLARE_LIMIT_RPM above 3rd's synchronous speed, and the clutches never
    working against each other with more than 10 N.m beyond the handover (docs/MODEL.md §3, "Downshifts")."""
    m = metrics(runs, case)
    assert m["flare_rpm"] <= FLARE_LIMIT_RPM, f"flare {m['flare_rpm']:.0f} rpm"
    assert m["tie_up_torque"] <= 10.0, f"tie-up {m['tie_up_torque']:.1f} N.m"


@pytest.mark.parametrize("case", list(CASES))
def test_no_engine_torque_chatter(runs, case):
    """The engine torque in the inertia phase has no oscillation above 20 Hz larger than 20 N.m
    peak to peak (metrics.ripple_pp)."""
    assert metrics(runs, case)["engine_torque_ripple_inertia"] <= 20.0


# ---- the FMU defaults are the documented hydraulic case ---------------------------------------


def _ssp_lock_time(parameter_set):
    from fmpy.ssp.simulation import simulate_ssp

    r = simulate_ssp(str(SYSTEMS["hydraulic"].ssp_path), stop_time=3.0, step_size=1e-4, parameter_set=parameter_set)
    locked = np.flatnonzero(r["powertrain.clutch2_locked"].astype(float) > 0.5)
    assert locked.size, "clutch 2 never locked"
    return float(r["time"][locked[0]])


def test_fmu_defaults_are_the_hydraulic_case():
    """The hydraulic case sets no parameter that differs from the FMU defaults: under fmpy.ssp (a
    Jacobi master that applies no SSV by itself) the shift run with only the operating point of
    resources/hydraulic.ssv (the inputs' values at the start: one FMU's start value cannot be
    both the engaged clutch's full current and the open clutch's zero) locks within 1 ms of the
    run with the whole file, and the case table holds no hydraulic-case parameter."""
    import copy

    from fmpy.ssp.ssd import read_ssd, read_ssv

    from dct.system.definition import COMMON, case_parameters

    path = str(SYSTEMS["hydraulic"].ssp_path)
    full = read_ssv(path, resource=read_ssd(path).system.parameterBindings[0].source)
    inputs_only = copy.copy(full)
    inputs_only.parameters = [p for p in full.parameters if p.name not in COMMON]
    assert len(inputs_only.parameters) < len(full.parameters)
    assert abs(_ssp_lock_time(inputs_only) - _ssp_lock_time(full)) <= 1e-3
    assert case_parameters(CASES["hydraulic"]) == COMMON
    from fmpy import read_model_description

    for name, value in COMMON.items():  # the common scenario is the FMUs' own start values
        inst, _, var = name.partition(".")
        md = read_model_description(str(FMU_DIR / f"{SYSTEMS['hydraulic'].instances[inst]}.fmu"))
        start = next(v.start for v in md.modelVariables if v.name == var)
        assert float(start) == float(value), name


# ---- convergence in the communication step --------------------------------------------------------

CONVERGED = {  # metric -> absolute floor below which a difference does not count
    "shift_duration": 1e-3,
    "torque_hole_pct": 0.5,
    "max_abs_jerk": 0.0,
    "post_lockup_pp_wheel": 0.0,
    "post_lockup_pp_vehicle": 0.0,
    "clutch1_friction_energy": 5.0,
    "clutch2_friction_energy": 5.0,
}


@pytest.mark.parametrize("case", list(CASES))
def test_metrics_converged_in_step(runs, case):
    a, b = metrics(runs, case, 1e-4), metrics(runs, case, 5e-5)
    bad = []
    for key, floor in CONVERGED.items():
        x, y = a[key], b[key]
        if abs(x - y) > max(0.05 * max(abs(x), abs(y)), floor):
            bad.append(f"{key}: {x:.4g} (1e-4 s) vs {y:.4g} (5e-5 s)")
    assert not bad, "; ".join(bad)
