//! Call-sequence matrix of the three real FMUs: every fmi2 function in every state of the FMI
//! 2.0 co-simulation state machine the model can reach, through the exported C functions; the
//! status must be the standard's (§4.2.4, transcribed in tests/common/standard.rs): a legal call
//! gives its documented result, an illegal one fmi2Error with a message naming the function and
//! the state, and changes nothing. Writes results/conformance/matrix.json.

mod common;

use common::standard::{call_legally, standard_table, ALL_FUNCTIONS};
use common::*;
use dct_fmu::fmi2::ffi::fmi2Status::*;
use dct_fmu::fmi2::phase::{Function, Phase};

/// The functions that, when allowed, move the instance to another state (or may): after one of
/// them the instance is not reused for the next cell.
fn changes_state(f: Function) -> bool {
    use Function::*;
    matches!(
        f,
        EnterInitializationMode | ExitInitializationMode | Terminate | Reset | SetFMUstate | DoStep | SetupExperiment
    )
}

/// fmi2Get<Type> of every variable of that type (None for other functions).
fn get_every_variable(f: Function, fmu: &Fmu) -> Option<dct_fmu::fmi2::ffi::fmi2Status> {
    use dct_fmu::fmi2::description::VarType;
    use dct_fmu::fmi2::exports::*;
    let t = match f {
        Function::GetReal => VarType::Real,
        Function::GetInteger => VarType::Integer,
        Function::GetBoolean => VarType::Boolean,
        Function::GetString => VarType::String,
        _ => return None,
    };
    let vrs: Vec<u32> = fmu.md.variables.iter().filter(|v| v.var_type == t).map(|v| v.value_reference).collect();
    let n = vrs.len();
    Some(unsafe {
        match t {
            VarType::Real => fmi2GetReal(fmu.c, vrs.as_ptr(), n, vec![0.0; n].as_mut_ptr()),
            VarType::Integer => fmi2GetInteger(fmu.c, vrs.as_ptr(), n, vec![0; n].as_mut_ptr()),
            VarType::Boolean => fmi2GetBoolean(fmu.c, vrs.as_ptr(), n, vec![0; n].as_mut_ptr()),
            VarType::String => fmi2GetString(fmu.c, vrs.as_ptr(), n, vec![std::ptr::null(); n].as_mut_ptr()),
        }
    })
}

const STATES: [Phase; 6] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::StepFailed,
    Phase::Terminated,
    Phase::Error,
];

/// Long because one scenario: every function in every state of every FMU, then the summary.
#[test]
fn call_sequence_matrix_of_every_fmu() {
    let mut summary = Vec::new();
    for md in models() {
        let donor = Fmu::new(md, "donor");
        assert!(donor.init() <= fmi2Warning);
        let (status, donor_state) = donor.get_state();
        assert_eq!(status, fmi2OK);
        let donor_bytes = donor.serialize(donor_state);
        let error = error_recipe(md);
        assert!(error.is_some(), "{}: no parameter value found that fails initialization", md.model_name);
        let (mut cells, mut legal, mut refused) = (0u64, 0u64, 0u64);
        let mut states = 0u64;
        for phase in STATES {
            let Some(mut fmu) = reach(md, phase, error) else {
                assert!(phase == Phase::StepFailed, "{} cannot reach {}", md.model_name, phase.name());
                continue;
            };
            states += 1;
            for f in ALL_FUNCTIONS {
                if matches!(
                    f,
                    Function::GetTypesPlatform | Function::GetVersion | Function::Instantiate | Function::FreeInstance
                ) {
                    continue;
                }
                let allowed = standard_table(f.name()).contains(&phase.name());
                let (status, when_allowed) = call_legally(f, fmu.c, donor_state, &donor_bytes);
                let message = fmu.errors().first().cloned().unwrap_or_default();
                let cell = format!("{}: {} in {}", md.model_name, f.name(), phase.name());
                assert!(!matches!(status, fmi2Fatal | fmi2Pending), "{cell}: {status:?}");
                assert!(fmu.panics().is_empty(), "{cell}: {:?}", fmu.panics());
                if allowed {
                    // The models may warn (e.g. the ShiftController about unconnected inputs).
                    let status = if status == fmi2Warning && when_allowed == fmi2OK { fmi2OK } else { status };
                    assert_eq!(status, when_allowed, "{cell}: {:?}", fmu.records());
                    assert!(!message.contains("illegal call sequence"), "{cell}: {message}");
                    if when_allowed == fmi2Error {
                        assert!(message.contains("not supported"), "{cell}: {message}");
                    }
                    legal += 1;
                } else {
                    assert_eq!(status, fmi2Error, "{cell} must be refused");
                    assert!(
                        message.contains(f.name())
                            && message.contains("illegal call sequence")
                            && message.contains(&format!("state {}", phase.name())),
                        "{cell}: {message}"
                    );
                    refused += 1;
                }
                // The getters once more with every variable of their type: all values readable
                // wherever the getter is allowed (in initializationMode this runs the lazy
                // initialization), refused as a whole where it is not.
                if let Some(status) = get_every_variable(f, &fmu) {
                    let expected_ok = allowed && status <= fmi2Warning;
                    assert!(
                        expected_ok || (!allowed && status == fmi2Error),
                        "{cell} (every variable): {status:?} {:?}",
                        fmu.records()
                    );
                    assert!(fmu.panics().is_empty(), "{cell}: {:?}", fmu.panics());
                }
                cells += 1;
                if allowed && changes_state(f) {
                    fmu = reach(md, phase, error).expect("reached before");
                } else {
                    fmu.clear();
                }
            }
            // Free in every reachable state.
            drop(fmu);
        }
        assert!(states >= 5, "{}: only {states} states", md.model_name);
        assert_eq!(donor.free_state(donor_state), fmi2OK);
        summary.push((
            md.model_identifier,
            vec![("states", states), ("calls_checked", cells), ("legal", legal), ("refused", refused)],
        ));
    }
    write_summary("matrix", &summary);
}

/// After an illegal call the instance carries on exactly as if it had not been made.
#[test]
fn an_illegal_call_changes_nothing_in_any_fmu() {
    for md in models() {
        let reference = Fmu::new(md, "reference");
        assert!(reference.init() <= fmi2Warning);
        assert!(reference.run(20, 1e-3) <= fmi2Warning);
        let f = Fmu::new(md, "illegal");
        assert!(f.init() <= fmi2Warning);
        assert_eq!(f.enter(), fmi2Error);
        assert_eq!(f.exit(), fmi2Error);
        assert_eq!(f.setup(None), fmi2Error);
        assert!(f.run(20, 1e-3) <= fmi2Warning);
        assert_eq!(f.snapshot_values(), reference.snapshot_values(), "{}", md.model_name);
    }
}
