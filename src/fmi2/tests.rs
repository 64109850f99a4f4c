//! Tests of the generic layer, driven through the exported C functions with a logger that
//! records every message.
//!
//! The recording logger is `super::recorder` (the arch restriction is its).
#![cfg(any(target_arch = "x86_64", all(target_arch = "aarch64", not(target_vendor = "apple"))))]

use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

use super::exports::*;
use super::ffi::fmi2Status::*;
use super::ffi::*;
use super::phase::{Function, Phase};
use super::recorder::{Record, Recorder};
use super::registry::{entry, ModelEntry};
use super::state;
use super::test_model::{MiniModel, TestModel, MINI_GUID};
use crate::generated::powertrain::{vr, GUID};

static TEST_MODELS: &[ModelEntry] = &[entry::<TestModel>(), entry::<MiniModel>()];

/// Instantiate from the test registry; returns the component (maybe NULL) and the recorder.
fn instantiate(
    models: &[ModelEntry],
    name: Option<&str>,
    fmu_type: fmi2Type,
    guid: Option<&str>,
    uri: Option<&str>,
    logging_on: bool,
) -> (fmi2Component, Box<Recorder>) {
    let recorder = Box::<Recorder>::default();
    let callbacks = recorder.callbacks();
    let name = name.map(|n| CString::new(n).unwrap());
    let guid = guid.map(|g| CString::new(g).unwrap());
    let uri = uri.map(|u| CString::new(u).unwrap());
    let ptr = |s: &Option<CString>| s.as_ref().map_or(null(), |s| s.as_ptr());
    let c = unsafe {
        instantiate_from(
            models,
            ptr(&name),
            fmu_type,
            ptr(&guid),
            ptr(&uri),
            &callbacks,
            fmi2False,
            logging_on as fmi2Boolean,
        )
    };
    (c, recorder)
}

struct Fmu {
    c: fmi2Component,
    recorder: Box<Recorder>,
}

// SAFETY: an instance may move between threads (used by one thread at a time).
unsafe impl Send for Fmu {}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

impl Fmu {
    fn with(name: &str, guid: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let (c, recorder) = instantiate(TEST_MODELS, Some(name), fmi2CoSimulation, Some(guid), uri, logging_on);
        assert!(!c.is_null(), "instantiate failed: {:?}", recorder.records.lock().unwrap());
        Fmu { c, recorder }
    }
    fn new(name: &str) -> Fmu {
        Fmu::with(name, GUID, Some("file:///tmp/dct-fmu-test/resources"), false)
    }
    fn mini(name: &str) -> Fmu {
        Fmu::with(name, MINI_GUID, None, false)
    }
    fn records(&self) -> Vec<Record> {
        self.recorder.records.lock().unwrap().clone()
    }
    fn clear(&self) {
        self.recorder.records.lock().unwrap().clear();
    }
    fn last(&self) -> String {
        self.records().last().map(|r| r.message.clone()).unwrap_or_default()
    }
    fn errors(&self) -> Vec<String> {
        self.records().into_iter().filter(|r| r.status == fmi2Error).map(|r| r.message).collect()
    }
    /// The one error of the last call must mention every word.
    fn expect_error(&self, status: fmi2Status, words: &[&str]) {
        assert_eq!(status, fmi2Error, "records: {:?}", self.records());
        let message = self.last();
        for w in words {
            assert!(message.contains(w), "error message {message:?} lacks {w:?}");
        }
        self.clear();
    }
    fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, stop.is_some() as i32, stop.unwrap_or(0.0)) }
    }
    fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    fn init(&self) {
        assert_eq!(self.setup(None), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        assert_eq!(self.exit(), fmi2OK, "{:?}", self.records());
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }
    fn set_r(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    fn get_r(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    fn set_i(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &x) }
    }
    fn get_i(&self, vr: u32) -> i32 {
        let mut x = i32::MIN;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    fn set_b(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetBoolean(self.c, &vr, 1, &x) }
    }
    fn get_b(&self, vr: u32) -> i32 {
        let mut x = -1;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    fn set_s(&self, vr: u32, x: Option<&str>) -> fmi2Status {
        let s = x.map(|s| CString::new(s).unwrap());
        let p = s.as_ref().map_or(null(), |s| s.as_ptr());
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }
    fn get_s(&self, vr: u32) -> String {
        let mut p: fmi2String = null();
        assert_eq!(unsafe { fmi2GetString(self.c, &vr, 1, &mut p) }, fmi2OK);
        unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
    }
    fn time(&self) -> f64 {
        let mut t = f64::NAN;
        assert_eq!(unsafe { fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) }, fmi2OK);
        t
    }
    fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut s) }, fmi2OK, "{:?}", self.records());
        assert!(!s.is_null());
        s
    }
    fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { fmi2SetFMUstate(self.c, s) }
    }
    fn free_state(&self, mut s: fmi2FMUstate) {
        assert_eq!(unsafe { fmi2FreeFMUstate(self.c, &mut s) }, fmi2OK);
        assert!(s.is_null());
    }
    fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, s, &mut size) }, fmi2OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr().cast(), size) }, fmi2OK);
        bytes
    }
    fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (status, s)
    }
    fn debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let pointers: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { fmi2SetDebugLogging(self.c, on as i32, pointers.len(), pointers.as_ptr()) }
    }
    /// `n` steps of `h` from the current time, the master accumulating t += h.
    fn run(&self, n: usize, h: f64) -> Vec<u64> {
        let mut t = self.time();
        let mut trace = Vec::new();
        for _ in 0..n {
            assert_eq!(self.step(t, h), fmi2OK, "{:?}", self.records());
            t += h;
            trace.push(self.get_r(vr::ENGINE_SPEED).to_bits());
        }
        trace.push(self.get_i(vr::SOLVER_STEPS) as u64);
        trace.push(self.time().to_bits());
        trace
    }
}

// ---- call sequence -----------------------------------------------------------------------

#[path = "../../tests/common/standard.rs"]
mod standard;
use standard::{call_legally, standard_table, ALL_FUNCTIONS};

#[test]
fn masks_equal_the_standard_table_in_every_state() {
    for f in ALL_FUNCTIONS {
        for phase in Phase::ALL {
            assert_eq!(
                f.allowed_in(phase),
                standard_table(f.name()).contains(&phase.name()),
                "{} in {}",
                f.name(),
                phase.name()
            );
        }
    }
}

fn in_phase(phase: Phase) -> Fmu {
    let f = Fmu::new("matrix");
    match phase {
        Phase::Instantiated => {}
        Phase::InitializationMode => {
            assert_eq!(f.setup(None), fmi2OK);
            assert_eq!(f.enter(), fmi2OK);
        }
        Phase::StepComplete => f.init(),
        Phase::StepFailed => {
            f.init();
            assert_eq!(f.set_r(vr::ROAD_GRADE, -0.5), fmi2OK);
            assert_eq!(f.step(0.0, 0.01), fmi2Discard);
        }
        Phase::Terminated => {
            f.init();
            assert_eq!(unsafe { fmi2Terminate(f.c) }, fmi2OK);
        }
        Phase::Error => {
            f.init();
            assert_eq!(f.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.5e5), fmi2OK);
            assert_eq!(f.step(0.0, 0.01), fmi2Error);
        }
        _ => unreachable!(),
    }
    f.clear();
    f
}

#[test]
fn call_sequence_matrix_through_the_c_api() {
    let donor = Fmu::new("donor");
    donor.init();
    let donor_state = donor.get_state();
    let donor_bytes = donor.serialize(donor_state);
    let reachable = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepFailed,
        Phase::Terminated,
        Phase::Error,
    ];
    let mut cells = 0;
    for phase in reachable {
        for f in ALL_FUNCTIONS {
            if matches!(
                f,
                Function::GetTypesPlatform | Function::GetVersion | Function::Instantiate | Function::FreeInstance
            ) {
                continue;
            }
            let fmu = in_phase(phase);
            let allowed = standard_table(f.name()).contains(&phase.name());
            let (status, when_allowed) = call_legally(f, fmu.c, donor_state, &donor_bytes);
            let message = fmu.errors().first().cloned().unwrap_or_default();
            let cell = format!("{} in {}", f.name(), phase.name());
            if allowed {
                assert_eq!(status, when_allowed, "{cell}: {:?}", fmu.records());
                assert!(!message.contains("illegal call sequence"), "{cell}: {message}");
                if when_allowed == fmi2Error {
                    assert!(message.contains("not supported"), "{cell}: {message}");
                }
            } else {
                assert_eq!(status, fmi2Error, "{cell} must be refused");
                assert!(
                    message.contains(f.name())
                        && message.contains("illegal call sequence")
                        && message.contains(&format!("state {}", phase.name())),
                    "{cell}: {message}"
                );
            }
            cells += 1;
        }
    }
    assert_eq!(cells, 6 * 30);
    donor.free_state(donor_state);
    // FreeInstance in every reachable state (Drop), and of NULL.
    for phase in reachable {
        drop(in_phase(phase));
    }
    unsafe { fmi2FreeInstance(null_mut()) };
}

#[test]
fn an_illegal_call_changes_nothing() {
    let f = Fmu::new("illegal");
    f.init();
    f.expect_error(f.enter(), &["fmi2EnterInitializationMode", "state stepComplete"]);
    assert_eq!(f.run(3, 0.01).len(), 5, "still steps normally");
}

#[test]
fn platform_and_version() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(), "default");
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
    }
}

// ---- instantiation -----------------------------------------------------------------------

#[test]
fn instantiate_checks_guid_type_and_arguments() {
    let cases: [(Option<&str>, fmi2Type, Option<&str>, &str); 6] = [
        (Some("a"), fmi2CoSimulation, Some("{nope}"), "unknown GUID {nope}"),
        (Some("a"), fmi2ModelExchange, Some(GUID), "Co-Simulation only"),
        (Some("a"), 7, Some(GUID), "fmuType 7"),
        (None, fmi2CoSimulation, Some(GUID), "instanceName is NULL"),
        (Some("a"), fmi2CoSimulation, None, "fmuGUID is NULL"),
        (Some("fail-new"), fmi2CoSimulation, Some(GUID), "could not be created: the test model refuses"),
    ];
    for (name, fmu_type, guid, expected) in cases {
        let (c, recorder) = instantiate(TEST_MODELS, name, fmu_type, guid, None, false);
        assert!(c.is_null(), "{expected}");
        let records = recorder.records.lock().unwrap();
        assert!(
            records.iter().any(|r| r.status == fmi2Error && r.message.contains(expected)),
            "{expected}: {records:?}"
        );
    }
    // The unknown-GUID message lists what the binary serves.
    let (_, recorder) = instantiate(TEST_MODELS, Some("a"), fmi2CoSimulation, Some("{nope}"), None, false);
    assert!(recorder.records.lock().unwrap()[0].message.contains(&format!("Powertrain {GUID}")));
    // A GUID of another model than the list serves.
    let only_mini: &[ModelEntry] = &[entry::<MiniModel>()];
    let (c, recorder) = instantiate(only_mini, Some("a"), fmi2CoSimulation, Some(GUID), None, false);
    assert!(c.is_null());
    let message = &recorder.records.lock().unwrap()[0].message;
    assert!(message.contains(&format!("unknown GUID {GUID}")) && !message.contains("Powertrain"), "{message}");
    // NULL callback struct.
    let name = CString::new("x").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c =
        unsafe { instantiate_from(TEST_MODELS, name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
}

#[test]
fn a_null_logger_is_accepted() {
    let name = CString::new("quiet").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    unsafe {
        let c = instantiate_from(TEST_MODELS, name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), &callbacks, 0, 1);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let grade = 0.5;
        assert_eq!(fmi2SetReal(c, &vr::ROAD_GRADE, 1, &grade), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error, "panic contained without a logger");
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn resource_location_cases() {
    let warning = |uri: Option<&str>| {
        let f = Fmu::with("uri", GUID, uri, false);
        f.records().into_iter().filter(|r| r.status == fmi2Warning).map(|r| r.message).collect::<Vec<_>>()
    };
    assert!(warning(None)[0].contains("fmuResourceLocation is NULL"));
    assert!(warning(Some("http://example.org/res"))[0].contains("not a file: URI"));
    assert!(warning(Some("file:///tmp/%zz"))[0].contains("percent-encoding"));
    assert!(warning(Some("file:///tmp/ok")).is_empty());
    // The parsed folder reaches the model (it logs it as an event at initialization).
    for (uri, dir) in [
        ("file:///tmp/res%20dir/resources", "/tmp/res dir/resources"),
        ("file:/tmp/r", "/tmp/r"),
        ("file://localhost/tmp/r", "/tmp/r"),
    ] {
        let f = Fmu::with("uri", GUID, Some(uri), true);
        f.init();
        assert!(
            f.records().iter().any(|r| r.category == "logEvents" && r.message.ends_with(&format!("resources: {dir}"))),
            "{uri}"
        );
    }
    let f = Fmu::with("uri", GUID, Some("ftp://x/y"), true);
    f.init();
    assert!(f.records().iter().any(|r| r.message.ends_with("resources: none")));
}

// ---- logging -----------------------------------------------------------------------------

#[test]
fn format_is_always_percent_s_and_percent_in_names_is_harmless() {
    let name = "bad%n%s%x%%";
    let f = Fmu::with(name, GUID, Some("file:///tmp/%25n"), true);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    assert_eq!(f.step(0.0, 0.01), fmi2OK, "a warning about a handled condition is logged; the step is fmi2OK");
    assert_eq!(f.set_r(vr::THROTTLE, 7.0), fmi2Error);
    assert_eq!(f.step(0.5, 0.01), fmi2Error);
    let records = f.records();
    assert!(records.len() > 5);
    for r in &records {
        assert_eq!(r.format, "%s", "{r:?}");
        assert_eq!(r.instance, name);
    }
    assert!(records.iter().any(|r| r.status == fmi2Warning
        && r.category == "logStatusWarning"
        && r.message == "full throttle (100%s%n)"));
    assert!(records.iter().any(|r| r.category == "logEvents" && r.message.contains("100% done %n%s")));
    assert!(records
        .iter()
        .any(|r| r.category == "logCalls" && r.message.starts_with("fmi2DoStep(currentCommunicationPoint=0")));
}

#[test]
fn model_warnings_are_rate_limited_and_never_a_status() {
    use crate::fmi2::logger::MODEL_WARNING_LIMIT;
    let f = Fmu::with("warn", GUID, None, false);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    let steps = MODEL_WARNING_LIMIT + 20;
    for k in 0..steps {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK, "step {k}");
    }
    let warnings: Vec<String> = f
        .records()
        .into_iter()
        .filter(|r| {
            r.status == fmi2Warning && r.category == "logStatusWarning" && !r.message.contains("fmuResourceLocation")
        })
        .map(|r| r.message)
        .collect();
    assert_eq!(warnings.len(), MODEL_WARNING_LIMIT + 1, "{warnings:?}");
    assert!(warnings[..MODEL_WARNING_LIMIT].iter().all(|m| m == "full throttle (100%s%n)"));
    assert!(warnings[MODEL_WARNING_LIMIT].contains("further warnings of this instance are not logged"));
    // fmi2Reset starts the count again.
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    let before = f.records().len();
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    assert!(f.records()[before..].iter().any(|r| r.status == fmi2Warning && r.message == "full throttle (100%s%n)"));
}

#[test]
fn debug_logging_categories() {
    let f = Fmu::new("log");
    f.init();
    f.run(1, 0.01);
    assert!(f.records().is_empty(), "debug logging is off: {:?}", f.records());
    assert_eq!(f.set_r(vr::THROTTLE, -1.0), fmi2Error);
    assert_eq!(f.records().len(), 1, "errors are logged regardless");
    assert_eq!(f.records()[0].category, "logStatusError");
    f.clear();
    assert_eq!(f.debug_logging(true, &["logEvents"]), fmi2OK);
    f.run(1, 0.01);
    let records = f.records();
    assert!(records.iter().any(|r| r.category == "logEvents"));
    assert!(records.iter().all(|r| r.category != "logCalls"));
    f.clear();
    assert_eq!(f.debug_logging(true, &[]), fmi2OK);
    f.run(1, 0.01);
    assert!(f.records().iter().any(|r| r.category == "logCalls"));
    assert_eq!(f.debug_logging(false, &[]), fmi2OK);
    f.clear();
    f.run(1, 0.01);
    assert!(f.records().is_empty());
    f.expect_error(f.debug_logging(true, &["logEvents", "logNope"]), &["unknown log category \"logNope\"", "logCalls"]);
    f.run(1, 0.01);
    assert!(f.records().is_empty(), "a rejected call changes nothing");
    f.expect_error(unsafe { fmi2SetDebugLogging(f.c, 1, 2, null()) }, &["categories is NULL"]);
    let p: [fmi2String; 1] = [null()];
    f.expect_error(unsafe { fmi2SetDebugLogging(f.c, 1, 1, p.as_ptr()) }, &["categories[0] is NULL"]);
}

// ---- values ------------------------------------------------------------------------------

#[test]
fn every_bad_value_is_refused_with_the_variable_named() {
    let f = Fmu::new("values");
    f.expect_error(f.set_r(9999, 1.0), &["unknown Real value reference 9999"]);
    f.expect_error(f.set_i(vr::THROTTLE, 1), &["vr 1 is a Real (throttle), not an Integer"]);
    f.expect_error(f.set_r(vr::SOLVER_STEPS, 1.0), &["vr 129 is an Integer (solver_steps), not a Real"]);
    f.expect_error(f.set_r(vr::ENGINE_SPEED, 1.0), &["engine_speed", "output"]);
    f.expect_error(f.set_r(vr::CLUTCH_EFFECTIVE_RADIUS, 1.0), &["clutch_effective_radius", "calculated parameter"]);
    f.expect_error(f.set_b(vr::CLUTCH1_LOCKED, 1), &["clutch1_locked", "output"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::NAN), &["throttle", "NaN"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::INFINITY), &["throttle", "inf"]);
    f.expect_error(f.set_r(vr::THROTTLE, f64::NEG_INFINITY), &["throttle", "-inf"]);
    f.expect_error(f.set_r(vr::THROTTLE, 1.5), &["throttle = 1.5 is outside its range [0, 1]"]);
    f.expect_error(f.set_r(vr::ROAD_GRADE, -0.75), &["road_grade = -0.75", "[-0.5, 0.5]"]);
    f.expect_error(
        f.set_i(vr::PARAMETER_PRESET, 7),
        &["parameter_preset = 7 is not an item of its enumeration (items: 1, 2, 3)"],
    );
    f.expect_error(f.set_i(vr::FRICTION_SURFACES, 41), &["friction_surfaces = 41 is outside its range [1, 40]"]);
    f.expect_error(f.set_s(vr::ENGINE_MAP_FILE, None), &["engine_map_file", "NULL"]);
    // Valid sets in instantiated.
    assert_eq!(f.set_i(vr::PARAMETER_PRESET, 2), fmi2OK);
    assert_eq!(f.set_s(vr::ENGINE_MAP_FILE, Some("maps/é 100%.csv")), fmi2OK);
    // A rejected array changes nothing, even the valid elements before the bad one.
    let vrs = [vr::THROTTLE, vr::CLUTCH1_CLAMP_FORCE];
    let bad = [0.5, -1.0];
    f.expect_error(unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, bad.as_ptr()) }, &["clutch1_clamp_force = -1"]);
    let vrs_i = [vr::FRICTION_SURFACES, 4242];
    f.expect_error(
        unsafe { fmi2SetInteger(f.c, vrs_i.as_ptr(), 2, [3, 3].as_ptr()) },
        &["unknown Integer value reference 4242"],
    );
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::THROTTLE), 0.3);
    assert_eq!(f.get_i(vr::FRICTION_SURFACES), 8);
    assert_eq!(f.get_i(vr::PARAMETER_PRESET), 2);
    assert_eq!(f.get_s(vr::ENGINE_MAP_FILE), "maps/é 100%.csv");
    let mut x = 0;
    f.expect_error(
        unsafe { fmi2GetInteger(f.c, &vr::THROTTLE, 1, &mut x) },
        &["vr 1 is a Real (throttle), not an Integer"],
    );
    assert_eq!(f.exit(), fmi2OK);
    f.expect_error(
        f.set_r(vr::ENGINE_INERTIA, 0.5),
        &["engine_inertia is a fixed parameter", "fmi2ExitInitializationMode"],
    );
    f.expect_error(f.set_i(vr::INITIAL_GEAR, 4), &["initial_gear is a fixed parameter"]);
    f.expect_error(f.set_s(vr::ENGINE_MAP_FILE, Some("x")), &["engine_map_file is a fixed parameter"]);
    assert_eq!(f.set_r(vr::THROTTLE, 0.0), fmi2OK, "inputs stay settable");
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK, "bounds are inclusive");
}

#[test]
fn mini_model_constant_tunable_local_boolean() {
    let f = Fmu::mini("mini");
    f.expect_error(f.set_r(3, 1.0), &["c is a constant"]);
    f.expect_error(f.set_r(5, 1.0), &["x is a local variable"]);
    assert_eq!(f.set_b(1, 5), fmi2OK, "any non-zero Boolean is true");
    f.init();
    assert_eq!(f.get_b(1), fmi2True);
    assert_eq!(f.get_r(4), 2.0 * 1.0 + 1.0);
    f.expect_error(f.set_b(1, 0), &["flag is a fixed parameter"]);
    assert_eq!(f.set_r(2, 3.0), fmi2OK, "a tunable parameter is settable after initialization");
    assert_eq!(f.get_r(4), 3.0 * 1.0 + 1.0, "outputs follow at once");
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    f.expect_error(f.step(0.1, 0.2), &["differs from the previous", "canHandleVariableCommunicationStepSize=false"]);
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    assert_eq!(f.get_r(5), 0.2);
}

#[test]
fn outputs_are_computed_lazily() {
    let f = Fmu::new("lazy");
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 10.0 * 22.22222222222222);
    assert_eq!(f.set_r(vr::INITIAL_VEHICLE_SPEED, 5.0), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 50.0, "initialize re-run after a parameter changed");
    assert_eq!(f.set_r(vr::CLUTCH_INNER_RADIUS, 0.0), fmi2OK);
    assert_eq!(f.get_r(vr::CLUTCH_EFFECTIVE_RADIUS), 2.0 / 3.0 * 0.1f64.powi(3) / (0.1 * 0.1));
    assert_eq!(f.set_r(vr::THROTTLE, 0.25), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_TORQUE), 0.5);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), 50.0);
    assert_eq!(f.set_r(vr::THROTTLE, 0.7), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_TORQUE), 1.4, "direct feedthrough before the next step");
    assert_eq!(f.get_r(vr::THROTTLE), 0.7);
}

#[test]
fn null_pointers_and_lengths() {
    let f = Fmu::new("nulls");
    f.init();
    let vrs = [vr::THROTTLE, vr::ROAD_GRADE];
    let mut out = [0.0; 2];
    unsafe {
        f.expect_error(
            fmi2GetReal(f.c, null(), 2, out.as_mut_ptr()),
            &["fmi2GetReal", "vr[] is NULL but its length is 2"],
        );
        f.expect_error(fmi2GetReal(f.c, vrs.as_ptr(), 2, null_mut()), &["value[] is NULL"]);
        f.expect_error(fmi2SetReal(f.c, vrs.as_ptr(), 2, null()), &["fmi2SetReal", "value[] is NULL"]);
        f.expect_error(fmi2SetString(f.c, null(), 1, null()), &["vr[] is NULL"]);
        f.expect_error(fmi2GetBoolean(f.c, null(), 1, null_mut()), &["vr[] is NULL"]);
        assert_eq!(fmi2GetReal(f.c, null(), 0, null_mut()), fmi2OK, "nvr = 0 is fine");
        assert_eq!(fmi2SetInteger(f.c, null(), 0, null()), fmi2OK);
        assert_eq!(fmi2GetReal(f.c, vrs.as_ptr(), 2, out.as_mut_ptr()), fmi2OK);
        assert_eq!(out, [0.3, 0.0]);
        f.expect_error(fmi2GetFMUstate(f.c, null_mut()), &["FMUstate is NULL"]);
        f.expect_error(fmi2SetFMUstate(f.c, null_mut()), &["FMUstate is NULL"]);
        let mut garbage = [0u64; 8];
        f.expect_error(fmi2SetFMUstate(f.c, garbage.as_mut_ptr().cast()), &["not an FMU state of this FMU"]);
        let mut p: fmi2FMUstate = garbage.as_mut_ptr().cast();
        f.expect_error(fmi2FreeFMUstate(f.c, &mut p), &["not an FMU state"]);
        f.expect_error(fmi2GetFMUstate(f.c, &mut p), &["not an FMU state"]);
        let s = f.get_state();
        f.expect_error(fmi2SerializedFMUstateSize(f.c, s, null_mut()), &["size is NULL"]);
        f.expect_error(fmi2SerializeFMUstate(f.c, s, null_mut(), 10), &["serializedState is NULL"]);
        let mut small = [0 as fmi2Byte; 4];
        f.expect_error(
            fmi2SerializeFMUstate(f.c, s, small.as_mut_ptr(), 4),
            &["size is 4 but the serialized FMU state has"],
        );
        f.expect_error(fmi2DeSerializeFMUstate(f.c, null(), 10, &mut p), &["serializedState is NULL"]);
        f.free_state(s);
        f.expect_error(fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, null_mut()), &["value is NULL"]);
        let mut x = 0.0;
        f.expect_error(fmi2GetRealStatus(f.c, 99, &mut x), &["99 is not an fmi2StatusKind"]);
        assert_eq!(fmi2GetRealStatus(f.c, fmi2Terminated, &mut x), fmi2Discard);
        // A NULL component is an error for every function (nothing to log to).
        let n: fmi2Component = null_mut();
        assert_eq!(fmi2DoStep(n, 0.0, 1.0, 0), fmi2Error);
        assert_eq!(fmi2SetReal(n, vrs.as_ptr(), 1, out.as_ptr()), fmi2Error);
        assert_eq!(fmi2GetReal(n, vrs.as_ptr(), 1, out.as_mut_ptr()), fmi2Error);
        assert_eq!(fmi2Reset(n), fmi2Error);
        assert_eq!(fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
        assert_eq!(fmi2GetRealStatus(n, fmi2LastSuccessfulTime, &mut x), fmi2Error);
        // A pointer that is not a component.
        assert_eq!(fmi2Terminate(garbage.as_mut_ptr().cast()), fmi2Error);
    }
    assert_eq!(f.run(2, 0.01).len(), 4, "the instance is unaffected by all this");
}

#[test]
fn unsupported_functions_say_why() {
    let f = Fmu::new("unsupported");
    f.init();
    unsafe {
        f.expect_error(
            fmi2GetDirectionalDerivative(f.c, null(), 0, null(), 0, null(), null_mut()),
            &["providesDirectionalDerivative"],
        );
        f.expect_error(fmi2SetRealInputDerivatives(f.c, null(), 0, null(), null()), &["canInterpolateInputs"]);
        f.expect_error(fmi2GetRealOutputDerivatives(f.c, null(), 0, null(), null_mut()), &["maxOutputDerivativeOrder"]);
        f.expect_error(fmi2CancelStep(f.c), &["fmi2CancelStep", "illegal call sequence"]);
        let mut s = fmi2OK;
        assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s), fmi2Discard);
        assert!(f.last().contains("canRunAsynchronuously"));
        let mut b = 5;
        assert_eq!(fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut b), fmi2OK);
        assert_eq!(b, fmi2False);
    }
}

// ---- failures ----------------------------------------------------------------------------

#[test]
fn a_panic_becomes_fmi2error_and_the_error_state() {
    let f = Fmu::new("panic");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.5), fmi2OK);
    f.run(3, 0.01);
    let before = f.get_r(vr::ENGINE_SPEED);
    let t = f.time();
    assert_eq!(f.set_r(vr::ROAD_GRADE, 0.5), fmi2OK);
    f.expect_error(f.step(t, 0.01), &["fmi2DoStep", "panic", "test model panic at t = ", "error state"]);
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), before.to_bits(), "values of the last communication point");
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 3);
    f.expect_error(f.step(t, 0.01), &["illegal call sequence", "state error"]);
    f.expect_error(f.set_r(vr::THROTTLE, 0.1), &["state error"]);
    // Recovery by reset gives a fresh run.
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    f.init();
    let fresh = Fmu::new("fresh");
    fresh.init();
    assert_eq!(f.run(5, 0.01), fresh.run(5, 0.01));
}

#[test]
fn a_model_error_enters_the_error_state_and_setfmustate_recovers() {
    let f = Fmu::new("error");
    f.init();
    f.run(2, 0.01);
    let good = f.get_state();
    let reference = f.run(4, 0.01);
    assert_eq!(f.set_state(good), fmi2OK);
    assert_eq!(f.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.5e5), fmi2OK);
    let t = f.time();
    f.expect_error(f.step(t, 0.01), &["fmi2DoStep", "failed", "clutch2_clamp_force is too high"]);
    f.expect_error(f.step(t, 0.01), &["state error"]);
    assert_eq!(f.set_state(good), fmi2OK, "fmi2SetFMUstate is allowed in the error state");
    assert_eq!(f.run(4, 0.01), reference);
    f.free_state(good);
}

#[test]
fn initialization_failure() {
    let f = Fmu::new("init-fail");
    assert_eq!(f.set_i(vr::FRICTION_SURFACES, 40), fmi2OK);
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    let mut x = 0.0;
    f.expect_error(
        unsafe { fmi2GetReal(f.c, &vr::ENGINE_SPEED, 1, &mut x) },
        &["initialization failed", "friction_surfaces = 40"],
    );
    f.expect_error(f.exit(), &["state error"]);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    f.init();
}

#[test]
fn discard_then_rollback_continues_bit_identically() {
    let reference = Fmu::new("reference");
    reference.init();
    assert_eq!(reference.set_r(vr::THROTTLE, 0.55), fmi2OK);
    let expected = reference.run(10, 0.01);

    let f = Fmu::new("discard");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.55), fmi2OK);
    f.run(5, 0.01);
    let at_five = (f.time(), f.get_r(vr::ENGINE_SPEED));
    let saved = f.get_state();
    assert_eq!(f.set_r(vr::ROAD_GRADE, -0.5), fmi2OK);
    assert_eq!(f.step(at_five.0, 0.01), fmi2Discard);
    let discard = f.records().into_iter().find(|r| r.status == fmi2Discard).expect("discard logged");
    assert_eq!(discard.category, "logStatusDiscard");
    assert!(discard.message.contains("road_grade -0.5 is too steep"));
    // stepFailed: the last successful time and its values.
    assert_eq!(f.time().to_bits(), at_five.0.to_bits());
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), at_five.1.to_bits());
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 5);
    let mut s = fmi2OK;
    assert_eq!(unsafe { fmi2GetStatus(f.c, fmi2DoStepStatus, &mut s) }, fmi2Discard);
    f.clear();
    f.expect_error(f.step(at_five.0, 0.01), &["state stepFailed"]);
    f.expect_error(f.set_r(vr::ROAD_GRADE, 0.0), &["state stepFailed"]);
    assert_eq!(f.set_state(saved), fmi2OK);
    assert_eq!(f.get_r(vr::ROAD_GRADE), 0.0, "the inputs of the snapshot are back");
    let mut rest = f.run(5, 0.01);
    let mut whole = expected[..5].to_vec();
    whole.append(&mut rest);
    assert_eq!(whole, expected);
    f.free_state(saved);
}

// ---- FMU state ---------------------------------------------------------------------------

#[test]
fn get_fmu_state_updates_in_place() {
    let f = Fmu::new("inplace");
    f.init();
    let s = f.get_state();
    let mut same = s;
    f.run(3, 0.01);
    let after_three = f.get_r(vr::ENGINE_SPEED);
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut same) }, fmi2OK);
    assert_eq!(same, s, "the same pointer, updated");
    f.run(3, 0.01);
    assert_eq!(f.set_state(s), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), after_three);
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 3);
    // A state of another model is refused.
    let m = Fmu::mini("mini");
    let ms = m.get_state();
    f.expect_error(f.set_state(ms), &["GUID {mini-test-model}"]);
    let mut p = ms;
    f.expect_error(unsafe { fmi2FreeFMUstate(f.c, &mut p) }, &["GUID"]);
    m.free_state(ms);
    f.free_state(s);
}

#[test]
fn serialize_deserialize_into_a_fresh_instance_continues_bit_identically() {
    let a = Fmu::new("a");
    a.init();
    assert_eq!(a.set_r(vr::THROTTLE, 0.6), fmi2OK);
    a.run(7, 0.01);
    let s = a.get_state();
    let bytes = a.serialize(s);
    assert_eq!(a.serialize(s), bytes, "deterministic");
    a.free_state(s);
    let expected = a.run(20, 0.01);
    let expected_flag = a.get_b(vr::CLUTCH1_LOCKED);

    let b = Fmu::new("b");
    let (status, state) = b.deserialize(&bytes);
    assert_eq!(status, fmi2OK, "{:?}", b.records());
    assert_eq!(b.set_state(state), fmi2OK, "from instantiated into stepComplete");
    b.free_state(state);
    assert_eq!(b.get_r(vr::THROTTLE), 0.6);
    assert_eq!(b.run(20, 0.01), expected);
    assert_eq!(b.get_b(vr::CLUTCH1_LOCKED), expected_flag);

    // Deserializing over an existing state replaces it.
    let c = Fmu::new("c");
    c.init();
    let mut existing = c.get_state();
    let before = existing;
    assert_eq!(unsafe { fmi2DeSerializeFMUstate(c.c, bytes.as_ptr().cast(), bytes.len(), &mut existing) }, fmi2OK);
    assert_eq!(existing, before);
    assert_eq!(c.set_state(existing), fmi2OK);
    assert_eq!(c.run(20, 0.01), expected);
    c.free_state(existing);
}

#[test]
fn every_corruption_of_a_serialized_state_is_rejected() {
    let a = Fmu::new("corrupt");
    a.init();
    a.run(3, 0.01);
    let s = a.get_state();
    let good = a.serialize(s);
    a.free_state(s);
    let guid_at = 8 + 4 + 4;
    let recrc = |mut body: Vec<u8>| {
        body.truncate(body.len() - 4);
        let crc = crc32fast::hash(&body);
        body.extend_from_slice(&crc.to_le_bytes());
        body
    };
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (good[..good.len() - 1].to_vec(), "truncated"),
        (good[..10].to_vec(), "truncated"),
        (Vec::new(), "truncated"),
        (
            {
                let mut b = good.clone();
                b[0] = b'X';
                b
            },
            "wrong magic",
        ),
        (
            {
                let mut b = good.clone();
                b[8] = 1;
                b
            },
            "format version 1; this binary reads version 3",
        ),
        (
            {
                let mut b = good.clone();
                b[guid_at + 1] = if b[guid_at + 1] == b'0' { b'1' } else { b'0' };
                recrc(b)
            },
            "belongs to the model with GUID",
        ),
        (
            {
                let mut b = good.clone();
                let n = b.len();
                b[n - 10] ^= 0x01;
                b
            },
            "CRC",
        ),
        (
            {
                let mut b = good.clone();
                b.extend_from_slice(b"xx");
                b
            },
            "2 trailing bytes",
        ),
    ];
    // A payload that is not a snapshot (valid CRC).
    let header_len = guid_at + GUID.len();
    let mut forged = good[..header_len].to_vec();
    forged.extend_from_slice(&3u64.to_le_bytes());
    forged.extend_from_slice(&[0xff, 0xff, 0xff]);
    forged.extend_from_slice(&[0; 4]);
    cases.push((recrc(forged), "cannot be decoded"));
    // A snapshot whose shape does not fit the model.
    let mut snapshot: state::Snapshot<TestModel> = state::deserialize(GUID, &good).unwrap();
    snapshot.values.real.pop();
    cases.push((state::serialize(GUID, &snapshot).unwrap(), "Real/Integer/Boolean/String values"));

    let b = Fmu::new("victim");
    b.init();
    for (bytes, expected) in cases {
        let (status, state) = b.deserialize(&bytes);
        assert!(state.is_null());
        b.expect_error(status, &["fmi2DeSerializeFMUstate", expected]);
    }
    // A state of another model.
    let m = Fmu::mini("mini");
    let ms = m.get_state();
    let mini_bytes = m.serialize(ms);
    m.free_state(ms);
    let (status, _) = b.deserialize(&mini_bytes);
    b.expect_error(status, &["GUID {mini-test-model}"]);
    assert_eq!(b.run(2, 0.01).len(), 4, "the instance is untouched");
}

#[test]
fn reset_reruns_identically_and_keeps_logging_settings() {
    let f = Fmu::new("reset");
    assert_eq!(f.debug_logging(true, &["logEvents"]), fmi2OK);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.9), fmi2OK);
    let first = f.run(10, 0.01);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2OK);
    f.clear();
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::THROTTLE), 0.3, "start values are back");
    assert_eq!(f.exit(), fmi2OK);
    assert!(f.records().iter().any(|r| r.category == "logEvents"), "logging settings kept");
    assert_eq!(f.set_r(vr::THROTTLE, 0.9), fmi2OK);
    assert_eq!(f.run(10, 0.01), first);
}

// ---- time --------------------------------------------------------------------------------

#[test]
fn time_consistency_step_size_and_stop_time() {
    let f = Fmu::new("time");
    f.init();
    f.expect_error(f.step(0.5, 0.01), &["currentCommunicationPoint 0.5 is not the instance time 0"]);
    f.expect_error(f.step(0.0, 0.0), &["communicationStepSize 0 must be a finite number > 0"]);
    f.expect_error(f.step(0.0, -0.1), &["communicationStepSize -0.1"]);
    f.expect_error(f.step(0.0, f64::NAN), &["communicationStepSize NaN"]);
    f.expect_error(f.step(0.0, f64::INFINITY), &["communicationStepSize inf"]);
    f.expect_error(f.step(f64::NAN, 0.1), &["currentCommunicationPoint NaN is not finite"]);
    assert_eq!(f.step(1e-12, 0.01), fmi2OK, "within the time tolerance");
    assert_eq!(f.time(), 1e-12 + 0.01, "the instance takes the master's t + h");
    f.expect_error(f.step(0.01 + 2e-9, 0.01), &["time tolerance"]);
    let t = f.time();
    for h in [0.02, 0.005, 0.1] {
        assert_eq!(f.step(f.time(), h), fmi2OK, "variable step sizes");
    }
    assert_eq!(f.time(), ((t + 0.02) + 0.005) + 0.1);

    // No drift over many steps: the instance time is exactly the master's accumulated time.
    let g = Fmu::new("drift");
    g.init();
    let mut t = 0.0;
    for _ in 0..1000 {
        assert_eq!(g.step(t, 0.001), fmi2OK);
        t += 0.001;
        assert_eq!(g.time().to_bits(), t.to_bits());
    }

    // Stop time.
    let s = Fmu::new("stop");
    assert_eq!(s.setup(Some(0.05)), fmi2OK);
    assert_eq!(s.enter(), fmi2OK);
    assert_eq!(s.exit(), fmi2OK);
    s.run(5, 0.01);
    let t = s.time();
    s.expect_error(s.step(t, 0.01), &["past the stop time 0.05"]);
    let s = Fmu::new("stop2");
    assert_eq!(s.setup(Some(1.0)), fmi2OK);
    assert_eq!(s.enter(), fmi2OK);
    assert_eq!(s.exit(), fmi2OK);
    s.expect_error(s.step(0.0, 1.0 + 1e-6), &["past the stop time 1"]);
    assert_eq!(s.step(0.0, 1.0 + 1e-12), fmi2OK, "within the tolerance of the stop time");
}

#[test]
fn setup_experiment_checks_and_tolerance_reaches_the_model() {
    let f = Fmu::new("setup");
    unsafe {
        f.expect_error(fmi2SetupExperiment(f.c, 1, 0.0, 0.0, 0, 0.0), &["tolerance 0 must be a finite number > 0"]);
        f.expect_error(fmi2SetupExperiment(f.c, 1, -1e-6, 0.0, 0, 0.0), &["tolerance -0.000001"]);
        f.expect_error(fmi2SetupExperiment(f.c, 1, f64::NAN, 0.0, 0, 0.0), &["tolerance NaN"]);
        f.expect_error(
            fmi2SetupExperiment(f.c, 0, 0.0, 2.0, 1, 1.0),
            &["stopTime 1 must be finite and not before startTime 2"],
        );
        f.expect_error(fmi2SetupExperiment(f.c, 0, 0.0, f64::INFINITY, 0, 0.0), &["startTime inf"]);
        assert_eq!(fmi2SetupExperiment(f.c, 0, -5.0, 1.5, 0, 0.0), fmi2OK, "an undefined tolerance is not checked");
        assert_eq!(f.enter(), fmi2OK);
        assert_eq!(f.exit(), fmi2OK);
    }
    assert_eq!(f.time(), 1.5, "start time");
    f.expect_error(f.step(0.0, 0.1), &["not the instance time 1.5"]);
    assert_eq!(f.step(1.5, 0.1), fmi2OK);

    let tolerance_of = |tolerance: Option<f64>| {
        let f = Fmu::with("tol", GUID, None, true);
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(f.c, tolerance.is_some() as i32, tolerance.unwrap_or(0.0), 0.0, 0, 0.0),
                fmi2OK
            )
        };
        assert_eq!(f.enter(), fmi2OK);
        assert_eq!(f.exit(), fmi2OK);
        assert_eq!(f.step(0.0, 0.1), fmi2OK);
        f.records().into_iter().find(|r| r.message.starts_with("step 1 ")).unwrap().message
    };
    assert!(tolerance_of(Some(1e-3)).contains("(tolerance 0.001)"));
    assert!(tolerance_of(None).contains("(tolerance 0.0000001)"), "the XML default 1e-7");
}

// ---- independence and threads -------------------------------------------------------------

fn simulate(name: &str, throttle: f64, n: usize) -> Vec<u64> {
    let f = Fmu::new(name);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, throttle), fmi2OK);
    f.run(n, 0.01)
}

#[test]
fn two_instances_are_independent() {
    let a = Fmu::new("A");
    let b = Fmu::new("B");
    a.init();
    b.init();
    assert_eq!(a.set_r(vr::THROTTLE, 0.2), fmi2OK);
    assert_eq!(b.set_r(vr::THROTTLE, 0.9), fmi2OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(a.step(t, 0.01), fmi2OK);
        assert_eq!(b.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    assert_eq!(a.run(0, 0.01), simulate("solo-a", 0.2, 10)[10..]);
    assert_ne!(a.get_r(vr::ENGINE_SPEED), b.get_r(vr::ENGINE_SPEED));
    // An error in one leaves the other alone, and each logs to its own logger.
    assert_eq!(a.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.9e5), fmi2OK);
    assert_eq!(a.step(t, 0.01), fmi2Error);
    assert_eq!(b.step(t, 0.01), fmi2OK);
    assert!(b.errors().is_empty());
    assert!(a.records().iter().all(|r| r.instance == "A"));
}

#[test]
fn instances_on_several_threads() {
    let expected = simulate("main", 0.4, 300);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4).map(|i| scope.spawn(move || simulate(&format!("thread-{i}"), 0.4, 300))).collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), expected);
        }
    });
    // An instance made on one thread and stepped on others, one at a time.
    let f = Fmu::new("travelling");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.4), fmi2OK);
    let f = std::thread::spawn(move || {
        f.run(100, 0.01);
        f
    })
    .join()
    .unwrap();
    let f = std::thread::spawn(move || {
        f.run(200, 0.01);
        f
    })
    .join()
    .unwrap();
    assert_eq!(f.run(0, 0.01), expected[300..]);
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), expected[299]);
}

#[test]
fn many_instantiate_free_cycles() {
    for i in 0..200 {
        let f = Fmu::new(&format!("cycle-{i}"));
        f.init();
        assert_eq!(f.step(0.0, 0.01), fmi2OK);
        let s = f.get_state();
        if i % 2 == 0 {
            f.free_state(s);
        } else {
            let _ = f.serialize(s);
            f.free_state(s);
        }
    }
}
