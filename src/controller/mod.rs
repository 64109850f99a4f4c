//! The shift controller of W2011 §3 (docs/MODEL.md §3), in plain Rust: a sampled
//! clutch-to-clutch shift controller for 3rd and 4th.
//!
//! * [`params`]: calibration and the torque → pressure → current map (steady hydraulics).
//! * [`logic`]: the [`Controller`]: phase machine (0 steady → 1 preparation → 2 torque phase →
//!   3 inertia phase → 4 lock-up → 0 in the new gear), clutch commands, engine speed control and
//!   torque balancing.
//! * [`fmu`]: the FMI binding (the only file here that knows about FMI): samples at
//!   t0 + k·sample_period inside fmi2DoStep, zero-order hold between them.
//!
//! Shifts in both directions, any number of times: 3→4 upshifts and 4→3 power-on (kickdown) and
//! coast downshifts (`logic/downshift.rs`); a request during a shift is queued.

pub mod fmu;
pub mod logic;
pub mod params;
pub mod scenario;

pub use logic::{throttle_for_torque, Controller, Inputs, Message, Outputs, Phase};
pub use params::{Actuation, ControllerParams, ShiftType, Strategy, TargetTorqueMode, TorquePhaseMode};
