//! The generic FMI 2.0 Co-Simulation layer, written once for every model.
//!
//! * [`description`]: the static interface generated from the XML; [`model`]: the `Model` trait.
//! * [`exports`]: the exported C functions (their C types: the `fmi2-ffi` crate).
//! * [`instance`]: `Instance<M>`, the call-sequence state machine and value checks.
//! * [`state`]: FMU states and their serialization; [`logger`]: the importer's logger;
//!   [`uri`]: `fmuResourceLocation` parsing.

pub mod description;
pub mod exports;
pub mod instance;
pub mod logger;
pub mod model;
pub mod phase;
pub mod registry;
pub mod state;
pub mod uri;

#[cfg(test)]
mod test_model;
#[cfg(test)]
mod tests;
