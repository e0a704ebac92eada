//! The one XML reader of the checkers (of `modelDescription.xml` here, of SSP archives in
//! build-fmu): a document read by quick-xml into a tree of [`Element`]s.

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// An XML element: its name as written (with its prefix), attributes (values unescaped and
/// normalized), children in order.
#[derive(Debug, Default, PartialEq)]
pub struct Element {
    pub name: String,
    pub attrs: HashMap<String, String>,
    pub children: Vec<Element>,
}

impl Element {
    /// The attribute `key`, or "" when it is absent.
    pub fn attr(&self, key: &str) -> &str {
        self.attrs.get(key).map(String::as_str).unwrap_or("")
    }

    /// The children named `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The first child named `name`.
    pub fn child<'a>(&'a self, name: &str) -> Option<&'a Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// Every element at the end of `path` (names of children, then of their children ...).
    pub fn all<'a>(&'a self, path: &'a [&'a str]) -> Box<dyn Iterator<Item = &'a Element> + 'a> {
        match path.split_first() {
            None => Box::new(std::iter::once(self)),
            Some((first, rest)) => Box::new(self.children_named(first).flat_map(|c| c.all(rest))),
        }
    }
}

fn open(e: &BytesStart) -> Result<Element, String> {
    let mut attrs = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("XML: {e}"))?;
        let value = a
            .normalized_value(quick_xml::XmlVersion::Explicit1_0)
            .map_err(|e| format!("XML: {e}"))?
            .into_owned();
        attrs.insert(a.key.as_ref().to_string(), value);
    }
    let name = e.name().as_ref().to_string();
    Ok(Element { name, attrs, children: Vec::new() })
}

/// The root element of the document `text`; an error names what is not well-formed.
pub fn parse(text: &str) -> Result<Element, String> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut stack = vec![Element::default()];
    loop {
        match reader.read_event().map_err(|e| format!("XML: {e}"))? {
            Event::Start(e) => stack.push(open(&e)?),
            Event::Empty(e) => {
                let element = open(&e)?;
                stack.last_mut().ok_or("XML: unbalanced")?.children.push(element);
            }
            Event::End(_) => {
                let element = stack.pop().ok_or("XML: unbalanced")?;
                stack.last_mut().ok_or("XML: unbalanced")?.children.push(element);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut document = stack.pop().filter(|_| stack.is_empty()).ok_or("XML: unclosed element")?;
    match document.children.len() {
        1 => Ok(document.children.remove(0)),
        0 => Err("XML: no root element".into()),
        n => Err(format!("XML: {n} root elements")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Attributes are unescaped, children kept in order, paths followed.
    #[test]
    fn a_document_reads_into_its_tree() {
        let root =
            parse(r#"<a x="1 &amp; 2"><b k="1"/><c><b k="2"/></c><b k="3"></b></a>"#).unwrap();
        assert_eq!(root.attr("x"), "1 & 2");
        let ks: Vec<&str> = root.children_named("b").map(|b| b.attr("k")).collect();
        assert_eq!(ks, ["1", "3"]);
        assert_eq!(root.all(&["c", "b"]).map(|b| b.attr("k")).collect::<Vec<_>>(), ["2"]);
        assert_eq!(root.attr("missing"), "");
    }

    /// What is not well-formed is refused with the reason.
    #[test]
    fn malformed_documents_are_refused() {
        for bad in ["", "<a>", "<a></b>", "<a/><b/>", "<a x='1' x='2'/>"] {
            assert!(parse(bad).is_err(), "{bad:?} was accepted");
        }
    }
}
