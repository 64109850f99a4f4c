//! Integrators used inside fmi2DoStep.
//!
//! * [`dopri5`]: explicit Dormand–Prince 5(4) with PI step-size control, 4th-order dense output
//!   and located events. Used by the powertrain, which is not stiff.
//! * [`stiff`]: ROS34PW2, an L-stable Rosenbrock-W method with embedded error estimate, dense
//!   output and located events, for the stiff clutch hydraulics.

pub mod dopri5;
pub mod lu;
pub mod roots;
pub mod stiff;

use serde::{Deserialize, Serialize};

pub use dopri5::{Checkpoint, Dopri5};

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// The end time was reached; the state is at the end time.
    Reached,
    /// Event function `index` crossed zero; the state and `time` are the first instant found
    /// past the crossing (g < 0), within round-off of the root.
    Event { index: usize, time: f64 },
}

/// Counters of an integrator since the start of a simulation (part of the FMU state). Each
/// integrator counts what it does: DOPRI5 evaluates no Jacobian, ROS34PW2 counts no separate
/// event evaluations (its event functions are evaluated with each accepted step).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    pub jacobian_evaluations: u64,
    pub lu_decompositions: u64,
    /// Evaluations of the event functions on their own (in event location).
    pub event_evaluations: u64,
    /// Events located.
    pub events: u64,
}

/// A system of ODEs x' = f(t, x) with event functions g_i(t, x), for [`Dopri5`].
///
/// Events, the convention of both integrators: every event function is written so that it is
/// non-negative while the current discrete mode is valid, and an event is its crossing to a
/// negative value inside a step, located to round-off and reported at the first instant found
/// with g < 0. At the start of an integration DOPRI5 leaves a function that is already below
/// zero unarmed until it is non-negative again (its callers re-check the modes themselves before
/// integrating, so what is left below zero is round-off at a switch, and this hysteresis stops
/// an event re-triggering at the instant it was handled); [`stiff::integrate`] reports it at once
/// (an input that jumped at the communication point made the mode invalid, and the caller applies
/// the event).
pub trait OdeSystem {
    /// Evaluate the right-hand side f(t, x) into `dx`.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// Evaluate every event function at (t, x) into `g`.
    fn events(&self, t: f64, x: &[f64], g: &mut [f64]);
    /// `rhs` and `events` at the same (t, x); a system whose event functions are by-products of
    /// its right-hand side overrides it to evaluate the model once.
    fn rhs_and_events(&self, t: f64, x: &[f64], dx: &mut [f64], g: &mut [f64]) {
        self.rhs(t, x, dx);
        self.events(t, x, g);
    }
}
