//! Binary `.msh` 4.1 (`4.1 1 8`): the same sections as the text format, with `$Nodes`,
//! `$Elements` and the values of `$NodeData` / `$ElementNodeData` in little-endian binary
//! (sizes as 8-byte integers, tags of data as 4-byte ones), the views' tags and
//! `$InterpolationScheme` as text. Every count is checked against the bytes left before
//! anything is allocated for it; errors name the byte offset.

use std::collections::HashMap;

use super::{Element, Msh, View, element_type, finish_view, header, scheme};
use crate::error::{Location, ReadError};
use crate::lines::Lines;

/// The nodes of Gmsh's point, line and face elements (dimension < 3), which binary blocks of
/// them must be stepped over by: `(type, nodes)`, from Gmsh 4.15's `getElementProperties`.
const LOWER_DIMENSION: [(u32, usize); 54] = [
    (1, 2),
    (2, 3),
    (3, 4),
    (8, 3),
    (9, 6),
    (10, 9),
    (15, 1),
    (16, 8),
    (20, 9),
    (21, 10),
    (22, 12),
    (23, 15),
    (24, 15),
    (25, 21),
    (26, 4),
    (27, 5),
    (28, 6),
    (36, 16),
    (37, 25),
    (38, 36),
    (39, 12),
    (40, 16),
    (41, 20),
    (42, 28),
    (43, 36),
    (44, 45),
    (45, 55),
    (46, 66),
    (47, 49),
    (48, 64),
    (49, 81),
    (50, 100),
    (51, 121),
    (52, 18),
    (53, 21),
    (54, 24),
    (55, 27),
    (56, 30),
    (57, 24),
    (58, 28),
    (59, 32),
    (60, 36),
    (61, 40),
    (62, 7),
    (63, 8),
    (64, 9),
    (65, 10),
    (66, 11),
    (84, 1),
    (85, 1),
    (86, 1),
    (87, 1),
    (88, 1),
    (89, 1),
];

/// A position in the file's bytes.
struct Cursor<'a> {
    name: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn err(&self, m: impl Into<String>) -> ReadError {
        ReadError::new(self.name, Some(Location::Byte(self.pos)), m)
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ReadError> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| self.err(format!("the file ends inside {what}")))?;
        let b = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(b)
    }

    fn u64(&mut self, what: &str) -> Result<u64, ReadError> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    fn i32(&mut self, what: &str) -> Result<i32, ReadError> {
        let b = self.take(4, what)?;
        Ok(i32::from_le_bytes(b.try_into().expect("4 bytes")))
    }

    fn f64(&mut self, what: &str) -> Result<f64, ReadError> {
        let b = self.take(8, what)?;
        Ok(f64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    /// A count of items of `size` bytes each that the bytes left can hold.
    fn count(&self, n: u64, size: usize, what: &str) -> Result<usize, ReadError> {
        let left = (self.bytes.len() - self.pos) as u64;
        if n.saturating_mul(size as u64) > left {
            return Err(self.err(format!("{what} {n}: more than the file holds")));
        }
        Ok(n as usize)
    }

    /// The next line of text (blank lines skipped), trimmed.
    fn line(&mut self, what: &str) -> Result<&'a str, ReadError> {
        loop {
            let rest = &self.bytes[self.pos..];
            if rest.is_empty() {
                return Err(self.err(format!("the file ends before {what}")));
            }
            let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
            let line = std::str::from_utf8(&rest[..end])
                .map_err(|_| self.err(format!("{what}: not text")))?
                .trim();
            self.pos += (end + 1).min(rest.len());
            if !line.is_empty() {
                return Ok(line);
            }
        }
    }

    /// Expects the line `$End<section>`.
    fn end(&mut self, section: &str) -> Result<(), ReadError> {
        let want = format!("$End{section}");
        let at = self.pos;
        let line = self.line(&want)?;
        if line != want {
            self.pos = at;
            return Err(self.err(format!("expected {want} after the binary data")));
        }
        Ok(())
    }

    /// Skips past the line `$End<section>` (binary data of sections ihos does not read
    /// included).
    fn skip(&mut self, section: &str) -> Result<(), ReadError> {
        let want = format!("\n$End{section}");
        let rest = &self.bytes[self.pos..];
        let at = rest
            .windows(want.len())
            .position(|w| w == want.as_bytes())
            .ok_or_else(|| self.err(format!("no $End{section}")))?;
        self.pos += at + 1;
        self.line(&want[1..]).map(|_| ())
    }

    /// The text lines up to `$End<section>`, as the text reader's lines (numbered from the
    /// section's start).
    fn text_section(&mut self, section: &str) -> Result<&'a str, ReadError> {
        let want = format!("$End{section}");
        let start = self.pos;
        let rest = &self.bytes[start..];
        let at = rest
            .windows(want.len())
            .position(|w| w == want.as_bytes())
            .ok_or_else(|| self.err(format!("no {want}")))?;
        let text = std::str::from_utf8(&rest[..at + want.len()])
            .map_err(|_| self.err(format!("${section}: not text")))?;
        self.pos = start + at + want.len();
        Ok(text)
    }
}

/// The binary file `bytes` (`name` in messages), its `$MeshFormat` line read.
pub(super) fn parse(name: &str, bytes: &[u8], format_end: usize) -> Result<Msh, ReadError> {
    let mut c = Cursor {
        name,
        bytes,
        pos: format_end,
    };
    match c.i32("the byte-order mark")? {
        1 => {}
        0x0100_0000 => {
            c.pos -= 4;
            return Err(
                c.err("a big-endian binary .msh: write it on a little-endian machine or as ASCII")
            );
        }
        _ => {
            c.pos -= 4;
            return Err(c.err("no byte-order mark (the integer 1) after \"4.1 1 8\""));
        }
    }
    c.end("MeshFormat")?;
    let mut msh = Msh {
        nodes: HashMap::new(),
        elements: Vec::new(),
        data: Vec::new(),
        schemes: HashMap::new(),
    };
    while c.pos < bytes.len() {
        let at = c.pos;
        let Ok(head) = c.line("a section") else { break };
        match head {
            "$Nodes" => nodes(&mut c, &mut msh)?,
            "$Elements" => elements(&mut c, &mut msh)?,
            "$NodeData" => {
                let v = view(&mut c, false)?;
                msh.data.push(v);
            }
            "$ElementNodeData" => {
                let v = view(&mut c, true)?;
                msh.data.push(v);
            }
            "$InterpolationScheme" => {
                let text = c.text_section("InterpolationScheme")?;
                let mut l = Lines::new(name, text, None);
                scheme(&mut l, &mut msh).map_err(|e| c.err(e.message))?;
            }
            "$ElementData" => {
                c.pos = at;
                return Err(c.err("ElementData (one value per element) is no polynomial: ihos reads $NodeData and $ElementNodeData"));
            }
            s if s.starts_with('$') && !s.starts_with("$End") => c.skip(&s[1..])?,
            other => {
                c.pos = at;
                return Err(c.err(format!("\"{other}\": expected a section ($Name)")));
            }
        }
    }
    Ok(msh)
}

fn nodes(c: &mut Cursor, msh: &mut Msh) -> Result<(), ReadError> {
    let blocks = c.u64("the $Nodes header")?;
    let blocks = c.count(blocks, 20, "entity blocks")?;
    for _ in 0..3 {
        c.u64("the $Nodes header")?;
    }
    for _ in 0..blocks {
        let dim = c.i32("a node block")?;
        c.i32("a node block")?;
        let parametric = c.i32("a node block")? != 0;
        let n = c.u64("a node block")?;
        let per = 3 + if parametric {
            dim.clamp(0, 3) as usize
        } else {
            0
        };
        let n = c.count(n, 8 * (1 + per), "nodes in a block")?;
        let mut tags = Vec::with_capacity(n);
        for _ in 0..n {
            tags.push(c.u64("a node tag")?);
        }
        for tag in tags {
            let mut x = [0.0; 3];
            for (k, v) in x.iter_mut().enumerate() {
                *v = c.f64("node coordinates")?;
                if !v.is_finite() {
                    return Err(c.err(format!("node {tag} has a non-finite coordinate {k}")));
                }
            }
            for _ in 3..per {
                c.f64("parametric coordinates")?;
            }
            if msh.nodes.insert(tag, x).is_some() {
                return Err(c.err(format!("node {tag} is given twice")));
            }
        }
    }
    c.end("Nodes")
}

fn elements(c: &mut Cursor, msh: &mut Msh) -> Result<(), ReadError> {
    let blocks = c.u64("the $Elements header")?;
    let blocks = c.count(blocks, 20, "entity blocks")?;
    for _ in 0..3 {
        c.u64("the $Elements header")?;
    }
    for _ in 0..blocks {
        let at = c.pos;
        let dim = c.i32("an element block")?;
        c.i32("an element block")?;
        let t = c.i32("an element block")?;
        let n = c.u64("an element block")?;
        let t = u32::try_from(t).unwrap_or(u32::MAX);
        let (kind, nodes) = if dim == 3 {
            match element_type(t) {
                Ok(Some((shape, order))) => (Some((shape, order)), shape.family().count(order)),
                Ok(None) => {
                    c.pos = at;
                    return Err(c.err(format!(
                        "element type {t} is not a volume element ihos knows"
                    )));
                }
                Err(e) => {
                    c.pos = at;
                    return Err(c.err(e));
                }
            }
        } else {
            let nodes = LOWER_DIMENSION
                .iter()
                .find(|(x, _)| *x == t)
                .map(|(_, k)| *k)
                .ok_or_else(|| c.err(format!("element type {t} of dimension {dim} is unknown")))?;
            (None, nodes)
        };
        let n = c.count(n, 8 * (1 + nodes), "elements in a block")?;
        for _ in 0..n {
            let tag = c.u64("an element")?;
            let mut v = Vec::with_capacity(nodes);
            for _ in 0..nodes {
                v.push(c.u64("an element's nodes")?);
            }
            if let Some((shape, order)) = kind {
                msh.elements.push(Element {
                    line: 0,
                    tag,
                    shape,
                    order,
                    nodes: v,
                });
            }
        }
    }
    c.end("Elements")
}

/// A binary `$NodeData` (`per_element`: `$ElementNodeData`) block: its tags as text, then the
/// values.
fn view(c: &mut Cursor, per_element: bool) -> Result<View, ReadError> {
    let section = if per_element {
        "ElementNodeData"
    } else {
        "NodeData"
    };
    // The tags: three counted groups of text lines.
    let start = c.pos;
    for _ in 0..3 {
        let k: usize = c
            .line("a tag count")?
            .parse()
            .map_err(|_| c.err("a tag count that is not a number"))?;
        c.count(k as u64, 2, "tags")?;
        for _ in 0..k {
            c.line("a tag")?;
        }
    }
    let text =
        std::str::from_utf8(&c.bytes[start..c.pos]).map_err(|_| c.err("tags that are not text"))?;
    let mut l = Lines::new(c.name, text, None);
    let h = header(&mut l, section).map_err(|e| c.err(e.message))?;
    let comps = h.components;
    let n = c.count(h.count, 4 + 8 * comps, "values")?;
    let mut values = HashMap::with_capacity(n);
    for _ in 0..n {
        let tag = c.i32("a value's tag")?;
        let tag = u64::try_from(tag).map_err(|_| c.err(format!("tag {tag} is not a tag")))?;
        let d = if per_element {
            let d = c.i32("an element's value count")?;
            usize::try_from(d)
                .ok()
                .filter(|&d| d > 0)
                .ok_or_else(|| c.err(format!("element {tag}: {d} values")))?
        } else {
            1
        };
        let k = c.count((d * comps) as u64, 8, "an element's values")?;
        let mut v = Vec::with_capacity(k);
        for _ in 0..k {
            v.push(c.f64("a value")?);
        }
        values.insert(tag, v);
    }
    c.end(section)?;
    finish_view(h, per_element, values).map_err(|m| c.err(m))
}
