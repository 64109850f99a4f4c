//! Parameters of one clutch circuit (docs/MODEL.md §2.4). Every value is an engineering estimate
//! (W2011 gives none). The set is the generated `Parameters` of modelDescription/ClutchHydraulics.xml
//! (field names, defaults and bounds from the XML); this file adds what follows from it and the
//! checks the XML cannot express.

use super::orifice::circle_area;

pub use crate::generated::clutch_hydraulics::enums::InitialState;
use crate::generated::clutch_hydraulics::CalculatedParameters;
/// Every parameter of the circuit, SI units, named as in the XML.
pub use crate::generated::clutch_hydraulics::Parameters as Params;

impl Params {
    /// The calculated parameters of the XML, from these parameters.
    pub fn calculated(&self) -> CalculatedParameters {
        CalculatedParameters {
            closing_feedback_area: self.closing_feedback_area(),
            opening_feedback_area: self.opening_feedback_area(),
            kiss_point_pressure: self.kiss_point_pressure(),
            kiss_point_current: self.current_for_pressure(self.kiss_point_pressure()),
            pressure_per_current: self.pressure_per_current(),
        }
    }

    /// A₁ = π D_s²/4, the closing-end feedback area.
    pub fn closing_feedback_area(&self) -> f64 {
        circle_area(self.spool_diameter)
    }
    /// A₂ = A₁ − (A₁ − A₂), the opening-end feedback area.
    pub fn opening_feedback_area(&self) -> f64 {
        self.closing_feedback_area() - self.feedback_area_difference
    }
    /// Kiss-point pressure (F_s0 + k_s X_0)/A_p: the clutch pressure at which the piston
    /// touches the plates in steady state.
    pub fn kiss_point_pressure(&self) -> f64 {
        (self.return_spring_preload + self.return_spring_stiffness * self.contact_travel) / self.piston_area
    }
    /// Static gain K_i/(A₁ − A₂) of the valve near null (Pa per A).
    pub fn pressure_per_current(&self) -> f64 {
        self.solenoid_force_gain / self.feedback_area_difference
    }
    /// Current whose near-null control pressure (K_i i − F_v0)/(A₁ − A₂) equals `pressure`.
    pub fn current_for_pressure(&self, pressure: f64) -> f64 {
        (pressure * self.feedback_area_difference + self.spool_spring_preload) / self.solenoid_force_gain
    }

    /// Check every value against the XML's bounds and every combination the model relies on;
    /// the message names the FMU parameter at fault.
    pub fn validate(&self) -> Result<(), String> {
        self.check_bounds()?;
        let a1 = self.closing_feedback_area();
        if self.feedback_area_difference >= a1 {
            return Err(format!(
                "feedback_area_difference ({:e} m2) must be below the spool face area pi spool_diameter^2/4 = {:e} m2",
                self.feedback_area_difference, a1
            ));
        }
        // Both feedback chambers must keep a positive volume over the whole spool travel.
        if self.feedback_chamber_volume <= 1.01 * a1 * self.spool_travel {
            return Err(format!(
                "feedback_chamber_volume ({:e} m3) must exceed the volume swept by the spool, A1 spool_travel = {:e} m3",
                self.feedback_chamber_volume,
                a1 * self.spool_travel
            ));
        }
        if self.coil_time_constant > 0.0 && self.coil_time_constant < 1e-7 {
            return Err(format!("coil_time_constant must be 0 (no lag) or >= 1e-7 s (is {})", self.coil_time_constant));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_give_the_consequences_of_model_md() {
        let p = Params::default();
        p.validate().unwrap();
        assert!((p.closing_feedback_area() - 38.48e-6).abs() < 0.01e-6);
        assert!((p.opening_feedback_area() - 30.48e-6).abs() < 0.01e-6);
        // 1.27 bar
        assert!((p.kiss_point_pressure() - 1.269e5).abs() < 0.001e5, "{}", p.kiss_point_pressure());
        // 1 A <-> 2.0 MPa near null
        assert!(((18.0 - 2.0) / p.feedback_area_difference - 2.0e6).abs() < 1.0);
    }

    #[test]
    fn validation_names_the_parameter() {
        let p = Params { feedback_area_difference: 1e-4, ..Params::default() };
        assert!(p.validate().unwrap_err().contains("feedback_area_difference"));
        let p = Params { piston_mass: 0.0, ..Params::default() };
        assert!(p.validate().unwrap_err().contains("piston_mass"));
        let p = Params { feedback_chamber_volume: 1e-9, ..Params::default() };
        assert!(p.validate().unwrap_err().contains("feedback_chamber_volume"));
        let p = Params { vapour_pressure: 1e5, ..Params::default() };
        assert!(p.validate().unwrap_err().contains("vapour_pressure"));
    }
}
