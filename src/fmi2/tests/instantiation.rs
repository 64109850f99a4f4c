//! fmi2Instantiate: GUID, type, arguments, logger and resource location.

use std::ffi::CString;
use std::ptr::{null, null_mut};

use super::super::exports::*;
use super::super::ffi::fmi2Status::*;
use super::super::ffi::*;
use super::super::registry::{entry, ModelEntry};
use super::super::test_model::MiniModel;
use super::helpers::{instantiate, Fmu, TEST_MODELS};
use crate::generated::powertrain::{vr, GUID};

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
        let (c, recorder) = instantiate(TEST_MODELS, name, fmu_type, guid, None, false);
        assert!(c.is_null(), "{expected}");
        let records = recorder.records.lock().unwrap();
        assert!(
            records.iter().any(|r| r.status == fmi2Error && r.message.contains(expected)),
            "{expected}: {records:?}"
        );
    }
    // The unknown-GUID message lists what the binary serves.
    let (_, recorder) = instantiate(TEST_MODELS, Some("a"), fmi2CoSimulation, Some("{nope}"), None, false);
    assert!(recorder.records.lock().unwrap()[0].message.contains(&format!("Powertrain {GUID}")));
    // A GUID of another model than the list serves.
    let only_mini: &[ModelEntry] = &[entry::<MiniModel>()];
    let (c, recorder) = instantiate(only_mini, Some("a"), fmi2CoSimulation, Some(GUID), None, false);
    assert!(c.is_null());
    let message = &recorder.records.lock().unwrap()[0].message;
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
    let name = CString::new("quiet").unwrap();
    let guid = CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    unsafe {
        let c = instantiate_from(TEST_MODELS, name.as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), &callbacks, 0, 1);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        let grade = 0.5;
        assert_eq!(fmi2SetReal(c, &vr::ROAD_GRADE, 1, &grade), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error, "panic contained without a logger");
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Error);
        fmi2FreeInstance(c);
    }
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
