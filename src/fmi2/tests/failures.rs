//! Failures: panics, model errors, initialization failure, discard and rollback.

use super::super::exports::*;
use super::helpers::Fmu;
use crate::generated::powertrain::vr;
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

#[test]
fn a_panic_becomes_fmi2error_and_the_error_state() {
    let f = Fmu::new("panic");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.5), fmi2OK);
    f.run(3, 0.01);
    let before = f.get_r(vr::ENGINE_SPEED);
    let t = f.time();
    assert_eq!(f.set_r(vr::ROAD_GRADE, 0.5), fmi2OK);
    f.expect_error(f.step(t, 0.01), &["fmi2DoStep", "panic", "test model panic at t = ", "error state"]);
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), before.to_bits(), "values of the last communication point");
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 3);
    f.expect_error(f.step(t, 0.01), &["illegal call sequence", "state error"]);
    f.expect_error(f.set_r(vr::THROTTLE, 0.1), &["state error"]);
    // Recovery by reset gives a fresh run.
    assert_eq!(unsafe { fmi2Reset(f.component()) }, fmi2OK);
    f.init();
    let fresh = Fmu::new("fresh");
    fresh.init();
    assert_eq!(f.run(5, 0.01), fresh.run(5, 0.01));
}

#[test]
fn a_model_error_enters_the_error_state_and_setfmustate_recovers() {
    let f = Fmu::new("error");
    f.init();
    f.run(2, 0.01);
    let good = f.state();
    let reference = f.run(4, 0.01);
    assert_eq!(f.set_state(good), fmi2OK);
    assert_eq!(f.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.5e5), fmi2OK);
    let t = f.time();
    f.expect_error(f.step(t, 0.01), &["fmi2DoStep", "failed", "clutch2_clamp_force is too high"]);
    f.expect_error(f.step(t, 0.01), &["state error"]);
    assert_eq!(f.set_state(good), fmi2OK, "fmi2SetFMUstate is allowed in the error state");
    assert_eq!(f.run(4, 0.01), reference);
    f.release(good);
}

#[test]
fn initialization_failure() {
    let f = Fmu::new("init-fail");
    assert_eq!(f.set_i(vr::FRICTION_SURFACES, 40), fmi2OK);
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    let mut x = 0.0;
    f.expect_error(
        unsafe { fmi2GetReal(f.component(), &vr::ENGINE_SPEED, 1, &mut x) },
        &["initialization failed", "friction_surfaces = 40"],
    );
    f.expect_error(f.exit(), &["state error"]);
    assert_eq!(unsafe { fmi2Reset(f.component()) }, fmi2OK);
    f.init();
}

#[test]
fn discard_then_rollback_continues_bit_identically() {
    let reference = Fmu::new("reference");
    reference.init();
    assert_eq!(reference.set_r(vr::THROTTLE, 0.55), fmi2OK);
    let expected = reference.run(10, 0.01);

    let f = Fmu::new("discard");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.55), fmi2OK);
    f.run(5, 0.01);
    let at_five = (f.time(), f.get_r(vr::ENGINE_SPEED));
    let saved = f.state();
    assert_eq!(f.set_r(vr::ROAD_GRADE, -0.5), fmi2OK);
    assert_eq!(f.step(at_five.0, 0.01), fmi2Discard);
    let discard = f.records().into_iter().find(|r| r.status == fmi2Discard).expect("discard logged");
    assert_eq!(discard.category, "logStatusDiscard");
    assert!(discard.message.contains("road_grade -0.5 is too steep"));
    // stepFailed: the last successful time and its values.
    assert_eq!(f.time().to_bits(), at_five.0.to_bits());
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), at_five.1.to_bits());
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 5);
    let mut s = fmi2OK;
    assert_eq!(unsafe { fmi2GetStatus(f.component(), fmi2DoStepStatus, &mut s) }, fmi2Discard);
    f.clear();
    f.expect_error(f.step(at_five.0, 0.01), &["state stepFailed"]);
    f.expect_error(f.set_r(vr::ROAD_GRADE, 0.0), &["state stepFailed"]);
    assert_eq!(f.set_state(saved), fmi2OK);
    assert_eq!(f.get_r(vr::ROAD_GRADE), 0.0, "the inputs of the snapshot are back");
    let mut rest = f.run(5, 0.01);
    let mut whole = expected[..5].to_vec();
    whole.append(&mut rest);
    assert_eq!(whole, expected);
    f.release(saved);
}
