//! Clutch hydraulics of W2011 §2.4 (docs/MODEL.md §2): one direct-acting VFS pressure-reducing
//! valve feeding one clutch piston. Plain Rust (no FMI types) except [`fmu`], the binding.
//!
//! * [`params`]: parameters with defaults and validation;
//! * [`orifice`]: the orifice law with its C¹ laminar blend and the metering edges;
//! * [`circuit`]: the 11-state (+ coil lag, + inflow volume) hybrid model, its analytic
//!   Jacobian, events, steady-state initializer and the step driver;
//! * [`fmu`]: `ClutchHydraulicsFmu`, the `Model` implementation.

pub mod circuit;
pub mod fmu;
pub mod orifice;
pub mod params;
pub mod scenario;

pub use circuit::{Circuit, Event, Inputs, Mode, Outputs, PistonMode, Simulator, SpoolMode};
pub use params::{InitialState, Params};
