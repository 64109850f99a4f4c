//! dct-fmu: FMI 2.0 Co-Simulation FMUs of the dual-clutch-transmission powertrain, clutch
//! hydraulics and shift controller of Walker, Zhang, Tamba (2011), "Control of gear shifts in
//! dual clutch transmission powertrains" (W2011).
//!
//! * [`fmi2`]: the generic FMI 2.0 co-simulation layer (C ABI, state machine, values, FMU state).
//! * [`MODELS`]: the models this library serves, looked up by GUID at fmi2Instantiate
//!   (`export_models!` below; adding a model is its XML, its folder and one name there).
//! * [`generated`]: interface constants generated from `modelDescription/*.xml` by `build.rs`.
//! * [`engine_map`]: the engine torque map (throttle × speed), of the powertrain's engine and of
//!   the controller's engine torque model.
//! * [`powertrain`]: the powertrain physics (plain Rust) and its FMU binding.
//! * [`hydraulics`]: the clutch hydraulic circuit (VFS spool valve + piston) and its FMU binding.
//! * [`controller`]: the shift controller (plain Rust) and its FMU binding.
//! * [`solver`]: integrators used inside fmi2DoStep.
//!
//! # The same bits on every platform
//! The FMUs give bit-identical results on linux64, aarch64-linux and win64 (docs/CONFORMANCE.md).
//! Arithmetic and `sqrt` are correctly rounded IEEE-754 everywhere and rustc never fuses a
//! multiply and an add into an FMA on its own; `powi` with a constant exponent is expanded into
//! multiplications by the compiler. What differs between C runtimes is the last bit of `pow`,
//! `cbrt`, `sin`, `cos`, `exp`: the physics and solvers call those from the pure-Rust `libm`
//! crate (`libm::pow(x, y)`, never `x.powf(y)`).

// `dct_fmu::` paths in code shared between the unit tests and tests/ (tests/common/standard.rs).
#[cfg(test)]
extern crate self as dct_fmu;

pub mod checks;
mod clone_reuse;
pub mod controller;
pub mod engine_map;
pub mod fmi2;
pub mod generated;
pub mod hydraulics;
pub mod powertrain;
pub mod solver;
/// The test-only fourth model (tests/toy_model/): a model is its XML, its folder and one
/// argument below.
#[cfg(feature = "toy-model")]
#[path = "../tests/toy_model/mod.rs"]
pub mod toy_model;

// The models of this binary: the model list and the one export that needs it (fmi2Instantiate).
export_models!(
    powertrain::fmu::PowertrainFmu,
    hydraulics::fmu::ClutchHydraulicsFmu,
    controller::fmu::ShiftControllerFmu,
    #[cfg(feature = "toy-model")]
    toy_model::ToyFmu,
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_model_description_is_served_and_every_served_model_described() {
        let mut served: Vec<&str> = MODELS.iter().map(|m| (m.description)().model_identifier).collect();
        let mut described: Vec<&str> = generated::ALL.iter().map(|d| d.model_identifier).collect();
        served.sort_unstable();
        described.sort_unstable();
        assert_eq!(served, described, "export_models! in lib.rs lists one model per modelDescription/*.xml");
    }

    #[test]
    fn capability_flags_advertise_nothing_the_layer_lacks() {
        for entry in MODELS {
            let d = (entry.description)();
            let c = &d.capabilities;
            assert!(
                !c.provides_directional_derivative && !c.can_interpolate_inputs && c.max_output_derivative_order == 0,
                "{}",
                d.model_name
            );
            assert!(!c.can_run_asynchronuously && !c.can_be_instantiated_only_once_per_process, "{}", d.model_name);
            for required in ["logStatusError", "logStatusWarning", "logStatusDiscard", "logEvents", "logCalls"] {
                assert!(d.log_categories.contains(&required));
            }
        }
    }
}
