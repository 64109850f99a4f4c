//! Powertrain parameters (docs/MODEL.md §1.8) and the two documented presets. The set is the
//! generated `Parameters` of modelDescription/Powertrain.xml (names, defaults = W2011 Table 1, and
//! bounds from the XML); this file adds the presets, what follows from the parameters and the
//! checks the XML cannot express.

pub use crate::generated::powertrain::enums::ParameterPreset;
use crate::generated::powertrain::CalculatedParameters;
/// Every parameter of the powertrain, SI units, named as in the XML.
pub use crate::generated::powertrain::Parameters as PowertrainParams;

impl ParameterPreset {
    /// (transmission_inertia I_T, driveshaft_stiffness K_T) of the preset, `None` for `Custom`.
    pub fn transmission_values(self) -> Option<(f64, f64)> {
        match self {
            ParameterPreset::Table1 => Some((0.28, 16_000.0)),
            ParameterPreset::Table2Fit => Some((2.47, 1.17e5)),
            ParameterPreset::Custom => None,
        }
    }
}

impl PowertrainParams {
    /// The calculated parameters of the XML (after [`PowertrainParams::apply_preset`]: the
    /// effective inertia and stiffness are the preset's).
    pub fn calculated(&self) -> CalculatedParameters {
        CalculatedParameters {
            clutch_effective_radius: self.r_eff(),
            effective_transmission_inertia: self.transmission_inertia,
            effective_driveshaft_stiffness: self.driveshaft_stiffness,
        }
    }

    /// W2011 Table 1 and the docs/MODEL.md §1.8 defaults (the XML's start values).
    pub fn table1() -> Self {
        Self::default().with_preset(ParameterPreset::Table1)
    }

    /// The `table2-fit` preset: Table 1 with I_T = 2.47 kg·m², K_T = 1.17e5 N·m/rad.
    pub fn table2_fit() -> Self {
        Self::default().with_preset(ParameterPreset::Table2Fit)
    }

    /// `parameter_preset` set to `preset`, and I_T and K_T overwritten with its values (no
    /// change for `Custom`).
    pub fn with_preset(mut self, preset: ParameterPreset) -> Self {
        self.parameter_preset = preset;
        self.apply_preset();
        self
    }

    /// Overwrite I_T and K_T with the values of `parameter_preset` (no change for `Custom`).
    pub fn apply_preset(&mut self) {
        if let Some((inertia, stiffness)) = self.parameter_preset.transmission_values() {
            self.transmission_inertia = inertia;
            self.driveshaft_stiffness = stiffness;
        }
    }

    /// Gear ratio γ_k of clutch `k` (0: 3rd, clutch 1; 1: 4th, clutch 2), final drive included.
    pub fn gear_ratio(&self, k: usize) -> f64 {
        self.gear_ratios()[k]
    }

    /// [γ₁, γ₂].
    pub fn gear_ratios(&self) -> [f64; 2] {
        [self.clutch1_gear_ratio, self.clutch2_gear_ratio]
    }

    /// Number of friction surfaces n, as a factor.
    fn surfaces(&self) -> f64 {
        f64::from(self.friction_surfaces)
    }

    /// Effective friction radius R_eff = (2/3)(r_o³ − r_i³)/(r_o² − r_i²) (W2011 Eq. 10).
    pub fn r_eff(&self) -> f64 {
        let (ro, ri) = (self.clutch_outer_radius, self.clutch_inner_radius);
        2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri)
    }

    /// Kinetic torque n μ_D R_eff F of a clamp force F (N·m).
    pub fn kinetic_torque(&self, force: f64) -> f64 {
        self.surfaces() * self.kinetic_friction_coefficient * self.r_eff() * force.max(0.0)
    }

    /// Static capacity n μ_S R_eff F of a clamp force F (N·m).
    pub fn static_capacity(&self, force: f64) -> f64 {
        self.surfaces() * self.static_friction_coefficient * self.r_eff() * force.max(0.0)
    }

    /// Clamp force that gives static capacity `torque` (N).
    pub fn force_for_static_capacity(&self, torque: f64) -> f64 {
        torque / (self.surfaces() * self.static_friction_coefficient * self.r_eff())
    }

    /// Clamp force that gives kinetic torque `torque` (N).
    pub fn force_for_kinetic_torque(&self, torque: f64) -> f64 {
        torque / (self.surfaces() * self.kinetic_friction_coefficient * self.r_eff())
    }

    /// Check every parameter against the XML's bounds and the combinations the model relies on;
    /// the error names the FMU parameter at fault.
    pub fn validate(&self) -> Result<(), String> {
        self.check_bounds()?;
        if self.clutch_inner_radius >= self.clutch_outer_radius {
            return Err(format!(
                "clutch_inner_radius ({} m) must be below clutch_outer_radius ({} m)",
                self.clutch_inner_radius, self.clutch_outer_radius
            ));
        }
        if self.static_friction_coefficient < self.kinetic_friction_coefficient {
            return Err(format!(
                "static_friction_coefficient ({}) must not be below kinetic_friction_coefficient ({})",
                self.static_friction_coefficient, self.kinetic_friction_coefficient
            ));
        }
        if self.clutch1_gear_ratio == self.clutch2_gear_ratio {
            return Err(format!(
                "clutch1_gear_ratio and clutch2_gear_ratio must differ (both {}): equal ratios make both clutches lockable at once",
                self.clutch1_gear_ratio
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_xml_defaults_are_w2011_table_1() {
        let p = PowertrainParams::default();
        assert_eq!(p, PowertrainParams::table1());
        assert_eq!(p.parameter_preset, ParameterPreset::Table1);
        let table1 = [
            (p.engine_inertia, 0.6),
            (p.drum_inertia, 0.2),
            (p.transmission_inertia, 0.28),
            (p.vehicle_inertia, 68.82),
            (p.damper_stiffness, 77_000.0),
            (p.driveshaft_stiffness, 16_000.0),
            (p.damper_damping, 1.76),
            (p.driveshaft_damping, 0.12),
            (p.clutch1_gear_ratio, 4.443),
            (p.clutch2_gear_ratio, 3.3912),
            (p.wheel_radius, 0.32),
            (p.clutch_outer_radius, 0.100),
            (p.clutch_inner_radius, 0.075),
            (p.kinetic_friction_coefficient, 0.12),
            (p.static_friction_coefficient, 0.14),
            (p.vehicle_mass, 672.0),
        ];
        for (value, printed) in table1 {
            assert_eq!(value, printed);
        }
        assert_eq!(p.friction_surfaces, 8);
        assert_eq!(p.initial_gear, 3);
    }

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
        assert_eq!((p.transmission_inertia, p.driveshaft_stiffness), (2.47, 1.17e5));
        assert_eq!(p.engine_inertia, 0.6);
        let mut q = PowertrainParams { transmission_inertia: 5.0, ..PowertrainParams::table1() };
        q = q.with_preset(ParameterPreset::Custom);
        assert_eq!(q.transmission_inertia, 5.0);
        q = q.with_preset(ParameterPreset::Table1);
        assert_eq!((q.transmission_inertia, q.driveshaft_stiffness), (0.28, 16_000.0));
    }

    #[test]
    fn validation_names_the_parameter() {
        assert!(PowertrainParams::table1().validate().is_ok());
        let refused = |edit: fn(&mut PowertrainParams)| {
            let mut p = PowertrainParams::table1();
            edit(&mut p);
            p.validate().unwrap_err()
        };
        assert!(refused(|p| p.clutch_inner_radius = 0.1).contains("clutch_inner_radius"));
        assert!(refused(|p| p.static_friction_coefficient = 0.1).contains("static_friction_coefficient"));
        assert!(refused(|p| p.drum_inertia = 0.0).contains("drum_inertia"));
        assert!(refused(|p| p.driveshaft_damping = -1.0).contains("driveshaft_damping"));
        assert!(refused(|p| p.initial_gear = 5).contains("initial_gear"));
        assert!(refused(|p| p.engine_inertia = f64::NAN).contains("engine_inertia"));
        assert!(refused(|p| p.clutch2_gear_ratio = p.clutch1_gear_ratio).contains("must differ"));
    }
}
