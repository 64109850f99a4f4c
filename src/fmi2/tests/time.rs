//! Time: consistency of the communication points, step size, stop time, setup checks.

use super::super::exports::*;
use super::helpers::Fmu;
use crate::generated::powertrain::GUID;
use fmi2_ffi::fmi2Status::*;

#[test]
fn time_consistency_step_size_and_stop_time() {
    let f = Fmu::new("time");
    f.init();
    f.expect_error(f.step(0.5, 0.01), &["currentCommunicationPoint 0.5 is not the instance time 0"]);
    f.expect_error(f.step(0.0, 0.0), &["communicationStepSize 0 must be a finite number > 0"]);
    f.expect_error(f.step(0.0, -0.1), &["communicationStepSize -0.1"]);
    f.expect_error(f.step(0.0, f64::NAN), &["communicationStepSize NaN"]);
    f.expect_error(f.step(0.0, f64::INFINITY), &["communicationStepSize inf"]);
    f.expect_error(f.step(f64::NAN, 0.1), &["currentCommunicationPoint NaN is not finite"]);
    assert_eq!(f.step(1e-12, 0.01), fmi2OK, "within the time tolerance");
    assert_eq!(f.time(), 1e-12 + 0.01, "the instance takes the master's t + h");
    f.expect_error(f.step(0.01 + 2e-9, 0.01), &["time tolerance"]);
    let t = f.time();
    for h in [0.02, 0.005, 0.1] {
        assert_eq!(f.step(f.time(), h), fmi2OK, "variable step sizes");
    }
    assert_eq!(f.time(), ((t + 0.02) + 0.005) + 0.1);

    // No drift over many steps: the instance time is exactly the master's accumulated time.
    let g = Fmu::new("drift");
    g.init();
    let mut t = 0.0;
    for _ in 0..1000 {
        assert_eq!(g.step(t, 0.001), fmi2OK);
        t += 0.001;
        assert_eq!(g.time().to_bits(), t.to_bits());
    }

    // Stop time.
    let s = Fmu::new("stop");
    assert_eq!(s.setup(Some(0.05)), fmi2OK);
    assert_eq!(s.enter(), fmi2OK);
    assert_eq!(s.exit(), fmi2OK);
    s.run(5, 0.01);
    let t = s.time();
    s.expect_error(s.step(t, 0.01), &["past the stop time 0.05"]);
    let s = Fmu::new("stop2");
    assert_eq!(s.setup(Some(1.0)), fmi2OK);
    assert_eq!(s.enter(), fmi2OK);
    assert_eq!(s.exit(), fmi2OK);
    s.expect_error(s.step(0.0, 1.0 + 1e-6), &["past the stop time 1"]);
    assert_eq!(s.step(0.0, 1.0 + 1e-12), fmi2OK, "within the tolerance of the stop time");
}

#[test]
fn setup_experiment_checks_and_tolerance_reaches_the_model() {
    let f = Fmu::new("setup");
    unsafe {
        f.expect_error(
            fmi2SetupExperiment(f.component(), 1, 0.0, 0.0, 0, 0.0),
            &["tolerance 0 must be a finite number > 0"],
        );
        f.expect_error(fmi2SetupExperiment(f.component(), 1, -1e-6, 0.0, 0, 0.0), &["tolerance -0.000001"]);
        f.expect_error(fmi2SetupExperiment(f.component(), 1, f64::NAN, 0.0, 0, 0.0), &["tolerance NaN"]);
        f.expect_error(
            fmi2SetupExperiment(f.component(), 0, 0.0, 2.0, 1, 1.0),
            &["stopTime 1 must be finite and not before startTime 2"],
        );
        f.expect_error(fmi2SetupExperiment(f.component(), 0, 0.0, f64::INFINITY, 0, 0.0), &["startTime inf"]);
        assert_eq!(
            fmi2SetupExperiment(f.component(), 0, -5.0, 1.5, 0, 0.0),
            fmi2OK,
            "an undefined tolerance is not checked"
        );
        assert_eq!(f.enter(), fmi2OK);
        assert_eq!(f.exit(), fmi2OK);
    }
    assert_eq!(f.time(), 1.5, "start time");
    f.expect_error(f.step(0.0, 0.1), &["not the instance time 1.5"]);
    assert_eq!(f.step(1.5, 0.1), fmi2OK);

    let tolerance_of = |tolerance: Option<f64>| {
        let f = Fmu::with("tol", GUID, None, true);
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(f.component(), tolerance.is_some() as i32, tolerance.unwrap_or(0.0), 0.0, 0, 0.0),
                fmi2OK
            )
        };
        assert_eq!(f.enter(), fmi2OK);
        assert_eq!(f.exit(), fmi2OK);
        assert_eq!(f.step(0.0, 0.1), fmi2OK);
        f.records().into_iter().find(|r| r.message.starts_with("step 1 ")).unwrap().message
    };
    assert!(tolerance_of(Some(1e-3)).contains("(tolerance 0.001)"));
    assert!(tolerance_of(None).contains("(tolerance 0.0000001)"), "the XML default 1e-7");
}
