//! Calibration of the shift controller (docs/MODEL.md §3) and the torque → pressure → current map.
//! Values marked *est.* in the FMU descriptions are engineering estimates; every field is an FMU
//! parameter of the same name.

use serde::{Deserialize, Serialize};

use crate::checks;

/// Engine control in the inertia phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Strategy {
    /// Throttle reduced so that the engine speed follows the synchronous speed of the new gear.
    Speed,
    /// As `Speed`, and near synchronisation the engine torque matches the clutch torque.
    SpeedTorque,
}

/// What the controller drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Actuation {
    /// Solenoid currents (ClutchHydraulics).
    Hydraulic,
    /// Clamp forces straight into the powertrain.
    Ideal,
}

/// Shape of the torque handover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TorquePhaseMode {
    Ramp,
    Step,
}

/// Source of the on-coming target torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TargetTorqueMode {
    /// gain × T_req.
    Estimate,
    /// `fixed_target_torque`.
    Fixed,
}

/// Every calibration, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerParams {
    pub shift_start_time: f64,
    pub strategy: Strategy,
    pub actuation: Actuation,
    pub torque_estimate_gain: f64,
    pub sample_period: f64,
    pub initial_gear: i32,
    pub preparation_time: f64,
    pub fast_fill_time: f64,
    pub fast_fill_current: f64,
    pub kiss_point_margin: f64,
    pub offgoing_pressure_margin: f64,
    pub torque_phase_time: f64,
    pub torque_phase_mode: TorquePhaseMode,
    pub target_torque_mode: TargetTorqueMode,
    pub fixed_target_torque: f64,
    pub deceleration_torque_time: f64,
    pub inertia_phase_time: f64,
    pub max_inertia_phase_time: f64,
    pub speed_controller_gain: f64,
    pub speed_controller_integral_gain: f64,
    pub sync_speed_filter_time: f64,
    pub acceleration_window: f64,
    pub oncoming_damping_gain: f64,
    pub balancing_slip_threshold: f64,
    pub balancing_min_slip_rate: f64,
    pub lockup_slip_threshold: f64,
    pub lockup_time: f64,
    pub torque_restoration_rate: f64,
    pub engine_inertia: f64,
    pub drum_inertia: f64,
    /// γ₁ (3rd, clutch 1), γ₂ (4th, clutch 2).
    pub gear_ratio: [f64; 2],
    pub friction_surfaces: f64,
    pub kinetic_friction_coefficient: f64,
    pub static_friction_coefficient: f64,
    pub clutch_outer_radius: f64,
    pub clutch_inner_radius: f64,
    pub piston_area: f64,
    pub return_spring_preload: f64,
    pub return_spring_stiffness: f64,
    pub contact_travel: f64,
    pub solenoid_force_gain: f64,
    pub spool_spring_preload: f64,
    pub feedback_area_difference: f64,
    pub spool_spring_stiffness: f64,
    pub radial_clearance: f64,
    pub supply_pressure: f64,
    pub plate_pack_stiffness: f64,
    pub max_current: f64,
    pub ideal_lock_capacity: f64,
    pub handover_torque_ratio: f64,
    pub target_ramp_time: f64,
    pub offgoing_release_torque: f64,
    pub handover_tracking_time: f64,
    pub torque_estimate_filter_time: f64,
}

impl Default for ControllerParams {
    fn default() -> Self {
        ControllerParams {
            shift_start_time: 2.0,
            strategy: Strategy::Speed,
            actuation: Actuation::Hydraulic,
            torque_estimate_gain: 1.0,
            sample_period: 1e-3,
            initial_gear: 3,
            preparation_time: 0.1,
            fast_fill_time: 0.038,
            fast_fill_current: 1.0,
            kiss_point_margin: 4e4,
            offgoing_pressure_margin: 2e5,
            torque_phase_time: 0.05,
            torque_phase_mode: TorquePhaseMode::Ramp,
            target_torque_mode: TargetTorqueMode::Estimate,
            fixed_target_torque: 300.0,
            deceleration_torque_time: 0.0,
            inertia_phase_time: 0.3,
            max_inertia_phase_time: 1.0,
            speed_controller_gain: 10.0,
            speed_controller_integral_gain: 200.0,
            sync_speed_filter_time: 0.05,
            acceleration_window: 0.15,
            oncoming_damping_gain: 0.0,
            balancing_slip_threshold: 20.0,
            balancing_min_slip_rate: 20.0,
            lockup_slip_threshold: 0.5,
            lockup_time: 0.1,
            torque_restoration_rate: 2500.0,
            engine_inertia: 0.6,
            drum_inertia: 0.2,
            gear_ratio: [4.443, 3.3912],
            friction_surfaces: 8.0,
            kinetic_friction_coefficient: 0.12,
            static_friction_coefficient: 0.14,
            clutch_outer_radius: 0.1,
            clutch_inner_radius: 0.075,
            piston_area: 6.5e-3,
            return_spring_preload: 600.0,
            return_spring_stiffness: 1.5e5,
            contact_travel: 1.5e-3,
            solenoid_force_gain: 18.0,
            spool_spring_preload: 2.0,
            feedback_area_difference: 8e-6,
            spool_spring_stiffness: 3000.0,
            radial_clearance: 5e-6,
            supply_pressure: 2.5e6,
            plate_pack_stiffness: 2e7,
            max_current: 1.0,
            ideal_lock_capacity: 1000.0,
            handover_torque_ratio: 1.3,
            target_ramp_time: 0.05,
            offgoing_release_torque: 5.0,
            handover_tracking_time: 0.01,
            torque_estimate_filter_time: 0.2,
        }
    }
}

impl ControllerParams {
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
        torque.max(0.0) / (self.friction_surfaces * mu * self.effective_radius())
    }

    /// Torque n μ R_eff F of clamp force `force`.
    pub fn torque_for_force(&self, force: f64, mu: f64) -> f64 {
        self.friction_surfaces * mu * self.effective_radius() * force.max(0.0)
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
        self.friction_surfaces * self.kinetic_friction_coefficient * self.effective_radius() * self.piston_area
    }

    /// Ideal actuation: clamp force of a locked clutch (static capacity `ideal_lock_capacity`).
    pub fn ideal_lock_force(&self) -> f64 {
        self.force_for_torque(self.ideal_lock_capacity, self.static_friction_coefficient)
    }

    /// Engine plus drum inertia (what the on-coming clutch and the engine decelerate).
    pub fn input_inertia(&self) -> f64 {
        self.engine_inertia + self.drum_inertia
    }

    /// Check every value; the message names the FMU parameter.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("sample_period", self.sample_period),
            ("inertia_phase_time", self.inertia_phase_time),
            ("max_inertia_phase_time", self.max_inertia_phase_time),
            ("balancing_min_slip_rate", self.balancing_min_slip_rate),
            ("engine_inertia", self.engine_inertia),
            ("drum_inertia", self.drum_inertia),
            ("clutch1_gear_ratio", self.gear_ratio[0]),
            ("clutch2_gear_ratio", self.gear_ratio[1]),
            ("friction_surfaces", self.friction_surfaces),
            ("kinetic_friction_coefficient", self.kinetic_friction_coefficient),
            ("static_friction_coefficient", self.static_friction_coefficient),
            ("clutch_outer_radius", self.clutch_outer_radius),
            ("piston_area", self.piston_area),
            ("solenoid_force_gain", self.solenoid_force_gain),
            ("feedback_area_difference", self.feedback_area_difference),
            ("max_current", self.max_current),
            ("supply_pressure", self.supply_pressure),
            ("plate_pack_stiffness", self.plate_pack_stiffness),
        ];
        checks::positive(&positive)?;
        let non_negative = [
            ("torque_estimate_gain", self.torque_estimate_gain),
            ("preparation_time", self.preparation_time),
            ("fast_fill_time", self.fast_fill_time),
            ("fast_fill_current", self.fast_fill_current),
            ("offgoing_pressure_margin", self.offgoing_pressure_margin),
            ("torque_phase_time", self.torque_phase_time),
            ("fixed_target_torque", self.fixed_target_torque),
            ("deceleration_torque_time", self.deceleration_torque_time),
            ("speed_controller_gain", self.speed_controller_gain),
            ("speed_controller_integral_gain", self.speed_controller_integral_gain),
            ("sync_speed_filter_time", self.sync_speed_filter_time),
            ("acceleration_window", self.acceleration_window),
            ("oncoming_damping_gain", self.oncoming_damping_gain),
            ("balancing_slip_threshold", self.balancing_slip_threshold),
            ("lockup_slip_threshold", self.lockup_slip_threshold),
            ("lockup_time", self.lockup_time),
            ("torque_restoration_rate", self.torque_restoration_rate),
            ("clutch_inner_radius", self.clutch_inner_radius),
            ("return_spring_preload", self.return_spring_preload),
            ("return_spring_stiffness", self.return_spring_stiffness),
            ("contact_travel", self.contact_travel),
            ("spool_spring_preload", self.spool_spring_preload),
            ("spool_spring_stiffness", self.spool_spring_stiffness),
            ("ideal_lock_capacity", self.ideal_lock_capacity),
            ("handover_torque_ratio", self.handover_torque_ratio),
            ("target_ramp_time", self.target_ramp_time),
            ("offgoing_release_torque", self.offgoing_release_torque),
            ("handover_tracking_time", self.handover_tracking_time),
            ("torque_estimate_filter_time", self.torque_estimate_filter_time),
            ("radial_clearance", self.radial_clearance),
        ];
        checks::non_negative(&non_negative)?;
        checks::finite(&[("shift_start_time", self.shift_start_time), ("kiss_point_margin", self.kiss_point_margin)])?;
        if self.clutch_inner_radius >= self.clutch_outer_radius {
            return Err(format!(
                "clutch_inner_radius ({}) must be below clutch_outer_radius ({})",
                self.clutch_inner_radius, self.clutch_outer_radius
            ));
        }
        if !(self.initial_gear == 3 || self.initial_gear == 4) {
            return Err(format!("initial_gear must be 3 or 4 (is {})", self.initial_gear));
        }
        if self.gear_ratio[0] <= self.gear_ratio[1] {
            return Err(format!(
                "clutch1_gear_ratio ({}) must exceed clutch2_gear_ratio ({}): 3rd is the lower gear",
                self.gear_ratio[0], self.gear_ratio[1]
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
        let p = ControllerParams { gear_ratio: [3.0, 4.0], ..Default::default() };
        assert!(p.validate().unwrap_err().contains("clutch1_gear_ratio"));
    }
}
