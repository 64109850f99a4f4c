//! Forwarding log messages to the importer's `fmi2CallbackLogger`.
//!
//! Every message goes out as `logger(env, instanceName, status, category, "%s", message)`: the
//! message is never the format string, so a '%' in a variable name, a file path or an instance
//! name cannot be interpreted by the importer's printf. Interior NUL bytes are replaced by
//! "\0" so that the whole message reaches the importer.
//!
//! Status messages (`logStatusError`, `logStatusWarning`, `logStatusDiscard`) are always
//! forwarded; every other category only while debug logging is on for it (`loggingOn` at
//! fmi2Instantiate switches all of them, fmi2SetDebugLogging each or all).

use std::ffi::{c_void, CString};

use super::model::{LogCategory, ModelLog};
use fmi2_ffi::{fmi2CallbackLogger, fmi2Status};

pub const LOG_STATUS_ERROR: &str = "logStatusError";
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
pub const LOG_STATUS_DISCARD: &str = "logStatusDiscard";
pub const LOG_EVENTS: &str = "logEvents";
pub const LOG_CALLS: &str = "logCalls";

/// The importer's `componentEnvironment`: an opaque pointer we only hand back to its logger.
#[derive(Debug, Clone, Copy)]
struct Environment(*mut c_void);
// SAFETY: we never dereference it; FMI 2.0 lets an instance be used from any thread (one at a
// time), and the importer that passed the pointer with its logger is responsible for it.
unsafe impl Send for Environment {}

/// The importer's logger plus this instance's debug-logging settings.
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: Environment,
    instance_name: CString,
    /// Categories of the modelDescription and whether debug logging is on for each.
    categories: Vec<(&'static str, bool)>,
    /// `enabled(LOG_EVENTS)` and `enabled(LOG_CALLS)`, kept with `categories`: asked in every
    /// call (logCalls) and every step (logEvents), where the name comparisons showed.
    events_on: bool,
    calls_on: bool,
    /// Model warnings forwarded so far (see [`MODEL_WARNING_LIMIT`]).
    model_warnings: usize,
}

/// Model warnings forwarded per instance; the next one says that further ones are dropped. A
/// model warns about conditions it handles (e.g. every step of a run with unconnected inputs),
/// and an importer's log must not grow with the run's length.
pub const MODEL_WARNING_LIMIT: usize = 50;

/// `text` as a C string, interior NULs replaced.
pub fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).expect("NULs replaced")
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: *mut c_void,
        instance_name: &str,
        categories: &[&'static str],
        logging_on: bool,
    ) -> Self {
        let mut logger = Logger {
            callback,
            environment: Environment(environment),
            instance_name: c_string(instance_name),
            categories: categories.iter().map(|c| (*c, logging_on)).collect(),
            events_on: false,
            calls_on: false,
            model_warnings: 0,
        };
        logger.refresh_flags();
        logger
    }

    fn refresh_flags(&mut self) {
        self.events_on = self.enabled(LOG_EVENTS);
        self.calls_on = self.enabled(LOG_CALLS);
    }

    /// `enabled(LOG_CALLS)`.
    pub fn logs_calls(&self) -> bool {
        self.calls_on
    }

    /// A logger that drops everything.
    pub fn silent() -> Self {
        Logger::new(None, std::ptr::null_mut(), "", &[], false)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// Is debug logging on for `category`? (Status categories are logged regardless.)
    pub fn enabled(&self, category: &str) -> bool {
        self.categories.iter().any(|(c, on)| *c == category && *on)
    }

    /// fmi2SetDebugLogging: `categories` empty = all. An unknown category changes nothing and
    /// returns its name.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Result<(), String> {
        if let Some(unknown) = categories.iter().find(|c| !self.categories.iter().any(|(known, _)| known == *c)) {
            let known: Vec<&str> = self.categories.iter().map(|(c, _)| *c).collect();
            return Err(format!(
                "unknown log category \"{unknown}\" (the modelDescription declares: {})",
                known.join(", ")
            ));
        }
        for (category, on) in &mut self.categories {
            if categories.is_empty() || categories.contains(category) {
                *on = logging_on;
            }
        }
        self.refresh_flags();
        Ok(())
    }

    /// Forward one message unconditionally.
    pub fn emit(&mut self, status: fmi2Status, category: &str, message: &str) {
        let Some(callback) = self.callback else { return };
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: the importer gave us this logger with fmi2Instantiate; every pointer passed
        // is a valid NUL-terminated string that outlives the call, and the format "%s" takes
        // exactly the one string argument that follows.
        unsafe {
            callback(
                self.environment.0,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }

    /// Forward a message of a debug category if it is enabled.
    pub fn debug(&mut self, category: &str, message: &str) {
        if self.enabled(category) {
            self.emit(fmi2Status::fmi2OK, category, message);
        }
    }

    pub fn error(&mut self, message: &str) {
        self.emit(fmi2Status::fmi2Error, LOG_STATUS_ERROR, message);
    }

    pub fn warning(&mut self, message: &str) {
        self.emit(fmi2Status::fmi2Warning, LOG_STATUS_WARNING, message);
    }

    pub fn discard(&mut self, message: &str) {
        self.emit(fmi2Status::fmi2Discard, LOG_STATUS_DISCARD, message);
    }

    pub fn fatal(&mut self, message: &str) {
        self.emit(fmi2Status::fmi2Fatal, LOG_STATUS_ERROR, message);
    }

    /// fmi2Reset: the instance starts over, and so does its warning count.
    pub fn reset_model_warnings(&mut self) {
        self.model_warnings = 0;
    }

    /// A warning about a condition the model handles: logged with status fmi2Warning in
    /// `logStatusWarning`, at most [`MODEL_WARNING_LIMIT`] times per instance. The call itself
    /// returns fmi2OK: the model handled the condition and the result is what was asked for,
    /// while importers such as fmusim and OMSimulator end a co-simulation at any other status.
    pub fn model_warning(&mut self, message: &str) {
        self.model_warnings = self.model_warnings.saturating_add(1);
        if self.model_warnings <= MODEL_WARNING_LIMIT {
            self.warning(message);
        } else if self.model_warnings == MODEL_WARNING_LIMIT + 1 {
            self.warning(&format!(
                "{MODEL_WARNING_LIMIT} warnings logged; further warnings of this instance are not logged"
            ));
        }
    }
}

/// `ModelLog` for a model: events go to `logEvents` (when enabled), warnings to
/// `logStatusWarning` (always, up to the limit; the call still returns fmi2OK).
impl ModelLog for Logger {
    fn log(&mut self, category: LogCategory, message: &str) {
        match category {
            LogCategory::Events => self.debug(LOG_EVENTS, message),
            LogCategory::Warning => self.model_warning(message),
        }
    }
    fn enabled(&self, category: LogCategory) -> bool {
        match category {
            LogCategory::Events => self.events_on,
            // warnings are delivered whatever the debug-logging settings, up to the limit
            LogCategory::Warning => self.model_warnings <= MODEL_WARNING_LIMIT,
        }
    }
}
