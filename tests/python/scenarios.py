"""Per-FMU scenarios for the generic FMI-behaviour tests (test_fmi_behaviour.py), and the input
programmes the physics tests share with them.

A scenario says how to drive an FMU so that the behaviour tests exercise its interesting parts
(for the Powertrain a clutch handover with lock events, for the ClutchHydraulics a fast fill with
end-stop and plate-contact events): which inputs to drive and how, which outputs to observe, where
to take the rollback and serialization checkpoints, how to drive a second, different instance,
and which input perturbations the feedthrough test applies. Everything else (the names used for
the bad-value cases) is derived from the model description in test_fmi_behaviour.py. A model
without an entry here gets `default_scenario`: start-value inputs, every output observed."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from fmu_harness import Instance, ramp

# ------------------------------------------------------------------------------------------
# Powertrain: clutch handover. From T0 clutch 1 releases over 50 ms while clutch 2 applies to
# the clamp force of 300 N.m kinetic torque (docs/MODEL.md §1.4: T = n mu_D R_eff F).
# ------------------------------------------------------------------------------------------

T0, RAMP = 0.1, 0.05

POWERTRAIN_PARAMS = [
    "engine_inertia",
    "drum_inertia",
    "vehicle_inertia",
    "clutch1_gear_ratio",
    "clutch2_gear_ratio",
    "effective_transmission_inertia",
    "clutch_effective_radius",
    "kinetic_friction_coefficient",
    "static_friction_coefficient",
    "friction_surfaces",
]


def powertrain_params(inst):
    return inst.get_all(POWERTRAIN_PARAMS)


def handover_inputs(p, f1_start):
    f300 = 300.0 / (p["friction_surfaces"] * p["kinetic_friction_coefficient"] * p["clutch_effective_radius"])
    return {
        "clutch1_clamp_force": lambda t: ramp(t, T0, RAMP, f1_start, 0.0),
        "clutch2_clamp_force": lambda t: ramp(t, T0, RAMP, 0.0, f300),
    }


def powertrain_handover(inst):
    return handover_inputs(powertrain_params(inst), inst.get("clutch1_clamp_force"))


# ------------------------------------------------------------------------------------------
# ClutchHydraulics: fast fill (i = i_max for 25 ms) then the current for ~6.7 bar
# (≈ 300 N.m with the Powertrain's clutch, docs/MODEL.md §2.4).
# ------------------------------------------------------------------------------------------

FAST_FILL = 0.025
HOLD_PRESSURE = 6.7e5


def valve_current(inst, pressure, spool_position=0.0):
    """Current whose static valve balance K_i i - F_v0 - k_v x = P (A1 - A2) gives the control
    pressure `pressure` at spool position x (docs/MODEL.md §2.2), from the FMU's own parameters."""
    k_i = inst.get("solenoid_force_gain")
    return (
        pressure * inst.get("feedback_area_difference")
        + inst.get("spool_spring_preload")
        + inst.get("spool_spring_stiffness") * spool_position
    ) / k_i


def fast_fill_inputs(inst, hold_pressure=HOLD_PRESSURE, t_fill=FAST_FILL):
    i_max = inst.get("max_current")
    i_hold = valve_current(inst, hold_pressure)
    return {"solenoid_current": lambda t: i_max if t < t_fill - 1e-12 else i_hold}


@dataclass
class Scenario:
    #: inputs(instance after initialization) -> {input name: f(t)}
    inputs: Callable[[Instance], dict]
    observed: tuple
    stop: float = 0.4
    rollback_at: float = 0.12
    serialize_at: float = 0.13
    reset_stop: float = 0.3
    #: the second instance of the two-instance test: start values and inputs (functions of t)
    other_start: dict = field(default_factory=dict)
    other_inputs: dict = field(default_factory=dict)
    #: feedthrough test: input -> perturbed value; start values of a second operating point in
    #: which every declared dependency responds
    perturb: dict = field(default_factory=dict)
    responsive_start: dict = field(default_factory=dict)
    #: inputs set before initialization mode so that every initial unknown responds to the inputs
    #: ModelStructure lists for it
    operating_point: dict = field(default_factory=dict)
    #: observed outputs that must change after the rollback/serialization checkpoints (events
    #: the continuation has to cross)
    crossed: tuple = ()


SCENARIOS = {
    "Powertrain": Scenario(
        inputs=powertrain_handover,
        observed=(
            "engine_speed",
            "drum_speed",
            "transmission_speed",
            "wheel_speed",
            "clutch1_torque",
            "clutch2_torque",
            "clutch1_slip_speed",
            "clutch2_slip_speed",
            "wheel_acceleration",
        ),
        stop=0.4,
        rollback_at=0.12,
        serialize_at=0.13,
        reset_stop=0.3,
        other_start={"throttle": 0.8, "initial_vehicle_speed": 15.0},
        other_inputs={"clutch1_clamp_force": lambda t: 5000.0 + 1000.0 * math.sin(50 * t)},
        # clutch 1 locked after one step; the perturbations reach slipping and locked cases
        perturb={"throttle": 0.6, "clutch1_clamp_force": 500.0, "clutch2_clamp_force": 2000.0, "road_grade": 0.05},
        # clutch 2 slipping, where every listed output responds
        responsive_start={"clutch2_clamp_force": 100.0},
    ),
    "ClutchHydraulics": Scenario(
        inputs=fast_fill_inputs,
        observed=(
            "clutch_pressure",
            "control_pressure",
            "piston_position",
            "spool_position",
            "clamp_force",
            "flow_to_clutch",
            "spool_velocity",
            "piston_velocity",
            "piston_contact",
            "spool_at_stop",
            "solver_steps",
            "solver_rhs_evaluations",
            "solver_rejected_steps",
            "solver_events",
        ),
        # The plates touch at ≈ 51 ms: both checkpoints lie inside the fill, with the spool moving
        # and the step-size hint far below the communication step, and the continuation crosses
        # the contact event.
        stop=0.15,
        rollback_at=0.03,
        serialize_at=0.04,
        reset_stop=0.1,
        other_start={"initial_state": 2, "supply_pressure": 2.0e6},
        other_inputs={"solenoid_current": lambda t: 0.5 + 0.4 * math.sin(200 * t)},
        perturb={"solenoid_current": 0.8, "supply_pressure": 1.0e6},
        crossed=("piston_contact", "solver_events"),
    ),
    "ShiftController": Scenario(
        inputs=lambda inst: controller_plant_signals(),
        observed=(
            "clutch1_solenoid_current",
            "clutch2_solenoid_current",
            "clutch1_force_command",
            "clutch2_force_command",
            "throttle",
            "shift_phase",
            "current_gear",
            "target_clutch_torque",
        ),
        # The upshift requested at 50 ms: both checkpoints lie in the preparation phase and the
        # continuation crosses the start of the torque phase (50 ms + 100 ms preparation).
        stop=0.3,
        rollback_at=0.12,
        serialize_at=0.13,
        reset_stop=0.3,
        other_start={"accelerator_pedal": 0.6, "strategy": 2},
        other_inputs={"accelerator_pedal": lambda t: 0.6 + 0.2 * math.sin(20 * t)},
        # In steady state (phase 0) the controller reads only the pedal; the others matter in a shift.
        perturb={"accelerator_pedal": 0.5},
        # 80 km/h in 3rd: the engine map's torque depends on both the pedal and the engine speed
        operating_point={"engine_speed": 308.5, "drum_speed": 308.5, "transmission_speed": 69.44},
        crossed=("shift_phase",),
    ),
}


def controller_plant_signals():
    """A steady 3rd-gear plant at 80 km/h (docs/MODEL.md §1.10), and the driver asking for 4th at 50 ms."""
    omega_t = 22.222 / 0.32
    constant = {
        "engine_speed": 4.443 * omega_t,
        "drum_speed": 4.443 * omega_t,
        "transmission_speed": omega_t,
        "clutch1_pressure": 19.0e5,
        "clutch2_pressure": 0.0,
        "clutch1_torque_estimate": 180.0,
        "clutch2_torque_estimate": 0.0,
        "engine_torque": 207.0,
        "clutch1_locked": True,
        "clutch2_locked": False,
    }
    signals = {name: (lambda value: lambda t: value)(value) for name, value in constant.items()}  # noqa: B023 (bound)
    signals["requested_gear"] = lambda t: 4 if t >= 0.05 - 1e-12 else 3
    return signals


def default_scenario(md):
    outputs = tuple(u.variable.name for u in md.outputs)
    return Scenario(
        inputs=lambda inst: {}, observed=outputs, stop=0.2, rollback_at=0.05, serialize_at=0.07, reset_stop=0.1
    )


def scenario_for(model, md):
    return SCENARIOS.get(model) or default_scenario(md)
