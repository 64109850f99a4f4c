//! Renders docs/INTERFACES.md from the model descriptions and the packaged systems.
//!
//!     cargo run --release -p dct-package --bin interfaces [-- [--check] [--fmus DIR] [FILE]]
//!
//! FILE defaults to docs/INTERFACES.md, DIR (where the `.ssp` files are: `scripts/package` writes
//! them) to fmus/. With `--check` nothing is written: the exit status says whether FILE is what
//! would be rendered.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use dct_package::documentation::{system, Renderer};
use dct_package::{models, repo};

struct Options {
    check: bool,
    fmus: PathBuf,
    file: PathBuf,
}

fn parse_args() -> Result<Options, String> {
    let mut options = Options { check: false, fmus: repo().join("fmus"), file: repo().join("docs/INTERFACES.md") };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--check" => options.check = true,
            "--fmus" => options.fmus = PathBuf::from(args.next().ok_or("--fmus needs a directory")?),
            _ if arg.starts_with('-') => return Err(format!("unknown option {arg}")),
            _ => options.file = PathBuf::from(arg),
        }
    }
    Ok(options)
}

/// The `.ssp` files of `dir`, sorted.
fn systems(dir: &Path) -> Result<Vec<system::System>, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e} (run scripts/package first)", dir.display()))?;
    let mut paths: Vec<PathBuf> =
        entries.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "ssp")).collect();
    paths.sort();
    if paths.is_empty() {
        return Err(format!("{}: no .ssp file (run scripts/package first)", dir.display()));
    }
    paths.iter().map(|p| system::read(p)).collect()
}

fn run() -> Result<bool, String> {
    let options = parse_args()?;
    let interfaces = models::published()?;
    let text = Renderer::new().interfaces(&interfaces, &systems(&options.fmus)?)?;
    let shown = options.file.display();
    if options.check {
        let current = std::fs::read_to_string(&options.file).unwrap_or_default();
        if current != text {
            eprintln!("interfaces: {shown} is not what the model descriptions and the systems render; run `cargo run --release -p dct-package --bin interfaces`");
            return Ok(false);
        }
        return Ok(true);
    }
    std::fs::write(&options.file, text).map_err(|e| format!("{shown}: {e}"))?;
    println!("wrote {shown}");
    Ok(true)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(message) => {
            eprintln!("interfaces: error: {message}");
            ExitCode::FAILURE
        }
    }
}
