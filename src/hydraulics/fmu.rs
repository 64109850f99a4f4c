//! FMU binding of one clutch circuit: maps `Values` (generated from
//! modelDescription/ClutchHydraulics.xml) to the plain-Rust circuit and back.

use serde::{Deserialize, Serialize};

use super::circuit::{Circuit, Inputs, Simulator};
use super::params::Params;
use crate::clone_reuse::Shared;
use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, StepSettings,
};
use crate::generated::clutch_hydraulics::DESCRIPTION;

/// The ClutchHydraulics co-simulation model: parameters, hybrid state, step-size hint and solver
/// counters. Everything needed to continue bit-identically is in here (the integrator is
/// one-step and keeps no other history).
#[derive(Debug, Serialize, Deserialize)]
pub struct ClutchHydraulicsFmu {
    /// Parameters and derived constants, fixed after initialization: shared by the FMI layer's
    /// per-step rollback copy instead of copied.
    circuit: Option<Shared<Circuit>>,
    sim: Option<Simulator>,
    /// Inputs of the last step (or of initialization): the outputs are computed with them, so
    /// that no output depends on the current inputs.
    last_inputs: Inputs,
}

// Field-wise `clone_from`: the FMI layer's rollback copy keeps the solver matrices' storage.
crate::clone_reuse::clone_reusing_buffers!(ClutchHydraulicsFmu { circuit, sim, last_inputs });

impl ClutchHydraulicsFmu {
    fn write_outputs(&self, values: &mut Values) {
        let (Some(circuit), Some(sim)) = (&self.circuit, &self.sim) else { return };
        circuit.outputs(&sim.y, &self.last_inputs, &sim.mode, &sim.stats).write_to(values);
    }

    /// The plain-Rust simulator inside (for tests and tools).
    pub fn simulator(&self) -> Option<&Simulator> {
        self.sim.as_ref()
    }

    /// The circuit (parameters) inside, after `initialize`.
    pub fn circuit(&self) -> Option<&Circuit> {
        self.circuit.as_deref()
    }
}

impl Model for ClutchHydraulicsFmu {
    fn reference_scenario(start: &dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String> {
        super::scenario::reference(start)
    }

    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new(_context: &InstanceContext) -> ModelResult<Self> {
        Ok(ClutchHydraulicsFmu {
            circuit: None,
            sim: None,
            last_inputs: Inputs { solenoid_current: 0.0, supply_pressure: 0.0 },
        })
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64, _log: &mut dyn ModelLog) -> ModelResult {
        let params = Params::from_values(values);
        let tolerance = params.solver_tolerance;
        if !(tolerance.is_finite() && (tolerance == 0.0 || (1e-12..=0.1).contains(&tolerance))) {
            return Err(ModelError::Error(format!(
                "solver_tolerance must be 0 (use the experiment's) or in [1e-12, 0.1] (is {tolerance})"
            )));
        }
        let circuit = Circuit::new(params).map_err(ModelError::Error)?;
        circuit.params.calculated().write_to(values);
        let inputs = circuit.clamp_inputs(Inputs::from_values(values));
        let (y, mode) = circuit.initial(&inputs).map_err(|e| ModelError::Error(format!("initial_state: {e}")))?;
        self.sim = Some(Simulator::new(y, mode));
        self.circuit = Some(Shared::new(circuit));
        self.last_inputs = inputs;
        self.write_outputs(values);
        Ok(())
    }

    /// The circuit is what its parameters give (valid parameters, consistent derived
    /// constants); the state, the step-size hint and the last inputs are finite.
    fn check_state(&self, _time: f64) -> Result<(), String> {
        if let Some(circuit) = &self.circuit {
            if Circuit::new(circuit.params)? != **circuit {
                return Err("the circuit's derived constants do not match its parameters".to_owned());
            }
        }
        if let Some(sim) = &self.sim {
            if sim.y.iter().any(|y| !y.is_finite()) || !(sim.h.is_finite() && sim.h >= 0.0) {
                return Err("the hydraulic state or the step-size hint is not finite".to_owned());
            }
        }
        if !(self.last_inputs.solenoid_current.is_finite() && self.last_inputs.supply_pressure.is_finite()) {
            return Err("the inputs of the last step are not finite".to_owned());
        }
        Ok(())
    }

    fn update_outputs(&mut self, _values: &mut Values) {
        // No direct feedthrough: every output is a function of the state and the inputs of
        // the last step, so changed inputs change nothing until the next step.
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult {
        let (Some(circuit), Some(sim)) = (&self.circuit, &mut self.sim) else {
            return Err(ModelError::Error("do_step before initialization".to_owned()));
        };
        // The FMI layer refuses a step that is not finite and > 0 before it gets here.
        let parameter = circuit.params.solver_tolerance;
        let rtol = if parameter > 0.0 { parameter } else { settings.tolerance };
        let rtol = if rtol.is_finite() && rtol > 0.0 {
            rtol.clamp(1e-12, 0.1)
        } else {
            DESCRIPTION.default_experiment.tolerance
        };
        let inputs = circuit.clamp_inputs(Inputs::from_values(values));
        // On failure the FMI layer restores this model and the values from its rollback copy
        // (Model::do_step), so the step is not undone here.
        let result = sim.advance(circuit, &inputs, time, time + step, rtol, &mut |t, event| {
            // formatted only when it is logged: no allocation in a step with logging off
            if log.enabled(LogCategory::Events) {
                log.log(LogCategory::Events, &format!("t = {t:.9} s: {event}"));
            }
        });
        if let Err(message) = result {
            return Err(ModelError::Discard(format!("step [{time}, {}] s: {message}", time + step)));
        }
        self.last_inputs = inputs;
        self.write_outputs(values);
        Ok(())
    }
}
