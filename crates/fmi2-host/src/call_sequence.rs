//! The FMI 2.0 Co-Simulation calling sequence (§4.2.4): the standard's table of which function
//! may be called in which state, transcribed from the standard independently of any FMU's own
//! state machine; one legal call of every function; and [`check_matrix`], which calls every
//! function in every state an FMU can reach and asserts the standard's outcome. A test kit: the
//! checks panic with the cell (function, state) and what the FMU logged.

use std::ptr::{null, null_mut};

use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

use crate::Instance;

/// The states of the co-simulation state machine, with the standard's names.
pub const STATES: [&str; 9] = [
    "instantiated",
    "initializationMode",
    "stepComplete",
    "stepInProgress",
    "stepFailed",
    "stepCanceled",
    "terminated",
    "error",
    "fatal",
];

/// The functions whose call the matrix makes in every state: all but those that exist before
/// or beyond an instance (fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate) and
/// fmi2FreeInstance, which ends it (called on every instance when it is dropped).
pub fn instance_functions() -> impl Iterator<Item = &'static str> {
    const OUTSIDE: [&str; 4] = ["fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"];
    Functions::NAMES.into_iter().filter(|name| !OUTSIDE.contains(name))
}

/// FMI 2.0 §4.2.4, the co-simulation calling-sequence table, transcribed independently of any
/// FMU's own state machine: for each function, the states in which it may be called.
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

/// An FMU state of another instance of the same model, and its serialized bytes: the legal
/// arguments of fmi2SetFMUstate, fmi2SerializeFMUstate and fmi2DeSerializeFMUstate.
pub struct Donor<'f> {
    instance: Instance<'f>,
    state: fmi2FMUstate,
    bytes: Vec<u8>,
}

impl<'f> Donor<'f> {
    /// The state of `instance` now (initialized, so that the state is one a model can continue).
    pub fn new(instance: Instance<'f>) -> Donor<'f> {
        let (status, state) = instance.get_state();
        assert_eq!(status, fmi2OK, "fmi2GetFMUstate of the donor: {:?}", instance.records());
        let bytes = instance.serialize(state).expect("fmi2SerializeFMUstate of the donor");
        Donor { instance, state, bytes }
    }
}

impl Drop for Donor<'_> {
    fn drop(&mut self) {
        self.instance.free_state(&mut self.state);
    }
}

/// Call `name` with legal arguments; returns the status and the status it must have when the
/// state allows the call (fmi2Error for what the layer does not support, fmi2Discard for a
/// status kind that has no value in co-simulation without asynchronous steps).
///
/// Long because one match arm per FMI function (a table).
pub fn call_legally(instance: &Instance, name: &str, donor: &Donor) -> (fmi2Status, fmi2Status) {
    let none: *const u32 = null();
    let f = instance.functions();
    let c = instance.component();
    let (state, bytes) = (donor.state, donor.bytes.as_slice());
    // SAFETY: `c` is live; every pointer is NULL with length 0 or valid for its length.
    unsafe {
        match name {
            "fmi2SetDebugLogging" => ((f.set_debug_logging)(c, fmi2False, 0, null()), fmi2OK),
            "fmi2SetupExperiment" => ((f.setup_experiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK),
            "fmi2EnterInitializationMode" => ((f.enter_initialization_mode)(c), fmi2OK),
            "fmi2ExitInitializationMode" => ((f.exit_initialization_mode)(c), fmi2OK),
            "fmi2Terminate" => ((f.terminate)(c), fmi2OK),
            "fmi2Reset" => ((f.reset)(c), fmi2OK),
            "fmi2GetReal" => ((f.get_real)(c, none, 0, null_mut()), fmi2OK),
            "fmi2GetInteger" => ((f.get_integer)(c, none, 0, null_mut()), fmi2OK),
            "fmi2GetBoolean" => ((f.get_boolean)(c, none, 0, null_mut()), fmi2OK),
            "fmi2GetString" => ((f.get_string)(c, none, 0, null_mut()), fmi2OK),
            "fmi2SetReal" => ((f.set_real)(c, none, 0, null()), fmi2OK),
            "fmi2SetInteger" => ((f.set_integer)(c, none, 0, null()), fmi2OK),
            "fmi2SetBoolean" => ((f.set_boolean)(c, none, 0, null()), fmi2OK),
            "fmi2SetString" => ((f.set_string)(c, none, 0, null()), fmi2OK),
            "fmi2GetFMUstate" => {
                let mut s: fmi2FMUstate = null_mut();
                let status = (f.get_fmu_state)(c, &mut s);
                if !s.is_null() {
                    assert_eq!((f.free_fmu_state)(c, &mut s), fmi2OK);
                }
                (status, fmi2OK)
            }
            "fmi2SetFMUstate" => ((f.set_fmu_state)(c, state), fmi2OK),
            "fmi2FreeFMUstate" => {
                let mut s: fmi2FMUstate = null_mut();
                ((f.free_fmu_state)(c, &mut s), fmi2OK)
            }
            "fmi2SerializedFMUstateSize" => {
                let mut n = 0;
                ((f.serialized_fmu_state_size)(c, state, &mut n), fmi2OK)
            }
            "fmi2SerializeFMUstate" => {
                let mut bytes = vec![0u8; bytes.len()];
                ((f.serialize_fmu_state)(c, state, bytes.as_mut_ptr().cast(), bytes.len()), fmi2OK)
            }
            "fmi2DeSerializeFMUstate" => {
                let mut s: fmi2FMUstate = null_mut();
                let status = (f.de_serialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut s);
                if !s.is_null() {
                    assert_eq!((f.free_fmu_state)(c, &mut s), fmi2OK);
                }
                (status, fmi2OK)
            }
            "fmi2GetDirectionalDerivative" => {
                ((f.get_directional_derivative)(c, none, 0, none, 0, null(), null_mut()), fmi2Error)
            }
            "fmi2SetRealInputDerivatives" => ((f.set_real_input_derivatives)(c, none, 0, null(), null()), fmi2Error),
            "fmi2GetRealOutputDerivatives" => {
                ((f.get_real_output_derivatives)(c, none, 0, null(), null_mut()), fmi2Error)
            }
            "fmi2DoStep" => ((f.do_step)(c, 0.0, 0.01, fmi2True), fmi2OK),
            "fmi2CancelStep" => ((f.cancel_step)(c), fmi2Error),
            "fmi2GetStatus" => {
                let mut s = fmi2OK;
                ((f.get_status)(c, fmi2DoStepStatus, &mut s), fmi2Discard)
            }
            "fmi2GetRealStatus" => {
                let mut x = 0.0;
                ((f.get_real_status)(c, fmi2LastSuccessfulTime, &mut x), fmi2OK)
            }
            "fmi2GetIntegerStatus" => {
                let mut x = 0;
                ((f.get_integer_status)(c, fmi2DoStepStatus, &mut x), fmi2Discard)
            }
            "fmi2GetBooleanStatus" => {
                let mut x = 7;
                let status = (f.get_boolean_status)(c, fmi2Terminated, &mut x);
                if status == fmi2OK {
                    assert_eq!(x, fmi2False);
                }
                (status, fmi2OK)
            }
            "fmi2GetStringStatus" => {
                let mut p: fmi2String = null();
                ((f.get_string_status)(c, fmi2PendingStatus, &mut p), fmi2Discard)
            }
            other => panic!("{other}: no legal call to make here (not a function of an instance's life)"),
        }
    }
}

/// The functions that, when allowed, move the instance to another state (or may): after one of
/// them the matrix takes a fresh instance for the next cell.
fn changes_state(name: &str) -> bool {
    matches!(
        name,
        "fmi2EnterInitializationMode"
            | "fmi2ExitInitializationMode"
            | "fmi2Terminate"
            | "fmi2Reset"
            | "fmi2SetFMUstate"
            | "fmi2DoStep"
            | "fmi2SetupExperiment"
    )
}

/// What [`check_matrix`] checked.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MatrixCounts {
    /// States the FMU reached.
    pub states: u64,
    /// Calls made (function × reached state).
    pub calls: u64,
    /// Calls the state allows, which gave their documented result.
    pub legal: u64,
    /// Calls the state forbids, which the FMU refused with fmi2Error and a message naming the
    /// function and the state.
    pub refused: u64,
}

/// How [`check_matrix`] reaches the states and what it checks besides the standard's outcome.
pub struct Matrix<'a, 'f> {
    /// A fresh instance in the named state, or None where the FMU cannot get there.
    pub reach: &'a mut dyn FnMut(&str) -> Option<Instance<'f>>,
    /// A legal call that the standard says gives fmi2OK may give fmi2Warning (a model warning
    /// about its inputs, say).
    pub warnings_allowed: bool,
    /// Extra checks after every call, given the instance and the cell's name.
    pub after_call: &'a mut dyn FnMut(&Instance<'f>, &str),
}

/// Every instance function in every state of [`STATES`] the FMU reaches: a call the standard
/// allows gives its documented status and no "illegal call sequence" message (and a
/// "not supported" message where that status is fmi2Error); a forbidden call gives fmi2Error
/// with a message naming the function and the state. Nothing gives fmi2Fatal or fmi2Pending.
pub fn check_matrix(matrix: Matrix<'_, '_>, donor: &Donor) -> MatrixCounts {
    let mut counts = MatrixCounts::default();
    for state in STATES {
        let Some(mut instance) = (matrix.reach)(state) else { continue };
        counts.states += 1;
        for name in instance_functions() {
            let allowed = standard_table(name).contains(&state);
            let (status, when_allowed) = call_legally(&instance, name, donor);
            let message = instance.errors().first().cloned().unwrap_or_default();
            let cell = format!("{name} in {state}");
            assert!(!matches!(status, fmi2Fatal | fmi2Pending), "{cell}: {status:?}");
            if allowed {
                let status = if matrix.warnings_allowed && status == fmi2Warning && when_allowed == fmi2OK {
                    fmi2OK
                } else {
                    status
                };
                assert_eq!(status, when_allowed, "{cell}: {:?}", instance.records());
                assert!(!message.contains("illegal call sequence"), "{cell}: {message}");
                if when_allowed == fmi2Error {
                    assert!(message.contains("not supported"), "{cell}: {message}");
                }
                counts.legal += 1;
            } else {
                assert_eq!(status, fmi2Error, "{cell} must be refused");
                assert!(
                    message.contains(name)
                        && message.contains("illegal call sequence")
                        && message.contains(&format!("state {state}")),
                    "{cell}: {message}"
                );
                counts.refused += 1;
            }
            (matrix.after_call)(&instance, &cell);
            counts.calls += 1;
            if allowed && changes_state(name) {
                instance = (matrix.reach)(state).expect("reached before");
            } else {
                instance.clear();
            }
        }
        // fmi2FreeInstance in every reachable state.
        drop(instance);
    }
    counts
}
