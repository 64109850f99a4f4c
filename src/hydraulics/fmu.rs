//! FMU binding of one clutch circuit: maps `Values` (generated from
//! modelDescription/ClutchHydraulics.xml) to the plain-Rust circuit and back.

use serde::{Deserialize, Serialize};

use super::circuit::{Circuit, Inputs, PistonMode, Simulator, SpoolMode};
use super::params::Params;
use crate::clone_reuse::Shared;
use crate::fmi2::description::{ModelDescription, Values};
use crate::fmi2::model::{
    InstanceContext, LogCategory, Model, ModelError, ModelLog, ModelResult, Scenario, StepSettings,
};
use crate::generated::clutch_hydraulics::{var, DESCRIPTION};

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

fn read_inputs(values: &Values) -> Inputs {
    Inputs { current: values.real(var::SOLENOID_CURRENT), supply_pressure: values.real(var::SUPPLY_PRESSURE) }
}

fn saturate(n: u64) -> i32 {
    n.min(i32::MAX as u64) as i32
}

impl ClutchHydraulicsFmu {
    fn write_outputs(&self, values: &mut Values) {
        let (Some(circuit), Some(sim)) = (&self.circuit, &self.sim) else { return };
        let o = circuit.outputs(&sim.y, &self.last_inputs, &sim.mode);
        let mut set = |v, x| values.set_real(v, x);
        set(var::CLUTCH_PRESSURE, o.clutch_pressure);
        set(var::CONTROL_PRESSURE, o.control_pressure);
        set(var::PISTON_POSITION, o.piston_position);
        set(var::SPOOL_POSITION, o.spool_position);
        set(var::CLAMP_FORCE, o.clamp_force);
        set(var::FLOW_TO_CLUTCH, o.flow_to_clutch);
        set(var::SUPPLY_GALLERY_PRESSURE, o.supply_gallery_pressure);
        set(var::EXHAUST_GALLERY_PRESSURE, o.exhaust_gallery_pressure);
        set(var::FEEDBACK1_PRESSURE, o.feedback1_pressure);
        set(var::FEEDBACK2_PRESSURE, o.feedback2_pressure);
        set(var::OUTLET_PRESSURE, o.outlet_pressure);
        set(var::SPOOL_VELOCITY, o.spool_velocity);
        set(var::PISTON_VELOCITY, o.piston_velocity);
        set(var::COIL_CURRENT, o.coil_current);
        set(var::SOLENOID_FORCE, o.solenoid_force);
        set(var::SUPPLY_FLOW, o.supply_flow);
        set(var::CLUTCH_INFLOW_VOLUME, o.clutch_inflow_volume);
        values.set_boolean(var::PISTON_CONTACT, sim.mode.contact);
        values.set_boolean(var::PISTON_AT_STOP, sim.mode.piston == PistonMode::AtStop);
        values.set_integer(
            var::SPOOL_AT_STOP,
            match sim.mode.spool {
                SpoolMode::Free => 0,
                SpoolMode::AtSupplyStop => 1,
                SpoolMode::AtExhaustStop => -1,
            },
        );
        let s = &sim.stats;
        values.set_integer(var::SOLVER_STEPS, saturate(s.steps));
        values.set_integer(var::SOLVER_REJECTED_STEPS, saturate(s.rejected_steps));
        values.set_integer(var::SOLVER_RHS_EVALUATIONS, saturate(s.rhs_evaluations));
        values.set_integer(var::SOLVER_JACOBIAN_EVALUATIONS, saturate(s.jacobian_evaluations));
        values.set_integer(var::SOLVER_EVENTS, saturate(s.events));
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
        Ok(ClutchHydraulicsFmu { circuit: None, sim: None, last_inputs: Inputs { current: 0.0, supply_pressure: 0.0 } })
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64, _log: &mut dyn ModelLog) -> ModelResult {
        let params = Params::from_values(values).map_err(ModelError::Error)?;
        let tolerance = values.real(var::SOLVER_TOLERANCE);
        if !(tolerance.is_finite() && (tolerance == 0.0 || (1e-12..=0.1).contains(&tolerance))) {
            return Err(ModelError::Error(format!(
                "solver_tolerance must be 0 (use the experiment's) or in [1e-12, 0.1] (is {tolerance})"
            )));
        }
        let circuit = Circuit::new(params).map_err(ModelError::Error)?;
        values.set_real(var::CLOSING_FEEDBACK_AREA, circuit.params.closing_feedback_area());
        values.set_real(var::OPENING_FEEDBACK_AREA, circuit.params.opening_feedback_area());
        values.set_real(var::KISS_POINT_PRESSURE, circuit.params.kiss_point_pressure());
        values.set_real(
            var::KISS_POINT_CURRENT,
            circuit.params.current_for_pressure(circuit.params.kiss_point_pressure()),
        );
        values.set_real(var::PRESSURE_PER_CURRENT, circuit.params.pressure_per_current());
        let inputs = circuit.clamp_inputs(read_inputs(values));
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
            if Circuit::new(circuit.params.clone())? != **circuit {
                return Err("the circuit's derived constants do not match its parameters".to_owned());
            }
        }
        if let Some(sim) = &self.sim {
            if sim.y.iter().any(|y| !y.is_finite()) || !(sim.h.is_finite() && sim.h >= 0.0) {
                return Err("the hydraulic state or the step-size hint is not finite".to_owned());
            }
        }
        if !(self.last_inputs.current.is_finite() && self.last_inputs.supply_pressure.is_finite()) {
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
        if !(step.is_finite() && step > 0.0) {
            return Err(ModelError::Discard(format!("communication step {step} s must be finite and > 0")));
        }
        let parameter = values.real(var::SOLVER_TOLERANCE);
        let rtol = if parameter > 0.0 { parameter } else { settings.tolerance };
        let rtol = if rtol.is_finite() && rtol > 0.0 {
            rtol.clamp(1e-12, 0.1)
        } else {
            DESCRIPTION.default_experiment.tolerance
        };
        let inputs = circuit.clamp_inputs(read_inputs(values));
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
