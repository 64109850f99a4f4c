//! What the integration tests share: the real models of this crate (`dct_fmu::generated::ALL`,
//! served by `dct_fmu::MODELS` exactly as the packaged binary serves them) as `Fmu` instances of
//! the `fmi2-host` importer, with a recording logger; the states the conformance tests put them
//! in; a deterministic random generator; the summaries of results/conformance/.
#![allow(dead_code)]

use std::ops::Deref;
use std::path::{Path, PathBuf};

use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variable};
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;
use fmi2_host::{Instance, Instantiation};

pub const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// Every model of the crate (one per modelDescription/*.xml).
pub fn models() -> impl Iterator<Item = &'static ModelDescription> {
    dct_fmu::generated::ALL.iter().copied()
}

/// The `file:` URI of the model's resources folder in the repository, as an importer on this
/// platform passes it after unpacking the FMU (the folder need not exist for a model without
/// resources): `file:///work/main/resources/Powertrain` on Linux,
/// `file:///Z:/work/main/resources/Powertrain` under Wine (the absolute Windows path of the
/// repository's Unix path: drive Z: is the Unix root).
pub fn resource_uri(md: &ModelDescription) -> String {
    let dir = Path::new(REPO).join("resources").join(md.model_identifier);
    file_uri(&std::path::absolute(&dir).expect("the absolute path of the resources folder"))
}

/// The `file:` URI of an absolute path, as an importer writes it (RFC 8089): `file:///tmp/x` on
/// Unix, `file:///C:/Users/x` on Windows; '%' and spaces escaped.
pub fn file_uri(path: &Path) -> String {
    let text = path.display().to_string().replace('\\', "/").replace('%', "%25").replace(' ', "%20");
    if text.starts_with('/') {
        format!("file://{text}")
    } else {
        format!("file:///{text}")
    }
}

/// One instance of a real model, through the `fmi2-host` importer over the exports linked into
/// this test (`dct_fmu::FUNCTIONS`, exactly what the packaged binary exports).
pub struct Fmu {
    instance: Instance<'static>,
    pub md: &'static ModelDescription,
}

impl Deref for Fmu {
    type Target = Instance<'static>;
    fn deref(&self) -> &Instance<'static> {
        &self.instance
    }
}

impl Fmu {
    pub fn with_uri(md: &'static ModelDescription, name: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let how = Instantiation::new(name, md.guid).resources(uri).logging(logging_on);
        let instance = Instance::new(&dct_fmu::FUNCTIONS, &how)
            .unwrap_or_else(|records| panic!("{}: fmi2Instantiate failed: {records:?}", md.model_name));
        Fmu { instance, md }
    }

    pub fn new(md: &'static ModelDescription, name: &str) -> Fmu {
        Fmu::with_uri(md, name, Some(&resource_uri(md)), false)
    }

    pub fn into_instance(self) -> Instance<'static> {
        self.instance
    }

    /// Messages that report a contained panic: each one is a bug (nothing may panic).
    pub fn panics(&self) -> Vec<String> {
        self.records().into_iter().map(|r| r.message).filter(|m| m.contains("internal error (panic)")).collect()
    }

    pub fn var(&self, name: &str) -> &'static Variable {
        self.md.by_name(name).unwrap_or_else(|| panic!("{} has no variable {name}", self.md.model_name))
    }

    /// The last successful time, which must be readable.
    pub fn time(&self) -> f64 {
        let (status, t) = self.last_successful_time();
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        t
    }

    /// Every variable's value as text (Real bits, Integer, Boolean, String).
    pub fn snapshot_values(&self) -> Vec<String> {
        self.md
            .variables
            .iter()
            .map(|v| match v.var_type {
                VarType::Real => format!("{:016x}", self.get_real(v.value_reference).1.to_bits()),
                VarType::Integer => self.get_integer(v.value_reference).1.to_string(),
                VarType::Boolean => self.get_boolean(v.value_reference).1.to_string(),
                VarType::String => self.get_string(v.value_reference).1,
            })
            .collect()
    }
}

/// Variables of `md` with the given causality.
pub fn with_causality(md: &'static ModelDescription, causality: Causality) -> impl Iterator<Item = &'static Variable> {
    md.variables.iter().filter(move |v| v.causality == causality)
}

/// The FMI platform folder of the binary this test is (`binaries/<platform>` of an FMU):
/// linux64, win64 or aarch64-linux (scripts/cross-test runs the last two under Wine and qemu).
pub fn platform() -> &'static str {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        "linux64"
    } else if cfg!(all(windows, target_arch = "x86_64")) {
        "win64"
    } else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
        "aarch64-linux"
    } else if cfg!(target_os = "macos") {
        "darwin64"
    } else {
        "other"
    }
}

/// Where the conformance tests write their summaries (gitignored): results/conformance/ on
/// linux64 (scripts/conformance_table.py renders docs/CONFORMANCE.md's table from them),
/// results/conformance/<platform>/ for the other platforms' runs of scripts/cross-test
/// (tests/python/test_platforms.py compares their fuzzer summaries with linux64's).
pub fn results_dir() -> PathBuf {
    let mut dir = Path::new(REPO).join("results").join("conformance");
    if platform() != "linux64" {
        dir = dir.join(platform());
    }
    std::fs::create_dir_all(&dir).expect("create results/conformance");
    dir
}

/// Write `results/conformance/<part>.json`: `{model: {key: number}}`, keys in the given order.
pub fn write_summary(part: &str, rows: &[(&str, Vec<(&str, u64)>)]) {
    let mut json = String::from("{\n");
    for (i, (model, entries)) in rows.iter().enumerate() {
        let fields: Vec<String> = entries.iter().map(|(k, v)| format!("\"{k}\": {v}")).collect();
        json += &format!("  \"{model}\": {{{}}}{}\n", fields.join(", "), if i + 1 < rows.len() { "," } else { "" });
    }
    json += "}\n";
    std::fs::write(results_dir().join(format!("{part}.json")), json).expect("write summary");
}

/// A small deterministic PRNG (SplitMix64). The fuzzers need the same sequence for the same seed
/// on every platform and every future build, which `rand`'s generators do not promise across
/// versions; SplitMix64 is a few lines and its output is fixed by its definition.
#[derive(Clone)]
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// An environment variable as a number, or `default`.
pub fn env_number(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v.parse().unwrap_or_else(|_| panic!("{name}={v} is not a number")),
        Err(_) => default,
    }
}

/// A parameter value inside the XML bounds that the model's initialization rejects (so the
/// instance enters the error state), found from the XML: the first Real parameter whose min or
/// max fails `fmi2ExitInitializationMode`. Deterministic (XML order).
pub fn error_recipe(md: &'static ModelDescription) -> Option<(&'static Variable, f64)> {
    for v in with_causality(md, Causality::Parameter).filter(|v| v.var_type == VarType::Real) {
        for x in [v.min, v.max].into_iter().flatten() {
            let f = Fmu::new(md, "probe");
            if f.set_real(v.value_reference, x) == fmi2OK && f.init() == fmi2Error {
                return Some((v, x));
            }
        }
    }
    None
}

/// A communication step the model cannot complete (fmi2Discard → stepFailed): the model's own
/// `Model::discard_step` (the Powertrain's integrator gives up; the ClutchHydraulics settles to
/// a steady state and takes any step; the ShiftController has no integrator, and its only
/// discard, a non-finite step size, is refused by the FMI layer before it reaches the model).
/// For models without one, stepFailed is covered on the internal test model (src/fmi2/tests/call_sequence.rs).
pub fn discard_step(md: &ModelDescription) -> Option<f64> {
    dct_fmu::fmi2::registry::find(dct_fmu::MODELS, md.guid).and_then(|entry| (entry.discard_step)())
}

use dct_fmu::fmi2::phase::Phase;

/// A fresh instance in `phase`, or None where the model cannot get there.
pub fn reach(md: &'static ModelDescription, phase: Phase, error: Option<(&'static Variable, f64)>) -> Option<Fmu> {
    let f = Fmu::new(md, "matrix");
    let ok =
        |s: fmi2Status| assert!(s <= fmi2Warning, "{} to {}: {s:?} {:?}", md.model_name, phase.name(), f.records());
    match phase {
        Phase::Instantiated => {}
        Phase::InitializationMode => {
            ok(f.setup(None));
            ok(f.enter());
        }
        Phase::StepComplete => ok(f.init()),
        Phase::StepFailed => {
            let h = discard_step(md)?;
            ok(f.init());
            assert_eq!(f.step(0.0, h), fmi2Discard, "{:?}", f.records());
        }
        Phase::Terminated => {
            ok(f.init());
            ok(f.terminate());
        }
        Phase::Error => {
            let (v, x) = error?;
            assert_eq!(f.set_real(v.value_reference, x), fmi2OK);
            assert_eq!(f.init(), fmi2Error);
        }
        _ => return None,
    }
    f.clear();
    Some(f)
}

/// The instance initializes (if not yet) and runs 20 steps of 1 ms.
pub fn usable(f: &Fmu, initialized: bool) -> bool {
    (initialized || f.init() <= fmi2Status::fmi2Warning) && f.run(20, 1e-3) <= fmi2Status::fmi2Warning
}
