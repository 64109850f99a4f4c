//! FMU states: get/set in place, serialization, corrupted states, reset.

use super::super::exports::*;
use super::super::state;
use super::super::test_model::TestModel;
use super::helpers::Fmu;
use crate::generated::powertrain::{vr, GUID};
use fmi2_ffi::fmi2Status::*;

#[test]
fn get_fmu_state_updates_in_place() {
    let f = Fmu::new("inplace");
    f.init();
    let s = f.state();
    let mut same = s;
    f.run(3, 0.01);
    let after_three = f.get_r(vr::ENGINE_SPEED);
    assert_eq!(unsafe { fmi2GetFMUstate(f.component(), &mut same) }, fmi2OK);
    assert_eq!(same, s, "the same pointer, updated");
    f.run(3, 0.01);
    assert_eq!(f.set_state(s), fmi2OK);
    assert_eq!(f.get_r(vr::ENGINE_SPEED), after_three);
    assert_eq!(f.get_i(vr::SOLVER_STEPS), 3);
    // A state of another model is refused.
    let m = Fmu::mini("mini");
    let ms = m.state();
    f.expect_error(f.set_state(ms), &["GUID {mini-test-model}"]);
    let mut p = ms;
    f.expect_error(unsafe { fmi2FreeFMUstate(f.component(), &mut p) }, &["GUID"]);
    m.release(ms);
    f.release(s);
}

#[test]
fn serialize_deserialize_into_a_fresh_instance_continues_bit_identically() {
    let a = Fmu::new("a");
    a.init();
    assert_eq!(a.set_r(vr::THROTTLE, 0.6), fmi2OK);
    a.run(7, 0.01);
    let s = a.state();
    let bytes = a.bytes(s);
    assert_eq!(a.bytes(s), bytes, "deterministic");
    a.release(s);
    let expected = a.run(20, 0.01);
    let expected_flag = a.get_b(vr::CLUTCH1_LOCKED);

    let b = Fmu::new("b");
    let (status, state) = b.deserialize(&bytes);
    assert_eq!(status, fmi2OK, "{:?}", b.records());
    assert_eq!(b.set_state(state), fmi2OK, "from instantiated into stepComplete");
    b.release(state);
    assert_eq!(b.get_r(vr::THROTTLE), 0.6);
    assert_eq!(b.run(20, 0.01), expected);
    assert_eq!(b.get_b(vr::CLUTCH1_LOCKED), expected_flag);

    // Deserializing over an existing state replaces it.
    let c = Fmu::new("c");
    c.init();
    let mut existing = c.state();
    let before = existing;
    assert_eq!(
        unsafe { fmi2DeSerializeFMUstate(c.component(), bytes.as_ptr().cast(), bytes.len(), &mut existing) },
        fmi2OK
    );
    assert_eq!(existing, before);
    assert_eq!(c.set_state(existing), fmi2OK);
    assert_eq!(c.run(20, 0.01), expected);
    c.release(existing);
}

/// Long because one scenario: every corruption of the same serialized state in turn.
#[test]
fn every_corruption_of_a_serialized_state_is_rejected() {
    let a = Fmu::new("corrupt");
    a.init();
    a.run(3, 0.01);
    let s = a.state();
    let good = a.bytes(s);
    a.release(s);
    let guid_at = 8 + 4 + 4;
    let recrc = |mut body: Vec<u8>| {
        body.truncate(body.len() - 4);
        let crc = crc32fast::hash(&body);
        body.extend_from_slice(&crc.to_le_bytes());
        body
    };
    let mut cases: Vec<(Vec<u8>, &str)> = vec![
        (good[..good.len() - 1].to_vec(), "truncated"),
        (good[..10].to_vec(), "truncated"),
        (Vec::new(), "truncated"),
        (
            {
                let mut b = good.clone();
                b[0] = b'X';
                b
            },
            "wrong magic",
        ),
        (
            {
                let mut b = good.clone();
                b[8] = 1;
                b
            },
            "format version 1; this binary reads version 4",
        ),
        (
            {
                let mut b = good.clone();
                b[guid_at + 1] = if b[guid_at + 1] == b'0' { b'1' } else { b'0' };
                recrc(b)
            },
            "belongs to the model with GUID",
        ),
        (
            {
                let mut b = good.clone();
                let n = b.len();
                b[n - 10] ^= 0x01;
                b
            },
            "CRC",
        ),
        (
            {
                let mut b = good.clone();
                b.extend_from_slice(b"xx");
                b
            },
            "2 trailing bytes",
        ),
    ];
    // A payload that is not a snapshot (valid CRC).
    let header_len = guid_at + GUID.len();
    let mut forged = good[..header_len].to_vec();
    forged.extend_from_slice(&3u64.to_le_bytes());
    forged.extend_from_slice(&[0xff, 0xff, 0xff]);
    forged.extend_from_slice(&[0; 4]);
    cases.push((recrc(forged), "cannot be decoded"));
    // A snapshot whose shape does not fit the model.
    let mut snapshot: state::Snapshot<TestModel> = state::deserialize(GUID, &good).unwrap();
    snapshot.values.real.pop();
    cases.push((state::serialize(GUID, &snapshot).unwrap(), "Real/Integer/Boolean/String values"));

    let b = Fmu::new("victim");
    b.init();
    for (bytes, expected) in cases {
        let (status, state) = b.deserialize(&bytes);
        assert!(state.is_null());
        b.expect_error(status, &["fmi2DeSerializeFMUstate", expected]);
    }
    // A state of another model.
    let m = Fmu::mini("mini");
    let ms = m.state();
    let mini_bytes = m.bytes(ms);
    m.release(ms);
    let (status, _) = b.deserialize(&mini_bytes);
    b.expect_error(status, &["GUID {mini-test-model}"]);
    assert_eq!(b.run(2, 0.01).len(), 4, "the instance is untouched");
}

#[test]
fn reset_reruns_identically_and_keeps_logging_settings() {
    let f = Fmu::new("reset");
    assert_eq!(f.debug_logging(true, &["logEvents"]), fmi2OK);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.9), fmi2OK);
    let first = f.run(10, 0.01);
    assert_eq!(unsafe { fmi2Reset(f.component()) }, fmi2OK);
    f.clear();
    assert_eq!(f.setup(None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_r(vr::THROTTLE), 0.3, "start values are back");
    assert_eq!(f.exit(), fmi2OK);
    assert!(f.records().iter().any(|r| r.category == "logEvents"), "logging settings kept");
    assert_eq!(f.set_r(vr::THROTTLE, 0.9), fmi2OK);
    assert_eq!(f.run(10, 0.01), first);
}

/// An FMU state is the model's state; the resource folder is the instance's environment
/// (`Model::restore_context`). A serialized state holds no path, so the same state of two
/// instances unpacked in different places has the same bytes; a state set into an instance,
/// from another instance or deserialized, leaves it its own folder.
#[test]
fn states_carry_no_resource_folder() {
    let a = Fmu::with("a", GUID, Some("file:///tmp/here/resources"), true);
    let b = Fmu::with("b", GUID, Some("file:///tmp/somewhere/else/resources"), true);
    // Taken before initialization: an instance set to it initializes again, with its folder.
    let (sa, sb) = (a.state(), b.state());
    let bytes = a.bytes(sa);
    assert_eq!(b.bytes(sb), bytes, "the same state, wherever the instance is");
    assert!(!String::from_utf8_lossy(&bytes).contains("/tmp/"), "a path in the serialized state");
    let initialized_with = |f: &Fmu| {
        f.clear();
        f.init();
        let records = f.records();
        let message = records.iter().find(|r| r.message.starts_with("initialized; resources: "));
        message.map(|r| r.message.clone()).unwrap_or_default()
    };
    assert_eq!(b.set_state(sa), fmi2OK, "a state of another instance");
    assert_eq!(initialized_with(&b), "initialized; resources: /tmp/somewhere/else/resources");
    let (status, copy) = a.deserialize(&b.bytes(sb));
    assert_eq!(status, fmi2OK);
    assert_eq!(a.set_state(copy), fmi2OK, "a deserialized state");
    assert_eq!(initialized_with(&a), "initialized; resources: /tmp/here/resources");
    for (f, s) in [(&a, sa), (&b, sb), (&a, copy)] {
        f.release(s);
    }
}
