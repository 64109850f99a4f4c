//! Dormand–Prince 5(4) (DOPRI5) with PI step-size control, dense output and event location.
//!
//! Why an explicit method: the powertrain is not stiff. Its highest mode is ~114 Hz
//! (|λ| ≈ 720 s⁻¹) with damping ratios below 1 %, so the step size that accuracy needs is well
//! inside DOPRI5's stability region (h|λ| < 3.3 ⇒ h < 4.6 ms); an implicit method would only
//! add Jacobians and linear solves.
//!
//! Why written here rather than taken from a crate: the FMU needs (a) the zero crossings of
//! event functions located on the dense output to ~1e-12 s, with the integrator stopping
//! exactly there and saying which event fired, and (b) an integrator whose carried state
//! (the step-size proposal and the PI controller's memory) is `serde`-serializable, so that a
//! restored FMU state continues bit-identically. No crate on crates.io (`ode_solvers`,
//! `diffsol`, `russell_ode`, ...) offers both; the method itself is ~200 lines.
//!
//! Coefficients, error estimator, PI controller and dense output follow Hairer, Nørsett,
//! Wanner, *Solving ODEs I*, §II.4–II.6 and their `dopri5.f`.
//!
//! No allocation happens inside [`Dopri5::integrate`]: the work vectors are arrays of the
//! caller's [`Workspace`].

use serde::{Deserialize, Serialize};

use super::{OdeSystem, Outcome, SolverStats};

// Butcher tableau of DOPRI5.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimator: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (4th order), Hairer's contd5.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// PI controller (Hairer's defaults).
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const FAC_MIN: f64 = 0.2; // hnew >= 0.2 h
const FAC_MAX: f64 = 10.0; // hnew <= 10 h

/// The information a [`Dopri5`] carries between calls (for rolling back a failed call).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Checkpoint {
    h: f64,
    err_old: f64,
    stats: SolverStats,
}

/// The DOPRI5 integrator: its settings and what it carries from call to call. The work
/// vectors are a [`Workspace`] the caller keeps for the duration of a step (on its stack): they
/// carry nothing between calls, so they are no part of the integrator's state, of its clones
/// (the FMI layer's per-step rollback copy) or of a serialized FMU state.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Dopri5 {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per component.
    atol: Vec<f64>,
    /// Largest step allowed.
    pub h_max: f64,
    /// Step budget per `integrate` call.
    pub max_steps: u64,
    /// Step-size proposal carried from call to call (0 = not yet known).
    h: f64,
    /// Previous accepted error (memory of the PI controller).
    err_old: f64,
    stats: SolverStats,
}
crate::clone_reuse::clone_reusing_buffers!(Dopri5 { rtol, atol, h_max, max_steps, h, err_old, stats });

/// The work vectors of [`Dopri5::integrate`] for `N` states and `M` event functions. Their
/// contents on entry do not matter (every one is written before it is read in a call).
#[derive(Debug, Clone)]
pub struct Workspace<const N: usize, const M: usize> {
    k: [[f64; N]; 7],
    y1: [f64; N],
    ytmp: [f64; N],
    rcont: [[f64; N]; 5],
    g_old: [f64; M],
    g_new: [f64; M],
    g_tmp: [f64; M],
    /// `k[0]` and `g_old` hold f and g at the start of the next call ([`Workspace::set_start`]).
    start_known: bool,
}

impl<const N: usize, const M: usize> Default for Workspace<N, M> {
    fn default() -> Self {
        Workspace {
            k: [[0.0; N]; 7],
            y1: [0.0; N],
            ytmp: [0.0; N],
            rcont: [[0.0; N]; 5],
            g_old: [0.0; M],
            g_new: [0.0; M],
            g_tmp: [0.0; M],
            start_known: false,
        }
    }
}

impl<const N: usize, const M: usize> Workspace<N, M> {
    /// f(t, x) and the event functions g(t, x) at the (t, x) the next [`Dopri5::integrate`]
    /// starts from, when the caller has just evaluated the model there: that call uses them
    /// instead of evaluating the system again (they count as its first evaluation).
    pub fn set_start(&mut self, dx: &[f64; N], g: &[f64; M]) {
        self.k[0] = *dx;
        self.g_old = *g;
        self.start_known = true;
    }

    /// Dense output at `t` inside the last accepted step [t_old, t_old + h] into `out`.
    fn dense(&self, t_old: f64, h: f64, t: f64, out: &mut [f64; N]) {
        dense(&self.rcont, t_old, h, t, out);
    }
}

/// Dense output at `t` of the step [t_old, t_old + h] whose coefficients are `rcont`.
fn dense<const N: usize>(rcont: &[[f64; N]; 5], t_old: f64, h: f64, t: f64, out: &mut [f64; N]) {
    let s = (t - t_old) / h;
    let s1 = 1.0 - s;
    let [r1, r2, r3, r4, r5] = rcont;
    for i in 0..N {
        out[i] = r1[i] + s * (r2[i] + s1 * (r3[i] + s * (r4[i] + s1 * r5[i])));
    }
}

impl Dopri5 {
    /// An integrator for `dim` states.
    pub fn new(dim: usize) -> Self {
        Dopri5 {
            rtol: 1e-7,
            atol: vec![1e-9; dim],
            h_max: f64::INFINITY,
            max_steps: 1_000_000,
            h: 0.0,
            err_old: 1e-4,
            stats: SolverStats::default(),
        }
    }

    /// Set the relative tolerance and the absolute tolerance of every component.
    pub fn set_tolerances(&mut self, rtol: f64, atol: &[f64]) {
        self.rtol = rtol;
        self.atol.copy_from_slice(atol);
    }

    pub fn stats(&self) -> SolverStats {
        self.stats
    }

    /// What the integrator carries from call to call (no allocation).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint { h: self.h, err_old: self.err_old, stats: self.stats }
    }

    /// Return to a [`Checkpoint`].
    pub fn restore(&mut self, c: Checkpoint) {
        self.h = c.h;
        self.err_old = c.err_old;
        self.stats = c.stats;
    }

    /// The step-size proposal for the next step (0 before the first step).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Is this integrator (e.g. decoded from a saved state) one for `dim` states, with usable
    /// settings? `integrate` assumes it.
    pub fn check(&self, dim: usize) -> Result<(), String> {
        if self.atol.len() != dim {
            return Err(format!("integrator tolerances are not for {dim} states"));
        }
        let positive = |x: f64| x > 0.0 && !x.is_nan();
        if !(self.rtol.is_finite()
            && positive(self.rtol)
            && positive(self.h_max)
            && self.h.is_finite()
            && self.h >= 0.0
            && self.err_old.is_finite())
            || self.atol.iter().any(|a| !(a.is_finite() && *a > 0.0))
        {
            return Err("integrator settings (tolerances, step size) are not finite and positive".to_owned());
        }
        Ok(())
    }

    /// Weighted RMS norm of `v` with the mixed tolerance scale of `a` and `b`.
    fn norm<const N: usize>(&self, v: &[f64; N], a: &[f64; N], b: &[f64; N]) -> f64 {
        let atol: &[f64; N] = self.atol.as_slice().try_into().expect("atol has the state dimension");
        let mut sum = 0.0;
        for i in 0..N {
            let sc = atol[i] + self.rtol * a[i].abs().max(b[i].abs());
            let q = v[i] / sc;
            sum += q * q;
        }
        (sum / N as f64).sqrt()
    }

    /// Integrate `x` from `*t` towards `t_end`, stopping early at the first event. `sys` has
    /// `M` event functions; `work` is scratch (see [`Workspace`]).
    ///
    /// On return `*t` and `x` hold the time and state reached. An error is returned (with the
    /// last good state in `x`) when the step size underflows, the step budget is exhausted or
    /// the right-hand side is not finite.
    pub fn integrate<S: OdeSystem, const N: usize, const M: usize>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64; N],
        t_end: f64,
        work: &mut Workspace<N, M>,
    ) -> Result<Outcome, String> {
        assert_eq!(self.atol.len(), N, "state dimension");
        if t_end <= *t {
            work.start_known = false;
            return Ok(Outcome::Reached);
        }
        // k1 is recomputed at every call (the inputs may have changed since the last one),
        // unless the caller gave it.
        if !std::mem::take(&mut work.start_known) {
            sys.rhs_and_events(*t, x, &mut work.k[0], &mut work.g_old);
        }
        self.stats.rhs_evaluations += 1;
        self.stats.event_evaluations += 1;
        if work.k[0].iter().any(|v| !v.is_finite()) {
            return Err(format!("right-hand side is not finite at t = {t}"));
        }
        if self.h <= 0.0 {
            // Hairer's first guess: a step that changes x by ~1 % of its tolerance-scaled size.
            let d0 = self.norm(x, x, x);
            let d1 = self.norm(&work.k[0], x, x);
            let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
            self.h = h0.min(self.h_max);
        }
        let expo1 = 0.2 - BETA * 0.75;
        let mut last_rejected = false;
        let mut steps = 0u64;
        loop {
            let remaining = t_end - *t;
            if remaining <= 4.0 * f64::EPSILON * t_end.abs().max(1.0) {
                *t = t_end;
                return Ok(Outcome::Reached);
            }
            steps += 1;
            if steps > self.max_steps {
                return Err(format!("more than {} internal steps in one call (t = {})", self.max_steps, *t));
            }
            let clipped = self.h >= remaining;
            let h = if clipped { remaining } else { self.h };
            if h < 16.0 * f64::EPSILON * t.abs().max(1.0) {
                return Err(format!("step size underflow (h = {h:e}) at t = {}", *t));
            }
            let t_new = if clipped { t_end } else { *t + h };

            Self::stages(sys, *t, x, h, work);
            // The last stage f(t_new, y1) (FSAL) and the event functions there, together: they
            // are the model at the same point. (For a step clipped to t_end, t_new = t_end is the
            // time of y1 up to round-off of t + h; the powertrain's right-hand side does not
            // depend on t.) The events of a rejected attempt are evaluated in vain.
            sys.rhs_and_events(t_new, &work.y1, &mut work.k[6], &mut work.g_new);
            self.stats.rhs_evaluations += 6;
            self.stats.event_evaluations += 1;
            // Error estimate.
            let Workspace { k, y1, ytmp, rcont, g_old, g_new, .. } = &mut *work;
            let (g_old, g_new) = (*g_old, *g_new);
            for i in 0..N {
                ytmp[i] = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
            }
            let mut err = self.norm(ytmp, x, y1);
            if !err.is_finite() {
                err = 1e10;
            }
            let fac11 = libm::pow(err, expo1);
            if err <= 1.0 {
                // Accepted: PI controller (Gustafsson), Hairer's form.
                let fac = (fac11 / libm::pow(self.err_old, BETA) / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
                let mut h_new = (h / fac).min(self.h_max);
                if last_rejected {
                    h_new = h_new.min(h);
                }
                self.err_old = err.max(1e-4);
                self.stats.steps += 1;
                last_rejected = false;
                // A step shortened to hit t_end says little about the step size: keep the
                // proposal unless the new one is larger.
                let proposal = if clipped { h_new.max(self.h) } else { h_new };

                // Dense output coefficients, needed only to locate an event (and place the
                // state there): computed when an event function changed sign.
                let crossed = |i: usize| g_old[i] >= 0.0 && g_new[i] < 0.0;
                if (0..M).any(crossed) {
                    for i in 0..N {
                        let ydiff = y1[i] - x[i];
                        let bspl = h * k[0][i] - ydiff;
                        rcont[0][i] = x[i];
                        rcont[1][i] = ydiff;
                        rcont[2][i] = bspl;
                        rcont[3][i] = ydiff - h * k[6][i] - bspl;
                        rcont[4][i] = h
                            * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
                    }
                }

                // Earliest armed event function that went negative.
                let mut first: Option<(usize, f64)> = None;
                for i in 0..M {
                    if crossed(i) {
                        let (ga, gb) = (g_old[i], g_new[i]);
                        let te = Self::locate(&mut self.stats, sys, i, *t, ga, t_new, gb, h, x, work);
                        if first.is_none_or(|(_, tf)| te < tf) {
                            first = Some((i, te));
                        }
                    }
                }
                self.h = proposal;
                if let Some((index, te)) = first {
                    let t_old = *t;
                    // `x` still holds the step's start value; rcont[0] is a copy of it.
                    work.dense(t_old, h, te, x);
                    *t = te;
                    return Ok(Outcome::Event { index, time: te });
                }
                *x = work.y1;
                work.k.swap(0, 6); // FSAL: f(t + h, y1) is the next step's k1.
                std::mem::swap(&mut work.g_old, &mut work.g_new);
                *t = t_new;
                if clipped {
                    return Ok(Outcome::Reached);
                }
            } else {
                self.h = h / (fac11 / SAFETY).min(1.0 / FAC_MIN);
                self.stats.rejected_steps += 1;
                last_rejected = true;
            }
        }
    }

    /// The five stages after k1 and before the last of a step of size `h` from (t, x); the
    /// 5th-order solution goes to `y1` (its f, k7, is evaluated by the caller).
    fn stages<S: OdeSystem, const N: usize, const M: usize>(
        sys: &S,
        t: f64,
        x: &[f64; N],
        h: f64,
        work: &mut Workspace<N, M>,
    ) {
        let [k1, k2, k3, k4, k5, k6, _] = &mut work.k;
        let y = &mut work.ytmp;
        for i in 0..N {
            y[i] = x[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, y, k2);
        for i in 0..N {
            y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, y, k3);
        for i in 0..N {
            y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, y, k4);
        for i in 0..N {
            y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, y, k5);
        for i in 0..N {
            y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs(t + h, y, k6);
        for i in 0..N {
            work.y1[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
    }

    /// Locate the zero of event function `i` on the dense output of the step
    /// [t_old, t_old + h] by the Illinois variant of regula falsi, starting from the bracket
    /// (a, ga >= 0), (b, gb < 0). Returns the right end of the final bracket, where g < 0, so
    /// that the event has happened at the returned time. `x_old` is the step's start value.
    #[allow(clippy::too_many_arguments)]
    fn locate<S: OdeSystem, const N: usize, const M: usize>(
        stats: &mut SolverStats,
        sys: &S,
        i: usize,
        a: f64,
        ga: f64,
        b: f64,
        gb: f64,
        h: f64,
        x_old: &[f64; N],
        work: &mut Workspace<N, M>,
    ) -> f64 {
        let t_old = a;
        let tol = 1e-12_f64.max(4.0 * f64::EPSILON * b.abs());
        // ytmp is free here (only the error estimate used it).
        let Workspace { ytmp: xd, rcont, g_tmp, .. } = work;
        super::roots::illinois(a, ga, b, gb, tol, |c| {
            if c == t_old {
                xd.copy_from_slice(x_old);
            } else {
                dense(rcont, t_old, h, c, xd);
            }
            sys.events(c, xd, g_tmp);
            stats.event_evaluations += 1;
            g_tmp[i]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression (found by tests/conformance_fuzz.rs): a decoded integrator with tolerances of
    /// the wrong length made `integrate` panic; `check` refuses it.
    #[test]
    fn check_refuses_a_foreign_integrator() {
        let good = Dopri5::new(3);
        assert_eq!(good.check(3), Ok(()));
        assert!(good.check(4).is_err());
        let mut short = good.clone();
        short.atol.pop();
        assert!(short.check(3).is_err());
        let mut nan = good.clone();
        nan.h = f64::NAN;
        assert!(nan.check(3).is_err());
    }

    /// Harmonic oscillator x'' = -w² x, with event g = x (crossing downward) and g2 = 1 - t.
    struct Osc {
        w: f64,
    }
    impl OdeSystem for Osc {
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -self.w * self.w * x[0];
        }
        fn events(&self, t: f64, x: &[f64], g: &mut [f64]) {
            g[0] = x[0];
            g[1] = 10.0 - t;
        }
    }

    #[test]
    fn fifth_order_accuracy_and_tolerance_proportionality() {
        let sys = Osc { w: 2.0 };
        let mut errs = vec![];
        for &tol in &[1e-6, 1e-9] {
            let mut s = Dopri5::new(2);
            s.set_tolerances(tol, &[tol, tol]);
            let (mut t, mut x) = (0.0, [0.0, 1.0]);
            // x = sin(2t)/2; first downward zero at t = pi/2 (x from + to -).
            let out = s.integrate(&sys, &mut t, &mut x, 1.0, &mut Workspace::<2, 2>::default()).unwrap();
            assert_eq!(out, Outcome::Reached);
            assert_eq!(t, 1.0);
            errs.push((x[0] - (2.0f64).sin() / 2.0).abs());
        }
        assert!(errs[0] < 1e-5, "{errs:?}");
        assert!(errs[1] < 1e-8, "{errs:?}");
        assert!(errs[1] < errs[0] / 30.0, "{errs:?}");
    }

    #[test]
    fn event_located_to_1e_12() {
        let sys = Osc { w: 2.0 };
        let mut s = Dopri5::new(2);
        s.set_tolerances(1e-10, &[1e-12, 1e-12]);
        let (mut t, mut x) = (0.0, [0.0, 1.0]);
        // g0 = x starts at 0 (armed, >= 0) and rises: no event at t = 0.
        let mut work = Workspace::<2, 2>::default();
        let out = s.integrate(&sys, &mut t, &mut x, 3.0, &mut work).unwrap();
        match out {
            Outcome::Event { index, time: te } => {
                assert_eq!(index, 0);
                assert!((te - std::f64::consts::FRAC_PI_2).abs() < 1e-9, "te = {te}");
                assert_eq!(te, t);
                assert!(x[0] < 0.0 && x[0] > -1e-9, "{}", x[0]);
            }
            o => panic!("no event: {o:?}"),
        }
        // Continue: x now < 0 (not armed), next downward crossing at 3 pi / 2 > 3: none.
        let out = s.integrate(&sys, &mut t, &mut x, 3.0, &mut work).unwrap();
        assert_eq!(out, Outcome::Reached);
        let st = s.stats();
        assert!(st.steps > 10 && st.rhs_evaluations > 7 * st.steps / 2);
    }

    /// A start the caller evaluated (`set_start`) gives the same integration, bit for bit, and is
    /// used once.
    #[test]
    fn a_given_start_is_the_computed_one() {
        let sys = Osc { w: 3.0 };
        let (mut a, mut b) = (Dopri5::new(2), Dopri5::new(2));
        let (mut wa, mut wb) = (Workspace::<2, 2>::default(), Workspace::<2, 2>::default());
        let (mut ta, mut xa, mut tb, mut xb) = (0.0, [1.0, 0.5], 0.0, [1.0, 0.5]);
        for end in [0.1, 0.2, 0.3] {
            let (mut dx, mut g) = ([0.0; 2], [0.0; 2]);
            sys.rhs(tb, &xb, &mut dx);
            sys.events(tb, &xb, &mut g);
            wb.set_start(&dx, &g);
            a.integrate(&sys, &mut ta, &mut xa, end, &mut wa).unwrap();
            b.integrate(&sys, &mut tb, &mut xb, end, &mut wb).unwrap();
            assert!(!wb.start_known);
            assert_eq!((ta.to_bits(), xa.map(f64::to_bits)), (tb.to_bits(), xb.map(f64::to_bits)));
        }
        assert_eq!(a, b);
    }

    #[test]
    fn serialized_state_continues_bit_identically() {
        let sys = Osc { w: 5.0 };
        let mut a = Dopri5::new(2);
        a.set_tolerances(1e-8, &[1e-10, 1e-10]);
        let (mut t, mut x) = (0.0, [1.0, 0.0]);
        let mut work = Workspace::<2, 2>::default();
        let _ = a.integrate(&sys, &mut t, &mut x, 0.3, &mut work).unwrap();
        let bytes = postcard::to_allocvec(&a).unwrap();
        let mut b: Dopri5 = postcard::from_bytes(&bytes).unwrap();
        let (mut t2, mut x2) = (t, x);
        let _ = a.integrate(&sys, &mut t, &mut x, 0.7, &mut work).unwrap();
        // A fresh workspace: its contents carry nothing from call to call.
        let _ = b.integrate(&sys, &mut t2, &mut x2, 0.7, &mut Workspace::<2, 2>::default()).unwrap();
        assert_eq!(t.to_bits(), t2.to_bits());
        assert_eq!(x[0].to_bits(), x2[0].to_bits());
        assert_eq!(a, b);
    }
}
