//! The test-only Toy model (tests/toy_model/, cargo feature `toy-model`) end to end: a fourth
//! model that no file outside its folder names, apart from its one `export_models!` argument.
//! With the feature the conformance matrix, the bad-input catalogue, the lifetime test and the
//! fuzzers cover it like every model (they iterate `generated::ALL`); this file checks its
//! physics against the closed-form step response (the packager's tests package it and hand the
//! FMU to fmpy: crates/package/tests/toy_model.rs).
//!
//! scripts/test runs the Rust tests with `--features toy-model`.
#![cfg(feature = "toy-model")]

mod common;

use common::*;
use dct_fmu::generated::toy::DESCRIPTION;
use fmi2_ffi::fmi2Status::*;

/// y(t) of the lag after a unit input step at t = 0 from y = 0: K (1 − e^(−t/τ)).
fn step_response(gain: f64, time_constant: f64, t: f64) -> f64 {
    gain * (1.0 - (-t / time_constant).exp())
}

#[test]
fn toy_follows_the_closed_form_step_response() {
    let f = Fmu::new(&DESCRIPTION, "toy");
    assert_eq!(f.init(), fmi2OK, "{:?}", f.records());
    assert_eq!(f.set_real(f.var("input_signal").value_reference, 1.0), fmi2OK);
    let (gain, time_constant) = (2.0, 0.5);
    let mut worst = 0.0f64;
    for k in 1..=800 {
        assert_eq!(f.run(1, 1e-2), fmi2OK, "{:?}", f.records());
        let t = f64::from(k) * 1e-2;
        let (status, output) = f.get_real(f.var("output").value_reference);
        assert_eq!(status, fmi2OK);
        worst = worst.max((output - step_response(gain, time_constant, t)).abs());
    }
    assert!(worst < 1e-12, "largest deviation from K(1 - exp(-t/tau)): {worst:e}");
    assert_eq!(f.get_boolean(f.var("settled").value_reference), (fmi2OK, 1), "settled after 8 s = 16 time constants");
}
