//! A system as an SSP archive publishes it (`SystemStructure.ssd` and its parameter sets): the
//! instances, the connections and the parameter sets, read for docs/INTERFACES.md from the
//! `.ssp` files users import (written by `python -m dct.ssp` from python/dct/system/).

use std::io::Read as _;
use std::path::Path;

use dct_codegen::xml_tree::{self, Element};
use serde::Serialize;

/// One component of the system.
#[derive(Debug, Clone, Serialize)]
pub struct Component {
    pub name: String,
    /// The model identifier of its FMU (`resources/<Model>.fmu`).
    pub model: String,
}

/// One connection, `from` → `to`, as `instance.variable`.
#[derive(Debug, Clone, Serialize)]
pub struct Connection {
    pub from: String,
    pub to: String,
}

/// An SSP system.
#[derive(Debug, Clone, Serialize)]
pub struct System {
    /// The archive's file name (`DualClutchTransmission.ssp`).
    pub file: String,
    pub name: String,
    pub description: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// The parameter sets in the archive (`resources/<case>.ssv`), sorted; the first is the one
    /// the system binds by default.
    pub parameter_sets: Vec<String>,
    pub default_parameter_set: Option<String>,
}

impl System {
    /// The inputs of its components that no connection drives (`instance.variable`, in
    /// component order): their start values or the parameter sets apply.
    pub fn unconnected_inputs(&self, models: &[dct_codegen::Interface]) -> Vec<String> {
        let mut out = Vec::new();
        for component in &self.components {
            let Some(model) = models.iter().find(|m| m.model_identifier == component.model) else { continue };
            for input in model.with_causality("input") {
                let name = format!("{}.{}", component.name, input.name);
                if !self.connections.iter().any(|c| c.to == name) {
                    out.push(name);
                }
            }
        }
        out
    }
}

/// The element's name without its namespace prefix (`ssd:Component` → `Component`).
fn local(element: &Element) -> &str {
    element.name.rsplit(':').next().unwrap_or(&element.name)
}

fn children<'a>(element: &'a Element, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
    element.children.iter().filter(move |c| local(c) == name)
}

fn child<'a>(element: &'a Element, name: &str) -> Option<&'a Element> {
    element.children.iter().find(|c| local(c) == name)
}

/// The system of the SSP archive at `path`.
pub fn read(path: &Path) -> Result<System, String> {
    let at = |e: String| format!("{}: {e}", path.display());
    let bytes = std::fs::read(path).map_err(|e| at(e.to_string()))?;
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| at(e.to_string()))?;
    let mut ssd = String::new();
    archive
        .by_name("SystemStructure.ssd")
        .map_err(|e| at(format!("SystemStructure.ssd: {e}")))?
        .read_to_string(&mut ssd)
        .map_err(|e| at(e.to_string()))?;
    let mut parameter_sets: Vec<String> = archive
        .file_names()
        .filter_map(Result::ok)
        .filter(|n| n.starts_with("resources/") && n.ends_with(".ssv"))
        .map(|n| n.into_owned())
        .collect();
    parameter_sets.sort();
    let root = xml_tree::parse(&ssd).map_err(at)?;
    let system = child(&root, "System").ok_or_else(|| at("no System".into()))?;
    let components = child(system, "Elements")
        .into_iter()
        .flat_map(|e| children(e, "Component"))
        .map(|c| Component {
            name: c.attr("name").unwrap_or("").to_owned(),
            model: c.attr("source").unwrap_or("").trim_start_matches("resources/").trim_end_matches(".fmu").to_owned(),
        })
        .collect();
    let end = |c: &Element, side: &str| {
        format!(
            "{}.{}",
            c.attr(&format!("{side}Element")).unwrap_or(""),
            c.attr(&format!("{side}Connector")).unwrap_or("")
        )
    };
    let connections = child(system, "Connections")
        .into_iter()
        .flat_map(|e| children(e, "Connection"))
        .map(|c| Connection { from: end(c, "start"), to: end(c, "end") })
        .collect();
    let default_parameter_set = child(system, "ParameterBindings")
        .and_then(|b| children(b, "ParameterBinding").next())
        .and_then(|b| b.attr("source"))
        .map(str::to_owned);
    Ok(System {
        file: path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        name: system.attr("name").unwrap_or("").to_owned(),
        description: system.attr("description").unwrap_or("").to_owned(),
        components,
        connections,
        parameter_sets,
        default_parameter_set,
    })
}
