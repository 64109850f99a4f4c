//! Parameters of one clutch circuit (docs/MODEL.md §2.4). Every value is an engineering estimate
//! (W2011 gives none); every one is an FMU parameter of the same name as the field.

use serde::{Deserialize, Serialize};

use crate::checks;

use super::orifice::circle_area;

/// How the circuit starts (FMU parameter `initial_state`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum InitialState {
    /// The steady state of the inputs at initialization (no start-up transient).
    Steady,
    /// At rest and empty: spool on its exhaust stop (−x_max), piston on its stop, every pressure 0 (gauge).
    Empty,
}

/// Parameters in SI units; field names are the FMU parameter names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// ρ, kg/m³
    pub fluid_density: f64,
    /// β, Pa
    pub bulk_modulus: f64,
    /// C_d
    pub discharge_coefficient: f64,
    /// p_tr, Pa
    pub laminar_transition_pressure: f64,
    /// gauge vapour limit, Pa (negative)
    pub vapour_pressure: f64,
    /// D_s, m
    pub spool_diameter: f64,
    /// m_s, kg
    pub spool_mass: f64,
    /// c_s, N·s/m
    pub spool_damping: f64,
    /// k_v, N/m
    pub spool_spring_stiffness: f64,
    /// F_v0, N
    pub spool_spring_preload: f64,
    /// x_max, m
    pub spool_travel: f64,
    /// c_r, m
    pub radial_clearance: f64,
    /// A₁ − A₂, m²
    pub feedback_area_difference: f64,
    /// K_i, N/A
    pub solenoid_force_gain: f64,
    /// i_max, A
    pub max_current: f64,
    /// τ_i, s (0 = no coil lag)
    pub coil_time_constant: f64,
    /// d_in, m
    pub inlet_orifice_diameter: f64,
    /// d_ex, m
    pub exhaust_orifice_diameter: f64,
    /// d_f, m
    pub damping_orifice_diameter: f64,
    /// d_o, m
    pub outlet_orifice_diameter: f64,
    /// d_l, m
    pub feed_orifice_diameter: f64,
    /// V_s, m³
    pub supply_gallery_volume: f64,
    /// V_c, m³
    pub control_gallery_volume: f64,
    /// V_e, m³
    pub exhaust_gallery_volume: f64,
    /// V_f, m³ (each feedback chamber at x = 0)
    pub feedback_chamber_volume: f64,
    /// V_o, m³
    pub outlet_line_volume: f64,
    /// V_k0, m³
    pub clutch_dead_volume: f64,
    /// A_p, m²
    pub piston_area: f64,
    /// m_p, kg
    pub piston_mass: f64,
    /// c_p, N·s/m
    pub piston_damping: f64,
    /// F_s0, N
    pub return_spring_preload: f64,
    /// k_s, N/m
    pub return_spring_stiffness: f64,
    /// X_0, m
    pub contact_travel: f64,
    /// k_pack, N/m
    pub plate_pack_stiffness: f64,
    /// c_pack, N·s/m
    pub plate_pack_damping: f64,
    pub initial_state: InitialState,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            fluid_density: 850.0,
            bulk_modulus: 1.5e9,
            discharge_coefficient: 0.65,
            laminar_transition_pressure: 1e4,
            vapour_pressure: -1e5,
            spool_diameter: 7e-3,
            spool_mass: 0.02,
            spool_damping: 5.0,
            spool_spring_stiffness: 3000.0,
            spool_spring_preload: 2.0,
            spool_travel: 0.4e-3,
            radial_clearance: 5e-6,
            feedback_area_difference: 8e-6,
            solenoid_force_gain: 18.0,
            max_current: 1.0,
            coil_time_constant: 0.0,
            inlet_orifice_diameter: 3e-3,
            exhaust_orifice_diameter: 3e-3,
            damping_orifice_diameter: 0.6e-3,
            outlet_orifice_diameter: 4e-3,
            feed_orifice_diameter: 4e-3,
            supply_gallery_volume: 0.5e-6,
            control_gallery_volume: 1.0e-6,
            exhaust_gallery_volume: 0.5e-6,
            feedback_chamber_volume: 0.2e-6,
            outlet_line_volume: 2.0e-6,
            clutch_dead_volume: 15e-6,
            piston_area: 6.5e-3,
            piston_mass: 0.5,
            piston_damping: 500.0,
            return_spring_preload: 600.0,
            return_spring_stiffness: 1.5e5,
            contact_travel: 1.5e-3,
            plate_pack_stiffness: 2e7,
            plate_pack_damping: 2e3,
            initial_state: InitialState::Steady,
        }
    }
}

impl Params {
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

    /// Check every value and every combination the model relies on; the message names the
    /// FMU parameter at fault.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("fluid_density", self.fluid_density),
            ("bulk_modulus", self.bulk_modulus),
            ("discharge_coefficient", self.discharge_coefficient),
            ("laminar_transition_pressure", self.laminar_transition_pressure),
            ("spool_diameter", self.spool_diameter),
            ("spool_mass", self.spool_mass),
            ("spool_travel", self.spool_travel),
            ("radial_clearance", self.radial_clearance),
            ("feedback_area_difference", self.feedback_area_difference),
            ("solenoid_force_gain", self.solenoid_force_gain),
            ("max_current", self.max_current),
            ("inlet_orifice_diameter", self.inlet_orifice_diameter),
            ("exhaust_orifice_diameter", self.exhaust_orifice_diameter),
            ("damping_orifice_diameter", self.damping_orifice_diameter),
            ("outlet_orifice_diameter", self.outlet_orifice_diameter),
            ("feed_orifice_diameter", self.feed_orifice_diameter),
            ("supply_gallery_volume", self.supply_gallery_volume),
            ("control_gallery_volume", self.control_gallery_volume),
            ("exhaust_gallery_volume", self.exhaust_gallery_volume),
            ("feedback_chamber_volume", self.feedback_chamber_volume),
            ("outlet_line_volume", self.outlet_line_volume),
            ("clutch_dead_volume", self.clutch_dead_volume),
            ("piston_area", self.piston_area),
            ("piston_mass", self.piston_mass),
            ("contact_travel", self.contact_travel),
        ];
        checks::positive(&positive)?;
        let non_negative = [
            ("spool_damping", self.spool_damping),
            ("spool_spring_stiffness", self.spool_spring_stiffness),
            ("spool_spring_preload", self.spool_spring_preload),
            ("coil_time_constant", self.coil_time_constant),
            ("piston_damping", self.piston_damping),
            ("return_spring_preload", self.return_spring_preload),
            ("return_spring_stiffness", self.return_spring_stiffness),
            ("plate_pack_stiffness", self.plate_pack_stiffness),
            ("plate_pack_damping", self.plate_pack_damping),
        ];
        checks::non_negative(&non_negative)?;
        if !(self.vapour_pressure.is_finite() && self.vapour_pressure <= 0.0) {
            return Err(format!("vapour_pressure is a gauge pressure and must be <= 0 (is {})", self.vapour_pressure));
        }
        if self.discharge_coefficient > 1.0 {
            return Err(format!("discharge_coefficient must not exceed 1 (is {})", self.discharge_coefficient));
        }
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
