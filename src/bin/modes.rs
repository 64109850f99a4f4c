//! Free-vibration table of docs/MODEL.md §1.9 for both parameter presets, beside W2011 Table 2.
//!
//! `cargo run --release --bin modes`

use dct_fmu::powertrain::modes::{damped_modes, natural_frequencies, Configuration};
use dct_fmu::powertrain::PowertrainParams;

/// W2011 Table 2: (frequencies Hz, damping ratios %) per configuration; None = "-".
const W2011: [(&[f64], &[Option<f64>]); 3] = [
    (&[0.0, 0.0, 38.0, 114.0], &[None, None, Some(0.01), Some(0.01)]),
    (&[0.0, 14.0, 98.0], &[None, Some(0.2), Some(0.3)]),
    (&[0.0, 17.0, 91.0], &[None, Some(0.2), Some(0.3)]),
];

fn list(v: impl Iterator<Item = String>) -> String {
    v.collect::<Vec<_>>().join(", ")
}

fn main() {
    println!("Free vibration (W2011 §2.1.1, docs/MODEL.md §1.9): undamped natural frequencies (Hz)");
    println!("and damping ratios (%) from the state-space eigenvalues; '-' = rigid-body mode.\n");
    for (name, p) in [("table1", PowertrainParams::table1()), ("table2-fit", PowertrainParams::table2_fit())] {
        println!("preset {name}: I_T = {} kg.m2, K_T = {} N.m/rad", p.transmission_inertia, p.driveshaft_stiffness);
        println!(
            "  {:<14} | {:<26} | {:<26} | {:<24} | W2011 damping (%)",
            "configuration", "frequencies (Hz)", "damping (%)", "W2011 Table 2 (Hz)"
        );
        for (c, (wf, wz)) in Configuration::ALL.into_iter().zip(W2011) {
            let f = natural_frequencies(&p, c);
            let m = damped_modes(&p, c);
            let fz =
                list(
                    m.iter().map(|m| if m.is_rigid() { "-".into() } else { format!("{:.3}", 100.0 * m.damping_ratio) }),
                );
            println!(
                "  {:<14} | {:<26} | {:<26} | {:<24} | {}",
                c.name(),
                list(f.iter().map(|f| format!("{f:.1}"))),
                fz,
                list(wf.iter().map(|f| format!("{f}"))),
                list(wz.iter().map(|z| z.map_or("-".into(), |z| format!("{z}")))),
            );
        }
        println!();
    }
    println!("The open-clutch values follow from W2011 Table 1; its closed-clutch values do not (for any");
    println!("reading of Eqs. 5-7). table2-fit is dct-fmu's least-squares fit to them, not the paper's data.");
}
