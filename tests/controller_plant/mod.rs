//! The wiring of a ShiftController (through its FMU binding's `Values`) to the real Powertrain in
//! a Rust co-simulation loop, ideal actuation: shared by tests/shift_controller.rs and
//! tests/downshifts.rs.
#![allow(dead_code)]

use dct_fmu::fmi2::description::Values;
use dct_fmu::generated::shift_controller::var;
use dct_fmu::powertrain::{Inputs as PtInputs, Outputs as PtOutputs};

/// The Powertrain's outputs into the controller's inputs (the connections of docs/INTERFACES.md).
pub fn set_plant_outputs(v: &mut Values, o: &PtOutputs) {
    v.set_real(var::ENGINE_SPEED, o.engine_speed);
    v.set_real(var::DRUM_SPEED, o.drum_speed);
    v.set_real(var::TRANSMISSION_SPEED, o.transmission_speed);
    v.set_real(var::CLUTCH1_TORQUE_ESTIMATE, o.clutch1_torque_estimate);
    v.set_real(var::CLUTCH2_TORQUE_ESTIMATE, o.clutch2_torque_estimate);
    v.set_real(var::ENGINE_TORQUE, o.engine_torque);
    v.set_boolean(var::CLUTCH1_LOCKED, o.clutch1_locked);
    v.set_boolean(var::CLUTCH2_LOCKED, o.clutch2_locked);
}

/// The controller's throttle and force commands as the Powertrain's inputs, on a level road.
pub fn plant_inputs(v: &Values) -> PtInputs {
    PtInputs {
        throttle: v.real(var::THROTTLE),
        clutch1_clamp_force: v.real(var::CLUTCH1_FORCE_COMMAND),
        clutch2_clamp_force: v.real(var::CLUTCH2_FORCE_COMMAND),
        road_grade: 0.0,
    }
}

/// The torques [T_C1, T_C2] the clutches transmit (N·m).
pub fn clutch_torques(o: &PtOutputs) -> [f64; 2] {
    [o.clutch1_torque, o.clutch2_torque]
}

/// Which clutch is locked.
pub fn locked(o: &PtOutputs) -> [bool; 2] {
    [o.clutch1_locked, o.clutch2_locked]
}
