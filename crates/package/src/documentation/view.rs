//! What the templates show of a model description: its variables, structure, types and units as
//! rows of text, computed once from the [`Interface`] that the code generator read as well.

use dct_codegen::interface::{Interface, Var};
use serde::Serialize;

/// A number with at most `digits` significant digits, without trailing zeros.
pub fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..15).contains(&magnitude) {
        let s = format!("{:.*e}", (digits - 1).max(0) as usize, x);
        let (mantissa, exponent) = s.split_once('e').unwrap();
        let mantissa =
            if mantissa.contains('.') { mantissa.trim_end_matches('0').trim_end_matches('.') } else { mantissa };
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// One variable as a table row.
#[derive(Debug, Serialize)]
pub struct VariableRow<'a> {
    pub name: &'a str,
    pub causality: &'a str,
    pub variability: &'a str,
    /// Real, Integer, Boolean, String or Enumeration.
    pub type_name: &'a str,
    pub declared_type: Option<&'a str>,
    pub unit: &'a str,
    pub display_unit: &'a str,
    /// As written (a String's in quotes).
    pub start: Option<String>,
    /// The start value in the display unit (`2951 rpm`), where there is one.
    pub start_display: Option<String>,
    /// The enumeration item of the start value.
    pub start_item: Option<&'a str>,
    pub min: Option<&'a str>,
    pub max: Option<&'a str>,
    pub description: &'a str,
}

fn start_display(interface: &Interface, v: &Var) -> Option<String> {
    let value: f64 = v.start.as_deref()?.trim().parse().ok()?;
    let unit = interface.units.iter().find(|u| u.name == v.unit)?;
    let display = unit.display_units.iter().find(|d| d.name == v.display_unit)?;
    Some(format!("{} {}", significant(value * display.factor + display.offset, 6), display.name))
}

fn start_item<'a>(interface: &'a Interface, v: &Var) -> Option<&'a str> {
    let value: i32 = v.start.as_deref()?.trim().parse().ok()?;
    let enumeration = interface.enumerations.get(v.declared_type.as_deref()?)?;
    enumeration.items.iter().find(|item| item.value == value).map(|item| item.name.as_str())
}

pub fn variable_row<'a>(interface: &'a Interface, v: &'a Var) -> VariableRow<'a> {
    let start = v.start.as_ref().map(|s| if v.var_type == "String" { format!("\"{s}\"") } else { s.clone() });
    // An Enumeration's bounds are its items' range unless the XML gives them: show them as written.
    let bounds_written = v.declared_type.is_none();
    VariableRow {
        name: &v.name,
        causality: &v.causality,
        variability: &v.variability,
        type_name: &v.type_element,
        declared_type: v.declared_type.as_deref(),
        unit: &v.unit,
        display_unit: &v.display_unit,
        start,
        start_display: start_display(interface, v),
        start_item: start_item(interface, v),
        min: v.min.as_deref().filter(|_| bounds_written),
        max: v.max.as_deref().filter(|_| bounds_written),
        description: &v.description,
    }
}

/// The variables of one causality (or of every other causality), for the page.
#[derive(Debug, Serialize)]
pub struct VariableGroup<'a> {
    pub title: &'static str,
    pub anchor: &'static str,
    pub rows: Vec<VariableRow<'a>>,
}

const GROUPS: [(&str, &str, &str); 4] = [
    ("input", "Inputs", "inputs"),
    ("output", "Outputs", "outputs"),
    ("parameter", "Parameters", "parameters"),
    ("calculatedParameter", "Calculated parameters", "calculated-parameters"),
];

pub fn variable_groups(interface: &Interface) -> Vec<VariableGroup<'_>> {
    let mut groups: Vec<VariableGroup> = GROUPS
        .iter()
        .map(|(causality, title, anchor)| VariableGroup {
            title,
            anchor,
            rows: interface.with_causality(causality).map(|v| variable_row(interface, v)).collect(),
        })
        .collect();
    let others: Vec<VariableRow> = interface
        .vars
        .iter()
        .filter(|v| !GROUPS.iter().any(|(c, _, _)| *c == v.causality))
        .map(|v| variable_row(interface, v))
        .collect();
    if !others.is_empty() {
        groups.push(VariableGroup { title: "Other variables", anchor: "other-variables", rows: others });
    }
    groups
}

/// An output's direct dependencies on the inputs: one mark per input of the model.
#[derive(Debug, Serialize)]
pub struct FeedthroughRow<'a> {
    pub output: &'a str,
    /// Per input: "" (independent), the dependency kind (dependent), or "?" (not declared).
    pub marks: Vec<String>,
    /// The inputs it depends on, by name (every input when not declared).
    pub inputs: Vec<&'a str>,
}

pub fn feedthrough(interface: &Interface) -> Vec<FeedthroughRow<'_>> {
    let inputs: Vec<&Var> = interface.with_causality("input").collect();
    interface
        .structure
        .outputs
        .iter()
        .map(|unknown| {
            let output = &interface.vars[unknown.index - 1].name;
            let marks: Vec<String> = inputs
                .iter()
                .map(|input| match &unknown.dependencies {
                    None => "?".to_owned(),
                    Some(deps) => match deps.iter().position(|&d| d == input.index) {
                        Some(p) => unknown.kinds.as_ref().and_then(|k| k.get(p).cloned()).unwrap_or("dependent".into()),
                        None => String::new(),
                    },
                })
                .collect();
            let names = inputs.iter().zip(&marks).filter(|(_, m)| !m.is_empty()).map(|(i, _)| i.name.as_str());
            FeedthroughRow { output, inputs: names.collect(), marks }
        })
        .collect()
}

/// The names of the InitialUnknowns.
pub fn initial_unknowns(interface: &Interface) -> Vec<&str> {
    interface.structure.initial_unknowns.iter().map(|u| interface.vars[u.index - 1].name.as_str()).collect()
}

/// Counts of the variables by causality: (inputs, outputs, parameters, calculated parameters).
pub fn counts(interface: &Interface) -> [usize; 4] {
    GROUPS.map(|(causality, _, _)| interface.with_causality(causality).count())
}

#[cfg(test)]
mod tests {
    use super::significant;

    #[test]
    fn formats_significant_digits() {
        assert_eq!(significant(80.00000000000001, 6), "80");
        assert_eq!(significant(0.08809523809523, 4), "0.0881");
        assert_eq!(significant(1.0e-9, 3), "1e-9");
        assert_eq!(significant(-12.5, 6), "-12.5");
    }
}
