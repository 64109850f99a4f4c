//! One Rust enum per enumeration type of the XML, with `from_item`, `item` and `name`.

use std::fmt::Write as _;

use crate::interface::Interface;

/// `table2-fit` → `Table2Fit`, `speed_torque` → `SpeedTorque`.
pub fn variant_name(item: &str) -> String {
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
pub fn doc(text: &str) -> String {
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
