"""The packaged ShiftController FMU driven through fmpy: closed loop with the Powertrain FMU in
ideal actuation (the 3-4 upshift completes, phase events are logged), sample placement
independent of the communication step, serialization of the controller state."""

import math

import pytest

from fmu_harness import FMU_DIR, Fmu

PLANT_TO_CONTROLLER = [
    "engine_speed",
    "drum_speed",
    "transmission_speed",
    "clutch1_torque_estimate",
    "clutch2_torque_estimate",
    "engine_torque",
    "clutch1_locked",
    "clutch2_locked",
]


@pytest.fixture(scope="module")
def fmus():
    ctrl, pt = Fmu(FMU_DIR / "ShiftController.fmu"), Fmu(FMU_DIR / "Powertrain.fmu")
    yield ctrl, pt
    ctrl.cleanup()
    pt.cleanup()


def closed_loop(fmus, h, t_end=3.0, **controller_values):
    ctrl_fmu, pt_fmu = fmus
    # fmpy's logger proxy is process-global: messages of every instance reach the logger of the
    # instance created last, so the controller (whose log is checked) is created last.
    p = pt_fmu.instance("powertrain")
    c = ctrl_fmu.instance("controller", logging=True)
    c.slave.setDebugLogging(True, ["logEvents", "logStatusWarning"])
    c.initialize(stop_time=t_end, actuation=2, **controller_values)
    p.initialize(stop_time=t_end, tolerance=1e-7)
    n = round(t_end / h)
    trace = []
    for _ in range(n):
        c.set(**{name: p.get(name) for name in PLANT_TO_CONTROLLER})
        p.set(
            throttle=c.get("throttle"),
            clutch1_clamp_force=c.get("clutch1_force_command"),
            clutch2_clamp_force=c.get("clutch2_force_command"),
        )
        c.step(h)
        p.step(h)
        trace.append(
            (c.time, c.get("shift_phase"), p.get("clutch1_locked"), p.get("clutch2_locked"), c.get("throttle"))
        )
    result = {
        name: c.get(name)
        for name in [
            "current_gear",
            "shift_phase",
            "shift_duration",
            "torque_phase_start_time",
            "inertia_phase_start_time",
            "lockup_start_time",
            "shift_command_time",
        ]
    }
    log = c.messages()
    c.free()
    p.free()
    return result, trace, log


def test_closed_loop_upshift_with_the_powertrain_fmu(fmus):
    result, trace, log = closed_loop(fmus, 1e-3)
    assert result["current_gear"] == 4 and result["shift_phase"] == 0
    assert result["shift_command_time"] == pytest.approx(2.0)
    assert result["torque_phase_start_time"] == pytest.approx(2.1)
    assert result["inertia_phase_start_time"] == pytest.approx(2.15)
    assert 0.2 < result["shift_duration"] < 0.6
    _, _, locked1, locked2, _ = trace[-1]
    assert (locked1, locked2) == (False, True)
    assert all(math.isfinite(x[4]) for x in trace)
    phases = [m for m in log if m.startswith("phase ")]
    assert phases[:3] == [
        "phase 1 (preparation) at t=2.000 s",
        "phase 2 (torque phase) at t=2.100 s",
        "phase 3 (inertia phase) at t=2.150 s",
    ]
    assert phases[3].startswith("phase 4 (lock-up)") and phases[4].startswith("phase 0 (steady)")


def test_phase_starts_do_not_depend_on_the_communication_step(fmus):
    fine, _, _ = closed_loop(fmus, 1e-4, t_end=2.3)
    coarse, _, _ = closed_loop(fmus, 5e-3, t_end=2.3)
    for key in ["shift_command_time", "torque_phase_start_time", "inertia_phase_start_time"]:
        assert fine[key] == pytest.approx(coarse[key], abs=1e-12), key


def test_serialized_state_continues_identically(fmus):
    ctrl_fmu, _ = fmus
    c = ctrl_fmu.instance("controller")
    c.initialize(shift_start_time=0.01)
    c.set(engine_speed=308.5, drum_speed=308.5, transmission_speed=69.44, clutch1_torque_estimate=172.0)
    for _ in range(50):
        c.step(1e-3)
    state = c.slave.serializeFMUstate(c.slave.getFMUstate())
    t_saved = c.time
    outputs = []
    for _ in range(100):
        c.step(1e-3)
        outputs.append((c.get("clutch2_solenoid_current"), c.get("shift_phase"), c.get("throttle")))
    c.slave.setFMUstate(c.slave.deSerializeFMUstate(state))
    c.time = t_saved
    replay = []
    for _ in range(100):
        c.step(1e-3)
        replay.append((c.get("clutch2_solenoid_current"), c.get("shift_phase"), c.get("throttle")))
    assert replay == outputs
    assert {p for _, p, _ in outputs} >= {1, 2}
    c.free()
