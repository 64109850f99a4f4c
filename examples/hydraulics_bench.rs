//! Benchmark of the ClutchHydraulics FMU (one core). Not a test: it prints numbers.
//!
//! Case: fast fill + hold (i = i_max for 25 ms, then the near-null current for 6.7 bar) from the
//! exhausted steady state, 1 s simulated, default tolerance 1e-6 unless stated.
//!
//! * simulated seconds per wall second at communication steps 1e-4 and 1e-3 s, (a) through the
//!   FMU's `Model` implementation and (b) through the C ABI (`fmi2Instantiate` … `fmi2DoStep`,
//!   `fmi2SetReal`/`fmi2GetReal` every step: the generic FMI layer, value checks, logging
//!   checks included); best of 5 runs, wall time on a shared machine is noisy;
//! * internal steps (accepted + rejected) and RHS evaluations per simulated second;
//! * the ratio against an explicit fixed-step classical RK4 integration of the same equations
//!   (same `Circuit::rhs`, same events applied at the end of the step in which they occur) at
//!   equal accuracy. Accuracy of a run = the largest deviation of P_k, sampled every 1 ms over
//!   [0, 0.2] s (fill, contact, pressure rise), from a reference (the FMU at rtol 1e-10,
//!   communication step 1e-5), relative to the largest P_k; "equal accuracy" = the largest RK4
//!   step whose error is not larger than the FMU's at 1e-3 s / rtol 1e-6. The contact time
//!   error is printed too.
//!
//! cargo run --release --example hydraulics_bench
use std::time::Instant;

use dct_fmu::fmi2::description::Values;
use dct_fmu::fmi2::model::{InstanceContext, LogCategory, Model, ModelLog, StepSettings};
use dct_fmu::generated::clutch_hydraulics::{var, vr, DESCRIPTION};
use dct_fmu::hydraulics::circuit::{ix, State, NE};
use dct_fmu::hydraulics::fmu::ClutchHydraulicsFmu;
use dct_fmu::hydraulics::{Circuit, Inputs, Params};
use fmi2_ffi::fmi2Status::fmi2OK;
use fmi2_host::{Instance, Instantiation, Logger};
use nalgebra::SVector;

const T_FILL: f64 = 0.025;
const WINDOW: f64 = 0.2;
const SAMPLES: usize = 200; // P_k every 1 ms over [0, WINDOW]

fn fast_fill(t: f64) -> f64 {
    let p = Params::default();
    if t < T_FILL - 1e-12 {
        p.max_current
    } else {
        p.current_for_pressure(6.7e5)
    }
}

/// Captures the located contact time from the `logEvents` messages ("t = … s: piston contacts").
struct ContactLog(f64);
impl ModelLog for ContactLog {
    fn log(&mut self, category: LogCategory, message: &str) {
        if matches!(category, LogCategory::Events) && message.contains("piston contacts") && self.0.is_nan() {
            if let Some(t) = message.strip_prefix("t = ").and_then(|s| s.split(' ').next()).and_then(|s| s.parse().ok())
            {
                self.0 = t;
            }
        }
    }
}

struct Run {
    contact: f64,
    pk: Vec<f64>,
    wall: f64,
    steps: i32,
    rejected: i32,
    rhs: i32,
}

/// The FMU through its `Model` implementation, communication step dt, over [0, t_end].
fn model_run(dt: f64, tol: f64, t_end: f64) -> Run {
    let mut values = Values::from_start(&DESCRIPTION);
    let ctx = InstanceContext { instance_name: "bench".into(), resource_dir: None };
    let mut fmu = ClutchHydraulicsFmu::new(&ctx).unwrap();
    let mut log = ContactLog(f64::NAN);
    fmu.initialize(&mut values, 0.0, &mut log).unwrap();
    let n = (t_end / dt).round() as usize;
    let every = (1e-3 / dt).round().max(1.0) as usize;
    let mut pk = vec![values.real(var::CLUTCH_PRESSURE)];
    let settings = StepSettings { tolerance: tol };
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * dt;
        values.set_real(var::SOLENOID_CURRENT, fast_fill(t));
        fmu.do_step(&mut values, t, dt, &settings, &mut log).unwrap();
        if (k + 1) % every == 0 && pk.len() <= SAMPLES {
            pk.push(values.real(var::CLUTCH_PRESSURE));
        }
    }
    let wall = start.elapsed().as_secs_f64();
    Run {
        contact: log.0,
        pk,
        wall,
        steps: values.integer(var::SOLVER_STEPS),
        rejected: values.integer(var::SOLVER_REJECTED_STEPS),
        rhs: values.integer(var::SOLVER_RHS_EVALUATIONS),
    }
}

/// The same through the C ABI of the generic FMI layer, as an importer calls it (the `fmi2-host`
/// importer over the exports linked into this binary, no logger).
fn c_abi_run(dt: f64, tol: f64, t_end: f64) -> Run {
    let how = Instantiation::new("bench", DESCRIPTION.guid).logger(Logger::Null);
    let fmu = Instance::new(&dct_fmu::FUNCTIONS, &how).expect("fmi2Instantiate");
    let vr_i = [vr::SOLENOID_CURRENT];
    let vr_out = [vr::CLUTCH_PRESSURE, vr::CLAMP_FORCE, vr::PISTON_POSITION];
    let vr_stats = [vr::SOLVER_STEPS, vr::SOLVER_REJECTED_STEPS, vr::SOLVER_RHS_EVALUATIONS];
    let n = (t_end / dt).round() as usize;
    let every = (1e-3 / dt).round().max(1.0) as usize;
    let mut out = [0.0; 3];
    let mut stats = [0; 3];
    let mut pk = Vec::with_capacity(SAMPLES + 1);
    assert_eq!(fmu.setup_experiment(Some(tol), 0.0, None), fmi2OK);
    assert_eq!(fmu.enter(), fmi2OK);
    assert_eq!(fmu.exit(), fmi2OK);
    assert_eq!(fmu.get_reals(&vr_out, &mut out), fmi2OK);
    pk.push(out[0]);
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * dt;
        assert_eq!(fmu.set_reals(&vr_i, &[fast_fill(t)]), fmi2OK);
        assert_eq!(fmu.step(t, dt), fmi2OK);
        assert_eq!(fmu.get_reals(&vr_out, &mut out), fmi2OK);
        if (k + 1) % every == 0 && pk.len() <= SAMPLES {
            pk.push(out[0]);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(fmu.get_integers(&vr_stats, &mut stats), fmi2OK);
    assert_eq!(fmu.terminate(), fmi2OK);
    Run { contact: f64::NAN, pk, wall, steps: stats[0], rejected: stats[1], rhs: stats[2] }
}

/// One classical RK4 step of size h.
fn rk4_step(c: &Circuit, y: &State, inputs: &Inputs, mode: &dct_fmu::hydraulics::Mode, h: f64) -> State {
    let (mut k1, mut k2, mut k3, mut k4) = (State::zeros(), State::zeros(), State::zeros(), State::zeros());
    c.rhs(y, inputs, mode, &mut k1);
    c.rhs(&(y + k1 * (0.5 * h)), inputs, mode, &mut k2);
    c.rhs(&(y + k2 * (0.5 * h)), inputs, mode, &mut k3);
    c.rhs(&(y + k3 * h), inputs, mode, &mut k4);
    let mut y1 = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    c.project(&mut y1);
    y1
}

/// Explicit classical RK4 at fixed step h over [0, WINDOW] of the same hybrid model. Events
/// are located like the FMU does (to round-off, here by the Illinois method on RK4 sub-steps
/// from the start of the step), applied, and the step is completed from the event, so that the
/// comparison measures the integrators, not a cruder event treatment.
fn rk4_run(h: f64) -> Run {
    let c = Circuit::new(Params::default()).unwrap();
    let inputs0 = Inputs { solenoid_current: 0.0, supply_pressure: 2.5e6 };
    let (mut y, mut mode) = c.steady_state(&inputs0).unwrap();
    let n = (WINDOW / h).round() as u64;
    let every = (1e-3 / h).round() as u64;
    assert!(((every as f64) * h - 1e-3).abs() < 1e-15, "h must divide 1 ms");
    let mut contact = f64::NAN;
    let mut pk = vec![y[ix::PK]];
    let mut g = SVector::<f64, NE>::zeros();
    let mut rhs = 0u64;
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        let inputs = Inputs { solenoid_current: fast_fill(t), supply_pressure: 2.5e6 };
        y[ix::I] = inputs.solenoid_current;
        let mut done = 0.0; // part of the step already integrated
        for _ in 0..8 {
            // events pending at the current state (right after an event: e.g. contact, then
            // the stuck/free switch it implies) are applied at once, as the FMU does
            for _ in 0..4 {
                c.events(&y, &inputs, &mode, &mut g);
                let Some(idx) = (0..NE).find(|&i| g[i] > 0.0) else { break };
                c.apply_event(idx, &mut y, &inputs, &mut mode);
            }
            let rest = h - done;
            let y1 = rk4_step(&c, &y, &inputs, &mode, rest);
            rhs += 4;
            c.events(&y1, &inputs, &mode, &mut g);
            let Some(idx) = (0..NE).find(|&i| g[i] > 0.0) else {
                y = y1;
                break;
            };
            // Illinois on tau in (0, rest]: g_idx(rk4(y, tau)) = 0
            let mut g0v = SVector::<f64, NE>::zeros();
            c.events(&y, &inputs, &mode, &mut g0v);
            let (mut a, mut ga, mut b, mut gb) = (0.0, g0v[idx], rest, g[idx]);
            let mut side = 0;
            for _ in 0..60 {
                let tau = (a * gb - b * ga) / (gb - ga);
                let ym = rk4_step(&c, &y, &inputs, &mode, tau);
                rhs += 4;
                c.events(&ym, &inputs, &mode, &mut g);
                let gm = g[idx];
                if gm > 0.0 {
                    b = tau;
                    gb = gm;
                    if side == -1 {
                        ga *= 0.5;
                    }
                    side = -1;
                } else {
                    a = tau;
                    ga = gm;
                    if side == 1 {
                        gb *= 0.5;
                    }
                    side = 1;
                }
                if b - a <= 1e-15 * h.max(t) {
                    break;
                }
            }
            y = rk4_step(&c, &y, &inputs, &mode, b);
            rhs += 4;
            done += b;
            c.apply_event(idx, &mut y, &inputs, &mut mode);
            if idx == 3 && mode.contact && contact.is_nan() {
                contact = t + done;
            }
            if h - done <= 1e-15 {
                break;
            }
        }
        if !y.iter().all(|v| v.is_finite()) {
            return Run {
                contact: f64::NAN,
                pk: vec![f64::NAN; SAMPLES + 1],
                wall: start.elapsed().as_secs_f64(),
                steps: k as i32,
                rejected: 0,
                rhs: 0,
            };
        }
        if (k + 1) % every == 0 {
            pk.push(y[ix::PK]);
        }
    }
    Run { contact, pk, wall: start.elapsed().as_secs_f64(), steps: n as i32, rejected: 0, rhs: rhs as i32 }
}

/// Largest |P_k − P_k,ref| over the 1 ms samples of [0, WINDOW], relative to max |P_k,ref|.
fn error(run: &Run, reference: &Run) -> f64 {
    let scale = reference.pk.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let n = SAMPLES + 1;
    assert!(run.pk.len() >= n && reference.pk.len() >= n);
    run.pk[..n].iter().zip(&reference.pk[..n]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale
}

fn best_of<F: Fn() -> Run>(n: usize, f: F) -> Run {
    let mut best = f();
    for _ in 1..n {
        let r = f();
        if r.wall < best.wall {
            best = r;
        }
    }
    best
}

fn machine() -> String {
    let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0);
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".to_owned());
    format!("{cpus} logical CPUs (nproc), {model}; one core used")
}

fn main() {
    println!("machine: {}", machine());
    let reference = model_run(1e-5, 1e-10, WINDOW);
    println!(
        "reference (rtol 1e-10, communication step 1e-5): contact at {:.6} ms, P_k(150 ms) = {:.6} bar",
        reference.contact * 1e3,
        reference.pk[150] * 1e-5
    );

    println!("\nfast fill + hold, 1 s simulated, rtol 1e-6 (best of 5):");
    println!("  interface  comm step  sim s / wall s  steps/sim s (rejected)  RHS/sim s  P_k error  contact error");
    for dt in [1e-3, 1e-4] {
        for (label, run) in
            [("Model", best_of(5, || model_run(dt, 1e-6, 1.0))), ("C ABI", best_of(5, || c_abi_run(dt, 1e-6, 1.0)))]
        {
            let contact = if run.contact.is_nan() {
                "      -".to_owned()
            } else {
                format!("{:.1e} s", (run.contact - reference.contact).abs())
            };
            println!(
                "  {label:9}  {dt:9.0e}  {:14.0}  {:>12} ({:>5})  {:>9}  {:9.1e}  {contact}",
                1.0 / run.wall,
                run.steps + run.rejected,
                run.rejected,
                run.rhs,
                error(&run, &reference)
            );
        }
    }
    for tol in [1e-4, 1e-5, 1e-8] {
        let run = best_of(3, || model_run(1e-3, tol, 1.0));
        println!(
            "  Model      1e-3, rtol {tol:.0e}: {:6.0} sim s / wall s, {} steps, {} RHS, P_k error {:.1e}",
            1.0 / run.wall,
            run.steps + run.rejected,
            run.rhs,
            error(&run, &reference)
        );
    }

    // Equal accuracy: the FMU (Model, 1e-3, rtol 1e-6) over the same window as RK4.
    let implicit = best_of(5, || model_run(1e-3, 1e-6, WINDOW));
    let target = error(&implicit, &reference);
    println!(
        "\nequal accuracy on [0, {WINDOW}] s: FMU (Model, comm step 1e-3, rtol 1e-6) {:.2} ms wall, P_k error {target:.1e}, contact error {:.1e} s",
        implicit.wall * 1e3,
        (implicit.contact - reference.contact).abs()
    );
    let mut matched = None;
    for h in [2e-6, 1e-6, 5e-7, 4e-7, 2.5e-7, 2e-7, 1.6e-7, 1.25e-7, 1e-7, 5e-8] {
        let run = best_of(2, || rk4_run(h));
        let err = error(&run, &reference);
        println!(
            "  explicit RK4 h = {h:.1e}: {:8} steps, {:8.1} ms wall, P_k error {err:.1e}, contact error {:.1e} s, wall ratio RK4/FMU {:.0}",
            run.steps,
            run.wall * 1e3,
            (run.contact - reference.contact).abs(),
            run.wall / implicit.wall
        );
        if matched.is_none() && err.is_finite() && err <= target {
            matched = Some((h, run.wall / implicit.wall));
        }
    }
    match matched {
        Some((h, ratio)) => {
            println!("=> RK4 needs h = {h:.1e} s for the FMU's accuracy: the FMU is {ratio:.0}x faster")
        }
        None => println!("=> no RK4 step in the list reaches the FMU's accuracy"),
    }
}
