//! The GUID of a model: a hash of everything an importer depends on (names, value references,
//! types, causality, variability, initial, start, bounds, units, enumerations, capability
//! flags, ModelStructure), nothing that is only prose. It changes whenever the interface does.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use crate::interface::{Enumeration, Var};
use crate::xml_tree::Element;

/// The GUID of the model `model_identifier` whose document is `root`.
pub fn of(
    model_identifier: &str,
    root: &Element,
    enumerations: &BTreeMap<String, Enumeration>,
    vars: &[Var],
) -> String {
    let mut interface = String::new();
    writeln!(interface, "fmi 2.0 cs {model_identifier}").unwrap();
    for (key, value) in &root.child("CoSimulation").unwrap().attributes {
        writeln!(interface, "cs {key}={value}").unwrap();
    }
    for (name, enumeration) in enumerations {
        let items: Vec<(&String, i32)> = enumeration.items.iter().map(|item| (&item.name, item.value)).collect();
        writeln!(interface, "enum {name} {items:?}").unwrap();
    }
    for v in vars {
        writeln!(
            interface,
            "var {}|{}|{}|{:?}|{}|{}|{}|{:?}|{:?}|{:?}|{}",
            v.name,
            v.vr,
            v.var_type,
            v.declared_type,
            v.causality,
            v.variability,
            v.initial,
            v.start,
            v.min,
            v.max,
            v.unit
        )
        .unwrap();
    }
    for section in &root.child("ModelStructure").unwrap().children {
        for unknown in &section.children {
            writeln!(interface, "{} {:?} {:?}", section.name, unknown.attr("index"), unknown.attr("dependencies"))
                .unwrap();
        }
    }
    let digest = Sha256::digest(interface.as_bytes());
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}
