//! dct-fmu: FMI 2.0 Co-Simulation FMUs of the dual-clutch-transmission powertrain, clutch
//! hydraulics and shift controller of Walker, Zhang, Tamba (2011), "Control of gear shifts in
//! dual clutch transmission powertrains" (W2011).
//!
//! * [`fmi2`]: the generic FMI 2.0 co-simulation layer (C ABI, state machine, values, FMU state).
//! * [`registry`]: the models this library serves, looked up by GUID at fmi2Instantiate.
//! * [`generated`]: interface constants generated from `modelDescription/*.xml` by `build.rs`.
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
pub mod fmi2;
pub mod generated;
pub mod hydraulics;
pub mod powertrain;
pub mod reference;
pub mod registry;
pub mod solver;
pub mod xml_tree;
