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
        g[0] = 1.0;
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
        g[0] = y[0];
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
            g[0] = 1.0;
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
        integrate(&Riccati(exact_jacobian), &mut t, &mut y, t_end, &mut hh, &s, &mut stats, &mut Kept::new()).unwrap();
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
        g[0] = 1.0;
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
            g[0] = 1.0;
        }
        fn nominal(&self) -> SVector<f64, 1> {
            SVector::from([1.0])
        }
    }
    let (mut t, mut y, mut h, mut stats) = (0.0, SVector::from([1.0]), 0.0, SolverStats::default());
    let out = integrate(&Poisoned, &mut t, &mut y, 10.0, &mut h, &Settings::new(1e-6), &mut stats, &mut Kept::new());
    assert!(matches!(out, Err(SolverError::StepTooSmall { .. }) | Err(SolverError::TooManySteps { .. })), "{out:?}");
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
