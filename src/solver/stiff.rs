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
//! Events: the system returns event functions g_k(y) whose *rise above 0* is an event (the
//! system makes them mode dependent, e.g. x − x_max while free, the pulling force while stuck).
//! After each accepted step every g_k is checked; the earliest root on the Hermite interpolant is
//! located by the Illinois method and the integration stops there, returning the state just past
//! the root, so that the caller can switch modes and call again. Only sign changes between step
//! end points are seen (an event function that rises and falls inside one step is missed; the
//! error control keeps steps short where the solution moves fast).

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

pub use super::lu::{Factor, Lu, Structure};

/// A stiff system for [`integrate`].
pub trait StiffSystem<const N: usize, const M: usize> {
    /// dy/dt = f(y).
    fn rhs(&self, y: &SVector<f64, N>, f: &mut SVector<f64, N>);
    /// ∂f/∂y (an approximation is allowed: ROS34PW2 is a W-method).
    fn jacobian(&self, y: &SVector<f64, N>, jac: &mut SMatrix<f64, N, N>);
    /// Event functions: an event occurs when g_k rises above 0.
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

/// Counters since the start of a simulation (they are part of the FMU state).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolverStats {
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    pub jacobian_evaluations: u64,
    pub lu_decompositions: u64,
    pub events: u64,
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

/// How an [`integrate`] call ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// `t_end` reached; the state is at `t_end`.
    Reached,
    /// Event `index` occurred; the state and time are just past its root.
    Event { index: usize, time: f64 },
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

// ROS34PW2 coefficients (Rang & Angermann 2005, Table "ROS34PW2").
const GAMMA: f64 = 4.358_665_215_084_59e-1;
const ALPHA: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 0.0],
    [8.717_330_430_169_18e-1, 0.0, 0.0, 0.0],
    [8.445_706_001_536_942e-1, -1.129_906_423_648_418_5e-1, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
];
const GAMMAS: [[f64; 4]; 4] = [
    [0.0, 0.0, 0.0, 0.0],
    [-8.717_330_430_169_18e-1, 0.0, 0.0, 0.0],
    [-9.033_805_701_304_408e-1, 5.418_067_238_809_533e-2, 0.0, 0.0],
    [2.421_238_070_609_534_6e-1, -1.223_250_583_904_514_7, 5.452_602_553_351_021e-1, 0.0],
];
const B: [f64; 4] =
    [2.421_238_070_609_534_6e-1, -1.223_250_583_904_514_7, 1.545_260_255_335_102, 4.358_665_215_084_59e-1];
const B_HAT: [f64; 4] = [3.781_090_314_581_937e-1, -9.604_229_221_242_318e-2, 0.5, 2.179_332_607_542_295e-1];

// The same method in the variables u_i = Σ_{j≤i} γ_ij k_j (Hairer–Wanner II, IV.7, (7.25)), which
// needs no product of the Jacobian with a vector per stage:
//   (I/(hγ) − J) u_i = f(y + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij/h) u_j,   y₁ = y + Σ m_i u_i,
// with Γ = (γ_ij) (γ_ii = γ), A = (α_ij) Γ⁻¹, C = diag(1/γ) − Γ⁻¹, m = b Γ⁻¹, m̂ = b̂ Γ⁻¹.
const fn gamma_matrix() -> [[f64; 4]; 4] {
    let mut g = GAMMAS;
    let mut i = 0;
    while i < 4 {
        g[i][i] = GAMMA;
        i += 1;
    }
    g
}
/// Inverse of a lower triangular 4×4 matrix (forward substitution, column by column).
const fn inverse_lower(g: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut inv = [[0.0; 4]; 4];
    let mut c = 0;
    while c < 4 {
        let mut r = c;
        while r < 4 {
            let mut s = if r == c { 1.0 } else { 0.0 };
            let mut j = c;
            while j < r {
                s -= g[r][j] * inv[j][c];
                j += 1;
            }
            inv[r][c] = s / g[r][r];
            r += 1;
        }
        c += 1;
    }
    inv
}
const GAMMA_INV: [[f64; 4]; 4] = inverse_lower(gamma_matrix());
const fn stage_a() -> [[f64; 4]; 4] {
    let mut a = [[0.0; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < 4 {
            let mut l = 0;
            while l < 4 {
                a[i][j] += ALPHA[i][l] * GAMMA_INV[l][j];
                l += 1;
            }
            j += 1;
        }
        i += 1;
    }
    a
}
const fn stage_c() -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut j = 0;
        while j < i {
            c[i][j] = -GAMMA_INV[i][j];
            j += 1;
        }
        i += 1;
    }
    c
}
const fn weights(b: [f64; 4]) -> [f64; 4] {
    let mut m = [0.0; 4];
    let mut j = 0;
    while j < 4 {
        let mut i = 0;
        while i < 4 {
            m[j] += b[i] * GAMMA_INV[i][j];
            i += 1;
        }
        j += 1;
    }
    m
}
const A_U: [[f64; 4]; 4] = stage_a();
const C_U: [[f64; 4]; 4] = stage_c();
const M_U: [f64; 4] = weights(B);
const M_HAT_U: [f64; 4] = weights(B_HAT);
const ERR_U: [f64; 4] = [M_U[0] - M_HAT_U[0], M_U[1] - M_HAT_U[1], M_U[2] - M_HAT_U[2], M_U[3] - M_HAT_U[3]];

/// Cubic Hermite interpolation on [0, 1] (θ), given end values and h·derivatives.
#[inline]
fn hermite<const N: usize>(
    theta: f64,
    h: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
) -> SVector<f64, N> {
    let t2 = theta * theta;
    let t3 = t2 * theta;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    y0 * h00 + f0 * (h10 * h) + y1 * h01 + f1 * (h11 * h)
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
    // An event function already above zero at the start: report it at once.
    if let Some(index) = (0..M).find(|&k| g0[k] > 0.0) {
        return Ok(Outcome::Event { index, time: *t });
    }
    if *h <= 0.0 || !h.is_finite() {
        // Initial step from the scaled derivative (Hairer–Wanner's simple estimate).
        let mut d = 0.0f64;
        for i in 0..N {
            d = d.max((f0[i] / (atol[i] + settings.rtol * y[i].abs())).abs());
        }
        *h = if d > 0.0 { (libm::cbrt(settings.rtol) / d).clamp(1e-10, settings.h_max) } else { settings.h_max };
    }
    // The Jacobian (evaluated at jac_y) and the factorised iteration matrix with the step it was
    // made for: kept while the step and the Jacobian are kept (a W-method keeps its order with an
    // outdated Jacobian), and handed over from the previous call (`carried`).
    let mut jac_valid = carried.is_some();
    let mut jac_y = carried.map_or(*y, |o| o.y);
    let mut lu_valid = carried.is_some();
    let mut lu_h = carried.map_or(f64::NAN, |o| o.h);
    let mut jac_reused = carried.is_some();
    // The last accepted step's matrices may be handed to the next call.
    let mut hand_over = false;
    let mut attempts = 0u64;
    // Hairer–Nørsett–Wanner I, II.4: no step increase right after a rejection.
    let mut after_rejection = false;
    let mut k: [SVector<f64, N>; 4] = [SVector::zeros(); 4];
    let mut y1 = SVector::<f64, N>::zeros();
    let mut f1 = SVector::<f64, N>::zeros();
    let mut fi = SVector::<f64, N>::zeros();
    let mut g1 = SVector::<f64, M>::zeros();
    let span_scale = t_end.abs().max(1.0);
    loop {
        let remaining = t_end - *t;
        if remaining <= 4.0 * f64::EPSILON * span_scale {
            *t = t_end;
            if hand_over {
                *origin = Some(Origin { y: jac_y, h: lu_h });
            }
            return Ok(Outcome::Reached);
        }
        attempts += 1;
        if attempts > settings.max_steps {
            return Err(SolverError::TooManySteps { time: *t });
        }
        let proposed = h.min(settings.h_max);
        // Do not leave a sliver of less than 1 % of the step before t_end.
        let hs = if proposed >= remaining * 0.99 { remaining } else { proposed };
        if hs < settings.h_min {
            return Err(SolverError::StepTooSmall { time: *t, h: hs });
        }
        if !jac_valid {
            system.jacobian(y, jac);
            stats.jacobian_evaluations += 1;
            jac_valid = true;
            jac_reused = false;
            jac_y = *y;
        }
        if !lu_valid || !serves(lu_h, hs) {
            stats.lu_decompositions += 1;
            // In place: the factor's storage is reused from step to step.
            lu_valid = lu.refactor(1.0 / (hs * GAMMA), jac, structure);
            lu_h = hs;
        }
        hand_over = false;
        let ok = lu_valid;
        let err_norm = if ok {
            stages(system, lu, structure, hs, y, &f0, &mut k, &mut fi, stats);
            // A non-finite stage makes the error norm NaN or ∞ (0·NaN is NaN): rejected below.
            advance_and_error(y, &k, &atol, settings.rtol, &mut y1)
        } else {
            f64::INFINITY
        };
        let ok = ok && err_norm.is_finite();
        if !ok || err_norm > 1.0 {
            stats.rejected_steps += 1;
            let factor = if ok { (0.9 * libm::pow(err_norm, -1.0 / 3.0)).clamp(0.2, 0.9) } else { 0.25 };
            *h = hs * factor;
            after_rejection = true;
            if jac_reused {
                // Rejected with an outdated Jacobian: evaluate it anew.
                jac_valid = false;
                lu_valid = false;
            }
            if !h.is_finite() {
                return Err(SolverError::NonFinite { time: *t });
            }
            continue;
        }
        // Accepted.
        system.project(&mut y1);
        system.rhs(&y1, &mut f1);
        stats.rhs_evaluations += 1;
        stats.steps += 1;
        let fac_max = if after_rejection { 1.0 } else { 5.0 };
        after_rejection = false;
        let factor = if err_norm > 0.0 { (0.9 * libm::pow(err_norm, -1.0 / 3.0)).clamp(0.2, fac_max) } else { fac_max };
        // Keep the step (and with it the Jacobian and the factorisation) when the controller
        // would enlarge it by less than 20 % (Hairer–Wanner II, IV.8, as in RADAU5).
        let keep = (1.0..1.2).contains(&factor) && hs == proposed;
        // Across calls (the communication step clips the step): hand the matrices over only
        // after a quiet step.
        hand_over = err_norm <= HAND_OVER_ERROR;
        let h_next = if keep { hs } else { hs * factor };
        system.events(&y1, &mut g1);
        // Earliest event whose function rose above zero.
        let mut best: Option<(usize, f64)> = None;
        for idx in 0..M {
            if g0[idx] <= 0.0 && g1[idx] > 0.0 {
                let theta = locate(system, idx, hs, y, &f0, &y1, &f1, g0[idx], g1[idx]);
                if best.is_none_or(|(_, b)| theta < b) {
                    best = Some((idx, theta));
                }
            }
        }
        if let Some((index, theta)) = best {
            let ye = if theta >= 1.0 { y1 } else { hermite(theta, hs, y, &f0, &y1, &f1) };
            *y = ye;
            system.project(y);
            *t = if theta >= 1.0 { *t + hs } else { *t + theta * hs };
            *h = h_next;
            stats.events += 1;
            return Ok(Outcome::Event { index, time: *t });
        }
        *t = if hs == remaining { t_end } else { *t + hs };
        // The accepted values become the start of the next step (y1, f1, g1 are overwritten).
        std::mem::swap(y, &mut y1);
        std::mem::swap(&mut f0, &mut f1);
        std::mem::swap(&mut g0, &mut g1);
        jac_valid = keep;
        jac_reused = keep;
        if !keep {
            lu_valid = false;
        }
        // Keep the hint unclipped when the step was cut to hit t_end.
        *h = if hs < proposed { h_next.max(proposed) } else { h_next };
    }
}

/// The four stages k_i (in the variables u_i) of one attempted step of size `hs` from `y`, with
/// `f0` = f(y); `fi` is scratch. Not checked for finiteness stage by stage (52 tests per attempt,
/// 2–4 % of a step): a NaN or ∞ in any stage reaches the error norm, which rejects the step.
#[allow(clippy::too_many_arguments)]
#[inline]
fn stages<S, const N: usize, const M: usize>(
    system: &S,
    lu: &Factor<N>,
    structure: Option<&Structure<N>>,
    hs: f64,
    y: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    k: &mut [SVector<f64, N>; 4],
    fi: &mut SVector<f64, N>,
    stats: &mut SolverStats,
) where
    S: StiffSystem<N, M>,
{
    let mut rhs = SVector::<f64, N>::zeros();
    for i in 0..4 {
        let fstage = if i == 0 {
            f0
        } else {
            // y_i = y + Σ_{j<i} a_ij u_j (the same operation order as the vector expression).
            let mut yi = *y;
            for j in 0..i {
                if A_U[i][j] != 0.0 {
                    axpy(&mut yi, A_U[i][j], &k[j]);
                }
            }
            system.rhs(&yi, fi);
            stats.rhs_evaluations += 1;
            &*fi
        };
        // f(y_i) + Σ_{j<i} (c_ij/h) u_j, the sum started from 0 as before (signed zeros alike).
        let mut coupling = SVector::<f64, N>::zeros();
        for j in 0..i {
            axpy(&mut coupling, C_U[i][j] / hs, &k[j]);
        }
        for ((r, f), c) in rhs.as_mut_slice().iter_mut().zip(fstage.as_slice()).zip(coupling.as_slice()) {
            *r = f + c;
        }
        lu.solve_into(structure, &rhs, &mut k[i]);
    }
}

/// y += a·x, element by element (what `y += x * a` computes, without the temporary).
#[inline(always)]
fn axpy<const N: usize>(y: &mut SVector<f64, N>, a: f64, x: &SVector<f64, N>) {
    // Slices, not nalgebra's generic element iterators (≈ 40 instructions per element).
    for (v, xv) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
        *v += xv * a;
    }
}

/// y₁ = y + Σ m_i u_i into `y1` and the weighted RMS norm of the error estimate Σ (m_i − m̂_i) u_i,
/// in one pass (the same operation order as the separate vector sums).
#[inline]
fn advance_and_error<const N: usize>(
    y: &SVector<f64, N>,
    k: &[SVector<f64, N>; 4],
    atol: &SVector<f64, N>,
    rtol: f64,
    y1: &mut SVector<f64, N>,
) -> f64 {
    let (y, atol, y1) = (y.as_slice(), atol.as_slice(), y1.as_mut_slice());
    let k: [&[f64]; 4] = [k[0].as_slice(), k[1].as_slice(), k[2].as_slice(), k[3].as_slice()];
    let mut sum = 0.0;
    for n in 0..N {
        let mut yn = y[n];
        let mut en = 0.0;
        for i in 0..4 {
            yn += k[i][n] * M_U[i];
            en += k[i][n] * ERR_U[i];
        }
        y1[n] = yn;
        let sc = atol[n] + rtol * y[n].abs().max(yn.abs());
        let e = en / sc;
        sum += e * e;
    }
    (sum / N as f64).sqrt()
}

/// Locate the root of event `idx` on the Hermite interpolant between θ = 0 (g0 ≤ 0) and
/// θ = 1 (g1 > 0). Returns θ on the positive side of the root (Illinois method; the bracket
/// is narrowed until its width is below 1e-13 of the step or 1e-15 s).
#[allow(clippy::too_many_arguments)]
fn locate<S, const N: usize, const M: usize>(
    system: &S,
    idx: usize,
    h: f64,
    y0: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    y1: &SVector<f64, N>,
    f1: &SVector<f64, N>,
    g0: f64,
    g1: f64,
) -> f64
where
    S: StiffSystem<N, M>,
{
    let eval = |theta: f64| {
        let y = hermite(theta, h, y0, f0, y1, f1);
        let mut g = SVector::<f64, M>::zeros();
        system.events(&y, &mut g);
        g[idx]
    };
    super::roots::illinois(0.0, g0, 1.0, g1, (1e-13f64).max(1e-15 / h), eval)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prothero–Robinson-like stiff scalar plus a nonlinear oscillator, with exact solutions.
    struct Linear {
        lambda: f64,
    }
    impl StiffSystem<1, 1> for Linear {
        fn rhs(&self, y: &SVector<f64, 1>, f: &mut SVector<f64, 1>) {
            f[0] = self.lambda * y[0];
        }
        fn jacobian(&self, _y: &SVector<f64, 1>, j: &mut SMatrix<f64, 1, 1>) {
            j[(0, 0)] = self.lambda;
        }
        fn events(&self, _y: &SVector<f64, 1>, g: &mut SVector<f64, 1>) {
            g[0] = -1.0;
        }
        fn nominal(&self) -> SVector<f64, 1> {
            SVector::from([1.0])
        }
    }

    /// y'' = -y as a first-order system; exact solution cos t, -sin t; event when y falls below 0.
    struct Oscillator;
    impl StiffSystem<2, 1> for Oscillator {
        fn rhs(&self, y: &SVector<f64, 2>, f: &mut SVector<f64, 2>) {
            f[0] = y[1];
            f[1] = -y[0];
        }
        fn jacobian(&self, _y: &SVector<f64, 2>, j: &mut SMatrix<f64, 2, 2>) {
            *j = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -1.0, 0.0);
        }
        fn events(&self, y: &SVector<f64, 2>, g: &mut SVector<f64, 1>) {
            g[0] = -y[0];
        }
        fn nominal(&self) -> SVector<f64, 2> {
            SVector::from([1.0, 1.0])
        }
    }

    /// One fixed step of the method (no error control), for the order test; with `exact_jacobian`
    /// false the solver is given a wrong, constant Jacobian (the W-method property: order kept).
    fn fixed_step_error(h: f64, exact_jacobian: bool) -> f64 {
        // Nonlinear scalar test y' = -y², y(0) = 1: y = 1/(1 + t).
        struct Riccati(bool);
        impl StiffSystem<1, 1> for Riccati {
            fn rhs(&self, y: &SVector<f64, 1>, f: &mut SVector<f64, 1>) {
                f[0] = -y[0] * y[0];
            }
            fn jacobian(&self, y: &SVector<f64, 1>, j: &mut SMatrix<f64, 1, 1>) {
                j[(0, 0)] = if self.0 { -2.0 * y[0] } else { -0.7 };
            }
            fn events(&self, _y: &SVector<f64, 1>, g: &mut SVector<f64, 1>) {
                g[0] = -1.0;
            }
            fn nominal(&self) -> SVector<f64, 1> {
                SVector::from([1.0])
            }
        }
        let mut t = 0.0;
        let mut y = SVector::from([1.0]);
        let n = (1.0 / h).round() as usize;
        let mut stats = SolverStats::default();
        for _ in 0..n {
            // a huge tolerance forces acceptance of the given step
            let mut hh = h;
            let s = Settings { rtol: 1e6, h_max: h, h_min: 1e-14, max_steps: 10 };
            let t_end = t + h;
            integrate(&Riccati(exact_jacobian), &mut t, &mut y, t_end, &mut hh, &s, &mut stats, &mut Kept::new())
                .unwrap();
        }
        (y[0] - 0.5).abs()
    }

    #[test]
    fn third_order_convergence() {
        for exact in [true, false] {
            let e1 = fixed_step_error(0.1, exact);
            let e2 = fixed_step_error(0.05, exact);
            let order = (e1 / e2).log2();
            assert!(order > 2.7 && order < 3.5, "observed order {order} ({e1:e}, {e2:e}), exact Jacobian {exact}");
        }
    }

    /// A stiff nonlinear pair: a fast mode (−1e4) slaved to a slow nonlinear decay; y₀ → e^(−t)-like.
    struct Slaved;
    impl StiffSystem<2, 1> for Slaved {
        fn rhs(&self, y: &SVector<f64, 2>, f: &mut SVector<f64, 2>) {
            f[0] = -y[0] * (1.0 + 0.1 * y[0]);
            f[1] = -1e4 * (y[1] - y[0] * y[0]);
        }
        fn jacobian(&self, y: &SVector<f64, 2>, j: &mut SMatrix<f64, 2, 2>) {
            *j = SMatrix::<f64, 2, 2>::new(-1.0 - 0.2 * y[0], 0.0, 2e4 * y[0], -1e4);
        }
        fn events(&self, _y: &SVector<f64, 2>, g: &mut SVector<f64, 1>) {
            g[0] = -1.0;
        }
        fn nominal(&self) -> SVector<f64, 2> {
            SVector::from([1.0, 1.0])
        }
    }

    /// `calls` communication steps of `h` from (t, y) with one Kept; returns the end state.
    fn communicate(
        t: &mut f64,
        y: &mut SVector<f64, 2>,
        h: &mut f64,
        kept: &mut Kept<2>,
        stats: &mut SolverStats,
        calls: usize,
    ) {
        let s = Settings::new(1e-6);
        for _ in 0..calls {
            let t_end = *t + 1e-3;
            integrate(&Slaved, t, y, t_end, h, &s, stats, kept).unwrap();
        }
    }

    #[test]
    fn the_kept_jacobian_crosses_calls_and_a_copy_continues_bit_identically() {
        let (mut t, mut y, mut h, mut kept, mut stats) =
            (0.0, SVector::from([1.0, 1.0]), 0.0, Kept::new(), SolverStats::default());
        communicate(&mut t, &mut y, &mut h, &mut kept, &mut stats, 1000);
        // Exact slow solution of y₀' = −y₀ − 0.1 y₀²: y₀ = 1 / ((1 + 0.1) e^t − 0.1).
        let exact = 1.0 / (1.1 * t.exp() - 0.1);
        assert!((y[0] - exact).abs() < 1e-5 * exact, "{} vs {exact}", y[0]);
        // The fast state on the slow manifold: y₁ = y₀² − (y₀²)'/1e4 + O(1e-8).
        let manifold = y[0] * y[0] * (1.0 + 2e-4 * (1.0 + 0.1 * y[0]));
        assert!((y[1] - manifold).abs() < 2e-6, "fast mode slaved: {} vs {manifold}", y[1]);
        // Fresh-Jacobian reference: a new Kept every call.
        let (mut t2, mut y2, mut h2, mut stats2) = (0.0, SVector::from([1.0, 1.0]), 0.0, SolverStats::default());
        for _ in 0..1000 {
            communicate(&mut t2, &mut y2, &mut h2, &mut Kept::new(), &mut stats2, 1);
        }
        assert!((y2[0] - exact).abs() < 1e-5 * exact);
        assert!(stats2.jacobian_evaluations >= 1000);
        assert!(
            stats.jacobian_evaluations * 5 < stats2.jacobian_evaluations,
            "kept across calls: {} Jacobians, fresh: {}",
            stats.jacobian_evaluations,
            stats2.jacobian_evaluations
        );
        assert!(kept.origin().is_some(), "the quiet end of the run hands its matrices on");
        // A copy holds the origin only and rebuilds the matrices: it continues bit-identically.
        let mut copy = kept.clone();
        let (mut tc, mut yc, mut hc, mut sc) = (t, y, h, stats);
        communicate(&mut t, &mut y, &mut h, &mut kept, &mut stats, 200);
        communicate(&mut tc, &mut yc, &mut hc, &mut copy, &mut sc, 200);
        assert_eq!(
            (y[0].to_bits(), y[1].to_bits(), h.to_bits(), t.to_bits()),
            (yc[0].to_bits(), yc[1].to_bits(), hc.to_bits(), tc.to_bits())
        );
        assert_eq!(stats, sc, "rebuilding is not counted as an evaluation");
        // ... and so does one refreshed by clone_from (storage kept, content stale).
        let mut refreshed = Kept::new();
        refreshed.clone_from(&kept);
        let (mut tr, mut yr, mut hr, mut sr) = (t, y, h, stats);
        communicate(&mut t, &mut y, &mut h, &mut kept, &mut stats, 50);
        communicate(&mut tr, &mut yr, &mut hr, &mut refreshed, &mut sr, 50);
        assert_eq!((y[0].to_bits(), y[1].to_bits()), (yr[0].to_bits(), yr[1].to_bits()));
        assert_eq!(kept, refreshed);
    }

    #[test]
    fn a_wrong_kept_jacobian_is_caught_by_the_error_control() {
        // Matrices handed over by a mild system (λ = −1), then (misuse: not cleared) used on a
        // very stiff one: the outdated Jacobian makes the first step fail the error test, which
        // re-evaluates it; the result is as accurate as with a fresh one.
        let s = Settings::new(1e-6);
        let (mut t, mut y, mut h, mut kept, mut stats) =
            (0.0, SVector::from([1.0]), 0.0, Kept::new(), SolverStats::default());
        for _ in 0..50 {
            let t_end = t + 1e-3;
            integrate(&Linear { lambda: -1.0 }, &mut t, &mut y, t_end, &mut h, &s, &mut stats, &mut kept).unwrap();
        }
        assert!(kept.origin().is_some());
        let before = stats;
        let (t0, y0) = (t, y[0]);
        let t_end = t + 1e-3;
        integrate(&Linear { lambda: -1e6 }, &mut t, &mut y, t_end, &mut h, &s, &mut stats, &mut kept).unwrap();
        assert!(stats.rejected_steps > before.rejected_steps, "the wrong Jacobian's step was rejected");
        assert!(stats.jacobian_evaluations > before.jacobian_evaluations, "and the Jacobian re-evaluated");
        let exact = y0 * (-1e6 * (t - t0)).exp();
        assert!((y[0] - exact).abs() < 1e-6 * y0, "{} vs {exact}", y[0]);
    }

    #[test]
    fn a_non_finite_stage_is_rejected_not_accepted() {
        // f is NaN below y = 0.5 (reached at t = ln 2): every step that gets there has NaN stages
        // and must be rejected, down to the minimum step, never accepted with a NaN state.
        struct Poisoned;
        impl StiffSystem<1, 1> for Poisoned {
            fn rhs(&self, y: &SVector<f64, 1>, f: &mut SVector<f64, 1>) {
                f[0] = if y[0] < 0.5 { f64::NAN } else { -y[0] };
            }
            fn jacobian(&self, _y: &SVector<f64, 1>, j: &mut SMatrix<f64, 1, 1>) {
                j[(0, 0)] = -1.0;
            }
            fn events(&self, _y: &SVector<f64, 1>, g: &mut SVector<f64, 1>) {
                g[0] = -1.0;
            }
            fn nominal(&self) -> SVector<f64, 1> {
                SVector::from([1.0])
            }
        }
        let (mut t, mut y, mut h, mut stats) = (0.0, SVector::from([1.0]), 0.0, SolverStats::default());
        let out =
            integrate(&Poisoned, &mut t, &mut y, 10.0, &mut h, &Settings::new(1e-6), &mut stats, &mut Kept::new());
        assert!(
            matches!(out, Err(SolverError::StepTooSmall { .. }) | Err(SolverError::TooManySteps { .. })),
            "{out:?}"
        );
        assert!(y[0].is_finite() && y[0] >= 0.5 - 1e-6, "the state stays at the last accepted step: {}", y[0]);
        assert!((t - std::f64::consts::LN_2).abs() < 1e-3, "stopped where f turns NaN: t = {t}");
        assert!(stats.rejected_steps > 10);
    }

    #[test]
    fn l_stable_on_a_very_stiff_decay() {
        // One step of h = 1 on lambda = -1e9: an L-stable method returns ~0 (not ±1).
        let mut t = 0.0;
        let mut y = SVector::from([1.0]);
        let mut h = 1.0;
        let s = Settings { rtol: 1e6, h_max: 1.0, h_min: 1e-14, max_steps: 10 };
        let mut stats = SolverStats::default();
        integrate(&Linear { lambda: -1e9 }, &mut t, &mut y, 1.0, &mut h, &s, &mut stats, &mut Kept::new()).unwrap();
        assert!(y[0].abs() < 1e-8, "R(-1e9) = {}", y[0]);
    }

    #[test]
    fn error_control_meets_tolerance_and_locates_events() {
        let mut t = 0.0;
        let mut y = SVector::from([1.0, 0.0]);
        let mut h = 0.0;
        let s = Settings::new(1e-8);
        let s = Settings { h_max: 1.0, ..s };
        let mut stats = SolverStats::default();
        let out = integrate(&Oscillator, &mut t, &mut y, 10.0, &mut h, &s, &mut stats, &mut Kept::new()).unwrap();
        match out {
            Outcome::Event { index: 0, time } => {
                assert!((time - std::f64::consts::FRAC_PI_2).abs() < 1e-7, "root at {time}");
                assert!(y[0].abs() < 1e-7);
            }
            other => panic!("expected the event, got {other:?}"),
        }
        // continue past the event (its function is now > 0 just past the root: flip sign by
        // integrating the decaying scalar instead) – check plain accuracy to t = 1.
        let mut t = 0.0;
        let mut y = SVector::from([1.0]);
        let mut h = 0.0;
        integrate(
            &Linear { lambda: -3.0 },
            &mut t,
            &mut y,
            1.0,
            &mut h,
            &Settings::new(1e-8),
            &mut stats,
            &mut Kept::new(),
        )
        .unwrap();
        assert!((y[0] - (-3.0f64).exp()).abs() < 1e-7 * 20.0, "{}", y[0]);
        assert_eq!(t, 1.0);
    }
}
