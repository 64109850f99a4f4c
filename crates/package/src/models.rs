//! The model descriptions the library was built with (`dct_fmu::generated::SOURCES`), read and
//! checked by the code generator's reader: the packager and the documentation see exactly the
//! interface the code was generated from.

use dct_codegen::Interface;

use crate::repo;

/// One model description: the file's bytes (shipped verbatim) and what it says.
pub struct Model {
    pub interface: Interface,
    pub xml_bytes: Vec<u8>,
}

impl Model {
    pub fn identifier(&self) -> &str {
        &self.interface.model_identifier
    }
}

/// The models the library was built with that the project publishes (modelDescription/*.xml), or
/// those named in `filter` (which may name a test-only model such as the Toy of the `toy-model`
/// feature).
pub fn read(filter: &[String]) -> Result<Vec<Model>, String> {
    let mut models = Vec::new();
    for source in dct_fmu::generated::SOURCES {
        let path = repo().join(source);
        let xml_bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let interface = dct_codegen::read(&path, source)?;
        models.push(Model { interface, xml_bytes });
    }
    for wanted in filter {
        if !models.iter().any(|m| m.identifier() == wanted) {
            let known: Vec<_> = models.iter().map(Model::identifier).collect();
            return Err(format!("no model {wanted} (modelDescription/{wanted}.xml); models: {}", known.join(", ")));
        }
    }
    models.retain(|m| {
        if filter.is_empty() {
            m.interface.file.starts_with("modelDescription/")
        } else {
            filter.iter().any(|f| f == m.identifier())
        }
    });
    Ok(models)
}

/// The models the project publishes (modelDescription/*.xml; not a test-only model such as the
/// Toy of the `toy-model` feature): what docs/INTERFACES.md documents.
pub fn published() -> Result<Vec<Interface>, String> {
    Ok(read(&[])?.into_iter().map(|m| m.interface).collect())
}

/// docs/MODEL.md, whose sections the FMU pages carry.
pub fn model_document() -> Result<String, String> {
    let path = repo().join("docs/MODEL.md");
    std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))
}
