//! `FmuInstance for Instance<M>`: what each exported FMI function does to an instance, once
//! exports.rs has checked its pointers and lengths: the call-sequence mask, the values, the
//! model calls and the FMU state.

use super::*;

impl<M: Model> FmuInstance for Instance<M> {
    fn description(&self) -> &'static ModelDescription {
        self.description
    }

    fn phase(&self) -> Phase {
        self.phase
    }

    fn logger(&mut self) -> &mut Logger {
        &mut self.logger
    }

    fn begin(&mut self, function: Function) -> bool {
        self.function = function;
        if function.allowed_in(self.phase) {
            return true;
        }
        let allowed: Vec<&str> = Phase::ALL.iter().filter(|p| function.allowed_in(**p)).map(|p| p.name()).collect();
        let message = format!(
            "{}: illegal call sequence: not allowed in state {} (allowed in: {})",
            function.name(),
            self.phase.name(),
            if allowed.is_empty() { "none".to_owned() } else { allowed.join(", ") }
        );
        self.logger.error(&message);
        false
    }

    fn fail(&mut self, message: &str) -> fmi2Status {
        let message = format!("{}: {message}", self.function.name());
        self.logger.error(&message);
        ERROR
    }

    fn on_panic(&mut self, message: &str) {
        let restored =
            if self.step_running { "; the model and values of the last communication point were restored" } else { "" };
        self.restore_step_backup();
        self.fail(&format!("internal error (panic): {message}; the instance is now in the error state{restored}"));
        self.enter_error();
    }

    fn logs_calls(&self) -> bool {
        self.logger.logs_calls()
    }

    fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> fmi2Status {
        match self.logger.set_debug_logging(logging_on, categories) {
            Ok(()) => OK,
            Err(e) => self.fail(&e),
        }
    }

    fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> fmi2Status {
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(&format!("tolerance {tol} must be a finite number > 0"));
            }
        }
        if !start_time.is_finite() {
            return self.fail(&format!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.fail(&format!("stopTime {stop} must be finite and not before startTime {start_time}"));
            }
        }
        self.experiment = Experiment {
            start_time,
            stop_time,
            tolerance: tolerance.unwrap_or(self.description.default_experiment.tolerance),
            tolerance_defined: tolerance.is_some(),
        };
        self.time = start_time;
        OK
    }

    fn enter_initialization_mode(&mut self) -> fmi2Status {
        self.time = self.experiment.start_time;
        self.needs_initialize = true;
        self.phase = Phase::InitializationMode;
        OK
    }

    fn exit_initialization_mode(&mut self) -> fmi2Status {
        // `initialize` is a function of the values: when nothing changed since the last call
        // (outputs already read in initialization mode), its result is already there.
        if self.needs_initialize {
            if let Err(status) = self.run_initialize() {
                return status;
            }
        }
        self.time = self.experiment.start_time;
        self.needs_update = false;
        self.last_step_size = None;
        self.phase = Phase::StepComplete;
        // Allocate the rollback copy here, so that fmi2DoStep only refreshes it in place.
        self.refresh_step_backup();
        OK
    }

    fn terminate(&mut self) -> fmi2Status {
        self.phase = Phase::Terminated;
        OK
    }

    fn reset(&mut self) -> fmi2Status {
        let model = match M::new(&self.context) {
            Ok(m) => m,
            Err(e) => {
                let status = self.fail(&format!("the model cannot be re-created: {}", e.message()));
                self.enter_error();
                return status;
            }
        };
        self.model = model;
        self.logger.reset_model_warnings();
        self.values = Values::from_start(self.description);
        self.phase = Phase::Instantiated;
        self.phase_before_error = Phase::Instantiated;
        self.experiment = default_experiment(self.description);
        self.time = self.experiment.start_time;
        self.last_step_size = None;
        self.needs_initialize = true;
        self.needs_update = false;
        self.step_backup = None;
        self.step_running = false;
        self.string_out.clear();
        OK
    }

    fn get_real(&mut self, vr: &[u32], values: &mut [f64]) -> fmi2Status {
        self.get(VarType::Real, vr, values, |vals, v| vals.real[v.index])
    }

    fn get_integer(&mut self, vr: &[u32], values: &mut [i32]) -> fmi2Status {
        self.get(VarType::Integer, vr, values, |vals, v| vals.integer[v.index])
    }

    fn get_boolean(&mut self, vr: &[u32], values: &mut [i32]) -> fmi2Status {
        self.get(VarType::Boolean, vr, values, |vals, v| {
            if vals.boolean[v.index] {
                fmi2_ffi::fmi2True
            } else {
                fmi2_ffi::fmi2False
            }
        })
    }

    fn get_string(&mut self, vr: &[u32], values: &mut [*const c_char]) -> fmi2Status {
        let variables = match self.resolve(VarType::String, vr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if let Err(s) = self.prepare_get(&variables) {
            self.resolved = variables;
            return s;
        }
        self.string_out.clear();
        for (slot, v) in values.iter_mut().zip(&variables) {
            let text = c_string(&self.values.string[v.index]);
            *slot = text.as_ptr();
            self.string_out.push(text);
        }
        self.resolved = variables;
        OK
    }

    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> fmi2Status {
        self.set(VarType::Real, vr, values, check_real, |vals, v, x| {
            let old = std::mem::replace(&mut vals.real[v.index], x);
            old.to_bits() != x.to_bits()
        })
    }

    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> fmi2Status {
        self.set(VarType::Integer, vr, values, check_integer, |vals, v, x| {
            std::mem::replace(&mut vals.integer[v.index], x) != x
        })
    }

    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> fmi2Status {
        self.set(
            VarType::Boolean,
            vr,
            values,
            |_, _| Ok(()),
            |vals, v, x| {
                let x = x != fmi2_ffi::fmi2False;
                std::mem::replace(&mut vals.boolean[v.index], x) != x
            },
        )
    }

    fn set_string(&mut self, vr: &[u32], values: &[Option<&CStr>]) -> fmi2Status {
        let check = |v: &Variable, x: Option<&CStr>| match x {
            None => Err(format!("the value for {} is a NULL pointer", v.name)),
            Some(s) if s.to_str().is_err() => Err(format!("the value for {} is not UTF-8", v.name)),
            Some(_) => Ok(()),
        };
        let apply = |vals: &mut Values, v: &Variable, x: Option<&CStr>| {
            let x = x.and_then(|s| s.to_str().ok()).unwrap_or_default();
            let changed = vals.string[v.index] != x;
            if changed {
                vals.string[v.index] = x.to_owned();
            }
            changed
        };
        self.set(VarType::String, vr, values, check, apply)
    }

    fn get_state(&mut self, existing: Option<&mut StateBox>) -> Result<Option<Box<StateBox>>, fmi2Status> {
        let snapshot = self.snapshot();
        self.store_snapshot(existing, snapshot)
    }

    fn check_state(&mut self, state: &StateBox) -> bool {
        if state.guid != self.description.guid {
            self.fail(&format!(
                "the FMU state belongs to the model with GUID {}, not to this {} ({})",
                state.guid, self.description.model_name, self.description.guid
            ));
            return false;
        }
        if !state.snapshot.is::<Snapshot<M>>() {
            self.fail("the FMU state was made by another model type");
            return false;
        }
        true
    }

    fn set_state(&mut self, state: &StateBox) -> fmi2Status {
        if !self.check_state(state) {
            return ERROR;
        }
        let Some(snapshot) = state.snapshot.downcast_ref::<Snapshot<M>>() else {
            return self.fail("the FMU state was made by another model type");
        };
        self.model.clone_from(&snapshot.model);
        self.model.restore_context(&self.context);
        restore_values(&mut self.values, &snapshot.values);
        self.phase = snapshot.phase;
        self.phase_before_error = snapshot.phase;
        self.experiment = snapshot.experiment;
        self.time = snapshot.time;
        self.last_step_size = snapshot.last_step_size;
        self.needs_initialize = snapshot.needs_initialize;
        self.needs_update = snapshot.needs_update;
        self.step_running = false;
        OK
    }

    fn serialized_size(&mut self, state: &mut StateBox) -> Result<usize, fmi2Status> {
        if !self.check_state(state) {
            return Err(ERROR);
        }
        if state.serialized.is_none() {
            let snapshot = state.snapshot.downcast_ref::<Snapshot<M>>().expect("checked");
            match state::serialize(self.description.guid, snapshot) {
                Ok(bytes) => state.serialized = Some(bytes),
                Err(e) => return Err(self.fail(&e)),
            }
        }
        Ok(state.serialized.as_ref().map_or(0, Vec::len))
    }

    fn serialize_state(&mut self, state: &mut StateBox, out: &mut [u8]) -> fmi2Status {
        let size = match self.serialized_size(state) {
            Ok(n) => n,
            Err(s) => return s,
        };
        if out.len() != size {
            return self.fail(&format!(
                "size is {} but the serialized FMU state has {size} bytes (see fmi2SerializedFMUstateSize)",
                out.len()
            ));
        }
        out.copy_from_slice(state.serialized.as_deref().expect("computed"));
        OK
    }

    fn deserialize_state(
        &mut self,
        bytes: &[u8],
        existing: Option<&mut StateBox>,
    ) -> Result<Option<Box<StateBox>>, fmi2Status> {
        let snapshot = match state::deserialize::<M>(self.description.guid, bytes) {
            Ok(s) => s,
            Err(e) => return Err(self.fail(&e)),
        };
        if let Err(e) = self.check_snapshot_shape(&snapshot) {
            return Err(self.fail(&e));
        }
        self.store_snapshot(existing, snapshot)
    }

    fn do_step(&mut self, t: f64, h: f64, _no_set_fmu_state_prior: bool) -> fmi2Status {
        if !t.is_finite() {
            return self.fail(&format!("currentCommunicationPoint {t} is not finite"));
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(&format!("communicationStepSize {h} must be a finite number > 0"));
        }
        let tolerance = time_tolerance(self.time);
        if (t - self.time).abs() > tolerance {
            return self.fail(&format!(
                "currentCommunicationPoint {t} is not the instance time {} (difference {:e} > time tolerance {tolerance:e}): a step starts where the previous one ended",
                self.time,
                t - self.time
            ));
        }
        let end = t + h;
        if let Some(stop) = self.experiment.stop_time {
            if end > stop + time_tolerance(stop) {
                return self
                    .fail(&format!("the step to t + h = {end} goes past the stop time {stop} of fmi2SetupExperiment"));
            }
        }
        if !self.description.capabilities.can_handle_variable_communication_step_size {
            if let Some(h0) = self.last_step_size.filter(|h0| *h0 != h) {
                return self.fail(&format!("communicationStepSize {h} differs from the previous {h0} (canHandleVariableCommunicationStepSize=false)"));
            }
        }
        self.refresh_step_backup();
        self.step_running = true;
        self.phase = Phase::StepInProgress;
        let settings = StepSettings { tolerance: self.experiment.tolerance };
        let result = self.model.do_step(&mut self.values, t, h, &settings, &mut self.logger);
        match result {
            Ok(()) => {
                self.step_running = false;
                self.time = end;
                self.last_step_size = Some(h);
                self.needs_update = false;
                self.phase = Phase::StepComplete;
                OK
            }
            Err(ModelError::Discard(message)) => {
                self.restore_step_backup();
                self.phase = Phase::StepFailed;
                let message = format!("fmi2DoStep: the step from t = {t} to {end} was discarded: {message}; the instance stays at t = {} (roll back with fmi2SetFMUstate)", self.time);
                self.logger.discard(&message);
                DISCARD
            }
            Err(ModelError::Error(message)) => {
                self.restore_step_backup();
                let status = self.fail(&format!("the step from t = {t} to {end} failed: {message}"));
                self.enter_error();
                status
            }
        }
    }

    fn get_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, _value: &mut fmi2Status) -> fmi2Status {
        match kind {
            fmi2_ffi::fmi2DoStepStatus => {
                self.status_unavailable(kind, "fmi2DoStep never runs asynchronously (canRunAsynchronuously=false)")
            }
            _ => self.status_unavailable(kind, "fmi2GetStatus only gives fmi2DoStepStatus"),
        }
    }

    fn get_real_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut f64) -> fmi2Status {
        if kind == fmi2_ffi::fmi2LastSuccessfulTime {
            *value = self.time;
            return OK;
        }
        self.status_unavailable(kind, "fmi2GetRealStatus only gives fmi2LastSuccessfulTime")
    }

    fn get_integer_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, _value: &mut i32) -> fmi2Status {
        self.status_unavailable(kind, "FMI 2.0 defines no Integer status")
    }

    fn get_boolean_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, value: &mut i32) -> fmi2Status {
        if kind == fmi2_ffi::fmi2Terminated {
            // The FMU never asks the master to end the simulation.
            *value = fmi2_ffi::fmi2False;
            return OK;
        }
        self.status_unavailable(kind, "fmi2GetBooleanStatus only gives fmi2Terminated")
    }

    fn get_string_status(&mut self, kind: fmi2_ffi::fmi2StatusKind, _value: &mut *const c_char) -> fmi2Status {
        match kind {
            fmi2_ffi::fmi2PendingStatus => self.status_unavailable(kind, "no asynchronous step is ever pending"),
            _ => self.status_unavailable(kind, "fmi2GetStringStatus only gives fmi2PendingStatus"),
        }
    }
}
