//! fmi2Instantiate: GUID, type, arguments, logger and resource location.

use std::ffi::CString;
use std::ptr::null;

use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;
use fmi2_host::recorder::Record;
use fmi2_host::{Instance, Instantiation, Logger};

use super::super::exports::*;
use super::super::registry::{entry, ModelEntry};
use super::super::test_model::MiniModel;
use super::helpers::{Fmu, TEST_FUNCTIONS, TEST_MODELS};
use crate::generated::powertrain::{vr, GUID};

/// fmi2Instantiate over a registry that serves the MiniModel only.
unsafe extern "C" fn instantiate_mini_only(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    static ONLY_MINI: &[ModelEntry] = &[entry::<MiniModel>()];
    unsafe { instantiate_from(ONLY_MINI, name, fmu_type, guid, resource_location, functions, visible, logging_on) }
}

/// What fmi2Instantiate logged when it refused (it must refuse).
fn refusal(functions: &'static Functions, how: &Instantiation) -> Vec<Record> {
    match Instance::new(functions, how) {
        Ok(_) => panic!("instantiated: {how:?}"),
        Err(records) => records,
    }
}

#[test]
fn instantiate_checks_guid_type_and_arguments() {
    let cases: [(Option<&str>, fmi2Type, Option<&str>, &str); 6] = [
        (Some("a"), fmi2CoSimulation, Some("{nope}"), "unknown GUID {nope}"),
        (Some("a"), fmi2ModelExchange, Some(GUID), "Co-Simulation only"),
        (Some("a"), 7, Some(GUID), "fmuType 7"),
        (None, fmi2CoSimulation, Some(GUID), "instanceName is NULL"),
        (Some("a"), fmi2CoSimulation, None, "fmuGUID is NULL"),
        (Some("fail-new"), fmi2CoSimulation, Some(GUID), "could not be created: the test model refuses"),
    ];
    for (name, fmu_type, guid, expected) in cases {
        let how = Instantiation { name, fmu_type, guid, ..Instantiation::new("", "") };
        let records = refusal(&TEST_FUNCTIONS, &how);
        assert!(
            records.iter().any(|r| r.status == fmi2Error && r.message.contains(expected)),
            "{expected}: {records:?}"
        );
    }
    // The unknown-GUID message lists what the binary serves.
    let records = refusal(&TEST_FUNCTIONS, &Instantiation::new("a", "{nope}"));
    assert!(records[0].message.contains(&format!("Powertrain {GUID}")));
    // A GUID of another model than the list serves.
    static MINI_ONLY: Functions = functions(instantiate_mini_only);
    let records = refusal(&MINI_ONLY, &Instantiation::new("a", GUID));
    let message = &records[0].message;
    assert!(message.contains(&format!("unknown GUID {GUID}")) && !message.contains("Powertrain"), "{message}");
    // NULL callback struct.
    let name = CString::new("x").unwrap();
    let guid = CString::new(GUID).unwrap();
    let c =
        unsafe { instantiate_from(TEST_MODELS, name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), null(), 0, 0) };
    assert!(c.is_null());
}

#[test]
fn a_null_logger_is_accepted() {
    let how = Instantiation::new("quiet", GUID).logging(true).logger(Logger::Null);
    let f = Instance::new(&TEST_FUNCTIONS, &how).expect("instantiated without a logger");
    assert_eq!(f.init(), fmi2OK);
    assert_eq!(f.set_real(vr::ROAD_GRADE, 0.5), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error, "panic contained without a logger");
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
}

#[test]
fn resource_location_cases() {
    let warning = |uri: Option<&str>| {
        let f = Fmu::with("uri", GUID, uri, false);
        f.records().into_iter().filter(|r| r.status == fmi2Warning).map(|r| r.message).collect::<Vec<_>>()
    };
    assert!(warning(None)[0].contains("fmuResourceLocation is NULL"));
    assert!(warning(Some("http://example.org/res"))[0].contains("not a file: URI"));
    assert!(warning(Some("file:///tmp/%zz"))[0].contains("percent-encoding"));
    assert!(warning(Some("file:///tmp/ok")).is_empty());
    // The parsed folder reaches the model (it logs it as an event at initialization).
    for (uri, dir) in [
        ("file:///tmp/res%20dir/resources", "/tmp/res dir/resources"),
        ("file:/tmp/r", "/tmp/r"),
        ("file://localhost/tmp/r", "/tmp/r"),
    ] {
        let f = Fmu::with("uri", GUID, Some(uri), true);
        f.init();
        assert!(
            f.records().iter().any(|r| r.category == "logEvents" && r.message.ends_with(&format!("resources: {dir}"))),
            "{uri}"
        );
    }
    let f = Fmu::with("uri", GUID, Some("ftp://x/y"), true);
    f.init();
    assert!(f.records().iter().any(|r| r.message.ends_with("resources: none")));
}
