//! FMI binding of the shift controller: maps `Values` (generated from
//! modelDescription/ShiftController.xml) to [`Controller`] and back, and places the samples
//! t0 + k·sample_period inside fmi2DoStep whatever the communication step.

use serde::{Deserialize, Serialize};

use super::logic::{Controller, Inputs, Message};
use super::params::ControllerParams;
use crate::engine_map::EngineMap;
use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, StepSettings,
};
use crate::generated::shift_controller::DESCRIPTION;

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
    let p = ControllerParams::from_values(values);
    p.validate()?;
    Ok(p)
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
        params.calculated().write_to(values);
        let mut c = Controller::new(params, EngineMap::default_map()).map_err(ModelError::Error)?;
        c.initial_outputs(&Inputs::from_values(values));
        c.outputs().write_to(values);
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
        // The FMI layer refuses a step that is not finite and > 0 before it gets here.
        let ts = c.params().sample_period;
        let eps = 1e-6 * ts;
        let end = time + step;
        let inputs = Inputs::from_values(values);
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
        c.outputs().write_to(values);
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
