//! The pieces of the `fmi2DeSerializeFMUstate` fuzzer: valid states to start from, the byte
//! mutations of the envelope and the payload, structured mutations of the decoded snapshot, and
//! the check of one mutated state (rejected cleanly, or accepted and harmless when stepped).

use dct_fmu::fmi2::registry::EditState;
use dct_fmu::fmi2::state::StateParts;

use super::trace::Trace;
use super::*;

/// Valid serialized states of a fresh instance `f` at several points of a run with varied inputs.
pub fn valid_states(f: &Fmu, rng: &mut Rng) -> Vec<Vec<u8>> {
    let md = f.md;
    let mut out = vec![f.state_bytes().expect("the FMU state as bytes")];
    assert!(f.init() <= fmi2Warning);
    out.push(f.state_bytes().expect("the FMU state as bytes"));
    let inputs: Vec<&Variable> = with_causality(md, Causality::Input).collect();
    for _ in 0..6 {
        for v in &inputs {
            match v.var_type {
                VarType::Real => assert!(f.set_real(v.value_reference, random_real(rng, v, false)) <= fmi2Warning),
                VarType::Integer => {
                    assert!(f.set_integer(v.value_reference, random_integer(rng, v, false)) <= fmi2Warning)
                }
                VarType::Boolean => assert!(f.set_boolean(v.value_reference, rng.chance(0.5)) <= fmi2Warning),
                VarType::String => {}
            }
        }
        assert!(f.run(25, 1e-3) <= fmi2Warning, "{:?}", f.records());
        out.push(f.state_bytes().expect("the FMU state as bytes"));
    }
    out
}

/// Header layout (src/fmi2/state.rs): magic 8, version 4, GUID length 4, GUID, payload length 8,
/// payload, CRC 4. Returns the payload range.
pub fn payload_range(bytes: &[u8]) -> std::ops::Range<usize> {
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let start = 16 + guid_len + 8;
    start..bytes.len() - 4
}

/// Re-frame `payload` into a valid envelope (length and CRC recomputed) taken from `template`.
pub fn reframe(template: &[u8], payload: &[u8]) -> Vec<u8> {
    let range = payload_range(template);
    let mut out = template[..range.start - 8].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

pub fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>) -> &'static str {
    match rng.below(6) {
        0 => {
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(bytes.len());
                bytes[i] ^= 1 << rng.below(8);
            }
            "bit flips"
        }
        1 => {
            let i = rng.below(bytes.len());
            let random = rng.next() as u8;
            bytes[i] = *rng.pick(&[0x00, 0xff, 0x7f, 0x80, 0x01, random]);
            "byte set"
        }
        2 => {
            let n = rng.below(bytes.len());
            bytes.truncate(n);
            "truncation"
        }
        3 => {
            for _ in 0..1 + rng.below(16) {
                bytes.push(rng.next() as u8);
            }
            "extension"
        }
        4 => {
            // Eight bytes at a random place replaced by a special f64 (NaN, inf, huge, tiny).
            if bytes.len() >= 8 {
                let i = rng.below(bytes.len() - 7);
                let x = *rng.pick(&[f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 5e-324, -0.0]);
                bytes[i..i + 8].copy_from_slice(&x.to_le_bytes());
            }
            "special float"
        }
        _ => {
            let i = rng.below(bytes.len());
            let n = rng.below(bytes.len() - i + 1);
            bytes.drain(i..i + n);
            "deletion"
        }
    }
}

#[derive(Default)]
pub struct StateCounts {
    pub mutated: u64,
    pub rejected: u64,
    pub accepted: u64,
    pub accepted_then_failed: u64,
}

/// Set an accepted state and step: any status but fmi2Fatal is fine; a panic is not. Returns
/// the worst status of the steps.
pub fn exercise(f: &Fmu, mut state: fmi2FMUstate, n: &mut StateCounts, what: &str) -> fmi2Status {
    let status = f.set_state(state);
    assert!(status == fmi2OK || status == fmi2Error, "{what}: {status:?}");
    let _ = f.snapshot_values();
    let t = {
        let mut t = 0.0;
        unsafe { fmi2GetRealStatus(f.component(), fmi2LastSuccessfulTime, &mut t) };
        t
    };
    let mut worst = fmi2OK;
    for k in 0..5 {
        let s = f.step(t + k as f64 * 1e-3, 1e-3);
        worst = worst.max(s);
        if s > fmi2Warning {
            break;
        }
    }
    let _ = f.snapshot_values();
    assert!(worst != fmi2Fatal);
    if worst > fmi2Warning {
        n.accepted_then_failed += 1;
    }
    assert!(f.panics().is_empty(), "{what}: a decoded state made the model panic: {:?}", f.panics());
    assert_eq!(f.free_state(&mut state), fmi2OK);
    assert_eq!(f.reset(), fmi2OK);
    worst
}

/// Deserialize `bytes`, and exercise the state if accepted. Returns the outcome for the trace:
/// "rejected", or "accepted" and the worst status of the steps.
pub fn try_bytes(f: &Fmu, bytes: &[u8], n: &mut StateCounts, what: &str, must_reject: bool) -> String {
    n.mutated += 1;
    let (status, state) = f.deserialize(bytes);
    assert!(f.panics().is_empty(), "{what}: {:?}", f.panics());
    let outcome = if status == fmi2OK {
        assert!(!must_reject, "{what}: a corrupt state was accepted");
        n.accepted += 1;
        format!("accepted, steps {:?}", exercise(f, state, n, what))
    } else {
        assert_eq!(status, fmi2Error, "{what}");
        assert!(state.is_null());
        assert!(f.errors().iter().any(|m| m.contains("fmi2DeSerializeFMUstate")), "{what}: {:?}", f.errors());
        n.rejected += 1;
        "rejected".to_owned()
    };
    f.clear();
    outcome
}

/// Structured mutations of the decoded snapshot: what a well-formed but inconsistent state looks
/// like. Every one must be rejected by fmi2DeSerializeFMUstate or be harmless afterwards.
pub fn structured(f: &Fmu, good: &[u8], rng: &mut Rng, n: &mut StateCounts, edit: EditState, trace: &mut Trace) {
    let guid = f.md.guid;
    let variant = |what: String, must_reject: bool, change: &mut dyn FnMut(&mut StateParts)| {
        (what, edit(guid, good, change).expect("a valid state decodes"), must_reject)
    };
    let (mut n_real, mut n_integer, mut start_time) = (0, 0, 0.0);
    edit(guid, good, &mut |p| {
        (n_real, n_integer, start_time) = (p.values.real.len(), p.values.integer.len(), p.experiment.start_time)
    })
    .expect("a valid state decodes");
    // (what, bytes, must be rejected): a state that cannot be an instance's (a phase no state
    // has, non-finite times, step size or tolerance, a stop time before the start, a non-finite
    // Real, vectors of the wrong length) must be refused; the others may be accepted but must be
    // harmless.
    let mut variants: Vec<(String, Vec<u8>, bool)> = Vec::new();
    for phase in Phase::ALL {
        let valid =
            matches!(phase, Phase::Instantiated | Phase::InitializationMode | Phase::StepComplete | Phase::Terminated);
        variants.push(variant(format!("phase {}", phase.name()), !valid, &mut |p| p.phase = phase));
    }
    for x in [f64::NAN, f64::INFINITY, -1.0, 1e300] {
        let bad = !x.is_finite();
        variants.push(variant(format!("time {x}"), bad, &mut |p| p.time = x));
        variants.push(variant(format!("last step size {x}"), bad || x <= 0.0, &mut |p| p.last_step_size = Some(x)));
        variants.push(variant(format!("tolerance {x}"), bad || x <= 0.0, &mut |p| p.experiment.tolerance = x));
        let before_start = x < start_time;
        variants
            .push(variant(format!("stop time {x}"), bad || before_start, &mut |p| p.experiment.stop_time = Some(x)));
    }
    for _ in 0..8 {
        let i = rng.below(n_real);
        let x = *rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        variants.push(variant(format!("Real value #{i} non-finite"), true, &mut |p| p.values.real[i] = x));
        if n_integer > 0 {
            let i = rng.below(n_integer);
            let k = *rng.pick(&[i32::MIN, i32::MAX, -1]);
            variants.push(variant(format!("Integer value #{i} extreme"), false, &mut |p| p.values.integer[i] = k));
        }
    }
    variants.push(variant("one Real too many".into(), true, &mut |p| p.values.real.push(0.0)));
    variants.push(variant("no Booleans".into(), true, &mut |p| p.values.boolean.clear()));
    variants.push(variant("lazy flags flipped".into(), false, &mut |p| {
        p.needs_initialize = !p.needs_initialize;
        p.needs_update = !p.needs_update;
    }));
    for (what, bytes, must_reject) in variants {
        let outcome = try_bytes(f, &bytes, n, &format!("{}: structured: {what}", f.md.model_name), must_reject);
        trace.add(format!("structured {what} ({} bytes): {outcome}", bytes.len()));
    }
}
