//! Calibration of the shift controller (docs/MODEL.md §3) and the torque → pressure → current map.
//! Values marked *est.* in the FMU descriptions are engineering estimates. The set is the
//! generated `Parameters` of modelDescription/ShiftController.xml (names, defaults and bounds
//! from the XML); this file adds the map and the checks the XML cannot express.

pub use crate::generated::shift_controller::enums::{
    Actuation, ShiftType, Strategy, TargetTorqueMode, TorquePhaseMode,
};
use crate::generated::shift_controller::CalculatedParameters;
/// Every calibration, SI units, named as in the XML.
pub use crate::generated::shift_controller::Parameters as ControllerParams;

impl ControllerParams {
    /// The calculated parameters of the XML, from these parameters.
    pub fn calculated(&self) -> CalculatedParameters {
        CalculatedParameters {
            clutch_effective_radius: self.effective_radius(),
            kiss_point_pressure: self.kiss_point_pressure(),
            kiss_point_current: self.current_for_pressure(self.kiss_point_pressure()),
            ideal_lock_force: self.ideal_lock_force(),
            torque_per_pressure: self.torque_per_pressure(),
        }
    }

    /// Gear ratio γ_k of clutch `k` (0: 3rd, clutch 1; 1: 4th, clutch 2), final drive included.
    pub fn gear_ratio(&self, k: usize) -> f64 {
        [self.clutch1_gear_ratio, self.clutch2_gear_ratio][k]
    }

    /// Number of friction surfaces n, as a factor.
    fn surfaces(&self) -> f64 {
        f64::from(self.friction_surfaces)
    }

    /// R_eff = (2/3)(r_o³ − r_i³)/(r_o² − r_i²).
    pub fn effective_radius(&self) -> f64 {
        let (ro, ri) = (self.clutch_outer_radius, self.clutch_inner_radius);
        2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri)
    }

    /// Pre-load of the piston at the plates, F_s0 + k_s X_0 (N).
    fn spring_force_at_contact(&self) -> f64 {
        self.return_spring_preload + self.return_spring_stiffness * self.contact_travel
    }

    /// Kiss-point pressure (F_s0 + k_s X_0)/A_p.
    pub fn kiss_point_pressure(&self) -> f64 {
        self.spring_force_at_contact() / self.piston_area
    }

    /// Clamp force n μ R_eff F = T → F for torque `torque` with friction coefficient `mu`.
    pub fn force_for_torque(&self, torque: f64, mu: f64) -> f64 {
        torque.max(0.0) / (self.surfaces() * mu * self.effective_radius())
    }

    /// Torque n μ R_eff F of clamp force `force`.
    pub fn torque_for_force(&self, force: f64, mu: f64) -> f64 {
        self.surfaces() * mu * self.effective_radius() * force.max(0.0)
    }

    /// 1 + k_s/k_pack: on the pack the piston moves on by F_A/k_pack, so the return spring
    /// takes k_s F_A/k_pack more.
    fn pack_compliance_factor(&self) -> f64 {
        1.0 + self.return_spring_stiffness / self.plate_pack_stiffness
    }

    /// Steady clamp force of clutch pressure `pressure`: F_A = P A_p − F_s0 − k_s x_p with
    /// x_p = X_0 + F_A/k_pack, ≥ 0.
    pub fn force_for_pressure(&self, pressure: f64) -> f64 {
        (pressure * self.piston_area - self.spring_force_at_contact()).max(0.0) / self.pack_compliance_factor()
    }

    /// Clutch pressure of clamp force `force` (the inverse of [`Self::force_for_pressure`] above the kiss point).
    pub fn pressure_for_force(&self, force: f64) -> f64 {
        (force.max(0.0) * self.pack_compliance_factor() + self.spring_force_at_contact()) / self.piston_area
    }

    /// Steady spool position at control pressure `pressure` with no flow to the clutch: the
    /// leakage through the closed edge (area π D_s c_r) balances the flow through the slightly
    /// open one (π D_s √(x² + c_r²)), turbulent, tank at 0 and line at `supply_pressure`:
    /// x = −c_r √((P_L − 2P)/P) below P_L/2 (exhaust side open), +c_r √((2P − P_L)/(P_L − P)) above.
    pub fn steady_spool_position(&self, pressure: f64) -> f64 {
        let (pl, c) = (self.supply_pressure, self.radial_clearance);
        let p = pressure.clamp(1e-3 * pl, (1.0 - 1e-3) * pl);
        if 2.0 * p < pl {
            -c * ((pl - 2.0 * p) / p).sqrt()
        } else {
            c * ((2.0 * p - pl) / (pl - p)).sqrt()
        }
    }

    /// Pressure for torque `torque` with coefficient `mu`.
    pub fn pressure_for_torque(&self, torque: f64, mu: f64) -> f64 {
        self.pressure_for_force(self.force_for_torque(torque, mu))
    }

    /// Torque of steady pressure `pressure` with coefficient `mu` (0 below the kiss point).
    pub fn torque_for_pressure(&self, pressure: f64, mu: f64) -> f64 {
        self.torque_for_force(self.force_for_pressure(pressure), mu)
    }

    /// Steady valve balance P_c = (K_i i − F_v0 − k_v x)/(A₁ − A₂) solved for i, with x the
    /// steady spool position at P_c; clamped to [0, i_max].
    pub fn current_for_pressure(&self, pressure: f64) -> f64 {
        let x = if pressure > 0.0 { self.steady_spool_position(pressure) } else { 0.0 };
        let i =
            (pressure * self.feedback_area_difference + self.spool_spring_preload + self.spool_spring_stiffness * x)
                / self.solenoid_force_gain;
        i.clamp(0.0, self.max_current)
    }

    /// Steady control pressure of current `current` (the inverse of
    /// [`Self::current_for_pressure`] by bisection; may be negative below the preload, where the
    /// spool term is left out).
    pub fn pressure_for_current(&self, current: f64) -> f64 {
        let linear = (self.solenoid_force_gain * current - self.spool_spring_preload) / self.feedback_area_difference;
        if linear <= 0.0 {
            return linear;
        }
        let f = |p: f64| {
            (p * self.feedback_area_difference
                + self.spool_spring_preload
                + self.spool_spring_stiffness * self.steady_spool_position(p))
                / self.solenoid_force_gain
        };
        let (mut lo, mut hi) = (0.0, 2.0 * linear + self.supply_pressure);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < current {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Kinetic torque gain n μ_D R_eff A_p above the kiss point (N·m/Pa).
    pub fn torque_per_pressure(&self) -> f64 {
        self.surfaces() * self.kinetic_friction_coefficient * self.effective_radius() * self.piston_area
    }

    /// Ideal actuation: clamp force of a locked clutch (static capacity `ideal_lock_capacity`).
    pub fn ideal_lock_force(&self) -> f64 {
        self.force_for_torque(self.ideal_lock_capacity, self.static_friction_coefficient)
    }

    /// Engine plus drum inertia (what the on-coming clutch and the engine decelerate).
    pub fn input_inertia(&self) -> f64 {
        self.engine_inertia + self.drum_inertia
    }

    /// Check every value against the XML's bounds and the combinations the controller relies
    /// on; the message names the FMU parameter.
    pub fn validate(&self) -> Result<(), String> {
        self.check_bounds()?;
        if self.clutch_inner_radius >= self.clutch_outer_radius {
            return Err(format!(
                "clutch_inner_radius ({}) must be below clutch_outer_radius ({})",
                self.clutch_inner_radius, self.clutch_outer_radius
            ));
        }
        if self.clutch1_gear_ratio <= self.clutch2_gear_ratio {
            return Err(format!(
                "clutch1_gear_ratio ({}) must exceed clutch2_gear_ratio ({}): 3rd is the lower gear",
                self.clutch1_gear_ratio, self.clutch2_gear_ratio
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_the_plant_defaults() {
        let p = ControllerParams::default();
        p.validate().unwrap();
        let pt = crate::powertrain::PowertrainParams::table1();
        assert!((p.effective_radius() - pt.r_eff()).abs() < 1e-15);
        assert!((p.ideal_lock_force() - pt.force_for_static_capacity(1000.0)).abs() < 1e-9);
        // The ideal force command round-trips through the pressure space.
        let f = p.ideal_lock_force();
        assert!((p.force_for_pressure(p.pressure_for_force(f)) - f).abs() < 1e-6);
        let h = crate::hydraulics::params::Params::default();
        assert!((p.kiss_point_pressure() - h.kiss_point_pressure()).abs() < 1e-9);
        // The spool term k_v x (the edge-leakage balance) is under 10 mA next to the near-null map.
        for pressure in [0.5e5, 1.27e5, 7e5, 19e5] {
            assert!((p.current_for_pressure(pressure) - h.current_for_pressure(pressure)).abs() < 1e-2);
        }
        // 300 N.m ≈ 6.7 bar, 1000 N.m ≈ 19 bar (docs/MODEL.md §2.4).
        assert!((p.pressure_for_torque(300.0, 0.12) - 6.7e5).abs() < 0.1e5);
        assert!((p.pressure_for_torque(1000.0, 0.12) - 19.0e5).abs() < 0.7e5);
    }

    #[test]
    fn map_round_trips() {
        let p = ControllerParams::default();
        for t in [0.0, 10.0, 226.0, 300.0, 800.0] {
            let pr = p.pressure_for_torque(t, p.kinetic_friction_coefficient);
            assert!((p.torque_for_pressure(pr, p.kinetic_friction_coefficient) - t).abs() < 1e-9);
            let i = p.current_for_pressure(pr);
            if pr > 0.0 {
                assert!((p.pressure_for_current(i) - pr).abs() < 1e-3, "{pr}");
            }
        }
        assert_eq!(p.current_for_pressure(1e9), p.max_current);
        assert_eq!(p.current_for_pressure(-1e9), 0.0);
    }

    #[test]
    fn validation_names_the_parameter() {
        let p = ControllerParams { sample_period: 0.0, ..Default::default() };
        assert!(p.validate().unwrap_err().contains("sample_period"));
        let p = ControllerParams { initial_gear: 5, ..Default::default() };
        assert!(p.validate().unwrap_err().contains("initial_gear"));
        let p = ControllerParams { clutch1_gear_ratio: 3.0, clutch2_gear_ratio: 4.0, ..Default::default() };
        assert!(p.validate().unwrap_err().contains("clutch1_gear_ratio"));
    }
}
