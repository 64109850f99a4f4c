//! One modelDescription read into what the generator needs, checked against the FMI 2.0 rules the
//! code relies on, and its GUID (a hash of the interface) compared with the XML's.

use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use super::structure;
use super::xml_tree::Element;

/// Log categories the generic FMI layer emits; every modelDescription must declare them.
const REQUIRED_LOG_CATEGORIES: &[&str] =
    &["logStatusError", "logStatusWarning", "logStatusDiscard", "logEvents", "logCalls"];

/// Capability flags the generic FMI layer does not implement must say so: the flag is the
/// importer's promise, and the layer answers these calls with fmi2Error.
const REQUIRED_FLAGS: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canInterpolateInputs", "false"),
    ("maxOutputDerivativeOrder", "0"),
    ("canRunAsynchronuously", "false"),
    ("canNotUseMemoryManagementFunctions", "true"),
    ("providesDirectionalDerivative", "false"),
];

/// One `ScalarVariable`, attributes as written (defaults of FMI 2.0 filled in).
pub struct Var {
    pub name: String,
    pub vr: u32,
    /// Real, Integer, Boolean or String (the C API type; an Enumeration is an Integer).
    pub var_type: &'static str,
    /// The enumeration type of an Enumeration variable.
    pub declared_type: Option<String>,
    pub causality: String,
    pub variability: String,
    pub initial: String,
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    pub unit: String,
    pub description: String,
    pub enumeration_values: Vec<i32>,
}

/// One `Item` of an enumeration type.
pub struct Item {
    pub name: String,
    pub value: i32,
    pub description: String,
}

/// One enumeration `SimpleType`.
pub struct Enumeration {
    pub description: String,
    pub items: Vec<Item>,
}

/// What the generator needs of one model.
pub struct Interface {
    pub model_identifier: String,
    pub guid: String,
    pub vars: Vec<Var>,
    /// By type name.
    pub enumerations: BTreeMap<String, Enumeration>,
}

/// Stop the build with a message on `file` (the XML's path from the crate root).
pub fn fail(file: &str, message: impl AsRef<str>) -> ! {
    panic!("\n\n{file}: {}\n", message.as_ref());
}

pub fn parse_f64(file: &str, what: &str, text: &str) -> f64 {
    text.trim().parse::<f64>().unwrap_or_else(|_| fail(file, format!("{what}: '{text}' is not a number")))
}

/// Read and check `root`, the document of `file`.
pub fn read(file: &str, root: &Element) -> Interface {
    if root.name != "fmiModelDescription" {
        fail(file, "root element must be fmiModelDescription");
    }
    if root.attr("fmiVersion") != Some("2.0") {
        fail(file, "fmiVersion must be \"2.0\"");
    }
    let co_simulation = root.child("CoSimulation").unwrap_or_else(|| fail(file, "no <CoSimulation> element"));
    let model_identifier = co_simulation
        .attr("modelIdentifier")
        .unwrap_or_else(|| fail(file, "CoSimulation has no modelIdentifier"))
        .to_owned();
    if std::path::Path::new(file).file_name().and_then(|n| n.to_str()) != Some(&format!("{model_identifier}.xml")) {
        fail(file, format!("modelIdentifier '{model_identifier}' must be the file's stem"));
    }
    for (flag, required) in REQUIRED_FLAGS {
        let value = co_simulation.attr(flag).unwrap_or("");
        if value != *required {
            fail(file, format!("CoSimulation {flag}=\"{value}\": the FMI layer implements only {flag}=\"{required}\" (say it explicitly)"));
        }
    }
    let enumerations = read_enumerations(file, root);
    let units = read_units(root);
    let model_variables = root.child("ModelVariables").unwrap_or_else(|| fail(file, "no <ModelVariables>"));
    let vars: Vec<Var> = model_variables
        .children_named("ScalarVariable")
        .map(|sv| read_variable(file, sv, &enumerations, &units))
        .collect();
    check_unique(file, &vars);
    structure::check(file, root, &vars);
    check_log_categories(file, root);
    let guid = interface_guid(&model_identifier, root, &enumerations, &vars);
    match root.attr("guid") {
        Some(g) if g == guid => {}
        Some(g) => fail(
            file,
            format!("guid is {g} but the interface hashes to {guid}.\nThe interface changed: set guid=\"{guid}\" in the XML (importers key FMU state and caches on it)."),
        ),
        None => fail(file, format!("no guid attribute; set guid=\"{guid}\"")),
    }
    Interface { model_identifier, guid, vars, enumerations }
}

fn read_enumerations(file: &str, root: &Element) -> BTreeMap<String, Enumeration> {
    let mut enumerations = BTreeMap::new();
    let Some(types) = root.child("TypeDefinitions") else { return enumerations };
    for simple in types.children_named("SimpleType") {
        let Some(enumeration) = simple.child("Enumeration") else { continue };
        let items: Vec<Item> = enumeration
            .children_named("Item")
            .map(|item| {
                let name = item.attr("name").unwrap_or_else(|| fail(file, "Item without name")).to_owned();
                let value = item
                    .attr("value")
                    .and_then(|v| v.parse::<i32>().ok())
                    .unwrap_or_else(|| fail(file, format!("Item {name} needs an integer value")));
                Item { name, value, description: item.attr("description").unwrap_or("").to_owned() }
            })
            .collect();
        if items.is_empty() {
            fail(file, "an Enumeration needs at least one Item");
        }
        let description = simple.attr("description").unwrap_or("").to_owned();
        enumerations.insert(simple.attr("name").unwrap_or_default().to_owned(), Enumeration { description, items });
    }
    enumerations
}

fn read_units(root: &Element) -> HashSet<String> {
    root.child("UnitDefinitions")
        .map(|u| u.children_named("Unit").map(|unit| unit.attr("name").unwrap_or_default().to_owned()).collect())
        .unwrap_or_default()
}

fn default_initial(causality: &str, variability: &str) -> &'static str {
    // FMI 2.0 §2.2.7, table of allowed/default combinations.
    match (causality, variability) {
        (_, "constant") => "exact",
        ("parameter", _) => "exact",
        ("calculatedParameter", _) => "calculated",
        ("input", _) => "none",
        ("independent", _) => "none",
        _ => "calculated",
    }
}

fn read_variable(
    file: &str,
    sv: &Element,
    enumerations: &BTreeMap<String, Enumeration>,
    units: &HashSet<String>,
) -> Var {
    let name = sv.attr("name").unwrap_or_else(|| fail(file, "ScalarVariable without name")).to_owned();
    let at = |what: &str| format!("variable {name}: {what}");
    let vr = sv
        .attr("valueReference")
        .and_then(|v| v.parse::<u32>().ok())
        .unwrap_or_else(|| fail(file, at("valueReference must be an unsigned integer")));
    let causality = sv.attr("causality").unwrap_or("local").to_owned();
    let variability = sv.attr("variability").unwrap_or("continuous").to_owned();
    let initial = sv.attr("initial").unwrap_or(default_initial(&causality, &variability)).to_owned();
    let type_element = sv.children.first().unwrap_or_else(|| fail(file, at("no type element")));
    let (var_type, declared_type) = match type_element.name.as_str() {
        "Real" => ("Real", None),
        "Integer" => ("Integer", None),
        "Boolean" => ("Boolean", None),
        "String" => ("String", None),
        "Enumeration" => {
            let declared = type_element.attr("declaredType");
            ("Integer", Some(declared.unwrap_or_else(|| fail(file, at("Enumeration needs declaredType"))).to_owned()))
        }
        other => fail(file, at(&format!("unknown type element <{other}>"))),
    };
    if var_type == "Real" && variability == "discrete" || var_type != "Real" && variability == "continuous" {
        fail(file, at("only Real variables are continuous (FMI 2.0 §2.2.7)"));
    }
    let start = type_element.attr("start").map(str::to_owned);
    let needs_start = initial == "exact" || initial == "approx" || causality == "input";
    if needs_start && start.is_none() {
        fail(file, at("needs a start value (causality/initial require it)"));
    }
    if initial == "calculated" && start.is_some() {
        fail(file, at("initial=calculated must not have a start value"));
    }
    let unit = type_element.attr("unit").unwrap_or("").to_owned();
    if !unit.is_empty() && !units.contains(&unit) {
        fail(file, at(&format!("unit '{unit}' is not in UnitDefinitions")));
    }
    if var_type == "Real" && unit.is_empty() {
        fail(file, at("every Real carries a unit (use \"1\" for dimensionless)"));
    }
    let mut var = Var {
        min: type_element.attr("min").map(str::to_owned),
        max: type_element.attr("max").map(str::to_owned),
        name: name.clone(),
        vr,
        var_type,
        declared_type,
        causality,
        variability,
        initial,
        start,
        unit,
        description: sv.attr("description").unwrap_or("").to_owned(),
        enumeration_values: Vec::new(),
    };
    if let Some(declared) = var.declared_type.clone() {
        let enumeration =
            enumerations.get(&declared).unwrap_or_else(|| fail(file, at(&format!("unknown type {declared}"))));
        var.enumeration_values = enumeration.items.iter().map(|item| item.value).collect();
    }
    check_bounds_and_start(file, &at(""), &mut var);
    var
}

/// An Enumeration's bounds default to its items' range; min ≤ start ≤ max; a start of the
/// variable's type (`at` names the variable in messages).
fn check_bounds_and_start(file: &str, at: &str, v: &mut Var) {
    let at = |what: &str| format!("{at}{what}");
    if !v.enumeration_values.is_empty() {
        v.min.get_or_insert_with(|| v.enumeration_values.iter().min().unwrap().to_string());
        v.max.get_or_insert_with(|| v.enumeration_values.iter().max().unwrap().to_string());
        if let Some(s) = &v.start {
            let value = s.parse::<i32>().unwrap_or_else(|_| fail(file, at("start is not an integer")));
            if !v.enumeration_values.contains(&value) {
                fail(file, at("start is not an item of its enumeration"));
            }
        }
    }
    let min = v.min.as_ref().map(|lo| parse_f64(file, &at("min"), lo));
    let max = v.max.as_ref().map(|hi| parse_f64(file, &at("max"), hi));
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            fail(file, at("min > max"));
        }
    }
    let Some(s) = &v.start else { return };
    match v.var_type {
        "Real" | "Integer" => {
            let value = parse_f64(file, &at("start"), s);
            if v.var_type == "Integer" && s.trim().parse::<i32>().is_err() {
                fail(file, at("start is not an integer"));
            }
            if min.is_some_and(|lo| value < lo) || max.is_some_and(|hi| value > hi) {
                fail(file, at("start outside [min, max]"));
            }
        }
        "Boolean" if !matches!(s.as_str(), "true" | "false" | "1" | "0") => {
            fail(file, at("Boolean start must be true or false"))
        }
        _ => {}
    }
}

fn check_unique(file: &str, vars: &[Var]) {
    let mut names = HashSet::new();
    let mut references = HashSet::new();
    for v in vars {
        if !names.insert(v.name.as_str()) {
            fail(file, format!("variable name {} is used twice", v.name));
        }
        if !references.insert((v.var_type, v.vr)) {
            fail(file, format!("{} valueReference {} is used twice", v.var_type, v.vr));
        }
    }
}

pub fn log_categories(root: &Element) -> Vec<&str> {
    root.child("LogCategories")
        .map(|c| c.children_named("Category").filter_map(|c| c.attr("name")).collect())
        .unwrap_or_default()
}

fn check_log_categories(file: &str, root: &Element) {
    let categories = log_categories(root);
    for required in REQUIRED_LOG_CATEGORIES {
        if !categories.contains(required) {
            fail(file, format!("LogCategories must declare {required} (the FMI layer uses it)"));
        }
    }
}

/// The GUID: a hash of everything an importer depends on, nothing that is only prose.
fn interface_guid(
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
