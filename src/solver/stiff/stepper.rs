//! The step loop of [`integrate`](super::integrate): step-size control, reuse of the Jacobian and
//! the factorisation, and the event check after every accepted step.

use nalgebra::{SMatrix, SVector};

use super::step::{advance_and_error, hermite, locate, stages};
use super::tableau::GAMMA;
use super::HAND_OVER_ERROR;
use super::{serves, Factor, Origin, Settings, SolverError, StiffSystem, Structure};
use crate::solver::{Outcome, SolverStats};

/// The Jacobian (evaluated at `jac_y`) and the factorised iteration matrix with the step it was
/// made for: kept while the step and the Jacobian are kept (a W-method keeps its order with an
/// outdated Jacobian), and handed over from the previous call (`carried`).
pub(super) struct Reuse<const N: usize> {
    jac_valid: bool,
    jac_y: SVector<f64, N>,
    lu_valid: bool,
    lu_h: f64,
    jac_reused: bool,
}

impl<const N: usize> Reuse<N> {
    pub(super) fn new(carried: Option<Origin<N>>, y: &SVector<f64, N>) -> Self {
        Reuse {
            jac_valid: carried.is_some(),
            jac_y: carried.map_or(*y, |o| o.y),
            lu_valid: carried.is_some(),
            lu_h: carried.map_or(f64::NAN, |o| o.h),
            jac_reused: carried.is_some(),
        }
    }
}

/// One attempted step: its size, the (unclipped) step the controller proposed, and the time
/// left to `t_end` when it started.
#[derive(Clone, Copy)]
struct Trial {
    hs: f64,
    proposed: f64,
    remaining: f64,
}

/// What one [`integrate`](super::integrate) call solves: the system, its Jacobian's structure,
/// the settings with the absolute tolerances, and where to stop.
pub(super) struct Problem<'a, S, const N: usize> {
    pub(super) system: &'a S,
    pub(super) structure: Option<&'static Structure<N>>,
    pub(super) settings: &'a Settings,
    pub(super) atol: SVector<f64, N>,
    pub(super) t_end: f64,
}

/// The state of one [`integrate`](super::integrate) call's step loop.
pub(super) struct Stepper<'a, S, const N: usize, const M: usize> {
    problem: Problem<'a, S, N>,
    jac: &'a mut SMatrix<f64, N, N>,
    lu: &'a mut Factor<N>,
    reuse: Reuse<N>,
    /// f and g at the start of the step.
    f0: SVector<f64, N>,
    g0: SVector<f64, M>,
    /// The last accepted step's matrices may be handed to the next call.
    hand_over: bool,
    attempts: u64,
    /// Hairer–Nørsett–Wanner I, II.4: no step increase right after a rejection.
    after_rejection: bool,
    k: [SVector<f64, N>; 4],
    y1: SVector<f64, N>,
    f1: SVector<f64, N>,
    fi: SVector<f64, N>,
    g1: SVector<f64, M>,
}

impl<'a, S, const N: usize, const M: usize> Stepper<'a, S, N, M>
where
    S: StiffSystem<N, M>,
{
    /// The loop's start: f0 = f(y) and g0 = g(y) at the initial state.
    pub(super) fn new(
        problem: Problem<'a, S, N>,
        jac: &'a mut SMatrix<f64, N, N>,
        lu: &'a mut Factor<N>,
        reuse: Reuse<N>,
        f0: SVector<f64, N>,
        g0: SVector<f64, M>,
    ) -> Self {
        Stepper {
            problem,
            jac,
            lu,
            reuse,
            f0,
            g0,
            hand_over: false,
            attempts: 0,
            after_rejection: false,
            k: [SVector::zeros(); 4],
            y1: SVector::zeros(),
            f1: SVector::zeros(),
            fi: SVector::zeros(),
            g1: SVector::zeros(),
        }
    }

    /// Steps from (t, y) until `t_end` or the first event; on reaching `t_end` after a quiet
    /// step, the matrices' origin goes to `origin` (handed to the next call).
    pub(super) fn run(
        &mut self,
        t: &mut f64,
        y: &mut SVector<f64, N>,
        h: &mut f64,
        stats: &mut SolverStats,
        origin: &mut Option<Origin<N>>,
    ) -> Result<Outcome, SolverError> {
        let (settings, t_end) = (self.problem.settings, self.problem.t_end);
        let span_scale = t_end.abs().max(1.0);
        loop {
            let remaining = t_end - *t;
            if remaining <= 4.0 * f64::EPSILON * span_scale {
                *t = t_end;
                if self.hand_over {
                    *origin = Some(Origin { y: self.reuse.jac_y, h: self.reuse.lu_h });
                }
                return Ok(Outcome::Reached);
            }
            self.attempts += 1;
            if self.attempts > settings.max_steps {
                return Err(SolverError::TooManySteps { time: *t });
            }
            let proposed = h.min(settings.h_max);
            // Do not leave a sliver of less than 1 % of the step before t_end.
            let hs = if proposed >= remaining * 0.99 { remaining } else { proposed };
            if hs < settings.h_min {
                return Err(SolverError::StepTooSmall { time: *t, h: hs });
            }
            self.refresh_matrices(y, hs, stats);
            self.hand_over = false;
            let (ok, err_norm) = self.attempt(y, hs, stats);
            if !ok || err_norm > 1.0 {
                self.reject(ok, err_norm, hs, h, stats);
                if !h.is_finite() {
                    return Err(SolverError::NonFinite { time: *t });
                }
                continue;
            }
            if let Some(event) = self.accept(t, y, h, Trial { hs, proposed, remaining }, err_norm, stats) {
                return Ok(event);
            }
        }
    }

    /// Evaluates the Jacobian unless it is kept, and factorises I/(hγ) − J unless the kept
    /// factorisation serves the step `hs`.
    #[inline]
    fn refresh_matrices(&mut self, y: &SVector<f64, N>, hs: f64, stats: &mut SolverStats) {
        let r = &mut self.reuse;
        if !r.jac_valid {
            self.problem.system.jacobian(y, self.jac);
            stats.jacobian_evaluations += 1;
            r.jac_valid = true;
            r.jac_reused = false;
            r.jac_y = *y;
        }
        if !r.lu_valid || !serves(r.lu_h, hs) {
            stats.lu_decompositions += 1;
            // In place: the factor's storage is reused from step to step.
            r.lu_valid = self.lu.refactor(1.0 / (hs * GAMMA), self.jac, self.problem.structure);
            r.lu_h = hs;
        }
    }

    /// The stages and y₁ of a step of `hs` from `y`: (whether it can be accepted at all, its
    /// error norm).
    #[inline]
    fn attempt(&mut self, y: &SVector<f64, N>, hs: f64, stats: &mut SolverStats) -> (bool, f64) {
        let Problem { system, structure, settings, ref atol, .. } = self.problem;
        let ok = self.reuse.lu_valid;
        let err_norm = if ok {
            stages(system, self.lu, structure, hs, y, &self.f0, &mut self.k, &mut self.fi, stats);
            // A non-finite stage makes the error norm NaN or ∞ (0·NaN is NaN): rejected below.
            advance_and_error(y, &self.k, atol, settings.rtol, &mut self.y1)
        } else {
            f64::INFINITY
        };
        (ok && err_norm.is_finite(), err_norm)
    }

    /// A rejected step of `hs`: the smaller step to retry with, into `h`.
    #[inline]
    fn reject(&mut self, ok: bool, err_norm: f64, hs: f64, h: &mut f64, stats: &mut SolverStats) {
        stats.rejected_steps += 1;
        let factor = if ok { (0.9 * libm::pow(err_norm, -1.0 / 3.0)).clamp(0.2, 0.9) } else { 0.25 };
        *h = hs * factor;
        self.after_rejection = true;
        if self.reuse.jac_reused {
            // Rejected with an outdated Jacobian: evaluate it anew.
            self.reuse.jac_valid = false;
            self.reuse.lu_valid = false;
        }
    }

    /// An accepted step: the next step size, then either the earliest event on the step (returned,
    /// the state at its root) or the move to the step's end.
    #[inline]
    fn accept(
        &mut self,
        t: &mut f64,
        y: &mut SVector<f64, N>,
        h: &mut f64,
        trial: Trial,
        err_norm: f64,
        stats: &mut SolverStats,
    ) -> Option<Outcome> {
        let Trial { hs, proposed, remaining } = trial;
        let system = self.problem.system;
        system.project(&mut self.y1);
        system.rhs(&self.y1, &mut self.f1);
        stats.rhs_evaluations += 1;
        stats.steps += 1;
        let (keep, h_next) = self.next_step(hs, proposed, err_norm);
        system.events(&self.y1, &mut self.g1);
        if let Some((index, theta)) = self.earliest_event(y, hs) {
            let ye = if theta >= 1.0 { self.y1 } else { hermite(theta, hs, y, &self.f0, &self.y1, &self.f1) };
            *y = ye;
            system.project(y);
            *t = if theta >= 1.0 { *t + hs } else { *t + theta * hs };
            *h = h_next;
            stats.events += 1;
            return Some(Outcome::Event { index, time: *t });
        }
        *t = if hs == remaining { self.problem.t_end } else { *t + hs };
        // The accepted values become the start of the next step (y1, f1, g1 are overwritten).
        std::mem::swap(y, &mut self.y1);
        std::mem::swap(&mut self.f0, &mut self.f1);
        std::mem::swap(&mut self.g0, &mut self.g1);
        self.reuse.jac_valid = keep;
        self.reuse.jac_reused = keep;
        if !keep {
            self.reuse.lu_valid = false;
        }
        // Keep the hint unclipped when the step was cut to hit t_end.
        *h = if hs < proposed { h_next.max(proposed) } else { h_next };
        None
    }

    /// The step-size controller after an accepted step of `hs`: (keep the step and its matrices,
    /// the next step).
    #[inline]
    fn next_step(&mut self, hs: f64, proposed: f64, err_norm: f64) -> (bool, f64) {
        let fac_max = if self.after_rejection { 1.0 } else { 5.0 };
        self.after_rejection = false;
        let factor = if err_norm > 0.0 { (0.9 * libm::pow(err_norm, -1.0 / 3.0)).clamp(0.2, fac_max) } else { fac_max };
        // Keep the step (and with it the Jacobian and the factorisation) when the controller
        // would enlarge it by less than 20 % (Hairer–Wanner II, IV.8, as in RADAU5).
        let keep = (1.0..1.2).contains(&factor) && hs == proposed;
        // Across calls (the communication step clips the step): hand the matrices over only
        // after a quiet step.
        self.hand_over = err_norm <= HAND_OVER_ERROR;
        let h_next = if keep { hs } else { hs * factor };
        (keep, h_next)
    }

    /// Earliest event on the accepted step whose function fell below zero: (index, θ).
    #[inline]
    fn earliest_event(&self, y: &SVector<f64, N>, hs: f64) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for idx in 0..M {
            if self.g0[idx] >= 0.0 && self.g1[idx] < 0.0 {
                let theta =
                    locate(self.problem.system, idx, hs, y, &self.f0, &self.y1, &self.f1, self.g0[idx], self.g1[idx]);
                if best.is_none_or(|(_, b)| theta < b) {
                    best = Some((idx, theta));
                }
            }
        }
        best
    }
}
