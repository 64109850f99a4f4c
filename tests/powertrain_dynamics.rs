//! Powertrain behaviour against independent truth: steady start, clutch handover (lock time
//! independent of the host step, convergent in the tolerance), energy balance, the W2011
//! torque estimate against finite-difference derivatives, no lock chatter, reproducibility.
//!
//! Inputs are sampled at the start of each host step and held (zero-order hold), as an FMI
//! master does. Run with `--nocapture` to see the measured figures.

use dct_fmu::engine_map::EngineMap;
use dct_fmu::powertrain::dynamics::{road_load, X_TWIST_D, X_W_D, X_W_T};
use dct_fmu::powertrain::{ClutchEventKind, ClutchMode, Inputs, Outputs, Powertrain, PowertrainParams, StepReport};

/// The clutch torques [clutch 1, clutch 2].
fn clutch_torques(o: &Outputs) -> [f64; 2] {
    [o.clutch1_torque, o.clutch2_torque]
}

/// The friction energies [clutch 1, clutch 2].
fn friction_energies(o: &Outputs) -> [f64; 2] {
    [o.clutch1_friction_energy, o.clutch2_friction_energy]
}

/// Which clutch is locked [clutch 1, clutch 2].
fn locked(o: &Outputs) -> [bool; 2] {
    [o.clutch1_locked, o.clutch2_locked]
}

/// The torque estimates [clutch 1, clutch 2].
fn torque_estimates(o: &Outputs) -> [f64; 2] {
    [o.clutch1_torque_estimate, o.clutch2_torque_estimate]
}

fn powertrain() -> Powertrain {
    Powertrain::new(PowertrainParams::table1(), EngineMap::default_map()).unwrap()
}

fn f_hold_1000() -> f64 {
    PowertrainParams::table1().force_for_static_capacity(1000.0)
}

/// The handover scenario: from t = 0.1 s clutch 1 ramps from 1000 N.m static capacity to 0 over
/// 50 ms while clutch 2 ramps to the force for 300 N.m kinetic torque and holds it.
fn handover_inputs(t: f64) -> Inputs {
    let p = PowertrainParams::table1();
    let r = ((t - 0.1) / 0.05).clamp(0.0, 1.0);
    Inputs {
        throttle: 0.3,
        clutch1_clamp_force: f_hold_1000() * (1.0 - r),
        clutch2_clamp_force: r * p.force_for_kinetic_torque(300.0),
        road_grade: 0.0,
    }
}

/// Run from 0 to `t_end` with host step `h`; `each` sees (t, powertrain, outputs, report) after
/// every step (and once at t = 0 with an empty report).
fn run(
    pt: &mut Powertrain,
    h: f64,
    tol: f64,
    t_end: f64,
    inputs: impl Fn(f64) -> Inputs,
    mut each: impl FnMut(f64, &Powertrain, &Outputs, &StepReport),
) {
    assert!(pt.initialize(&inputs(0.0), 0.0).is_none());
    each(0.0, pt, &pt.outputs(&inputs(0.0)), &StepReport::default());
    let n = (t_end / h).round() as usize;
    for i in 0..n {
        let t = i as f64 * h;
        let u = inputs(t);
        let rep = pt.step(&u, t, h, tol).unwrap();
        let t1 = (i + 1) as f64 * h;
        each(t1, pt, &pt.outputs(&u), &rep);
    }
}

/// Lock time of clutch 2 and the final outputs of the handover.
fn handover(h: f64, tol: f64, t_end: f64) -> (f64, Outputs, Outputs, Powertrain) {
    let mut pt = powertrain();
    let mut lock = None;
    let (mut first, mut last) = (None, None);
    run(&mut pt, h, tol, t_end, handover_inputs, |_, _, o, rep| {
        for e in &rep.events {
            if e.clutch == 2 && e.kind == ClutchEventKind::Locked && lock.is_none() {
                lock = Some(e.time);
            }
        }
        if first.is_none() {
            first = Some(*o);
        }
        last = Some(*o);
    });
    (lock.expect("clutch 2 never locked"), first.unwrap(), last.unwrap(), pt)
}

#[test]
fn steady_start_has_no_transient() {
    let p = PowertrainParams::table1();
    let map = EngineMap::default_map();
    let u = Inputs { throttle: 0.3, clutch1_clamp_force: f_hold_1000(), clutch2_clamp_force: 0.0, road_grade: 0.0 };
    let mut pt = powertrain();
    let mut max_dev: f64 = 0.0;
    let i_eq =
        (p.engine_inertia + p.drum_inertia) * p.clutch1_gear_ratio.powi(2) + p.transmission_inertia + p.vehicle_inertia;
    run(
        &mut pt,
        1e-3,
        1e-8,
        0.1,
        |_| u,
        |_, pt, o, rep| {
            assert!(rep.events.is_empty(), "{:?}", rep.events);
            assert_eq!(pt.modes()[0], ClutchMode::Locked);
            let quasi_static =
                (p.clutch1_gear_ratio * map.torque(0.3, o.engine_speed) - road_load(&p, o.wheel_speed, 0.0)) / i_eq;
            max_dev = max_dev.max((o.wheel_acceleration - quasi_static).abs());
        },
    );
    println!("steady start: max |wheel acceleration - quasi-static| over 0.1 s = {max_dev:.3e} rad/s2");
    assert!(max_dev < 0.005, "{max_dev}");
}

#[test]
fn weak_initial_clutch_starts_slipping() {
    let mut pt = powertrain();
    let u = Inputs { throttle: 1.0, clutch1_clamp_force: 1000.0, clutch2_clamp_force: 0.0, road_grade: 0.0 };
    let msg = pt.initialize(&u, 0.0).expect("a warning");
    assert!(msg.contains("clutch 1") && msg.contains("starts slipping"), "{msg}");
    assert!(matches!(pt.modes()[0], ClutchMode::Slipping(_)));
}

#[test]
fn handover_lock_time_is_independent_of_host_step_and_converges() {
    let (t_coarse, _, end_coarse, pt) = handover(1e-3, 1e-8, 1.0);
    let (t_fine, _, end_fine, _) = handover(1e-5, 1e-8, 1.0);
    println!(
        "handover: clutch 2 locks at {t_coarse:.6} s (host 1e-3) and {t_fine:.6} s (host 1e-5): \
         difference {:.3e} s",
        (t_coarse - t_fine).abs()
    );
    for end in [&end_coarse, &end_fine] {
        assert!(end.clutch2_locked && !end.clutch1_locked, "{end:?}");
        assert_eq!(end.engaged_gear, 4);
        assert_eq!(end.clutch1_torque, 0.0);
    }
    assert!(matches!(pt.modes()[0], ClutchMode::Slipping(_)));
    assert!(t_coarse > 0.2 && t_coarse < 1.0);
    assert!((t_coarse - t_fine).abs() < 1e-3);

    // Convergence in the tolerance (host step 1e-3 s).
    let times: Vec<f64> = [1e-5, 1e-7, 1e-9, 1e-11].iter().map(|&tol| handover(1e-3, tol, 0.8).0).collect();
    let d: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    println!("lock time vs tolerance 1e-5..1e-11: {times:?}; successive differences {d:?}");
    assert!(d[2] < 1e-7, "{d:?}");
    assert!(d[2] <= d[0], "{d:?}");
}

#[test]
fn energy_balance_over_the_handover() {
    for tol in [1e-7, 1e-10] {
        let (_, o0, o, _) = handover(1e-4, tol, 1.0);
        let supplied = o.engine_work - o.road_load_work;
        let dissipated = o.clutch1_friction_energy + o.clutch2_friction_energy + o.damper_energy;
        let stored = o.kinetic_energy + o.spring_energy - o0.kinetic_energy - o0.spring_energy;
        let residual = supplied - dissipated - stored;
        let rel = residual.abs() / o.engine_work;
        println!(
            "energy (tol {tol:e}): engine {:.3} J, road {:.3} J, friction {:.3} + {:.3} J, dampers {:.4} J, \
             stored {:.3} J, residual {residual:.3e} J = {rel:.2e} of engine work",
            o.engine_work,
            o.road_load_work,
            o.clutch1_friction_energy,
            o.clutch2_friction_energy,
            o.damper_energy,
            stored
        );
        assert!(o.clutch1_friction_energy > 0.0 && o.clutch2_friction_energy > 1000.0);
        assert!(rel < 1e-6, "{rel}");
    }
}

/// docs/MODEL.md §1.4: the friction energy of a clutch never decreases, and a locked clutch adds
/// exactly 0 (the round-off of its slip is not integrated): clutch 1 stays locked for 0.1 s, then
/// hands over to clutch 2, which locks; sampled at every host step.
#[test]
fn friction_energy_never_decreases_and_a_locked_clutch_adds_nothing() {
    let mut pt = powertrain();
    let mut last = [0.0f64; 2];
    let mut locked_since = [None::<f64>; 2];
    let mut energy_at_lock = [0.0f64; 2];
    let mut steps = 0;
    run(&mut pt, 1e-4, 1e-8, 1.0, handover_inputs, |t, _, o, _| {
        for k in 0..2 {
            assert!(
                friction_energies(o)[k] >= last[k],
                "t = {t}: clutch {} friction energy fell {} -> {}",
                k + 1,
                last[k],
                friction_energies(o)[k]
            );
            last[k] = friction_energies(o)[k];
            match (locked(o)[k], locked_since[k]) {
                (true, None) => {
                    locked_since[k] = Some(t);
                    energy_at_lock[k] = friction_energies(o)[k];
                }
                (true, Some(_)) => {
                    assert_eq!(friction_energies(o)[k], energy_at_lock[k], "t = {t}: clutch {} is locked", k + 1)
                }
                (false, _) => locked_since[k] = None,
            }
        }
        steps += 1;
    });
    assert_eq!(energy_at_lock[0], 0.0, "clutch 1 locked from the start: exactly 0 until it slips");
    assert!(last[0] > 0.0 && last[1] > 1000.0, "{last:?}");
    assert!(locked_since[1].is_some() && steps == 10_001);
}

/// W2011 Eqs. 11–13 with the derivatives taken by central differences of the simulated speeds
/// (independent of the model's own right-hand side) must reproduce |T_C| in every mode.
#[test]
fn torque_estimate_equals_clutch_torque_in_every_mode() {
    let p = PowertrainParams::table1();
    let h = 1e-5;
    let mut pt = powertrain();
    let mut hist: Vec<(f64, [f64; 12], Outputs, [ClutchMode; 2])> = Vec::new();
    run(&mut pt, h, 1e-11, 0.9, handover_inputs, |t, pt, o, _| {
        hist.push((t, *pt.state(), *o, pt.modes()));
    });
    let mut checked = [0usize; 3];
    let mut worst = [0.0f64; 3];
    for i in 1..hist.len() - 1 {
        let (t, x, o, modes) = &hist[i];
        let (prev, next) = (&hist[i - 1], &hist[i + 1]);
        // Only where the inputs and modes are the same on both sides (a smooth stretch).
        if prev.3 != *modes || next.3 != *modes || (*t > 0.099 && *t < 0.151) {
            continue;
        }
        let mode = match modes {
            [ClutchMode::Locked, _] => 1,
            [_, ClutchMode::Locked] => 2,
            _ => 0,
        };
        let dw_d = (next.1[X_W_D] - prev.1[X_W_D]) / (2.0 * h);
        let dw_t = (next.1[X_W_T] - prev.1[X_W_T]) / (2.0 * h);
        let t_d = p.damper_stiffness * x[X_TWIST_D] + p.damper_damping * (o.engine_speed - o.drum_speed);
        for k in 0..2 {
            let j = 1 - k;
            let t_cd = -p.drum_inertia * dw_d + t_d - clutch_torques(o)[j];
            let t_ct = (p.transmission_inertia * dw_t + o.output_shaft_torque - p.gear_ratio(j) * clutch_torques(o)[j])
                / p.gear_ratio(k);
            let est = 0.5 * (t_cd.abs() + t_ct.abs());
            let err = (est - clutch_torques(o)[k].abs()).abs();
            worst[mode] = worst[mode].max(err);
            assert!(err < 0.5, "t = {t}, clutch {}: FD estimate {est}, |T_C| {}", k + 1, clutch_torques(o)[k].abs());
            // The output (exact derivatives) agrees to round-off.
            assert!(
                (torque_estimates(o)[k] - clutch_torques(o)[k].abs()).abs()
                    < 1e-8 * clutch_torques(o)[k].abs().max(1.0)
            );
        }
        checked[mode] += 1;
    }
    println!("torque estimate (FD derivatives) max error: open {:.2e}, locked-1 {:.2e}, locked-2 {:.2e} N.m; samples {checked:?}",
        worst[0], worst[1], worst[2]);
    assert!(checked.iter().all(|&c| c > 1000), "{checked:?}");
}

/// With the prescribed handover the post-lock shuffle oscillation (the 6.9 Hz mode of 4th gear)
/// pushes |T_C2| past its 350 N.m static capacity a few times: genuine stick-slip, each
/// phase lasting milliseconds. No event may follow another within 1 ms (that would be
/// numerical chatter). With lock-up as the controller does it (full clamp force once the
/// powertrain reports the lock), clutch 2 must stay locked with no further event.
#[test]
fn no_lock_chatter_after_lock() {
    let mut pt = powertrain();
    let mut times = vec![];
    run(&mut pt, 1e-4, 1e-8, 1.5, handover_inputs, |_, _, _, rep| {
        times.extend(rep.events.iter().filter(|e| e.kind != ClutchEventKind::SlipReversed).map(|e| e.time));
    });
    let min_gap = times.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    println!("raw handover: {} lock/break-away events, closest two {min_gap:.4} s apart", times.len());
    assert!(min_gap > 1e-3, "{times:?}");

    let mut pt = powertrain();
    let h = 1e-4;
    pt.initialize(&handover_inputs(0.0), 0.0);
    let mut locked_at = None;
    let mut events_after = 0;
    for i in 0..15_000 {
        let t = i as f64 * h;
        let mut u = handover_inputs(t);
        if locked_at.is_some() {
            u.clutch2_clamp_force = f_hold_1000();
        }
        let rep = pt.step(&u, t, h, 1e-8).unwrap();
        let o = pt.outputs(&u);
        if locked_at.is_some() {
            events_after += rep.events.len();
            assert!(o.clutch2_locked, "clutch 2 unlocked at t = {t}");
        } else if o.clutch2_locked {
            locked_at = Some(t);
        }
    }
    assert!(locked_at.is_some());
    assert_eq!(events_after, 0);
    // Clutch 1 broke away, clutch 2 locked: nothing else counted.
    assert_eq!(pt.outputs(&handover_inputs(1.5)).clutch_events, 2);
}

#[test]
fn reruns_and_restored_states_are_bit_identical() {
    let (h, tol) = (1e-3, 1e-7);
    let (_, _, a, pa) = handover(h, tol, 1.0);
    let (_, _, b, pb) = handover(h, tol, 1.0);
    assert_eq!(pa, pb);
    assert_eq!(format!("{a:?}"), format!("{b:?}"));

    // Serialize at t = 0.4 s (mid inertia phase), restore, continue.
    let mut pt = powertrain();
    run(&mut pt, h, tol, 0.4, handover_inputs, |_, _, _, _| {});
    let saved = postcard::to_allocvec(&pt).unwrap();
    let mut restored: Powertrain = postcard::from_bytes(&saved).unwrap();
    assert_eq!(restored, pt);
    for i in 400..1000 {
        let t = i as f64 * h;
        let u = handover_inputs(t);
        let r1 = pt.step(&u, t, h, tol).unwrap();
        let r2 = restored.step(&u, t, h, tol).unwrap();
        assert_eq!(r1, r2);
    }
    assert_eq!(restored, pa);
    assert_eq!(pt, pa);
}
