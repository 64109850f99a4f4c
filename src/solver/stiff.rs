//! A compact L-stable, error-controlled Rosenbrock-W integrator (ROS34PW2) with event location,
//! for small stiff systems (the clutch hydraulics: 13 states, eigenvalues from −10⁷ to −50 s⁻¹).
//!
//! Why not diffsol (0.19, the first choice of the issue)? Its BDF/SDIRK solvers borrow the
//! problem (`Bdf<'a, ..>` holds `&'a OdeSolverProblem`), so a solver cannot live inside an FMU
//! struct that must be `Clone + Serialize`; their state (`BdfState`: Nordsieck history, order,
//! step) has only crate-private fields and no serde support, so fmi2SerializeFMUstate could not
//! capture it and a restart from (t, y, h) would drop BDF to order 1 at every communication
//! point; and a hybrid RHS (spool/piston stuck or free) would mean rebuilding the closure-based
//! problem, with heap allocation, at every mode change. A one-step Rosenbrock method needs no
//! history: (t, y, h) *is* its whole state, restarts are exact and cheap, and with nalgebra's
//! fixed-size matrices the step loop does not allocate.
//!
//! Method: ROS34PW2 of Rang & Angermann (BIT 45, 2005): 4 stages, order 3 with an embedded
//! order-2 solution, L-stable and stiffly accurate, a W-method (order kept with an approximate
//! Jacobian). Form (autonomous; inputs are constant over a call):
//!   (I − hγJ) k_i = h f(y + Σ_{j<i} α_ij k_j) + hJ Σ_{j<i} γ_ij k_j,   y₁ = y + Σ b_i k_i,
//! error estimate Σ (b_i − b̂_i) k_i in a weighted RMS norm, computed in the variables u_i (below,
//! no Jacobian–vector product per stage). Standard controller h_new = h·clamp(0.9·err^(−1/3),
//! 0.2, 5), with no increase on the step after a rejection (Hairer–Nørsett–Wanner I, II.4); when
//! the controller would enlarge h by less than 20 % the step is kept, and with it the Jacobian
//! and the LU factorisation of the previous step (as RADAU5 does, Hairer–Wanner II, IV.8; a
//! W-method keeps its order with the outdated Jacobian, the error control checks the rest; a step
//! rejected with an outdated Jacobian re-evaluates it). This halves the cost of the
//! oscillation-resolving steps of the clutch hydraulics (docs/PERFORMANCE.md §3). Across calls
//! (communication points) the Jacobian and the factorisation travel in a [`Kept`]: the last step
//! of a call hands them to the next call's first step when its error estimate was below 1 % of
//! the tolerance (a quiet step: [`HAND_OVER_ERROR`]; the communication step clips every step of
//! a quiet phase, so the within-call rule above never applies there), a step rejected with them
//! re-evaluates the Jacobian as above, and the caller clears them when the system changes (mode,
//! an input the Jacobian depends on). A factorisation made for a step within 1e-9 (relative) of the one taken is used as it
//! is: (I/(h'γ) − J) = (I/(hγ) − J') with J' = J + (1/(hγ) − 1/(h'γ))·I, the same approximate
//! Jacobian in every stage, which is all a W-method needs (the rounding of t_end − t makes the
//! communication step differ in its last bits from call to call). Dense output: cubic Hermite
//! from (y₀, f₀, y₁, f₁), where f₁ is reused as the next step's f₀ (first-same-as-last), used to
//! locate events.
//!
//! Linear algebra ([`super::lu`]): a system that declares the sparsity pattern of its Jacobian
//! with an elimination order ([`StiffSystem::structure`], a `static` analysed at compile time)
//! gets a static-order sparse factorisation of I/(hγ) − J, built directly from the Jacobian in
//! the factor's storage, with an a-posteriori growth check and the dense partial-pivoting LU as
//! the fallback; the triangular solves touch the structural non-zeros only. Because the
//! structure's operation lists are constants where this function is compiled, the loops over
//! them (mostly) unroll into straight-line code; the factor's storage is reused in place. The
//! clutch hydraulics (callgrind): one solve ≈ 145 instructions instead of ≈ 565, one
//! factorisation with its check ≈ 1 600 instead of ≈ 4 770. Results change by round-off only.
//! The step loop writes the stages, y₁ and the error estimate in place (no temporaries, y₁ and
//! the error norm in one pass, slices instead of nalgebra's generic element iterators). f(y) is
//! evaluated anew at the start of every call: handing the previous call's f₁ over (bitwise-same
//! y, inputs and mode, kept in the FMU state) was measured to save only ≈ 70 of ≈ 9 200
//! instructions per steady hydraulics step and was not kept.
//!
//! Events: the system returns event functions g_k(y), non-negative while the mode is valid,
//! whose *fall below 0* is an event (the convention of both integrators, `solver::OdeSystem`; the
//! system makes them mode dependent, e.g. x_max − x while free, the pressing force while stuck).
//! After each accepted step every g_k is checked; the earliest root on the Hermite interpolant is
//! located by the Illinois method and the integration stops there, returning the state just past
//! the root, so that the caller can switch modes and call again. Only sign changes between step
//! end points are seen (an event function that rises and falls inside one step is missed; the
//! error control keeps steps short where the solution moves fast).

use nalgebra::{SMatrix, SVector};

pub use super::lu::{Factor, Lu, Structure};

mod step;
mod stepper;
mod tableau;
#[cfg(test)]
mod tests;

use super::{Outcome, SolverStats};
use stepper::{Problem, Reuse, Stepper};
use tableau::GAMMA;

/// A stiff system for [`integrate`].
pub trait StiffSystem<const N: usize, const M: usize> {
    /// dy/dt = f(y).
    fn rhs(&self, y: &SVector<f64, N>, f: &mut SVector<f64, N>);
    /// ∂f/∂y (an approximation is allowed: ROS34PW2 is a W-method).
    fn jacobian(&self, y: &SVector<f64, N>, jac: &mut SMatrix<f64, N, N>);
    /// Event functions, non-negative while the mode is valid: an event is a crossing below 0
    /// (the convention of [`OdeSystem`](super::OdeSystem); one already below 0 at the start of
    /// [`integrate`] is reported at once).
    fn events(&self, y: &SVector<f64, N>, g: &mut SVector<f64, M>);
    /// Nominal magnitude of every state: absolute tolerance = rtol · nominal.
    fn nominal(&self) -> SVector<f64, N>;
    /// Projection applied after every accepted step (e.g. inequality clamps); default none.
    fn project(&self, _y: &mut SVector<f64, N>) {}
    /// Sparsity pattern of ∂f/∂y (a superset over every mode) with an elimination order, for the
    /// sparse factorisation of the iteration matrix ([`Factor`]); default none (dense LU).
    fn structure(&self) -> Option<&'static Structure<N>> {
        None
    }
}

/// The Jacobian and the factorised iteration matrix carried from one [`integrate`] call to the
/// next (see the module documentation for when they are carried and why that is sound).
///
/// What a `Kept` *is* (for `clone`, `==` and serialization) is its origin: the state the
/// Jacobian was evaluated at and the step the factorisation was made for. The matrices are
/// derived from it, deterministically, so a copy does not hold them: a clone (the FMI layer's
/// per-step rollback copy, an FMU state) copies 14 numbers, and the copy rebuilds the matrices
/// from the origin, bit-identically, when it is first integrated (not counted in the
/// statistics: nothing new is evaluated). The origin identifies the matrices only together with
/// the system that made them: the caller must [`clear`](Kept::clear) it whenever the system
/// changes (another mode, an input the Jacobian depends on).
pub struct Kept<const N: usize> {
    origin: Option<Origin<N>>,
    /// `storage` holds the matrices of `origin`.
    built: bool,
    /// Boxed so that a copy, which never needs it until it is integrated, costs no copy of it.
    storage: Option<Box<Matrices<N>>>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Origin<const N: usize> {
    /// Where the Jacobian was evaluated.
    y: SVector<f64, N>,
    /// The step the iteration matrix I/(hγ) − J was factorised for.
    h: f64,
}

struct Matrices<const N: usize> {
    jac: SMatrix<f64, N, N>,
    lu: Factor<N>,
}

impl<const N: usize> Matrices<N> {
    fn boxed() -> Box<Self> {
        Box::new(Matrices { jac: SMatrix::zeros(), lu: Factor::default() })
    }
}

impl<const N: usize> Kept<N> {
    /// Nothing kept, with the matrices' storage allocated (so that integrating does not allocate).
    pub fn new() -> Self {
        Kept { origin: None, built: false, storage: Some(Matrices::boxed()) }
    }

    /// Forget the matrices (the system changed).
    pub fn clear(&mut self) {
        self.origin = None;
    }

    /// (state of the Jacobian, step of the factorisation), if anything is kept.
    pub fn origin(&self) -> Option<(SVector<f64, N>, f64)> {
        self.origin.map(|o| (o.y, o.h))
    }

    /// A `Kept` with this origin (its matrices are rebuilt when it is first integrated).
    pub fn from_origin(origin: Option<(SVector<f64, N>, f64)>) -> Self {
        Kept { origin: origin.map(|(y, h)| Origin { y, h }), built: false, storage: None }
    }
}

impl<const N: usize> Default for Kept<N> {
    fn default() -> Self {
        Kept::new()
    }
}

impl<const N: usize> Clone for Kept<N> {
    fn clone(&self) -> Self {
        Kept::from_origin(self.origin())
    }
    /// Keeps this one's storage (no allocation); its content is rebuilt when first integrated.
    fn clone_from(&mut self, source: &Self) {
        self.origin = source.origin;
        self.built = false;
    }
}

impl<const N: usize> PartialEq for Kept<N> {
    fn eq(&self, other: &Self) -> bool {
        self.origin == other.origin
    }
}

impl<const N: usize> std::fmt::Debug for Kept<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Kept").field("origin", &self.origin).finish_non_exhaustive()
    }
}

/// The error norm below which a step hands its Jacobian and factorisation to the next call: 1 %
/// of the tolerance, where the controller would more than quadruple the step (0.9·0.01^(−1/3) =
/// 4.2), i.e. the solution is quiet on the scale of the step. Measured on the `balanced` case
/// (docs/PERFORMANCE.md §4d): handing over after every step the controller would not shrink
/// (error ≤ 0.73) raised the global error of the clutch pressure 8× (stale Jacobians through the
/// fill, where the state moves fast); at 1 % the global error of every output equals that with
/// a fresh Jacobian at every communication point, with 1/10–1/18 of the Jacobian evaluations.
const HAND_OVER_ERROR: f64 = 0.01;

/// A factorisation made for step `made_for` serves step `h` (module documentation).
#[inline]
fn serves(made_for: f64, h: f64) -> bool {
    (h - made_for).abs() <= 1e-9 * made_for
}

/// Settings of one [`integrate`] call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Relative tolerance (absolute tolerance = rtol · nominal).
    pub rtol: f64,
    /// Largest internal step.
    pub h_max: f64,
    /// Step below which the integration gives up.
    pub h_min: f64,
    /// Attempted steps per call before giving up.
    pub max_steps: u64,
}

impl Settings {
    pub fn new(rtol: f64) -> Self {
        Settings { rtol, h_max: 1e-2, h_min: 1e-14, max_steps: 1_000_000 }
    }
}

/// Why an [`integrate`] call failed.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverError {
    StepTooSmall { time: f64, h: f64 },
    TooManySteps { time: f64 },
    NonFinite { time: f64 },
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::StepTooSmall { time, h } => {
                write!(f, "step size {h:e} s fell below the minimum at t = {time} s")
            }
            SolverError::TooManySteps { time } => write!(f, "too many internal steps at t = {time} s"),
            SolverError::NonFinite { time } => write!(f, "the state became non-finite at t = {time} s"),
        }
    }
}

/// Integrate `y` from `*t` towards `t_end`, stopping early at the first event.
///
/// `h` is the step-size hint on entry (≤ 0: choose one) and the proposed next step on exit (the
/// unclipped one, so that a hint carried across communication points does not shrink to the
/// communication step). `kept`: the Jacobian and factorisation handed over by the previous call
/// (used in the first step), and on exit those handed to the next (cleared on an event or an
/// error). Deterministic: the result depends only on (system, t, y, h, t_end, settings, the
/// origin of `kept`).
#[allow(clippy::too_many_arguments)]
pub fn integrate<S, const N: usize, const M: usize>(
    system: &S,
    t: &mut f64,
    y: &mut SVector<f64, N>,
    t_end: f64,
    h: &mut f64,
    settings: &Settings,
    stats: &mut SolverStats,
    kept: &mut Kept<N>,
) -> Result<Outcome, SolverError>
where
    S: StiffSystem<N, M>,
{
    let structure = system.structure();
    let Kept { origin, built, storage } = kept;
    let Matrices { jac, lu } = &mut **storage.get_or_insert_with(Matrices::boxed);
    // What the previous call handed over; a copy rebuilds it from its origin (bit-identically).
    let carried = match origin.take() {
        Some(o) if !*built => {
            system.jacobian(&o.y, jac);
            lu.refactor(1.0 / (o.h * GAMMA), jac, structure).then_some(o)
        }
        other => other,
    };
    // From here on the storage holds what `origin` will say on exit.
    *built = true;
    let nominal = system.nominal();
    let atol = nominal * settings.rtol;
    let mut f0 = SVector::<f64, N>::zeros();
    system.rhs(y, &mut f0);
    stats.rhs_evaluations += 1;
    let mut g0 = SVector::<f64, M>::zeros();
    system.events(y, &mut g0);
    // An event function already below zero at the start: report it at once.
    if let Some(index) = (0..M).find(|&k| g0[k] < 0.0) {
        return Ok(Outcome::Event { index, time: *t });
    }
    if *h <= 0.0 || !h.is_finite() {
        *h = initial_step(&f0, y, &atol, settings);
    }
    let problem = Problem { system, structure, settings, atol, t_end };
    Stepper::new(problem, jac, lu, Reuse::new(carried, y), f0, g0).run(t, y, h, stats, origin)
}

/// Initial step from the scaled derivative (Hairer–Wanner's simple estimate).
fn initial_step<const N: usize>(
    f0: &SVector<f64, N>,
    y: &SVector<f64, N>,
    atol: &SVector<f64, N>,
    settings: &Settings,
) -> f64 {
    let mut d = 0.0f64;
    for i in 0..N {
        d = d.max((f0[i] / (atol[i] + settings.rtol * y[i].abs())).abs());
    }
    if d > 0.0 {
        (libm::cbrt(settings.rtol) / d).clamp(1e-10, settings.h_max)
    } else {
        settings.h_max
    }
}
