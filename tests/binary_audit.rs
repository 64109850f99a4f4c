//! Binary audit of the FMU library (the one binary every FMU ships): it exports exactly the 34
//! functions of the FMI 2.0 co-simulation API and nothing else, and docs/CONFORMANCE.md states
//! its real shared-library dependencies and the newest glibc symbol version it needs.
//!
//! Needs the release cdylib (target/release/libdct_fmu.so; the test command packages first,
//! which builds it) and binutils (nm, readelf, objdump). Linux only.
#![cfg(target_os = "linux")]

mod common;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

use common::standard::ALL_FUNCTIONS;
use common::REPO;

fn library() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| PathBuf::from(REPO).join("target"));
    let target = if target.is_absolute() { target } else { PathBuf::from(REPO).join(target) };
    let lib = target.join("release").join("libdct_fmu.so");
    assert!(lib.is_file(), "{} missing: run `cargo run --release --bin package` first", lib.display());
    lib
}

fn tool(name: &str, args: &[&str]) -> String {
    let lib = library();
    let out = Command::new(name).args(args).arg(&lib).output().unwrap_or_else(|e| panic!("cannot run {name}: {e}"));
    assert!(out.status.success(), "{name} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The dynamic symbols the library defines.
fn exported() -> BTreeSet<String> {
    tool("nm", &["-D", "--defined-only"]).lines().filter_map(|l| l.split_whitespace().last().map(str::to_owned)).collect()
}

/// `NEEDED` entries, in order.
fn needed() -> Vec<String> {
    tool("readelf", &["-d"])
        .lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| l.split('[').nth(1).and_then(|s| s.split(']').next()).map(str::to_owned))
        .collect()
}

/// The newest GLIBC_x.y version among the symbols the library imports.
fn newest_glibc() -> String {
    let versions: BTreeSet<(u32, u32)> = tool("objdump", &["-T"])
        .split_whitespace()
        .filter_map(|w| w.trim_start_matches('(').trim_end_matches(')').strip_prefix("GLIBC_").map(str::to_owned))
        .filter_map(|v| {
            let mut it = v.split('.').map(|x| x.parse::<u32>().ok());
            Some((it.next()??, it.next().flatten().unwrap_or(0)))
        })
        .collect();
    let (major, minor) = versions.last().expect("the library imports glibc symbols");
    format!("GLIBC_{major}.{minor}")
}

#[test]
fn exports_exactly_the_fmi2_cosimulation_functions() {
    let expected: BTreeSet<String> = ALL_FUNCTIONS.iter().map(|f| f.name().to_owned()).collect();
    assert_eq!(expected.len(), 34);
    let exported = exported();
    let extra: Vec<&String> = exported.difference(&expected).collect();
    let missing: Vec<&String> = expected.difference(&exported).collect();
    assert!(extra.is_empty() && missing.is_empty(), "extra exports {extra:?}, missing {missing:?}");
    // Every one is a function (type T).
    let functions = tool("nm", &["-D", "--defined-only"]).lines().filter(|l| l.split_whitespace().nth(1) == Some("T")).count();
    assert_eq!(functions, 34);
}

#[test]
fn conformance_doc_states_the_real_dependencies_and_glibc() {
    let doc = std::fs::read_to_string(PathBuf::from(REPO).join("docs/CONFORMANCE.md")).expect("docs/CONFORMANCE.md");
    let needed = needed().join(", ");
    let glibc = newest_glibc();
    let line_needed = format!("Shared-library dependencies (`NEEDED`): {needed}");
    let line_glibc = format!("Newest glibc symbol version needed: {glibc}");
    assert!(doc.contains(&line_needed), "docs/CONFORMANCE.md must say: {line_needed}");
    assert!(doc.contains(&line_glibc), "docs/CONFORMANCE.md must say: {line_glibc}");
}
