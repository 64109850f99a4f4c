//! Test models for the generic layer.
//!
//! `TestModel` implements `Model` over the real Powertrain interface with trivial dynamics:
//! * engine_speed integrates `100 · throttle - 0.5 · engine_speed + sin(engine_speed)` (explicit
//!   Euler, so rounding would show any non-bit-identical restore), starting from
//!   `10 · initial_vehicle_speed`;
//! * engine_torque = 2 · throttle (direct feedthrough, via `update_outputs`);
//! * solver_steps counts steps, clutch1_locked = engine_speed > 50, engaged_gear = initial_gear;
//! * calculated parameters from the clutch radii and the fixed parameters;
//! * triggers (applied *after* the state was changed, to test the rollback):
//!   road_grade > 0.45 panics, road_grade < -0.45 discards, clutch2_clamp_force > 9e5 fails,
//!   throttle = 1 logs a warning, friction_surfaces = 40 makes `initialize` fail, an instance
//!   name containing "fail-new" makes `new` fail.
//!
//! `MiniModel` has a hand-written description with what the Powertrain XML lacks: a Boolean
//! parameter, a tunable parameter, a constant and a local.

use serde::{Deserialize, Serialize};

use super::description::*;
use super::model::*;
use crate::generated::powertrain::{var, DESCRIPTION};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TestModel {
    engine_speed: f64,
    steps: i32,
    /// The instance's resource folder: no part of an FMU state (`Model::restore_context`).
    #[serde(skip)]
    resources: Option<String>,
}

impl Model for TestModel {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn new(context: &InstanceContext) -> ModelResult<Self> {
        if context.instance_name.contains("fail-new") {
            return Err(ModelError::Error("the test model refuses this instance name".into()));
        }
        Ok(TestModel {
            engine_speed: 0.0,
            steps: 0,
            resources: context.resource_dir.as_ref().map(|p| p.display().to_string()),
        })
    }

    fn restore_context(&mut self, context: &InstanceContext) {
        self.resources = context.resource_dir.as_ref().map(|p| p.display().to_string());
    }

    fn initialize(&mut self, values: &mut Values, _start_time: f64, log: &mut dyn ModelLog) -> ModelResult {
        if values.integer(var::FRICTION_SURFACES) == 40 {
            return Err(ModelError::Error("friction_surfaces = 40 is refused by the test model".into()));
        }
        self.engine_speed = 10.0 * values.real(var::INITIAL_VEHICLE_SPEED);
        self.steps = 0;
        let (ro, ri) = (values.real(var::CLUTCH_OUTER_RADIUS), values.real(var::CLUTCH_INNER_RADIUS));
        values.set_real(var::CLUTCH_EFFECTIVE_RADIUS, 2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri));
        values.set_real(var::EFFECTIVE_TRANSMISSION_INERTIA, values.real(var::TRANSMISSION_INERTIA));
        values.set_real(var::EFFECTIVE_DRIVESHAFT_STIFFNESS, values.real(var::DRIVESHAFT_STIFFNESS));
        values.set_integer(var::ENGAGED_GEAR, values.integer(var::INITIAL_GEAR));
        self.write_outputs(values);
        log.log(
            LogCategory::Events,
            &format!("initialized; resources: {}", self.resources.as_deref().unwrap_or("none")),
        );
        Ok(())
    }

    fn update_outputs(&mut self, values: &mut Values) {
        values.set_real(var::ENGINE_TORQUE, 2.0 * values.real(var::THROTTLE));
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        time: f64,
        step: f64,
        settings: &StepSettings,
        log: &mut dyn ModelLog,
    ) -> ModelResult {
        let throttle = values.real(var::THROTTLE);
        self.engine_speed += step * (100.0 * throttle - 0.5 * self.engine_speed + self.engine_speed.sin());
        self.steps += 1;
        self.write_outputs(values);
        let grade = values.real(var::ROAD_GRADE);
        if grade > 0.45 {
            panic!("test model panic at t = {time}");
        }
        if grade < -0.45 {
            return Err(ModelError::Discard(format!("road_grade {grade} is too steep for the test model")));
        }
        if values.real(var::CLUTCH2_CLAMP_FORCE) > 9e5 {
            return Err(ModelError::Error("clutch2_clamp_force is too high for the test model".into()));
        }
        if throttle == 1.0 {
            log.log(LogCategory::Warning, "full throttle (100%s%n)");
        }
        log.log(
            LogCategory::Events,
            &format!("step {} at t = {time} (tolerance {}): 100% done %n%s", self.steps, settings.tolerance),
        );
        Ok(())
    }
}

impl TestModel {
    fn write_outputs(&self, values: &mut Values) {
        values.set_real(var::ENGINE_SPEED, self.engine_speed);
        values.set_real(var::ENGINE_TORQUE, 2.0 * values.real(var::THROTTLE));
        values.set_integer(var::SOLVER_STEPS, self.steps);
        values.set_boolean(var::CLUTCH1_LOCKED, self.engine_speed > 50.0);
    }
}

// ---- MiniModel -------------------------------------------------------------------------------

pub const MINI_GUID: &str = "{mini-test-model}";

const fn real(
    name: &'static str,
    vr: u32,
    index: usize,
    causality: Causality,
    variability: Variability,
    initial: Initial,
    start: Start,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        var_type: VarType::Real,
        index,
        causality,
        variability,
        initial,
        start,
        min: Some(-10.0),
        max: Some(10.0),
        enumeration_values: &[],
        unit: "1",
        description: "",
    }
}

pub static MINI_VARIABLES: [Variable; 6] = {
    use Causality::*;
    use Variability::*;
    [
        real("u", 1, 0, Input, Continuous, Initial::Exact, Start::Real(1.0)),
        real("k", 2, 1, Parameter, Tunable, Initial::Exact, Start::Real(2.0)),
        real("c", 3, 2, Parameter, Constant, Initial::Exact, Start::Real(3.0)),
        real("y", 4, 3, Output, Continuous, Initial::Calculated, Start::None),
        real("x", 5, 4, Local, Continuous, Initial::Calculated, Start::None),
        Variable {
            name: "flag",
            value_reference: 1,
            var_type: VarType::Boolean,
            index: 0,
            causality: Parameter,
            variability: Fixed,
            initial: Initial::Exact,
            start: Start::Boolean(false),
            min: None,
            max: None,
            enumeration_values: &[],
            unit: "",
            description: "",
        },
    ]
};

pub static MINI_DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "Mini",
    model_identifier: "Mini",
    guid: MINI_GUID,
    capabilities: Capabilities {
        can_handle_variable_communication_step_size: false,
        can_interpolate_inputs: false,
        max_output_derivative_order: 0,
        can_run_asynchronuously: false,
        can_be_instantiated_only_once_per_process: false,
        can_not_use_memory_management_functions: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
    },
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, tolerance: 1e-6, step_size: 0.1 },
    log_categories: &["logStatusError", "logStatusWarning", "logStatusDiscard", "logEvents", "logCalls"],
    variables: &MINI_VARIABLES,
    n_real: 5,
    n_integer: 0,
    n_boolean: 1,
    n_string: 0,
};

/// y = k · u (+ 1 while flag is true), x integrates u.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MiniModel {
    x: f64,
}

impl MiniModel {
    fn outputs(&self, values: &mut Values) {
        values.real[3] = values.real[1] * values.real[0] + if values.boolean[0] { 1.0 } else { 0.0 };
        values.real[4] = self.x;
    }
}

impl Model for MiniModel {
    fn description() -> &'static ModelDescription {
        &MINI_DESCRIPTION
    }
    fn new(_context: &InstanceContext) -> ModelResult<Self> {
        Ok(MiniModel { x: 0.0 })
    }
    fn initialize(&mut self, values: &mut Values, _start_time: f64, _log: &mut dyn ModelLog) -> ModelResult {
        self.outputs(values);
        Ok(())
    }
    fn update_outputs(&mut self, values: &mut Values) {
        self.outputs(values);
    }
    fn do_step(
        &mut self,
        values: &mut Values,
        _time: f64,
        step: f64,
        _settings: &StepSettings,
        _log: &mut dyn ModelLog,
    ) -> ModelResult {
        self.x += step * values.real[0];
        self.outputs(values);
        Ok(())
    }
}
