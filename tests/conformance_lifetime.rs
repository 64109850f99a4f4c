//! Lifetime of the three real FMUs: 1000 instantiate/free cycles in one process with stable
//! memory (resident set size); repeated dlopen/dlclose of the library by a C importer
//! (tests/host/fmu_host.c, compiled here with the system C compiler) with stable memory, the
//! library really unmapped after each dlclose;
//! instances on several threads at once, bit-identical to a serial run. The leak checks under
//! AddressSanitizer/LeakSanitizer and valgrind are on demand: scripts/sanitize.
//! Writes results/conformance/lifetime.json.

mod common;

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
use std::{path::PathBuf, process::Command};

use common::*;
use dct_fmu::fmi2::description::{Causality, ModelDescription, VarType};
use fmi2_ffi::fmi2Status::*;

fn rss_kb() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    statm.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap() * 4
}

fn cycle(md: &'static ModelDescription, i: usize) {
    let f = Fmu::new(md, &format!("cycle-{i}"));
    assert!(f.init() <= fmi2Warning);
    assert!(f.run(3, 1e-3) <= fmi2Warning);
    let bytes = f.state_bytes().expect("the FMU state as bytes");
    let (status, mut s) = f.deserialize(&bytes);
    assert_eq!(status, fmi2OK);
    assert_eq!(f.set_state(s), fmi2OK);
    assert_eq!(f.free_state(&mut s), fmi2OK);
    assert_eq!(f.enter(), fmi2Error, "an illegal call, logged");
    assert_eq!(f.terminate(), fmi2OK);
}

/// Cycles per model: 1000, or DCT_LIFETIME_CYCLES (scripts/test runs 300 under qemu, where a
/// cycle is 10-20 times slower; the calls are the same).
fn cycles() -> usize {
    std::env::var("DCT_LIFETIME_CYCLES").ok().and_then(|v| v.parse().ok()).filter(|&n| n > 100).unwrap_or(1000)
}

#[test]
fn thousand_instantiate_free_cycles_with_stable_memory() {
    let mut summary = Vec::new();
    let n = cycles();
    for md in models() {
        for i in 0..100 {
            cycle(md, i);
        }
        let before = rss_kb();
        for i in 100..n {
            cycle(md, i);
        }
        let growth = rss_kb().saturating_sub(before);
        // A leak of one 1 kB allocation per cycle would be ≥ 900 kB over the 900 measured cycles;
        // the allocator's own slack is far below 1 MB.
        assert!(growth < 1024, "{}: RSS grew by {growth} kB over {} cycles", md.model_name, n - 100);
        summary.push((md.model_identifier, vec![("instantiate_free_cycles", n as u64), ("rss_growth_kb", growth)]));
    }
    write_summary("lifetime_cycles", &summary);
}

/// A deterministic input programme: every Real input swept through a sine within its range
/// around its start value.
fn trace(md: &'static ModelDescription, name: &str) -> Vec<Vec<String>> {
    let f = Fmu::new(md, name);
    assert!(f.init() <= fmi2Warning);
    let inputs: Vec<_> = with_causality(md, Causality::Input).filter(|v| v.var_type == VarType::Real).collect();
    let mut out = Vec::new();
    let mut t = 0.0;
    for k in 0..200 {
        for (j, v) in inputs.iter().enumerate() {
            let start = match v.start {
                dct_fmu::fmi2::description::Start::Real(x) => x,
                _ => 0.0,
            };
            let wave = 0.5 + 0.5 * ((k as f64) * 0.05 + j as f64).sin();
            let x = match (v.min, v.max) {
                (Some(lo), Some(hi)) if hi - lo < 1e6 => lo + (hi - lo) * wave,
                _ => start * (0.5 + wave),
            };
            assert!(f.set_real(v.value_reference, x) <= fmi2Warning, "{:?}", f.records());
        }
        assert!(f.step(t, 1e-3) <= fmi2Warning, "{:?}", f.records());
        t += 1e-3;
        if k % 20 == 19 {
            out.push(f.snapshot_values());
        }
    }
    out
}

#[test]
fn instances_on_several_threads_are_bit_identical_to_serial_runs() {
    let serial: Vec<_> = models().map(|md| trace(md, "serial")).collect();
    // Every model twice at once: six instances on six threads.
    let parallel: Vec<Vec<Vec<Vec<String>>>> = std::thread::scope(|scope| {
        let handles: Vec<Vec<_>> = models()
            .map(|md| (0..2).map(|i| scope.spawn(move || trace(md, &format!("thread-{i}")))).collect())
            .collect();
        handles.into_iter().map(|hs| hs.into_iter().map(|h| h.join().unwrap()).collect()).collect()
    });
    let mut summary = Vec::new();
    for ((md, serial), parallel) in models().zip(&serial).zip(&parallel) {
        for p in parallel {
            assert_eq!(p, serial, "{}: a threaded run differs from the serial one", md.model_name);
        }
        summary.push((
            md.model_identifier,
            vec![("threads", parallel.len() as u64), ("compared_values", (serial.len() * serial[0].len()) as u64)],
        ));
    }
    write_summary("lifetime_threads", &summary);
}

/// The cdylib of this very build (its features, its profile): `cargo test` builds the library
/// with all its crate types and leaves the shared object in the deps/ folder beside this test's
/// executable.
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn library() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    exe.parent().expect("the deps folder").join("libdct_fmu.so")
}

/// Native x86_64 Linux only: the host is compiled with the build machine's C compiler and loads
/// the native release library (the cross runs under Wine and qemu test the exports in-process).
#[test]
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn repeated_dlopen_dlclose_by_a_c_importer_with_stable_memory() {
    let lib = library();
    assert!(lib.is_file(), "{} missing: cargo test builds it beside the test", lib.display());
    let dir = tempfile::tempdir().unwrap();
    let host = dir.path().join("fmu_host");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .args(["-O1", "-Wall", "-Werror", "-o"])
        .arg(&host)
        .arg(PathBuf::from(REPO).join("tests/host/fmu_host.c"))
        .arg("-ldl")
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(built.success());
    let (loads, cycles) = (30u64, 10u64);
    let mut summary = Vec::new();
    for md in models() {
        let out = Command::new(&host)
            .arg(&lib)
            .arg(md.guid)
            .arg(resource_uri(md))
            .args([loads.to_string(), cycles.to_string(), "5".into()])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && stdout.ends_with("ok\n"),
            "{}: {stdout}\n{}",
            md.model_name,
            String::from_utf8_lossy(&out.stderr)
        );
        let rss: Vec<u64> = stdout
            .lines()
            .filter_map(|l| l.strip_prefix("rss_kb "))
            .map(|l| l.split(' ').nth(1).unwrap().parse().unwrap())
            .collect();
        assert_eq!(rss.len() as u64, loads);
        // dlclose really unmaps the library (nothing of it, e.g. a thread-local destructor,
        // pins it in the process).
        let unloaded = stdout.lines().filter(|l| l.starts_with("rss_kb ") && l.ends_with(" unloaded")).count() as u64;
        assert_eq!(unloaded, loads, "{}: the library stayed loaded after dlclose: {stdout}", md.model_name);
        let growth = rss[rss.len() - 1].saturating_sub(rss[4]);
        assert!(growth < 1024, "{}: RSS grew by {growth} kB over {} loads: {rss:?}", md.model_name, loads - 5);
        summary.push((
            md.model_identifier,
            vec![("dlopen_dlclose", loads), ("cycles_per_load", cycles), ("rss_growth_kb", growth)],
        ));
    }
    write_summary("lifetime_dlopen", &summary);
}
