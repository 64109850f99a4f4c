//! The FMI 2.0 co-simulation calling-sequence table (§4.2.4), transcribed from the standard
//! independently of `Function::allowed`, and one legal call of every function. Shared by the
//! unit tests of the generic layer (`src/fmi2/tests/call_sequence.rs`, on the internal test
//! model) and the conformance tests of the three real FMUs (`tests/conformance_matrix.rs`).
#![allow(dead_code)]

use std::ptr::{null, null_mut};

use dct_fmu::fmi2::exports::*;
use dct_fmu::fmi2::ffi::fmi2Status::*;
use dct_fmu::fmi2::ffi::*;
use dct_fmu::fmi2::phase::Function;

pub const ALL_FUNCTIONS: [Function; 34] = Function::ALL;

/// FMI 2.0 §4.2.4, the co-simulation calling-sequence table, transcribed independently of
/// `Function::allowed`: for each function, the states in which it may be called.
pub fn standard_table(name: &str) -> &'static [&'static str] {
    const FREE: &[&str] =
        &["instantiated", "initializationMode", "stepComplete", "stepFailed", "stepCanceled", "terminated", "error"];
    const GET: &[&str] = &["initializationMode", "stepComplete", "stepFailed", "stepCanceled", "terminated", "error"];
    const SET: &[&str] = &["instantiated", "initializationMode", "stepComplete"];
    const STATUS: &[&str] = &["stepComplete", "stepInProgress", "stepFailed", "terminated"];
    match name {
        "fmi2GetTypesPlatform" | "fmi2GetVersion" => &[
            "instantiated",
            "initializationMode",
            "stepComplete",
            "stepInProgress",
            "stepFailed",
            "stepCanceled",
            "terminated",
            "error",
            "fatal",
        ],
        "fmi2SetDebugLogging" => &[
            "instantiated",
            "initializationMode",
            "stepComplete",
            "stepInProgress",
            "stepFailed",
            "stepCanceled",
            "terminated",
            "error",
        ],
        "fmi2Instantiate" => &[],
        "fmi2FreeInstance" | "fmi2Reset" => FREE,
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &["instantiated"],
        "fmi2ExitInitializationMode" => &["initializationMode"],
        "fmi2Terminate" => &["stepComplete", "stepFailed"],
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" | "fmi2GetDirectionalDerivative" => GET,
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" | "fmi2SetRealInputDerivatives" => SET,
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => FREE,
        "fmi2GetRealOutputDerivatives" => &["stepComplete", "stepFailed", "stepCanceled", "terminated", "error"],
        "fmi2DoStep" => &["stepComplete"],
        "fmi2CancelStep" => &["stepInProgress"],
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => STATUS,
        other => panic!("{other} is not in the table"),
    }
}

/// Call `f` with legal arguments; the status it must return when the state allows it.
///
/// Long because one match arm per FMI function (a table).
pub fn call_legally(
    f: Function,
    c: fmi2Component,
    donor_state: fmi2FMUstate,
    donor_bytes: &[u8],
) -> (fmi2Status, fmi2Status) {
    use Function::*;
    let none: *const u32 = null();
    unsafe {
        match f {
            SetDebugLogging => (fmi2SetDebugLogging(c, fmi2False, 0, null()), fmi2OK),
            SetupExperiment => (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK),
            EnterInitializationMode => (fmi2EnterInitializationMode(c), fmi2OK),
            ExitInitializationMode => (fmi2ExitInitializationMode(c), fmi2OK),
            Terminate => (fmi2Terminate(c), fmi2OK),
            Reset => (fmi2Reset(c), fmi2OK),
            GetReal => (fmi2GetReal(c, none, 0, null_mut()), fmi2OK),
            GetInteger => (fmi2GetInteger(c, none, 0, null_mut()), fmi2OK),
            GetBoolean => (fmi2GetBoolean(c, none, 0, null_mut()), fmi2OK),
            GetString => (fmi2GetString(c, none, 0, null_mut()), fmi2OK),
            SetReal => (fmi2SetReal(c, none, 0, null()), fmi2OK),
            SetInteger => (fmi2SetInteger(c, none, 0, null()), fmi2OK),
            SetBoolean => (fmi2SetBoolean(c, none, 0, null()), fmi2OK),
            SetString => (fmi2SetString(c, none, 0, null()), fmi2OK),
            GetFMUstate => {
                let mut s: fmi2FMUstate = null_mut();
                let status = fmi2GetFMUstate(c, &mut s);
                if !s.is_null() {
                    assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
                }
                (status, fmi2OK)
            }
            SetFMUstate => (fmi2SetFMUstate(c, donor_state), fmi2OK),
            FreeFMUstate => {
                let mut s: fmi2FMUstate = null_mut();
                (fmi2FreeFMUstate(c, &mut s), fmi2OK)
            }
            SerializedFMUstateSize => {
                let mut n = 0;
                (fmi2SerializedFMUstateSize(c, donor_state, &mut n), fmi2OK)
            }
            SerializeFMUstate => {
                let mut bytes = vec![0u8; donor_bytes.len()];
                (fmi2SerializeFMUstate(c, donor_state, bytes.as_mut_ptr().cast(), bytes.len()), fmi2OK)
            }
            DeSerializeFMUstate => {
                let mut s: fmi2FMUstate = null_mut();
                let status = fmi2DeSerializeFMUstate(c, donor_bytes.as_ptr().cast(), donor_bytes.len(), &mut s);
                if !s.is_null() {
                    assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2OK);
                }
                (status, fmi2OK)
            }
            GetDirectionalDerivative => {
                (fmi2GetDirectionalDerivative(c, none, 0, none, 0, null(), null_mut()), fmi2Error)
            }
            SetRealInputDerivatives => (fmi2SetRealInputDerivatives(c, none, 0, null(), null()), fmi2Error),
            GetRealOutputDerivatives => (fmi2GetRealOutputDerivatives(c, none, 0, null(), null_mut()), fmi2Error),
            DoStep => (fmi2DoStep(c, 0.0, 0.01, fmi2True), fmi2OK),
            CancelStep => (fmi2CancelStep(c), fmi2Error),
            GetStatus => {
                let mut s = fmi2OK;
                (fmi2GetStatus(c, fmi2DoStepStatus, &mut s), fmi2Discard)
            }
            GetRealStatus => {
                let mut x = 0.0;
                (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut x), fmi2OK)
            }
            GetIntegerStatus => {
                let mut x = 0;
                (fmi2GetIntegerStatus(c, fmi2DoStepStatus, &mut x), fmi2Discard)
            }
            GetBooleanStatus => {
                let mut x = 7;
                let status = fmi2GetBooleanStatus(c, fmi2Terminated, &mut x);
                if status == fmi2OK {
                    assert_eq!(x, fmi2False);
                }
                (status, fmi2OK)
            }
            GetStringStatus => {
                let mut p: fmi2String = null();
                (fmi2GetStringStatus(c, fmi2PendingStatus, &mut p), fmi2Discard)
            }
            GetTypesPlatform | GetVersion | Instantiate | FreeInstance => unreachable!(),
        }
    }
}
