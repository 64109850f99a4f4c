//! The model's section of docs/MODEL.md (the model as implemented), rendered into its FMU's
//! documentation page: one source for the repository's specification and the page an importer
//! reads. A section is marked in MODEL.md by the comment `<!-- fmu: <modelIdentifier> -->` on
//! the line before its `## ` heading and runs to the next `## ` heading.
//!
//! The page travels inside the FMU, away from the repository: a link into another document
//! becomes its text (with the target named), and the section's own headings get ids so that the
//! page's table of contents can point at them.

use pulldown_cmark::{html, CowStr, Event, HeadingLevel, Options, Parser, Tag, TagEnd};

/// The Markdown of the section of `model_md` marked for `model_identifier`, without its heading
/// line; and that heading's text.
pub fn section<'a>(model_md: &'a str, model_identifier: &str) -> Option<(&'a str, &'a str)> {
    let marker = format!("<!-- fmu: {model_identifier} -->");
    let start = model_md.find(&marker)? + marker.len();
    let rest = model_md[start..].trim_start_matches(['\r', '\n']);
    let (heading, body) = rest.split_once('\n')?;
    let heading = heading.strip_prefix("## ")?.trim();
    let end = body.find("\n## ").map_or(body.len(), |i| i + 1);
    // A horizontal rule that separates the next section belongs to neither.
    let body = body[..end].trim().trim_end_matches('-').trim_end();
    Some((heading, body))
}

/// A heading without its section number (`3. Shift controller` → `Shift controller`).
pub fn without_number(heading: &str) -> &str {
    let rest = heading.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.');
    if rest.len() < heading.len() && rest.starts_with(' ') {
        rest.trim_start()
    } else {
        heading
    }
}

/// A heading's id: lower case, words joined by `-` (`1.4 Clutch friction` → `1-4-clutch-friction`).
pub fn slug(text: &str) -> String {
    let words: Vec<String> =
        text.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(|w| w.to_lowercase()).collect();
    words.join("-")
}

/// One heading of the rendered section: its level (3, 4, …), id and text.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Heading {
    pub level: u8,
    pub id: String,
    pub text: String,
}

/// The section as HTML and its headings. Headings keep their Markdown level (`###` → h3: the
/// page's own sections are h2); links to other documents become text.
pub fn render(markdown: &str, id_prefix: &str) -> (String, Vec<Heading>) {
    let mut events: Vec<Event> = Parser::new_ext(markdown, Options::ENABLE_TABLES).collect();
    let headings = add_heading_ids(&mut events, id_prefix);
    let events = unlink(events);
    let mut out = String::new();
    html::push_html(&mut out, events.into_iter());
    (out, headings)
}

fn level_number(level: HeadingLevel) -> u8 {
    level as u8
}

/// Sets the id of every heading from its text and returns the headings.
fn add_heading_ids(events: &mut [Event], id_prefix: &str) -> Vec<Heading> {
    let mut headings = Vec::new();
    let mut i = 0;
    while i < events.len() {
        if let Event::Start(Tag::Heading { level, .. }) = &events[i] {
            let level = *level;
            let mut text = String::new();
            let mut j = i + 1;
            while j < events.len() && !matches!(events[j], Event::End(TagEnd::Heading(_))) {
                if let Event::Text(t) | Event::Code(t) = &events[j] {
                    text.push_str(t);
                }
                j += 1;
            }
            let id = format!("{id_prefix}{}", slug(&text));
            events[i] = Event::Start(Tag::Heading {
                level,
                id: Some(CowStr::from(id.clone())),
                classes: Vec::new(),
                attrs: Vec::new(),
            });
            headings.push(Heading { level: level_number(level), id, text });
            i = j;
        }
        i += 1;
    }
    headings
}

/// Links and images to other documents become their text, followed by the target in
/// parentheses when the text does not already name it.
fn unlink(events: Vec<Event>) -> Vec<Event> {
    let mut out = Vec::with_capacity(events.len());
    let mut targets: Vec<String> = Vec::new();
    let mut texts: Vec<String> = Vec::new();
    for event in events {
        match event {
            Event::Start(Tag::Link { dest_url, .. }) | Event::Start(Tag::Image { dest_url, .. }) => {
                targets.push(dest_url.into_string());
                texts.push(String::new());
            }
            Event::End(TagEnd::Link) | Event::End(TagEnd::Image) => {
                let (target, text) = (targets.pop().unwrap_or_default(), texts.pop().unwrap_or_default());
                let named = text.contains(target.trim_start_matches("../").split('#').next().unwrap_or(""));
                if !target.is_empty() && !named {
                    out.push(Event::Text(CowStr::from(format!(" ({target})"))));
                }
            }
            Event::Text(t) if !texts.is_empty() => {
                texts.last_mut().unwrap().push_str(&t);
                out.push(Event::Text(t));
            }
            Event::Code(t) if !texts.is_empty() => {
                texts.last_mut().unwrap().push_str(&t);
                out.push(Event::Code(t));
            }
            other => out.push(other),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "# Title\n\n<!-- fmu: A -->\n## 1. Model A (X §2)\n\nText [other doc](OTHER.md) and [OTHER.md](OTHER.md).\n\n### 1.1 Part\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n---\n## 2. Next\n\nnot A\n";

    #[test]
    fn the_marked_section_ends_at_the_next_section() {
        let (heading, body) = section(DOC, "A").unwrap();
        assert_eq!(heading, "1. Model A (X §2)");
        assert!(body.starts_with("Text") && body.ends_with("| 1 | 2 |"), "{body:?}");
        assert!(section(DOC, "B").is_none());
        assert_eq!(without_number(heading), "Model A (X §2)");
        assert_eq!(without_number("2.5 Numerics"), "Numerics");
        assert_eq!(without_number("Downshifts"), "Downshifts");
    }

    #[test]
    fn renders_tables_headings_with_ids_and_no_links() {
        let (_, body) = section(DOC, "A").unwrap();
        let (html, headings) = render(body, "model-");
        assert!(html.contains("<table>") && html.contains("<td>2</td>"), "{html}");
        assert!(html.contains("<h3 id=\"model-1-1-part\">1.1 Part</h3>"), "{html}");
        assert_eq!(headings.len(), 1);
        assert!(!html.contains("<a "), "{html}");
        assert!(html.contains("other doc (OTHER.md)") && !html.contains("OTHER.md (OTHER.md)"), "{html}");
    }
}
