//! The FMU-state functions and the ones this FMU does not advertise (the exports of
//! exports.rs, split for size).

use super::*;

// ---- FMU state ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::GetFMUstate,
            || "fmi2GetFMUstate()".into(),
            |instance| {
                attempt!(require_state_capability(instance, false));
                let slot = attempt!(out_ref(instance, FMUstate, "FMUstate"));
                if slot.is_null() {
                    match instance.get_state(None) {
                        Ok(Some(state)) => {
                            *slot = state.into_raw();
                            OK
                        }
                        Ok(None) => OK,
                        Err(status) => status,
                    }
                } else {
                    let existing = attempt!(state_arg(instance, *slot, "*FMUstate (not NULL, so updated in place)"));
                    match instance.get_state(Some(existing)) {
                        Ok(_) => OK,
                        Err(status) => status,
                    }
                }
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SetFMUstate,
            || "fmi2SetFMUstate()".into(),
            |instance| {
                attempt!(require_state_capability(instance, false));
                let state = attempt!(state_arg(instance, FMUstate, "FMUstate"));
                instance.set_state(state)
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::FreeFMUstate,
            || "fmi2FreeFMUstate()".into(),
            |instance| {
                attempt!(require_state_capability(instance, false));
                let slot = attempt!(out_ref(instance, FMUstate, "FMUstate"));
                if slot.is_null() {
                    return OK; // nothing to free
                }
                let state = attempt!(state_arg(instance, *slot, "*FMUstate"));
                if !instance.check_state(state) {
                    return ERROR;
                }
                StateBox::free(state);
                *slot = std::ptr::null_mut();
                OK
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SerializedFMUstateSize,
            || "fmi2SerializedFMUstateSize()".into(),
            |instance| {
                attempt!(require_state_capability(instance, true));
                let size = attempt!(out_ref(instance, size, "size"));
                let state = attempt!(state_arg(instance, FMUstate, "FMUstate"));
                *size = attempt!(instance.serialized_size(state));
                OK
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SerializeFMUstate,
            || format!("fmi2SerializeFMUstate(size={size})"),
            |instance| {
                attempt!(require_state_capability(instance, true));
                let state = attempt!(state_arg(instance, FMUstate, "FMUstate"));
                let bytes = attempt!(output(instance, serializedState.cast::<u8>(), size, "serializedState"));
                instance.serialize_state(state, bytes)
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::DeSerializeFMUstate,
            || format!("fmi2DeSerializeFMUstate(size={size})"),
            |instance| {
                attempt!(require_state_capability(instance, true));
                let bytes = attempt!(input(instance, serializedState.cast::<u8>(), size, "serializedState"));
                let slot = attempt!(out_ref(instance, FMUstate, "FMUstate"));
                if slot.is_null() {
                    match instance.deserialize_state(bytes, None) {
                        Ok(Some(state)) => {
                            *slot = state.into_raw();
                            OK
                        }
                        Ok(None) => OK,
                        Err(status) => status,
                    }
                } else {
                    let existing = attempt!(state_arg(instance, *slot, "*FMUstate (not NULL, so overwritten)"));
                    match instance.deserialize_state(bytes, Some(existing)) {
                        Ok(_) => OK,
                        Err(status) => status,
                    }
                }
            },
        )
    }
}

// ---- Functions this FMU does not advertise -----------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::GetDirectionalDerivative,
            || "fmi2GetDirectionalDerivative()".into(),
            |instance| instance.fail("not supported: the modelDescription has providesDirectionalDerivative=\"false\""),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::SetRealInputDerivatives,
            || "fmi2SetRealInputDerivatives()".into(),
            |instance| {
                instance.fail("not supported: the modelDescription has canInterpolateInputs=\"false\" (inputs are held constant over a step)")
            },
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::GetRealOutputDerivatives,
            || "fmi2GetRealOutputDerivatives()".into(),
            |instance| instance.fail("not supported: the modelDescription has maxOutputDerivativeOrder=\"0\""),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(
            c,
            Function::CancelStep,
            || "fmi2CancelStep()".into(),
            |instance| {
                instance.fail("not supported: canRunAsynchronuously=\"false\", fmi2DoStep never returns fmi2Pending")
            },
        )
    }
}
