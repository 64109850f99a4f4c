//! FMU states (fmi2GetFMUstate & co.) and their serialized form.
//!
//! An `fmi2FMUstate` is a `Box<StateBox>` turned into a raw pointer. The box starts with a
//! magic number and the model's GUID, so fmi2SetFMUstate / fmi2FreeFMUstate / serialization
//! can tell one of ours for this model from a foreign or freed pointer (the magic is cleared
//! before the box is freed), and holds the instance's complete snapshot (`Snapshot<M>`: the
//! model struct, all values, time, state-machine phase, experiment settings, lazy-evaluation
//! flags) as `dyn Any`, downcast by the instance of model `M`.
//!
//! Serialized format, version 4 (all integers little-endian; version 1 also held the
//! Powertrain integrator's work vectors, which carry nothing between steps; version 2 lacked the
//! ClutchHydraulics solver's carried-Jacobian origin, src/solver/stiff.rs `Kept`; version 3 held
//! the Powertrain instance's resource folder, a path that differs between machines and platforms
//! and is no part of the model's state, `Model::restore_context`):
//!
//! | bytes | content |
//! | --- | --- |
//! | 8 | magic `b"DCTFMUS\x01"` |
//! | 4 | format version (u32) = 4 |
//! | 4 | GUID length n (u32) |
//! | n | GUID (UTF-8) of the model |
//! | 8 | payload length m (u64) |
//! | m | payload: postcard encoding of `Snapshot<M>` |
//! | 4 | CRC-32 (IEEE, crc32fast) of everything before it |
//!
//! Floats go through postcard as their exact IEEE bits, so a deserialized state continues
//! bit-identically.

use std::any::Any;

use serde::{de::DeserializeOwned, Deserialize, Serialize};

use super::description::{Causality, ModelDescription, Values, VarType};
use super::phase::Phase;

pub const STATE_MAGIC: u64 = 0x5354_4154_4555_4d46; // "FMUESTAT" read as little-endian u64
pub const SERIAL_MAGIC: [u8; 8] = *b"DCTFMUS\x01";
pub const SERIAL_VERSION: u32 = 4;

/// Experiment settings from fmi2SetupExperiment (or the XML defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// The tolerance in use: fmi2SetupExperiment's when defined there, else the XML default.
    pub tolerance: f64,
    pub tolerance_defined: bool,
}

/// Everything an instance of model `M` needs to continue exactly where it was.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub model: M,
    pub values: Values,
    /// The phase the instance returns to on fmi2SetFMUstate (never stepFailed, error, ...).
    pub phase: Phase,
    pub experiment: Experiment,
    pub time: f64,
    pub last_step_size: Option<f64>,
    pub needs_initialize: bool,
    pub needs_update: bool,
}

/// What an `fmi2FMUstate` points to.
#[repr(C)]
pub struct StateBox {
    /// `STATE_MAGIC` while alive; cleared before the box is freed. First field (repr(C)).
    pub magic: u64,
    /// GUID of the model whose instance made the state.
    pub guid: &'static str,
    /// A `Snapshot<M>` of that model.
    pub snapshot: Box<dyn Any + Send>,
    /// The serialized form, cached between fmi2SerializedFMUstateSize and fmi2SerializeFMUstate
    /// (cleared whenever the snapshot changes).
    pub serialized: Option<Vec<u8>>,
}

impl StateBox {
    pub fn new<M: Send + 'static>(guid: &'static str, snapshot: Snapshot<M>) -> Box<StateBox> {
        Box::new(StateBox { magic: STATE_MAGIC, guid, snapshot: Box::new(snapshot), serialized: None })
    }

    /// The pointer as one of our states, or None for NULL or a pointer without our magic.
    ///
    /// # Safety
    /// `ptr` must be NULL or point to at least 8 readable bytes (an `fmi2FMUstate` the importer
    /// got from this library, or something the importer wrongly passes instead).
    pub unsafe fn from_ptr<'a>(ptr: *mut std::ffi::c_void) -> Option<&'a mut StateBox> {
        if ptr.is_null() || ptr.align_offset(std::mem::align_of::<StateBox>()) != 0 {
            return None;
        }
        let state = ptr.cast::<StateBox>();
        // SAFETY: reading the first field only (repr(C)), which the caller guarantees readable.
        if unsafe { std::ptr::addr_of!((*state).magic).read() } != STATE_MAGIC {
            return None;
        }
        // SAFETY: the magic says this is a live StateBox created by `into_raw`.
        Some(unsafe { &mut *state })
    }

    pub fn into_raw(self: Box<StateBox>) -> *mut std::ffi::c_void {
        Box::into_raw(self).cast()
    }

    /// Free a state obtained with `from_ptr`.
    ///
    /// # Safety
    /// `state` must come from `from_ptr` and not be used afterwards.
    pub unsafe fn free(state: &mut StateBox) {
        state.magic = 0;
        // SAFETY: created by Box::into_raw in `into_raw`.
        drop(unsafe { Box::from_raw(state as *mut StateBox) });
    }
}

/// The serialized bytes of `snapshot`.
pub fn serialize<M: Serialize>(guid: &str, snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let payload = postcard::to_allocvec(snapshot).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    let mut out = Vec::with_capacity(8 + 4 + 4 + guid.len() + 8 + payload.len() + 4);
    out.extend_from_slice(&SERIAL_MAGIC);
    out.extend_from_slice(&SERIAL_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Parse serialized bytes made by `serialize` for the model with `guid`.
pub fn deserialize<M: DeserializeOwned>(guid: &str, bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let truncated = |what: &str| format!("serialized FMU state is truncated ({} bytes, {what} missing)", bytes.len());
    let mut at = 0usize;
    let mut take = |n: usize, what: &str| -> Result<&[u8], String> {
        let end = at.checked_add(n).filter(|&e| e <= bytes.len()).ok_or_else(|| truncated(what))?;
        let slice = &bytes[at..end];
        at = end;
        Ok(slice)
    };
    let magic = take(8, "magic")?;
    if magic != SERIAL_MAGIC {
        return Err(format!("serialized FMU state has the wrong magic bytes {magic:02x?} (expected {SERIAL_MAGIC:02x?}): not a dct-fmu FMU state"));
    }
    let version = u32::from_le_bytes(take(4, "format version")?.try_into().unwrap());
    if version != SERIAL_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}; this binary reads version {SERIAL_VERSION}"
        ));
    }
    let guid_len = u32::from_le_bytes(take(4, "GUID length")?.try_into().unwrap()) as usize;
    let state_guid = take(guid_len, "GUID")?;
    if state_guid != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to the model with GUID {} but this instance has GUID {guid}",
            String::from_utf8_lossy(state_guid)
        ));
    }
    let payload_len = u64::from_le_bytes(take(8, "payload length")?.try_into().unwrap());
    let payload_len = usize::try_from(payload_len).map_err(|_| truncated("payload"))?;
    let payload = take(payload_len, "payload")?;
    let crc_stored = u32::from_le_bytes(take(4, "CRC")?.try_into().unwrap());
    let body_len = at - 4;
    if at != bytes.len() {
        return Err(format!("serialized FMU state has {} trailing bytes after the CRC", bytes.len() - at));
    }
    let crc = crc32fast::hash(&bytes[..body_len]);
    if crc != crc_stored {
        return Err(format!(
            "serialized FMU state is corrupt: CRC {crc:08x} does not match the stored {crc_stored:08x}"
        ));
    }
    let (snapshot, rest) = postcard::take_from_bytes::<Snapshot<M>>(payload)
        .map_err(|e| format!("serialized FMU state payload cannot be decoded: {e}"))?;
    if !rest.is_empty() {
        return Err(format!("serialized FMU state payload has {} undecoded trailing bytes", rest.len()));
    }
    Ok(snapshot)
}

/// The parts of an FMU state the layer owns: a snapshot without the model's own struct.
pub type StateParts = Snapshot<()>;

impl<M> Snapshot<M> {
    /// This snapshot with `model` in place of its own, and its own model.
    fn swap_model<N>(self, model: N) -> (Snapshot<N>, M) {
        let Snapshot { model: own, values, phase, experiment, time, last_step_size, needs_initialize, needs_update } =
            self;
        let swapped =
            Snapshot { model, values, phase, experiment, time, last_step_size, needs_initialize, needs_update };
        (swapped, own)
    }
}

/// A serialized state of model `M` decoded, its layer-owned parts changed by `edit`, and
/// encoded again (length and CRC recomputed): what the state fuzzer (tests/conformance_fuzz.rs)
/// does to every model through `ModelEntry::edit_state`, without knowing the model.
pub fn edit_state<M: Serialize + DeserializeOwned>(
    guid: &str,
    bytes: &[u8],
    edit: &mut dyn FnMut(&mut StateParts),
) -> Result<Vec<u8>, String> {
    let (mut parts, model) = deserialize::<M>(guid, bytes)?.swap_model(());
    edit(&mut parts);
    serialize(guid, &parts.swap_model(model).0)
}

/// The generic part of validating a decoded snapshot (the shapes are checked by the instance):
/// times, step size and tolerance finite, every Real value finite, every input and parameter
/// inside its XML range (what fmi2Set* would have accepted).
pub fn check_snapshot<M>(description: &ModelDescription, snapshot: &Snapshot<M>) -> Result<(), String> {
    let bad = |what: &str, x: f64| Err(format!("serialized FMU state has {what} = {x}"));
    let e = &snapshot.experiment;
    if !snapshot.time.is_finite() {
        return bad("the time", snapshot.time);
    }
    if !e.start_time.is_finite() {
        return bad("the start time", e.start_time);
    }
    if !(e.tolerance.is_finite() && e.tolerance > 0.0) {
        return bad("the tolerance", e.tolerance);
    }
    if let Some(stop) = e.stop_time.filter(|s| !(s.is_finite() && *s >= e.start_time)) {
        return bad("the stop time", stop);
    }
    if let Some(h) = snapshot.last_step_size.filter(|h| !(h.is_finite() && *h > 0.0)) {
        return bad("the last step size", h);
    }
    for v in description.variables {
        let (x, settable) = match v.var_type {
            VarType::Real => (snapshot.values.real[v.index], true),
            VarType::Integer => (f64::from(snapshot.values.integer[v.index]), true),
            _ => continue,
        };
        if !x.is_finite() {
            return Err(format!("serialized FMU state has {} = {x}", v.name));
        }
        let bounded = settable && matches!(v.causality, Causality::Input | Causality::Parameter);
        let outside = v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi);
        let not_an_item = v.var_type == VarType::Integer
            && !v.enumeration_values.is_empty()
            && !v.enumeration_values.contains(&(x as i32));
        if bounded && (outside || not_an_item) {
            return Err(format!("serialized FMU state has {} = {x}, outside what the variable allows", v.name));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot() -> Snapshot<(u32, f64)> {
        Snapshot {
            model: (7, 0.1 + 0.2),
            values: Values {
                real: vec![1.5, f64::MIN_POSITIVE],
                integer: vec![-3],
                boolean: vec![true],
                string: vec!["é%s".into()],
            },
            phase: Phase::StepComplete,
            experiment: Experiment { start_time: 0.0, stop_time: Some(3.0), tolerance: 1e-7, tolerance_defined: false },
            time: 1.25,
            last_step_size: Some(1e-3),
            needs_initialize: false,
            needs_update: true,
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let bytes = serialize("{g}", &snapshot()).unwrap();
        let back: Snapshot<(u32, f64)> = deserialize("{g}", &bytes).unwrap();
        assert_eq!(back.model.1.to_bits(), (0.1f64 + 0.2).to_bits());
        assert_eq!(back.values, snapshot().values);
        assert_eq!(serialize("{g}", &back).unwrap(), bytes);
    }

    #[test]
    fn every_corruption_is_named() {
        let good = serialize("{g}", &snapshot()).unwrap();
        let err = |bytes: &[u8]| deserialize::<(u32, f64)>("{g}", bytes).unwrap_err();
        assert!(err(&good[..good.len() - 1]).contains("truncated"));
        assert!(err(&good[..3]).contains("truncated"));
        assert!(err(&[]).contains("truncated"));
        let mut bad = good.clone();
        bad[0] ^= 1;
        assert!(err(&bad).contains("magic"));
        let mut bad = good.clone();
        bad[8] = 9;
        assert!(err(&bad).contains("version 9"));
        assert!(deserialize::<(u32, f64)>("{other}", &good).unwrap_err().contains("GUID"));
        let mut bad = good.clone();
        bad.push(0);
        assert!(err(&bad).contains("trailing"));
        let mut bad = good.clone();
        let n = bad.len();
        bad[n - 6] ^= 0x40; // inside the payload
        assert!(err(&bad).contains("CRC"));
        // A payload that passes the CRC but is not a snapshot.
        let mut forged = good[..8 + 4 + 4 + 3].to_vec();
        forged.extend_from_slice(&2u64.to_le_bytes());
        forged.extend_from_slice(&[0xff, 0xff]);
        let crc = crc32fast::hash(&forged);
        forged.extend_from_slice(&crc.to_le_bytes());
        assert!(err(&forged).contains("cannot be decoded"), "{}", err(&forged));
        // A huge payload length is "truncated", not an allocation.
        let mut huge = good[..8 + 4 + 4 + 3].to_vec();
        huge.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(err(&huge).contains("truncated"));
    }
}
