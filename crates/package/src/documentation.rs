//! The FMU's `documentation/index.html`, generated from the modelDescription: the interface
//! tables, the model summary (docs/fmu/<Model>.html) and the reference results.

use super::*;

pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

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

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0 auto;max-width:78rem;padding:0 1.5rem 3rem;color:#1c2430;line-height:1.45}
header{border-bottom:3px solid #2b5d8a;margin-bottom:1rem}
h1{margin:1.2rem 0 .2rem;color:#2b5d8a}
h2{margin-top:2.2rem;border-bottom:1px solid #c8d3de;padding-bottom:.2rem;color:#2b5d8a}
h3{margin-top:1.5rem}
nav a{margin-right:1rem}
table{border-collapse:collapse;margin:.6rem 0 1rem;font-size:.9rem}
th,td{border:1px solid #c8d3de;padding:.25rem .5rem;text-align:left;vertical-align:top}
th{background:#eef3f8}
tr:nth-child(even) td{background:#f8fafc}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
td.mark{text-align:center;color:#2b5d8a}
code,.name{font-family:ui-monospace,SFMono-Regular,Menlo,Consolas,monospace;font-size:.88em}
.conv{color:#5a6978;font-size:.85em}
.note{background:#fff8e1;border-left:4px solid #f0b400;padding:.5rem .8rem}
.missing{color:#a33}
footer{margin-top:3rem;color:#5a6978;font-size:.85rem}
";

struct Var<'a> {
    name: &'a str,
    element: &'a Element,
    type_element: Option<&'a Element>,
    simple_type: Option<&'a Element>,
}

impl<'a> Var<'a> {
    fn attr(&self, key: &str) -> Option<&'a str> {
        self.element.attr(key)
    }
    /// An attribute of the type element, falling back to its declared SimpleType.
    fn type_attr(&self, key: &str) -> Option<&'a str> {
        self.type_element
            .and_then(|t| t.attr(key))
            .or_else(|| self.simple_type.and_then(|s| s.children.first()).and_then(|t| t.attr(key)))
    }
    fn causality(&self) -> &'a str {
        self.attr("causality").unwrap_or("local")
    }
    fn variability(&self) -> &'a str {
        self.attr("variability").unwrap_or("continuous")
    }
}

fn display_units(root: &Element) -> BTreeMap<(String, String), (f64, f64)> {
    let mut map = BTreeMap::new();
    for unit in root.child("UnitDefinitions").into_iter().flat_map(|u| u.children_named("Unit")) {
        for display in unit.children_named("DisplayUnit") {
            let factor = display.attr("factor").and_then(|f| f.parse().ok()).unwrap_or(1.0);
            let offset = display.attr("offset").and_then(|f| f.parse().ok()).unwrap_or(0.0);
            map.insert(
                (unit.attr("name").unwrap_or("").to_owned(), display.attr("name").unwrap_or("").to_owned()),
                (factor, offset),
            );
        }
    }
    map
}

fn kv_table(out: &mut String, rows: &[(&str, String)]) {
    out.push_str("<table class=\"kv\">\n");
    for (key, value) in rows {
        writeln!(out, "<tr><th>{}</th><td>{}</td></tr>", escape(key), value).unwrap();
    }
    out.push_str("</table>\n");
}

/// The page. `summary` is the hand-written HTML fragment, inserted as it is.
pub fn page(root: &Element, summary: Option<&str>, files: &[String]) -> String {
    let name = root.attr("modelName").unwrap_or("model");
    let cs = root.child("CoSimulation");
    let id = cs.and_then(|c| c.attr("modelIdentifier")).unwrap_or(name);
    let simple_types = simple_types(root);
    let vars = variables(root, &simple_types);
    let display = display_units(root);

    let mut out = String::new();
    writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n<title>{} \u{2014} FMU documentation</title>\n<style>\n{CSS}</style>\n</head>\n<body>",
        escape(name)
    )
    .unwrap();
    writeln!(out, "<header>\n<h1>{}</h1>", escape(name)).unwrap();
    if let Some(description) = root.attr("description") {
        writeln!(out, "<p class=\"description\">{}</p>", escape(description)).unwrap();
    }
    out.push_str("<nav><a href=\"#overview\">Overview</a><a href=\"#summary\">Model summary</a><a href=\"#interface\">Interface</a><a href=\"#structure\">Model structure</a><a href=\"#types\">Types and units</a><a href=\"#files\">Files</a></nav>\n</header>\n");

    overview(&mut out, root, name, id, &vars);
    summary_section(&mut out, summary, id);
    interface(&mut out, &vars, &display);
    model_structure(&mut out, root, &vars);
    types_and_units(&mut out, root);
    files_section(&mut out, root, id, files);
    out
}

/// The SimpleTypes of the TypeDefinitions by name.
fn simple_types(root: &Element) -> BTreeMap<&str, &Element> {
    root.child("TypeDefinitions")
        .into_iter()
        .flat_map(|t| t.children_named("SimpleType"))
        .filter_map(|s| s.attr("name").map(|n| (n, s)))
        .collect()
}

/// The ScalarVariables in index order, with their type element and declared type.
fn variables<'a>(root: &'a Element, simple_types: &BTreeMap<&str, &'a Element>) -> Vec<Var<'a>> {
    root.child("ModelVariables")
        .into_iter()
        .flat_map(|m| m.children_named("ScalarVariable"))
        .map(|sv| {
            let type_element = sv
                .children
                .iter()
                .find(|c| matches!(c.name.as_str(), "Real" | "Integer" | "Boolean" | "String" | "Enumeration"));
            let simple_type =
                type_element.and_then(|t| t.attr("declaredType")).and_then(|d| simple_types.get(d).copied());
            Var { name: sv.attr("name").unwrap_or("?"), element: sv, type_element, simple_type }
        })
        .collect()
}

/// The overview: identity, variable counts, capability flags and the default experiment.
fn overview(out: &mut String, root: &Element, name: &str, id: &str, vars: &[Var]) {
    let cs = root.child("CoSimulation");
    out.push_str("<section id=\"overview\">\n<h2>Overview</h2>\n");
    let mut rows: Vec<(&str, String)> = vec![
        ("Model name", escape(name)),
        ("FMU type", format!("FMI {} Co-Simulation", escape(root.attr("fmiVersion").unwrap_or("?")))),
        ("modelIdentifier", format!("<code>{}</code>", escape(id))),
        ("GUID", format!("<code>{}</code>", escape(root.attr("guid").unwrap_or("")))),
    ];
    for (key, label) in [
        ("version", "Version"),
        ("author", "Author"),
        ("generationTool", "Generation tool"),
        ("variableNamingConvention", "Variable naming"),
        ("numberOfEventIndicators", "Event indicators"),
        ("license", "License"),
        ("copyright", "Copyright"),
    ] {
        if let Some(value) = root.attr(key) {
            rows.push((label, escape(value)));
        }
    }
    let count = |causality: &str| vars.iter().filter(|v| v.causality() == causality).count();
    rows.push((
        "Variables",
        format!(
            "{} ({} inputs, {} outputs, {} parameters, {} calculated parameters)",
            vars.len(),
            count("input"),
            count("output"),
            count("parameter"),
            count("calculatedParameter")
        ),
    ));
    kv_table(out, &rows);
    out.push_str("<h3>Capability flags</h3>\n");
    let flags: Vec<(&str, String)> = cs
        .map(|c| {
            c.attributes
                .iter()
                .filter(|(k, _)| k != "modelIdentifier")
                .map(|(k, v)| (k.as_str(), format!("<code>{}</code>", escape(v))))
                .collect()
        })
        .unwrap_or_default();
    kv_table(out, &flags);
    out.push_str("<h3>Default experiment</h3>\n");
    match root.child("DefaultExperiment") {
        Some(experiment) => {
            let rows: Vec<(&str, String)> = [
                ("startTime", "Start time"),
                ("stopTime", "Stop time"),
                ("tolerance", "Tolerance"),
                ("stepSize", "Step size"),
            ]
            .into_iter()
            .filter_map(|(k, label)| {
                experiment
                    .attr(k)
                    .map(|v| (label, format!("{}{}", escape(v), if k == "tolerance" { "" } else { " s" })))
            })
            .collect();
            kv_table(out, &rows);
        }
        None => out.push_str("<p>None declared.</p>\n"),
    }
    out.push_str("</section>\n");
}

/// The hand-written model summary (or a note that it is missing).
fn summary_section(out: &mut String, summary: Option<&str>, id: &str) {
    out.push_str("<section id=\"summary\">\n<h2>Model summary</h2>\n");
    match summary {
        Some(fragment) => {
            out.push_str(fragment.trim());
            out.push('\n');
        }
        None => writeln!(out, "<p class=\"missing\">No model summary has been written for this model yet (<code>docs/fmu/{}.html</code>).</p>", escape(id)).unwrap(),
    }
    out.push_str("</section>\n");
}

/// The interface: one table of variables per causality.
fn interface(out: &mut String, vars: &[Var], display: &BTreeMap<(String, String), (f64, f64)>) {
    out.push_str("<section id=\"interface\">\n<h2>Interface</h2>\n<p>Values are in the SI unit of each variable; start, min and max are as declared in <code>modelDescription.xml</code>, with the start value in the display unit alongside.</p>\n");
    let groups = [
        ("input", "Inputs"),
        ("output", "Outputs"),
        ("parameter", "Parameters"),
        ("calculatedParameter", "Calculated parameters"),
    ];
    for (causality, title) in groups {
        let members: Vec<&Var> = vars.iter().filter(|v| v.causality() == causality).collect();
        variable_table(out, title, causality, &members, display);
    }
    let others: Vec<&Var> = vars.iter().filter(|v| !groups.iter().any(|(c, _)| *c == v.causality())).collect();
    if !others.is_empty() {
        variable_table(out, "Other variables", "other", &others, display);
    }
    out.push_str("</section>\n");
}

/// The files of the FMU, and the footer.
fn files_section(out: &mut String, root: &Element, id: &str, files: &[String]) {
    out.push_str("<section id=\"files\">\n<h2>Files</h2>\n<ul>\n");
    for file in files {
        writeln!(out, "<li><code>{}</code></li>", escape(file)).unwrap();
    }
    out.push_str("<li><code>documentation/index.html</code> (this page)</li>\n</ul>\n");
    out.push_str("<p>One shared library serves every dct-fmu model; it selects the model by the GUID passed to <code>fmi2Instantiate</code>.</p>\n</section>\n");
    writeln!(out, "<footer>Generated by the dct-fmu packager from <code>modelDescription.xml</code> of {} (GUID <code>{}</code>).</footer>\n</body>\n</html>", escape(id), escape(root.attr("guid").unwrap_or(""))).unwrap();
}

fn variable_table(
    out: &mut String,
    title: &str,
    anchor: &str,
    vars: &[&Var],
    display: &BTreeMap<(String, String), (f64, f64)>,
) {
    writeln!(out, "<h3 id=\"{anchor}s\">{} ({})</h3>", escape(title), vars.len()).unwrap();
    if vars.is_empty() {
        out.push_str("<p>None.</p>\n");
        return;
    }
    out.push_str("<table class=\"variables\">\n<tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>display unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr>\n");
    for v in vars {
        let type_name = match v.type_element.map(|t| t.name.as_str()) {
            Some("Enumeration") => format!(
                "Enumeration (<a href=\"#type-{0}\">{0}</a>)",
                escape(v.type_attr("declaredType").unwrap_or("?"))
            ),
            Some(t) => escape(t),
            None => "?".into(),
        };
        let unit = v.type_attr("unit").unwrap_or("");
        let display_unit = v.type_attr("displayUnit").unwrap_or("");
        let mut start = v.type_attr("start").map(escape).unwrap_or_default();
        if let Some(s) = v.type_attr("start") {
            if let (Some(value), Some((factor, offset))) =
                (s.trim().parse::<f64>().ok(), display.get(&(unit.to_owned(), display_unit.to_owned())))
            {
                write!(
                    start,
                    "<br/><span class=\"conv\">= {} {}</span>",
                    escape(&significant(value * factor + offset, 6)),
                    escape(display_unit)
                )
                .unwrap();
            }
            if let Some(simple) = v.simple_type {
                let item = simple
                    .child("Enumeration")
                    .into_iter()
                    .flat_map(|e| e.children_named("Item"))
                    .find(|item| item.attr("value") == Some(s.trim()));
                if let Some(item_name) = item.and_then(|i| i.attr("name")) {
                    write!(start, " <span class=\"conv\">({})</span>", escape(item_name)).unwrap();
                }
            }
        }
        writeln!(
            out,
            "<tr id=\"var-{0}\"><td class=\"name\">{0}</td><td>{1}</td><td>{2}</td><td>{3}</td><td>{4}</td><td>{5}</td><td class=\"num\">{6}</td><td class=\"num\">{7}</td><td class=\"num\">{8}</td><td>{9}</td></tr>",
            escape(v.name),
            escape(v.causality()),
            escape(v.variability()),
            type_name,
            escape(unit),
            escape(display_unit),
            start,
            escape(v.type_attr("min").unwrap_or("")),
            escape(v.type_attr("max").unwrap_or("")),
            escape(v.attr("description").unwrap_or(""))
        )
        .unwrap();
    }
    out.push_str("</table>\n");
}

fn model_structure(out: &mut String, root: &Element, vars: &[Var]) {
    out.push_str("<section id=\"structure\">\n<h2>Model structure</h2>\n");
    let Some(structure) = root.child("ModelStructure") else {
        out.push_str("<p>No ModelStructure declared.</p>\n</section>\n");
        return;
    };
    let name_of = |index: &str| -> String {
        index
            .parse::<usize>()
            .ok()
            .and_then(|i| i.checked_sub(1))
            .and_then(|i| vars.get(i))
            .map_or_else(|| format!("#{index}"), |v| v.name.to_owned())
    };
    let inputs: Vec<(usize, &Var)> =
        vars.iter().enumerate().filter(|(_, v)| v.causality() == "input").map(|(i, v)| (i + 1, v)).collect();
    let outputs: Vec<&Element> =
        structure.child("Outputs").map(|o| o.children_named("Unknown").collect()).unwrap_or_default();
    out.push_str("<h3>Direct feedthrough of the outputs</h3>\n<p>A mark means the output depends on the input's value at the same instant (FMI 2.0 ModelStructure <code>Outputs</code>); an output without marks depends on inputs only through the model's states.</p>\n");
    if outputs.is_empty() || inputs.is_empty() {
        out.push_str("<p>No outputs or no inputs, so no direct feedthrough.</p>\n");
    }
    if !outputs.is_empty() && !inputs.is_empty() {
        feedthrough_table(out, &inputs, &outputs, &name_of);
    }
    for (section, title) in [("Derivatives", "Derivatives"), ("InitialUnknowns", "Initial unknowns")] {
        if let Some(list) = structure.child(section) {
            let names: Vec<String> = list
                .children_named("Unknown")
                .map(|u| {
                    let deps = match u.attr("dependencies") {
                        None => String::new(),
                        Some("") => " (no dependencies)".into(),
                        Some(d) => format!(
                            " (depends on {})",
                            d.split_whitespace().map(&name_of).collect::<Vec<_>>().join(", ")
                        ),
                    };
                    format!("<code>{}</code>{}", escape(&name_of(u.attr("index").unwrap_or("?"))), escape(&deps))
                })
                .collect();
            writeln!(
                out,
                "<h3>{title}</h3>\n<p>{}</p>",
                if names.is_empty() { "None.".into() } else { names.join(", ") }
            )
            .unwrap();
        }
    }
    out.push_str("</section>\n");
}

/// The table of the outputs' direct dependencies on the inputs (`name_of`: a variable index's name).
fn feedthrough_table(
    out: &mut String,
    inputs: &[(usize, &Var)],
    outputs: &[&Element],
    name_of: &dyn Fn(&str) -> String,
) {
    out.push_str("<table class=\"structure\">\n<tr><th>output</th>");
    for (_, input) in inputs {
        write!(out, "<th class=\"name\">{}</th>", escape(input.name)).unwrap();
    }
    out.push_str("<th>other dependencies</th></tr>\n");
    for unknown in outputs {
        let index = unknown.attr("index").unwrap_or("?");
        let declared = unknown.attr("dependencies");
        let deps: Vec<&str> = declared.map(|d| d.split_whitespace().collect()).unwrap_or_default();
        let kinds: Vec<&str> =
            unknown.attr("dependenciesKind").map(|d| d.split_whitespace().collect()).unwrap_or_default();
        write!(out, "<tr><td class=\"name\">{}</td>", escape(&name_of(index))).unwrap();
        for (input_index, _) in inputs {
            let position = deps.iter().position(|d| d.parse::<usize>().ok() == Some(*input_index));
            match (declared, position) {
                (None, _) => {
                    out.push_str("<td class=\"mark\" title=\"not declared: may depend on every input\">?</td>")
                }
                (Some(_), Some(p)) => write!(
                    out,
                    "<td class=\"mark\" title=\"{}\">\u{25cf}</td>",
                    escape(kinds.get(p).copied().unwrap_or("dependent"))
                )
                .unwrap(),
                (Some(_), None) => out.push_str("<td></td>"),
            }
        }
        let other: Vec<String> = deps
            .iter()
            .filter(|d| !inputs.iter().any(|(i, _)| d.parse::<usize>().ok() == Some(*i)))
            .map(|d| escape(&name_of(d)))
            .collect();
        writeln!(
            out,
            "<td>{}</td></tr>",
            if declared.is_none() { "dependencies not declared (all)".to_owned() } else { other.join(", ") }
        )
        .unwrap();
    }
    out.push_str("</table>\n");
}

fn types_and_units(out: &mut String, root: &Element) {
    out.push_str("<section id=\"types\">\n<h2>Types and units</h2>\n");
    for simple in root.child("TypeDefinitions").into_iter().flat_map(|t| t.children_named("SimpleType")) {
        let type_name = simple.attr("name").unwrap_or("?");
        writeln!(out, "<h3 id=\"type-{0}\">{0}</h3>", escape(type_name)).unwrap();
        if let Some(description) = simple.attr("description") {
            writeln!(out, "<p>{}</p>", escape(description)).unwrap();
        }
        if let Some(enumeration) = simple.child("Enumeration") {
            out.push_str("<table>\n<tr><th>value</th><th>item</th><th>description</th></tr>\n");
            for item in enumeration.children_named("Item") {
                writeln!(
                    out,
                    "<tr><td class=\"num\">{}</td><td class=\"name\">{}</td><td>{}</td></tr>",
                    escape(item.attr("value").unwrap_or("")),
                    escape(item.attr("name").unwrap_or("")),
                    escape(item.attr("description").unwrap_or(""))
                )
                .unwrap();
            }
            out.push_str("</table>\n");
        }
    }
    let units: Vec<&Element> =
        root.child("UnitDefinitions").map(|u| u.children_named("Unit").collect()).unwrap_or_default();
    if !units.is_empty() {
        out.push_str("<h3>Units</h3>\n<table>\n<tr><th>unit</th><th>SI base units</th><th>display units (display = factor \u{00d7} value + offset)</th></tr>\n");
        for unit in units {
            let base = unit
                .child("BaseUnit")
                .map(|b| b.attributes.iter().map(|(k, v)| format!("{k}<sup>{v}</sup>")).collect::<Vec<_>>().join(" "))
                .unwrap_or_else(|| "1".into());
            let displays: Vec<String> = unit
                .children_named("DisplayUnit")
                .map(|d| {
                    let mut s = format!(
                        "{} (factor {}",
                        escape(d.attr("name").unwrap_or("")),
                        escape(d.attr("factor").unwrap_or("1"))
                    );
                    if let Some(offset) = d.attr("offset") {
                        write!(s, ", offset {}", escape(offset)).unwrap();
                    }
                    s.push(')');
                    s
                })
                .collect();
            writeln!(
                out,
                "<tr><td class=\"name\">{}</td><td>{}</td><td>{}</td></tr>",
                escape(unit.attr("name").unwrap_or("")),
                base,
                displays.join(", ")
            )
            .unwrap();
        }
        out.push_str("</table>\n");
    }
    let categories: Vec<&Element> =
        root.child("LogCategories").map(|c| c.children_named("Category").collect()).unwrap_or_default();
    if !categories.is_empty() {
        out.push_str("<h3 id=\"log\">Log categories</h3>\n<table>\n<tr><th>category</th><th>description</th></tr>\n");
        for category in categories {
            writeln!(
                out,
                "<tr><td class=\"name\">{}</td><td>{}</td></tr>",
                escape(category.attr("name").unwrap_or("")),
                escape(category.attr("description").unwrap_or(""))
            )
            .unwrap();
        }
        out.push_str("</table>\n");
    }
    out.push_str("</section>\n");
}
