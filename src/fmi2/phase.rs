//! The phases of an FMU instance and the functions of the FMI 2.0 co-simulation API, with the
//! mask of phases each function is allowed in.
//!
//! # Call sequence (FMI 2.0 §4.2.4)
//! Every exported function first checks its mask of allowed phases ([`Function::allowed`]):
//!
//! | function | allowed in |
//! | --- | --- |
//! | fmi2SetDebugLogging | every phase but fatal |
//! | fmi2FreeInstance, fmi2Reset, fmi2Get/Set/FreeFMUstate, fmi2(De)Serialize*, fmi2SerializedFMUstateSize | instantiated, initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error |
//! | fmi2SetupExperiment, fmi2EnterInitializationMode | instantiated |
//! | fmi2ExitInitializationMode | initializationMode |
//! | fmi2Terminate | stepComplete, stepFailed |
//! | fmi2GetReal/Integer/Boolean/String, fmi2GetDirectionalDerivative | initializationMode, stepComplete, stepFailed, stepCanceled, terminated, error |
//! | fmi2SetReal/Integer/Boolean/String, fmi2SetRealInputDerivatives | instantiated, initializationMode, stepComplete (which variables: `Variable::settable_in`) |
//! | fmi2GetRealOutputDerivatives | stepComplete, stepFailed, stepCanceled, terminated, error |
//! | fmi2DoStep | stepComplete |
//! | fmi2CancelStep | stepInProgress |
//! | fmi2GetStatus, fmi2GetReal/Integer/Boolean/StringStatus | stepComplete, stepInProgress, stepFailed, terminated |
//!
//! A call outside its mask returns fmi2Error with a message naming the function and the phase,
//! and changes nothing.
//!

use serde::{Deserialize, Serialize};

/// The phases of the co-simulation state machine (FMI 2.0 §4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl Phase {
    pub const ALL: [Phase; 9] = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepInProgress,
        Phase::StepFailed,
        Phase::StepCanceled,
        Phase::Terminated,
        Phase::Error,
        Phase::Fatal,
    ];

    pub const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// The standard's name of the state.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepInProgress => "stepInProgress",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
        }
    }
}

const INS: u16 = Phase::Instantiated.bit();
const INI: u16 = Phase::InitializationMode.bit();
const SC: u16 = Phase::StepComplete.bit();
const SIP: u16 = Phase::StepInProgress.bit();
const SF: u16 = Phase::StepFailed.bit();
const SCN: u16 = Phase::StepCanceled.bit();
const TER: u16 = Phase::Terminated.bit();
const ERR: u16 = Phase::Error.bit();
const FAT: u16 = Phase::Fatal.bit();

/// The enum of the FMI 2.0 co-simulation functions, `Function::ALL` and `Function::name` from one
/// list (the names in the order of the standard's fmi2FunctionTypes.h).
macro_rules! functions {
    ($($function:ident),+ $(,)?) => {
        /// Every function of the FMI 2.0 co-simulation API.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Function {
            $($function),+
        }

        impl Function {
            /// Every function, in the order of the standard's fmi2FunctionTypes.h.
            pub const ALL: [Function; [$(Function::$function),+].len()] = [$(Function::$function),+];

            /// The C name (`fmi2DoStep`).
            pub fn name(self) -> &'static str {
                match self {
                    $(Function::$function => concat!("fmi2", stringify!($function))),+
                }
            }
        }
    };
}

functions!(
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
);

impl Function {
    /// The phases in which the standard allows the call (bit set of `Phase::bit`).
    pub fn allowed(self) -> u16 {
        use Function::*;
        let instance_functions = INS | INI | SC | SF | SCN | TER | ERR;
        let getters = INI | SC | SF | SCN | TER | ERR;
        match self {
            GetTypesPlatform | GetVersion => INS | INI | SC | SIP | SF | SCN | TER | ERR | FAT,
            SetDebugLogging => INS | INI | SC | SIP | SF | SCN | TER | ERR,
            Instantiate => 0, // only before an instance exists
            FreeInstance | Reset => instance_functions,
            SetupExperiment | EnterInitializationMode => INS,
            ExitInitializationMode => INI,
            Terminate => SC | SF,
            GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => getters,
            SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => INS | INI | SC,
            GetFMUstate
            | SetFMUstate
            | FreeFMUstate
            | SerializedFMUstateSize
            | SerializeFMUstate
            | DeSerializeFMUstate => instance_functions,
            GetRealOutputDerivatives => SC | SF | SCN | TER | ERR,
            DoStep => SC,
            CancelStep => SIP,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => SC | SIP | SF | TER,
        }
    }

    pub fn allowed_in(self, phase: Phase) -> bool {
        self.allowed() & phase.bit() != 0
    }
}
