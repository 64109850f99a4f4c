//! ModelStructure, read and checked against the rules the FMI layer relies on: every output
//! listed once in order, with explicit dependencies on inputs only, and InitialUnknowns exactly
//! the outputs and calculated parameters.

use crate::interface::{ReadResult, Unknown, Var};
use crate::xml_tree::Element;
use crate::Structure;

fn indices(text: &str, vars: &[Var], what: &str) -> ReadResult<Vec<usize>> {
    text.split_whitespace()
        .map(|d| {
            d.parse::<usize>()
                .ok()
                .filter(|i| (1..=vars.len()).contains(i))
                .ok_or_else(|| format!("{what}: bad index {d}"))
        })
        .collect()
}

fn unknowns(structure: &Element, section: &str, vars: &[Var]) -> ReadResult<Vec<Unknown>> {
    let Some(list) = structure.child(section) else { return Ok(Vec::new()) };
    list.children_named("Unknown")
        .map(|u| {
            let index = u
                .attr("index")
                .and_then(|i| i.parse::<usize>().ok())
                .filter(|i| (1..=vars.len()).contains(i))
                .ok_or_else(|| format!("{section}: bad index {:?}", u.attr("index")))?;
            let dependencies = u.attr("dependencies").map(|d| indices(d, vars, section)).transpose()?;
            let kinds = u.attr("dependenciesKind").map(|k| k.split_whitespace().map(str::to_owned).collect());
            Ok(Unknown { index, dependencies, kinds })
        })
        .collect()
}

pub fn read(root: &Element, vars: &[Var]) -> ReadResult<Structure> {
    let element = root.child("ModelStructure").ok_or("no <ModelStructure>")?;
    let structure = Structure {
        outputs: unknowns(element, "Outputs", vars)?,
        derivatives: unknowns(element, "Derivatives", vars)?,
        initial_unknowns: unknowns(element, "InitialUnknowns", vars)?,
    };
    check_outputs(&structure, vars)?;
    check_initial_unknowns(&structure, vars)?;
    Ok(structure)
}

fn check_outputs(structure: &Structure, vars: &[Var]) -> ReadResult<()> {
    let expected: Vec<usize> = vars.iter().filter(|v| v.causality == "output").map(|v| v.index).collect();
    let listed: Vec<usize> = structure.outputs.iter().map(|u| u.index).collect();
    if listed != expected {
        return Err(format!(
            "ModelStructure/Outputs must list every output once, in order: expected indices {expected:?}, found {listed:?}"
        ));
    }
    for unknown in &structure.outputs {
        let output = &vars[unknown.index - 1].name;
        let Some(dependencies) = &unknown.dependencies else {
            return Err(format!("output {output}: give dependencies explicitly (\"\" for none)"));
        };
        if let Some(d) = dependencies.iter().find(|&&d| vars[d - 1].causality != "input") {
            return Err(format!(
                "output {output}: dependency {d} is not an input (co-simulation outputs depend on inputs only)"
            ));
        }
        if unknown.kinds.as_ref().is_some_and(|k| k.len() != dependencies.len()) {
            return Err(format!("output {output}: dependenciesKind must have one entry per dependency"));
        }
    }
    Ok(())
}

fn check_initial_unknowns(structure: &Structure, vars: &[Var]) -> ReadResult<()> {
    let expected: Vec<usize> = vars
        .iter()
        .filter(|v| (v.causality == "output" && v.initial != "exact") || v.causality == "calculatedParameter")
        .map(|v| v.index)
        .collect();
    let listed: Vec<usize> = structure.initial_unknowns.iter().map(|u| u.index).collect();
    if listed != expected {
        return Err(format!("ModelStructure/InitialUnknowns must be exactly the outputs (initial approx/calculated) and calculated parameters, in order: expected {expected:?}, found {listed:?}"));
    }
    Ok(())
}
