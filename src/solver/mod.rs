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

pub use dopri5::{Checkpoint, Dopri5, Outcome, SolverStats};

/// A system of ODEs x' = f(t, x) with event functions g_i(t, x).
///
/// An event i happens when g_i goes from >= 0 to < 0 inside a step. Every event function is
/// written so that it is non-negative while the current discrete mode is valid; a function
/// that starts a step at or below zero (just after a switch) is not armed until it is
/// non-negative again, which is the hysteresis that stops an event re-triggering at the
/// instant it was handled.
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
