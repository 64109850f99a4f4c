//! The test registry, its function table, and `Fmu`: an instance of a test model driven through
//! the exported C functions by the `fmi2-host` importer, with asserting shorthands.

use std::ops::Deref;

use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;
use fmi2_host::{Instance, Instantiation};

use super::super::exports::*;
use super::super::registry::{entry, ModelEntry};
use super::super::test_model::{MiniModel, TestModel, MINI_GUID};
use crate::generated::powertrain::{vr, GUID};

pub(super) static TEST_MODELS: &[ModelEntry] = &[entry::<TestModel>(), entry::<MiniModel>()];

/// fmi2Instantiate over [`TEST_MODELS`].
unsafe extern "C" fn instantiate_test_model(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    unsafe { instantiate_from(TEST_MODELS, name, fmu_type, guid, resource_location, functions, visible, logging_on) }
}

/// The exports with fmi2Instantiate over the test registry.
pub(super) static TEST_FUNCTIONS: Functions = functions(instantiate_test_model);

/// An instance of a test model.
pub(super) struct Fmu {
    instance: Instance<'static>,
}

impl Deref for Fmu {
    type Target = Instance<'static>;
    fn deref(&self) -> &Instance<'static> {
        &self.instance
    }
}

impl Fmu {
    pub(super) fn with(name: &str, guid: &str, uri: Option<&str>, logging_on: bool) -> Fmu {
        let how = Instantiation::new(name, guid).resources(uri).logging(logging_on);
        let instance = Instance::new(&TEST_FUNCTIONS, &how).unwrap_or_else(|r| panic!("instantiate failed: {r:?}"));
        Fmu { instance }
    }
    pub(super) fn new(name: &str) -> Fmu {
        Fmu::with(name, GUID, Some("file:///tmp/dct-fmu-test/resources"), false)
    }
    pub(super) fn mini(name: &str) -> Fmu {
        Fmu::with(name, MINI_GUID, None, false)
    }
    pub(super) fn into_instance(self) -> Instance<'static> {
        self.instance
    }
    pub(super) fn last(&self) -> String {
        self.last_message()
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
    /// setup, enter, exit: each must give fmi2OK.
    pub(super) fn init(&self) {
        assert_eq!(self.setup(None), fmi2OK);
        assert_eq!(self.enter(), fmi2OK);
        assert_eq!(self.exit(), fmi2OK, "{:?}", self.records());
    }
    pub(super) fn set_r(&self, vr: u32, x: f64) -> fmi2Status {
        self.set_real(vr, x)
    }
    pub(super) fn get_r(&self, vr: u32) -> f64 {
        let (status, x) = self.get_real(vr);
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn set_i(&self, vr: u32, x: i32) -> fmi2Status {
        self.set_integer(vr, x)
    }
    pub(super) fn get_i(&self, vr: u32) -> i32 {
        let (status, x) = self.get_integer(vr);
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        x
    }
    /// A raw fmi2Boolean (values other than 0 and 1 on purpose).
    pub(super) fn set_b(&self, vr: u32, x: fmi2Boolean) -> fmi2Status {
        self.set_booleans(&[vr], &[x])
    }
    pub(super) fn get_b(&self, vr: u32) -> fmi2Boolean {
        let (status, x) = self.get_boolean(vr);
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn set_s(&self, vr: u32, x: Option<&str>) -> fmi2Status {
        self.set_string(vr, x)
    }
    pub(super) fn get_s(&self, vr: u32) -> String {
        let (status, x) = self.get_string(vr);
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        x
    }
    pub(super) fn time(&self) -> f64 {
        let (status, t) = self.last_successful_time();
        assert_eq!(status, fmi2OK);
        t
    }
    /// fmi2GetFMUstate, which must succeed.
    pub(super) fn state(&self) -> fmi2FMUstate {
        let (status, s) = self.get_state();
        assert_eq!(status, fmi2OK, "{:?}", self.records());
        assert!(!s.is_null());
        s
    }
    /// fmi2FreeFMUstate, which must succeed.
    pub(super) fn release(&self, mut s: fmi2FMUstate) {
        assert_eq!(self.free_state(&mut s), fmi2OK);
        assert!(s.is_null());
    }
    /// The serialized bytes of `s`, which must succeed.
    pub(super) fn bytes(&self, s: fmi2FMUstate) -> Vec<u8> {
        self.serialize(s).unwrap_or_else(|status| panic!("serialize: {status:?} {:?}", self.records()))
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
