//! A model's variables of one causality as a Rust struct, one field per variable named as in the
//! XML and typed by it (f64, i32, bool, String, or the enumeration's enum), with
//! `from_values` and `write_to` (the moves in and out of the FMU's `Values`) and, where every
//! variable has a start value, those as `Default`:
//!
//! * `Parameters` (causality `parameter`), also with `check_bounds` (the XML's min/max);
//! * `Inputs`, `Outputs`, `CalculatedParameters`.
//!
//! A model's code reads an `Inputs` and a `Parameters`, computes an `Outputs` (and its
//! `CalculatedParameters`) and writes them: adding a variable is its XML line and the physics
//! that uses it.

use std::fmt::Write as _;

use super::enums::{doc, variant_name};
use super::module::{bound_literal, constant_name, real_literal};
use crate::interface::{Interface, Var};

/// The struct of one causality.
pub struct Group {
    pub name: &'static str,
    pub causality: &'static str,
    pub what: &'static str,
}

pub const GROUPS: [Group; 4] = [
    Group { name: "Parameters", causality: "parameter", what: "parameter" },
    Group { name: "CalculatedParameters", causality: "calculatedParameter", what: "calculated parameter" },
    Group { name: "Inputs", causality: "input", what: "input" },
    Group { name: "Outputs", causality: "output", what: "output" },
];

fn field_type(v: &Var) -> String {
    match (&v.declared_type, v.var_type) {
        (Some(declared), _) => format!("enums::{declared}"),
        (None, "Real") => "f64".into(),
        (None, "Integer") => "i32".into(),
        (None, "Boolean") => "bool".into(),
        _ => "String".into(),
    }
}

fn start_value(interface: &Interface, v: &Var) -> Option<String> {
    let start = v.start.as_deref()?.trim();
    Some(match (&v.declared_type, v.var_type) {
        (Some(declared), _) => {
            let value: i32 = start.parse().ok()?;
            let item = interface.enumerations[declared].items.iter().find(|item| item.value == value)?;
            format!("enums::{declared}::{}", variant_name(&item.name))
        }
        (None, "Real") => real_literal(start.parse().ok()?),
        (None, "Integer") => start.to_owned(),
        (None, "Boolean") => (start == "true" || start == "1").to_string(),
        _ => format!("String::from({:?})", v.start.as_deref().unwrap_or_default()),
    })
}

fn read_value(v: &Var) -> String {
    let handle = format!("var::{}", constant_name(&v.name));
    match (&v.declared_type, v.var_type) {
        // The FMI layer stores only items of the enumeration (it refuses other values when they
        // are set or decoded from an FMU state, and the XML's start is an item).
        (Some(declared), _) => format!(
            "enums::{declared}::from_item(values.integer({handle})).expect(\"the FMI layer holds only items of {declared}\")"
        ),
        (None, "Real") => format!("values.real({handle})"),
        (None, "Integer") => format!("values.integer({handle})"),
        (None, "Boolean") => format!("values.boolean({handle})"),
        _ => format!("values.string({handle}).to_owned()"),
    }
}

fn write_value(v: &Var) -> String {
    let handle = format!("var::{}", constant_name(&v.name));
    let field = &v.name;
    match (&v.declared_type, v.var_type) {
        (Some(_), _) => format!("values.set_integer({handle}, self.{field}.item());"),
        (None, "Real") => format!("values.set_real({handle}, self.{field});"),
        (None, "Integer") => format!("values.set_integer({handle}, self.{field});"),
        (None, "Boolean") => format!("values.set_boolean({handle}, self.{field});"),
        _ => format!("values.set_string({handle}, &self.{field});"),
    }
}

/// The `check_bounds` line of a Real or Integer (enumerations hold only their items).
fn bound_check(v: &Var) -> Option<String> {
    let value = match (&v.declared_type, v.var_type) {
        (None, "Real") => format!("self.{}", v.name),
        (None, "Integer") => format!("f64::from(self.{})", v.name),
        _ => return None,
    };
    Some(format!(
        "            crate::checks::within_bounds({:?}, {value}, {}, {})?;\n",
        v.name,
        bound_literal(&v.min),
        bound_literal(&v.max)
    ))
}

/// `impl Default` from the XML's start values, if every variable has one.
fn default_impl(interface: &Interface, group: &Group, vars: &[&Var]) -> String {
    let starts: Option<Vec<String>> = vars.iter().map(|v| start_value(interface, v)).collect();
    let Some(starts) = starts else { return String::new() };
    let mut fields = String::new();
    for (v, start) in vars.iter().zip(starts) {
        writeln!(fields, "                {}: {start},", v.name).unwrap();
    }
    format!(
        r#"
    impl Default for {name} {{
        /// The XML's start values.
        fn default() -> Self {{
            {name} {{
{fields}            }}
        }}
    }}
"#,
        name = group.name
    )
}

/// `check_bounds`, for the parameters.
fn check_bounds(group: &Group, vars: &[&Var]) -> String {
    if group.causality != "parameter" {
        return String::new();
    }
    let checks: String = vars.iter().filter_map(|v| bound_check(v)).collect();
    format!(
        r#"
        /// Every Real and Integer within the XML's [min, max] (and finite): what the FMI layer
        /// checks when a value is set, for a set built in plain Rust.
        pub fn check_bounds(&self) -> Result<(), String> {{
{checks}            Ok(())
        }}
"#
    )
}

/// The struct of `group` and its impls (nothing when the model has no such variable).
pub fn generate(interface: &Interface, group: &Group) -> String {
    let vars: Vec<&Var> = interface.with_causality(group.causality).collect();
    if vars.is_empty() {
        return String::new();
    }
    let copy = if vars.iter().any(|v| v.var_type == "String") { "" } else { "Copy, " };
    let (mut fields, mut reads, mut writes) = (String::new(), String::new(), String::new());
    for v in &vars {
        let unit = if v.unit.is_empty() || v.unit == "1" { String::new() } else { format!(" ({})", v.unit) };
        writeln!(fields, "        /// {}{unit}\n        pub {}: {},", doc(&v.description), v.name, field_type(v))
            .unwrap();
        writeln!(reads, "                {}: {},", v.name, read_value(v)).unwrap();
        writeln!(writes, "            {}", write_value(v)).unwrap();
    }
    format!(
        r#"
    /// Every {what} of modelDescription/{id}.xml, named as there.
    #[derive(Debug, Clone, {copy}PartialEq, serde::Serialize, serde::Deserialize)]
    pub struct {name} {{
{fields}    }}
{default}
    impl {name} {{
        /// The values `values` holds.
        pub fn from_values(values: &Values) -> Self {{
            {name} {{
{reads}            }}
        }}

        /// Into `values`.
        pub fn write_to(&self, values: &mut Values) {{
{writes}        }}
{check_bounds}    }}
"#,
        name = group.name,
        what = group.what,
        id = interface.model_identifier,
        default = default_impl(interface, group, &vars),
        check_bounds = check_bounds(group, &vars),
    )
}
