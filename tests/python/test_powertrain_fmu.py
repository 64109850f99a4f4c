"""The packaged Powertrain FMU, driven through fmpy: physics against independent truth
(quasi-static rigid-body motion, energy balance, communication-step independence of clutch
events). The FMI behaviour a master relies on (instances, rollback, serialization, reset,
determinism, direct feedthrough as declared, bad calls and bad values) is tested for every FMU in
test_fmi_behaviour.py, with the Powertrain's clutch handover as its scenario."""

import pytest
from fmpy.fmi1 import FMICallException

from fmu_harness import FMU_DIR, Fmu, run
from scenarios import RAMP, T0, handover_inputs
from scenarios import powertrain_params as params

FMU_PATH = FMU_DIR / "Powertrain.fmu"
ERROR = 3


@pytest.fixture(scope="module")
def fmu():
    if not FMU_PATH.exists():
        pytest.fail(f"{FMU_PATH} missing: run the packaging command first")
    f = Fmu(FMU_PATH)
    yield f
    f.cleanup()


def lock_time(result, slip="clutch2_slip_speed", flag="clutch2_locked"):
    """Lock instant from the samples: the slip's zero crossing, linearly extrapolated from the
    last two slipping samples, which must fall inside the step where the flag turns on."""
    t, s, locked = result["time"], result[slip], result[flag]
    n = next(i for i, x in enumerate(locked) if x)
    assert n >= 2, "locked from the start"
    t_cross = t[n - 1] + s[n - 1] / (s[n - 2] - s[n - 1]) * (t[n - 1] - t[n - 2])
    assert t[n - 1] - 1e-12 <= t_cross <= t[n] + 1e-9, (t[n - 1], t_cross, t[n])
    return t_cross


def run_handover(fmu, h, stop=1.0, tolerance=None, record=()):
    inst = fmu.instance("handover")
    inst.initialize(tolerance=tolerance)
    p = params(inst)
    f1 = inst.get("clutch1_clamp_force")
    result = run(inst, stop, h, handover_inputs(p, f1), record=record)
    inst.free()
    return result


# ------------------------------------------------------------------------------------------
# Physics
# ------------------------------------------------------------------------------------------


def test_steady_start_has_no_oscillation(fmu):
    """Throttle 0.3 in 3rd, clutch 1 holding 1000 N.m: the wheel acceleration follows the
    quasi-static rigid-body value (gamma_1 T_E - T_V)/J_total at every instant."""
    inst = fmu.instance("steady")
    inst.initialize(throttle=0.3)
    p = params(inst)
    capacity = inst.get("clutch1_capacity")
    assert capacity == pytest.approx(1000.0, rel=1e-3)
    g1 = p["clutch1_gear_ratio"]
    j_total = (
        (p["engine_inertia"] + p["drum_inertia"]) * g1**2 + p["effective_transmission_inertia"] + p["vehicle_inertia"]
    )
    worst = 0.0
    for k in range(101):
        if k:
            inst.step(1e-3)
        a = inst.get("wheel_acceleration")
        a_qs = (g1 * inst.get("engine_torque") - inst.get("road_load_torque")) / j_total
        worst = max(worst, abs(a - a_qs))
        assert inst.get("clutch1_locked") and not inst.get("clutch2_locked")
    assert worst < 0.005, f"max deviation from quasi-static {worst:.2e} rad/s2"
    # Later the trend follows the engine map and the road load: still quasi-static at 3 s.
    while inst.time < 3.0 - 1e-9:
        inst.step(1e-2)
    a_qs = (g1 * inst.get("engine_torque") - inst.get("road_load_torque")) / j_total
    assert inst.get("wheel_acceleration") == pytest.approx(a_qs, abs=0.005)
    # Locked: the drum turns exactly with the transmission; the engine and the wheel follow up
    # to the quasi-static twist rates of the shafts.
    assert inst.get("drum_speed") == pytest.approx(g1 * inst.get("transmission_speed"), rel=1e-12)
    assert inst.get("engine_speed") == pytest.approx(g1 * inst.get("wheel_speed"), rel=1e-4)
    inst.free()


def test_handover_lock_time_independent_of_communication_step(fmu):
    record = ("clutch2_slip_speed", "clutch2_locked", "clutch1_locked")
    coarse = run_handover(fmu, 1e-3, record=record)
    fine = run_handover(fmu, 1e-5, record=record)
    t_coarse, t_fine = lock_time(coarse), lock_time(fine)
    assert T0 + RAMP < t_fine < 1.0
    assert abs(t_coarse - t_fine) < 1e-3, f"lock at {t_coarse:.5f} s (h=1e-3) vs {t_fine:.5f} s (h=1e-5)"
    for r in (coarse, fine):
        # Clutch 1 has released for good; clutch 2, held at only 350 N.m static capacity, may
        # break away again under the 4th-gear shuttle mode (6.9 Hz), but as physical stick-slip:
        # lock and break-away alternate at most once per ~1/(4 * 6.9 Hz), never step to step.
        assert not any(locked for t, locked in zip(r["time"], r["clutch1_locked"]) if t >= 0.2)
        flags = r["clutch2_locked"]
        switches = [r["time"][i] for i in range(1, len(flags)) if flags[i] != flags[i - 1]]
        gaps = [b - a for a, b in zip(switches, switches[1:])]
        assert all(g > 5e-3 for g in gaps), f"lock flag of clutch 2 chatters: switches at {switches}"


def test_handover_lock_time_converges_with_tolerance(fmu):
    record = ("clutch2_slip_speed", "clutch2_locked")
    loose = lock_time(run_handover(fmu, 1e-4, tolerance=1e-5, record=record))
    tight = lock_time(run_handover(fmu, 1e-4, tolerance=1e-9, record=record))
    assert abs(loose - tight) < 1e-4


def test_energy_balance_over_handover(fmu):
    names = (
        "engine_work",
        "road_load_work",
        "clutch1_friction_energy",
        "clutch2_friction_energy",
        "damper_energy",
        "kinetic_energy",
        "spring_energy",
    )
    r = run_handover(fmu, 1e-4, record=names)
    work_in = r["engine_work"][-1] - r["engine_work"][0]
    losses = sum(
        r[n][-1] - r[n][0]
        for n in ("road_load_work", "clutch1_friction_energy", "clutch2_friction_energy", "damper_energy")
    )
    stored = sum(r[n][-1] - r[n][0] for n in ("kinetic_energy", "spring_energy"))
    assert r["clutch2_friction_energy"][-1] > 100.0, "the handover dissipates energy in clutch 2"
    residual = work_in - losses - stored
    assert abs(residual) < 1e-3 * abs(work_in), f"residual {residual:.3e} J of {work_in:.3e} J"


def test_torque_estimate_matches_clutch_torque(fmu):
    """W2011 Eqs. 11-13 with exact derivatives give |T_C| in every mode."""
    r = run_handover(
        fmu, 1e-3, record=("clutch1_torque", "clutch2_torque", "clutch1_torque_estimate", "clutch2_torque_estimate")
    )
    for k in (1, 2):
        for tc, est in zip(r[f"clutch{k}_torque"], r[f"clutch{k}_torque_estimate"]):
            assert est == pytest.approx(abs(tc), abs=1e-6 * 1000)


def test_table2_fit_preset(fmu):
    inst = fmu.instance("preset")
    inst.initialize(parameter_preset=2)
    assert inst.get("effective_transmission_inertia") == pytest.approx(2.47)
    assert inst.get("effective_driveshaft_stiffness") == pytest.approx(1.17e5)
    inst.free()


def test_user_engine_map_file(fmu, tmp_path):
    csv = tmp_path / "flat map.csv"
    csv.write_text("throttle_percent,1000,6000\n0,100,100\n100,100,100\n")
    inst = fmu.instance("map")
    inst.initialize(engine_map_file=csv.as_uri())
    assert inst.get("engine_torque") == pytest.approx(100.0)
    inst.free()
    inst = fmu.instance("map-path")
    inst.initialize(engine_map_file=str(csv))
    assert inst.get("engine_torque") == pytest.approx(100.0)
    inst.free()


@pytest.mark.parametrize(
    "content, line",
    [
        (None, None),  # missing file
        ("", None),  # empty
        ("throttle_percent,1000,2000\n0,10,20\n100,abc,30\n", 3),  # non-numeric
        ("throttle_percent,2000,1000\n0,10,20\n100,20,30\n", 1),  # non-monotonic speed axis
    ],
)
def test_bad_engine_map_file_fails_initialization(fmu, tmp_path, content, line):
    path = tmp_path / "engine.csv"
    if content is not None:
        path.write_text(content)
    inst = fmu.instance("badmap")
    inst.slave.setupExperiment(startTime=0.0)
    inst.set(engine_map_file=str(path))
    with pytest.raises(FMICallException) as e:
        inst.slave.enterInitializationMode()
        inst.slave.exitInitializationMode()
    assert e.value.status == ERROR
    text = " ".join(inst.messages(ERROR))
    assert "engine.csv" in text, text
    if line is not None:
        assert f"line {line}" in text, text
    inst.slave.freeInstance()
