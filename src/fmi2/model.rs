//! What a model implements to become an FMU. No C types here: the generic layer in
//! `crate::fmi2` owns the C boundary, the call-sequence state machine, value checking,
//! logging and FMU-state handling; a model only maps `Values` to physics and back.

use std::path::PathBuf;

use serde::{de::DeserializeOwned, Serialize};

use super::description::{ModelDescription, Values};

/// Log categories a model may use (they match the LogCategories of every modelDescription).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// `logEvents`: located events (clutch lock/unlock, contacts, end stops, phase changes).
    Events,
    /// `logStatusWarning`: something the user should know but that does not fail the call.
    Warning,
}

/// Where a model sends log messages; the FMI layer forwards them to the importer's logger
/// (always through a fixed "%s" format) when the category is enabled.
pub trait ModelLog {
    fn log(&mut self, category: LogCategory, message: &str);
    /// Would a message of `category` be delivered? When not, a model may skip formatting it (a
    /// `String` is a heap allocation inside fmi2DoStep).
    fn enabled(&self, _category: LogCategory) -> bool {
        true
    }
}

/// A log sink that drops everything (for plain-Rust use of a model).
pub struct NoLog;
impl ModelLog for NoLog {
    fn log(&mut self, _category: LogCategory, _message: &str) {}
    fn enabled(&self, _category: LogCategory) -> bool {
        false
    }
}

/// What the instance knows about its environment at instantiation. It belongs to the instance,
/// not to an FMU state: a state may be serialized in one process and deserialized in another,
/// on another machine, where the FMU is unpacked elsewhere (`Model::restore_context`).
#[derive(Debug, Clone)]
pub struct InstanceContext {
    pub instance_name: String,
    /// The FMU's unpacked `resources/` folder, from the `fmuResourceLocation` URI, if given.
    pub resource_dir: Option<PathBuf>,
}

/// Why a model call failed. The message names the variable or file at fault; the FMI layer
/// logs it and returns the matching status.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The call fails (fmi2Error); for `do_step` the instance ends in the error state.
    Error(String),
    /// `do_step` only: the step could not be completed (fmi2Discard); the instance keeps the
    /// state of the last successful time and may be rolled back with fmi2SetFMUstate.
    Discard(String),
}

impl ModelError {
    pub fn message(&self) -> &str {
        match self {
            ModelError::Error(m) | ModelError::Discard(m) => m,
        }
    }
}

pub type ModelResult<T = ()> = Result<T, ModelError>;

/// Solver settings passed to every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSettings {
    /// Relative tolerance: fmi2SetupExperiment's when defined there, else the XML default.
    pub tolerance: f64,
}

/// A co-simulation model.
///
/// The FMI layer holds `Values` (all variables) next to the model. Lifecycle:
/// 1. `new` at fmi2Instantiate (and again at fmi2Reset);
/// 2. `initialize` whenever initial outputs or calculated parameters are requested in
///    initialization mode after a parameter or input changed (a value set to what it already
///    is is no change), and at fmi2ExitInitializationMode unless nothing changed since the last
///    call: read parameters and inputs, compute the initial state and write every output and
///    calculated parameter into `values` (a function of `values` and the start time alone);
/// 3. `update_outputs` after inputs changed in step-complete state and an output is read
///    (direct feedthrough, as declared in ModelStructure);
/// 4. `do_step` integrates over [t, t + h] with the inputs in `values` held constant and
///    writes the outputs at t + h.
///
/// `Clone + Serialize + DeserializeOwned` is what fmi2GetFMUstate / fmi2SerializeFMUstate use:
/// the model struct must hold everything needed to continue bit-identically (solver step size
/// and history included), and nothing of the instance's environment (`restore_context`).
pub trait Model: Clone + Serialize + DeserializeOwned + Send + 'static {
    fn description() -> &'static ModelDescription;

    /// The model's reference scenario: what the packager simulates for the FMU's reference
    /// results (`documentation/<Model>_ref.csv`, FMI cross-check layout, crates/package/src/reference.rs).
    /// `start(name)` reads a variable of a probe instance in initialization mode (its start or
    /// computed value), so the scenario follows the model's own parameters.
    fn reference_scenario(_start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
        Err(format!("{} has no reference scenario", Self::description().model_name))
    }

    /// A communication step size this model cannot complete (its fmi2DoStep returns
    /// fmi2Discard: the stepFailed phase of the conformance tests), or None when it completes
    /// every step.
    fn discard_step() -> Option<f64> {
        None
    }

    fn new(context: &InstanceContext) -> ModelResult<Self>;

    /// fmi2SetFMUstate has just copied a state's model into this instance: take back what `new`
    /// kept of the instance's [`InstanceContext`]. An FMU state is the model's state; the
    /// resource folder is the instance's environment (where this instance's FMU is unpacked), so
    /// a model that keeps a part of the context marks those fields `#[serde(skip)]` (serialized
    /// states then hold no paths, whose bytes differ between machines and platforms) and puts
    /// them back here. The default: the model keeps nothing of the context.
    fn restore_context(&mut self, _context: &InstanceContext) {}

    fn initialize(&mut self, values: &mut Values, start_time: f64, log: &mut dyn ModelLog) -> ModelResult;

    fn update_outputs(&mut self, values: &mut Values);

    /// Is this model struct, decoded from a serialized FMU state taken at instance time
    /// `time`, one the model can continue from? fmi2DeSerializeFMUstate refuses it otherwise, so
    /// that corrupt bytes that happen to decode (wrong vector lengths, NaN, a sample clock
    /// far from the time) can never make a later call panic or loop. The message names what is
    /// wrong.
    fn check_state(&self, _time: f64) -> Result<(), String> {
        Ok(())
    }

    /// Advance by `step` from `time`. On `Err` the FMI layer puts the model and the values back
    /// as they were before the call (its per-step rollback copy, instance.rs), so a model need
    /// not undo a failed step itself.
    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult;
}

/// An input signal as breakpoints (time, value); discrete inputs hold, continuous ones are
/// interpolated linearly (what fmpy's `Input` does with a cross-check input file).
pub struct Signal {
    pub name: &'static str,
    pub points: Vec<(f64, f64)>,
}

impl Signal {
    /// A constant input.
    pub fn hold(name: &'static str, value: f64) -> Signal {
        Signal { name, points: vec![(0.0, value)] }
    }
}

/// A reference scenario (Model::reference_scenario): from 0 to `stop_time` with these inputs.
pub struct Scenario {
    pub stop_time: f64,
    pub signals: Vec<Signal>,
}
