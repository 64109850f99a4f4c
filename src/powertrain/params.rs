//! Powertrain parameters (docs/MODEL.md §1.8) and the two documented presets.

use serde::{Deserialize, Serialize};

use crate::checks;

/// Which values the transmission inertia I_T and drive-shaft stiffness K_T take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preset {
    /// W2011 Table 1 as printed: I_T = 0.28 kg·m², K_T = 16 000 N·m/rad.
    Table1,
    /// dct-fmu's least-squares fit to W2011 Table 2's closed-clutch modes:
    /// I_T = 2.47 kg·m², K_T = 1.17e5 N·m/rad (our fit, not the paper's data).
    Table2Fit,
    /// I_T and K_T as given.
    Custom,
}

impl Preset {
    /// (I_T, K_T) of the preset, `None` for `Custom`.
    pub fn transmission_values(self) -> Option<(f64, f64)> {
        match self {
            Preset::Table1 => Some((0.28, 16_000.0)),
            Preset::Table2Fit => Some((2.47, 1.17e5)),
            Preset::Custom => None,
        }
    }
}

/// Every parameter of the powertrain, SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PowertrainParams {
    /// Engine and flywheel inertia I_E (kg·m²).
    pub i_e: f64,
    /// Clutch drum inertia I_D (kg·m²).
    pub i_d: f64,
    /// Transmission inertia I_T referred to the wheel (kg·m²).
    pub i_t: f64,
    /// Vehicle inertia I_V at the wheel (kg·m²).
    pub i_v: f64,
    /// Engine–drum stiffness K_D (N·m/rad).
    pub k_d: f64,
    /// Drive-shaft stiffness K_T (N·m/rad).
    pub k_t: f64,
    /// Engine–drum damping C_D (N·m·s/rad).
    pub c_d: f64,
    /// Drive-shaft damping C_T (N·m·s/rad).
    pub c_t: f64,
    /// Gear ratios γ₁ (3rd, clutch 1) and γ₂ (4th, clutch 2), final drive included.
    pub gamma: [f64; 2],
    /// Rolling radius R_W (m).
    pub r_w: f64,
    /// Number of friction surfaces n.
    pub n_surfaces: f64,
    /// Outer and inner radius of the friction lining r_o, r_i (m).
    pub r_o: f64,
    pub r_i: f64,
    /// Kinetic and static friction coefficients μ_D, μ_S.
    pub mu_d: f64,
    pub mu_s: f64,
    /// Vehicle mass M_v (kg), frontal area A_v (m²), drag C_x, rolling C_r, air density (kg/m³),
    /// gravity g (m/s²).
    pub m_v: f64,
    pub a_v: f64,
    pub c_x: f64,
    pub c_r: f64,
    pub rho_air: f64,
    pub g: f64,
    /// ω_lock (rad/s): a slip below it counts as synchronous.
    pub omega_lock: f64,
    /// Engine torque lag τ_E (s); 0 = static map.
    pub tau_e: f64,
    /// Initial vehicle speed v₀ (m/s).
    pub v0: f64,
    /// Initial gear: 3 (clutch 1 locked) or 4 (clutch 2 locked).
    pub initial_gear: i32,
}

impl Default for PowertrainParams {
    fn default() -> Self {
        Self::table1()
    }
}

impl PowertrainParams {
    /// W2011 Table 1 and the docs/MODEL.md §1.8 defaults.
    pub fn table1() -> Self {
        PowertrainParams {
            i_e: 0.6,
            i_d: 0.2,
            i_t: 0.28,
            i_v: 68.82,
            k_d: 77_000.0,
            k_t: 16_000.0,
            c_d: 1.76,
            c_t: 0.12,
            gamma: [4.443, 3.3912],
            r_w: 0.32,
            n_surfaces: 8.0,
            r_o: 0.100,
            r_i: 0.075,
            mu_d: 0.12,
            mu_s: 0.14,
            m_v: 672.0,
            a_v: 2.2,
            c_x: 0.30,
            c_r: 0.015,
            rho_air: 1.2,
            g: 9.81,
            omega_lock: 1e-3,
            tau_e: 0.0,
            v0: 80.0 / 3.6,
            initial_gear: 3,
        }
    }

    /// The `table2-fit` preset: Table 1 with I_T = 2.47 kg·m², K_T = 1.17e5 N·m/rad.
    pub fn table2_fit() -> Self {
        let mut p = Self::table1();
        p.apply_preset(Preset::Table2Fit);
        p
    }

    /// Overwrite I_T and K_T with the preset's values (no change for `Custom`).
    pub fn apply_preset(&mut self, preset: Preset) {
        if let Some((i_t, k_t)) = preset.transmission_values() {
            self.i_t = i_t;
            self.k_t = k_t;
        }
    }

    /// Effective friction radius R_eff = (2/3)(r_o³ − r_i³)/(r_o² − r_i²) (W2011 Eq. 10).
    pub fn r_eff(&self) -> f64 {
        let (ro, ri) = (self.r_o, self.r_i);
        2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri)
    }

    /// Kinetic torque n μ_D R_eff F of a clamp force F (N·m).
    pub fn kinetic_torque(&self, force: f64) -> f64 {
        self.n_surfaces * self.mu_d * self.r_eff() * force.max(0.0)
    }

    /// Static capacity n μ_S R_eff F of a clamp force F (N·m).
    pub fn static_capacity(&self, force: f64) -> f64 {
        self.n_surfaces * self.mu_s * self.r_eff() * force.max(0.0)
    }

    /// Clamp force that gives static capacity `torque` (N).
    pub fn force_for_static_capacity(&self, torque: f64) -> f64 {
        torque / (self.n_surfaces * self.mu_s * self.r_eff())
    }

    /// Clamp force that gives kinetic torque `torque` (N).
    pub fn force_for_kinetic_torque(&self, torque: f64) -> f64 {
        torque / (self.n_surfaces * self.mu_d * self.r_eff())
    }

    /// Check every parameter; the error names the FMU parameter and the symbol at fault.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("engine_inertia (I_E)", self.i_e),
            ("drum_inertia (I_D)", self.i_d),
            ("transmission_inertia (I_T)", self.i_t),
            ("vehicle_inertia (I_V)", self.i_v),
            ("damper_stiffness (K_D)", self.k_d),
            ("driveshaft_stiffness (K_T)", self.k_t),
            ("clutch1_gear_ratio (gamma_1)", self.gamma[0]),
            ("clutch2_gear_ratio (gamma_2)", self.gamma[1]),
            ("wheel_radius (R_W)", self.r_w),
            ("friction_surfaces (n)", self.n_surfaces),
            ("clutch_outer_radius (r_o)", self.r_o),
            ("kinetic_friction_coefficient (mu_D)", self.mu_d),
            ("static_friction_coefficient (mu_S)", self.mu_s),
            ("vehicle_mass (M_v)", self.m_v),
            ("lock_speed_tolerance (omega_lock)", self.omega_lock),
            ("initial_vehicle_speed (v_0)", self.v0),
        ];
        checks::positive(&positive)?;
        let non_negative = [
            ("damper_damping (C_D)", self.c_d),
            ("driveshaft_damping (C_T)", self.c_t),
            ("clutch_inner_radius (r_i)", self.r_i),
            ("frontal_area (A_v)", self.a_v),
            ("drag_coefficient (C_x)", self.c_x),
            ("rolling_resistance_coefficient (C_r)", self.c_r),
            ("air_density (rho_air)", self.rho_air),
            ("gravity (g)", self.g),
            ("engine_torque_lag (tau_E)", self.tau_e),
        ];
        checks::non_negative(&non_negative)?;
        if self.r_i >= self.r_o {
            return Err(format!(
                "clutch_inner_radius (r_i = {} m) must be below clutch_outer_radius (r_o = {} m)",
                self.r_i, self.r_o
            ));
        }
        if self.mu_s < self.mu_d {
            return Err(format!(
                "static_friction_coefficient (mu_S = {}) must not be below kinetic_friction_coefficient (mu_D = {})",
                self.mu_s, self.mu_d
            ));
        }
        if self.gamma[0] == self.gamma[1] {
            return Err(format!(
                "clutch1_gear_ratio and clutch2_gear_ratio must differ (both {}): equal ratios make both clutches lockable at once",
                self.gamma[0]
            ));
        }
        if !(self.initial_gear == 3 || self.initial_gear == 4) {
            return Err(format!("initial_gear = {} must be 3 or 4", self.initial_gear));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn effective_radius_and_capacities() {
        let p = PowertrainParams::table1();
        // (2/3)(1e-3 - 4.21875e-4)/(1e-2 - 5.625e-3) = 0.0880952...
        assert!((p.r_eff() - 0.088_095_238_095).abs() < 1e-11);
        // The XML's clutch1 start force 10135 N gives 1000 N.m static capacity.
        assert!((p.static_capacity(10135.0) - 1000.0).abs() < 0.1);
        assert!((p.kinetic_torque(p.force_for_kinetic_torque(300.0)) - 300.0).abs() < 1e-9);
        assert_eq!(p.kinetic_torque(-5.0), 0.0);
    }

    #[test]
    fn presets() {
        let p = PowertrainParams::table2_fit();
        assert_eq!((p.i_t, p.k_t), (2.47, 1.17e5));
        assert_eq!(p.i_e, 0.6);
        let mut q = PowertrainParams::table1();
        q.i_t = 5.0;
        q.apply_preset(Preset::Custom);
        assert_eq!(q.i_t, 5.0);
        q.apply_preset(Preset::Table1);
        assert_eq!((q.i_t, q.k_t), (0.28, 16_000.0));
    }

    #[test]
    fn validation_names_the_parameter() {
        assert!(PowertrainParams::table1().validate().is_ok());
        let mut p = PowertrainParams::table1();
        p.r_i = 0.1;
        assert!(p.validate().unwrap_err().contains("clutch_inner_radius"));
        let mut p = PowertrainParams::table1();
        p.mu_s = 0.1;
        assert!(p.validate().unwrap_err().contains("static_friction_coefficient"));
        let mut p = PowertrainParams::table1();
        p.i_d = 0.0;
        assert!(p.validate().unwrap_err().contains("drum_inertia"));
        let mut p = PowertrainParams::table1();
        p.c_t = -1.0;
        assert!(p.validate().unwrap_err().contains("driveshaft_damping"));
        let mut p = PowertrainParams::table1();
        p.initial_gear = 5;
        assert!(p.validate().unwrap_err().contains("initial_gear"));
    }
}
