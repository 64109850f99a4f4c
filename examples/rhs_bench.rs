//! Cost of one right-hand-side evaluation (and of the hydraulics' analytic Jacobian) of the two
//! continuous models, in a steady state and in a state of the shift. Not a test: it prints
//! numbers (best of 7 batches of 200 000 evaluations; wall time on a shared machine is noisy,
//! compare figures of one run). Printed after scripts/bench's system figures.
//!
//! * ClutchHydraulics (13 states): steady = exhausted steady state at zero current; shift = 20 ms
//!   into a fast fill (i = i_max: spool open, piston stroking towards contact).
//! * Powertrain (11 states): steady = 3rd gear, clutch 1 locked; shift = both clutches slipping
//!   (the inertia phase), with the clamp forces of a torque handover.
//!
//! cargo run --release --example rhs_bench
use std::hint::black_box;
use std::time::Instant;

use dct_fmu::engine_map::EngineMap;
use dct_fmu::hydraulics::circuit::State;
use dct_fmu::hydraulics::{Circuit, Inputs as HInputs, Params, Simulator};
use dct_fmu::powertrain::dynamics::evaluate;
use dct_fmu::powertrain::{ClutchMode, Inputs, Powertrain, PowertrainParams, SlipDir};
use nalgebra::SMatrix;

const BATCH: usize = 200_000;

/// Nanoseconds per call of `f`, best of 7 batches.
fn ns_per_call(mut f: impl FnMut()) -> f64 {
    (0..7)
        .map(|_| {
            let start = Instant::now();
            for _ in 0..BATCH {
                f();
            }
            start.elapsed().as_secs_f64() * 1e9 / BATCH as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let circuit = Circuit::new(Params::default()).expect("default hydraulics");
    let rest = HInputs { solenoid_current: 0.0, supply_pressure: 2.5e6 };
    let (y_steady, mode_steady) = circuit.steady_state(&rest).expect("steady state");
    let fill = HInputs { solenoid_current: circuit.params.max_current, supply_pressure: 2.5e6 };
    let mut sim = Simulator::new(y_steady, mode_steady);
    sim.advance(&circuit, &fill, 0.0, 0.02, 1e-6, &mut |_, _| {}).expect("fast fill");
    println!("| model | state | call | ns per call |");
    println!("|---|---|---|---|");
    for (label, y, mode, inputs) in
        [("steady", y_steady, mode_steady, rest), ("shift (fast fill, 20 ms)", sim.y, sim.mode, fill)]
    {
        let mut f = State::zeros();
        let rhs = ns_per_call(|| circuit.rhs(black_box(&y), black_box(&inputs), black_box(&mode), &mut f));
        let mut j = SMatrix::<f64, 13, 13>::zeros();
        let jac = ns_per_call(|| circuit.jacobian(black_box(&y), black_box(&inputs), black_box(&mode), &mut j));
        black_box((f, j));
        println!("| ClutchHydraulics | {label} | RHS | {rhs:.0} |");
        println!("| ClutchHydraulics | {label} | analytic Jacobian (13x13) | {jac:.0} |");
    }

    let params = PowertrainParams::default();
    let map = EngineMap::default_map();
    let mut pt = Powertrain::new(params.clone(), map.clone()).expect("default powertrain");
    let steady_inputs = Inputs::default();
    pt.initialize(&steady_inputs, 0.0);
    let x = *pt.state();
    let handover = Inputs { throttle: 0.5, clutch1_clamp_force: 4000.0, clutch2_clamp_force: 6000.0, road_grade: 0.0 };
    let slipping = [ClutchMode::Slipping(SlipDir::Positive), ClutchMode::Slipping(SlipDir::Positive)];
    for (label, inputs, modes) in
        [("steady (clutch 1 locked)", steady_inputs, pt.modes()), ("shift (both slipping)", handover, slipping)]
    {
        let rhs = ns_per_call(|| {
            black_box(evaluate(black_box(&params), black_box(&map), black_box(&inputs), modes, black_box(&x)));
        });
        println!("| Powertrain | {label} | RHS (dynamics::evaluate) | {rhs:.0} |");
    }
}
