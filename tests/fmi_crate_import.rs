//! The packaged Powertrain FMU imported by an independent importer, the `fmi` crate (which
//! unpacks the archive, loads the shared library with libloading and calls it through bindgen
//! bindings of the official headers), running the open-loop clutch handover.
//!
//! Needs `fmus/Powertrain.fmu`: the test command packages before it runs `cargo test`. Native
//! x86_64 Linux only, like the `fmi` dev-dependency (Cargo.toml).
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;

fn fmu_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fmus").join("Powertrain.fmu")
}

fn get(fmu: &mut impl Common, vr: u32) -> f64 {
    let mut value = [0.0];
    fmu.get_real(&[vr], &mut value).expect("fmi2GetReal");
    value[0]
}

fn ramp(t: f64, t0: f64, duration: f64, v0: f64, v1: f64) -> f64 {
    v0 + (v1 - v0) * ((t - t0) / duration).clamp(0.0, 1.0)
}

#[test]
fn fmi_crate_runs_the_clutch_handover() {
    let path = fmu_path();
    assert!(path.exists(), "{} is missing: run `cargo run --release --bin package` first", path.display());
    let import: Fmi2Import = fmi::import::from_path(&path).expect("the fmi crate imports the FMU");
    let md = import.model_description();
    let vr =
        |name: &str| md.model_variable_by_name(name).unwrap_or_else(|_| panic!("no variable {name}")).value_reference;

    let mut fmu = import.instantiate_cs("importer", false, false).expect("instantiate");
    fmu.setup_experiment(Some(1e-7), 0.0, Some(1.0)).unwrap();
    fmu.enter_initialization_mode().unwrap();
    fmu.exit_initialization_mode().unwrap();

    let r_eff = get(&mut fmu, vr("clutch_effective_radius"));
    let f1_start = get(&mut fmu, vr("clutch1_clamp_force"));
    let gamma2 = get(&mut fmu, vr("clutch2_gear_ratio"));
    let engine_work_0 = get(&mut fmu, vr("engine_work"));
    let f300 = 300.0 / (8.0 * 0.12 * r_eff);

    let (h, t_start, duration) = (1e-3, 0.1, 0.05);
    let (f1, f2, locked2, locked1) =
        (vr("clutch1_clamp_force"), vr("clutch2_clamp_force"), vr("clutch2_locked"), vr("clutch1_locked"));
    // Like a shift controller, the master raises clutch 2 to full capacity (the start force of
    // clutch 1: 1000 N.m static) once it reports the lock; from then on it must stay locked.
    let mut lock_step = None;
    for k in 0..1000 {
        let t = k as f64 * h;
        let f2_now = if lock_step.is_some() { f1_start } else { ramp(t, t_start, duration, 0.0, f300) };
        fmu.set_real(&[f1, f2], &[ramp(t, t_start, duration, f1_start, 0.0), f2_now]).unwrap();
        fmu.do_step(t, h, true).expect("doStep");
        let mut flags = [0, 0];
        fmu.get_boolean(&[locked1, locked2], &mut flags).unwrap();
        match (lock_step, flags[1] != 0) {
            (None, true) => lock_step = Some(k + 1),
            (Some(_), false) => panic!("clutch 2 unlocked again at t = {} s", t + h),
            _ => {}
        }
        if k == 999 {
            assert_eq!(flags[0], 0, "clutch 1 must end open");
        }
    }
    let lock_time = lock_step.expect("clutch 2 locks within 1 s") as f64 * h;
    assert!(lock_time > t_start + duration, "clutch 2 cannot lock before it has full capacity: {lock_time}");

    // In 4th the drum turns exactly with the transmission (gamma_2 referred to the wheel) and the
    // engine with it, up to the torsional vibration of the damper spring.
    let engine = get(&mut fmu, vr("engine_speed"));
    let transmission = get(&mut fmu, vr("transmission_speed"));
    assert!(
        (engine - gamma2 * transmission).abs() < 0.02 * engine,
        "engine {engine} rad/s vs gamma_2 omega_T {}",
        gamma2 * transmission
    );
    assert!((get(&mut fmu, vr("drum_speed")) - gamma2 * transmission).abs() < 1e-9 * engine);
    assert!(get(&mut fmu, vr("clutch2_friction_energy")) > 100.0);
    assert!(get(&mut fmu, vr("engine_work")) > engine_work_0);
    fmu.terminate().unwrap();
}
