//! Why the hydraulics need many internal steps at the fast fill and in contact: the circuit's
//! Jacobian eigenvalues (frequency, damping ratio) and the amplitude of the oscillation the
//! solver must resolve. Not a test: it prints numbers (docs/PERFORMANCE.md §3).
//!
//! Case: the exhausted steady state (i = 0, P_L = 25 bar), then i = i_max (the fast fill of the
//! `balanced` case's oncoming clutch), communication step 1e-3 s, rtol 1e-6.
//!
//! cargo run --release --example hydraulics_modes
use dct_fmu::hydraulics::circuit::{ix, State, N};
use dct_fmu::hydraulics::{Circuit, Inputs, Mode, Params, PistonMode, Simulator};
use nalgebra::SMatrix;

/// The eigenvalues of the Jacobian with |Im| > 0 (one of each pair) and the fastest real ones.
fn print_modes(circuit: &Circuit, y: &State, inputs: &Inputs, mode: &Mode, label: &str) {
    let mut j = SMatrix::<f64, N, N>::zeros();
    circuit.jacobian(y, inputs, mode, &mut j);
    let mut eig: Vec<_> = j.complex_eigenvalues().iter().copied().collect();
    eig.sort_by(|a, b| b.norm().partial_cmp(&a.norm()).unwrap());
    println!("{label}: mode {mode:?}, P_k = {:.4} bar, v_p = {:.3e} m/s", y[ix::PK] * 1e-5, y[ix::VP]);
    for l in eig.iter().filter(|l| l.norm() > 1e3 && l.im >= 0.0) {
        if l.im > 0.0 {
            let wn = l.norm();
            println!(
                "   λ = {:.4e} ± {:.4e}i /s: f = {:.2} kHz, damping ratio {:.4}",
                l.re,
                l.im,
                l.im / std::f64::consts::TAU * 1e-3,
                -l.re / wn
            );
        } else {
            println!("   λ = {:.4e} /s (real)", l.re);
        }
    }
}

/// The communication step that costs the most in the `balanced` case (clutch 2 at 2.003 s: the
/// stroke begins); its own function so that `valgrind --tool=callgrind
/// --toggle-collect='*worst_step*'` counts its instructions alone.
#[inline(never)]
fn worst_step(
    sim: &mut Simulator,
    circuit: &Circuit,
    inputs: &Inputs,
    t: f64,
    dt: f64,
    rtol: f64,
    events: &mut Vec<String>,
) {
    sim.advance(circuit, inputs, t, t + dt, rtol, &mut |te, e| events.push(format!("{te:.7} s: {e}"))).unwrap();
}

fn main() {
    let p = Params::default();
    let circuit = Circuit::new(p).unwrap();
    let exhausted = Inputs { solenoid_current: 0.0, supply_pressure: 25e5 };
    let (y, mode) = circuit.steady_state(&exhausted).unwrap();
    let fill = Inputs { solenoid_current: p.max_current, ..exhausted };
    let mut sim = Simulator::new(y, mode);
    let (dt, rtol) = (1e-3, 1e-6);
    let mut t = 0.0;
    let mut printed_stroke = false;
    let mut printed_contact = false;
    for n in 0..200 {
        let before = sim.stats;
        let mut events = Vec::new();
        if n == 3 {
            worst_step(&mut sim, &circuit, &fill, t, dt, rtol, &mut events);
        } else {
            sim.advance(&circuit, &fill, t, t + dt, rtol, &mut |te, e| events.push(format!("{te:.7} s: {e}"))).unwrap();
        }
        t += dt;
        let steps = sim.stats.steps - before.steps;
        let rej = sim.stats.rejected_steps - before.rejected_steps;
        if steps + rej > 60 || !events.is_empty() {
            let (jac, lu) = (
                sim.stats.jacobian_evaluations - before.jacobian_evaluations,
                sim.stats.lu_decompositions - before.lu_decompositions,
            );
            println!("step ending {t:.3} s: {steps} steps ({rej} rejected), {jac} Jacobians, {lu} LU {events:?}");
        }
        if !printed_stroke && sim.mode.piston == PistonMode::Free {
            print_modes(&circuit, &sim.y, &fill, &sim.mode, "stroke (piston free, no contact)");
            // Which mass oscillates: the same state with the piston mass, then the spool mass, doubled.
            for (label, tweak) in [
                ("piston mass × 2", Params { piston_mass: 2.0 * p.piston_mass, ..p }),
                ("spool mass × 2", Params { spool_mass: 2.0 * p.spool_mass, ..p }),
            ] {
                print_modes(&Circuit::new(tweak).unwrap(), &sim.y, &fill, &sim.mode, label);
            }
            printed_stroke = true;
        }
        if !printed_contact && sim.mode.contact {
            print_modes(&circuit, &sim.y, &fill, &sim.mode, "plate contact");
            for (label, tweak) in [
                ("piston mass × 2", Params { piston_mass: 2.0 * p.piston_mass, ..p }),
                ("spool mass × 2", Params { spool_mass: 2.0 * p.spool_mass, ..p }),
            ] {
                print_modes(&Circuit::new(tweak).unwrap(), &sim.y, &fill, &sim.mode, label);
            }
            printed_contact = true;
        }
    }
    // Amplitude of the oscillation after the stroke begins: P_k and v_p every 1 µs, minus their
    // centred mean over one period (13.4 kHz: 74 samples), largest deviation per 0.5 ms.
    let (y0, mode0) = circuit.steady_state(&exhausted).unwrap();
    let mut fine = Simulator::new(y0, mode0);
    let (mut pk, mut vp) = (Vec::new(), Vec::new());
    let n_fine = 8000;
    for n in 0..n_fine {
        let t0 = n as f64 * 1e-6;
        fine.advance(&circuit, &fill, t0, t0 + 1e-6, rtol, &mut |_, _| {}).unwrap();
        pk.push(fine.y[ix::PK]);
        vp.push(fine.y[ix::VP]);
    }
    let period = 74;
    let deviation =
        |s: &[f64], i: usize| s[i] - s[i - period / 2..i + period / 2].iter().sum::<f64>() / (period / 2 * 2) as f64;
    println!("oscillation after the stroke begins (rtol·|P_k| ≈ {:.2} Pa):", rtol * pk[3500].abs());
    for w in 0..9 {
        let (a, b) = (3100 + 500 * w, 3600 + 500 * w);
        if b + period > n_fine {
            break;
        }
        let dp = (a..b).map(|i| deviation(&pk, i).abs()).fold(0.0, f64::max);
        let dv = (a..b).map(|i| deviation(&vp, i).abs()).fold(0.0, f64::max);
        println!("   {:.1}–{:.1} ms: P_k ± {dp:.3e} Pa, v_p ± {dv:.3e} m/s", a as f64 * 1e-3, b as f64 * 1e-3);
    }
    // The piston/oil-column oscillation: undamped estimate from the parameters.
    let k_oil = p.bulk_modulus * p.piston_area * p.piston_area / p.clutch_dead_volume;
    let wn = (k_oil / p.piston_mass).sqrt();
    println!(
        "oil-column stiffness β A_p²/V_k0 = {k_oil:.3e} N/m, piston on it: f = {:.2} kHz, mechanical damping ratio c_p/(2√(k m)) = {:.4}",
        wn / std::f64::consts::TAU * 1e-3,
        p.piston_damping / (2.0 * (k_oil * p.piston_mass).sqrt())
    );
}
