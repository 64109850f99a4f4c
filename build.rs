//! Generates the Rust side of every FMU interface from `modelDescription/*.xml` (the `dct-codegen`
//! crate): it checks each file against the FMI 2.0 rules the code relies on, refuses to build
//! when the XML's `guid` is not the hash of its interface (printing the value to put there), and
//! writes `$OUT_DIR/generated.rs` (src/generated.rs includes it).
//!
//! With the `toy-model` feature (tests only) the XML of `tests/toy_model/` is read as well: a
//! fourth model that proves a model is its XML, its folder and one `export_models!` argument.

use std::path::{Path, PathBuf};

/// The `*.xml` files of `folder`, sorted.
fn model_descriptions(folder: &str) -> Vec<PathBuf> {
    println!("cargo:rerun-if-changed={folder}");
    let mut files: Vec<_> = std::fs::read_dir(folder)
        .unwrap_or_else(|e| panic!("{folder}/: {e}"))
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    files
}

fn main() {
    let mut files = model_descriptions("modelDescription");
    if std::env::var_os("CARGO_FEATURE_TOY_MODEL").is_some() {
        files.extend(model_descriptions("tests/toy_model"));
    }
    let interfaces: Vec<_> = files
        .iter()
        .map(|path| {
            println!("cargo:rerun-if-changed={}", path.display());
            dct_codegen::read(path, &path.to_string_lossy()).unwrap_or_else(|e| panic!("\n\n{e}\n"))
        })
        .collect();
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("generated.rs");
    std::fs::write(out, dct_codegen::rust::library(&interfaces)).unwrap();
}
