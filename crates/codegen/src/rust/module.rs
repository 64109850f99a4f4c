//! The Rust module of one model: its `ModelDescription`, typed handles (`var::THROTTLE`), value
//! references (`vr::THROTTLE`), enumeration types and items (`enums.rs`), and its variables as
//! structs (`fields.rs`).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::{enums, fields};
use crate::interface::{Interface, Var};

pub fn snake_case(identifier: &str) -> String {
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

pub fn constant_name(name: &str) -> String {
    let mut out: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_uppercase() } else { '_' }).collect();
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

pub fn real_literal(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// `Some(<real literal>)` or `None` of an XML bound.
pub fn bound_literal(bound: &Option<String>) -> String {
    match bound {
        Some(x) => format!("Some({})", real_literal(x.trim().parse().unwrap())),
        None => "None".to_owned(),
    }
}

/// The type of the handle into `Values` of a C API type.
pub fn handle_type(var_type: &str) -> &'static str {
    match var_type {
        "Real" => "RealVar",
        "Integer" => "IntegerVar",
        "Boolean" => "BooleanVar",
        _ => "StringVar",
    }
}

fn camel(s: &str) -> String {
    let mut c = s.to_owned();
    c[..1].make_ascii_uppercase();
    c
}

fn start_literal(v: &Var) -> String {
    match (&v.start, v.var_type) {
        (None, _) => "Start::None".to_owned(),
        (Some(s), "Real") => format!("Start::Real({})", real_literal(s.trim().parse().unwrap())),
        (Some(s), "Integer") => format!("Start::Integer({})", s.trim()),
        (Some(s), "Boolean") => format!("Start::Boolean({})", s == "true" || s == "1"),
        (Some(s), _) => format!("Start::String({s:?})"),
    }
}

/// The `Variable` rows, the handles and the value references; the index of a variable is its
/// position among the variables of its C API type.
struct Tables {
    variables: String,
    handles: String,
    references: String,
    counts: BTreeMap<&'static str, usize>,
}

fn tables(vars: &[Var]) -> Tables {
    let mut t =
        Tables { variables: String::new(), handles: String::new(), references: String::new(), counts: BTreeMap::new() };
    for v in vars {
        let index = t.counts.entry(v.var_type).or_insert(0);
        writeln!(
            t.variables,
            "    Variable {{ name: {:?}, value_reference: {}, var_type: VarType::{}, index: {}, causality: Causality::{}, variability: Variability::{}, initial: Initial::{}, start: {}, min: {}, max: {}, enumeration_values: &{:?}, unit: {:?}, description: {:?} }},",
            v.name,
            v.vr,
            v.var_type,
            index,
            camel(&v.causality),
            camel(&v.variability),
            if v.initial == "none" { "Exact".to_owned() } else { camel(&v.initial) },
            start_literal(v),
            bound_literal(&v.min),
            bound_literal(&v.max),
            v.enumeration_values,
            v.unit,
            v.description
        )
        .unwrap();
        let handle = handle_type(v.var_type);
        let constant = constant_name(&v.name);
        writeln!(
            t.handles,
            "        /// {}\n        pub const {constant}: {handle} = {handle}({index});",
            v.description
        )
        .unwrap();
        writeln!(t.references, "        pub const {constant}: u32 = {};", v.vr).unwrap();
        *index += 1;
    }
    t
}

/// `pub mod <type> { pub const <ITEM>: i32 = <value>; }` per enumeration type.
fn enum_constants(interface: &Interface) -> String {
    let mut out = String::new();
    for (name, enumeration) in &interface.enumerations {
        writeln!(out, "        pub mod {} {{", snake_case(name)).unwrap();
        for item in &enumeration.items {
            writeln!(out, "            pub const {}: i32 = {};", constant_name(&item.name), item.value).unwrap();
        }
        writeln!(out, "        }}").unwrap();
    }
    out
}

/// The `ModelDescription` literal.
fn description(interface: &Interface, counts: &BTreeMap<&str, usize>) -> String {
    let flag = |key: &str| interface.flag(key);
    let experiment = interface.default_experiment;
    let experiment_value =
        |value: fn(&crate::Experiment) -> f64, default: f64| real_literal(experiment.as_ref().map_or(default, value));
    let categories: Vec<String> = interface.log_categories.iter().map(|c| format!("{:?}", c.name)).collect();
    let count = |t: &str| counts.get(t).copied().unwrap_or(0);
    format!(
        r#"ModelDescription {{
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
    }}"#,
        model_name = interface.model_name,
        vcs = flag("canHandleVariableCommunicationStepSize"),
        cii = flag("canInterpolateInputs"),
        mod_ = interface.capability("maxOutputDerivativeOrder").unwrap_or("0"),
        cra = flag("canRunAsynchronuously"),
        once = flag("canBeInstantiatedOnlyOncePerProcess"),
        nomem = flag("canNotUseMemoryManagementFunctions"),
        gs = flag("canGetAndSetFMUstate"),
        ser = flag("canSerializeFMUstate"),
        dd = flag("providesDirectionalDerivative"),
        t0 = experiment_value(|e| e.start_time, 0.0),
        t1 = experiment_value(|e| e.stop_time, 1.0),
        tol = experiment_value(|e| e.tolerance, 1e-6),
        h = experiment_value(|e| e.step_size, 1e-3),
        categories = categories.join(", "),
        n_real = count("Real"),
        n_integer = count("Integer"),
        n_boolean = count("Boolean"),
        n_string = count("String"),
    )
}

/// The module `generated::<model>` of one model.
pub fn generate(interface: &Interface) -> String {
    let model_identifier = &interface.model_identifier;
    let tables = tables(&interface.vars);
    format!(
        r#"
/// Generated from modelDescription/{model_identifier}.xml.
pub mod {module} {{
    use crate::fmi2::description::*;

    pub const MODEL_IDENTIFIER: &str = {model_identifier:?};
    pub const GUID: &str = {guid:?};

    pub static VARIABLES: [Variable; {n}] = [
{variables}    ];

    pub static DESCRIPTION: ModelDescription = {description};

    /// Typed handles into `Values`, one per variable.
    pub mod var {{
        use crate::fmi2::description::*;
{handles}    }}

    /// Value references, one per variable.
    pub mod vr {{
{references}    }}

    /// The enumeration types, and their items as integers (one module per type).
    pub mod enums {{
{enum_types}{enum_constants}    }}
{structs}}}
"#,
        module = snake_case(model_identifier),
        guid = interface.guid,
        n = interface.vars.len(),
        variables = tables.variables,
        description = description(interface, &tables.counts),
        handles = tables.handles,
        references = tables.references,
        enum_types = enums::enum_types(interface),
        enum_constants = enum_constants(interface),
        structs = fields::GROUPS.iter().map(|group| fields::generate(interface, group)).collect::<String>(),
    )
}
