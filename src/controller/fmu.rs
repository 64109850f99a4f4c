//! FMI binding of the shift controller: maps `Values` (generated from
//! modelDescription/ShiftController.xml) to [`Controller`] and back, and places the samples
//! t0 + k·sample_period inside fmi2DoStep whatever the communication step.

use serde::{Deserialize, Serialize};

use super::logic::{Controller, Inputs, Message, Outputs};
use super::params::ControllerParams;
use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, StepSettings,
};
use crate::generated::shift_controller::{var, DESCRIPTION};
use crate::powertrain::EngineMap;

/// The ShiftController FMU.
#[derive(Debug, Serialize, Deserialize)]
pub struct ShiftControllerFmu {
    controller: Option<Controller>,
    start_time: f64,
    /// Index of the next sample: it is at start_time + next_sample · sample_period.
    next_sample: u64,
}
crate::clone_reuse::clone_reusing_buffers!(ShiftControllerFmu { controller, start_time, next_sample });

impl ShiftControllerFmu {
    pub fn controller(&self) -> Option<&Controller> {
        self.controller.as_ref()
    }
}

/// Parameters from `values`.
pub fn read_params(values: &Values) -> Result<ControllerParams, String> {
    let p = ControllerParams::from_values(values)?;
    p.validate()?;
    Ok(p)
}

/// Inputs from `values`.
pub fn read_inputs(values: &Values) -> Inputs {
    Inputs {
        accelerator_pedal: values.real(var::ACCELERATOR_PEDAL),
        requested_gear: values.integer(var::REQUESTED_GEAR),
        engine_speed: values.real(var::ENGINE_SPEED),
        drum_speed: values.real(var::DRUM_SPEED),
        transmission_speed: values.real(var::TRANSMISSION_SPEED),
        clutch_pressure: [values.real(var::CLUTCH1_PRESSURE), values.real(var::CLUTCH2_PRESSURE)],
        torque_estimate: [values.real(var::CLUTCH1_TORQUE_ESTIMATE), values.real(var::CLUTCH2_TORQUE_ESTIMATE)],
        engine_torque: values.real(var::ENGINE_TORQUE),
        locked: [values.boolean(var::CLUTCH1_LOCKED), values.boolean(var::CLUTCH2_LOCKED)],
    }
}

/// Write every output into `values`.
pub fn write_outputs(values: &mut Values, o: &Outputs) {
    let reals = [
        (var::CLUTCH1_SOLENOID_CURRENT, o.solenoid_current[0]),
        (var::CLUTCH2_SOLENOID_CURRENT, o.solenoid_current[1]),
        (var::CLUTCH1_FORCE_COMMAND, o.force_command[0]),
        (var::CLUTCH2_FORCE_COMMAND, o.force_command[1]),
        (var::THROTTLE, o.throttle),
        (var::TARGET_CLUTCH_TORQUE, o.target_clutch_torque),
        (var::CLUTCH1_PRESSURE_COMMAND, o.pressure_command[0]),
        (var::CLUTCH2_PRESSURE_COMMAND, o.pressure_command[1]),
        (var::CLUTCH1_TORQUE_COMMAND, o.torque_command[0]),
        (var::CLUTCH2_TORQUE_COMMAND, o.torque_command[1]),
        (var::REQUIRED_TORQUE, o.required_torque),
        (var::SAMPLED_OFFGOING_TORQUE, o.sampled_offgoing_torque),
        (var::ONCOMING_SLIP_SPEED, o.oncoming_slip_speed),
        (var::ENGINE_SPEED_REFERENCE, o.engine_speed_reference),
        (var::ENGINE_TORQUE_DEMAND, o.engine_torque_demand),
        (var::SHIFT_COMMAND_TIME, o.shift_command_time),
        (var::TORQUE_PHASE_START_TIME, o.torque_phase_start_time),
        (var::INERTIA_PHASE_START_TIME, o.inertia_phase_start_time),
        (var::LOCKUP_START_TIME, o.lockup_start_time),
        (var::SHIFT_DURATION, o.shift_duration),
    ];
    for (v, x) in reals {
        values.set_real(v, x);
    }
    values.set_integer(var::SHIFT_PHASE, o.phase as i32);
    values.set_integer(var::CURRENT_GEAR, o.current_gear);
    values.set_integer(var::SHIFT_COUNT, o.shift_count);
    values.set_integer(var::WARNING_COUNT, o.warning_count);
    values.set_integer(var::SHIFT_TYPE, o.shift_type.item());
    values.set_integer(var::TARGET_GEAR, o.target_gear);
    values.set_integer(var::QUEUED_GEAR, o.queued_gear);
    values.set_boolean(var::TORQUE_BALANCING_ACTIVE, o.torque_balancing_active);
}

/// The controller's messages into the FMU's log, formatted only when they will be delivered
/// (a `String` is a heap allocation inside fmi2DoStep).
fn forward(log: &mut dyn ModelLog) -> impl FnMut(Message<'_>) + '_ {
    move |m| {
        let (category, text) = match m {
            Message::Event(text) => (LogCategory::Events, text),
            Message::Warning(text) => (LogCategory::Warning, text),
        };
        if log.enabled(category) {
            log.log(category, &text.to_string());
        }
    }
}

impl Model for ShiftControllerFmu {
    fn reference_scenario(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
        super::scenario::reference(start)
    }

    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new(_context: &InstanceContext) -> ModelResult<Self> {
        Ok(ShiftControllerFmu { controller: None, start_time: 0.0, next_sample: 0 })
    }

    fn initialize(&mut self, values: &mut Values, start_time: f64, _log: &mut dyn ModelLog) -> ModelResult {
        let params = read_params(values).map_err(ModelError::Error)?;
        values.set_real(var::CLUTCH_EFFECTIVE_RADIUS, params.effective_radius());
        values.set_real(var::KISS_POINT_PRESSURE, params.kiss_point_pressure());
        values.set_real(var::KISS_POINT_CURRENT, params.current_for_pressure(params.kiss_point_pressure()));
        values.set_real(var::IDEAL_LOCK_FORCE, params.ideal_lock_force());
        values.set_real(var::TORQUE_PER_PRESSURE, params.torque_per_pressure());
        let mut c = Controller::new(params, EngineMap::default_map()).map_err(ModelError::Error)?;
        c.initial_outputs(&read_inputs(values));
        write_outputs(values, c.outputs());
        self.controller = Some(c);
        self.start_time = start_time;
        self.next_sample = 0;
        Ok(())
    }

    /// Besides the controller itself, the sample clock: the next sample lies within one sample
    /// period of the state's time (else do_step would loop over a huge or endless backlog).
    fn check_state(&self, time: f64) -> Result<(), String> {
        let Some(c) = &self.controller else { return Ok(()) };
        c.check()?;
        let ts = c.params().sample_period;
        let next = self.start_time + self.next_sample as f64 * ts;
        if !(self.start_time.is_finite() && (next - time).abs() <= ts * (1.0 + 1e-6)) {
            return Err(format!(
                "the next controller sample at {next} s is not within one sample period of t = {time} s"
            ));
        }
        Ok(())
    }

    fn update_outputs(&mut self, _values: &mut Values) {
        // Outputs are held between samples; none depends directly on an input.
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        _settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult {
        let c = self.controller.as_mut().ok_or_else(|| ModelError::Error("do_step before initialization".into()))?;
        if !(step.is_finite() && step > 0.0) {
            return Err(ModelError::Discard(format!("communication step {step} s must be finite and > 0")));
        }
        let ts = c.params().sample_period;
        let eps = 1e-6 * ts;
        let end = time + step;
        let inputs = read_inputs(values);
        let mut sink = forward(log);
        // Every sample in [time, time + step): the inputs are those set for this step (held by
        // the master over it); a sample at time + step belongs to the next step.
        loop {
            let ts_k = self.start_time + self.next_sample as f64 * ts;
            if ts_k >= end - eps {
                break;
            }
            c.sample(ts_k, &inputs, &mut sink);
            self.next_sample += 1;
        }
        write_outputs(values, c.outputs());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::model::NoLog;

    /// Regression (found by tests/conformance_fuzz.rs): a decoded state whose sample clock is NaN
    /// or far from the state's time made do_step loop without end; check_state refuses it.
    #[test]
    fn check_state_refuses_a_broken_sample_clock() {
        let mut values = Values::from_start(&DESCRIPTION);
        let mut m =
            ShiftControllerFmu::new(&InstanceContext { instance_name: "t".into(), resource_dir: None }).unwrap();
        m.initialize(&mut values, 0.0, &mut NoLog).unwrap();
        m.do_step(&mut values, 0.0, 0.01, &StepSettings { tolerance: 1e-7 }, &mut NoLog).unwrap();
        assert_eq!(m.check_state(0.01), Ok(()));
        let mut nan = m.clone();
        nan.start_time = f64::NAN;
        assert!(nan.check_state(0.01).unwrap_err().contains("next controller sample"));
        let mut behind = m.clone();
        behind.next_sample = 0;
        assert!(behind.check_state(0.01).is_err(), "10 samples behind");
        assert!(m.check_state(1e6).is_err(), "a time far from the clock");
    }
}
