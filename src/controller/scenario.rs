//! The ShiftController's reference scenario (`Model::reference_scenario`: the FMU's reference
//! results, crates/package/src/reference.rs).

use crate::fmi2::model::{Scenario, Signal};

/// A steady 3rd-gear plant at 80 km/h (docs/MODEL.md §1.10) and an upshift request at 50 ms.
pub fn reference(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
    let omega_t = 22.222 / 0.32;
    Ok(Scenario {
        stop_time: 0.4,
        signals: vec![
            Signal::hold("accelerator_pedal", start("accelerator_pedal")?),
            Signal { name: "requested_gear", points: vec![(0.0, 3.0), (0.05, 4.0)] },
            Signal::hold("engine_speed", 4.443 * omega_t),
            Signal::hold("drum_speed", 4.443 * omega_t),
            Signal::hold("transmission_speed", omega_t),
            Signal::hold("clutch1_pressure", 19.0e5),
            Signal::hold("clutch2_pressure", 0.0),
            Signal::hold("clutch1_torque_estimate", 180.0),
            Signal::hold("clutch2_torque_estimate", 0.0),
            Signal::hold("engine_torque", 207.0),
            Signal::hold("clutch1_locked", 1.0),
            Signal::hold("clutch2_locked", 0.0),
        ],
    })
}
