//! Get and set: bad values, variabilities, lazy outputs, null pointers, unsupported functions.

use std::ptr::{null, null_mut};

use super::super::exports::*;
use super::helpers::Fmu;
use crate::generated::powertrain::vr;
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

#[test]
fn every_bad_value_is_refused_with_the_variable_named() {
    let f = Fmu::new("values");
    f.expect_error(f.set_r(9999, 1.0), &["unknown Real value reference 9999"]);
    f.expect_error(f.set_i(vr::THROTTLE, 1), &["vr 1 is a Real (throttle), not an Integer"]);
    f.expect_error(f.set_r(vr::SOLVER_STEPS, 1.0), &["vr 129 is an Integer (solver_steps), not a Real"]);
    f.expect_error(f.set_r(vr::ENGINE_SPEED, 1.0), &["engine_speed", "output"]);
    f.expect_error(f.set_r(vr::CLUTCH_EFFECTIVE_RADIUS, 1.0), &["clutch_effective_radius", "calculated parameter"]);
    f.expect_error(f.set_b(vr::CLUTCH1_LOCKED, 1), &["clutch1_locked", "output"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::NAN), &["throttle", "NaN"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::INFINITY), &["throttle", "inf"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::NEG_INFINITY), &["throttle", "-inf"]);
    f.expect_error(f.set_r(vr::THROTTLE, 1.5), &["throttle = 1.5 is outside its range [0, 1]"]);
    f.expect_error(f.set_r(vr::ROAD_GRADE, -0.75), &["road_grade = -0.75", "[-0.5, 0.5]"]);
    f.expect_error(
        f.set_i(vr::PARAMETER_PRESET, 7),
        &["parameter_preset = 7 is not an item of its enumeration (items: 1, 2, 3)"],
    );
    f.expect_error(f.set_i(vr::FRICTION_SURFACES, 41), &["friction_surfaces = 41 is outside its range [1, 40]"]);
    f.expect_error(f.set_s(vr::ENGINE_MAP_FILE, None), &["engine_map_file", "NULL"]);
    // Valid sets in instantiated.
    assert_eq!(f.set_i(vr::PARAMETER_PRESET, 2), fmi2OK);
    assert_eq!(f.set_s(vr::ENGINE_MAP_FILE, Some("maps/é 100%.csv")), fmi2OK);
    // A rejected array changes nothing, even the valid elements before the bad one.
    let vrs = [vr::THROTTLE, vr::CLUTCH1_CLAMP_FORCE];
    let bad = [0.5, -1.0];
    f.expect_error(unsafe { fmi2SetReal(f.component(), vrs.as_ptr(), 2, bad.as_ptr()) }, &["clutch1_clamp_force = -1"]);
    let vrs_i = [vr::FRICTION_SURFACES, 4242];
    f.expect_error(
        unsafe { fmi2SetInteger(f.component(), vrs_i.as_ptr(), 2, [3, 3].as_ptr()) },
        &["unknown Integer value reference 4242"],
    );
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::THROTTLE), 0.3);
    assert_eq!(f.get_i(vr::FRICTION_SURFACES), 8);
    assert_eq!(f.get_i(vr::PARAMETER_PRESET), 2);
    assert_eq!(f.get_s(vr::ENGINE_MAP_FILE), "maps/é 100%.csv");
    let mut x = 0;
    f.expect_error(
        unsafe { fmi2GetInteger(f.component(), &vr::THROTTLE, 1, &mut x) },
        &["vr 1 is a Real (throttle), not an Integer"],
    );
    assert_eq!(f.exit(), fmi2OK);
    f.expect_error(
        f.set_r(vr::ENGINE_INERTIA, 0.5),
        &["engine_inertia is a fixed parameter", "fmi2ExitInitializationMode"],
    );
    f.expect_error(f.set_i(vr::INITIAL_GEAR, 4), &["initial_gear is a fixed parameter"]);
    f.expect_error(f.set_s(vr::ENGINE_MAP_FILE, Some("x")), &["engine_map_file is a fixed parameter"]);
    assert_eq!(f.set_r(vr::THROTTLE, 0.0), fmi2OK, "inputs stay settable");
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK, "bounds are inclusive");
}

#[test]
fn mini_model_constant_tunable_local_boolean() {
    let f = Fmu::mini("mini");
    f.expect_error(f.set_r(3, 1.0), &["c is a constant"]);
    f.expect_error(f.set_r(5, 1.0), &["x is a local variable"]);
    assert_eq!(f.set_b(1, 5), fmi2OK, "any non-zero Boolean is true");
    f.init();
    assert_eq!(f.get_b(1), fmi2True);
    assert_eq!(f.get_r(4), 2.0 * 1.0 + 1.0);
    f.expect_error(f.set_b(1, 0), &["flag is a fixed parameter"]);
    assert_eq!(f.set_r(2, 3.0), fmi2OK, "a tunable parameter is settable after initialization");
    assert_eq!(f.get_r(4), 3.0 * 1.0 + 1.0, "outputs follow at once");
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    f.expect_error(f.step(0.1, 0.2), &["differs from the previous", "canHandleVariableCommunicationStepSize=false"]);
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    assert_eq!(f.get_r(5), 0.2);
}

#[test]
fn outputs_are_computed_lazily() {
    let f = Fmu::new("lazy");
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 10.0 * 22.22222222222222);
    assert_eq!(f.set_r(vr::INITIAL_VEHICLE_SPEED, 5.0), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 50.0, "initialize re-run after a parameter changed");
    assert_eq!(f.set_r(vr::CLUTCH_INNER_RADIUS, 0.0), fmi2OK);
    assert_eq!(f.get_r(vr::CLUTCH_EFFECTIVE_RADIUS), 2.0 / 3.0 * 0.1f64.powi(3) / (0.1 * 0.1));
    assert_eq!(f.set_r(vr::THROTTLE, 0.25), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_TORQUE), 0.5);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 50.0);
    assert_eq!(f.set_r(vr::THROTTLE, 0.7), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_TORQUE), 1.4, "direct feedthrough before the next step");
    assert_eq!(f.get_r(vr::THROTTLE), 0.7);
}

#[test]
fn null_pointers_and_lengths() {
    let f = Fmu::new("nulls");
    f.init();
    let vrs = [vr::THROTTLE, vr::ROAD_GRADE];
    let mut out = [0.0; 2];
    unsafe {
        f.expect_error(
            fmi2GetReal(f.component(), null(), 2, out.as_mut_ptr()),
            &["fmi2GetReal", "vr[] is NULL but its length is 2"],
        );
        f.expect_error(fmi2GetReal(f.component(), vrs.as_ptr(), 2, null_mut()), &["value[] is NULL"]);
        f.expect_error(fmi2SetReal(f.component(), vrs.as_ptr(), 2, null()), &["fmi2SetReal", "value[] is NULL"]);
        f.expect_error(fmi2SetString(f.component(), null(), 1, null()), &["vr[] is NULL"]);
        f.expect_error(fmi2GetBoolean(f.component(), null(), 1, null_mut()), &["vr[] is NULL"]);
        assert_eq!(fmi2GetReal(f.component(), null(), 0, null_mut()), fmi2OK, "nvr = 0 is fine");
        assert_eq!(fmi2SetInteger(f.component(), null(), 0, null()), fmi2OK);
        assert_eq!(fmi2GetReal(f.component(), vrs.as_ptr(), 2, out.as_mut_ptr()), fmi2OK);
        assert_eq!(out, [0.3, 0.0]);
        f.expect_error(fmi2GetFMUstate(f.component(), null_mut()), &["FMUstate is NULL"]);
        f.expect_error(fmi2SetFMUstate(f.component(), null_mut()), &["FMUstate is NULL"]);
        let mut garbage = [0u64; 8];
        f.expect_error(fmi2SetFMUstate(f.component(), garbage.as_mut_ptr().cast()), &["not an FMU state of this FMU"]);
        let mut p: fmi2FMUstate = garbage.as_mut_ptr().cast();
        f.expect_error(fmi2FreeFMUstate(f.component(), &mut p), &["not an FMU state"]);
        f.expect_error(fmi2GetFMUstate(f.component(), &mut p), &["not an FMU state"]);
        let s = f.state();
        f.expect_error(fmi2SerializedFMUstateSize(f.component(), s, null_mut()), &["size is NULL"]);
        f.expect_error(fmi2SerializeFMUstate(f.component(), s, null_mut(), 10), &["serializedState is NULL"]);
        let mut small = [0 as fmi2Byte; 4];
        f.expect_error(
            fmi2SerializeFMUstate(f.component(), s, small.as_mut_ptr(), 4),
            &["size is 4 but the serialized FMU state has"],
        );
        f.expect_error(fmi2DeSerializeFMUstate(f.component(), null(), 10, &mut p), &["serializedState is NULL"]);
        f.release(s);
        f.expect_error(fmi2GetRealStatus(f.component(), fmi2LastSuccessfulTime, null_mut()), &["value is NULL"]);
        let mut x = 0.0;
        f.expect_error(fmi2GetRealStatus(f.component(), 99, &mut x), &["99 is not an fmi2StatusKind"]);
        assert_eq!(fmi2GetRealStatus(f.component(), fmi2Terminated, &mut x), fmi2Discard);
        // A NULL component is an error for every function (nothing to log to).
        let n: fmi2Component = null_mut();
        assert_eq!(fmi2DoStep(n, 0.0, 1.0, 0), fmi2Error);
        assert_eq!(fmi2SetReal(n, vrs.as_ptr(), 1, out.as_ptr()), fmi2Error);
        assert_eq!(fmi2GetReal(n, vrs.as_ptr(), 1, out.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2Reset(n), fmi2Error);
        assert_eq!(fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2GetRealStatus(n, fmi2LastSuccessfulTime, &mut x), fmi2Error);
        // A pointer that is not a component.
        assert_eq!(fmi2Terminate(garbage.as_mut_ptr().cast()), fmi2Error);
    }
    assert_eq!(f.run(2, 0.01).len(), 4, "the instance is unaffected by all this");
}

#[test]
fn unsupported_functions_say_why() {
    let f = Fmu::new("unsupported");
    f.init();
    unsafe {
        f.expect_error(
            fmi2GetDirectionalDerivative(f.component(), null(), 0, null(), 0, null(), null_mut()),
            &["providesDirectionalDerivative"],
        );
        f.expect_error(
            fmi2SetRealInputDerivatives(f.component(), null(), 0, null(), null()),
            &["canInterpolateInputs"],
        );
        f.expect_error(
            fmi2GetRealOutputDerivatives(f.component(), null(), 0, null(), null_mut()),
            &["maxOutputDerivativeOrder"],
        );
        f.expect_error(fmi2CancelStep(f.component()), &["fmi2CancelStep", "illegal call sequence"]);
        let mut s = fmi2OK;
        assert_eq!(fmi2GetStatus(f.component(), fmi2DoStepStatus, &mut s), fmi2Discard);
        assert!(f.last().contains("canRunAsynchronuously"));
        let mut b = 5;
        assert_eq!(fmi2GetBooleanStatus(f.component(), fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
    }
}
