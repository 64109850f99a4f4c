//! The packager of dct-fmu: one FMI 2.0 Co-Simulation FMU per `modelDescription/<Model>.xml` the
//! library was built with, and docs/INTERFACES.md.
//!
//! * [`models`]: the model descriptions, read by the code generator's reader (`dct-codegen`);
//! * [`fmu`]: one FMU: the XML verbatim, a binary per platform ([`platforms`], [`library`]),
//!   `resources/<Model>/`, the documentation page and the reference results ([`reference`]), as
//!   a deterministic archive ([`archive`]);
//! * [`documentation`]: the page and docs/INTERFACES.md, from templates (minijinja).
//!
//! Two binaries: `package` (src/main.rs) and `interfaces` (src/bin/interfaces.rs).

pub mod archive;
pub mod documentation;
pub mod fmu;
pub mod library;
pub mod models;
pub mod platforms;
pub mod reference;

use std::path::Path;

/// The repository (the workspace root) this crate was built from.
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().and_then(Path::parent).expect("crates/package is two levels down")
}
