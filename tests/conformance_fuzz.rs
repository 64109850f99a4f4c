//! Fuzzers of the three real FMUs, seeded and reproducible.
//!
//! * `call_sequence_fuzzer`: random sequences of FMI calls (legal and illegal, good and bad
//!   arguments) checked against a shadow of the co-simulation state machine: an illegal call is
//!   refused with fmi2Error and changes nothing, a legal one never reports an illegal sequence,
//!   fmi2LastSuccessfulTime follows the steps, no call panics or returns fmi2Fatal/fmi2Pending,
//!   every message uses the "%s" format.
//! * `deserialize_fuzzer`: mutated serialized FMU states: bit flips, byte changes, truncation,
//!   extension (all caught by the CRC or the framing), and the same mutations with the payload
//!   length and the CRC recomputed, so that postcard's decoder and the FMU's own validation see
//!   them; plus structured mutations of the decoded snapshot (NaN, wrong vector lengths, phases,
//!   times). An accepted state is set and stepped: nothing may panic or hang.
//!
//! Budget: `DCT_FUZZ_SEQUENCES` sequences / `DCT_FUZZ_STATES` mutated states per FMU (defaults
//! sized for CI); `DCT_FUZZ_SEED` the base seed. A failure prints the model, the seed and the
//! calls of the failing sequence; rerun it with `DCT_FUZZ_SEED=<seed> DCT_FUZZ_SEQUENCES=1`.
//! Writes results/conformance/fuzz.json.

mod common;

use std::ptr::{null, null_mut};

use common::*;
use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variable};
use dct_fmu::fmi2::exports::*;
use dct_fmu::fmi2::ffi::fmi2Status::*;
use dct_fmu::fmi2::ffi::*;
use dct_fmu::fmi2::phase::{Function, Phase};
use dct_fmu::fmi2::registry::EditState;
use dct_fmu::fmi2::state::StateParts;

const DEFAULT_SEED: u64 = 0x00d0_c7f0_5eed;

/// The shadow of the state machine.
struct Shadow {
    phase: Phase,
    before_error: Phase,
    time: f64,
    start_time: f64,
}

impl Shadow {
    fn new() -> Shadow {
        Shadow { phase: Phase::Instantiated, before_error: Phase::Instantiated, time: 0.0, start_time: 0.0 }
    }
    fn enter_error(&mut self) {
        if self.phase != Phase::Error {
            self.before_error = match self.phase {
                Phase::StepFailed => Phase::StepComplete,
                p => p,
            };
        }
        self.phase = Phase::Error;
    }
    /// The phase a state taken now returns to.
    fn resume(&self) -> Phase {
        match self.phase {
            Phase::StepFailed => Phase::StepComplete,
            Phase::Error => self.before_error,
            p => p,
        }
    }
}

/// A value for `v`: mostly near its start value, sometimes anywhere in its bounds, sometimes bad.
fn random_real(rng: &mut Rng, v: &Variable, bad: bool) -> f64 {
    if bad {
        let mut candidates = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        candidates.extend(v.min.map(|lo| lo - 1.0 - 1e-3 * lo.abs()));
        candidates.extend(v.max.map(|hi| hi + 1.0 + 1e-3 * hi.abs()));
        return *rng.pick(&candidates);
    }
    let start = match v.start {
        dct_fmu::fmi2::description::Start::Real(x) => x,
        _ => 0.0,
    };
    let (lo, hi) = (v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX));
    let x = if rng.chance(0.7) || v.min.is_none() || v.max.is_none() {
        start * (0.8 + 0.4 * rng.unit()) + if start == 0.0 { rng.unit() * hi.clamp(0.0, 1.0) } else { 0.0 }
    } else {
        lo + (hi - lo) * rng.unit()
    };
    x.clamp(lo, hi)
}

fn random_integer(rng: &mut Rng, v: &Variable, bad: bool) -> i32 {
    if bad {
        let mut candidates = Vec::new();
        candidates.extend(v.min.filter(|m| *m > f64::from(i32::MIN)).map(|m| m as i32 - 1));
        candidates.extend(v.max.filter(|m| *m < f64::from(i32::MAX)).map(|m| m as i32 + 1));
        if candidates.is_empty() {
            return random_integer(rng, v, false);
        }
        return *rng.pick(&candidates);
    }
    if !v.enumeration_values.is_empty() {
        return *rng.pick(v.enumeration_values);
    }
    let (lo, hi) = (v.min.unwrap_or(0.0) as i64, v.max.unwrap_or(10.0) as i64);
    (lo + (rng.next() % (hi - lo + 1) as u64) as i64) as i32
}

struct Fuzz<'a> {
    md: &'static ModelDescription,
    fmu: Fmu,
    shadow: Shadow,
    rng: &'a mut Rng,
    states: Vec<(fmi2FMUstate, Phase, f64)>,
    trace: Vec<String>,
    calls: u64,
}

impl Fuzz<'_> {
    fn check(&mut self, f: Function, status: fmi2Status, allowed: bool, bad_argument: bool) {
        self.calls += 1;
        let records = self.fmu.records();
        let failure = |what: String| -> ! { panic!("{what}\ncalls:\n  {}\nlog: {records:?}", self.trace.join("\n  ")) };
        if matches!(status, fmi2Fatal | fmi2Pending) {
            failure(format!("{} returned {status:?}", f.name()));
        }
        if let Some(r) = records.iter().find(|r| r.format != "%s" || r.message.contains("internal error (panic)")) {
            failure(format!("{}: {r:?}", f.name()));
        }
        let illegal = records.iter().any(|r| r.message.contains("illegal call sequence"));
        if !allowed {
            if status != fmi2Error || !illegal {
                failure(format!(
                    "{} in {} must be refused as illegal, got {status:?}",
                    f.name(),
                    self.shadow.phase.name()
                ));
            }
        } else if illegal {
            failure(format!("{} in {} is legal but was refused as illegal", f.name(), self.shadow.phase.name()));
        } else if bad_argument && status != fmi2Error {
            failure(format!("{} with a bad argument returned {status:?}", f.name()));
        }
        self.fmu.clear();
    }

    fn random_variable(&mut self, filter: impl Fn(&Variable) -> bool) -> Option<&'static Variable> {
        let candidates: Vec<&'static Variable> = self.md.variables.iter().filter(|v| filter(v)).collect();
        (!candidates.is_empty()).then(|| *self.rng.pick(&candidates))
    }

    /// One random call.
    ///
    /// Long because one arm per kind of random call with its shadow-model update: the roll ranges
    /// (the call mix) read in one place.
    fn call(&mut self) {
        let c = self.fmu.c;
        let phase = self.shadow.phase;
        let roll = self.rng.below(100);
        let allowed = |f: Function| dct_fmu::fmi2::phase::Function::allowed_in(f, phase);
        match roll {
            // Steps, mostly legal.
            0..=29 => {
                let bad = self.rng.chance(0.1);
                let h = if bad {
                    *self.rng.pick(&[0.0, -1e-3, f64::NAN, f64::INFINITY])
                } else {
                    *self.rng.pick(&[1e-4, 5e-4, 1e-3, 2e-3, 1e-2])
                };
                let t = if self.rng.chance(0.05) { self.shadow.time + 0.5 } else { self.shadow.time };
                let bad = bad || t != self.shadow.time;
                self.trace.push(format!("fmi2DoStep({t}, {h})"));
                let status = unsafe { fmi2DoStep(c, t, h, fmi2True) };
                let legal = allowed(Function::DoStep);
                self.check(Function::DoStep, status, legal, bad);
                if legal && !bad {
                    match status {
                        fmi2OK | fmi2Warning => {
                            self.shadow.time = t + h;
                        }
                        fmi2Discard => self.shadow.phase = Phase::StepFailed,
                        _ => self.shadow.enter_error(),
                    }
                }
            }
            // Setters.
            30..=49 => {
                let mut bad = self.rng.chance(0.15);
                let Some(v) = self.random_variable(|v| {
                    matches!(v.causality, Causality::Input | Causality::Parameter) || v.causality == Causality::Output
                }) else {
                    return;
                };
                let settable = v.settable_in(match phase {
                    Phase::Instantiated => dct_fmu::fmi2::description::SetPhase::Instantiated,
                    Phase::InitializationMode => dct_fmu::fmi2::description::SetPhase::Initialization,
                    _ => dct_fmu::fmi2::description::SetPhase::Simulation,
                });
                let vr = v.value_reference;
                let (f, status) = unsafe {
                    match v.var_type {
                        VarType::Real => {
                            let x = random_real(self.rng, v, bad);
                            self.trace.push(format!("fmi2SetReal({} = {x})", v.name));
                            (Function::SetReal, fmi2SetReal(c, &vr, 1, &x))
                        }
                        VarType::Integer => {
                            let x = random_integer(self.rng, v, bad);
                            let x64 = f64::from(x);
                            bad = (!v.enumeration_values.is_empty() && !v.enumeration_values.contains(&x))
                                || v.min.is_some_and(|lo| x64 < lo)
                                || v.max.is_some_and(|hi| x64 > hi);
                            self.trace.push(format!("fmi2SetInteger({} = {x})", v.name));
                            (Function::SetInteger, fmi2SetInteger(c, &vr, 1, &x))
                        }
                        VarType::Boolean => {
                            let x = self.rng.below(3) as i32;
                            self.trace.push(format!("fmi2SetBoolean({} = {x})", v.name));
                            (Function::SetBoolean, fmi2SetBoolean(c, &vr, 1, &x))
                        }
                        VarType::String => {
                            let text = if bad { None } else { Some(c"".as_ptr()) };
                            self.trace.push(format!("fmi2SetString({} = {text:?})", v.name));
                            let p = text.unwrap_or(null());
                            (Function::SetString, fmi2SetString(c, &vr, 1, &p))
                        }
                    }
                };
                let bad = bad && v.var_type != VarType::Boolean || (allowed(f) && !settable);
                self.check(f, status, allowed(f), bad);
            }
            // Getters of several variables (outputs may run the lazy initialization).
            50..=64 => {
                let n = 1 + self.rng.below(6);
                let t = *self.rng.pick(&[VarType::Real, VarType::Integer, VarType::Boolean, VarType::String]);
                let vrs: Vec<u32> = (0..n)
                    .filter_map(|_| self.random_variable(|v| v.var_type == t))
                    .map(|v| v.value_reference)
                    .collect();
                self.trace.push(format!("fmi2Get{t:?}({vrs:?})"));
                let (f, status) = unsafe {
                    match t {
                        VarType::Real => (
                            Function::GetReal,
                            fmi2GetReal(c, vrs.as_ptr(), vrs.len(), vec![0.0; vrs.len()].as_mut_ptr()),
                        ),
                        VarType::Integer => (
                            Function::GetInteger,
                            fmi2GetInteger(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr()),
                        ),
                        VarType::Boolean => (
                            Function::GetBoolean,
                            fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr()),
                        ),
                        VarType::String => (
                            Function::GetString,
                            fmi2GetString(c, vrs.as_ptr(), vrs.len(), vec![null(); vrs.len()].as_mut_ptr()),
                        ),
                    }
                };
                self.check(f, status, allowed(f), false);
                // A lazy initialization in initialization mode may fail (random parameters).
                if allowed(f) && status == fmi2Error {
                    self.shadow.enter_error();
                }
            }
            // FMU states.
            65..=74 => {
                let which = self.rng.below(5);
                match which {
                    0 | 1 => {
                        self.trace.push("fmi2GetFMUstate".into());
                        let mut s = null_mut();
                        let status = unsafe { fmi2GetFMUstate(c, &mut s) };
                        self.check(Function::GetFMUstate, status, allowed(Function::GetFMUstate), false);
                        if !s.is_null() {
                            self.states.push((s, self.shadow.resume(), self.shadow.time));
                        }
                    }
                    2 if !self.states.is_empty() => {
                        let i = self.rng.below(self.states.len());
                        let (s, p, t) = self.states[i];
                        self.trace.push(format!("fmi2SetFMUstate(#{i})"));
                        let status = unsafe { fmi2SetFMUstate(c, s) };
                        self.check(Function::SetFMUstate, status, allowed(Function::SetFMUstate), false);
                        if allowed(Function::SetFMUstate) {
                            self.shadow.phase = p;
                            self.shadow.before_error = p;
                            self.shadow.time = t;
                        }
                    }
                    3 if !self.states.is_empty() => {
                        let i = self.rng.below(self.states.len());
                        let (s, p, t) = self.states[i];
                        self.trace.push(format!("serialize + deserialize(#{i})"));
                        let mut size = 0;
                        let status = unsafe { fmi2SerializedFMUstateSize(c, s, &mut size) };
                        self.check(
                            Function::SerializedFMUstateSize,
                            status,
                            allowed(Function::SerializedFMUstateSize),
                            false,
                        );
                        if status == fmi2OK {
                            let mut bytes = vec![0 as fmi2Byte; size];
                            let status = unsafe { fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size) };
                            self.check(Function::SerializeFMUstate, status, true, false);
                            let mut copy = null_mut();
                            let status = unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut copy) };
                            self.check(Function::DeSerializeFMUstate, status, true, false);
                            assert_eq!(status, fmi2OK);
                            self.states.push((copy, p, t));
                        }
                    }
                    _ if !self.states.is_empty() => {
                        let i = self.rng.below(self.states.len());
                        let (mut s, _, _) = self.states[i];
                        self.trace.push(format!("fmi2FreeFMUstate(#{i})"));
                        let status = unsafe { fmi2FreeFMUstate(c, &mut s) };
                        self.check(Function::FreeFMUstate, status, allowed(Function::FreeFMUstate), false);
                        if status == fmi2OK {
                            self.states.swap_remove(i);
                        }
                    }
                    _ => {}
                }
            }
            // Life cycle.
            75..=92 => {
                let f = *self.rng.pick(&[
                    Function::SetupExperiment,
                    Function::EnterInitializationMode,
                    Function::ExitInitializationMode,
                    Function::EnterInitializationMode,
                    Function::ExitInitializationMode,
                    Function::Terminate,
                    Function::Reset,
                ]);
                self.trace.push(f.name().to_owned());
                let legal = allowed(f);
                let status = unsafe {
                    match f {
                        Function::SetupExperiment => fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                        Function::EnterInitializationMode => fmi2EnterInitializationMode(c),
                        Function::ExitInitializationMode => fmi2ExitInitializationMode(c),
                        Function::Terminate => fmi2Terminate(c),
                        _ => fmi2Reset(c),
                    }
                };
                self.check(f, status, legal, false);
                if legal {
                    match (f, status) {
                        (Function::SetupExperiment, _) => self.shadow.start_time = 0.0,
                        (Function::EnterInitializationMode, _) => {
                            self.shadow.phase = Phase::InitializationMode;
                            self.shadow.time = self.shadow.start_time;
                        }
                        (Function::ExitInitializationMode, fmi2OK | fmi2Warning) => {
                            self.shadow.phase = Phase::StepComplete
                        }
                        (Function::ExitInitializationMode, _) => self.shadow.enter_error(),
                        (Function::Terminate, _) => self.shadow.phase = Phase::Terminated,
                        _ => {
                            assert_eq!(status, fmi2OK);
                            self.shadow = Shadow::new();
                        }
                    }
                }
            }
            // Status, logging, unsupported functions.
            _ => {
                let which = self.rng.below(6);
                let (f, status) = unsafe {
                    match which {
                        0 => {
                            let mut t = f64::NAN;
                            let status = fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t);
                            if status == fmi2OK && t.to_bits() != self.shadow.time.to_bits() {
                                panic!(
                                    "fmi2LastSuccessfulTime {t} != {}\n  {}",
                                    self.shadow.time,
                                    self.trace.join("\n  ")
                                );
                            }
                            (Function::GetRealStatus, status)
                        }
                        1 => {
                            let mut b = 0;
                            (Function::GetBooleanStatus, fmi2GetBooleanStatus(c, fmi2Terminated, &mut b))
                        }
                        2 => {
                            let on = self.rng.below(2) as i32;
                            (Function::SetDebugLogging, fmi2SetDebugLogging(c, on, 0, null()))
                        }
                        3 => (Function::CancelStep, fmi2CancelStep(c)),
                        4 => (
                            Function::GetDirectionalDerivative,
                            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
                        ),
                        _ => {
                            let mut s = fmi2OK;
                            (Function::GetStatus, fmi2GetStatus(c, fmi2DoStepStatus, &mut s))
                        }
                    }
                };
                self.trace.push(f.name().to_owned());
                let bad = matches!(f, Function::GetDirectionalDerivative);
                self.check(f, status, allowed(f), bad);
            }
        }
    }
}

#[test]
fn call_sequence_fuzzer() {
    let sequences = env_number("DCT_FUZZ_SEQUENCES", 1000);
    let base = env_number("DCT_FUZZ_SEED", DEFAULT_SEED);
    let mut summary = Vec::new();
    for md in models() {
        let mut calls = 0;
        for i in 0..sequences {
            let seed = base.wrapping_add(i);
            let mut rng = Rng(seed ^ (md.guid.len() as u64 * 0x1_0000_0001));
            let length = 10 + rng.below(40);
            let fmu = Fmu::new(md, "fuzz");
            let mut fuzz =
                Fuzz { md, fmu, shadow: Shadow::new(), rng: &mut rng, states: Vec::new(), trace: Vec::new(), calls: 0 };
            fuzz.trace.push(format!("# {} seed {seed} (DCT_FUZZ_SEED={seed} DCT_FUZZ_SEQUENCES=1)", md.model_name));
            for _ in 0..length {
                fuzz.call();
            }
            for (mut s, _, _) in std::mem::take(&mut fuzz.states) {
                assert_eq!(unsafe { fmi2FreeFMUstate(fuzz.fmu.c, &mut s) }, fmi2OK);
            }
            calls += fuzz.calls;
        }
        summary.push((md.model_identifier, vec![("sequences", sequences), ("calls", calls), ("seed", base)]));
    }
    write_summary("fuzz_sequences", &summary);
}

// ---- DeSerializeFMUstate fuzzer ------------------------------------------------------------

/// Valid serialized states of `md` at several points of a run with varied inputs.
fn valid_states(md: &'static ModelDescription, rng: &mut Rng) -> Vec<Vec<u8>> {
    let f = Fmu::new(md, "states");
    let mut out = vec![f.state_bytes()];
    assert!(f.init() <= fmi2Warning);
    out.push(f.state_bytes());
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
        out.push(f.state_bytes());
    }
    out
}

/// Header layout (src/fmi2/state.rs): magic 8, version 4, GUID length 4, GUID, payload length 8,
/// payload, CRC 4. Returns the payload range.
fn payload_range(bytes: &[u8]) -> std::ops::Range<usize> {
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let start = 16 + guid_len + 8;
    start..bytes.len() - 4
}

/// Re-frame `payload` into a valid envelope (length and CRC recomputed) taken from `template`.
fn reframe(template: &[u8], payload: &[u8]) -> Vec<u8> {
    let range = payload_range(template);
    let mut out = template[..range.start - 8].to_vec();
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

fn mutate(rng: &mut Rng, bytes: &mut Vec<u8>) -> &'static str {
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
struct StateCounts {
    mutated: u64,
    rejected: u64,
    accepted: u64,
    accepted_then_failed: u64,
}

/// Set an accepted state and step: any status but fmi2Fatal is fine; a panic is not.
fn exercise(f: &Fmu, state: fmi2FMUstate, n: &mut StateCounts, what: &str) {
    let status = f.set_state(state);
    assert!(status == fmi2OK || status == fmi2Error, "{what}: {status:?}");
    let _ = f.snapshot_values();
    let t = {
        let mut t = 0.0;
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) };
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
    assert_eq!(f.free_state(state), fmi2OK);
    assert_eq!(f.reset(), fmi2OK);
}

fn try_bytes(f: &Fmu, bytes: &[u8], n: &mut StateCounts, what: &str, must_reject: bool) {
    n.mutated += 1;
    let (status, state) = f.deserialize(bytes);
    assert!(f.panics().is_empty(), "{what}: {:?}", f.panics());
    if status == fmi2OK {
        assert!(!must_reject, "{what}: a corrupt state was accepted");
        n.accepted += 1;
        exercise(f, state, n, what);
    } else {
        assert_eq!(status, fmi2Error, "{what}");
        assert!(state.is_null());
        assert!(f.errors().iter().any(|m| m.contains("fmi2DeSerializeFMUstate")), "{what}: {:?}", f.errors());
        n.rejected += 1;
    }
    f.clear();
}

/// Structured mutations of the decoded snapshot: what a well-formed but inconsistent state looks
/// like. Every one must be rejected by fmi2DeSerializeFMUstate or be harmless afterwards.
fn structured(f: &Fmu, good: &[u8], rng: &mut Rng, n: &mut StateCounts, edit: EditState) {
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
        try_bytes(f, &bytes, n, &format!("{}: structured: {what}", f.md.model_name), must_reject);
    }
}

#[test]
fn deserialize_fuzzer() {
    let per_model = env_number("DCT_FUZZ_STATES", 2000);
    let base = env_number("DCT_FUZZ_SEED", DEFAULT_SEED);
    let mut summary = Vec::new();
    for md in models() {
        let mut rng = Rng(base ^ 0xdead_beef ^ md.guid.len() as u64);
        let states = valid_states(md, &mut rng);
        let f = Fmu::new(md, "victim");
        assert!(f.init() <= fmi2Warning);
        let mut n = StateCounts::default();
        for k in 0..per_model {
            let good = rng.pick(&states).clone();
            let seed_note = format!("{} state mutation {k} (DCT_FUZZ_SEED={base})", md.model_name);
            if k % 2 == 0 {
                // The envelope mutated: the framing or the CRC must catch it.
                let mut bytes = good.clone();
                let kind = mutate(&mut rng, &mut bytes);
                if bytes != good {
                    try_bytes(&f, &bytes, &mut n, &format!("{seed_note}: {kind}"), true);
                }
            } else {
                // The payload mutated, length and CRC recomputed: the decoder and the checks decide.
                let mut payload = good[payload_range(&good)].to_vec();
                let kind = mutate(&mut rng, &mut payload);
                if payload.is_empty() {
                    payload.push(0);
                }
                try_bytes(&f, &reframe(&good, &payload), &mut n, &format!("{seed_note}: payload {kind} + CRC"), false);
            }
        }
        let good = states.last().unwrap().clone();
        let entry = dct_fmu::fmi2::registry::find(dct_fmu::MODELS, md.guid).expect("a model of this library");
        structured(&f, &good, &mut rng, &mut n, entry.edit_state);
        // The victim is still usable.
        assert!(f.init() <= fmi2Warning && f.run(10, 1e-3) <= fmi2Warning, "{:?}", f.records());
        summary.push((
            md.model_identifier,
            vec![
                ("mutated_states", n.mutated),
                ("rejected", n.rejected),
                ("accepted", n.accepted),
                ("accepted_then_step_failed", n.accepted_then_failed),
                ("seed", base),
            ],
        ));
    }
    write_summary("fuzz_states", &summary);
}
