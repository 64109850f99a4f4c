//! The documentation rendered from the model descriptions, with one template engine (minijinja)
//! and one template each: every FMU's `documentation/index.html` (`templates/fmu.html.j2`) and
//! docs/INTERFACES.md (`templates/INTERFACES.md.j2`). The tables come from the [`Interface`] that
//! the code generator read; nothing restates a variable by hand.

mod model_md;
pub mod system;
mod view;

use dct_codegen::Interface;
use minijinja::{context, Environment, Value};

pub use system::System;
pub use view::significant;

/// The model's specification (docs/MODEL.md), for the FMU pages.
pub struct ModelDocument<'a> {
    pub text: &'a str,
}

/// The templates and their filters.
pub struct Renderer {
    env: Environment<'static>,
}

/// `wbr`: HTML-escaped text with a line-break opportunity after every `_` (names like
/// `clutch1_torque_estimate` then wrap in a narrow column).
fn word_breaks(text: &str) -> Value {
    let escaped = minijinja::HtmlEscape(text).to_string();
    Value::from_safe_string(escaped.replace('_', "_<wbr>"))
}

/// `num`: a number as short as it is exact to 12 significant digits (`1e-7`, `0.001`, `3`).
fn number(x: f64) -> String {
    significant(x, 12)
}

/// `cell`: text for a Markdown table cell (`|` escaped, on one line).
fn table_cell(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ").replace('|', "\\|")
}

impl Default for Renderer {
    fn default() -> Self {
        Renderer::new()
    }
}

impl Renderer {
    pub fn new() -> Renderer {
        let mut env = Environment::new();
        env.set_trim_blocks(true);
        env.add_template("fmu.html.j2", include_str!("../../templates/fmu.html.j2")).expect("the page template parses");
        env.add_template("INTERFACES.md.j2", include_str!("../../templates/INTERFACES.md.j2"))
            .expect("the INTERFACES template parses");
        env.add_filter("wbr", word_breaks);
        env.add_filter("cell", table_cell);
        env.add_filter("num", number);
        Renderer { env }
    }

    /// The page of one FMU: `files` are the FMU's files (paths inside the archive).
    pub fn fmu_page(&self, m: &Interface, model: Option<&ModelDocument>, files: &[String]) -> Result<String, String> {
        let section = model.and_then(|doc| model_md::section(doc.text, &m.model_identifier));
        let (model_heading, model_html, model_toc) = match section {
            Some((heading, body)) => {
                let (html, headings) = model_md::render(body, "model-");
                (Some(model_md::without_number(heading)), Some(html), headings)
            }
            None => (None, None, Vec::new()),
        };
        let context = context! {
            m,
            css => include_str!("../../templates/fmu.css"),
            counts => view::counts(m),
            groups => view::variable_groups(m),
            inputs => m.with_causality("input").map(|v| v.name.as_str()).collect::<Vec<_>>(),
            feedthrough => view::feedthrough(m),
            initial_unknowns => view::initial_unknowns(m),
            model_heading,
            model_html,
            model_toc,
            files,
            reference => files.iter().any(|f| f.ends_with("_ref.csv")),
        };
        self.render("fmu.html.j2", context)
    }

    /// docs/INTERFACES.md: every model's tables, then every system's instances and connections.
    pub fn interfaces(&self, models: &[Interface], systems: &[System]) -> Result<String, String> {
        let tables: Vec<_> = models
            .iter()
            .map(|m| {
                context! {
                    m,
                    rows => m.vars.iter().map(|v| view::variable_row(m, v)).collect::<Vec<_>>(),
                    feedthrough => view::feedthrough(m).into_iter().filter(|r| !r.inputs.is_empty()).collect::<Vec<_>>(),
                }
            })
            .collect();
        let categories = log_category_rows(models);
        let systems: Vec<_> = systems
            .iter()
            .map(|s| context! { unconnected => s.unconnected_inputs(models), ..Value::from_serialize(s) })
            .collect();
        self.render("INTERFACES.md.j2", context! { models => tables, categories, systems })
    }

    fn render(&self, name: &str, context: Value) -> Result<String, String> {
        let template = self.env.get_template(name).map_err(|e| format!("{name}: {e:#}"))?;
        template.render(context).map_err(|e| format!("{name}: {e:#}"))
    }
}

/// The log categories of every model: one row per category, one description per model ("" when
/// the model does not declare it).
fn log_category_rows(models: &[Interface]) -> Vec<(String, Vec<String>)> {
    let mut names: Vec<String> = Vec::new();
    for m in models {
        for c in &m.log_categories {
            if !names.contains(&c.name) {
                names.push(c.name.clone());
            }
        }
    }
    names
        .into_iter()
        .map(|name| {
            let descriptions = models
                .iter()
                .map(|m| m.log_categories.iter().find(|c| c.name == name).map_or("", |c| &c.description).to_owned())
                .collect();
            (name, descriptions)
        })
        .collect()
}
