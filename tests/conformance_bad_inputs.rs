//! Bad-input catalogue of the three real FMUs, derived from the model descriptions: for every
//! input and every parameter, NaN, ±Inf, negative, huge and out-of-[min, max] values (Integer and
//! Enumeration: the i32 extremes and the neighbours of the bounds; String: NULL and non-UTF-8),
//! set before initialization and, for inputs and tunable parameters, after it; unknown and
//! wrong-type value references; NULL pointers with n > 0. (A model's own files, such as the
//! Powertrain's engine map, are tested in the model's test file: tests/powertrain_engine_map.rs.)
//!
//! Every case must give the right status, a log message naming the variable (or the file), and
//! an instance that stays usable; a value the XML allows but the model rejects must fail
//! fmi2ExitInitializationMode with a message naming a variable, after which fmi2Reset gives a
//! working instance. Nothing may panic. Writes results/conformance/bad_inputs.json.

mod common;

use std::ffi::c_char;
use std::ptr::{null, null_mut};

use common::*;
use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType, Variability, Variable};
use dct_fmu::fmi2::exports::*;
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

#[derive(Clone, Copy, Debug)]
enum Bad {
    Real(f64),
    Integer(i32),
    Boolean(i32),
    NullString,
    NonUtf8,
}

/// The bad values for `v`, and whether each must be refused by the setter itself.
fn bad_values(v: &Variable) -> Vec<(Bad, bool)> {
    match v.var_type {
        VarType::Real => {
            let mut cases = vec![
                (Bad::Real(f64::NAN), true),
                (Bad::Real(f64::INFINITY), true),
                (Bad::Real(f64::NEG_INFINITY), true),
            ];
            for x in [-1.0, -1e300, 1e300, 0.0] {
                let outside = v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi);
                cases.push((Bad::Real(x), outside));
            }
            if let Some(lo) = v.min {
                cases.push((Bad::Real(lo - 1e-6 * lo.abs().max(1.0)), true));
            }
            if let Some(hi) = v.max {
                cases.push((Bad::Real(hi + 1e-6 * hi.abs().max(1.0)), true));
            }
            cases
        }
        VarType::Integer => {
            let refused = |x: i32| {
                let x64 = f64::from(x);
                (!v.enumeration_values.is_empty() && !v.enumeration_values.contains(&x))
                    || v.min.is_some_and(|lo| x64 < lo)
                    || v.max.is_some_and(|hi| x64 > hi)
            };
            let mut xs = vec![i32::MIN, i32::MAX, -1, 0];
            if let Some(lo) = v.min {
                xs.push(lo as i32 - 1);
            }
            if let Some(hi) = v.max {
                xs.push(hi as i32 + 1);
            }
            xs.into_iter().map(|x| (Bad::Integer(x), refused(x))).collect()
        }
        // Any non-zero fmi2Boolean is true (fmi2True is 1, but C code passes other values).
        VarType::Boolean => vec![(Bad::Boolean(2), false), (Bad::Boolean(-1), false)],
        VarType::String => vec![(Bad::NullString, true), (Bad::NonUtf8, true)],
    }
}

fn set(f: &Fmu, v: &Variable, bad: Bad) -> fmi2Status {
    let vr = v.value_reference;
    unsafe {
        match bad {
            Bad::Real(x) => fmi2SetReal(f.component(), &vr, 1, &x),
            Bad::Integer(x) => fmi2SetInteger(f.component(), &vr, 1, &x),
            Bad::Boolean(x) => fmi2SetBoolean(f.component(), &vr, 1, &x),
            Bad::NullString => {
                let p: fmi2String = null();
                fmi2SetString(f.component(), &vr, 1, &p)
            }
            Bad::NonUtf8 => {
                let bytes = b"map\xff\xfe.csv\0";
                let p = bytes.as_ptr() as *const c_char;
                fmi2SetString(f.component(), &vr, 1, &p)
            }
        }
    }
}

fn names_a_variable(md: &ModelDescription, message: &str) -> bool {
    md.variables.iter().any(|v| message.contains(v.name))
}

#[derive(Default)]
struct Counts {
    cases: u64,
    refused_by_setter: u64,
    refused_by_initialization: u64,
    accepted: u64,
}

/// Long because one scenario over every variable of every FMU with its summary table.
#[test]
fn bad_values_for_every_input_and_parameter() {
    let mut summary = Vec::new();
    let mut unnamed = Vec::new();
    for md in models() {
        let mut n = Counts::default();
        let settable: Vec<&Variable> =
            md.variables.iter().filter(|v| matches!(v.causality, Causality::Input | Causality::Parameter)).collect();
        for v in &settable {
            for (bad, must_refuse) in bad_values(v) {
                let case = format!("{}: {} = {bad:?}", md.model_name, v.name);
                // Before initialization.
                let f = Fmu::new(md, "bad");
                let status = set(&f, v, bad);
                n.cases += 1;
                if must_refuse {
                    assert_eq!(status, fmi2Error, "{case} must be refused");
                    let errors = f.errors();
                    assert!(errors.iter().any(|m| m.contains(v.name)), "{case}: no message names it: {errors:?}");
                    assert!(usable(&f, false), "{case}: unusable after the refused set: {:?}", f.records());
                    n.refused_by_setter += 1;
                } else {
                    assert!(status <= fmi2Warning, "{case}: {status:?} {:?}", f.records());
                    let init = f.init();
                    if init <= fmi2Warning {
                        let run = f.run(20, 1e-3);
                        assert!(run != fmi2Fatal, "{case}: {run:?}");
                        if run == fmi2Error {
                            assert!(names_a_variable(md, &f.errors().join("; ")), "{case}: {:?}", f.errors());
                        }
                        n.accepted += 1;
                    } else {
                        assert_eq!(init, fmi2Error, "{case}");
                        let errors = f.errors().join("; ");
                        assert!(
                            errors.contains("initialization failed") && names_a_variable(md, &errors),
                            "{case}: {errors}"
                        );
                        if !errors.contains(v.name) {
                            unnamed.push(format!("{case}: {errors}"));
                        }
                        assert_eq!(f.reset(), fmi2OK);
                        assert!(usable(&f, false), "{case}: unusable after fmi2Reset: {:?}", f.records());
                        n.refused_by_initialization += 1;
                    }
                }
                assert!(f.panics().is_empty(), "{case}: {:?}", f.panics());
                // After initialization (inputs and tunable parameters; fixed ones are refused).
                let f = Fmu::new(md, "bad-running");
                assert!(f.init() <= fmi2Warning);
                assert!(f.run(2, 1e-3) <= fmi2Warning);
                let status = set(&f, v, bad);
                n.cases += 1;
                let settable_now = v.causality == Causality::Input || v.variability == Variability::Tunable;
                if must_refuse || !settable_now {
                    assert_eq!(status, fmi2Error, "{case} (step complete) must be refused");
                    assert!(f.errors().iter().any(|m| m.contains(v.name)), "{case}: {:?}", f.errors());
                    assert!(usable(&f, true), "{case} (step complete): {:?}", f.records());
                    n.refused_by_setter += 1;
                } else {
                    assert!(status <= fmi2Warning, "{case} (step complete): {:?}", f.records());
                    let run = f.run(20, 1e-3);
                    assert!(matches!(run, fmi2OK | fmi2Warning | fmi2Discard | fmi2Error), "{case}: {run:?}");
                    if run > fmi2Warning {
                        assert!(
                            names_a_variable(md, &f.records().last().unwrap().message),
                            "{case}: {:?}",
                            f.records()
                        );
                    }
                    n.accepted += 1;
                }
                assert!(f.panics().is_empty(), "{case}: {:?}", f.panics());
            }
        }
        summary.push((
            md.model_identifier,
            vec![
                ("variables", settable.len() as u64),
                ("bad_values", n.cases),
                ("refused_by_setter", n.refused_by_setter),
                ("refused_by_initialization", n.refused_by_initialization),
                ("accepted", n.accepted),
            ],
        ));
    }
    for u in &unnamed {
        eprintln!("note: an initialization error names other variables than the one set: {u}");
    }
    write_summary("bad_inputs", &summary);
}

/// Unknown and wrong-type value references for every getter and setter; NULL arrays with
/// n > 0 for every getter and setter and the other pointer arguments.
///
/// Long because one pass over every getter and setter of every FMU, each case next to the status it must give.
#[test]
fn unknown_and_wrong_type_references_and_null_pointers() {
    let mut summary = Vec::new();
    for md in models() {
        let f = Fmu::new(md, "refs");
        assert!(f.init() <= fmi2Warning);
        let mut cases = 0u64;
        let unknown = (1..).map(|k| 1000 * k).find(|&r| md.variables.iter().all(|v| v.value_reference != r)).unwrap();
        let expect = |status: fmi2Status, words: &[&str], what: &str| {
            assert_eq!(status, fmi2Error, "{}: {what}", md.model_name);
            let last = f.records().last().map(|r| r.message.clone()).unwrap_or_default();
            for w in words {
                assert!(last.contains(w), "{}: {what}: {last:?} lacks {w:?}", md.model_name);
            }
            f.clear();
        };
        unsafe {
            let (mut r, mut i, mut b, mut s) = (0.0, 0, 0, null());
            let vr = unknown;
            expect(fmi2GetReal(f.component(), &vr, 1, &mut r), &["unknown Real value reference"], "get unknown");
            expect(fmi2GetInteger(f.component(), &vr, 1, &mut i), &["unknown Integer value reference"], "get unknown");
            expect(fmi2GetBoolean(f.component(), &vr, 1, &mut b), &["unknown Boolean value reference"], "get unknown");
            expect(fmi2GetString(f.component(), &vr, 1, &mut s), &["unknown String value reference"], "get unknown");
            expect(fmi2SetReal(f.component(), &vr, 1, &r), &["unknown Real value reference"], "set unknown");
            expect(fmi2SetInteger(f.component(), &vr, 1, &i), &["unknown Integer value reference"], "set unknown");
            expect(fmi2SetBoolean(f.component(), &vr, 1, &b), &["unknown Boolean value reference"], "set unknown");
            let text = c"x".as_ptr();
            expect(fmi2SetString(f.component(), &vr, 1, &text), &["unknown String value reference"], "set unknown");
            cases += 8;
            // Every variable through the getters of the other types.
            for v in md.variables {
                let vr = v.value_reference;
                let what = format!("{} through another type", v.name);
                if v.var_type != VarType::Real {
                    expect(fmi2GetReal(f.component(), &vr, 1, &mut r), &[v.name, "not a Real"], &what);
                    cases += 1;
                }
                if v.var_type != VarType::Integer {
                    expect(fmi2GetInteger(f.component(), &vr, 1, &mut i), &[v.name, "not an Integer"], &what);
                    cases += 1;
                }
                if v.var_type != VarType::Boolean {
                    expect(fmi2GetBoolean(f.component(), &vr, 1, &mut b), &[v.name, "not a Boolean"], &what);
                    cases += 1;
                }
                if v.var_type != VarType::String {
                    expect(fmi2GetString(f.component(), &vr, 1, &mut s), &[v.name, "not a String"], &what);
                    cases += 1;
                }
            }
            // A valid reference next to an unknown one: refused as a whole.
            let real =
                md.variables.iter().find(|v| v.var_type == VarType::Real && v.causality == Causality::Input).unwrap();
            let (_, before) = f.get_real(real.value_reference);
            let vrs = [real.value_reference, unknown];
            let values = [before + 0.0, 1.0];
            expect(
                fmi2SetReal(f.component(), vrs.as_ptr(), 2, values.as_ptr()),
                &["unknown Real value reference"],
                "mixed",
            );
            cases += 1;
            // NULL arrays with n > 0.
            let vrs = [real.value_reference; 3];
            let mut out = [0.0; 3];
            let mut ints = [0; 3];
            let mut strings = [null(); 3];
            expect(
                fmi2GetReal(f.component(), null(), 3, out.as_mut_ptr()),
                &["vr[] is NULL but its length is 3"],
                "NULL vr",
            );
            expect(fmi2GetReal(f.component(), vrs.as_ptr(), 3, null_mut()), &["value[] is NULL"], "NULL value");
            expect(fmi2GetInteger(f.component(), null(), 3, ints.as_mut_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2GetInteger(f.component(), vrs.as_ptr(), 3, null_mut()), &["value[] is NULL"], "NULL value");
            expect(fmi2GetBoolean(f.component(), null(), 3, ints.as_mut_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2GetBoolean(f.component(), vrs.as_ptr(), 3, null_mut()), &["value[] is NULL"], "NULL value");
            expect(fmi2GetString(f.component(), null(), 3, strings.as_mut_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2GetString(f.component(), vrs.as_ptr(), 3, null_mut()), &["value[] is NULL"], "NULL value");
            expect(fmi2SetReal(f.component(), null(), 3, out.as_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2SetReal(f.component(), vrs.as_ptr(), 3, null()), &["value[] is NULL"], "NULL value");
            expect(fmi2SetInteger(f.component(), null(), 3, ints.as_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2SetInteger(f.component(), vrs.as_ptr(), 3, null()), &["value[] is NULL"], "NULL value");
            expect(fmi2SetBoolean(f.component(), null(), 3, ints.as_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2SetBoolean(f.component(), vrs.as_ptr(), 3, null()), &["value[] is NULL"], "NULL value");
            expect(fmi2SetString(f.component(), null(), 3, strings.as_ptr()), &["vr[] is NULL"], "NULL vr");
            expect(fmi2SetString(f.component(), vrs.as_ptr(), 3, null()), &["value[] is NULL"], "NULL value");
            expect(fmi2SetDebugLogging(f.component(), fmi2True, 2, null()), &["categories is NULL"], "NULL categories");
            let unknown_category = [c"logNope".as_ptr()];
            expect(
                fmi2SetDebugLogging(f.component(), fmi2True, 1, unknown_category.as_ptr()),
                &["logNope"],
                "unknown category",
            );
            expect(fmi2GetFMUstate(f.component(), null_mut()), &["FMUstate is NULL"], "NULL state slot");
            expect(fmi2SetFMUstate(f.component(), null_mut()), &["FMUstate is NULL"], "NULL state");
            expect(fmi2FreeFMUstate(f.component(), null_mut()), &["FMUstate is NULL"], "NULL state slot");
            let mut garbage = [0u64; 8];
            expect(fmi2SetFMUstate(f.component(), garbage.as_mut_ptr().cast()), &["not an FMU state"], "foreign state");
            let (_, mut state) = f.get_state();
            let mut size = 0usize;
            expect(fmi2SerializedFMUstateSize(f.component(), state, null_mut()), &["size is NULL"], "NULL size");
            assert_eq!(fmi2SerializedFMUstateSize(f.component(), state, &mut size), fmi2OK);
            let mut buffer = vec![0 as fmi2Byte; size + 8];
            // A buffer whose length differs from fmi2SerializedFMUstateSize, each way.
            expect(
                fmi2SerializeFMUstate(f.component(), state, buffer.as_mut_ptr(), size - 1),
                &["size is", "fmi2SerializedFMUstateSize"],
                "short buffer",
            );
            expect(
                fmi2SerializeFMUstate(f.component(), state, buffer.as_mut_ptr(), size + 8),
                &["size is", "fmi2SerializedFMUstateSize"],
                "long buffer",
            );
            expect(
                fmi2SerializeFMUstate(f.component(), state, null_mut(), size),
                &["serializedState is NULL"],
                "NULL buffer",
            );
            assert_eq!(fmi2SerializeFMUstate(f.component(), state, buffer.as_mut_ptr(), size), fmi2OK);
            let mut out_state = null_mut();
            expect(
                fmi2DeSerializeFMUstate(f.component(), buffer.as_ptr(), size - 1, &mut out_state),
                &["truncated"],
                "short size",
            );
            expect(
                fmi2DeSerializeFMUstate(f.component(), buffer.as_ptr(), size + 8, &mut out_state),
                &["trailing"],
                "long size",
            );
            expect(
                fmi2DeSerializeFMUstate(f.component(), null(), size, &mut out_state),
                &["serializedState is NULL"],
                "NULL bytes",
            );
            expect(
                fmi2DeSerializeFMUstate(f.component(), buffer.as_ptr(), size, null_mut()),
                &["FMUstate is NULL"],
                "NULL slot",
            );
            expect(
                fmi2GetRealStatus(f.component(), fmi2LastSuccessfulTime, null_mut()),
                &["value is NULL"],
                "NULL status",
            );
            expect(fmi2GetRealStatus(f.component(), 77, &mut r), &["77 is not an fmi2StatusKind"], "bad kind");
            assert!(out_state.is_null());
            assert_eq!(f.free_state(&mut state), fmi2OK);
            cases += 34;
            // NULL component: fmi2Error, nothing to log to.
            let n: fmi2Component = null_mut();
            assert_eq!(fmi2DoStep(n, 0.0, 1e-3, fmi2True), fmi2Error);
            assert_eq!(fmi2GetReal(n, vrs.as_ptr(), 1, out.as_mut_ptr()), fmi2Error);
            assert_eq!(fmi2SetReal(n, vrs.as_ptr(), 1, out.as_ptr()), fmi2Error);
            assert_eq!(fmi2Terminate(n), fmi2Error);
            fmi2FreeInstance(n);
            cases += 5;
            assert_eq!(
                f.get_real(real.value_reference).1.to_bits(),
                before.to_bits(),
                "a refused call changed a value"
            );
        }
        assert!(usable(&f, true), "{}: {:?}", md.model_name, f.records());
        assert!(f.panics().is_empty());
        summary.push((md.model_identifier, vec![("reference_and_pointer_cases", cases)]));
    }
    write_summary("bad_references", &summary);
}
