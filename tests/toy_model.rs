//! The test-only Toy model (tests/toy_model/, cargo feature `toy-model`) end to end: a fourth
//! model that no file outside its folder names, apart from its one `export_models!` argument.
//! With the feature the conformance matrix, the bad-input catalogue, the lifetime test and the
//! fuzzers cover it like every model (they iterate `generated::ALL`); this file checks its
//! physics against the closed-form step response, then packages it with the packager and
//! hands the FMU to fmpy (`validate_fmu`, `simulate_fmu`).
//!
//! scripts/test runs the Rust tests with `--features toy-model`.
#![cfg(feature = "toy-model")]

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use fmi2_ffi::fmi2Status::*;
use dct_fmu::generated::toy::DESCRIPTION;

/// y(t) of the lag after a unit input step at t = 0 from y = 0: K (1 − e^(−t/τ)).
fn step_response(gain: f64, time_constant: f64, t: f64) -> f64 {
    gain * (1.0 - (-t / time_constant).exp())
}

#[test]
fn toy_follows_the_closed_form_step_response() {
    let f = Fmu::new(&DESCRIPTION, "toy");
    assert_eq!(f.init(), fmi2OK, "{:?}", f.records());
    assert_eq!(f.set_real(f.var("input_signal").value_reference, 1.0), fmi2OK);
    let (gain, time_constant) = (2.0, 0.5);
    let mut worst = 0.0f64;
    for k in 1..=800 {
        assert_eq!(f.run(1, 1e-2), fmi2OK, "{:?}", f.records());
        let t = f64::from(k) * 1e-2;
        let (status, output) = f.get_real(f.var("output").value_reference);
        assert_eq!(status, fmi2OK);
        worst = worst.max((output - step_response(gain, time_constant, t)).abs());
    }
    assert!(worst < 1e-12, "largest deviation from K(1 - exp(-t/tau)): {worst:e}");
    assert_eq!(f.get_boolean(f.var("settled").value_reference), (fmi2OK, 1), "settled after 8 s = 16 time constants");
}

#[test]
fn toy_packages_and_passes_fmpy() {
    let out = tempfile::tempdir().unwrap();
    let packaged = Command::new(env!("CARGO_BIN_EXE_package")).args(["--out"]).arg(out.path()).arg("Toy").output();
    let packaged = packaged.expect("run the packager");
    assert!(packaged.status.success(), "packager: {}", String::from_utf8_lossy(&packaged.stderr));
    let fmu = out.path().join("Toy.fmu");
    let archive = std::fs::read(&fmu).unwrap();
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(archive)).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml).unwrap();
    assert_eq!(xml, std::fs::read_to_string(format!("{REPO}/tests/toy_model/Toy.xml")).unwrap());
    assert!(zip.by_name("documentation/Toy_ref.csv").is_ok(), "reference results");

    let python = Path::new(REPO).join(".venv/bin/python");
    if !python.exists() {
        assert!(
            std::env::var_os("DCT_REQUIRE_CROSS_TOOLS").is_none(),
            "{} is missing (scripts/venv.sh)",
            python.display()
        );
        eprintln!("skipped the fmpy part: {} is missing (scripts/venv.sh makes it)", python.display());
        return;
    }
    // fmpy's own checks of the model description, then a simulation against the closed form.
    let script = r#"
import sys, math
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
problems = validate_fmu(sys.argv[1])
assert not problems, problems
result = simulate_fmu(sys.argv[1], stop_time=2.0, output_interval=0.01, start_values={"gain": 3.0},
                      input=__import__("numpy").array([(0.0, 1.0)], dtype=[("time", float), ("input_signal", float)]))
worst = max(abs(y - 3.0 * (1.0 - math.exp(-t / 0.5))) for t, y in zip(result["time"], result["output"]))
assert worst < 1e-12, worst
print("fmpy ok", len(result), worst)
"#;
    let run = Command::new(&python).args(["-c", script]).arg(&fmu).output().expect("run python");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "fmpy: {stdout}{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("fmpy ok"), "{stdout}");
}
