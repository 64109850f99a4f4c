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
