//! The FMU library this packager ships for the native platform (without `--binaries`), and the
//! source files a binary must not be older than.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::repo;

/// `path` must be at least as new as every file in `sources`.
pub fn check_fresh(path: &Path, sources: &[PathBuf], hint: &str) -> Result<(), String> {
    let built = modified(path).ok_or_else(|| format!("{} does not exist; {hint}", path.display()))?;
    match sources.iter().find(|s| s.is_file() && modified(s).is_some_and(|t| t > built)) {
        Some(source) => Err(format!("{} is older than {}; {hint}", path.display(), source.display())),
        None => Ok(()),
    }
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The source files the native cdylib was built from: cargo's dep-info file beside it lists
/// exactly the files rustc read, less those build.rs generated into the target folder (rewritten
/// by every build, whichever platform it is for); without it, [`library_source_tree`].
pub fn library_sources(library: &Path) -> Vec<PathBuf> {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| PathBuf::from("target"), PathBuf::from);
    let target = repo().join(target); // joining an absolute path gives that path
    let mut files = dep_info_sources(library).unwrap_or_else(library_source_tree);
    files.retain(|f| !f.starts_with(&target));
    files
}

/// The files of a dep-info file (`<library>.d`: `target: source source ...`, spaces escaped).
fn dep_info_sources(library: &Path) -> Option<Vec<PathBuf>> {
    let text = std::fs::read_to_string(library.with_extension("d")).ok()?;
    let (_, deps) = text.lines().next()?.split_once(": ")?;
    let mut files = Vec::new();
    let mut current = String::new();
    let mut chars = deps.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&' ') => current.push(chars.next().unwrap()),
            ' ' => {
                if !current.is_empty() {
                    files.push(PathBuf::from(std::mem::take(&mut current)));
                }
            }
            _ => current.push(c),
        }
    }
    if !current.is_empty() {
        files.push(PathBuf::from(current));
    }
    Some(files)
}

/// What the FMU library is built from, read from the tree: its sources (src/ but the tools in
/// src/bin/), build.rs, the model descriptions, the code generator and the C types, and
/// Cargo.lock. The binaries of `--binaries` (built by scripts/binaries, for other targets) must
/// not be older than any of them.
pub fn library_source_tree() -> Vec<PathBuf> {
    let root = repo();
    let mut files = vec![root.join("build.rs"), root.join("Cargo.toml"), root.join("Cargo.lock")];
    let mut stack = vec![
        root.join("src"),
        root.join("modelDescription"),
        root.join("crates/codegen/src"),
        root.join("crates/fmi2-ffi/src"),
    ];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.is_dir() {
                if path != root.join("src/bin") {
                    stack.push(path);
                }
            } else {
                files.push(path);
            }
        }
    }
    files
}

/// The cdylib, freshly built, next to this executable in target/<profile>/.
///
/// `cargo run --bin package` builds the library only as a dependency of this binary, and cargo
/// then leaves the cdylib in target/<profile>/deps/ without copying it up to target/<profile>/.
/// So this asks cargo to build the lib target itself (a no-op apart from that copy, since the
/// library was just built) and then checks the file is at least as new as its sources.
pub fn find_library() -> Result<PathBuf, String> {
    let hint = "build it with `cargo run --release --bin package` (cargo builds the library first)";
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    let folder = exe.parent().ok_or("executable has no folder")?;
    let profile = match folder.file_name().and_then(|n| n.to_str()) {
        Some("debug") => "dev",
        Some(name) => name,
        None => "release",
    };
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    // The library with the features this packager was built with (the test-only Toy model).
    let features: &[&str] = if cfg!(feature = "toy-model") { &["--features", "toy-model"] } else { &[] };
    let status = std::process::Command::new(&cargo)
        .current_dir(repo())
        .args(["build", "--quiet", "-p", "dct-fmu", "--lib", "--profile", profile])
        .args(features)
        .status();
    match status {
        Ok(s) if s.success() => {}
        Ok(s) => return Err(format!("`cargo build --lib --profile {profile}` failed ({s})")),
        Err(e) => eprintln!("warning: cannot run {}: {e}; packaging the library as it is", cargo.to_string_lossy()),
    }
    let name = format!("{}dct_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    let library = folder.join(name);
    check_fresh(&library, &library_sources(&library), hint)?;
    Ok(library)
}
