//! Shift controller against independent plants: the real Powertrain (ideal actuation) in a Rust
//! co-simulation loop, the ClutchHydraulics steady state for the current map, and scripted
//! inputs for the sampling (zero-order hold) and the request logic.
//!
//! The controller is driven through its FMU binding (`Model` + `Values`), so the sample placement
//! inside do_step is what is tested. Run with `--nocapture` to see the measured figures;
//! `CTRL_DUMP=name` writes a CSV trace of every closed-loop run to /tmp/ctrl_name_N.csv.
//! Calibration sweeps over the assembled system: `python -m dct sweep` (docs/SWEEPS.md).

mod controller_plant;

use controller_plant::{plant_inputs, set_plant_outputs};
use dct_fmu::controller::fmu::ShiftControllerFmu;
use dct_fmu::controller::{ControllerParams, Phase};
use dct_fmu::engine_map::EngineMap;
use dct_fmu::fmi2::description::Values;
use dct_fmu::fmi2::model::{InstanceContext, LogCategory, Model, ModelLog, StepSettings};
use dct_fmu::generated::shift_controller::{enums, var};
use dct_fmu::hydraulics::circuit::{Circuit, Inputs as HydInputs};
use dct_fmu::hydraulics::params::Params as HydParams;
use dct_fmu::powertrain::{ClutchEventKind, Outputs as PtOutputs, Powertrain, PowertrainParams};

#[derive(Debug, Default)]
struct Collect(Vec<(LogCategory, String)>);
impl ModelLog for Collect {
    fn log(&mut self, category: LogCategory, message: &str) {
        self.0.push((category, message.to_string()));
    }
}
impl Collect {
    fn events(&self) -> Vec<&str> {
        self.0.iter().filter(|(c, _)| *c == LogCategory::Events).map(|(_, s)| s.as_str()).collect()
    }
    fn warnings(&self) -> Vec<&str> {
        self.0.iter().filter(|(c, _)| *c == LogCategory::Warning).map(|(_, s)| s.as_str()).collect()
    }
}

static DUMP_ID: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

const SETTINGS: StepSettings = StepSettings { tolerance: 1e-7 };

fn controller(configure: impl FnOnce(&mut Values)) -> (ShiftControllerFmu, Values, Collect) {
    let ctx = InstanceContext { instance_name: "ctrl".into(), resource_dir: None };
    let mut m = ShiftControllerFmu::new(&ctx).unwrap();
    let mut v = Values::from_start(ShiftControllerFmu::description());
    configure(&mut v);
    let mut log = Collect::default();
    m.initialize(&mut v, 0.0, &mut log).unwrap();
    (m, v, log)
}

/// Every output and calculated parameter is finite.
fn outputs_finite(v: &Values) -> bool {
    use dct_fmu::fmi2::description::{Causality, VarType};
    ShiftControllerFmu::description()
        .variables
        .iter()
        .filter(|x| {
            x.var_type == VarType::Real && matches!(x.causality, Causality::Output | Causality::CalculatedParameter)
        })
        .all(|x| v.real[x.index].is_finite())
}

fn ideal(v: &mut Values) {
    v.set_integer(var::ACTUATION, enums::actuation::IDEAL);
}

/// What a closed-loop run with the real powertrain (ideal actuation) measured.
#[derive(Debug)]
struct Run {
    command: f64,
    torque_phase: f64,
    inertia_phase: f64,
    lockup: f64,
    /// First lock of clutch 2 in the plant.
    plant_lock: Option<f64>,
    /// Clutch events of the plant after that lock (chatter).
    events_after_lock: usize,
    /// Peak-to-peak wheel acceleration in the 0.3 s after the plant lock.
    pp_after_lock: f64,
    final_gear: i32,
    final_phase: i32,
    final_locked: [bool; 2],
    finite: bool,
    balancing_samples: usize,
    /// Throttle and engine-torque demand samples (t, throttle) in the inertia phase.
    min_throttle_inertia: f64,
    log: Collect,
}

/// Master loop: at each communication point the controller gets the plant outputs, both step
/// over [t, t + h] (Jacobi: the plant sees the controller outputs of the point, which stem from
/// samples before t).
fn closed_loop(h: f64, t_end: f64, configure: impl FnOnce(&mut Values)) -> Run {
    let (mut c, mut v, mut log) = controller(|v| {
        ideal(v);
        configure(v);
    });
    let mut pt = Powertrain::new(PowertrainParams::table1(), EngineMap::default_map()).unwrap();
    let mut u = plant_inputs(&v);
    assert!(pt.initialize(&u, 0.0).is_none());
    let n = (t_end / h).round() as usize;
    let mut plant_lock = None;
    let mut events_after_lock = 0;
    let mut acc = Vec::new();
    let mut finite = true;
    let mut balancing_samples = 0;
    let mut min_throttle_inertia = 1.0f64;
    let mut dump = std::env::var("CTRL_DUMP").ok().map(|name| {
        let f = std::fs::File::create(format!(
            "/tmp/ctrl_{name}_{}.csv",
            DUMP_ID.fetch_add(1, std::sync::atomic::Ordering::SeqCst)
        ))
        .unwrap();
        std::io::BufWriter::new(f)
    });
    for i in 0..n {
        let t = i as f64 * h;
        let o = pt.outputs(&u);
        set_plant_outputs(&mut v, &o);
        c.update_outputs(&mut v);
        u = plant_inputs(&v);
        c.do_step(&mut v, t, h, &SETTINGS, &mut log).unwrap();
        let report = pt.step(&u, t, h, 1e-7).unwrap();
        u = plant_inputs(&v);
        for e in &report.events {
            if plant_lock.is_some() && e.kind != ClutchEventKind::SlipReversed {
                events_after_lock += 1;
            }
            if plant_lock.is_none() && e.clutch == 2 && e.kind == ClutchEventKind::Locked {
                plant_lock = Some(e.time);
            }
        }
        let o = pt.outputs(&u);
        let t1 = (i + 1) as f64 * h;
        acc.push((t1, o.wheel_acceleration));
        finite &= outputs_finite(&v) && o.wheel_acceleration.is_finite() && o.engine_speed.is_finite();
        if v.boolean(var::TORQUE_BALANCING_ACTIVE) {
            balancing_samples += 1;
        }
        if let Some(f) = dump.as_mut() {
            dump_row(f, t1, &v, &o);
        }
        if v.integer(var::SHIFT_PHASE) == 3 {
            min_throttle_inertia = min_throttle_inertia.min(v.real(var::THROTTLE));
        }
    }
    let o = pt.outputs(&u);
    let pp_after_lock = plant_lock.map_or(f64::NAN, |tl| {
        let w: Vec<f64> = acc.iter().filter(|(t, _)| *t > tl && *t <= tl + 0.3).map(|(_, a)| *a).collect();
        w.iter().cloned().fold(f64::MIN, f64::max) - w.iter().cloned().fold(f64::MAX, f64::min)
    });
    Run {
        command: v.real(var::SHIFT_COMMAND_TIME),
        torque_phase: v.real(var::TORQUE_PHASE_START_TIME),
        inertia_phase: v.real(var::INERTIA_PHASE_START_TIME),
        lockup: v.real(var::LOCKUP_START_TIME),
        plant_lock,
        events_after_lock,
        pp_after_lock,
        final_gear: v.integer(var::CURRENT_GEAR),
        final_phase: v.integer(var::SHIFT_PHASE),
        final_locked: [o.clutch1_locked, o.clutch2_locked],
        finite,
        balancing_samples,
        min_throttle_inertia,
        log,
    }
}

/// One row of the CTRL_DUMP trace (time, phase, throttle, slip, speed error, torques, acceleration).
fn dump_row(f: &mut impl std::io::Write, t1: f64, v: &Values, o: &PtOutputs) {
    writeln!(
        f,
        "{t1:.5},{},{:.4},{:.3},{:.3},{:.3},{:.2},{:.2},{:.2},{:.2},{:.2},{:.2},{:.3}",
        v.integer(var::SHIFT_PHASE),
        v.real(var::THROTTLE),
        o.clutch2_slip_speed,
        v.real(var::ENGINE_SPEED_REFERENCE) - o.engine_speed,
        o.engine_speed,
        v.real(var::ENGINE_TORQUE_DEMAND),
        o.engine_torque,
        o.clutch1_torque,
        o.clutch2_torque,
        o.wheel_acceleration,
        o.output_shaft_torque,
        v.real(var::TARGET_CLUTCH_TORQUE)
    )
    .unwrap();
}

fn report(name: &str, r: &Run) {
    println!(
        "{name}: command {:.3} s, torque phase {:.3} s (+{:.0} ms), inertia {:.3} s (+{:.0} ms), lock-up {:.3} s (inertia {:.0} ms), \
         plant lock {:?}, shift duration {:.0} ms, post-lock-up p-p {:.2} rad/s2, events after lock {}, balancing samples {}, min throttle {:.3}",
        r.command,
        r.torque_phase,
        1e3 * (r.torque_phase - r.command),
        r.inertia_phase,
        1e3 * (r.inertia_phase - r.torque_phase),
        r.lockup,
        1e3 * (r.lockup - r.inertia_phase),
        r.plant_lock,
        1e3 * (r.lockup - r.command),
        r.pp_after_lock,
        r.events_after_lock,
        r.balancing_samples,
        r.min_throttle_inertia
    );
}

fn check_completed(name: &str, r: &Run) {
    assert!(r.finite, "{name}: NaN");
    assert_eq!(r.final_gear, 4, "{name}");
    assert_eq!(r.final_phase, 0, "{name}");
    assert_eq!(r.final_locked, [false, true], "{name}: clutch 2 locked, clutch 1 open");
    let lock = r.plant_lock.expect("clutch 2 locks");
    assert!(lock - 2.0 < 0.6, "{name}: lock {lock} s more than 0.6 s after the command");
    assert!(r.lockup - 2.0 < 0.6, "{name}");
    assert_eq!(r.events_after_lock, 0, "{name}: lock-flag chatter after lock-up");
}

/// Torque balancing acts before lock-up, lengthens the inertia phase and at least halves the
/// post-lock-up oscillation of the speed strategy.
fn balancing_pays(speed: &Run, balanced: &Run) {
    assert!(
        balanced.balancing_samples > 200,
        "balancing must act before lock-up ({} host steps)",
        balanced.balancing_samples
    );
    assert!(balanced.plant_lock > speed.plant_lock, "balancing lengthens the inertia phase");
    assert!(
        balanced.pp_after_lock < 0.5 * speed.pp_after_lock,
        "speed_torque p-p {} must be below half the speed p-p {}",
        balanced.pp_after_lock,
        speed.pp_after_lock
    );
}

#[test]
fn ideal_shift_with_the_real_powertrain() {
    let speed = closed_loop(1e-4, 3.0, |_| {});
    report("ideal speed, estimate", &speed);
    check_completed("speed", &speed);
    // Phase timing: preparation 0.1 s, torque phase 50 ms (1 ms samples).
    assert!((speed.command - 2.0).abs() < 1e-9);
    assert!((speed.torque_phase - speed.command - 0.1).abs() < 1e-9);
    assert!((speed.inertia_phase - speed.torque_phase - 0.05).abs() < 1e-9);
    let events = speed.log.events();
    let phases: Vec<&str> = events.iter().filter(|e| e.starts_with("phase ")).copied().collect();
    assert_eq!(
        phases[..4],
        [
            "phase 1 (preparation) at t=2.000 s",
            "phase 2 (torque phase) at t=2.100 s",
            "phase 3 (inertia phase) at t=2.150 s"
        ][..]
            .iter()
            .copied()
            .chain(std::iter::once(phases[3]))
            .collect::<Vec<_>>()[..]
    );
    assert!(phases[3].starts_with("phase 4 (lock-up)") && phases[4].starts_with("phase 0 (steady)"), "{phases:?}");
    assert!(speed.log.warnings().is_empty(), "{:?}", speed.log.warnings());

    // The speed strategy ends the inertia phase with the engine near its drag torque and restores
    // the driver's torque after lock-up at torque_restoration_rate: the restoration rings the
    // 6.9 Hz 4th-gear mode. Torque balancing restores it before lock-up, while the slipping clutch
    // still isolates the driveline, and the lock-up is nearly torque-continuous (W2011 Fig. 12).
    // (Single runs: the distributions over the lock instant are `python -m dct study findings`.)
    let balanced = closed_loop(1e-4, 3.0, |v| v.set_integer(var::STRATEGY, enums::strategy::SPEED_TORQUE));
    report("ideal speed_torque, estimate", &balanced);
    check_completed("speed_torque", &balanced);
    balancing_pays(&speed, &balanced);

    // The on-coming active damping (ideal actuation only) takes the remaining 38 Hz ripple out of
    // the inertia phase; balancing still cuts the post-lock-up oscillation.
    let damped = |v: &mut Values| v.set_real(var::ONCOMING_DAMPING_GAIN, 2.0);
    let speed_d = closed_loop(1e-4, 3.0, damped);
    report("ideal speed, estimate, damping 2", &speed_d);
    check_completed("speed damped", &speed_d);
    let balanced_d = closed_loop(1e-4, 3.0, |v| {
        damped(v);
        v.set_integer(var::STRATEGY, enums::strategy::SPEED_TORQUE);
    });
    report("ideal speed_torque, estimate, damping 2", &balanced_d);
    check_completed("speed_torque damped", &balanced_d);
    balancing_pays(&speed_d, &balanced_d);

    // W2011 Fig. 10: the 300 N.m fixed target, no preparation, the torque stepped back at lock-up.
    let fig10 = |v: &mut Values| {
        v.set_integer(var::TARGET_TORQUE_MODE, enums::target_torque_mode::FIXED);
        v.set_real(var::PREPARATION_TIME, 0.0);
        v.set_real(var::TORQUE_RESTORATION_RATE, 0.0);
    };
    let fixed = closed_loop(1e-4, 3.0, fig10);
    report("ideal speed, fixed 300 N.m (W2011 Fig. 10)", &fixed);
    check_completed("fixed", &fixed);
    assert!((fixed.torque_phase - fixed.command).abs() < 1e-9, "no preparation with ideal actuators");
    let fixed_d = closed_loop(1e-4, 3.0, |v| {
        damped(v);
        fig10(v);
    });
    report("ideal speed, fixed 300 N.m, damping 2", &fixed_d);
    check_completed("fixed damped", &fixed_d);
}

#[test]
fn shift_by_requested_gear() {
    let r = closed_loop(1e-3, 1.5, |v| v.set_real(var::SHIFT_START_TIME, -1.0));
    assert_eq!(r.final_gear, 3);
    assert_eq!(r.command, -1.0);
    // Request 4th at t = 0.5 s through the input.
    let (mut c, mut v, _) = controller(|v| {
        ideal(v);
        v.set_real(var::SHIFT_START_TIME, -1.0);
    });
    let mut pt = Powertrain::new(PowertrainParams::table1(), EngineMap::default_map()).unwrap();
    let mut u = plant_inputs(&v);
    assert!(pt.initialize(&u, 0.0).is_none());
    let h = 1e-3;
    let mut log = Collect::default();
    for i in 0..1500 {
        let t = i as f64 * h;
        set_plant_outputs(&mut v, &pt.outputs(&u));
        v.set_integer(var::REQUESTED_GEAR, if t >= 0.5 - 1e-9 { 4 } else { 3 });
        c.do_step(&mut v, t, h, &SETTINGS, &mut log).unwrap();
        pt.step(&u, t, h, 1e-7).unwrap();
        u = plant_inputs(&v);
    }
    assert!((v.real(var::SHIFT_COMMAND_TIME) - 0.5).abs() < 1e-9);
    assert_eq!(v.integer(var::CURRENT_GEAR), 4);
    assert!(pt.outputs(&u).clutch2_locked);
    assert!(
        log.events().iter().any(|e| e.starts_with("requested_gear: upshift 3->4 at t=0.500 s")),
        "{:?}",
        log.events()
    );
    // A 4 -> 3 request afterwards starts a downshift (tests/downshifts.rs runs them through).
    v.set_integer(var::REQUESTED_GEAR, 3);
    c.do_step(&mut v, 1.5, h, &SETTINGS, &mut log).unwrap();
    assert_eq!(v.integer(var::SHIFT_PHASE), 1);
    assert_eq!(v.integer(var::TARGET_GEAR), 3);
    assert!(log.warnings().is_empty(), "{:?}", log.0);
}

/// Scripted inputs that change only at multiples of 5 ms (so every host step sees the same
/// input at every sample); a slip that falls linearly in the inertia phase.
fn scripted(t: f64) -> [f64; 4] {
    let k = (t / 5e-3 + 1e-9).floor() * 5e-3;
    let w_t = 69.44 + 5.0 * k;
    let slip = if k < 2.15 {
        4.443 * w_t - 3.3912 * w_t
    } else {
        ((4.443 - 3.3912) * w_t * (1.0 - (k - 2.15) / 0.25)).max(-1.0)
    };
    [3.3912 * w_t + slip, 3.3912 * w_t + slip, w_t, 172.0]
}

fn scripted_run(h: f64, t_end: f64) -> Vec<(f64, Vec<f64>, i32)> {
    let (mut c, mut v, mut log) = controller(|v| v.set_real(var::SHIFT_START_TIME, 2.0));
    let n = (t_end / h).round() as usize;
    let mut out = Vec::new();
    for i in 0..n {
        let t = i as f64 * h;
        let [we, wd, wt, est] = scripted(t);
        v.set_real(var::ENGINE_SPEED, we);
        v.set_real(var::DRUM_SPEED, wd);
        v.set_real(var::TRANSMISSION_SPEED, wt);
        v.set_real(var::CLUTCH1_TORQUE_ESTIMATE, est);
        v.set_real(var::ENGINE_TORQUE, 207.0);
        // A pressure that follows the phase with a lag, changing only on the 5 ms grid.
        let k = (t / 5e-3 + 1e-9).floor() * 5e-3;
        v.set_real(
            var::CLUTCH2_PRESSURE,
            if k < 2.1 { 1.3e5 } else { 1.3e5 + 5e5 * (1.0 - (-(k - 2.1) / 0.02).exp()) },
        );
        c.do_step(&mut v, t, h, &SETTINGS, &mut log).unwrap();
        let t1 = (i + 1) as f64 * h;
        let reals = [
            var::CLUTCH1_SOLENOID_CURRENT,
            var::CLUTCH2_SOLENOID_CURRENT,
            var::THROTTLE,
            var::TARGET_CLUTCH_TORQUE,
            var::CLUTCH1_FORCE_COMMAND,
            var::CLUTCH2_FORCE_COMMAND,
        ];
        out.push((t1, reals.iter().map(|&r| v.real(r)).collect(), v.integer(var::SHIFT_PHASE)));
    }
    out
}

#[test]
fn zero_order_hold_independent_of_the_host_step() {
    let fine = scripted_run(1e-4, 2.6);
    let coarse = scripted_run(5e-3, 2.6);
    // With the fine host step the outputs change only right after a sample instant: within
    // (t_k, t_k + 1 ms) all values equal those at t_k + 1e-4.
    for w in fine.windows(2) {
        let (t0, t1) = (w[0].0, w[1].0);
        let k0 = ((t0 - 1e-4) / 1e-3 + 1e-6).floor();
        let k1 = ((t1 - 1e-4) / 1e-3 + 1e-6).floor();
        if k0 == k1 {
            assert_eq!(w[0].1, w[1].1, "outputs changed between samples at t={t1}");
        }
    }
    // Same output samples at the common communication points.
    let mut compared = 0;
    let mut phases = std::collections::BTreeSet::new();
    for (t, vals, phase) in &coarse {
        let j = (t / 1e-4).round() as usize - 1;
        assert!((fine[j].0 - t).abs() < 1e-9);
        assert_eq!(&fine[j].1, vals, "at t={t}");
        assert_eq!(fine[j].2, *phase, "at t={t}");
        phases.insert(*phase);
        compared += 1;
    }
    assert!(compared > 500);
    assert_eq!(phases.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3, 4], "the scripted run covers every phase");
}

/// Scripted plant inputs of steady driving in 3rd at 80 km/h, clutch 1 carrying `clutch1_estimate`.
fn steady_in_3rd(v: &mut Values, clutch1_estimate: f64) {
    v.set_real(var::TRANSMISSION_SPEED, 69.4);
    v.set_real(var::DRUM_SPEED, 308.5);
    v.set_real(var::ENGINE_SPEED, 308.5);
    v.set_real(var::CLUTCH1_TORQUE_ESTIMATE, clutch1_estimate);
}

#[test]
fn samples_are_placed_inside_large_and_odd_steps() {
    // Host step 2.5 ms (not a multiple of the sample period): phase starts stay on the 1 ms grid.
    let (mut c, mut v, mut log) = controller(|v| v.set_real(var::SHIFT_START_TIME, 0.0105));
    let h = 2.5e-3;
    for i in 0..100 {
        let t = i as f64 * h;
        steady_in_3rd(&mut v, 172.0);
        c.do_step(&mut v, t, h, &SETTINGS, &mut log).unwrap();
    }
    assert_eq!(c.controller().unwrap().samples(), 250);
    assert!((v.real(var::SHIFT_COMMAND_TIME) - 0.011).abs() < 1e-12, "{}", v.real(var::SHIFT_COMMAND_TIME));
    assert!((v.real(var::TORQUE_PHASE_START_TIME) - 0.111).abs() < 1e-12);
    assert!((v.real(var::INERTIA_PHASE_START_TIME) - 0.161).abs() < 1e-12);
    // A 1e-4 host step: a 25 ms fast-fill current lasts exactly 25 samples (pinned: the default is 38 ms).
    let (mut c, mut v, mut log) = controller(|v| {
        v.set_real(var::SHIFT_START_TIME, 0.0);
        v.set_real(var::FAST_FILL_TIME, 0.025);
    });
    let mut fill_steps = 0;
    for i in 0..2000 {
        let t = i as f64 * 1e-4;
        steady_in_3rd(&mut v, 172.0);
        c.do_step(&mut v, t, 1e-4, &SETTINGS, &mut log).unwrap();
        if v.real(var::CLUTCH2_SOLENOID_CURRENT) == 1.0 && v.integer(var::SHIFT_PHASE) == 1 {
            fill_steps += 1;
        }
    }
    assert_eq!(fill_steps, 250, "25 ms of fast fill at 1e-4 host steps");
}

/// T_avg,off is the engaged clutch's torque estimate low-pass filtered while steady: a driveline
/// ringing at 5.6 Hz (the 3rd-gear mode) with ±100 N.m around 165 N.m does not set the shift's
/// torques (the first-order filter's gain at 5.6 Hz is 1/7.1 for 0.2 s); with the filter off the
/// estimate at the command is taken as it is.
#[test]
fn offgoing_torque_is_filtered_against_driveline_ringing() {
    let ringing = |t: f64| 165.0 + 100.0 * (2.0 * std::f64::consts::PI * 5.6 * t).sin();
    let sampled = |filter: f64| {
        let (mut c, mut v, mut log) = controller(|v| {
            v.set_real(var::SHIFT_START_TIME, 2.0);
            v.set_real(var::TORQUE_ESTIMATE_FILTER_TIME, filter);
        });
        let h = 1e-3;
        for i in 0..2001 {
            let t = i as f64 * h;
            steady_in_3rd(&mut v, ringing(t));
            c.do_step(&mut v, t, h, &SETTINGS, &mut log).unwrap();
        }
        assert!((v.real(var::SHIFT_COMMAND_TIME) - 2.0).abs() < 1e-9);
        v.real(var::SAMPLED_OFFGOING_TORQUE)
    };
    let filtered = sampled(0.2);
    assert!((filtered - 165.0).abs() < 100.0 / 7.1 + 1.0, "filtered T_avg,off {filtered}");
    assert_eq!(sampled(0.0), ringing(2.0), "no filter: the estimate at the command");
}

#[test]
fn zero_and_stale_inputs_at_t0() {
    // Every input 0 (requested_gear too) at t0 and for a while, then valid plant values.
    let (mut c, mut v, mut log) = controller(|v| {
        v.set_real(var::SHIFT_START_TIME, 0.0);
        v.set_real(var::ACCELERATOR_PEDAL, 0.0);
        v.set_integer(var::REQUESTED_GEAR, 0);
    });
    for k in [var::THROTTLE, var::CLUTCH1_SOLENOID_CURRENT, var::CLUTCH1_FORCE_COMMAND] {
        assert!(v.real(k).is_finite());
    }
    for i in 0..1000 {
        let t = i as f64 * 1e-3;
        if i >= 3 {
            v.set_integer(var::REQUESTED_GEAR, 3);
            v.set_real(var::ACCELERATOR_PEDAL, 0.3);
        }
        if i == 5 {
            v.set_real(var::ENGINE_SPEED, f64::NAN);
        }
        c.do_step(&mut v, t, 1e-3, &SETTINGS, &mut log).unwrap();
        assert!(outputs_finite(&v), "NaN at t={t}");
        assert!((0.0..=1.0).contains(&v.real(var::THROTTLE)));
    }
    // The time trigger at t0 shifted with fallback torques; requested_gear 0 did not start a
    // shift of its own and was warned about once.
    let warnings = log.warnings();
    assert_eq!(warnings.iter().filter(|w| w.contains("requested_gear = 0")).count(), 1, "{warnings:?}");
    assert_eq!(warnings.iter().filter(|w| w.contains("speeds are all 0")).count(), 1, "{warnings:?}");
    assert_eq!(warnings.iter().filter(|w| w.contains("non-finite")).count(), 1, "{warnings:?}");
    assert_eq!(log.events().iter().filter(|e| e.contains("upshift")).count(), 1);
    assert!(v.real(var::TARGET_CLUTCH_TORQUE) > 0.0);

    // With the time trigger disabled, a 0 requested_gear never shifts.
    let (mut c, mut v, mut log) = controller(|v| {
        v.set_real(var::SHIFT_START_TIME, -1.0);
        v.set_integer(var::REQUESTED_GEAR, 0);
    });
    for i in 0..500 {
        c.do_step(&mut v, i as f64 * 1e-3, 1e-3, &SETTINGS, &mut log).unwrap();
    }
    assert_eq!(v.integer(var::SHIFT_PHASE), 0);
    assert_eq!(v.integer(var::CURRENT_GEAR), 3);
    assert_eq!(v.real(var::SHIFT_COMMAND_TIME), -1.0);
}

#[test]
fn current_map_inverts_the_hydraulic_steady_state() {
    let p = ControllerParams::default();
    let circuit = Circuit::new(HydParams::default()).unwrap();
    let pt = PowertrainParams::table1();
    for torque in [50.0, 150.0, 250.0, 300.0, 350.0, 500.0] {
        let pressure = p.pressure_for_torque(torque, p.kinetic_friction_coefficient);
        let current = p.current_for_pressure(pressure);
        let inputs = HydInputs { solenoid_current: current, supply_pressure: 2.5e6 };
        let (y, mode) = circuit.steady_state(&inputs).unwrap();
        let o = circuit.outputs(&y, &inputs, &mode, &Default::default());
        let achieved = pt.kinetic_torque(o.clamp_force);
        println!(
            "map: {torque:.0} N.m -> {:.3} bar -> {current:.4} A -> {:.1} N -> {achieved:.1} N.m",
            pressure * 1e-5,
            o.clamp_force
        );
        assert!((achieved / torque - 1.0).abs() < 0.02, "{torque} N.m commanded, {achieved} N.m steady");
    }
}

#[test]
fn phase_enum_values() {
    assert_eq!(Phase::TorquePhase as i32, 2);
    assert_eq!(Phase::LockUp as i32, 4);
}
