//! The wiring of a ShiftController (through its FMU binding's `Values`) to the real Powertrain in
//! a Rust co-simulation loop, ideal actuation: shared by tests/shift_controller.rs and
//! tests/downshifts.rs.

use dct_fmu::fmi2::description::Values;
use dct_fmu::generated::shift_controller::var;
use dct_fmu::powertrain::{Inputs as PtInputs, Outputs as PtOutputs};

/// The Powertrain's outputs into the controller's inputs (the connections of docs/INTERFACES.md).
pub fn set_plant_outputs(v: &mut Values, o: &PtOutputs) {
    v.set_real(var::ENGINE_SPEED, o.engine_speed);
    v.set_real(var::DRUM_SPEED, o.drum_speed);
    v.set_real(var::TRANSMISSION_SPEED, o.transmission_speed);
    v.set_real(var::CLUTCH1_TORQUE_ESTIMATE, o.torque_estimate[0]);
    v.set_real(var::CLUTCH2_TORQUE_ESTIMATE, o.torque_estimate[1]);
    v.set_real(var::ENGINE_TORQUE, o.engine_torque);
    v.set_boolean(var::CLUTCH1_LOCKED, o.locked[0]);
    v.set_boolean(var::CLUTCH2_LOCKED, o.locked[1]);
}

/// The controller's throttle and force commands as the Powertrain's inputs, on a level road.
pub fn plant_inputs(v: &Values) -> PtInputs {
    PtInputs {
        throttle: v.real(var::THROTTLE),
        clamp_force: [v.real(var::CLUTCH1_FORCE_COMMAND), v.real(var::CLUTCH2_FORCE_COMMAND)],
        road_grade: 0.0,
    }
}
