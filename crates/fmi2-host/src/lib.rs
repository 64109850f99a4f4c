//! A small FMI 2.0 Co-Simulation importer: what the tests, the packager's reference results,
//! the examples and the benchmarks of dct-fmu drive FMUs with.
//!
//! * [`Instance`]: one FMU instance over a [`fmi2_ffi::Functions`] table, with a method per FMI
//!   call that returns the FMU's status (the caller decides what a status means), a recording
//!   logger and `fmi2FreeInstance` on drop.
//! * [`Library`]: the table of a shared library (an FMU's binary), loaded with `libloading`. An
//!   importer linked with the FMU's code uses the table of its exports instead (dct-fmu's
//!   `FUNCTIONS`): the same calls in the same process, no symbol lookup.
//! * [`recorder`]: the recording logger; [`call_sequence`]: the standard's calling-sequence
//!   table (FMI 2.0 §4.2.4), one legal call of every function, and the checks of a whole
//!   function × state matrix.
//!
//! It knows no model: instances are made from a GUID and addressed by value references.
#![cfg(any(target_arch = "x86_64", all(target_arch = "aarch64", not(target_vendor = "apple"))))]

pub mod call_sequence;
mod instance;
mod library;
pub mod recorder;

pub use instance::{Instance, Instantiation, Logger};
pub use library::Library;
