//! ClutchHydraulics against independent truth: the analytic valve and piston balances, the
//! plate-pack law, mass conservation, an analytic coil lag, finite-difference Jacobians, and
//! self-convergence against tightened tolerances / communication steps.

use dct_fmu::fmi2::description::Values;
use dct_fmu::fmi2::model::{InstanceContext, LogCategory, Model, ModelLog, StepSettings};
use dct_fmu::generated::clutch_hydraulics::{enums, var, DESCRIPTION};
use dct_fmu::hydraulics::circuit::{ix, State, N};
use dct_fmu::hydraulics::fmu::ClutchHydraulicsFmu;
use dct_fmu::hydraulics::{Circuit, Inputs, Mode, Params, Simulator};
use nalgebra::SMatrix;

#[derive(Default)]
struct Recorder {
    events: Vec<(f64, String)>,
}
impl ModelLog for Recorder {
    fn log(&mut self, category: LogCategory, message: &str) {
        assert_eq!(category, LogCategory::Events);
        // "t = 0.051388744 s: piston contacts ..."
        let t = message.strip_prefix("t = ").and_then(|r| r.split(' ').next()).and_then(|s| s.parse().ok()).unwrap();
        self.events.push((t, message.to_owned()));
    }
}

fn context() -> InstanceContext {
    InstanceContext { instance_name: "clutch1_hydraulics".into(), resource_dir: None }
}

/// An initialised instance with the given current (other values at their start values).
fn instance(current: f64, tweak: impl FnOnce(&mut Values)) -> (ClutchHydraulicsFmu, Values) {
    let mut values = Values::from_start(&DESCRIPTION);
    values.set_real(var::SOLENOID_CURRENT, current);
    tweak(&mut values);
    let mut fmu = ClutchHydraulicsFmu::new(&context()).unwrap();
    fmu.initialize(&mut values, 0.0, &mut Recorder::default()).unwrap();
    (fmu, values)
}

/// Drive the FMU from `t0` in host steps of `dt` up to `t1` with `current(t)` held over each
/// step; `sample(t, values)` after each step.
#[allow(clippy::too_many_arguments)]
fn drive(
    fmu: &mut ClutchHydraulicsFmu,
    values: &mut Values,
    t0: f64,
    t1: f64,
    dt: f64,
    tol: f64,
    current: impl Fn(f64) -> f64,
    log: &mut Recorder,
    mut sample: impl FnMut(f64, &Values),
) {
    let n = ((t1 - t0) / dt).round() as usize;
    for k in 0..n {
        let t = t0 + k as f64 * dt;
        values.set_real(var::SOLENOID_CURRENT, current(t));
        fmu.do_step(values, t, dt, &StepSettings { tolerance: tol }, log).unwrap();
        sample(t0 + (k + 1) as f64 * dt, values);
    }
}

#[test]
fn static_valve_balance_and_steady_state_is_steady() {
    let p = Params::default();
    let a1 = p.closing_feedback_area();
    let a2 = p.opening_feedback_area();
    for k in 0..=15 {
        let i = 0.2 + 0.05 * k as f64;
        let (mut fmu, mut values) = instance(i, |_| {});
        let x = values.real(var::SPOOL_POSITION);
        let pc = values.real(var::CONTROL_PRESSURE);
        let analytic = (p.solenoid_force_gain * i - p.spool_spring_preload - p.spool_spring_stiffness * x) / (a1 - a2);
        assert!((pc - analytic).abs() <= 0.01 * analytic, "i = {i}: P_c = {pc}, balance {analytic}");
        // the clutch sees the control pressure in steady state
        assert!((values.real(var::CLUTCH_PRESSURE) - pc).abs() < 1e-6 * pc);
        assert!(values.real(var::FLOW_TO_CLUTCH).abs() < 1e-12);
        if k % 5 == 0 {
            // steady is steady: 0.5 s at constant input moves nothing beyond tolerance
            let before = values.clone();
            let mut log = Recorder::default();
            drive(&mut fmu, &mut values, 0.0, 0.5, 1e-3, 1e-6, |_| i, &mut log, |_, _| {});
            assert!(log.events.is_empty(), "{:?}", log.events);
            for v in [var::CLUTCH_PRESSURE, var::CONTROL_PRESSURE, var::SUPPLY_GALLERY_PRESSURE, var::OUTLET_PRESSURE] {
                assert!(
                    (values.real(v) - before.real(v)).abs() < 1.0,
                    "pressure moved by {} Pa",
                    values.real(v) - before.real(v)
                );
            }
            assert!((values.real(var::PISTON_POSITION) - before.real(var::PISTON_POSITION)).abs() < 1e-9);
            assert!((values.real(var::SPOOL_POSITION) - before.real(var::SPOOL_POSITION)).abs() < 1e-9);
        }
    }
}

#[test]
fn settled_pressure_from_empty_matches_the_valve_balance() {
    // Not from the steady-state initializer: start empty and let the dynamics settle.
    let p = Params::default();
    for i in [0.2, 0.5, 0.95] {
        let (mut fmu, mut values) = instance(i, |v| v.set_integer(var::INITIAL_STATE, enums::initial_state::EMPTY));
        assert_eq!(values.real(var::CLUTCH_PRESSURE), 0.0);
        assert_eq!(values.real(var::PISTON_POSITION), 0.0);
        let mut log = Recorder::default();
        drive(&mut fmu, &mut values, 0.0, 1.0, 1e-3, 1e-6, |_| i, &mut log, |_, _| {});
        let x = values.real(var::SPOOL_POSITION);
        let analytic = (p.solenoid_force_gain * i - p.spool_spring_preload - p.spool_spring_stiffness * x)
            / p.feedback_area_difference;
        let pc = values.real(var::CONTROL_PRESSURE);
        assert!((pc - analytic).abs() <= 0.01 * analytic, "i = {i}: {pc} vs {analytic}");
        assert!(values.boolean(var::PISTON_CONTACT));
        assert!(log.events.iter().any(|(_, m)| m.contains("contacts the plate pack")));
    }
}

#[test]
fn clamp_force_is_zero_below_the_kiss_point_and_the_piston_balance_above() {
    let p = Params::default();
    let (_, values) = instance(0.0, |_| {});
    let kiss = values.real(var::KISS_POINT_PRESSURE);
    assert!(
        (kiss - (p.return_spring_preload + p.return_spring_stiffness * p.contact_travel) / p.piston_area).abs()
            < 1e-9 * kiss
    );
    let i_kiss = values.real(var::KISS_POINT_CURRENT);
    let mut seen_below = 0;
    let mut seen_above = 0;
    for k in 0..=40 {
        let i = 0.025 * k as f64;
        let (_, values) = instance(i, |_| {});
        let pk = values.real(var::CLUTCH_PRESSURE);
        let xp = values.real(var::PISTON_POSITION);
        let fa = values.real(var::CLAMP_FORCE);
        if pk < kiss * 0.999 {
            seen_below += 1;
            assert_eq!(fa, 0.0, "i = {i}: below the kiss point the clamp force is 0");
            assert!(!values.boolean(var::PISTON_CONTACT));
            assert!(xp <= p.contact_travel);
            // exhausted: below the preload pressure the piston is held on its stop
            if pk * p.piston_area < p.return_spring_preload {
                assert!(values.boolean(var::PISTON_AT_STOP));
                assert_eq!(xp, 0.0);
            }
        } else if pk > kiss * 1.001 {
            seen_above += 1;
            let balance = pk * p.piston_area - p.return_spring_preload - p.return_spring_stiffness * xp;
            assert!((fa - balance).abs() <= 0.005 * balance, "i = {i}: F_A = {fa}, balance {balance}");
            // and the plate-pack law
            let pack = p.plate_pack_stiffness * (xp - p.contact_travel);
            assert!((fa - pack).abs() <= 1e-6 * pack);
            assert!(i > i_kiss * 0.98);
        }
    }
    assert!(seen_below >= 5 && seen_above >= 30, "{seen_below} {seen_above}");
}

/// Fast fill: i_max for 25 ms, then the current for 6.7 bar (docs/MODEL.md §2.4).
fn fast_fill(t: f64) -> f64 {
    let p = Params::default();
    if t < 0.025 - 1e-12 {
        p.max_current
    } else {
        p.current_for_pressure(6.7e5)
    }
}

/// (contact time, P_k at 150 ms, steps, rhs evaluations) of the fast-fill run.
fn fast_fill_run(dt: f64, tol: f64) -> (f64, f64, i32, i32) {
    let (mut fmu, mut values) = instance(0.0, |_| {});
    assert!(values.boolean(var::PISTON_AT_STOP));
    let mut log = Recorder::default();
    let mut pk150 = f64::NAN;
    drive(&mut fmu, &mut values, 0.0, 0.2, dt, tol, fast_fill, &mut log, |t, v| {
        if (t - 0.15).abs() < 1e-9 {
            pk150 = v.real(var::CLUTCH_PRESSURE);
        }
    });
    let contact = log.events.iter().find(|(_, m)| m.contains("contacts the plate pack")).expect("contact").0;
    (contact, pk150, values.integer(var::SOLVER_STEPS), values.integer(var::SOLVER_RHS_EVALUATIONS))
}

#[test]
fn fast_fill_converges_in_tolerance_and_communication_step() {
    let (t_ref, pk_ref, steps, rhs) = fast_fill_run(1e-3, 1e-6);
    println!("fast fill (1e-3 host step, rtol 1e-6): contact at {:.3} ms, P_k(150 ms) = {:.4} bar, {steps} steps, {rhs} RHS in 0.2 s", t_ref * 1e3, pk_ref * 1e-5);
    // Order of W2011's ~100 ms shift preparation (docs/MODEL.md says "roughly 100 ms"; see report).
    assert!(t_ref > 0.03 && t_ref < 0.15, "contact at {t_ref} s");
    // P_k(150 ms) has settled near the commanded 6.7 bar
    assert!((pk_ref - 6.7e5).abs() < 0.05 * 6.7e5, "{pk_ref}");
    for (dt, tol) in [(1e-3, 1e-8), (1e-5, 1e-6)] {
        let (t, pk, _, _) = fast_fill_run(dt, tol);
        println!("  host step {dt:e}, rtol {tol:e}: contact {:.6} ms, P_k(150 ms) = {:.6} bar", t * 1e3, pk * 1e-5);
        assert!((t - t_ref).abs() < 0.005 * t_ref, "contact time {t} vs {t_ref}");
        assert!((pk - pk_ref).abs() < 0.005 * pk_ref, "P_k {pk} vs {pk_ref}");
    }
}

#[test]
fn volume_into_the_clutch_is_swept_volume_plus_compression() {
    let p = Params::default();
    let (mut fmu, mut values) = instance(0.0, |_| {});
    let dt = 1e-5;
    let mut log = Recorder::default();
    let v_k = |v: &Values| p.clutch_dead_volume + p.piston_area * v.real(var::PISTON_POSITION);
    let (mut last_q, mut last_p, mut last_v) =
        (values.real(var::FLOW_TO_CLUTCH), values.real(var::CLUTCH_PRESSURE), v_k(&values));
    let (mut integral_q, mut integral_vdp) = (0.0, 0.0);
    drive(&mut fmu, &mut values, 0.0, 0.12, dt, 1e-7, fast_fill, &mut log, |_, v| {
        let (q, pk, vk) = (v.real(var::FLOW_TO_CLUTCH), v.real(var::CLUTCH_PRESSURE), v_k(v));
        integral_q += 0.5 * (q + last_q) * dt;
        integral_vdp += 0.5 * (vk + last_v) * (pk - last_p);
        (last_q, last_p, last_v) = (q, pk, vk);
    });
    let swept = p.piston_area * values.real(var::PISTON_POSITION);
    let compression = integral_vdp / p.bulk_modulus;
    let inflow = values.real(var::CLUTCH_INFLOW_VOLUME);
    println!("inflow {inflow:e} m3, swept {swept:e} m3, compression {compression:e} m3, trapezoid of flow_to_clutch {integral_q:e} m3");
    assert!(swept > 9e-6);
    // the solver's quadrature agrees with the host-side integral of the output
    assert!((inflow - integral_q).abs() < 1e-4 * inflow);
    // mass (volume) balance of the clutch chamber: dV_in = dV_k + V_k/β dP
    assert!(
        (inflow - swept - compression).abs() < 0.05 * compression,
        "imbalance {:e} vs compression {compression:e}",
        inflow - swept - compression
    );
}

#[test]
fn coil_lag_is_first_order() {
    let tau = 5e-3;
    let (mut fmu, mut values) = instance(0.0, |v| v.set_real(var::COIL_TIME_CONSTANT, tau));
    let mut log = Recorder::default();
    let mut worst: f64 = 0.0;
    drive(
        &mut fmu,
        &mut values,
        0.0,
        0.02,
        1e-4,
        1e-8,
        |_| 0.8,
        &mut log,
        |t, v| {
            let exact = 0.8 * (1.0 - (-t / tau).exp());
            worst = worst.max((v.real(var::COIL_CURRENT) - exact).abs());
        },
    );
    assert!(worst < 1e-6, "coil current off the exponential by {worst}");
}

#[test]
fn jacobian_matches_central_differences() {
    let circuit = Circuit::new(Params::default()).unwrap();
    let inputs0 = Inputs { solenoid_current: 0.0, supply_pressure: 2.5e6 };
    let (y0, mode0) = circuit.steady_state(&inputs0).unwrap();
    let mut sim = Simulator::new(y0, mode0);
    let nominal = circuit.nominal();
    let mut checked = 0;
    let mut clamped = 0;
    let mut t = 0.0;
    for t_check in [0.002, 0.004, 0.012, 0.03, 0.06, 0.09, 0.15] {
        let inputs = Inputs { solenoid_current: fast_fill(t), supply_pressure: 2.5e6 };
        sim.advance(&circuit, &inputs, t, t_check, 1e-8, &mut |_, _| {}).unwrap();
        t = t_check;
        let inputs = Inputs { solenoid_current: fast_fill(t), supply_pressure: 2.5e6 };
        let (y, mode): (State, Mode) = (sim.y, sim.mode);
        let mut jac = SMatrix::<f64, N, N>::zeros();
        circuit.jacobian(&y, &inputs, &mode, &mut jac);
        for c in 0..N {
            let h = 1e-6 * nominal[c].max(y[c].abs()) * if c == ix::X { 0.01 } else { 1.0 };
            let (mut yp, mut ym) = (y, y);
            // a pressure held at the vapour limit sits on the clamp's kink: the Jacobian takes the
            // slope from below there, so difference from below
            let at_clamp = c <= ix::PK && y[c] <= circuit.params.vapour_pressure;
            ym[c] -= h;
            if at_clamp {
                ym[c] -= h;
            } else {
                yp[c] += h;
            }
            let (mut fp, mut fm) = (State::zeros(), State::zeros());
            circuit.rhs(&yp, &inputs, &mode, &mut fp);
            circuit.rhs(&ym, &inputs, &mode, &mut fm);
            let fd = (fp - fm) / (2.0 * h);
            clamped += at_clamp as usize;
            let scale = fd.abs().max().max(jac.column(c).abs().max()).max(1e-300);
            for r in 0..N {
                let err = (fd[r] - jac[(r, c)]).abs();
                assert!(
                    err <= 1e-4 * scale,
                    "t = {t}, mode {mode:?}: d f[{r}]/d y[{c}]: analytic {} vs FD {}",
                    jac[(r, c)],
                    fd[r]
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 7 * N);
    println!("{clamped} columns at the vapour clamp (one-sided differences)");
}

#[test]
fn rerun_is_bit_identical_and_serialized_state_continues_identically() {
    let run = |split: Option<f64>| {
        let (mut fmu, mut values) = instance(0.0, |_| {});
        let mut log = Recorder::default();
        let mut trace = Vec::new();
        let end = split.unwrap_or(0.15);
        drive(&mut fmu, &mut values, 0.0, end, 1e-4, 1e-6, fast_fill, &mut log, |_, v| trace.push(v.real.clone()));
        if split.is_some() {
            // get state -> serialize -> fresh instance -> deserialize -> continue
            let bytes = postcard::to_stdvec(&(&fmu, &values)).unwrap();
            let (mut fmu2, mut values2): (ClutchHydraulicsFmu, Values) = postcard::from_bytes(&bytes).unwrap();
            drive(&mut fmu2, &mut values2, end, 0.15, 1e-4, 1e-6, fast_fill, &mut log, |_, v| {
                trace.push(v.real.clone())
            });
            let ints = values2.integer.clone();
            (trace, ints)
        } else {
            (trace, values.integer.clone())
        }
    };
    let (a, ia) = run(None);
    let (b, ib) = run(None);
    let (c, ic) = run(Some(0.0512)); // mid-run, close to the contact event
                                     // In the settled hold, where the solver's Jacobian and factorisation are carried from step to
                                     // step (the state holds only where they were made: the restored copy rebuilds them).
    let (d, id) = run(Some(0.14));
    assert_eq!(a.len(), 1500);
    assert_eq!(a.len(), c.len());
    assert_eq!(a.len(), d.len());
    for k in 0..a.len() {
        for j in 0..a[k].len() {
            assert_eq!(a[k][j].to_bits(), b[k][j].to_bits(), "rerun differs at sample {k} var {j}");
            assert_eq!(a[k][j].to_bits(), c[k][j].to_bits(), "restored run differs at sample {k} var {j}");
            assert_eq!(a[k][j].to_bits(), d[k][j].to_bits(), "run restored in the hold differs at sample {k} var {j}");
        }
    }
    assert_eq!(ia, ib);
    assert_eq!(ia, ic);
    assert_eq!(ia, id);
}

/// The solver's Jacobian and factorisation are carried across communication points while the
/// circuit is quiet (src/solver/stiff.rs, `Kept`): in the settled hold of the fast fill (current
/// constant, 0.14–0.15 s at 1e-4 s) at most a few Jacobians for 100 communication steps; during
/// the fill itself, where the state moves fast, about one per step or more.
#[test]
fn the_jacobian_is_carried_across_quiet_communication_steps() {
    let (mut fmu, mut values) = instance(0.0, |_| {});
    let mut log = Recorder::default();
    let mut counts = Vec::new();
    drive(&mut fmu, &mut values, 0.0, 0.15, 1e-4, 1e-6, fast_fill, &mut log, |t, v| {
        counts.push((t, v.integer(var::SOLVER_STEPS), v.integer(var::SOLVER_JACOBIAN_EVALUATIONS)))
    });
    let window = |a: usize, b: usize| (counts[b].1 - counts[a].1, counts[b].2 - counts[a].2);
    let (hold_steps, hold_jac) = window(1399, 1499);
    assert!(hold_steps >= 100 && hold_jac <= 5, "hold: {hold_steps} steps, {hold_jac} Jacobians");
    let (fill_steps, fill_jac) = window(0, 300);
    println!("hold 0.14-0.15 s: {hold_steps} steps, {hold_jac} Jacobians; fill 0-0.03 s: {fill_steps} steps, {fill_jac} Jacobians");
    assert!(fill_jac >= 300 && fill_steps > fill_jac, "fill: {fill_steps} steps, {fill_jac} Jacobians");
}

#[test]
fn bad_parameters_are_errors_naming_the_parameter() {
    let mut values = Values::from_start(&DESCRIPTION);
    values.set_real(var::FEEDBACK_CHAMBER_VOLUME, 1e-9);
    let mut fmu = ClutchHydraulicsFmu::new(&context()).unwrap();
    let err = fmu.initialize(&mut values, 0.0, &mut Recorder::default()).unwrap_err();
    assert!(matches!(err, dct_fmu::fmi2::model::ModelError::Error(_)));
    assert!(err.message().contains("feedback_chamber_volume"), "{}", err.message());
}

#[test]
fn every_output_is_free_of_direct_feedthrough() {
    // The XML says dependencies="" for every output: changing inputs after a step must not
    // change any output until the next step.
    let (mut fmu, mut values) = instance(0.5, |_| {});
    let mut log = Recorder::default();
    drive(&mut fmu, &mut values, 0.0, 0.01, 1e-3, 1e-6, |_| 0.5, &mut log, |_, _| {});
    let before = values.clone();
    values.set_real(var::SOLENOID_CURRENT, 0.9);
    values.set_real(var::SUPPLY_PRESSURE, 1.0e6);
    fmu.update_outputs(&mut values);
    for v in DESCRIPTION.variables.iter().filter(|v| v.causality == dct_fmu::fmi2::description::Causality::Output) {
        match v.var_type {
            dct_fmu::fmi2::description::VarType::Real => {
                assert_eq!(values.real[v.index], before.real[v.index], "{}", v.name)
            }
            dct_fmu::fmi2::description::VarType::Integer => {
                assert_eq!(values.integer[v.index], before.integer[v.index])
            }
            _ => assert_eq!(values.boolean[v.index], before.boolean[v.index]),
        }
    }
}

#[test]
fn solver_cost_per_simulated_second() {
    // Report (not a pass/fail criterion beyond sanity): internal steps and RHS evaluations
    // per simulated second of the fast-fill case, and the wall time (debug or release, as run).
    for dt in [1e-3, 1e-4] {
        let (mut fmu, mut values) = instance(0.0, |_| {});
        let mut log = Recorder::default();
        let start = std::time::Instant::now();
        drive(&mut fmu, &mut values, 0.0, 1.0, dt, 1e-6, fast_fill, &mut log, |_, _| {});
        let wall = start.elapsed().as_secs_f64();
        let steps = values.integer(var::SOLVER_STEPS);
        let rhs = values.integer(var::SOLVER_RHS_EVALUATIONS);
        println!(
            "host step {dt:e}: {steps} steps, {} rejected, {rhs} RHS, {} Jacobians per simulated second; wall {:.2} ms ({:.0}x real time, {} build)",
            values.integer(var::SOLVER_REJECTED_STEPS),
            values.integer(var::SOLVER_JACOBIAN_EVALUATIONS),
            wall * 1e3,
            1.0 / wall,
            if cfg!(debug_assertions) { "debug" } else { "release" }
        );
        assert!(steps as f64 >= 1.0 / dt && (steps as f64) < 20.0 / dt + 5000.0);
    }
}

#[test]
fn steady_state_exists_for_every_current_and_low_line_pressure() {
    let circuit = Circuit::new(Params::default()).unwrap();
    for supply in [2.5e6, 1.0e6, 0.0] {
        for k in 0..=20 {
            let inputs = Inputs { solenoid_current: 0.05 * k as f64, supply_pressure: supply };
            let (y, mode) = circuit.steady_state(&inputs).unwrap_or_else(|e| panic!("{e}"));
            let r = circuit.residual(&y, &inputs, &mode);
            assert!(r < 1e-6, "i = {}, P_L = {supply}: residual {r:e}", inputs.solenoid_current);
            // a pressure-reducing valve never exceeds its line pressure
            assert!(y[ix::PK] <= supply + 1.0);
        }
    }
}

/// The static-order sparse factorisation of the iteration matrix (src/solver/lu.rs) on the
/// circuit's own matrices: along the fast fill, in every mode (the pattern must cover each),
/// with and without the coil lag, for step sizes from 1e-9 s to 1e-2 s it must be accepted (no
/// fallback to the dense LU) and solve like the dense partial-pivoting LU.
#[test]
fn sparse_iteration_matrix_factorisation_covers_every_mode_and_matches_the_dense_lu() {
    use dct_fmu::hydraulics::circuit::JACOBIAN_STRUCTURE;
    use dct_fmu::hydraulics::{PistonMode, SpoolMode};
    use dct_fmu::solver::stiff::{Factor, Lu};
    let (mut checked, mut worst) = (0, 0.0f64);
    for coil_time_constant in [0.0, 2e-3] {
        let circuit = Circuit::new(Params { coil_time_constant, ..Params::default() }).unwrap();
        let nominal = circuit.nominal();
        let inputs0 = Inputs { solenoid_current: 0.0, supply_pressure: 2.5e6 };
        let (y0, mode0) = circuit.steady_state(&inputs0).unwrap();
        let mut sim = Simulator::new(y0, mode0);
        let mut t = 0.0;
        for step in 1..=40 {
            let t_next = step as f64 * 0.005;
            let inputs = Inputs { solenoid_current: fast_fill(t), supply_pressure: 2.5e6 };
            sim.advance(&circuit, &inputs, t, t_next, 1e-6, &mut |_, _| {}).unwrap();
            t = t_next;
            let mut f = State::zeros();
            circuit.rhs(&sim.y, &inputs, &sim.mode, &mut f);
            for spool in [SpoolMode::Free, SpoolMode::AtExhaustStop, SpoolMode::AtSupplyStop] {
                for piston in [PistonMode::Free, PistonMode::AtStop] {
                    for contact in [false, true] {
                        let mode = Mode { spool, piston, contact };
                        let mut jac = SMatrix::<f64, N, N>::zeros();
                        circuit.jacobian(&sim.y, &inputs, &mode, &mut jac);
                        assert!(
                            JACOBIAN_STRUCTURE.covers(&jac),
                            "t = {t}, {mode:?}: a Jacobian entry outside the pattern"
                        );
                        if mode != sim.mode {
                            continue;
                        }
                        for h in [1e-9, 1e-7, 1e-5, 1e-3, 1e-2] {
                            let d = 1.0 / h;
                            let sparse = Factor::iteration(d, &jac, Some(&JACOBIAN_STRUCTURE)).unwrap();
                            assert!(sparse.is_sparse(), "t = {t}, h = {h}, {mode:?}: fell back to the dense LU");
                            let (mut xs, mut xd) = (State::zeros(), State::zeros());
                            sparse.solve_into(Some(&JACOBIAN_STRUCTURE), &f, &mut xs);
                            Lu::iteration(d, &jac).unwrap().solve_into(&f, &mut xd);
                            // Each component on its own nominal scale.
                            let scaled = |x: &State| x.component_div(&nominal).abs().max();
                            worst = worst.max(scaled(&(xs - xd)) / scaled(&xd).max(1e-300));
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    println!("{checked} factorisations; largest scaled difference sparse vs dense {worst:e}");
    assert!(worst < 1e-10, "sparse and dense solutions differ by {worst:e}");
}
