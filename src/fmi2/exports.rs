//! The C functions of an FMI 2.0 Co-Simulation FMU.
//!
//! Each function: checks the component pointer (NULL or not one of ours → fmi2Error, nothing
//! to log to), runs its body inside `std::panic::catch_unwind` (a panic becomes fmi2Error, is
//! logged, and moves the instance to the error phase; nothing unwinds into C), logs the call
//! under `logCalls` when enabled, checks the call-sequence mask, checks every pointer and length
//! (`n > 0` with a NULL array → fmi2Error; `n = 0` is fine whatever the pointers), and hands
//! Rust slices to the instance (`FmuInstance`).
//!
//! No global state: everything lives in the instance behind `fmi2Component`, so any number of
//! instances, threads (one call per instance at a time, as FMI requires) and load/unload cycles
//! are safe. This layer prints nothing; the only possible output is Rust's default panic
//! message on stderr when a model panics (installing a panic hook would change the host
//! process and dangle after the library is unloaded, so we don't).
//!
//! The `# Safety` contract of every function is the FMI 2.0 standard's: pointers are NULL or
//! valid for the lengths given, `c` is NULL or a live component from `fmi2Instantiate`.
#![allow(non_snake_case, non_upper_case_globals, clippy::missing_safety_doc)]

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::instance::FmuInstance;
use super::logger::Logger;
use super::model::InstanceContext;
use super::phase::Function;
use super::registry::{self, ModelEntry};
use super::state::StateBox;
use super::uri::resource_dir_from_uri;
use fmi2_ffi::*;

const COMPONENT_MAGIC: u64 = 0x4443_5446_4d55_4332; // "2CUMFTCD"

/// What an `fmi2Component` points to.
#[repr(C)]
struct Component {
    /// `COMPONENT_MAGIC` while alive, cleared before the component is freed. First field.
    magic: u64,
    instance: Box<dyn FmuInstance>,
}

use fmi2Status::{fmi2Error as ERROR, fmi2OK as OK};

macro_rules! attempt {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(status) => return status,
        }
    };
}

/// The component behind `c`, or None for NULL / a pointer that is not a live component.
unsafe fn component<'a>(c: fmi2Component) -> Option<&'a mut Component> {
    if c.is_null() || c.align_offset(std::mem::align_of::<Component>()) != 0 {
        return None;
    }
    let component = c.cast::<Component>();
    // SAFETY: the caller passes a component from fmi2Instantiate (or a bad pointer, which the
    // standard does not allow; the magic catches the common case of a freed one).
    if unsafe { std::ptr::addr_of!((*component).magic).read() } != COMPONENT_MAGIC {
        return None;
    }
    Some(unsafe { &mut *component })
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_owned()
    }
}

/// Run `body` for the instance behind `c` as function `f`, with logging, the state check and
/// panic containment.
unsafe fn call(
    c: fmi2Component,
    f: Function,
    describe: impl FnOnce() -> String,
    body: impl FnOnce(&mut dyn FmuInstance) -> fmi2Status,
) -> fmi2Status {
    let Some(component) = (unsafe { component(c) }) else {
        return ERROR;
    };
    let instance: &mut dyn FmuInstance = &mut *component.instance;
    let result = catch_unwind(AssertUnwindSafe(|| {
        if instance.logs_calls() {
            let text = describe();
            instance.log_call(&text);
        }
        if !instance.begin(f) {
            return ERROR;
        }
        body(instance)
    }));
    match result {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(&*payload);
            let _ = catch_unwind(AssertUnwindSafe(move || drop(payload)));
            let _ = catch_unwind(AssertUnwindSafe(|| instance.on_panic(&message)));
            ERROR
        }
    }
}

fn too_long<T>(n: usize) -> bool {
    std::mem::size_of::<T>() != 0 && n > isize::MAX as usize / std::mem::size_of::<T>()
}

/// The C array `ptr[0..n]` as a slice; `n > 0` with NULL (or a misaligned pointer) is an error.
unsafe fn input<'a, T>(
    instance: &mut dyn FmuInstance,
    ptr: *const T,
    n: usize,
    what: &str,
) -> Result<&'a [T], fmi2Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(instance.fail(&format!("{what} is NULL but its length is {n}")));
    }
    if ptr.align_offset(std::mem::align_of::<T>()) != 0 || too_long::<T>(n) {
        return Err(instance.fail(&format!("{what} is misaligned or its length {n} is impossible")));
    }
    // SAFETY: non-NULL, aligned; the importer guarantees n readable elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// The C array `ptr[0..n]` as a mutable slice; `n > 0` with NULL is an error.
unsafe fn output<'a, T>(
    instance: &mut dyn FmuInstance,
    ptr: *mut T,
    n: usize,
    what: &str,
) -> Result<&'a mut [T], fmi2Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(instance.fail(&format!("{what} is NULL but its length is {n}")));
    }
    if ptr.align_offset(std::mem::align_of::<T>()) != 0 || too_long::<T>(n) {
        return Err(instance.fail(&format!("{what} is misaligned or its length {n} is impossible")));
    }
    // SAFETY: non-NULL, aligned; the importer guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A pointer argument that must not be NULL.
unsafe fn out_ref<'a, T>(instance: &mut dyn FmuInstance, ptr: *mut T, what: &str) -> Result<&'a mut T, fmi2Status> {
    Ok(&mut unsafe { output(instance, ptr, 1, what) }?[0])
}

/// A C string argument (NULL → None; not UTF-8 → lossy).
unsafe fn c_str<'a>(ptr: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if ptr.is_null() {
        None
    } else {
        // SAFETY: the importer passes NUL-terminated strings.
        Some(unsafe { CStr::from_ptr(ptr) }.to_string_lossy())
    }
}

/// FMU-state functions need canGetAndSetFMUstate (and serialization canSerializeFMUstate).
fn require_state_capability(instance: &mut dyn FmuInstance, serialize: bool) -> Result<(), fmi2Status> {
    let capabilities = instance.description().capabilities;
    if !capabilities.can_get_and_set_fmu_state {
        return Err(instance.fail("not supported: the modelDescription has canGetAndSetFMUstate=\"false\""));
    }
    if serialize && !capabilities.can_serialize_fmu_state {
        return Err(instance.fail("not supported: the modelDescription has canSerializeFMUstate=\"false\""));
    }
    Ok(())
}

/// One of our FMU states behind `state`, or an error naming the argument.
unsafe fn state_arg<'a>(
    instance: &mut dyn FmuInstance,
    state: fmi2FMUstate,
    what: &str,
) -> Result<&'a mut StateBox, fmi2Status> {
    if state.is_null() {
        return Err(instance.fail(&format!("{what} is NULL")));
    }
    // SAFETY: the importer passes an fmi2FMUstate it got from us (the magic check catches others).
    match unsafe { StateBox::from_ptr(state) } {
        Some(s) => Ok(s),
        None => Err(instance.fail(&format!("{what} is not an FMU state of this FMU (or was already freed)"))),
    }
}

// ---- Inquire platform and version --------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetVersion() -> *const c_char {
    fmi2Version.as_ptr()
}

// ---- Creation and destruction ------------------------------------------------------------

/// fmi2Instantiate over an explicit list of models: the export `export_models!` stamps out at the
/// crate root passes its `MODELS`, tests their own.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_from(
    models: &[ModelEntry],
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| unsafe {
        instantiate_inner(models, instance_name, fmu_type, guid, resource_location, functions, logging_on)
    }));
    result.unwrap_or(std::ptr::null_mut())
}

unsafe fn instantiate_inner(
    models: &[ModelEntry],
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut(); // no logger to say why
    }
    // SAFETY: non-NULL; the importer passes a valid struct (copied: it need not outlive the call).
    let callbacks = unsafe { *functions };
    let name = unsafe { c_str(instance_name) };
    let mut early =
        Logger::new(callbacks.logger, callbacks.componentEnvironment, name.as_deref().unwrap_or(""), &[], false);
    let Some(name) = name.filter(|n| !n.is_empty()) else {
        early.error("fmi2Instantiate: instanceName is NULL or empty");
        return std::ptr::null_mut();
    };
    match fmu_type {
        fmi2CoSimulation => {}
        fmi2ModelExchange => {
            early.error("fmi2Instantiate: fmuType is fmi2ModelExchange, but this FMU supports Co-Simulation only");
            return std::ptr::null_mut();
        }
        other => {
            early.error(&format!(
                "fmi2Instantiate: fmuType {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
            ));
            return std::ptr::null_mut();
        }
    }
    let Some(guid) = (unsafe { c_str(guid) }) else {
        early.error("fmi2Instantiate: fmuGUID is NULL");
        return std::ptr::null_mut();
    };
    let Some(entry) = registry::find(models, &guid) else {
        let served: Vec<String> =
            models.iter().map(|m| format!("{} {}", (m.description)().model_name, (m.description)().guid)).collect();
        let served = if served.is_empty() { "no model".to_owned() } else { served.join(", ") };
        early.error(&format!(
            "fmi2Instantiate: unknown GUID {guid}: the modelDescription.xml does not belong to this binary \
             (it serves: {served})"
        ));
        return std::ptr::null_mut();
    };
    let description = (entry.description)();
    let mut logger = Logger::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        &name,
        description.log_categories,
        logging_on != fmi2False,
    );
    let location = unsafe { c_str(resource_location) };
    logger.debug(
        super::logger::LOG_CALLS,
        &format!("fmi2Instantiate(instanceName=\"{name}\", fmuType=fmi2CoSimulation, fmuGUID=\"{guid}\", fmuResourceLocation={location:?})"),
    );
    let resource_dir = resource_dir(location.as_deref(), &mut logger);
    let context = InstanceContext { instance_name: name.into_owned(), resource_dir };
    match (entry.instantiate)(context, logger) {
        Ok(instance) => Box::into_raw(Box::new(Component { magic: COMPONENT_MAGIC, instance })).cast(),
        Err((message, mut logger)) => {
            logger.error(&format!("fmi2Instantiate: the model could not be created: {message}"));
            std::ptr::null_mut()
        }
    }
}

/// The resources folder of `fmuResourceLocation` (a warning and none when it is NULL or unusable).
fn resource_dir(location: Option<&str>, logger: &mut Logger) -> Option<std::path::PathBuf> {
    match location {
        None => {
            logger.warning("fmi2Instantiate: fmuResourceLocation is NULL; the instance has no resources folder");
            None
        }
        Some(uri) => match resource_dir_from_uri(uri) {
            Ok(dir) => Some(dir),
            Err(e) => {
                logger.warning(&format!("fmi2Instantiate: {e}; the instance has no resources folder"));
                None
            }
        },
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let Some(component) = (unsafe { component(c) }) else { return };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let instance = &mut *component.instance;
        if instance.logs_calls() {
            instance.log_call("fmi2FreeInstance()");
        }
        // An illegal state is logged, but the memory is freed all the same.
        instance.begin(Function::FreeInstance);
    }));
    component.magic = 0;
    // SAFETY: created by Box::into_raw in instantiate_inner; the magic is cleared first.
    let boxed = unsafe { Box::from_raw(c.cast::<Component>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

// ---- Debug logging, experiment, initialization, termination ------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SetDebugLogging,
            || format!("fmi2SetDebugLogging(loggingOn={loggingOn}, nCategories={nCategories})"),
            |instance| {
                let pointers = attempt!(input(instance, categories, nCategories, "categories"));
                let mut names = Vec::with_capacity(pointers.len());
                for (i, &p) in pointers.iter().enumerate() {
                    match c_str(p) {
                        Some(name) => names.push(name.into_owned()),
                        None => return instance.fail(&format!("categories[{i}] is NULL")),
                    }
                }
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                instance.set_debug_logging(loggingOn != fmi2False, &names)
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SetupExperiment,
            || {
                format!("fmi2SetupExperiment(toleranceDefined={toleranceDefined}, tolerance={tolerance}, startTime={startTime}, stopTimeDefined={stopTimeDefined}, stopTime={stopTime})")
            },
            |instance| {
                instance.setup_experiment(
                    (toleranceDefined != fmi2False).then_some(tolerance),
                    startTime,
                    (stopTimeDefined != fmi2False).then_some(stopTime),
                )
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::EnterInitializationMode,
            || "fmi2EnterInitializationMode()".into(),
            |i| i.enter_initialization_mode(),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::ExitInitializationMode,
            || "fmi2ExitInitializationMode()".into(),
            |i| i.exit_initialization_mode(),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, Function::Terminate, || "fmi2Terminate()".into(), |i| i.terminate()) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, Function::Reset, || "fmi2Reset()".into(), |i| i.reset()) }
}

// ---- Getting and setting variable values: exports/values.rs; FMU state and the functions
// this FMU does not advertise: exports/fmu_state.rs.
mod fmu_state;
mod values;
pub use fmu_state::*;
pub use values::*;

// ---- Stepping and status -----------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::DoStep,
            || {
                format!("fmi2DoStep(currentCommunicationPoint={currentCommunicationPoint}, communicationStepSize={communicationStepSize}, noSetFMUStatePriorToCurrentPoint={noSetFMUStatePriorToCurrentPoint})")
            },
            |instance| {
                instance.do_step(
                    currentCommunicationPoint,
                    communicationStepSize,
                    noSetFMUStatePriorToCurrentPoint != fmi2False,
                )
            },
        )
    }
}

macro_rules! status_getter {
    ($name:ident, $function:ident, $t:ty, $method:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component, s: fmi2StatusKind, value: *mut $t) -> fmi2Status {
            unsafe {
                call(
                    c,
                    Function::$function,
                    || format!("{}(s={s})", stringify!($name)),
                    |instance| {
                        let value = attempt!(out_ref(instance, value, "value"));
                        instance.$method(s, value)
                    },
                )
            }
        }
    };
}

status_getter!(fmi2GetStatus, GetStatus, fmi2Status, get_status);
status_getter!(fmi2GetRealStatus, GetRealStatus, fmi2Real, get_real_status);
status_getter!(fmi2GetIntegerStatus, GetIntegerStatus, fmi2Integer, get_integer_status);
status_getter!(fmi2GetBooleanStatus, GetBooleanStatus, fmi2Boolean, get_boolean_status);
status_getter!(fmi2GetStringStatus, GetStringStatus, fmi2String, get_string_status);

/// The table of this layer's exports with `instantiate` (the one export a binary stamps out over
/// its model list, `export_models!`): what an in-process importer calls instead of looking the
/// symbols up. Building it also checks that every export has exactly the type of
/// fmi2FunctionTypes.h.
pub const fn functions(instantiate: fmi2InstantiateTYPE) -> Functions {
    Functions {
        get_types_platform: fmi2GetTypesPlatform,
        get_version: fmi2GetVersion,
        set_debug_logging: fmi2SetDebugLogging,
        instantiate,
        free_instance: fmi2FreeInstance,
        setup_experiment: fmi2SetupExperiment,
        enter_initialization_mode: fmi2EnterInitializationMode,
        exit_initialization_mode: fmi2ExitInitializationMode,
        terminate: fmi2Terminate,
        reset: fmi2Reset,
        get_real: fmi2GetReal,
        get_integer: fmi2GetInteger,
        get_boolean: fmi2GetBoolean,
        get_string: fmi2GetString,
        set_real: fmi2SetReal,
        set_integer: fmi2SetInteger,
        set_boolean: fmi2SetBoolean,
        set_string: fmi2SetString,
        get_fmu_state: fmi2GetFMUstate,
        set_fmu_state: fmi2SetFMUstate,
        free_fmu_state: fmi2FreeFMUstate,
        serialized_fmu_state_size: fmi2SerializedFMUstateSize,
        serialize_fmu_state: fmi2SerializeFMUstate,
        de_serialize_fmu_state: fmi2DeSerializeFMUstate,
        get_directional_derivative: fmi2GetDirectionalDerivative,
        set_real_input_derivatives: fmi2SetRealInputDerivatives,
        get_real_output_derivatives: fmi2GetRealOutputDerivatives,
        do_step: fmi2DoStep,
        cancel_step: fmi2CancelStep,
        get_status: fmi2GetStatus,
        get_real_status: fmi2GetRealStatus,
        get_integer_status: fmi2GetIntegerStatus,
        get_boolean_status: fmi2GetBooleanStatus,
        get_string_status: fmi2GetStringStatus,
    }
}
