//! Independence: several instances, threads, many instantiate/free cycles.

use super::helpers::Fmu;
use crate::generated::powertrain::vr;
use fmi2_ffi::fmi2Status::*;

fn simulate(name: &str, throttle: f64, n: usize) -> Vec<u64> {
    let f = Fmu::new(name);
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, throttle), fmi2OK);
    f.run(n, 0.01)
}

#[test]
fn two_instances_are_independent() {
    let a = Fmu::new("A");
    let b = Fmu::new("B");
    a.init();
    b.init();
    assert_eq!(a.set_r(vr::THROTTLE, 0.2), fmi2OK);
    assert_eq!(b.set_r(vr::THROTTLE, 0.9), fmi2OK);
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(a.step(t, 0.01), fmi2OK);
        assert_eq!(b.step(t, 0.01), fmi2OK);
        t += 0.01;
    }
    assert_eq!(a.run(0, 0.01), simulate("solo-a", 0.2, 10)[10..]);
    assert_ne!(a.get_r(vr::ENGINE_SPEED), b.get_r(vr::ENGINE_SPEED));
    // An error in one leaves the other alone, and each logs to its own logger.
    assert_eq!(a.set_r(vr::CLUTCH2_CLAMP_FORCE, 9.9e5), fmi2OK);
    assert_eq!(a.step(t, 0.01), fmi2Error);
    assert_eq!(b.step(t, 0.01), fmi2OK);
    assert!(b.errors().is_empty());
    assert!(a.records().iter().all(|r| r.instance == "A"));
}

#[test]
fn instances_on_several_threads() {
    let expected = simulate("main", 0.4, 300);
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4).map(|i| scope.spawn(move || simulate(&format!("thread-{i}"), 0.4, 300))).collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), expected);
        }
    });
    // An instance made on one thread and stepped on others, one at a time.
    let f = Fmu::new("travelling");
    f.init();
    assert_eq!(f.set_r(vr::THROTTLE, 0.4), fmi2OK);
    let f = std::thread::spawn(move || {
        f.run(100, 0.01);
        f
    })
    .join()
    .unwrap();
    let f = std::thread::spawn(move || {
        f.run(200, 0.01);
        f
    })
    .join()
    .unwrap();
    assert_eq!(f.run(0, 0.01), expected[300..]);
    assert_eq!(f.get_r(vr::ENGINE_SPEED).to_bits(), expected[299]);
}

#[test]
fn many_instantiate_free_cycles() {
    for i in 0..200 {
        let f = Fmu::new(&format!("cycle-{i}"));
        f.init();
        assert_eq!(f.step(0.0, 0.01), fmi2OK);
        let s = f.state();
        if i % 2 == 0 {
            f.release(s);
        } else {
            let _ = f.bytes(s);
            f.release(s);
        }
    }
}
