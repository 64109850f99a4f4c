//! fmi2Get*/fmi2Set* of variable values (the exports of exports.rs, split for size).

use super::*;

// ---- Getting and setting variable values -------------------------------------------------

macro_rules! getter {
    ($name:ident, $function:ident, $t:ty, $method:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> fmi2Status {
            unsafe {
                call(
                    c,
                    Function::$function,
                    || format!("{}(nvr={nvr}, vr={:?})", stringify!($name), input_for_log(vr, nvr)),
                    |instance| {
                        let vr = attempt!(input(instance, vr, nvr, "vr[]"));
                        let value = attempt!(output(instance, value, nvr, "value[]"));
                        instance.$method(vr, value)
                    },
                )
            }
        }
    };
}

macro_rules! setter {
    ($name:ident, $function:ident, $t:ty, $method:ident) => {
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            unsafe {
                call(
                    c,
                    Function::$function,
                    || {
                        format!(
                            "{}(nvr={nvr}, vr={:?}, value={:?})",
                            stringify!($name),
                            input_for_log(vr, nvr),
                            input_for_log(value, nvr)
                        )
                    },
                    |instance| {
                        let vr = attempt!(input(instance, vr, nvr, "vr[]"));
                        let value = attempt!(input(instance, value, nvr, "value[]"));
                        instance.$method(vr, value)
                    },
                )
            }
        }
    };
}

/// The array for a logCalls message (empty if NULL).
unsafe fn input_for_log<'a, T>(ptr: *const T, n: usize) -> &'a [T] {
    if ptr.is_null() || n == 0 || ptr.align_offset(std::mem::align_of::<T>()) != 0 || too_long::<T>(n) {
        &[]
    } else {
        // SAFETY: as in `input`.
        unsafe { std::slice::from_raw_parts(ptr, n) }
    }
}

getter!(fmi2GetReal, GetReal, fmi2Real, get_real);
getter!(fmi2GetInteger, GetInteger, fmi2Integer, get_integer);
getter!(fmi2GetBoolean, GetBoolean, fmi2Boolean, get_boolean);
getter!(fmi2GetString, GetString, fmi2String, get_string);
setter!(fmi2SetReal, SetReal, fmi2Real, set_real);
setter!(fmi2SetInteger, SetInteger, fmi2Integer, set_integer);
setter!(fmi2SetBoolean, SetBoolean, fmi2Boolean, set_boolean);

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SetString,
            || {
                let texts: Vec<Option<String>> =
                    input_for_log(value, nvr).iter().map(|&p| c_str(p).map(|s| s.into_owned())).collect();
                format!("fmi2SetString(nvr={nvr}, vr={:?}, value={texts:?})", input_for_log(vr, nvr))
            },
            |instance| {
                let vr = attempt!(input(instance, vr, nvr, "vr[]"));
                let pointers = attempt!(input(instance, value, nvr, "value[]"));
                // SAFETY: the importer passes NUL-terminated strings (or NULL, rejected later).
                let strings: Vec<Option<&CStr>> =
                    pointers.iter().map(|&p| (!p.is_null()).then(|| CStr::from_ptr(p))).collect();
                instance.set_string(vr, &strings)
            },
        )
    }
}
