//! The importer's logger that records every message of an instance, so that tests can assert on
//! what the FMU said (its status, category and text, and that the format was "%s").
//!
//! The recording logger is a non-variadic `extern "C"` function with one extra string
//! parameter, stored as the variadic `fmi2CallbackLogger` (defining C-variadic functions is not
//! stable Rust). On x86-64 (System V and Windows) and on AArch64 outside Apple, a variadic call
//! passes its first variadic pointer argument exactly like a sixth fixed pointer argument, so
//! the recorder reads the FMU's one "%s" argument correctly; it only reads it when the format
//! is "%s", and records the format so that tests can assert it always is.

use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use fmi2_ffi::*;

/// One logged message.
#[derive(Debug, Clone)]
pub struct Record {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub format: String,
    pub message: String,
}

/// The messages of one instance (its `componentEnvironment`).
#[derive(Default)]
pub struct Recorder {
    pub records: Mutex<Vec<Record>>,
}

impl Recorder {
    /// Callback functions logging into this recorder (which must outlive the instance).
    pub fn callbacks(&self) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: recording_logger(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: self as *const Recorder as *mut c_void,
        }
    }

    pub fn records(&self) -> Vec<Record> {
        self.records.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    pub fn clear(&self) {
        self.records.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

unsafe extern "C" fn record_logger(
    env: *mut c_void,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    argument: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<NULL>".to_owned()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the `componentEnvironment` set by `Recorder::callbacks`.
    let recorder = unsafe { &*(env as *const Recorder) };
    let format = text(format);
    let message = if format == "%s" { text(argument) } else { format!("<unexpected format {format:?}>") };
    let record = Record { instance: text(instance), status, category: text(category), format, message };
    recorder.records.lock().unwrap_or_else(|e| e.into_inner()).push(record);
}

/// The recording logger as the variadic `fmi2CallbackLogger`.
pub fn recording_logger() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    type Variadic = unsafe extern "C" fn(*mut c_void, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    // SAFETY: see the module documentation (same calling convention for this call shape).
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(record_logger as Fixed) })
}
