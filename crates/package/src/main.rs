//! Packages one FMI 2.0 Co-Simulation FMU per `modelDescription/<modelIdentifier>.xml`.
//!
//!     cargo run --release --bin package [-- [--out DIR] [--binaries BIN] [MODEL ...]]
//!
//! Every FMU gets the same cdylib (which selects the model by GUID at fmi2Instantiate), the XML
//! verbatim, the files under `resources/<modelIdentifier>/`, a documentation page rendered from
//! the XML and the model's section of docs/MODEL.md, and reference results. The archive is
//! deterministic: the same sources give a byte-identical FMU.

use std::path::PathBuf;
use std::process::ExitCode;

use dct_package::documentation::{ModelDocument, Renderer};
use dct_package::library::{find_library, library_source_tree};
use dct_package::platforms::{native_platform, read_binaries, Binary};
use dct_package::{fmu, models, repo};

const USAGE: &str = "\
usage: cargo run --release --bin package [-- [--out DIR] [--binaries BIN] [MODEL ...]]

Builds <DIR>/<modelIdentifier>.fmu (DIR defaults to fmus/ in the repository) for every
modelDescription/*.xml, or only for the models named. With --binaries, every FMU ships
BIN/<platform>/dct_fmu.<so|dll|dylib> for each platform folder in BIN (what scripts/binaries
builds: linux64, aarch64-linux, win64, darwin64); without it, the native release cdylib only.";

struct Options {
    out: PathBuf,
    binaries: Option<PathBuf>,
    models: Vec<String>,
}

fn parse_args() -> Result<Options, String> {
    let mut out = repo().join("fmus");
    let mut binaries = None;
    let mut models = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            "--out" | "-o" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            _ if arg.starts_with("--out=") => out = PathBuf::from(&arg["--out=".len()..]),
            "--binaries" => binaries = Some(PathBuf::from(args.next().ok_or("--binaries needs a directory")?)),
            _ if arg.starts_with("--binaries=") => binaries = Some(PathBuf::from(&arg["--binaries=".len()..])),
            _ if arg.starts_with('-') => return Err(format!("unknown option {arg}\n\n{USAGE}")),
            _ => models.push(arg),
        }
    }
    Ok(Options { out, binaries, models })
}

fn run() -> Result<(), String> {
    let options = parse_args()?;
    let binaries = match &options.binaries {
        // Built by scripts/binaries: checked against the source tree (no build here).
        Some(dir) => read_binaries(dir, &library_source_tree())?,
        None => {
            let library = find_library()?;
            let bytes = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
            vec![Binary { platform: native_platform()?, bytes }]
        }
    };
    let models = models::read(&options.models)?;
    if models.is_empty() {
        return Err("no modelDescription/*.xml found".into());
    }
    let renderer = Renderer::new();
    let text = models::model_document()?;
    let model_document = ModelDocument { text: &text };
    for model in &models {
        let line = fmu::package(model, &binaries, &renderer, &model_document, &options.out)
            .map_err(|e| format!("{}: {e}", model.identifier()))?;
        println!("{line}");
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("package: error: {message}");
            ExitCode::FAILURE
        }
    }
}
