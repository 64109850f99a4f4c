//! Tests of the generic layer, driven through the exported C functions with a logger that
//! records every message.
//!
//! The recording logger is `super::recorder` (the arch restriction is its).
#![cfg(any(target_arch = "x86_64", all(target_arch = "aarch64", not(target_vendor = "apple"))))]

#[path = "../../tests/common/standard.rs"]
mod standard;

mod call_sequence;
mod failures;
mod fmu_state;
mod helpers;
mod independence;
mod instantiation;
mod logging;
mod time;
mod values;
