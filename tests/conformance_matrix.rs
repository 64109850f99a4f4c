//! Call-sequence matrix of the three real FMUs: every fmi2 function in every state of the FMI
//! 2.0 co-simulation state machine the model can reach, through the exported C functions; the
//! status must be the standard's (§4.2.4, transcribed in the fmi2-host crate: `fmi2_host::call_sequence`): a legal call
//! gives its documented result, an illegal one fmi2Error with a message naming the function and
//! the state, and changes nothing. Writes results/conformance/matrix.json.

mod common;

use common::*;
use dct_fmu::fmi2::description::{ModelDescription, VarType};
use dct_fmu::fmi2::phase::Phase;
use fmi2_ffi::fmi2Status::{self, *};
use fmi2_host::call_sequence::{check_matrix, standard_table, Donor, Matrix};
use fmi2_host::Instance;

/// fmi2Get<Type> of every variable of that type (None for other functions).
fn get_every_variable(md: &ModelDescription, function: &str, fmu: &Instance) -> Option<fmi2Status> {
    let t = match function {
        "fmi2GetReal" => VarType::Real,
        "fmi2GetInteger" => VarType::Integer,
        "fmi2GetBoolean" => VarType::Boolean,
        "fmi2GetString" => VarType::String,
        _ => return None,
    };
    let vrs: Vec<u32> = md.variables.iter().filter(|v| v.var_type == t).map(|v| v.value_reference).collect();
    let n = vrs.len();
    Some(match t {
        VarType::Real => fmu.get_reals(&vrs, &mut vec![0.0; n]),
        VarType::Integer => fmu.get_integers(&vrs, &mut vec![0; n]),
        VarType::Boolean => fmu.get_booleans(&vrs, &mut vec![0; n]),
        VarType::String => fmu.get_strings(&vrs).0,
    })
}

/// Long because one scenario: every function in every state of every FMU, then the summary.
#[test]
fn call_sequence_matrix_of_every_fmu() {
    let mut summary = Vec::new();
    for md in models() {
        let donor = Fmu::new(md, "donor");
        assert!(donor.init() <= fmi2Warning);
        let donor = Donor::new(donor.into_instance());
        let error = error_recipe(md);
        assert!(error.is_some(), "{}: no parameter value found that fails initialization", md.model_name);
        let mut reach_state = |state: &str| {
            let phase = Phase::ALL.into_iter().find(|p| p.name() == state).unwrap();
            let fmu = reach(md, phase, error);
            assert!(
                fmu.is_some()
                    || matches!(phase, Phase::StepFailed | Phase::StepInProgress | Phase::StepCanceled | Phase::Fatal),
                "{} cannot reach {state}",
                md.model_name
            );
            fmu.map(Fmu::into_instance)
        };
        // Besides the standard's outcome: no panic, and the getters once more with every
        // variable of their type: all values readable wherever the getter is allowed (in
        // initializationMode this runs the lazy initialization), refused as a whole where not.
        let mut after_call = |fmu: &Instance, cell: &str| {
            let panics = |fmu: &Instance| {
                fmu.records().into_iter().filter(|r| r.message.contains("internal error (panic)")).count()
            };
            assert_eq!(panics(fmu), 0, "{}: {cell}: {:?}", md.model_name, fmu.records());
            let function = cell.split(' ').next().unwrap();
            let state = cell.rsplit(' ').next().unwrap();
            if let Some(status) = get_every_variable(md, function, fmu) {
                let allowed = standard_table(function).contains(&state);
                assert!(
                    (allowed && status <= fmi2Warning) || (!allowed && status == fmi2Error),
                    "{}: {cell} (every variable): {status:?} {:?}",
                    md.model_name,
                    fmu.records()
                );
                assert_eq!(panics(fmu), 0, "{}: {cell}: {:?}", md.model_name, fmu.records());
            }
        };
        // The models may warn (e.g. the ShiftController about unconnected inputs).
        let counts = check_matrix(
            Matrix { reach: &mut reach_state, warnings_allowed: true, after_call: &mut after_call },
            &donor,
        );
        assert!(counts.states >= 5, "{}: only {} states", md.model_name, counts.states);
        summary.push((
            md.model_identifier,
            vec![
                ("states", counts.states),
                ("calls_checked", counts.calls),
                ("legal", counts.legal),
                ("refused", counts.refused),
            ],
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
