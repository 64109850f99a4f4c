//! The ClutchHydraulics' reference scenario (`Model::reference_scenario`: the FMU's reference
//! results, crates/package/src/reference.rs).

use crate::fmi2::model::{Scenario, Signal};

/// From the steady state at 0 A: at 10 ms a fast fill at the maximum current for 45 ms, then
/// within one step down to the current whose static valve balance gives ≈ 6.7 bar
/// (docs/MODEL.md §2.2/§2.4).
pub fn reference(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
    let i_max = start("max_current")?;
    let i_hold =
        (6.7e5 * start("feedback_area_difference")? + start("spool_spring_preload")?) / start("solenoid_force_gain")?;
    Ok(Scenario {
        stop_time: 0.4,
        signals: vec![
            Signal {
                name: "solenoid_current",
                points: vec![(0.0, 0.0), (0.009, 0.0), (0.01, i_max), (0.055, i_max), (0.056, i_hold)],
            },
            Signal::hold("supply_pressure", start("supply_pressure")?),
        ],
    })
}
