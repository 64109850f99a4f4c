//! The call sequence: the state machine's masks against the standard's table, through the C API.

use std::ffi::CStr;
use std::ptr::null_mut;

use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::Functions;
use fmi2_host::call_sequence::{check_matrix, standard_table, Donor, Matrix, STATES};
use fmi2_host::Instance;

use super::super::exports::*;
use super::super::phase::{Function, Phase};
use super::helpers::Fmu;
use crate::generated::powertrain::vr;

#[test]
fn the_functions_are_those_of_the_header() {
    let names: Vec<&str> = Function::ALL.iter().map(|f| f.name()).collect();
    assert_eq!(names, Functions::NAMES);
    let states: Vec<&str> = Phase::ALL.iter().map(|p| p.name()).collect();
    assert_eq!(states, STATES);
}

#[test]
fn masks_equal_the_standard_table_in_every_state() {
    for f in Function::ALL {
        for phase in Phase::ALL {
            assert_eq!(
                f.allowed_in(phase),
                standard_table(f.name()).contains(&phase.name()),
                "{} in {}",
                f.name(),
                phase.name()
            );
        }
    }
}

/// The states the test model reaches (stepInProgress and stepCanceled need asynchronous
/// steps, fatal a broken FMU).
fn reachable(phase: Phase) -> bool {
    !matches!(phase, Phase::StepInProgress | Phase::StepCanceled | Phase::Fatal)
}

fn in_phase(phase: Phase) -> Instance<'static> {
    let f = Fmu::new("matrix");
    match phase {
        Phase::Instantiated => {}
        Phase::InitializationMode => {
            assert_eq!(f.setup(None), fmi2OK);
            assert_eq!(f.enter(), fmi2OK);
        }
        Phase::StepComplete => f.init(),
        Phase::StepFailed => {
            f.init();
            assert_eq!(f.set_r(vr::ROAD_GRADE, -0.5), fmi2OK);
            assert_eq!(f.step(0.0, 0.01), fmi2Discard);
        }
        Phase::Terminated => {
            f.init();
            assert_eq!(unsafe { fmi2Terminate(f.component()) }, fmi2OK);
        }
        Phase::Error => {
            f.init();
            assert_eq!(f.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.5e5), fmi2OK);
            assert_eq!(f.step(0.0, 0.01), fmi2Error);
        }
        _ => unreachable!(),
    }
    f.clear();
    f.into_instance()
}

#[test]
fn call_sequence_matrix_through_the_c_api() {
    let donor = Fmu::new("donor");
    donor.init();
    let donor = Donor::new(donor.into_instance());
    let mut reach = |state: &str| {
        let phase = Phase::ALL.into_iter().find(|p| p.name() == state).unwrap();
        reachable(phase).then(|| in_phase(phase))
    };
    let counts =
        check_matrix(Matrix { reach: &mut reach, warnings_allowed: false, after_call: &mut |_, _| {} }, &donor);
    assert_eq!((counts.states, counts.calls), (6, 6 * 30));
    unsafe { fmi2FreeInstance(null_mut()) };
}

#[test]
fn an_illegal_call_changes_nothing() {
    let f = Fmu::new("illegal");
    f.init();
    f.expect_error(f.enter(), &["fmi2EnterInitializationMode", "state stepComplete"]);
    assert_eq!(f.run(3, 0.01).len(), 5, "still steps normally");
}

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(), "default");
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
    }
}
