//! A minimal XML reader for VTK's XML formats: elements, attributes, character data, comments
//! and declarations, plus VTK's `<AppendedData encoding="raw">` section, whose binary bytes
//! are not XML at all. Every node records its byte offset for error messages. Malformed input
//! gives an error with the offset, never a panic.

/// An element with its attributes, children and character data.
#[derive(Debug, Clone, Default)]
pub struct Element {
    /// Tag name.
    pub name: String,
    /// Attributes in document order.
    pub attrs: Vec<(String, String)>,
    /// Child elements.
    pub children: Vec<Element>,
    /// Byte range of the character data directly inside the element (all of it, between the
    /// start tag and the first child or the end tag).
    pub text: (usize, usize),
    /// Byte offset of the start tag.
    pub offset: usize,
}

impl Element {
    /// The value of attribute `key`.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The first child named `name`.
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// All children named `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// A parsed VTK XML document.
#[derive(Debug)]
pub struct Document {
    /// The root element.
    pub root: Element,
    /// The `<AppendedData>` payload: its `encoding` attribute and the byte range after the
    /// leading `_` up to `</AppendedData>`.
    pub appended: Option<(String, usize, usize)>,
}

/// A parse error at a byte offset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlError {
    /// Byte offset.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

fn err<T>(offset: usize, message: impl Into<String>) -> Result<T, XmlError> {
    Err(XmlError {
        offset,
        message: message.into(),
    })
}

fn find(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    if from > b.len() {
        return None;
    }
    b[from..]
        .windows(pat.len())
        .position(|w| w == pat)
        .map(|p| p + from)
}

fn rfind(b: &[u8], pat: &[u8]) -> Option<usize> {
    b.windows(pat.len()).rposition(|w| w == pat)
}

fn is_name_byte(c: u8) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, b'_' | b'-' | b'.' | b':')
}

/// Decodes the five predefined entities and numeric character references.
fn unescape(s: &str, offset: usize) -> Result<String, XmlError> {
    if !s.contains('&') {
        return Ok(s.to_owned());
    }
    let mut out = String::new();
    let mut rest = s;
    while let Some(p) = rest.find('&') {
        out.push_str(&rest[..p]);
        let end = rest[p..].find(';').ok_or(XmlError {
            offset,
            message: "unterminated entity".into(),
        })?;
        let ent = &rest[p + 1..p + end];
        let ch = match ent {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = ent
                    .strip_prefix("#x")
                    .map(|h| u32::from_str_radix(h, 16))
                    .or_else(|| ent.strip_prefix('#').map(str::parse::<u32>))
                    .and_then(Result::ok)
                    .and_then(char::from_u32);
                code.ok_or(XmlError {
                    offset,
                    message: format!("unknown entity &{ent};"),
                })?
            }
        };
        out.push(ch);
        rest = &rest[p + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Parses `bytes` as a VTK XML document.
///
/// # Errors
/// Any malformed markup, with its byte offset.
pub fn parse(bytes: &[u8]) -> Result<Document, XmlError> {
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut appended = None;
    let mut pos = 0;
    // Character data starts right after a start tag; recorded up to the next markup.
    let mut text_open: Option<usize> = None;
    while pos < bytes.len() {
        let Some(lt) = find(bytes, pos, b"<") else {
            if bytes[pos..].iter().any(|c| !c.is_ascii_whitespace()) && stack.is_empty() {
                return err(pos, "text after the root element");
            }
            break;
        };
        if let (Some(start), Some(top)) = (text_open.take(), stack.last_mut()) {
            top.text = (start, lt);
        }
        // Declarations, comments and doctype-like markup are skipped whole.
        const SKIPPED: [(&[u8], &[u8], &str); 3] = [
            (b"<?", b"?>", "unterminated <?"),
            (b"<!--", b"-->", "unterminated comment"),
            (b"<!", b">", "unterminated <!"),
        ];
        if let Some((_, close, what)) = SKIPPED
            .iter()
            .find(|(open, _, _)| bytes[lt..].starts_with(open))
        {
            pos = find(bytes, lt, close).ok_or(XmlError {
                offset: lt,
                message: (*what).into(),
            })? + close.len();
            continue;
        }
        if bytes[lt..].starts_with(b"</") {
            let gt = find(bytes, lt, b">").ok_or(XmlError {
                offset: lt,
                message: "unterminated end tag".into(),
            })?;
            let name = String::from_utf8_lossy(&bytes[lt + 2..gt])
                .trim()
                .to_owned();
            let Some(el) = stack.pop() else {
                return err(lt, format!("unexpected </{name}>"));
            };
            if el.name != name {
                return err(
                    lt,
                    format!(
                        "</{name}> closes <{}> opened at byte {}",
                        el.name, el.offset
                    ),
                );
            }
            attach(&mut stack, &mut root, el, lt)?;
            pos = gt + 1;
            continue;
        }
        // Start tag.
        let mut p = lt + 1;
        while p < bytes.len() && is_name_byte(bytes[p]) {
            p += 1;
        }
        if p == lt + 1 {
            return err(lt, "expected a tag name after <");
        }
        let mut el = Element {
            name: String::from_utf8_lossy(&bytes[lt + 1..p]).into_owned(),
            offset: lt,
            ..Element::default()
        };
        let self_closing;
        loop {
            while p < bytes.len() && bytes[p].is_ascii_whitespace() {
                p += 1;
            }
            match bytes.get(p) {
                None => return err(lt, format!("unterminated <{}>", el.name)),
                Some(b'>') => {
                    self_closing = false;
                    p += 1;
                    break;
                }
                Some(b'/') if bytes.get(p + 1) == Some(&b'>') => {
                    self_closing = true;
                    p += 2;
                    break;
                }
                Some(_) => {
                    let ks = p;
                    while p < bytes.len() && is_name_byte(bytes[p]) {
                        p += 1;
                    }
                    if ks == p {
                        return err(p, format!("bad attribute in <{}>", el.name));
                    }
                    let key = String::from_utf8_lossy(&bytes[ks..p]).into_owned();
                    while p < bytes.len() && bytes[p].is_ascii_whitespace() {
                        p += 1;
                    }
                    if bytes.get(p) != Some(&b'=') {
                        return err(p, format!("attribute {key} has no value"));
                    }
                    p += 1;
                    while p < bytes.len() && bytes[p].is_ascii_whitespace() {
                        p += 1;
                    }
                    let Some(&q) = bytes.get(p).filter(|&&q| q == b'"' || q == b'\'') else {
                        return err(p, format!("attribute {key} value is not quoted"));
                    };
                    let close = find(bytes, p + 1, &[q]).ok_or(XmlError {
                        offset: p,
                        message: format!("unterminated value of {key}"),
                    })?;
                    let raw = String::from_utf8_lossy(&bytes[p + 1..close]);
                    el.attrs.push((key, unescape(&raw, p)?));
                    p = close + 1;
                }
            }
        }
        if el.name == "AppendedData" && !self_closing {
            let encoding = el.attr("encoding").unwrap_or("raw").to_owned();
            let end = rfind(bytes, b"</AppendedData>")
                .filter(|&e| e >= p)
                .ok_or(XmlError {
                    offset: lt,
                    message: "<AppendedData> without </AppendedData>".into(),
                })?;
            let underscore = find(bytes, p, b"_").filter(|&u| u < end).ok_or(XmlError {
                offset: p,
                message: "<AppendedData> data does not start with '_'".into(),
            })?;
            appended = Some((encoding, underscore + 1, end));
            attach(&mut stack, &mut root, el, lt)?;
            pos = end + b"</AppendedData>".len();
            continue;
        }
        if self_closing {
            attach(&mut stack, &mut root, el, lt)?;
        } else {
            stack.push(el);
            text_open = Some(p);
        }
        pos = p;
    }
    if let Some(open) = stack.last() {
        return err(
            bytes.len(),
            format!(
                "file ends inside <{}> opened at byte {}",
                open.name, open.offset
            ),
        );
    }
    let root = root.ok_or(XmlError {
        offset: 0,
        message: "no root element".into(),
    })?;
    Ok(Document { root, appended })
}

fn attach(
    stack: &mut [Element],
    root: &mut Option<Element>,
    el: Element,
    at: usize,
) -> Result<(), XmlError> {
    match stack.last_mut() {
        Some(parent) => parent.children.push(el),
        None if root.is_none() => *root = Some(el),
        None => return err(at, "a second root element"),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_elements_attributes_text_and_raw_appended_data() {
        let doc = b"<?xml version=\"1.0\"?>\n<!-- c --><VTKFile a='1' b=\"x &amp; y\">\n<Piece><DataArray format=\"ascii\">1 2 3</DataArray><Empty/></Piece>\n<AppendedData encoding=\"raw\">\n_\x00\x01<\xff</AppendedData>\n</VTKFile>\n";
        let d = parse(doc).unwrap();
        assert_eq!(d.root.name, "VTKFile");
        assert_eq!(d.root.attr("b"), Some("x & y"));
        let arr = d.root.child("Piece").unwrap().child("DataArray").unwrap();
        assert_eq!(&doc[arr.text.0..arr.text.1], b"1 2 3");
        let (enc, s, e) = d.appended.unwrap();
        assert_eq!((enc.as_str(), &doc[s..e]), ("raw", &b"\x00\x01<\xff"[..]));
    }

    #[test]
    fn malformed_markup_is_an_error_with_offset() {
        for (doc, offset) in [
            (&b"<A><B></A>"[..], 6),
            (b"<A x=1></A>", 5),
            (b"<A>", 3),
            (b"</A>", 0),
            (b"<A></A><B/>", 7),
            (b"<A x=\"&bogus;\"/>", 5),
        ] {
            let e = parse(doc).unwrap_err();
            assert_eq!(e.offset, offset, "{}: {e:?}", String::from_utf8_lossy(doc));
        }
    }
}
