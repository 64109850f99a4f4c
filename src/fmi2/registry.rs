//! The models a binary serves, as a list the crate root makes with [`export_models!`]:
//! fmi2Instantiate picks one by the GUID the importer passes. This layer knows no model; the
//! list and the one export that needs it are stamped out at the crate root.

use super::description::ModelDescription;
use super::instance::{FmuInstance, Instance};
use super::logger::Logger;
use super::model::{InstanceContext, Model, Scenario};
use super::state::{edit_state, StateParts};

/// What creating an instance gives: the instance, or the model's message and the logger back.
pub type InstantiateResult = Result<Box<dyn FmuInstance>, (String, Logger)>;

/// `Model::reference_scenario`: the scenario from a probe instance's values (read by name).
pub type ReferenceScenario = fn(&dyn Fn(&str) -> Result<f64, String>) -> Result<Scenario, String>;

/// `state::edit_state::<M>`: a serialized state with its layer-owned parts edited.
pub type EditState = fn(&str, &[u8], &mut dyn FnMut(&mut StateParts)) -> Result<Vec<u8>, String>;

/// One model: its description and how to create an instance of it.
pub struct ModelEntry {
    pub description: fn() -> &'static ModelDescription,
    /// Create an instance (`M::new`); on failure the message and the logger come back.
    pub instantiate: fn(InstanceContext, Logger) -> InstantiateResult,
    /// `Model::reference_scenario`.
    pub reference_scenario: ReferenceScenario,
    /// `Model::discard_step`.
    pub discard_step: fn() -> Option<f64>,
    /// `state::edit_state::<M>` (the state fuzzer's hook).
    pub edit_state: EditState,
}

fn instantiate<M: Model>(context: InstanceContext, logger: Logger) -> InstantiateResult {
    Instance::<M>::new(context, logger).map(|instance| Box::new(instance) as Box<dyn FmuInstance>)
}

/// The registry entry of model `M`.
pub const fn entry<M: Model>() -> ModelEntry {
    ModelEntry {
        description: M::description,
        instantiate: instantiate::<M>,
        reference_scenario: M::reference_scenario,
        discard_step: M::discard_step,
        edit_state: edit_state::<M>,
    }
}

/// The entry of `models` whose GUID is `guid`.
pub fn find<'a>(models: &'a [ModelEntry], guid: &str) -> Option<&'a ModelEntry> {
    models.iter().find(|m| (m.description)().guid == guid)
}

/// Invoked once, at the crate root, with every model type of the binary (each implements
/// [`Model`] over its generated description; an argument may carry `#[cfg(...)]`): defines
/// `MODELS`, the list fmi2Instantiate serves, the exported `fmi2Instantiate` over it, and
/// `FUNCTIONS`, the table of every export. Every other export works on the instance behind
/// `fmi2Component` and needs no list (`exports.rs`).
#[macro_export]
macro_rules! export_models {
    ($($(#[$attribute:meta])* $model:ty),+ $(,)?) => {
        /// Every model of this binary (the arguments of `export_models!`).
        pub static MODELS: &[$crate::fmi2::registry::ModelEntry] =
            &[$($(#[$attribute])* $crate::fmi2::registry::entry::<$model>()),+];

        /// fmi2Instantiate (FMI 2.0 §2.1.5) over [`MODELS`].
        ///
        /// # Safety
        /// The FMI 2.0 standard's contract: the strings are NULL or NUL-terminated, `functions`
        /// is NULL or a valid callback struct.
        #[no_mangle]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: ::fmi2_ffi::fmi2String,
            fmuType: ::fmi2_ffi::fmi2Type,
            fmuGUID: ::fmi2_ffi::fmi2String,
            fmuResourceLocation: ::fmi2_ffi::fmi2String,
            functions: *const ::fmi2_ffi::fmi2CallbackFunctions,
            visible: ::fmi2_ffi::fmi2Boolean,
            loggingOn: ::fmi2_ffi::fmi2Boolean,
        ) -> ::fmi2_ffi::fmi2Component {
            unsafe {
                $crate::fmi2::exports::instantiate_from(
                    MODELS,
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    visible,
                    loggingOn,
                )
            }
        }

        /// Every export of this binary as a table, for an importer linked with it (tests, tools:
        /// the `fmi2-host` crate) instead of one that looks the symbols up.
        pub static FUNCTIONS: ::fmi2_ffi::Functions = $crate::fmi2::exports::functions(fmi2Instantiate);
    };
}
