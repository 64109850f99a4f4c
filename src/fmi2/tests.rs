//! Tests of the generic layer on internal test models, driven through the exported C functions
//! by the `fmi2-host` importer, whose logger records every message (the arch restriction is the
//! recording logger's).
#![cfg(any(target_arch = "x86_64", all(target_arch = "aarch64", not(target_vendor = "apple"))))]

mod call_sequence;
mod failures;
mod fmu_state;
mod helpers;
mod independence;
mod instantiation;
mod logging;
mod time;
mod values;
