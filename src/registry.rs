//! The models this library serves. fmi2Instantiate picks one by the GUID the importer passes.
//!
//! Adding a model is one line in `MODELS`: `entry::<MyModelFmu>()`, where `MyModelFmu`
//! implements [`Model`] over `crate::generated::<model>::DESCRIPTION`.

use crate::controller::fmu::ShiftControllerFmu;
use crate::fmi2::description::ModelDescription;
use crate::fmi2::instance::{FmuInstance, Instance};
use crate::fmi2::logger::Logger;
use crate::fmi2::model::{InstanceContext, Model};
use crate::hydraulics::fmu::ClutchHydraulicsFmu;
use crate::powertrain::fmu::PowertrainFmu;

/// What creating an instance gives: the instance, or the model's message and the logger back.
pub type InstantiateResult = Result<Box<dyn FmuInstance>, (String, Logger)>;

/// One model: its description and how to create an instance of it.
pub struct ModelEntry {
    pub description: fn() -> &'static ModelDescription,
    /// Create an instance (`M::new`); on failure the message and the logger come back.
    pub instantiate: fn(InstanceContext, Logger) -> InstantiateResult,
}

fn instantiate<M: Model>(context: InstanceContext, logger: Logger) -> InstantiateResult {
    Instance::<M>::new(context, logger).map(|instance| Box::new(instance) as Box<dyn FmuInstance>)
}

/// The registry entry of model `M`.
pub const fn entry<M: Model>() -> ModelEntry {
    ModelEntry { description: M::description, instantiate: instantiate::<M> }
}

/// Every model of this binary.
pub static MODELS: &[ModelEntry] =
    &[entry::<PowertrainFmu>(), entry::<ClutchHydraulicsFmu>(), entry::<ShiftControllerFmu>()];

/// The entry of `models` whose GUID is `guid`.
pub fn find<'a>(models: &'a [ModelEntry], guid: &str) -> Option<&'a ModelEntry> {
    models.iter().find(|m| (m.description)().guid == guid)
}
