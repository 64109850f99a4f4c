//! The ModelStructure rules the FMI layer relies on: every output listed once in order, with
//! dependencies on inputs only, and InitialUnknowns exactly the outputs and calculated parameters.

use super::interface::{fail, Var};
use super::xml_tree::Element;

pub fn check(file: &str, root: &Element, vars: &[Var]) {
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
