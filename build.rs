//! Generates the Rust side of every FMU interface from `modelDescription/*.xml`.
//!
//! The XML is the contract. For each file this script
//! * checks it against the FMI 2.0 rules the code relies on (unique names and value references,
//!   start values where the standard needs them, min ≤ start ≤ max, an exact ModelStructure:
//!   every output listed once in order with dependencies on inputs only, InitialUnknowns exactly
//!   the outputs and calculated parameters, the log categories the FMI layer uses);
//! * computes the GUID as a hash of the interface (names, value references, types, causality,
//!   variability, initial, start, bounds, units, enumerations, capability flags, ModelStructure)
//!   and refuses to build when the XML's `guid` differs, printing the value to put there;
//! * writes `$OUT_DIR/generated.rs`: per model a module with its `ModelDescription`, typed
//!   handles (`var::THROTTLE: RealVar`), value references (`vr::THROTTLE`) and enumeration items.

#[path = "src/xml_tree.rs"]
mod xml_tree;

use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

use sha2::{Digest, Sha256};
use xml_tree::Element;

/// Log categories the generic FMI layer emits; every modelDescription must declare them.
const REQUIRED_LOG_CATEGORIES: &[&str] =
    &["logStatusError", "logStatusWarning", "logStatusDiscard", "logEvents", "logCalls"];

struct Var {
    name: String,
    vr: u32,
    var_type: &'static str, // Real, Integer, Boolean, String (C API type)
    declared_type: Option<String>,
    causality: String,
    variability: String,
    initial: String,
    start: Option<String>,
    min: Option<String>,
    max: Option<String>,
    unit: String,
    description: String,
    enumeration_values: Vec<i32>,
}

fn fail(file: &str, message: impl AsRef<str>) -> ! {
    panic!("\n\nmodelDescription/{file}: {}\n", message.as_ref());
}

fn snake_case(identifier: &str) -> String {
    let mut out = String::new();
    for (i, ch) in identifier.chars().enumerate() {
        if ch.is_ascii_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.push(ch.to_ascii_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}

fn constant_name(name: &str) -> String {
    let mut out: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_uppercase() } else { '_' }).collect();
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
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

fn parse_f64(file: &str, what: &str, text: &str) -> f64 {
    text.trim().parse::<f64>().unwrap_or_else(|_| fail(file, format!("{what}: '{text}' is not a number")))
}

fn real_literal(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

fn read_model(file: &str, root: &Element) -> (String, Vec<Var>, String) {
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
    if format!("{model_identifier}.xml") != file {
        fail(file, format!("modelIdentifier '{model_identifier}' must be the file's stem"));
    }
    // Capability flags the generic FMI layer does not implement must say so: the flag is the
    // importer's promise, and the layer answers these calls with fmi2Error.
    for (flag, required) in [
        ("needsExecutionTool", "false"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("providesDirectionalDerivative", "false"),
    ] {
        let value = co_simulation.attr(flag).unwrap_or("");
        if value != required {
            fail(file, format!("CoSimulation {flag}=\"{value}\": the FMI layer implements only {flag}=\"{required}\" (say it explicitly)"));
        }
    }

    // Enumeration types: name -> item values.
    let mut enumerations: BTreeMap<String, Vec<(String, i32)>> = BTreeMap::new();
    if let Some(types) = root.child("TypeDefinitions") {
        for simple in types.children_named("SimpleType") {
            if let Some(enumeration) = simple.child("Enumeration") {
                let items = enumeration
                    .children_named("Item")
                    .map(|item| {
                        let name = item.attr("name").unwrap_or_else(|| fail(file, "Item without name")).to_owned();
                        let value = item
                            .attr("value")
                            .and_then(|v| v.parse::<i32>().ok())
                            .unwrap_or_else(|| fail(file, format!("Item {name} needs an integer value")));
                        (name, value)
                    })
                    .collect::<Vec<_>>();
                if items.is_empty() {
                    fail(file, "an Enumeration needs at least one Item");
                }
                enumerations.insert(simple.attr("name").unwrap_or_default().to_owned(), items);
            }
        }
    }
    let mut units: HashSet<String> = HashSet::new();
    if let Some(unit_definitions) = root.child("UnitDefinitions") {
        for unit in unit_definitions.children_named("Unit") {
            units.insert(unit.attr("name").unwrap_or_default().to_owned());
        }
    }

    let model_variables = root.child("ModelVariables").unwrap_or_else(|| fail(file, "no <ModelVariables>"));
    let mut vars = Vec::new();
    for sv in model_variables.children_named("ScalarVariable") {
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
            "Enumeration" => (
                "Integer",
                Some(
                    type_element
                        .attr("declaredType")
                        .unwrap_or_else(|| fail(file, at("Enumeration needs declaredType")))
                        .to_owned(),
                ),
            ),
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
        let mut enumeration_values = Vec::new();
        let (mut min, mut max) =
            (type_element.attr("min").map(str::to_owned), type_element.attr("max").map(str::to_owned));
        if let Some(declared) = &declared_type {
            let items =
                enumerations.get(declared).unwrap_or_else(|| fail(file, at(&format!("unknown type {declared}"))));
            enumeration_values = items.iter().map(|(_, v)| *v).collect();
            min.get_or_insert_with(|| enumeration_values.iter().min().unwrap().to_string());
            max.get_or_insert_with(|| enumeration_values.iter().max().unwrap().to_string());
            if let Some(s) = &start {
                let value = s.parse::<i32>().unwrap_or_else(|_| fail(file, at("start is not an integer")));
                if !enumeration_values.contains(&value) {
                    fail(file, at("start is not an item of its enumeration"));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (&min, &max) {
            if parse_f64(file, &at("min"), lo) > parse_f64(file, &at("max"), hi) {
                fail(file, at("min > max"));
            }
        }
        if let Some(s) = &start {
            match var_type {
                "Real" | "Integer" => {
                    let value = parse_f64(file, &at("start"), s);
                    if var_type == "Integer" && s.trim().parse::<i32>().is_err() {
                        fail(file, at("start is not an integer"));
                    }
                    if min.as_ref().is_some_and(|lo| value < parse_f64(file, &at("min"), lo))
                        || max.as_ref().is_some_and(|hi| value > parse_f64(file, &at("max"), hi))
                    {
                        fail(file, at("start outside [min, max]"));
                    }
                }
                "Boolean" if !matches!(s.as_str(), "true" | "false" | "1" | "0") => {
                    fail(file, at("Boolean start must be true or false"))
                }
                _ => {}
            }
        }
        vars.push(Var {
            name,
            vr,
            var_type,
            declared_type,
            causality,
            variability,
            initial,
            start,
            min,
            max,
            unit,
            description: sv.attr("description").unwrap_or("").to_owned(),
            enumeration_values,
        });
    }

    let mut names = HashSet::new();
    let mut references = HashSet::new();
    for v in &vars {
        if !names.insert(v.name.clone()) {
            fail(file, format!("variable name {} is used twice", v.name));
        }
        if !references.insert((v.var_type, v.vr)) {
            fail(file, format!("{} valueReference {} is used twice", v.var_type, v.vr));
        }
    }

    check_model_structure(file, root, &vars);

    let categories: Vec<&str> = root
        .child("LogCategories")
        .map(|c| c.children_named("Category").filter_map(|c| c.attr("name")).collect())
        .unwrap_or_default();
    for required in REQUIRED_LOG_CATEGORIES {
        if !categories.contains(required) {
            fail(file, format!("LogCategories must declare {required} (the FMI layer uses it)"));
        }
    }

    // The interface hash: everything an importer depends on, nothing that is only prose.
    let mut interface = String::new();
    writeln!(interface, "fmi 2.0 cs {model_identifier}").unwrap();
    for (key, value) in &co_simulation.attributes {
        writeln!(interface, "cs {key}={value}").unwrap();
    }
    for (name, items) in &enumerations {
        writeln!(interface, "enum {name} {items:?}").unwrap();
    }
    for v in &vars {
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
    let structure = root.child("ModelStructure").unwrap();
    for section in &structure.children {
        for unknown in &section.children {
            writeln!(interface, "{} {:?} {:?}", section.name, unknown.attr("index"), unknown.attr("dependencies"))
                .unwrap();
        }
    }
    let digest = Sha256::digest(interface.as_bytes());
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    let guid = format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32]);
    match root.attr("guid") {
        Some(g) if g == guid => {}
        Some(g) => fail(
            file,
            format!("guid is {g} but the interface hashes to {guid}.\nThe interface changed: set guid=\"{guid}\" in the XML (importers key FMU state and caches on it)."),
        ),
        None => fail(file, format!("no guid attribute; set guid=\"{guid}\"")),
    }
    (model_identifier, vars, guid)
}

fn check_model_structure(file: &str, root: &Element, vars: &[Var]) {
    let structure = root.child("ModelStructure").unwrap_or_else(|| fail(file, "no <ModelStructure>"));
    let index_of = |unknown: &Element, section: &str| -> usize {
        unknown
            .attr("index")
            .and_then(|i| i.parse::<usize>().ok())
            .filter(|i| (1..=vars.len()).contains(i))
            .unwrap_or_else(|| fail(file, format!("{section}: bad index {:?}", unknown.attr("index"))))
    };
    let outputs_expected: Vec<usize> = (1..=vars.len()).filter(|&i| vars[i - 1].causality == "output").collect();
    let outputs_listed: Vec<usize> = structure
        .child("Outputs")
        .map(|o| o.children_named("Unknown").map(|u| index_of(u, "Outputs")).collect())
        .unwrap_or_default();
    if outputs_listed != outputs_expected {
        fail(file, format!("ModelStructure/Outputs must list every output once, in order: expected indices {outputs_expected:?}, found {outputs_listed:?}"));
    }
    for unknown in structure.child("Outputs").into_iter().flat_map(|o| o.children_named("Unknown")) {
        let output = &vars[index_of(unknown, "Outputs") - 1].name;
        let Some(dependencies) = unknown.attr("dependencies") else {
            fail(file, format!("output {output}: give dependencies explicitly (\"\" for none)"));
        };
        let dependencies: Vec<&str> = dependencies.split_whitespace().collect();
        for d in &dependencies {
            let i = d.parse::<usize>().unwrap_or(0);
            if !(1..=vars.len()).contains(&i) || vars[i - 1].causality != "input" {
                fail(
                    file,
                    format!(
                        "output {output}: dependency {d} is not an input (co-simulation outputs depend on inputs only)"
                    ),
                );
            }
        }
        let kinds =
            unknown.attr("dependenciesKind").map(|k| k.split_whitespace().count()).unwrap_or(dependencies.len());
        if kinds != dependencies.len() {
            fail(file, format!("output {output}: dependenciesKind must have one entry per dependency"));
        }
    }
    let initial_expected: Vec<usize> = (1..=vars.len())
        .filter(|&i| {
            let v = &vars[i - 1];
            (v.causality == "output" && v.initial != "exact") || v.causality == "calculatedParameter"
        })
        .collect();
    let initial_listed: Vec<usize> = structure
        .child("InitialUnknowns")
        .map(|o| o.children_named("Unknown").map(|u| index_of(u, "InitialUnknowns")).collect())
        .unwrap_or_default();
    if initial_listed != initial_expected {
        fail(file, format!("ModelStructure/InitialUnknowns must be exactly the outputs (initial approx/calculated) and calculated parameters, in order: expected {initial_expected:?}, found {initial_listed:?}"));
    }
}

fn generate(model_identifier: &str, guid: &str, root: &Element, vars: &[Var]) -> String {
    let co_simulation = root.child("CoSimulation").unwrap();
    let flag = |key: &str| co_simulation.attr(key).map(|v| v == "true").unwrap_or(false);
    let experiment = root.child("DefaultExperiment");
    let experiment_value = |key: &str, default: f64| {
        experiment.and_then(|e| e.attr(key)).map(|v| parse_f64("DefaultExperiment", key, v)).unwrap_or(default)
    };
    let categories: Vec<String> = root
        .child("LogCategories")
        .map(|c| c.children_named("Category").filter_map(|c| c.attr("name")).map(|s| format!("{s:?}")).collect())
        .unwrap_or_default();

    let mut per_type_index: BTreeMap<&str, usize> = BTreeMap::new();
    let mut variables = String::new();
    let mut handles = String::new();
    let mut references = String::new();
    for v in vars {
        let index = per_type_index.entry(v.var_type).or_insert(0);
        let start = match (&v.start, v.var_type) {
            (None, _) => "Start::None".to_owned(),
            (Some(s), "Real") => format!("Start::Real({})", real_literal(s.trim().parse().unwrap())),
            (Some(s), "Integer") => format!("Start::Integer({})", s.trim()),
            (Some(s), "Boolean") => format!("Start::Boolean({})", s == "true" || s == "1"),
            (Some(s), _) => format!("Start::String({s:?})"),
        };
        let bound = |b: &Option<String>| match b {
            Some(x) => format!("Some({})", real_literal(x.trim().parse().unwrap())),
            None => "None".to_owned(),
        };
        let camel = |s: &str| {
            let mut c = s.to_owned();
            c[..1].make_ascii_uppercase();
            c
        };
        writeln!(
            variables,
            "    Variable {{ name: {:?}, value_reference: {}, var_type: VarType::{}, index: {}, causality: Causality::{}, variability: Variability::{}, initial: Initial::{}, start: {}, min: {}, max: {}, enumeration_values: &{:?}, unit: {:?}, description: {:?} }},",
            v.name,
            v.vr,
            v.var_type,
            index,
            camel(&v.causality),
            camel(&v.variability),
            if v.initial == "none" { "Exact".to_owned() } else { camel(&v.initial) },
            start,
            bound(&v.min),
            bound(&v.max),
            v.enumeration_values,
            v.unit,
            v.description
        )
        .unwrap();
        let handle_type = match v.var_type {
            "Real" => "RealVar",
            "Integer" => "IntegerVar",
            "Boolean" => "BooleanVar",
            _ => "StringVar",
        };
        writeln!(
            handles,
            "        /// {}\n        pub const {}: {handle_type} = {handle_type}({index});",
            v.description,
            constant_name(&v.name)
        )
        .unwrap();
        writeln!(references, "        pub const {}: u32 = {};", constant_name(&v.name), v.vr).unwrap();
        *index += 1;
    }
    let count = |t: &str| per_type_index.get(t).copied().unwrap_or(0);

    let mut enums = String::new();
    if let Some(types) = root.child("TypeDefinitions") {
        for simple in types.children_named("SimpleType") {
            if let Some(enumeration) = simple.child("Enumeration") {
                writeln!(enums, "        pub mod {} {{", snake_case(simple.attr("name").unwrap_or_default())).unwrap();
                for item in enumeration.children_named("Item") {
                    writeln!(
                        enums,
                        "            pub const {}: i32 = {};",
                        constant_name(item.attr("name").unwrap()),
                        item.attr("value").unwrap()
                    )
                    .unwrap();
                }
                writeln!(enums, "        }}").unwrap();
            }
        }
    }

    format!(
        r#"
/// Generated from modelDescription/{model_identifier}.xml.
pub mod {module} {{
    use crate::fmi2::description::*;

    pub const MODEL_IDENTIFIER: &str = {model_identifier:?};
    pub const GUID: &str = {guid:?};

    pub static VARIABLES: [Variable; {n}] = [
{variables}    ];

    pub static DESCRIPTION: ModelDescription = ModelDescription {{
        model_name: {model_name:?},
        model_identifier: MODEL_IDENTIFIER,
        guid: GUID,
        capabilities: Capabilities {{
            can_handle_variable_communication_step_size: {vcs},
            can_interpolate_inputs: {cii},
            max_output_derivative_order: {mod_},
            can_run_asynchronuously: {cra},
            can_be_instantiated_only_once_per_process: {once},
            can_not_use_memory_management_functions: {nomem},
            can_get_and_set_fmu_state: {gs},
            can_serialize_fmu_state: {ser},
            provides_directional_derivative: {dd},
        }},
        default_experiment: DefaultExperiment {{ start_time: {t0}, stop_time: {t1}, tolerance: {tol}, step_size: {h} }},
        log_categories: &[{categories}],
        variables: &VARIABLES,
        n_real: {n_real},
        n_integer: {n_integer},
        n_boolean: {n_boolean},
        n_string: {n_string},
    }};

    /// Typed handles into `Values`, one per variable.
    pub mod var {{
        use crate::fmi2::description::*;
{handles}    }}

    /// Value references, one per variable.
    pub mod vr {{
{references}    }}

    /// Enumeration items, one module per enumeration type.
    pub mod enums {{
{enums}    }}
}}
"#,
        module = snake_case(model_identifier),
        n = vars.len(),
        model_name = root.attr("modelName").unwrap_or(model_identifier),
        vcs = flag("canHandleVariableCommunicationStepSize"),
        cii = flag("canInterpolateInputs"),
        mod_ = co_simulation.attr("maxOutputDerivativeOrder").unwrap_or("0"),
        cra = flag("canRunAsynchronuously"),
        once = flag("canBeInstantiatedOnlyOncePerProcess"),
        nomem = flag("canNotUseMemoryManagementFunctions"),
        gs = flag("canGetAndSetFMUstate"),
        ser = flag("canSerializeFMUstate"),
        dd = flag("providesDirectionalDerivative"),
        t0 = real_literal(experiment_value("startTime", 0.0)),
        t1 = real_literal(experiment_value("stopTime", 1.0)),
        tol = real_literal(experiment_value("tolerance", 1e-6)),
        h = real_literal(experiment_value("stepSize", 1e-3)),
        categories = categories.join(", "),
        n_real = count("Real"),
        n_integer = count("Integer"),
        n_boolean = count("Boolean"),
        n_string = count("String"),
    )
}

fn main() {
    println!("cargo:rerun-if-changed=modelDescription");
    println!("cargo:rerun-if-changed=src/xml_tree.rs");
    let mut files: Vec<_> = std::fs::read_dir("modelDescription")
        .expect("modelDescription/ folder")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    let mut code = String::from("// Generated by build.rs from modelDescription/*.xml. Do not edit.\n");
    let mut registry = String::from("\n/// Every model description of modelDescription/ (lib.rs checks that `MODELS` serves each).\npub static ALL: &[&crate::fmi2::description::ModelDescription] = &[\n");
    for path in &files {
        println!("cargo:rerun-if-changed={}", path.display());
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).unwrap_or_else(|e| fail(&file, e.to_string()));
        let root = xml_tree::parse(&text).unwrap_or_else(|e| fail(&file, e));
        let (model_identifier, vars, guid) = read_model(&file, &root);
        code.push_str(&generate(&model_identifier, &guid, &root, &vars));
        writeln!(registry, "    &{}::DESCRIPTION,", snake_case(&model_identifier)).unwrap();
    }
    registry.push_str("];\n");
    code.push_str(&registry);
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("generated.rs");
    std::fs::write(out, code).unwrap();
}
