//! The in-process importer of the conformance tests: the three real models of this crate
//! (`dct_fmu::generated::ALL`, served by `dct_fmu::MODELS` exactly as the packaged binary
//! serves them) driven through the exported C functions, with a recording logger.
#![allow(dead_code)]

pub mod standard;

use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};

use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variable};
use dct_fmu::fmi2::exports::*;
use dct_fmu::fmi2::ffi::fmi2Status::*;
use dct_fmu::fmi2::ffi::*;
use dct_fmu::fmi2::recorder::{Record, Recorder};
use dct_fmu::fmi2Instantiate;

pub const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// Every model of the crate (one per modelDescription/*.xml).
pub fn models() -> impl Iterator<Item = &'static ModelDescription> {
    dct_fmu::generated::ALL.iter().copied()
}

/// The `file:` URI of the model's resources folder in the repository (what an importer passes
/// after unpacking the FMU; the folder need not exist for a model without resources).
pub fn resource_uri(md: &ModelDescription) -> String {
    format!("file://{}/resources/{}", REPO, md.model_identifier)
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

/// One instance of a real model.
pub struct Fmu {
    pub c: fmi2Component,
    pub md: &'static ModelDescription,
    pub recorder: Box<Recorder>,
}

// SAFETY: an instance may move between threads (used by one thread at a time, as FMI requires).
unsafe impl Send for Fmu {}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

impl Fmu {
    pub fn with_uri(md: &'static ModelDescription, name: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let recorder = Box::<Recorder>::default();
        let callbacks = recorder.callbacks();
        let name = CString::new(name).unwrap();
        let guid = CString::new(md.guid).unwrap();
        let uri = uri.map(|u| CString::new(u).unwrap());
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ref().map_or(null(), |u| u.as_ptr()),
                &callbacks,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        assert!(!c.is_null(), "{}: fmi2Instantiate failed: {:?}", md.model_name, recorder.records());
        Fmu { c, md, recorder }
    }

    pub fn new(md: &'static ModelDescription, name: &str) -> Fmu {
        Fmu::with_uri(md, name, Some(&resource_uri(md)), false)
    }

    pub fn records(&self) -> Vec<Record> {
        self.recorder.records()
    }
    pub fn clear(&self) {
        self.recorder.clear();
    }
    pub fn errors(&self) -> Vec<String> {
        self.records().into_iter().filter(|r| r.status == fmi2Error).map(|r| r.message).collect()
    }
    /// Messages that report a contained panic: each one is a bug (nothing may panic).
    pub fn panics(&self) -> Vec<String> {
        self.records().into_iter().map(|r| r.message).filter(|m| m.contains("internal error (panic)")).collect()
    }
    pub fn var(&self, name: &str) -> &'static Variable {
        self.md.by_name(name).unwrap_or_else(|| panic!("{} has no variable {name}", self.md.model_name))
    }

    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, stop.is_some() as i32, stop.unwrap_or(0.0)) }
    }
    pub fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    /// setupExperiment, enter and exit initialization mode; the worst status.
    pub fn init(&self) -> fmi2Status {
        let s = self.setup(None);
        if s > fmi2Warning {
            return s;
        }
        let e = self.enter();
        if e > fmi2Warning {
            return e;
        }
        s.max(e).max(self.exit())
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        unsafe { fmi2Terminate(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        unsafe { fmi2Reset(self.c) }
    }
    pub fn time(&self) -> f64 {
        let mut t = f64::NAN;
        assert_eq!(unsafe { fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) }, fmi2OK);
        t
    }

    pub fn set_real(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    pub fn set_integer(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &x) }
    }
    pub fn set_boolean(&self, vr: u32, x: bool) -> fmi2Status {
        let x = x as fmi2Boolean;
        unsafe { fmi2SetBoolean(self.c, &vr, 1, &x) }
    }
    pub fn set_string(&self, vr: u32, x: Option<&str>) -> fmi2Status {
        let s = x.map(|s| CString::new(s).unwrap());
        let p = s.as_ref().map_or(null(), |s| s.as_ptr());
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }
    pub fn get_real(&self, vr: u32) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        (unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) }, x)
    }
    pub fn get_integer(&self, vr: u32) -> (fmi2Status, i32) {
        let mut x = i32::MIN;
        (unsafe { fmi2GetInteger(self.c, &vr, 1, &mut x) }, x)
    }
    pub fn get_boolean(&self, vr: u32) -> (fmi2Status, i32) {
        let mut x = -1;
        (unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut x) }, x)
    }
    pub fn get_string(&self, vr: u32) -> (fmi2Status, String) {
        let mut p: fmi2String = null();
        let s = unsafe { fmi2GetString(self.c, &vr, 1, &mut p) };
        let text =
            if p.is_null() { String::new() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() };
        (s, text)
    }
    /// Every variable's value as bits (Real bits, Integer, Boolean, String hash-free text).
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

    pub fn get_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        (unsafe { fmi2GetFMUstate(self.c, &mut s) }, s)
    }
    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { fmi2SetFMUstate(self.c, s) }
    }
    pub fn free_state(&self, mut s: fmi2FMUstate) -> fmi2Status {
        unsafe { fmi2FreeFMUstate(self.c, &mut s) }
    }
    pub fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, s, &mut size) }, fmi2OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr().cast(), size) }, fmi2OK);
        bytes
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (status, s)
    }
    /// The serialized state of the instance now.
    pub fn state_bytes(&self) -> Vec<u8> {
        let (status, s) = self.get_state();
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        let bytes = self.serialize(s);
        assert_eq!(self.free_state(s), fmi2OK);
        bytes
    }

    /// `n` steps of `h` from the current time; the first status that is not fmi2OK/fmi2Warning
    /// ends the run and is returned.
    pub fn run(&self, n: usize, h: f64) -> fmi2Status {
        let mut t = self.time();
        let mut worst = fmi2OK;
        for _ in 0..n {
            let s = self.step(t, h);
            if s > fmi2Warning {
                return s;
            }
            worst = worst.max(s);
            t += h;
        }
        worst
    }
}

/// Variables of `md` with the given causality.
pub fn with_causality(md: &'static ModelDescription, causality: Causality) -> impl Iterator<Item = &'static Variable> {
    md.variables.iter().filter(move |v| v.causality == causality)
}

/// Where the conformance tests write their summaries (results/conformance/, gitignored;
/// scripts/conformance_table.py renders docs/CONFORMANCE.md's table from them).
pub fn results_dir() -> PathBuf {
    let dir = Path::new(REPO).join("results").join("conformance");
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
/// For models without one, stepFailed is covered on the internal test model (src/fmi2/tests.rs).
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
