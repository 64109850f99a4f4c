//! The test-only Toy model (cargo feature `toy-model`): a first-order lag
//! y' = (K u − y)/τ over modelDescription-style `tests/toy_model/Toy.xml`. It uses only what any
//! model uses: its generated module (`generated::toy`: enumeration types, `Parameters`,
//! `Inputs`, `Outputs`) and the `Model` trait; src/lib.rs names it once, in `export_models!`.
//!
//! A step holds the input, so the exact solution over [t, t + h] is
//! y(t + h) = K u + (y(t) − K u) e^(−h/τ): the tests compare with it to the last bits.

use serde::{Deserialize, Serialize};

use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, Signal, StepSettings,
};
use crate::generated::toy::{enums::StartMode, Inputs, Outputs, Parameters, DESCRIPTION};

/// The Toy FMU: its parameters and its one state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ToyFmu {
    /// `None` until the first `initialize`.
    parameters: Option<Parameters>,
    output: f64,
}

/// y(t + h) of the lag from y(t) = `output` with the input held at `input`.
pub fn lag_step(output: f64, input: f64, gain: f64, time_constant: f64, step: f64) -> f64 {
    let steady = gain * input;
    steady + (output - steady) * libm::exp(-step / time_constant)
}

impl ToyFmu {
    /// The outputs for the input and the (tunable) gain of `values`.
    fn outputs(&self, values: &Values, tolerance: f64) -> Outputs {
        let steady = Parameters::from_values(values).gain * Inputs::from_values(values).input_signal;
        Outputs { output: self.output, settled: (steady - self.output).abs() <= tolerance }
    }
}

impl Model for ToyFmu {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    /// A unit step of the input at 0.1 s: the output rises to `gain` with time constant τ.
    fn reference_scenario(_start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
        Ok(Scenario {
            stop_time: 2.0,
            signals: vec![Signal { name: "input_signal", points: vec![(0.0, 0.0), (0.1, 1.0)] }],
        })
    }

    fn new(_context: &InstanceContext) -> ModelResult<Self> {
        Ok(ToyFmu { parameters: None, output: 0.0 })
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64, _log: &mut dyn ModelLog) -> ModelResult {
        let parameters = Parameters::from_values(values);
        parameters.check_bounds().map_err(ModelError::Error)?;
        // What the XML cannot express: a band as wide as the step response's amplitude would
        // call the output settled before it moves.
        if parameters.gain != 0.0 && parameters.settle_tolerance >= parameters.gain.abs() {
            return Err(ModelError::Error(format!(
                "settle_tolerance ({}) must be below |gain| ({})",
                parameters.settle_tolerance, parameters.gain
            )));
        }
        self.output = match parameters.start_mode {
            StartMode::Given => parameters.initial_output,
            StartMode::Steady => parameters.gain * Inputs::from_values(values).input_signal,
        };
        self.outputs(values, parameters.settle_tolerance).write_to(values);
        self.parameters = Some(parameters);
        Ok(())
    }

    fn update_outputs(&mut self, _values: &mut Values) {
        // No direct feedthrough: the outputs are the state.
    }

    fn check_state(&self, _time: f64) -> Result<(), String> {
        if let Some(parameters) = &self.parameters {
            parameters.check_bounds()?;
        }
        if !self.output.is_finite() {
            return Err("the output is not finite".to_owned());
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        _settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult {
        let Some(parameters) = &self.parameters else {
            return Err(ModelError::Error("do_step before initialization".to_owned()));
        };
        let (tolerance, was_settled) = (parameters.settle_tolerance, Outputs::from_values(values).settled);
        // gain is tunable: the value of this step, not the one at initialization.
        let gain = Parameters::from_values(values).gain;
        let input = Inputs::from_values(values).input_signal;
        self.output = lag_step(self.output, input, gain, parameters.time_constant, step);
        let outputs = self.outputs(values, tolerance);
        outputs.write_to(values);
        if outputs.settled != was_settled && log.enabled(LogCategory::Events) {
            log.log(LogCategory::Events, &format!("t = {} s: settled = {}", time + step, !was_settled));
        }
        Ok(())
    }
}
