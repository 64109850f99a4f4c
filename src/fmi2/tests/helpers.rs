//! The test registry and `Fmu`, an instance driven through the exported C functions.

use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

use super::super::exports::*;
use super::super::ffi::fmi2Status::*;
use super::super::ffi::*;
use super::super::recorder::{Record, Recorder};
use super::super::registry::{entry, ModelEntry};
use super::super::test_model::{MiniModel, TestModel, MINI_GUID};
use crate::generated::powertrain::{vr, GUID};

pub(super) static TEST_MODELS: &[ModelEntry] = &[entry::<TestModel>(), entry::<MiniModel>()];

/// Instantiate from the test registry; returns the component (maybe NULL) and the recorder.
pub(super) fn instantiate(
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

pub(super) struct Fmu {
    pub(super) c: fmi2Component,
    pub(super) recorder: Box<Recorder>,
}

// SAFETY: an instance may move between threads (used by one thread at a time).
unsafe impl Send for Fmu {}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) };
    }
}

impl Fmu {
    pub(super) fn with(name: &str, guid: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let (c, recorder) = instantiate(TEST_MODELS, Some(name), fmi2CoSimulation, Some(guid), uri, logging_on);
        assert!(!c.is_null(), "instantiate failed: {:?}", recorder.records.lock().unwrap());
        Fmu { c, recorder }
    }
    pub(super) fn new(name: &str) -> Fmu {
        Fmu::with(name, GUID, Some("file:///tmp/dct-fmu-test/resources"), false)
    }
    pub(super) fn mini(name: &str) -> Fmu {
        Fmu::with(name, MINI_GUID, None, false)
    }
    pub(super) fn records(&self) -> Vec<Record> {
        self.recorder.records.lock().unwrap().clone()
    }
    pub(super) fn clear(&self) {
        self.recorder.records.lock().unwrap().clear();
    }
    pub(super) fn last(&self) -> String {
        self.records().last().map(|r| r.message.clone()).unwrap_or_default()
    }
    pub(super) fn errors(&self) -> Vec<String> {
        self.records().into_iter().filter(|r| r.status == fmi2Error).map(|r| r.message).collect()
    }
    /// The one error of the last call must mention every word.
    pub(super) fn expect_error(&self, status: fmi2Status, words: &[&str]) {
        assert_eq!(status, fmi2Error, "records: {:?}", self.records());
        let message = self.last();
        for w in words {
            assert!(message.contains(w), "error message {message:?} lacks {w:?}");
        }
        self.clear();
    }
    pub(super) fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe { fmi2SetupExperiment(self.c, fmi2False, 0.0, 0.0, stop.is_some() as i32, stop.unwrap_or(0.0)) }
    }
    pub(super) fn enter(&self) -> fmi2Status {
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub(super) fn exit(&self) -> fmi2Status {
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    pub(super) fn init(&self) {
        assert_eq!(self.setup(None), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        assert_eq!(self.exit(), fmi2OK, "{:?}", self.records());
    }
    pub(super) fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, fmi2True) }
    }
    pub(super) fn set_r(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    pub(super) fn get_r(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn set_i(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetInteger(self.c, &vr, 1, &x) }
    }
    pub(super) fn get_i(&self, vr: u32) -> i32 {
        let mut x = i32::MIN;
        assert_eq!(unsafe { fmi2GetInteger(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn set_b(&self, vr: u32, x: i32) -> fmi2Status {
        unsafe { fmi2SetBoolean(self.c, &vr, 1, &x) }
    }
    pub(super) fn get_b(&self, vr: u32) -> i32 {
        let mut x = -1;
        assert_eq!(unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut x) }, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn set_s(&self, vr: u32, x: Option<&str>) -> fmi2Status {
        let s = x.map(|s| CString::new(s).unwrap());
        let p = s.as_ref().map_or(null(), |s| s.as_ptr());
        unsafe { fmi2SetString(self.c, &vr, 1, &p) }
    }
    pub(super) fn get_s(&self, vr: u32) -> String {
        let mut p: fmi2String = null();
        assert_eq!(unsafe { fmi2GetString(self.c, &vr, 1, &mut p) }, fmi2OK);
        unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
    }
    pub(super) fn time(&self) -> f64 {
        let mut t = f64::NAN;
        assert_eq!(unsafe { fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut t) }, fmi2OK);
        t
    }
    pub(super) fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(unsafe { fmi2GetFMUstate(self.c, &mut s) }, fmi2OK, "{:?}", self.records());
        assert!(!s.is_null());
        s
    }
    pub(super) fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { fmi2SetFMUstate(self.c, s) }
    }
    pub(super) fn free_state(&self, mut s: fmi2FMUstate) {
        assert_eq!(unsafe { fmi2FreeFMUstate(self.c, &mut s) }, fmi2OK);
        assert!(s.is_null());
    }
    pub(super) fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(unsafe { fmi2SerializedFMUstateSize(self.c, s, &mut size) }, fmi2OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(unsafe { fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr().cast(), size) }, fmi2OK);
        bytes
    }
    pub(super) fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        let status = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (status, s)
    }
    pub(super) fn debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let pointers: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { fmi2SetDebugLogging(self.c, on as i32, pointers.len(), pointers.as_ptr()) }
    }
    /// `n` steps of `h` from the current time, the master accumulating t += h.
    pub(super) fn run(&self, n: usize, h: f64) -> Vec<u64> {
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
