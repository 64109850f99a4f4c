//! The call sequence: the state machine's masks against the standard's table, through the C API.

use std::ffi::CStr;
use std::ptr::null_mut;

use super::super::exports::*;
use super::super::ffi::fmi2Status::*;
use super::super::phase::{Function, Phase};
use super::helpers::Fmu;
use super::standard::{call_legally, standard_table, ALL_FUNCTIONS};
use crate::generated::powertrain::vr;

#[test]
fn masks_equal_the_standard_table_in_every_state() {
    for f in ALL_FUNCTIONS {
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

fn in_phase(phase: Phase) -> Fmu {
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
            assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
        }
        Phase::Error => {
            f.init();
            assert_eq!(f.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.5e5), fmi2OK);
            assert_eq!(f.step(0.0, 0.01), fmi2Error);
        }
        _ => unreachable!(),
    }
    f.clear();
    f
}

#[test]
fn call_sequence_matrix_through_the_c_api() {
    let donor = Fmu::new("donor");
    donor.init();
    let donor_state = donor.get_state();
    let donor_bytes = donor.serialize(donor_state);
    let reachable = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepFailed,
        Phase::Terminated,
        Phase::Error,
    ];
    let mut cells = 0;
    for phase in reachable {
        for f in ALL_FUNCTIONS {
            if matches!(
                f,
                Function::GetTypesPlatform | Function::GetVersion | Function::Instantiate | Function::FreeInstance
            ) {
                continue;
            }
            let fmu = in_phase(phase);
            let allowed = standard_table(f.name()).contains(&phase.name());
            let (status, when_allowed) = call_legally(f, fmu.c, donor_state, &donor_bytes);
            let message = fmu.errors().first().cloned().unwrap_or_default();
            let cell = format!("{} in {}", f.name(), phase.name());
            if allowed {
                assert_eq!(status, when_allowed, "{cell}: {:?}", fmu.records());
                assert!(!message.contains("illegal call sequence"), "{cell}: {message}");
                if when_allowed == fmi2Error {
                    assert!(message.contains("not supported"), "{cell}: {message}");
                }
            } else {
                assert_eq!(status, fmi2Error, "{cell} must be refused");
                assert!(
                    message.contains(f.name())
                        && message.contains("illegal call sequence")
                        && message.contains(&format!("state {}", phase.name())),
                    "{cell}: {message}"
                );
            }
            cells += 1;
        }
    }
    assert_eq!(cells, 6 * 30);
    donor.free_state(donor_state);
    // FreeInstance in every reachable state (Drop), and of NULL.
    for phase in reachable {
        drop(in_phase(phase));
    }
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
