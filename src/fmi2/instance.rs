//! One FMU instance: the generic `Instance<M>` around a `Model`, behind the object-safe
//! `FmuInstance` trait that `exports.rs` dispatches to.
//!
//! # Call sequence
//! The masks of allowed phases per function are in [`super::phase`].
//!
//! # Errors and phases
//! * Every call that does what was asked returns fmi2OK, also when the model warned about a
//!   condition it handles (unconnected inputs, a refused gear request, ...): the warning goes to
//!   the logger as fmi2Warning / `logStatusWarning`, rate-limited (`logger::MODEL_WARNING_LIMIT`).
//!   fmi2Warning is never returned: importers (fmusim, OMSimulator) end a run at it.
//! * Bad arguments, rejected values, illegal call sequences, foreign FMU states, unsupported
//!   functions: fmi2Error, logged, *nothing changed* (the instance stays in its phase).
//! * A model failure (`ModelError::Error` from `initialize` / `do_step`) or a panic anywhere in
//!   the call: fmi2Error and the instance enters the **error** phase; only the functions the
//!   standard allows there work (fmi2Get*, fmi2Reset, fmi2SetFMUstate, fmi2FreeInstance, ...).
//! * `ModelError::Discard` from `do_step`: fmi2Discard, phase **stepFailed**.
//!
//! In all three do_step failure cases (discard, error, panic) the model and the values are put
//! back to what they were before the step (a copy is taken at every step), so the instance
//! holds exactly the state at the last successful communication point:
//! fmi2GetRealStatus(fmi2LastSuccessfulTime) is that time and fmi2Get* return its values.
//! The **fatal** phase is never entered (no failure of this layer affects other instances); it
//! is in the masks for completeness.
//!
//! # Time
//! fmi2DoStep requires `|currentCommunicationPoint - time| <= 1e-9 * max(1, |time|)` (the
//! time-consistency tolerance, [`time_tolerance`]) and `t + h <= stopTime + tolerance(stopTime)`
//! when a stop time was defined; after a successful step the instance time is exactly
//! `currentCommunicationPoint + h` as the importer computes it, so no drift accumulates.

use std::ffi::{c_char, CStr, CString};

use super::description::{Causality, ModelDescription, SetPhase, Values, VarType, Variability, Variable};
use super::logger::{c_string, Logger, LOG_CALLS};
use super::model::{InstanceContext, Model, ModelError, StepSettings};
use super::phase::{Function, Phase};
use super::state::{self, Experiment, Snapshot, StateBox};
use crate::checks;
use fmi2_ffi::{self, fmi2Status};

use fmi2Status::{fmi2Discard as DISCARD, fmi2Error as ERROR, fmi2OK as OK};

// The C API of an instance: `impl FmuInstance for Instance<M>` (one function per FMI call).
mod calls;

/// The time-consistency tolerance of fmi2DoStep at time `t`: 1e-9 · max(1, |t|).
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// What the exported C functions call; implemented once, by `Instance<M>`, for every model.
/// Arguments arrive as checked Rust slices; C pointers stay in `exports.rs`.
pub trait FmuInstance: Send {
    fn description(&self) -> &'static ModelDescription;
    fn phase(&self) -> Phase;
    fn logger(&mut self) -> &mut Logger;

    /// Start of every call: check the call-sequence mask (log and false if illegal) and
    /// remember the function for messages.
    fn begin(&mut self, function: Function) -> bool;
    /// Log `message` as an error of the current function and return fmi2Error.
    fn fail(&mut self, message: &str) -> fmi2Status;
    /// A panic escaped the current call: log it, restore what can be restored, enter the error
    /// phase.
    fn on_panic(&mut self, message: &str);

    fn logs_calls(&self) -> bool {
        false
    }
    fn log_call(&mut self, text: &str) {
        self.logger().debug(LOG_CALLS, text);
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> fmi2Status;
    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> fmi2Status;
    fn enter_initialization_mode(&mut self) -> fmi2Status;
    fn exit_initialization_mode(&mut self) -> fmi2Status;
    fn terminate(&mut self) -> fmi2Status;
    fn reset(&mut self) -> fmi2Status;

    fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> fmi2Status;
    fn get_integer(&mut self, vr: &[u32], values: &mut [i32]) -> fmi2Status;
    fn get_boolean(&mut self, vr: &[u32], values: &mut [i32]) -> fmi2Status;
    /// The pointers stay valid until the next fmi2GetString of this instance or its end.
    fn get_string(&mut self, vr: &[u32], values: &mut [*const c_char]) -> fmi2Status;
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> fmi2Status;
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> fmi2Status;
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> fmi2Status;
    /// `None` = a NULL string pointer.
    fn set_string(&mut self, vr: &[u32], values: &[Option<&CStr>]) -> fmi2Status;

    /// fmi2GetFMUstate: a new state, or `existing` updated in place (then `Ok(None)`).
    fn get_state(&mut self, existing: Option<&mut StateBox>) -> Result<Option<Box<StateBox>>, fmi2Status>;
    fn set_state(&mut self, state: &StateBox) -> fmi2Status;
    /// Is `state` a state of this model? Logs why not.
    fn check_state(&mut self, state: &StateBox) -> bool;
    fn serialized_size(&mut self, state: &mut StateBox) -> Result<usize, fmi2Status>;
    fn serialize_state(&mut self, state: &mut StateBox, out: &mut [u8]) -> fmi2Status;
    /// fmi2DeSerializeFMUstate: a new state, or `existing` overwritten (then `Ok(None)`).
    fn deserialize_state(
        &mut self,
        bytes: &[u8],
        existing: Option<&mut StateBox>,
    ) -> Result<Option<Box<StateBox>>, fmi2Status>;

    fn do_step(&mut self, current_communication_point: f64, step_size: f64, no_set_fmu_state_prior: bool)
        -> fmi2Status;
    fn get_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut fmi2Status) -> fmi2Status;
    fn get_real_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut f64) -> fmi2Status;
    fn get_integer_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut i32) -> fmi2Status;
    fn get_boolean_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut i32) -> fmi2Status;
    fn get_string_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut *const c_char) -> fmi2Status;
}

/// The generic instance of model `M`.
pub struct Instance<M: Model> {
    description: &'static ModelDescription,
    context: InstanceContext,
    logger: Logger,
    model: M,
    values: Values,
    phase: Phase,
    /// The phase the instance was in when it entered the error phase.
    phase_before_error: Phase,
    function: Function,
    experiment: Experiment,
    time: f64,
    last_step_size: Option<f64>,
    /// Outputs/calculated parameters are stale in initialization mode (call `M::initialize`).
    needs_initialize: bool,
    /// Outputs are stale after an input was set in step-complete (call `M::update_outputs`).
    needs_update: bool,
    /// Copy of model and values taken at the start of each step, restored if it fails.
    step_backup: Option<(M, Values)>,
    step_running: bool,
    /// Variables of each C type sorted by value reference: (vr, index into `variables`).
    index: [Vec<(u32, usize)>; 4],
    /// Storage behind the pointers fmi2GetString hands out.
    string_out: Vec<CString>,
    /// Scratch list of the variables of the current get/set call (kept: no allocation per call).
    resolved: Vec<&'static Variable>,
}

fn type_slot(t: VarType) -> usize {
    match t {
        VarType::Real => 0,
        VarType::Integer => 1,
        VarType::Boolean => 2,
        VarType::String => 3,
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// Why `variable` cannot be set in `phase` (None if it can).
pub fn set_refusal(variable: &Variable, phase: SetPhase) -> Option<String> {
    if variable.settable_in(phase) {
        return None;
    }
    let name = variable.name;
    Some(match (variable.causality, variable.variability) {
        (_, Variability::Constant) => format!("{name} is a constant"),
        (Causality::Output, _) => format!("{name} is an output: the FMU computes it"),
        (Causality::CalculatedParameter, _) => {
            format!("{name} is a calculated parameter: the FMU computes it from the parameters")
        }
        (Causality::Local, _) => format!("{name} is a local variable"),
        (Causality::Independent, _) => format!("{name} is the independent variable"),
        (Causality::Parameter, Variability::Fixed) if phase == SetPhase::Simulation => {
            format!("{name} is a fixed parameter: it can only be set before fmi2ExitInitializationMode")
        }
        (causality, variability) => format!("{name} ({causality:?}, {variability:?}) cannot be set in this phase"),
    })
}

fn default_experiment(description: &ModelDescription) -> Experiment {
    Experiment {
        start_time: description.default_experiment.start_time,
        stop_time: None,
        tolerance: description.default_experiment.tolerance,
        tolerance_defined: false,
    }
}

impl<M: Model> Instance<M> {
    /// Create the instance (`M::new`). On failure the logger comes back for the message.
    pub fn new(context: InstanceContext, logger: Logger) -> Result<Self, (String, Logger)> {
        let description = M::description();
        let model = match M::new(&context) {
            Ok(model) => model,
            Err(e) => return Err((e.message().to_owned(), logger)),
        };
        let mut index: [Vec<(u32, usize)>; 4] = Default::default();
        for (i, v) in description.variables.iter().enumerate() {
            index[type_slot(v.var_type)].push((v.value_reference, i));
        }
        for list in &mut index {
            list.sort_unstable();
        }
        Ok(Instance {
            description,
            context,
            logger,
            model,
            values: Values::from_start(description),
            phase: Phase::Instantiated,
            phase_before_error: Phase::Instantiated,
            function: Function::Instantiate,
            experiment: default_experiment(description),
            time: description.default_experiment.start_time,
            last_step_size: None,
            needs_initialize: true,
            needs_update: false,
            step_backup: None,
            step_running: false,
            index,
            string_out: Vec::new(),
            resolved: Vec::new(),
        })
    }

    fn lookup(&self, var_type: VarType, vr: u32) -> Option<&'static Variable> {
        let list = &self.index[type_slot(var_type)];
        list.binary_search_by_key(&vr, |(r, _)| *r).ok().map(|i| &self.description.variables[list[i].1])
    }

    /// The variables for `vrs`, or an error naming the first unknown one.
    /// The returned list is the instance's scratch buffer: give it back with `self.resolved = list`.
    fn resolve(&mut self, var_type: VarType, vrs: &[u32]) -> Result<Vec<&'static Variable>, fmi2Status> {
        let mut out = std::mem::take(&mut self.resolved);
        out.clear();
        for &vr in vrs {
            match self.lookup(var_type, vr) {
                Some(v) => out.push(v),
                None => {
                    let other = [VarType::Real, VarType::Integer, VarType::Boolean, VarType::String]
                        .into_iter()
                        .filter(|t| *t != var_type)
                        .find_map(|t| self.lookup(t, vr));
                    let message = match other {
                        Some(o) => format!(
                            "vr {vr} is a{} {} ({}), not a{} {}",
                            if o.var_type == VarType::Integer { "n" } else { "" },
                            type_name(o.var_type),
                            o.name,
                            if var_type == VarType::Integer { "n" } else { "" },
                            type_name(var_type)
                        ),
                        None => format!("unknown {} value reference {vr}", type_name(var_type)),
                    };
                    self.resolved = out;
                    return Err(self.fail(&message));
                }
            }
        }
        Ok(out)
    }

    fn enter_error(&mut self) {
        if !matches!(self.phase, Phase::Error | Phase::Fatal) {
            self.phase_before_error = match self.phase {
                Phase::StepInProgress | Phase::StepFailed | Phase::StepCanceled => Phase::StepComplete,
                p => p,
            };
        }
        self.phase = Phase::Error;
    }

    /// The phase a snapshot taken now returns to.
    fn resume_phase(&self) -> Phase {
        match self.phase {
            Phase::StepInProgress | Phase::StepFailed | Phase::StepCanceled => Phase::StepComplete,
            Phase::Error | Phase::Fatal => self.phase_before_error,
            p => p,
        }
    }

    fn run_initialize(&mut self) -> Result<(), fmi2Status> {
        match self.model.initialize(&mut self.values, self.experiment.start_time, &mut self.logger) {
            Ok(()) => {
                self.needs_initialize = false;
                Ok(())
            }
            Err(e) => {
                let message = match &e {
                    ModelError::Error(m) => format!("initialization failed: {m}"),
                    ModelError::Discard(m) => format!("initialization failed (a discard is not possible here): {m}"),
                };
                let status = self.fail(&message);
                self.enter_error();
                Err(status)
            }
        }
    }

    /// Bring computed values up to date before they are read (lazy evaluation).
    fn prepare_get(&mut self, variables: &[&'static Variable]) -> Result<(), fmi2Status> {
        let computed = variables
            .iter()
            .any(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter | Causality::Local));
        if !computed {
            return Ok(());
        }
        match self.phase {
            Phase::InitializationMode if self.needs_initialize => self.run_initialize(),
            Phase::StepComplete | Phase::StepFailed | Phase::StepCanceled | Phase::Terminated if self.needs_update => {
                self.model.update_outputs(&mut self.values);
                self.needs_update = false;
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn get<T>(
        &mut self,
        var_type: VarType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Values, &Variable) -> T,
    ) -> fmi2Status {
        let variables = match self.resolve(var_type, vrs) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let prepared = self.prepare_get(&variables);
        if prepared.is_ok() {
            for (slot, v) in out.iter_mut().zip(&variables) {
                *slot = read(&self.values, v);
            }
        }
        self.resolved = variables;
        match prepared {
            Ok(()) => OK,
            Err(s) => s,
        }
    }

    /// Validate every value first, then apply all of them (a rejected call changes nothing).
    fn set<T: Copy>(
        &mut self,
        var_type: VarType,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Variable, T) -> Result<(), String>,
        apply: impl Fn(&mut Values, &Variable, T) -> bool,
    ) -> fmi2Status {
        let variables = match self.resolve(var_type, vrs) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let status = self.set_resolved(&variables, values, check, apply);
        self.resolved = variables;
        status
    }

    /// `apply` returns whether the value changed (bitwise): setting a value it already has does
    /// not invalidate the initialization or the outputs (the master's initialization passes and
    /// every step set all inputs; recomputing e.g. the hydraulic steady state for unchanged
    /// inputs is the costliest part of a short run).
    fn set_resolved<T: Copy>(
        &mut self,
        variables: &[&'static Variable],
        values: &[T],
        check: impl Fn(&Variable, T) -> Result<(), String>,
        apply: impl Fn(&mut Values, &Variable, T) -> bool,
    ) -> fmi2Status {
        let set_phase = match self.phase {
            Phase::Instantiated => SetPhase::Instantiated,
            Phase::InitializationMode => SetPhase::Initialization,
            _ => SetPhase::Simulation,
        };
        for (v, &x) in variables.iter().zip(values) {
            if let Some(why) = set_refusal(v, set_phase) {
                return self.fail(&format!("cannot set {why} (instance is in {})", self.phase.name()));
            }
            if let Err(why) = check(v, x) {
                return self.fail(&why);
            }
        }
        let mut changed = false;
        for (v, &x) in variables.iter().zip(values) {
            changed |= apply(&mut self.values, v, x);
        }
        if changed {
            match self.phase {
                Phase::InitializationMode => self.needs_initialize = true,
                Phase::StepComplete => self.needs_update = true,
                _ => {}
            }
        }
        OK
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            values: self.values.clone(),
            phase: self.resume_phase(),
            experiment: self.experiment,
            time: self.time,
            last_step_size: self.last_step_size,
            needs_initialize: self.needs_initialize,
            needs_update: self.needs_update,
        }
    }

    /// The rollback copy of fmi2DoStep: model and values as they are now. `clone_from` into the
    /// existing copy reuses its heap buffers (the models' Clone impls keep them,
    /// crate::clone_reuse), so that a step does not allocate.
    fn refresh_step_backup(&mut self) {
        match &mut self.step_backup {
            Some((model, values)) => {
                model.clone_from(&self.model);
                restore_values(values, &self.values);
            }
            None => self.step_backup = Some((self.model.clone(), self.values.clone())),
        }
    }

    fn restore_step_backup(&mut self) {
        if let Some((model, values)) = &self.step_backup {
            if self.step_running {
                self.model.clone_from(model);
                restore_values(&mut self.values, values);
            }
        }
        self.step_running = false;
    }

    fn check_snapshot_shape(&self, snapshot: &Snapshot<M>) -> Result<(), String> {
        let d = self.description;
        let v = &snapshot.values;
        if v.real.len() != d.n_real
            || v.integer.len() != d.n_integer
            || v.boolean.len() != d.n_boolean
            || v.string.len() != d.n_string
        {
            return Err(format!(
                "serialized FMU state has {}/{}/{}/{} Real/Integer/Boolean/String values; the model has {}/{}/{}/{}",
                v.real.len(),
                v.integer.len(),
                v.boolean.len(),
                v.string.len(),
                d.n_real,
                d.n_integer,
                d.n_boolean,
                d.n_string
            ));
        }
        if !matches!(
            snapshot.phase,
            Phase::Instantiated | Phase::InitializationMode | Phase::StepComplete | Phase::Terminated
        ) {
            return Err(format!(
                "serialized FMU state has the phase {}, which a state cannot be in",
                snapshot.phase.name()
            ));
        }
        state::check_snapshot(d, snapshot)?;
        snapshot.model.check_state(snapshot.time).map_err(|e| format!("serialized FMU state is inconsistent: {e}"))
    }

    fn status_kind_name(kind: fmi2_ffi::fmi2StatusKind) -> Option<&'static str> {
        match kind {
            fmi2_ffi::fmi2DoStepStatus => Some("fmi2DoStepStatus"),
            fmi2_ffi::fmi2PendingStatus => Some("fmi2PendingStatus"),
            fmi2_ffi::fmi2LastSuccessfulTime => Some("fmi2LastSuccessfulTime"),
            fmi2_ffi::fmi2Terminated => Some("fmi2Terminated"),
            _ => None,
        }
    }

    /// A status the function cannot give: fmi2Error for a kind that does not exist,
    /// fmi2Discard (the standard's answer) for one this function or FMU does not provide.
    fn status_unavailable(&mut self, kind: fmi2_ffi::fmi2StatusKind, why: &str) -> fmi2Status {
        match Self::status_kind_name(kind) {
            None => self.fail(&format!("{kind} is not an fmi2StatusKind")),
            Some(name) => {
                let message = format!("{}: {name} is not available: {why}", self.function.name());
                self.logger.discard(&message);
                DISCARD
            }
        }
    }
}

fn restore_values(target: &mut Values, source: &Values) {
    target.real.clone_from(&source.real);
    target.integer.clone_from(&source.integer);
    target.boolean.clone_from(&source.boolean);
    target.string.clone_from(&source.string);
}

fn check_real(v: &Variable, x: f64) -> Result<(), String> {
    checks::within_bounds(v.name, x, v.min, v.max)
}

fn check_integer(v: &Variable, x: i32) -> Result<(), String> {
    if !v.enumeration_values.is_empty() && !v.enumeration_values.contains(&x) {
        let items: Vec<String> = v.enumeration_values.iter().map(|i| i.to_string()).collect();
        return Err(format!("{} = {x} is not an item of its enumeration (items: {})", v.name, items.join(", ")));
    }
    checks::within_bounds(v.name, f64::from(x), v.min, v.max)
}

impl<M: Model> Instance<M> {
    /// A new FMU state box for `snapshot`, or `existing` (one of ours, checked) overwritten with
    /// it in place, as fmi2GetFMUstate / fmi2DeSerializeFMUstate do when *FMUstate is non-NULL.
    fn store_snapshot(
        &mut self,
        existing: Option<&mut StateBox>,
        snapshot: Snapshot<M>,
    ) -> Result<Option<Box<StateBox>>, fmi2Status> {
        match existing {
            None => Ok(Some(StateBox::new(self.description.guid, snapshot))),
            Some(state) => {
                if !self.check_state(state) {
                    return Err(ERROR);
                }
                state.snapshot = Box::new(snapshot);
                state.serialized = None;
                Ok(None)
            }
        }
    }
}
