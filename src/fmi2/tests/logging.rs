//! The logger: message format, rate-limited model warnings, debug-logging categories.

use std::ptr::null;

use super::super::exports::*;
use super::helpers::Fmu;
use crate::generated::powertrain::{vr, GUID};
use fmi2_ffi::fmi2Status::*;
use fmi2_ffi::*;

#[test]
fn format_is_always_percent_s_and_percent_in_names_is_harmless() {
    let name = "bad%n%s%x%%";
    let f = Fmu::with(name, GUID, Some("file:///tmp/%25n"), true);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    assert_eq!(f.step(0.0, 0.01), fmi2OK, "a warning about a handled condition is logged; the step is fmi2OK");
    assert_eq!(f.set_r(vr::THROTTLE, 7.0), fmi2Error);
    assert_eq!(f.step(0.5, 0.01), fmi2Error);
    let records = f.records();
    assert!(records.len() > 5);
    for r in &records {
        assert_eq!(r.format, "%s", "{r:?}");
        assert_eq!(r.instance, name);
    }
    assert!(records.iter().any(|r| r.status == fmi2Warning
        && r.category == "logStatusWarning"
        && r.message == "full throttle (100%s%n)"));
    assert!(records.iter().any(|r| r.category == "logEvents" && r.message.contains("100% done %n%s")));
    assert!(records
        .iter()
        .any(|r| r.category == "logCalls" && r.message.starts_with("fmi2DoStep(currentCommunicationPoint=0")));
}

#[test]
fn model_warnings_are_rate_limited_and_never_a_status() {
    use crate::fmi2::logger::MODEL_WARNING_LIMIT;
    let f = Fmu::with("warn", GUID, None, false);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    let steps = MODEL_WARNING_LIMIT + 20;
    for k in 0..steps {
        assert_eq!(f.step(k as f64 * 1e-3, 1e-3), fmi2OK, "step {k}");
    }
    let warnings: Vec<String> = f
        .records()
        .into_iter()
        .filter(|r| {
            r.status == fmi2Warning && r.category == "logStatusWarning" && !r.message.contains("fmuResourceLocation")
        })
        .map(|r| r.message)
        .collect();
    assert_eq!(warnings.len(), MODEL_WARNING_LIMIT + 1, "{warnings:?}");
    assert!(warnings[..MODEL_WARNING_LIMIT].iter().all(|m| m == "full throttle (100%s%n)"));
    assert!(warnings[MODEL_WARNING_LIMIT].contains("further warnings of this instance are not logged"));
    // fmi2Reset starts the count again.
    assert_eq!(unsafe { fmi2Reset(f.component()) }, fmi2OK);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 1.0), fmi2OK);
    let before = f.records().len();
    assert_eq!(f.step(0.0, 1e-3), fmi2OK);
    assert!(f.records()[before..].iter().any(|r| r.status == fmi2Warning && r.message == "full throttle (100%s%n)"));
}

#[test]
fn debug_logging_categories() {
    let f = Fmu::new("log");
    f.init();
    f.run(1, 0.01);
    assert!(f.records().is_empty(), "debug logging is off: {:?}", f.records());
    assert_eq!(f.set_r(vr::THROTTLE, -1.0), fmi2Error);
    assert_eq!(f.records().len(), 1, "errors are logged regardless");
    assert_eq!(f.records()[0].category, "logStatusError");
    f.clear();
    assert_eq!(f.debug_logging(true, &["logEvents"]), fmi2OK);
    f.run(1, 0.01);
    let records = f.records();
    assert!(records.iter().any(|r| r.category == "logEvents"));
    assert!(records.iter().all(|r| r.category != "logCalls"));
    f.clear();
    assert_eq!(f.debug_logging(true, &[]), fmi2OK);
    f.run(1, 0.01);
    assert!(f.records().iter().any(|r| r.category == "logCalls"));
    assert_eq!(f.debug_logging(false, &[]), fmi2OK);
    f.clear();
    f.run(1, 0.01);
    assert!(f.records().is_empty());
    f.expect_error(f.debug_logging(true, &["logEvents", "logNope"]), &["unknown log category \"logNope\"", "logCalls"]);
    f.run(1, 0.01);
    assert!(f.records().is_empty(), "a rejected call changes nothing");
    f.expect_error(unsafe { fmi2SetDebugLogging(f.component(), 1, 2, null()) }, &["categories is NULL"]);
    let p: [fmi2String; 1] = [null()];
    f.expect_error(unsafe { fmi2SetDebugLogging(f.component(), 1, 1, p.as_ptr()) }, &["categories[0] is NULL"]);
}
