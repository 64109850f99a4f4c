//! The DCT powertrain of W2011 §2.1–2.3 (docs/MODEL.md §1), in plain Rust.
//!
//! * [`params`]: parameters, presets, validation.
//! * [`dynamics`]: road load, clutch friction, the open and locked equations of motion.
//! * [`system`]: the [`Powertrain`] hybrid model: stick–slip state machine, steady start,
//!   stepping with located events, outputs.
//! * [`modes`]: free-vibration analysis (docs/MODEL.md §1.9).
//! * [`fmu`]: the FMI binding (the only file here that knows about FMI).

pub mod dynamics;
pub mod fmu;
pub mod modes;
pub mod params;
pub mod scenario;
pub mod system;

pub use dynamics::{ClutchMode, Inputs, SlipDir};
pub use params::{ParameterPreset, PowertrainParams};
pub use system::{ClutchEvent, ClutchEventKind, Outputs, Powertrain, StepReport};
