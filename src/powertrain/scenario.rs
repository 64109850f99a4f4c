//! The Powertrain's reference scenario (`Model::reference_scenario`: the FMU's reference
//! results, crates/package/src/reference.rs).

use crate::fmi2::model::{Scenario, Signal};

/// Clutch handover (docs/MODEL.md §1.4): from 0.1 s clutch 1 releases over 50 ms while clutch 2
/// applies to the clamp force of 300 N·m kinetic torque, T = n μ_D R_eff F; it locks at
/// ≈ 0.52 s (and slips again while its capacity is marginal).
pub fn reference(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
    let f1 = start("clutch1_clamp_force")?;
    let f300 = 300.0
        / (start("friction_surfaces")? * start("kinetic_friction_coefficient")? * start("clutch_effective_radius")?);
    Ok(Scenario {
        stop_time: 1.0,
        signals: vec![
            Signal { name: "clutch1_clamp_force", points: vec![(0.0, f1), (0.1, f1), (0.15, 0.0)] },
            // Like a shift controller, the full clamp force once clutch 2 has locked.
            Signal {
                name: "clutch2_clamp_force",
                points: vec![(0.0, 0.0), (0.1, 0.0), (0.15, f300), (0.6, f300), (0.65, f1)],
            },
            Signal::hold("throttle", start("throttle")?),
            Signal::hold("road_grade", start("road_grade")?),
        ],
    })
}
