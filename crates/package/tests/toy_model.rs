//! The packager on the test-only Toy model (tests/toy_model/, feature `toy-model`): packaged
//! with the real packager binary, the FMU holds the XML byte for byte and its reference results,
//! and fmpy accepts it (`validate_fmu`) and simulates it to the closed-form step response
//! K(1 − e^(−t/τ)) (`simulate_fmu`).
//!
//! scripts/test runs the tests with `--features toy-model`.
#![cfg(feature = "toy-model")]

use std::process::Command;

use dct_package::repo;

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
    assert_eq!(xml, std::fs::read_to_string(repo().join("tests/toy_model/Toy.xml")).unwrap());
    assert!(zip.by_name("documentation/Toy_ref.csv").is_ok(), "reference results");

    let python = repo().join(".venv/bin/python");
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
