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
//! Writes results/conformance/fuzz_sequences.json and fuzz_states.json (in
//! results/conformance/<platform>/ when cross-built: `results_dir`): the counts and, per model,
//! the hash of the operation trace (fuzz/trace.rs), the same on every platform for the same seed
//! and budget (tests/python/test_platforms.py compares them; `DCT_FUZZ_TRACE=1` writes the
//! traces, to find where two runs part).

mod common;
#[path = "fuzz/states.rs"]
mod states;
#[path = "fuzz/trace.rs"]
mod trace;
#[path = "fuzz/values.rs"]
mod values;

use std::ptr::{null, null_mut};

use common::*;
use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variable};
use dct_fmu::fmi2::exports::*;
use dct_fmu::fmi2::phase::{Function, Phase};
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;
use states::*;
use trace::{digest, Trace};
use values::{random_integer, random_real};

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

struct Fuzz<'a> {
    md: &'static ModelDescription,
    fmu: Fmu,
    shadow: Shadow,
    rng: &'a mut Rng,
    states: Vec<(fmi2FMUstate, Phase, f64)>,
    /// The calls of this sequence, printed when it fails.
    trace: Vec<String>,
    /// Every call of every sequence of this model with its status (and the serialized sizes of
    /// the FMU states), hashed for the summary.
    outcomes: &'a mut Trace,
    calls: u64,
}

impl Fuzz<'_> {
    fn check(&mut self, f: Function, status: fmi2Status, allowed: bool, bad_argument: bool) {
        self.calls += 1;
        self.outcomes.add(format!("{} -> {status:?}", self.trace.last().map_or("", String::as_str)));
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

    /// Whether `f` is legal in the shadow's phase.
    fn allowed(&self, f: Function) -> bool {
        Function::allowed_in(f, self.shadow.phase)
    }

    /// One random call: the roll picks its kind, so the ranges below are the call mix.
    fn call(&mut self) {
        match self.rng.below(100) {
            0..=29 => self.do_step(),
            30..=49 => self.set_value(),
            50..=64 => self.get_values(),
            65..=74 => self.fmu_state(),
            75..=92 => self.life_cycle(),
            _ => self.status_or_unsupported(),
        }
    }

    /// A step, mostly legal: sometimes a bad step size or a communication point off the time.
    fn do_step(&mut self) {
        let bad = self.rng.chance(0.1);
        let h = if bad {
            *self.rng.pick(&[0.0, -1e-3, f64::NAN, f64::INFINITY])
        } else {
            *self.rng.pick(&[1e-4, 5e-4, 1e-3, 2e-3, 1e-2])
        };
        let t = if self.rng.chance(0.05) { self.shadow.time + 0.5 } else { self.shadow.time };
        let bad = bad || t != self.shadow.time;
        self.trace.push(format!("fmi2DoStep({t}, {h})"));
        let status = unsafe { fmi2DoStep(self.fmu.component(), t, h, fmi2True) };
        let legal = self.allowed(Function::DoStep);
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

    /// A setter of one input, parameter or output (outputs are never settable).
    fn set_value(&mut self) {
        let c = self.fmu.component();
        let mut bad = self.rng.chance(0.15);
        let Some(v) = self.random_variable(|v| {
            matches!(v.causality, Causality::Input | Causality::Parameter) || v.causality == Causality::Output
        }) else {
            return;
        };
        let settable = v.settable_in(match self.shadow.phase {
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
                    let text = if bad { None } else { Some(c"") };
                    self.trace.push(format!("fmi2SetString({} = {text:?})", v.name));
                    let p = text.map_or(null(), |t| t.as_ptr());
                    (Function::SetString, fmi2SetString(c, &vr, 1, &p))
                }
            }
        };
        let bad = bad && v.var_type != VarType::Boolean || (self.allowed(f) && !settable);
        self.check(f, status, self.allowed(f), bad);
    }

    /// A getter of several variables of one type (outputs may run the lazy initialization).
    fn get_values(&mut self) {
        let c = self.fmu.component();
        let n = 1 + self.rng.below(6);
        let t = *self.rng.pick(&[VarType::Real, VarType::Integer, VarType::Boolean, VarType::String]);
        let vrs: Vec<u32> =
            (0..n).filter_map(|_| self.random_variable(|v| v.var_type == t)).map(|v| v.value_reference).collect();
        self.trace.push(format!("fmi2Get{t:?}({vrs:?})"));
        let (f, status) = unsafe {
            match t {
                VarType::Real => {
                    (Function::GetReal, fmi2GetReal(c, vrs.as_ptr(), vrs.len(), vec![0.0; vrs.len()].as_mut_ptr()))
                }
                VarType::Integer => {
                    (Function::GetInteger, fmi2GetInteger(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr()))
                }
                VarType::Boolean => {
                    (Function::GetBoolean, fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr()))
                }
                VarType::String => (
                    Function::GetString,
                    fmi2GetString(c, vrs.as_ptr(), vrs.len(), vec![null(); vrs.len()].as_mut_ptr()),
                ),
            }
        };
        self.check(f, status, self.allowed(f), false);
        // A lazy initialization in initialization mode may fail (random parameters).
        if self.allowed(f) && status == fmi2Error {
            self.shadow.enter_error();
        }
    }

    /// An FMU-state call: get (twice as often), set, serialize + deserialize, or free.
    fn fmu_state(&mut self) {
        let which = self.rng.below(5);
        let any = !self.states.is_empty();
        match which {
            0 | 1 => self.get_state(),
            2 if any => self.set_state(),
            3 if any => self.copy_state(),
            _ if any => self.free_state(),
            _ => {}
        }
    }

    fn get_state(&mut self) {
        self.trace.push("fmi2GetFMUstate".into());
        let mut s = null_mut();
        let status = unsafe { fmi2GetFMUstate(self.fmu.component(), &mut s) };
        self.check(Function::GetFMUstate, status, self.allowed(Function::GetFMUstate), false);
        if !s.is_null() {
            self.states.push((s, self.shadow.resume(), self.shadow.time));
        }
    }

    fn set_state(&mut self) {
        let i = self.rng.below(self.states.len());
        let (s, p, t) = self.states[i];
        self.trace.push(format!("fmi2SetFMUstate(#{i})"));
        let status = unsafe { fmi2SetFMUstate(self.fmu.component(), s) };
        self.check(Function::SetFMUstate, status, self.allowed(Function::SetFMUstate), false);
        if self.allowed(Function::SetFMUstate) {
            self.shadow.phase = p;
            self.shadow.before_error = p;
            self.shadow.time = t;
        }
    }

    /// Serialize a taken state and deserialize it into a new one.
    fn copy_state(&mut self) {
        let c = self.fmu.component();
        let i = self.rng.below(self.states.len());
        let (s, p, t) = self.states[i];
        self.trace.push(format!("serialize + deserialize(#{i})"));
        let mut size = 0;
        let status = unsafe { fmi2SerializedFMUstateSize(c, s, &mut size) };
        self.check(Function::SerializedFMUstateSize, status, self.allowed(Function::SerializedFMUstateSize), false);
        if status == fmi2OK {
            self.outcomes.add(format!("size {size}"));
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

    fn free_state(&mut self) {
        let i = self.rng.below(self.states.len());
        let (mut s, _, _) = self.states[i];
        self.trace.push(format!("fmi2FreeFMUstate(#{i})"));
        let status = unsafe { fmi2FreeFMUstate(self.fmu.component(), &mut s) };
        self.check(Function::FreeFMUstate, status, self.allowed(Function::FreeFMUstate), false);
        if status == fmi2OK {
            self.states.swap_remove(i);
        }
    }

    /// A life-cycle call (the two initialization-mode calls twice as often as the others).
    fn life_cycle(&mut self) {
        let c = self.fmu.component();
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
        let legal = self.allowed(f);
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
                (Function::ExitInitializationMode, fmi2OK | fmi2Warning) => self.shadow.phase = Phase::StepComplete,
                (Function::ExitInitializationMode, _) => self.shadow.enter_error(),
                (Function::Terminate, _) => self.shadow.phase = Phase::Terminated,
                _ => {
                    assert_eq!(status, fmi2OK);
                    self.shadow = Shadow::new();
                }
            }
        }
    }

    /// A status query, fmi2SetDebugLogging, or an unsupported function.
    fn status_or_unsupported(&mut self) {
        let c = self.fmu.component();
        let which = self.rng.below(6);
        let (f, status) = unsafe {
            match which {
                0 => {
                    let mut t = f64::NAN;
                    let status = fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t);
                    if status == fmi2OK && t.to_bits() != self.shadow.time.to_bits() {
                        panic!("fmi2LastSuccessfulTime {t} != {}\n  {}", self.shadow.time, self.trace.join("\n  "));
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
        self.check(f, status, self.allowed(f), bad);
    }
}

#[test]
fn call_sequence_fuzzer() {
    let sequences = env_number("DCT_FUZZ_SEQUENCES", 1000);
    let base = env_number("DCT_FUZZ_SEED", DEFAULT_SEED);
    let mut summary = Vec::new();
    for md in models() {
        let mut calls = 0;
        let mut outcomes = Trace::new();
        for i in 0..sequences {
            let seed = base.wrapping_add(i);
            let mut rng = Rng(seed ^ (md.guid.len() as u64 * 0x1_0000_0001));
            let length = 10 + rng.below(40);
            let fmu = Fmu::new(md, "fuzz");
            let mut fuzz = Fuzz {
                md,
                fmu,
                shadow: Shadow::new(),
                rng: &mut rng,
                states: Vec::new(),
                trace: Vec::new(),
                outcomes: &mut outcomes,
                calls: 0,
            };
            fuzz.trace.push(format!("# {} seed {seed} (DCT_FUZZ_SEED={seed} DCT_FUZZ_SEQUENCES=1)", md.model_name));
            fuzz.outcomes.add(format!("sequence {i}, {length} calls"));
            for _ in 0..length {
                fuzz.call();
            }
            for (mut s, _, _) in std::mem::take(&mut fuzz.states) {
                assert_eq!(unsafe { fmi2FreeFMUstate(fuzz.fmu.component(), &mut s) }, fmi2OK);
            }
            calls += fuzz.calls;
        }
        outcomes.write("fuzz_sequences", md.model_identifier);
        summary.push((
            md.model_identifier,
            vec![("sequences", sequences), ("calls", calls), ("seed", base), ("trace_hash", outcomes.hash())],
        ));
    }
    write_summary("fuzz_sequences", &summary);
}

// ---- DeSerializeFMUstate fuzzer (its pieces in fuzz/states.rs) ---------------------------

/// The serialized FMU states of a run do not depend on where the FMU is unpacked: the run of
/// the state fuzzer's valid states with the resources copied to another, longer path gives the
/// same bytes. A resource path in a state would make them differ between checkouts and
/// platforms, and with them the fuzzer's mutation positions and outcomes (docs/CONFORMANCE.md §3).
#[test]
fn fmu_states_do_not_depend_on_the_resource_location() {
    let elsewhere = tempfile::tempdir().expect("a temporary folder");
    for md in models() {
        let copy = elsewhere.path().join("a longer path, with spaces").join(md.model_identifier).join("resources");
        std::fs::create_dir_all(&copy).expect("create the copy");
        let source = std::path::Path::new(REPO).join("resources").join(md.model_identifier);
        for file in std::fs::read_dir(&source).into_iter().flatten() {
            let file = file.expect("a resource file");
            std::fs::copy(file.path(), copy.join(file.file_name())).expect("copy a resource file");
        }
        let seed = DEFAULT_SEED ^ md.guid.len() as u64;
        let here = valid_states(&Fmu::new(md, "here"), &mut Rng(seed));
        let there = valid_states(&Fmu::with_uri(md, "there", Some(&file_uri(&copy)), false), &mut Rng(seed));
        for (k, (a, b)) in here.iter().zip(&there).enumerate() {
            assert!(
                a == b,
                "{}: state {k} differs with the resources elsewhere ({} vs {} bytes)",
                md.model_name,
                a.len(),
                b.len()
            );
        }
    }
}

#[test]
fn deserialize_fuzzer() {
    let per_model = env_number("DCT_FUZZ_STATES", 2000);
    let base = env_number("DCT_FUZZ_SEED", DEFAULT_SEED);
    let mut summary = Vec::new();
    for md in models() {
        let mut rng = Rng(base ^ 0xdead_beef ^ md.guid.len() as u64);
        let states = valid_states(&Fmu::new(md, "states"), &mut rng);
        // The trace: the valid states' bytes, then each mutation (which state, its kind, the
        // length it gave) and its outcome.
        let mut trace = Trace::new();
        let mut states_hash = 0;
        for (i, s) in states.iter().enumerate() {
            trace.add(format!("valid state {i}: {} bytes, FNV-1a {:016x}", s.len(), digest(s)));
            trace.attach(format!("state{i}"), s);
            states_hash = trace.hash();
        }
        let f = Fmu::new(md, "victim");
        assert!(f.init() <= fmi2Warning);
        let mut n = StateCounts::default();
        for k in 0..per_model {
            let i = rng.below(states.len());
            let good = states[i].clone();
            let seed_note = format!("{} state mutation {k} (DCT_FUZZ_SEED={base})", md.model_name);
            let line = if k % 2 == 0 {
                // The envelope mutated: the framing or the CRC must catch it.
                let mut bytes = good.clone();
                let kind = mutate(&mut rng, &mut bytes);
                let outcome = if bytes != good {
                    try_bytes(&f, &bytes, &mut n, &format!("{seed_note}: {kind}"), true)
                } else {
                    "unchanged, not tried".to_owned()
                };
                format!("{k}: state {i} ({} bytes), {kind} -> {} bytes: {outcome}", good.len(), bytes.len())
            } else {
                // The payload mutated, length and CRC recomputed: the decoder and the checks decide.
                let range = payload_range(&good);
                let mut payload = good[range.clone()].to_vec();
                let kind = mutate(&mut rng, &mut payload);
                if payload.is_empty() {
                    payload.push(0);
                }
                let bytes = reframe(&good, &payload);
                let outcome = try_bytes(&f, &bytes, &mut n, &format!("{seed_note}: payload {kind} + CRC"), false);
                format!(
                    "{k}: state {i} (payload {} bytes), payload {kind} -> {} bytes: {outcome}",
                    range.len(),
                    payload.len()
                )
            };
            trace.add(line);
        }
        let good = states.last().unwrap().clone();
        let entry = dct_fmu::fmi2::registry::find(dct_fmu::MODELS, md.guid).expect("a model of this library");
        structured(&f, &good, &mut rng, &mut n, entry.edit_state, &mut trace);
        trace.write("fuzz_states", md.model_identifier);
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
                ("states_per_model", per_model),
                ("valid_states_hash", states_hash),
                ("trace_hash", trace.hash()),
            ],
        ));
    }
    write_summary("fuzz_states", &summary);
}
