//! A model's parameters as Rust: one enum per enumeration type, and `Parameters`, a struct with one
//! field per `causality="parameter"` variable named as in the XML, with its XML start values as
//! `Default`, `from_values` (read from the FMU's values) and `check_bounds` (the XML's min/max).
//! A model uses this struct as its parameter set and writes only the checks the XML cannot express.

use std::fmt::Write as _;

use super::interface::{Interface, Var};
use super::module::{bound_literal, constant_name, real_literal};

/// `table2-fit` → `Table2Fit`, `speed_torque` → `SpeedTorque`.
fn variant_name(item: &str) -> String {
    let mut out = String::new();
    for word in item.split(|c: char| !c.is_ascii_alphanumeric()).filter(|w| !w.is_empty()) {
        out.push(word.as_bytes()[0].to_ascii_uppercase() as char);
        out.push_str(&word[1..]);
    }
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "Item");
    }
    out
}

/// A doc comment line without line breaks.
fn doc(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `pub enum <Type> { <Item> = <value>, … }` with `from_item`, `item` and `name`.
pub fn enum_types(interface: &Interface) -> String {
    let mut out = String::new();
    for (name, enumeration) in &interface.enumerations {
        let mut variants = String::new();
        let mut from_item = String::new();
        let mut names = String::new();
        for item in &enumeration.items {
            let variant = variant_name(&item.name);
            writeln!(variants, "            /// {}\n            {variant} = {},", doc(&item.description), item.value)
                .unwrap();
            writeln!(from_item, "                    {} => Some(Self::{variant}),", item.value).unwrap();
            writeln!(names, "                    Self::{variant} => {:?},", item.name).unwrap();
        }
        write!(
            out,
            r#"        /// {description}
        #[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        pub enum {name} {{
{variants}        }}

        impl {name} {{
            /// The item of integer value `value`.
            pub fn from_item(value: i32) -> Option<Self> {{
                match value {{
{from_item}                    _ => None,
                }}
            }}

            /// The item's integer value.
            pub fn item(self) -> i32 {{
                self as i32
            }}

            /// The item's name in the XML.
            pub fn name(self) -> &'static str {{
                match self {{
{names}                }}
            }}
        }}

"#,
            description = doc(&enumeration.description),
        )
        .unwrap();
    }
    out
}

fn field_type(v: &Var) -> String {
    match (&v.declared_type, v.var_type) {
        (Some(declared), _) => format!("enums::{declared}"),
        (None, "Real") => "f64".into(),
        (None, "Integer") => "i32".into(),
        (None, "Boolean") => "bool".into(),
        _ => "String".into(),
    }
}

fn start_value(interface: &Interface, v: &Var) -> String {
    let start = v.start.as_deref().unwrap_or_default().trim();
    match (&v.declared_type, v.var_type) {
        (Some(declared), _) => {
            let value: i32 = start.parse().unwrap();
            let item = interface.enumerations[declared].items.iter().find(|item| item.value == value).unwrap();
            format!("enums::{declared}::{}", variant_name(&item.name))
        }
        (None, "Real") => real_literal(start.parse().unwrap()),
        (None, "Integer") => start.to_owned(),
        (None, "Boolean") => (start == "true" || start == "1").to_string(),
        _ => format!("String::from({:?})", v.start.as_deref().unwrap_or_default()),
    }
}

fn read_value(v: &Var) -> String {
    let handle = format!("var::{}", constant_name(&v.name));
    match (&v.declared_type, v.var_type) {
        (Some(declared), _) => format!(
            "{{\n                    let item = values.integer({handle});\n                    enums::{declared}::from_item(item).ok_or_else(|| format!(\"{name} = {{item}} is not an item of {declared}\"))?\n                }}",
            name = v.name
        ),
        (None, "Real") => format!("values.real({handle})"),
        (None, "Integer") => format!("values.integer({handle})"),
        (None, "Boolean") => format!("values.boolean({handle})"),
        _ => format!("values.string({handle}).to_owned()"),
    }
}

/// The `check_bounds` line of a Real or Integer parameter (enumerations hold only their items).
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

/// The struct `Parameters` and its impls.
pub fn parameters(interface: &Interface) -> String {
    let parameters: Vec<&Var> = interface.vars.iter().filter(|v| v.causality == "parameter").collect();
    let (mut fields, mut defaults, mut reads, mut checks) =
        (String::new(), String::new(), String::new(), String::new());
    for v in &parameters {
        let unit = if v.unit.is_empty() || v.unit == "1" { String::new() } else { format!(" ({})", v.unit) };
        writeln!(fields, "        /// {}{unit}\n        pub {}: {},", doc(&v.description), v.name, field_type(v))
            .unwrap();
        writeln!(defaults, "            {}: {},", v.name, start_value(interface, v)).unwrap();
        writeln!(reads, "                {}: {},", v.name, read_value(v)).unwrap();
        checks.push_str(&bound_check(v).unwrap_or_default());
    }
    format!(
        r#"
    /// Every parameter of modelDescription/{id}.xml, named as there; `Default` is the XML's start
    /// values.
    #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
    pub struct Parameters {{
{fields}    }}

    impl Default for Parameters {{
        fn default() -> Self {{
            Parameters {{
{defaults}            }}
        }}
    }}

    impl Parameters {{
        /// The parameters as `values` holds them.
        pub fn from_values(values: &Values) -> Result<Self, String> {{
            Ok(Parameters {{
{reads}            }})
        }}

        /// Every Real and Integer within the XML's [min, max] (and finite): what the FMI layer
        /// checks when a value is set, for a `Parameters` built in plain Rust.
        pub fn check_bounds(&self) -> Result<(), String> {{
{checks}            Ok(())
        }}
    }}
"#,
        id = interface.model_identifier,
    )
}
