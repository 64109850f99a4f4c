//! One modelDescription read into [`Interface`], checked against the FMI 2.0 rules the code relies
//! on, and its GUID (a hash of the interface) compared with the XML's. Everything the code
//! generator and the documentation need is in the reading; nothing reads the XML a second time.

use std::collections::{BTreeMap, HashSet};

use serde::Serialize;

use crate::structure;
use crate::xml_tree::Element;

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
#[derive(Debug, Clone, Serialize)]
pub struct Var {
    /// Position in ModelVariables, from 1 (what ModelStructure's `index` refers to).
    pub index: usize,
    pub name: String,
    pub vr: u32,
    /// Real, Integer, Boolean or String (the C API type; an Enumeration is an Integer).
    pub var_type: &'static str,
    /// The type element as written: Real, Integer, Boolean, String or Enumeration.
    pub type_element: String,
    /// The enumeration type of an Enumeration variable.
    pub declared_type: Option<String>,
    pub causality: String,
    pub variability: String,
    pub initial: String,
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    pub unit: String,
    pub display_unit: String,
    pub description: String,
    pub enumeration_values: Vec<i32>,
}

/// One `Item` of an enumeration type.
#[derive(Debug, Clone, Serialize)]
pub struct Item {
    pub name: String,
    pub value: i32,
    pub description: String,
}

/// One enumeration `SimpleType`.
#[derive(Debug, Clone, Serialize)]
pub struct Enumeration {
    pub name: String,
    pub description: String,
    pub items: Vec<Item>,
}

/// A `DisplayUnit`: display = factor × value + offset.
#[derive(Debug, Clone, Serialize)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

/// A `Unit` of UnitDefinitions.
#[derive(Debug, Clone, Serialize)]
pub struct Unit {
    pub name: String,
    /// The `BaseUnit` exponents as written (`kg="1" m="2"`).
    pub base: Vec<(String, String)>,
    pub display_units: Vec<DisplayUnit>,
}

/// A log category and what it reports.
#[derive(Debug, Clone, Serialize)]
pub struct LogCategory {
    pub name: String,
    pub description: String,
}

/// The `DefaultExperiment` (the FMI defaults where an attribute is absent).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub tolerance: f64,
    pub step_size: f64,
}

/// One `Unknown` of ModelStructure.
#[derive(Debug, Clone, Serialize)]
pub struct Unknown {
    /// The variable's index (from 1).
    pub index: usize,
    /// The indices it depends on; None when the attribute is absent (it may depend on all).
    pub dependencies: Option<Vec<usize>>,
    /// `dependenciesKind`, one per dependency, when given.
    pub kinds: Option<Vec<String>>,
}

/// ModelStructure.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Structure {
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
}

/// A model description as read.
#[derive(Debug, Clone, Serialize)]
pub struct Interface {
    /// The XML's path as given to [`read`].
    pub file: String,
    pub model_name: String,
    pub model_identifier: String,
    pub guid: String,
    pub fmi_version: String,
    pub description: String,
    /// The other attributes of fmiModelDescription, in document order (author, version, …).
    pub attributes: Vec<(String, String)>,
    /// The attributes of CoSimulation, in document order (modelIdentifier and the flags).
    pub co_simulation: Vec<(String, String)>,
    pub default_experiment: Option<Experiment>,
    pub units: Vec<Unit>,
    /// By type name.
    pub enumerations: BTreeMap<String, Enumeration>,
    pub log_categories: Vec<LogCategory>,
    pub vars: Vec<Var>,
    pub structure: Structure,
}

impl Interface {
    /// A CoSimulation flag (`canGetAndSetFMUstate`); absent means false.
    pub fn flag(&self, key: &str) -> bool {
        self.capability(key) == Some("true")
    }

    /// A CoSimulation attribute as written.
    pub fn capability(&self, key: &str) -> Option<&str> {
        self.co_simulation.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The variables of one causality, in XML order.
    pub fn with_causality<'a>(&'a self, causality: &'a str) -> impl Iterator<Item = &'a Var> + 'a {
        self.vars.iter().filter(move |v| v.causality == causality)
    }
}

/// What is wrong with `file`.
pub type ReadResult<T> = Result<T, String>;

pub fn parse_f64(what: &str, text: &str) -> ReadResult<f64> {
    text.trim().parse::<f64>().map_err(|_| format!("{what}: '{text}' is not a number"))
}

/// Read and check `root`, the document of `file`; the message says what to fix.
pub fn read(file: &str, root: &Element) -> ReadResult<Interface> {
    read_checked(file, root).map_err(|message| format!("{file}: {message}"))
}

fn read_checked(file: &str, root: &Element) -> ReadResult<Interface> {
    if root.name != "fmiModelDescription" {
        return Err("root element must be fmiModelDescription".into());
    }
    if root.attr("fmiVersion") != Some("2.0") {
        return Err("fmiVersion must be \"2.0\"".into());
    }
    let co_simulation = root.child("CoSimulation").ok_or("no <CoSimulation> element")?;
    let model_identifier = co_simulation.attr("modelIdentifier").ok_or("CoSimulation has no modelIdentifier")?;
    if std::path::Path::new(file).file_name().and_then(|n| n.to_str()) != Some(&format!("{model_identifier}.xml")) {
        return Err(format!("modelIdentifier '{model_identifier}' must be the file's stem"));
    }
    for (flag, required) in REQUIRED_FLAGS {
        let value = co_simulation.attr(flag).unwrap_or("");
        if value != *required {
            return Err(format!(
                "CoSimulation {flag}=\"{value}\": the FMI layer implements only {flag}=\"{required}\" (say it explicitly)"
            ));
        }
    }
    let enumerations = read_enumerations(root)?;
    let units = read_units(root)?;
    let unit_names: HashSet<&str> = units.iter().map(|u| u.name.as_str()).collect();
    let model_variables = root.child("ModelVariables").ok_or("no <ModelVariables>")?;
    let vars = model_variables
        .children_named("ScalarVariable")
        .enumerate()
        .map(|(i, sv)| read_variable(i + 1, sv, &enumerations, &unit_names))
        .collect::<ReadResult<Vec<Var>>>()?;
    check_unique(&vars)?;
    let structure = structure::read(root, &vars)?;
    let log_categories = read_log_categories(root)?;
    let guid = crate::guid::of(model_identifier, root, &enumerations, &vars);
    match root.attr("guid") {
        Some(g) if g == guid => {}
        Some(g) => {
            return Err(format!(
                "guid is {g} but the interface hashes to {guid}.\nThe interface changed: set guid=\"{guid}\" in the XML (importers key FMU state and caches on it)."
            ))
        }
        None => return Err(format!("no guid attribute; set guid=\"{guid}\"")),
    }
    const OWN: [&str; 5] = ["fmiVersion", "modelName", "guid", "description", "xmlns:xsi"];
    Ok(Interface {
        file: file.to_owned(),
        model_name: root.attr("modelName").unwrap_or(model_identifier).to_owned(),
        model_identifier: model_identifier.to_owned(),
        guid,
        fmi_version: "2.0".into(),
        description: root.attr("description").unwrap_or("").to_owned(),
        attributes: root.attributes.iter().filter(|(k, _)| !OWN.contains(&k.as_str())).cloned().collect(),
        co_simulation: co_simulation.attributes.clone(),
        default_experiment: read_experiment(root)?,
        units,
        enumerations,
        log_categories,
        vars,
        structure,
    })
}

fn read_experiment(root: &Element) -> ReadResult<Option<Experiment>> {
    let Some(experiment) = root.child("DefaultExperiment") else { return Ok(None) };
    let value = |key: &str, default: f64| -> ReadResult<f64> {
        experiment.attr(key).map_or(Ok(default), |v| parse_f64(&format!("DefaultExperiment {key}"), v))
    };
    Ok(Some(Experiment {
        start_time: value("startTime", 0.0)?,
        stop_time: value("stopTime", 1.0)?,
        tolerance: value("tolerance", 1e-6)?,
        step_size: value("stepSize", 1e-3)?,
    }))
}

fn read_enumerations(root: &Element) -> ReadResult<BTreeMap<String, Enumeration>> {
    let mut enumerations = BTreeMap::new();
    let Some(types) = root.child("TypeDefinitions") else { return Ok(enumerations) };
    for simple in types.children_named("SimpleType") {
        let name = simple.attr("name").ok_or("SimpleType without name")?.to_owned();
        let Some(enumeration) = simple.child("Enumeration") else {
            return Err(format!("SimpleType {name}: only enumeration types are supported"));
        };
        let items = enumeration
            .children_named("Item")
            .map(|item| {
                let item_name = item.attr("name").ok_or("Item without name")?.to_owned();
                let value = item
                    .attr("value")
                    .and_then(|v| v.parse::<i32>().ok())
                    .ok_or_else(|| format!("Item {item_name} needs an integer value"))?;
                Ok(Item { name: item_name, value, description: item.attr("description").unwrap_or("").to_owned() })
            })
            .collect::<ReadResult<Vec<Item>>>()?;
        if items.is_empty() {
            return Err(format!("enumeration {name} needs at least one Item"));
        }
        let description = simple.attr("description").unwrap_or("").to_owned();
        enumerations.insert(name.clone(), Enumeration { name, description, items });
    }
    Ok(enumerations)
}

fn read_units(root: &Element) -> ReadResult<Vec<Unit>> {
    let Some(definitions) = root.child("UnitDefinitions") else { return Ok(Vec::new()) };
    definitions
        .children_named("Unit")
        .map(|unit| {
            let name = unit.attr("name").ok_or("Unit without name")?.to_owned();
            let display_units = unit
                .children_named("DisplayUnit")
                .map(|d| {
                    let at = format!("unit {name}: DisplayUnit");
                    Ok(DisplayUnit {
                        name: d.attr("name").ok_or_else(|| format!("{at} without name"))?.to_owned(),
                        factor: d.attr("factor").map_or(Ok(1.0), |f| parse_f64(&format!("{at} factor"), f))?,
                        offset: d.attr("offset").map_or(Ok(0.0), |f| parse_f64(&format!("{at} offset"), f))?,
                    })
                })
                .collect::<ReadResult<Vec<DisplayUnit>>>()?;
            let base = unit.child("BaseUnit").map(|b| b.attributes.clone()).unwrap_or_default();
            Ok(Unit { name, base, display_units })
        })
        .collect()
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

/// The C API type and the declared enumeration type of a type element.
fn var_type(type_element: &Element) -> ReadResult<(&'static str, Option<String>)> {
    Ok(match type_element.name.as_str() {
        "Real" => ("Real", None),
        "Integer" => ("Integer", None),
        "Boolean" => ("Boolean", None),
        "String" => ("String", None),
        "Enumeration" => {
            let declared = type_element.attr("declaredType").ok_or("Enumeration needs declaredType")?;
            ("Integer", Some(declared.to_owned()))
        }
        other => return Err(format!("unknown type element <{other}>")),
    })
}

fn read_variable(
    index: usize,
    sv: &Element,
    enumerations: &BTreeMap<String, Enumeration>,
    units: &HashSet<&str>,
) -> ReadResult<Var> {
    let name = sv.attr("name").ok_or("ScalarVariable without name")?.to_owned();
    read_variable_named(index, &name, sv, enumerations, units).map_err(|e| format!("variable {name}: {e}"))
}

fn read_variable_named(
    index: usize,
    name: &str,
    sv: &Element,
    enumerations: &BTreeMap<String, Enumeration>,
    units: &HashSet<&str>,
) -> ReadResult<Var> {
    let vr = sv
        .attr("valueReference")
        .and_then(|v| v.parse::<u32>().ok())
        .ok_or("valueReference must be an unsigned integer")?;
    let causality = sv.attr("causality").unwrap_or("local").to_owned();
    let variability = sv.attr("variability").unwrap_or("continuous").to_owned();
    let initial = sv.attr("initial").unwrap_or(default_initial(&causality, &variability)).to_owned();
    let type_element = sv.children.first().ok_or("no type element")?;
    let (var_type, declared_type) = var_type(type_element)?;
    if var_type == "Real" && variability == "discrete" || var_type != "Real" && variability == "continuous" {
        return Err("only Real variables are continuous (FMI 2.0 §2.2.7)".into());
    }
    let start = type_element.attr("start").map(str::to_owned);
    let needs_start = initial == "exact" || initial == "approx" || causality == "input";
    if needs_start && start.is_none() {
        return Err("needs a start value (causality/initial require it)".into());
    }
    if initial == "calculated" && start.is_some() {
        return Err("initial=calculated must not have a start value".into());
    }
    let unit = type_element.attr("unit").unwrap_or("").to_owned();
    if !unit.is_empty() && !units.contains(unit.as_str()) {
        return Err(format!("unit '{unit}' is not in UnitDefinitions"));
    }
    if var_type == "Real" && unit.is_empty() {
        return Err("every Real carries a unit (use \"1\" for dimensionless)".into());
    }
    let mut var = Var {
        index,
        min: type_element.attr("min").map(str::to_owned),
        max: type_element.attr("max").map(str::to_owned),
        name: name.to_owned(),
        vr,
        var_type,
        type_element: type_element.name.clone(),
        declared_type,
        causality,
        variability,
        initial,
        start,
        unit,
        display_unit: type_element.attr("displayUnit").unwrap_or("").to_owned(),
        description: sv.attr("description").unwrap_or("").to_owned(),
        enumeration_values: Vec::new(),
    };
    if let Some(declared) = var.declared_type.clone() {
        let enumeration = enumerations.get(&declared).ok_or_else(|| format!("unknown type {declared}"))?;
        var.enumeration_values = enumeration.items.iter().map(|item| item.value).collect();
    }
    check_bounds_and_start(&mut var)?;
    Ok(var)
}

/// An Enumeration's bounds default to its items' range; min ≤ start ≤ max; a start of the
/// variable's type.
fn check_bounds_and_start(v: &mut Var) -> ReadResult<()> {
    if !v.enumeration_values.is_empty() {
        v.min.get_or_insert_with(|| v.enumeration_values.iter().min().unwrap().to_string());
        v.max.get_or_insert_with(|| v.enumeration_values.iter().max().unwrap().to_string());
        if let Some(s) = &v.start {
            let value = s.parse::<i32>().map_err(|_| "start is not an integer")?;
            if !v.enumeration_values.contains(&value) {
                return Err("start is not an item of its enumeration".into());
            }
        }
    }
    let min = v.min.as_ref().map(|lo| parse_f64("min", lo)).transpose()?;
    let max = v.max.as_ref().map(|hi| parse_f64("max", hi)).transpose()?;
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err("min > max".into());
        }
    }
    let Some(s) = &v.start else { return Ok(()) };
    match v.var_type {
        "Real" | "Integer" => {
            let value = parse_f64("start", s)?;
            if v.var_type == "Integer" && s.trim().parse::<i32>().is_err() {
                return Err("start is not an integer".into());
            }
            if min.is_some_and(|lo| value < lo) || max.is_some_and(|hi| value > hi) {
                return Err("start outside [min, max]".into());
            }
        }
        "Boolean" if !matches!(s.as_str(), "true" | "false" | "1" | "0") => {
            return Err("Boolean start must be true or false".into())
        }
        _ => {}
    }
    Ok(())
}

fn check_unique(vars: &[Var]) -> ReadResult<()> {
    let mut names = HashSet::new();
    let mut references = HashSet::new();
    for v in vars {
        if !names.insert(v.name.as_str()) {
            return Err(format!("variable name {} is used twice", v.name));
        }
        if !references.insert((v.var_type, v.vr)) {
            return Err(format!("{} valueReference {} is used twice", v.var_type, v.vr));
        }
    }
    Ok(())
}

fn read_log_categories(root: &Element) -> ReadResult<Vec<LogCategory>> {
    let categories: Vec<LogCategory> = root
        .child("LogCategories")
        .map(|c| {
            c.children_named("Category")
                .filter_map(|c| {
                    let description = c.attr("description").unwrap_or("").to_owned();
                    c.attr("name").map(|name| LogCategory { name: name.to_owned(), description })
                })
                .collect()
        })
        .unwrap_or_default();
    for required in REQUIRED_LOG_CATEGORIES {
        if !categories.iter().any(|c| c.name == *required) {
            return Err(format!("LogCategories must declare {required} (the FMI layer uses it)"));
        }
    }
    Ok(categories)
}
