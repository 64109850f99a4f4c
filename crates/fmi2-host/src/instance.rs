//! One FMU instance, driven through a function table.

use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

use crate::recorder::{Record, Recorder};

/// What the instance logs into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Logger {
    /// A [`Recorder`]: every message is kept, [`Instance::records`] returns them.
    Recording,
    /// A callback struct whose `logger` is NULL (the FMU must cope: FMI 2.0 makes it optional in
    /// practice, and some importers pass none).
    Null,
}

/// The arguments of fmi2Instantiate. `None` passes NULL (to test how an FMU refuses it).
#[derive(Debug, Clone, Copy)]
pub struct Instantiation<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: fmi2Type,
    pub guid: Option<&'a str>,
    pub resource_uri: Option<&'a str>,
    pub visible: bool,
    pub logging_on: bool,
    pub logger: Logger,
}

impl<'a> Instantiation<'a> {
    /// A co-simulation instance `name` of the model `guid`: no resource location, logging
    /// off, messages recorded.
    pub fn new(name: &'a str, guid: &'a str) -> Self {
        Instantiation {
            name: Some(name),
            fmu_type: fmi2CoSimulation,
            guid: Some(guid),
            resource_uri: None,
            visible: false,
            logging_on: false,
            logger: Logger::Recording,
        }
    }

    /// With the `fmuResourceLocation` URI (`file:///…/resources`).
    pub fn resources(self, uri: Option<&'a str>) -> Self {
        Instantiation { resource_uri: uri, ..self }
    }

    /// With `loggingOn`.
    pub fn logging(self, on: bool) -> Self {
        Instantiation { logging_on: on, ..self }
    }

    /// Logging into `logger`.
    pub fn logger(self, logger: Logger) -> Self {
        Instantiation { logger, ..self }
    }
}

/// An instance: every method is one FMI call and returns the FMU's status as it is.
pub struct Instance<'f> {
    functions: &'f Functions,
    c: fmi2Component,
    /// Boxed: its address is the instance's `componentEnvironment`.
    recorder: Option<Box<Recorder>>,
}

// SAFETY: FMI 2.0 lets an instance move between threads as long as one thread at a time calls
// it, which `&mut`/ownership of the `Instance` guarantees for the calls that change it.
unsafe impl Send for Instance<'_> {}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` is the live component this instance owns.
        unsafe { (self.functions.free_instance)(self.c) };
    }
}

fn c_string(text: Option<&str>) -> Option<CString> {
    text.map(|t| CString::new(t).expect("an FMI string argument has no NUL inside"))
}

fn pointer(text: &Option<CString>) -> fmi2String {
    text.as_ref().map_or(null(), |t| t.as_ptr())
}

/// `true`/`false` as fmi2Boolean.
fn boolean(x: bool) -> fmi2Boolean {
    if x {
        fmi2True
    } else {
        fmi2False
    }
}

impl<'f> Instance<'f> {
    /// fmi2Instantiate; on NULL, the messages the FMU logged while refusing.
    pub fn new(functions: &'f Functions, how: &Instantiation) -> Result<Self, Vec<Record>> {
        let recorder = (how.logger == Logger::Recording).then(Box::<Recorder>::default);
        let callbacks = match &recorder {
            Some(r) => r.callbacks(),
            None => fmi2CallbackFunctions {
                logger: None,
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: null_mut(),
            },
        };
        let (name, guid, uri) = (c_string(how.name), c_string(how.guid), c_string(how.resource_uri));
        // SAFETY: NUL-terminated strings or NULL, and a callback struct that outlives the
        // instance (the recorder is boxed and owned by it; a NULL logger needs nothing).
        let c = unsafe {
            (functions.instantiate)(
                pointer(&name),
                how.fmu_type,
                pointer(&guid),
                pointer(&uri),
                &callbacks,
                boolean(how.visible),
                boolean(how.logging_on),
            )
        };
        if c.is_null() {
            return Err(recorder.map(|r| r.records()).unwrap_or_default());
        }
        Ok(Instance { functions, c, recorder })
    }

    /// The `fmi2Component`, for calls this type does not wrap (bad arguments on purpose).
    pub fn component(&self) -> fmi2Component {
        self.c
    }

    pub fn functions(&self) -> &'f Functions {
        self.functions
    }

    // ---- what the instance logged -------------------------------------------------------------

    /// Every recorded message (none with [`Logger::Null`]).
    pub fn records(&self) -> Vec<Record> {
        self.recorder.as_ref().map(|r| r.records()).unwrap_or_default()
    }

    pub fn clear(&self) {
        if let Some(r) = &self.recorder {
            r.clear();
        }
    }

    /// The messages logged with `status`.
    pub fn messages(&self, status: fmi2Status) -> Vec<String> {
        self.records().into_iter().filter(|r| r.status == status).map(|r| r.message).collect()
    }

    /// The messages logged with fmi2Error.
    pub fn errors(&self) -> Vec<String> {
        self.messages(fmi2Error)
    }

    /// The last message, or "".
    pub fn last_message(&self) -> String {
        self.records().pop().map(|r| r.message).unwrap_or_default()
    }

    // ---- the life cycle -----------------------------------------------------------------------

    /// fmi2SetupExperiment without tolerance from 0, to `stop` if given.
    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        self.setup_experiment(None, 0.0, stop)
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY (this and every call below): `c` is live; pointers are valid for the lengths.
        unsafe {
            (self.functions.setup_experiment)(
                self.c,
                boolean(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                boolean(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter(&self) -> fmi2Status {
        unsafe { (self.functions.enter_initialization_mode)(self.c) }
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { (self.functions.exit_initialization_mode)(self.c) }
    }

    /// setup (from 0, no stop), enter and exit initialization mode: the worst status, stopping
    /// at the first that is worse than fmi2Warning.
    pub fn init(&self) -> fmi2Status {
        let calls: [fn(&Self) -> fmi2Status; 3] = [|i| i.setup(None), Self::enter, Self::exit];
        let mut worst = fmi2OK;
        for call in calls {
            let status = call(self);
            if status > fmi2Warning {
                return status;
            }
            worst = worst.max(status);
        }
        worst
    }

    /// fmi2DoStep from `t` over `h`, noSetFMUStatePriorToCurrentPoint = true.
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.functions.do_step)(self.c, t, h, fmi2True) }
    }

    /// `n` steps of `h` from the last successful time, the time accumulated as t += h; the first
    /// status worse than fmi2Warning ends the run and is returned, else the worst.
    pub fn run(&self, n: usize, h: f64) -> fmi2Status {
        let (status, mut t) = self.last_successful_time();
        if status != fmi2OK {
            return status;
        }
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

    pub fn terminate(&self) -> fmi2Status {
        unsafe { (self.functions.terminate)(self.c) }
    }

    pub fn reset(&self) -> fmi2Status {
        unsafe { (self.functions.reset)(self.c) }
    }

    /// fmi2SetDebugLogging.
    pub fn debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories.iter().map(|c| CString::new(*c).unwrap()).collect();
        let pointers: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { (self.functions.set_debug_logging)(self.c, boolean(on), pointers.len(), pointers.as_ptr()) }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (fmi2Status, f64) {
        let mut t = f64::NAN;
        let status = unsafe { (self.functions.get_real_status)(self.c, fmi2LastSuccessfulTime, &mut t) };
        (status, t)
    }

    // ---- values -------------------------------------------------------------------------------

    pub fn set_reals(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_integers(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// Booleans as the raw fmi2Boolean integers (to pass values other than 0 and 1).
    pub fn set_booleans(&self, vrs: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    /// Strings; `None` passes a NULL string.
    pub fn set_strings(&self, vrs: &[u32], values: &[Option<&str>]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        let owned: Vec<Option<CString>> = values.iter().map(|v| c_string(*v)).collect();
        let pointers: Vec<fmi2String> = owned.iter().map(pointer).collect();
        unsafe { (self.functions.set_string)(self.c, vrs.as_ptr(), vrs.len(), pointers.as_ptr()) }
    }

    pub fn get_reals(&self, vrs: &[u32], values: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.get_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    }

    pub fn get_integers(&self, vrs: &[u32], values: &mut [i32]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.get_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    }

    /// Booleans as the raw fmi2Boolean integers the FMU wrote.
    pub fn get_booleans(&self, vrs: &[u32], values: &mut [fmi2Boolean]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        unsafe { (self.functions.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) }
    }

    /// Strings, copied out (a NULL string reads as "").
    pub fn get_strings(&self, vrs: &[u32]) -> (fmi2Status, Vec<String>) {
        let mut pointers: Vec<fmi2String> = vec![null(); vrs.len()];
        let status = unsafe { (self.functions.get_string)(self.c, vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr()) };
        let text = |p: fmi2String| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the FMU returns NUL-terminated strings valid until its next call.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        (status, pointers.into_iter().map(text).collect())
    }

    pub fn set_real(&self, vr: u32, x: f64) -> fmi2Status {
        self.set_reals(&[vr], &[x])
    }

    pub fn set_integer(&self, vr: u32, x: i32) -> fmi2Status {
        self.set_integers(&[vr], &[x])
    }

    pub fn set_boolean(&self, vr: u32, x: bool) -> fmi2Status {
        self.set_booleans(&[vr], &[boolean(x)])
    }

    pub fn set_string(&self, vr: u32, x: Option<&str>) -> fmi2Status {
        self.set_strings(&[vr], &[x])
    }

    pub fn get_real(&self, vr: u32) -> (fmi2Status, f64) {
        let mut x = [f64::NAN];
        (self.get_reals(&[vr], &mut x), x[0])
    }

    pub fn get_integer(&self, vr: u32) -> (fmi2Status, i32) {
        let mut x = [i32::MIN];
        (self.get_integers(&[vr], &mut x), x[0])
    }

    /// The raw fmi2Boolean (-1 if the FMU wrote nothing).
    pub fn get_boolean(&self, vr: u32) -> (fmi2Status, fmi2Boolean) {
        let mut x = [-1];
        (self.get_booleans(&[vr], &mut x), x[0])
    }

    pub fn get_string(&self, vr: u32) -> (fmi2Status, String) {
        let (status, mut text) = self.get_strings(&[vr]);
        (status, text.pop().unwrap_or_default())
    }

    // ---- FMU states ---------------------------------------------------------------------------
    //
    // An `fmi2FMUstate` is the FMU's opaque handle: this importer never dereferences it, it hands
    // it back to the FMU, whose job is to check it (the conformance tests pass NULL, freed and
    // foreign states on purpose). Hence safe methods taking the raw handle.

    pub fn get_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        (unsafe { (self.functions.get_fmu_state)(self.c, &mut s) }, s)
    }

    #[allow(clippy::not_unsafe_ptr_arg_deref)] // the FMU checks the handle (above)
    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { (self.functions.set_fmu_state)(self.c, s) }
    }

    /// fmi2FreeFMUstate: the FMU sets `*s` to NULL.
    pub fn free_state(&self, s: &mut fmi2FMUstate) -> fmi2Status {
        unsafe { (self.functions.free_fmu_state)(self.c, s) }
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate: the bytes, or the failing status.
    #[allow(clippy::not_unsafe_ptr_arg_deref)] // the FMU checks the handle (above)
    pub fn serialize(&self, s: fmi2FMUstate) -> Result<Vec<u8>, fmi2Status> {
        let mut size = 0usize;
        let status = unsafe { (self.functions.serialized_fmu_state_size)(self.c, s, &mut size) };
        if status != fmi2OK {
            return Err(status);
        }
        let mut bytes = vec![0u8; size];
        let status = unsafe { (self.functions.serialize_fmu_state)(self.c, s, bytes.as_mut_ptr().cast(), size) };
        if status != fmi2OK {
            return Err(status);
        }
        Ok(bytes)
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = null_mut();
        let status =
            unsafe { (self.functions.de_serialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut s) };
        (status, s)
    }

    /// The serialized state of the instance now (get, serialize, free).
    pub fn state_bytes(&self) -> Result<Vec<u8>, fmi2Status> {
        let (status, mut s) = self.get_state();
        if status != fmi2OK {
            return Err(status);
        }
        let bytes = self.serialize(s);
        let freed = self.free_state(&mut s);
        let bytes = bytes?;
        if freed != fmi2OK {
            return Err(freed);
        }
        Ok(bytes)
    }
}
