//! A minimal element tree over quick-xml: element names, attributes in document order and
//! children (text and comments are not needed to read a modelDescription or an SSD).

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attributes.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn element_from(start: &BytesStart, position: u64) -> Result<Element, String> {
    let name = AsRef::<str>::as_ref(&start.name()).to_owned();
    let mut attributes = Vec::new();
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| format!("byte {position}: bad attribute in <{name}>: {e}"))?;
        let key = AsRef::<str>::as_ref(&attribute.key).to_owned();
        // quick-xml tolerates a raw '<' in an attribute value; XML 1.0 (and every importer's
        // parser) does not, so refuse it here rather than ship an FMU nobody can read.
        if attribute.value.contains('<') {
            return Err(format!("byte {position}: unescaped '<' in the value of {key} in <{name}> (write &lt;)"));
        }
        let value = attribute
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|e| format!("byte {position}: bad value of {key} in <{name}>: {e}"))?
            .into_owned();
        attributes.push((key, value));
    }
    Ok(Element { name, attributes, children: Vec::new() })
}

/// Parses a whole document and returns its root element.
pub fn parse(text: &str) -> Result<Element, String> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let position = reader.buffer_position();
        match reader.read_event().map_err(|e| format!("byte {position}: {e}"))? {
            Event::Start(start) => stack.push(element_from(&start, position)?),
            Event::Empty(start) => {
                let element = element_from(&start, position)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::End(_) => {
                let element = stack.pop().ok_or_else(|| format!("byte {position}: unbalanced end tag"))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None => root = Some(element),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(format!("unclosed element <{}>", stack.last().map(|e| e.name.as_str()).unwrap_or("?")));
    }
    root.ok_or_else(|| "empty document".to_owned())
}
