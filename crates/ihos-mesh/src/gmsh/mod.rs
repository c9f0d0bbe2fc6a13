//! Gmsh's `.msh` files (formats 4.1, text or binary, and 2.2): high-order hexahedra, tetrahedra and
//! prisms (complete Lagrange elements of orders 1..=10, Gmsh's node order reproduced in
//! [`order`]) and a field from a view: `$NodeData` (the values at the nodes, interpolated by
//! each element's own Lagrange basis, exactly as Gmsh does) or `$ElementNodeData` with its
//! `$InterpolationScheme` (per element the coefficients of the scheme's monomial functions in
//! Gmsh's reference coordinates: the exact polynomial Gmsh stores). A view written at several
//! times (several blocks of one name) is a series of steps ([`steps`], [`read_step`]).
//!
//! Geometry: elements whose nodes lie on an affine map get it; the others are curved cells of
//! the element's order ([`crate::curved`]), or their best affine fits when allowed. Elements of
//! lower dimension (points, lines, faces) are skipped; pyramids, serendipity and other
//! incomplete elements and `$ElementData` are refused in one line naming the file and the line
//! (the byte, in binary files). Every count is checked against the lines left before anything is allocated
//! for it (each counted item takes a line of its own).

mod binary;
pub mod order;

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use crate::error::{Location, ReadError};
use crate::lines::Lines;
use crate::nodal::CellBuilder;
use crate::vtu::{Component, ReadOptions};
use crate::{Dataset, Shape};

/// The complete Lagrange volume elements: Gmsh's type numbers by order 1, 2, …
const TETS: [u32; 10] = [4, 11, 29, 30, 31, 71, 72, 73, 74, 75];
const HEXES: [u32; 9] = [5, 12, 92, 93, 94, 95, 96, 97, 98];
const PRISMS: [u32; 9] = [6, 13, 90, 91, 106, 107, 108, 109, 110];

/// A volume element type's shape and order; an error for the volume types ihos does not read;
/// `Ok(None)` for points, lines and faces.
fn element_type(t: u32) -> Result<Option<(Shape, u32)>, String> {
    for (shape, types) in [
        (Shape::Tetrahedron, &TETS[..]),
        (Shape::Hexahedron, &HEXES[..]),
        (Shape::Wedge, &PRISMS[..]),
    ] {
        if let Some(k) = types.iter().position(|&x| x == t) {
            return Ok(Some((shape, k as u32 + 1)));
        }
    }
    match t {
        7 | 14 | 19 | 118..=132 => Err(format!(
            "element type {t} is a pyramid, which ihos does not read"
        )),
        17 | 18 | 32 | 33 | 79..=83 | 99..=105 | 111..=117 | 137 => Err(format!(
            "element type {t} is a serendipity (incomplete) element: write complete ones (Mesh.SecondOrderIncomplete = 0)"
        )),
        _ => Ok(None),
    }
}

impl<'a> Lines<'a> {
    /// The next line's whitespace-separated numbers.
    fn row<T: std::str::FromStr>(&mut self, what: &str) -> Result<Vec<T>, ReadError> {
        let line = self.next(what)?;
        line.split_whitespace()
            .map(|t| t.parse::<T>())
            .collect::<Result<Vec<T>, _>>()
            .map_err(|_| {
                self.pos -= 1;
                self.err(format!("{what}: \"{line}\" is not a list of numbers"))
            })
    }

    /// The next line as exactly `n` numbers (at least `n` with `at_least`).
    fn fixed<T: std::str::FromStr>(
        &mut self,
        n: usize,
        at_least: bool,
        what: &str,
    ) -> Result<Vec<T>, ReadError> {
        let v = self.row(what)?;
        if v.len() < n || (!at_least && v.len() > n) {
            self.pos -= 1;
            return Err(self.err(format!("{what}: expected {n} numbers, found {}", v.len())));
        }
        Ok(v)
    }

    /// A count that the rest of the file can hold (each item a line of its own).
    fn fits(&self, n: u64, what: &str) -> Result<usize, ReadError> {
        let left = (self.lines.len() - self.pos) as u64;
        if n > 0 && left == 0 {
            return Err(self.err(format!("the file ends before its {what}")));
        }
        if n > left {
            return Err(self.err(format!("{what} {n}: more than the file holds")));
        }
        Ok(n as usize)
    }

    /// The next line's one number, a count of `items` ([`Lines::fits`]).
    fn counted(&mut self, what: &str, items: &str) -> Result<usize, ReadError> {
        let n = self.fixed::<u64>(1, false, what)?[0];
        self.fits(n, items)
    }

    /// Skips to the line after `$End<section>`.
    fn skip_section(&mut self, section: &str) -> Result<(), ReadError> {
        let end = format!("$End{section}");
        while self.next(&end)? != end {}
        Ok(())
    }
}

/// One `$NodeData` or `$ElementNodeData` block: a view's values at one time.
struct View {
    name: String,
    time: f64,
    components: usize,
    values: Values,
}

/// A view's values.
enum Values {
    /// At the nodes (by node tag).
    Nodes(HashMap<u64, Vec<f64>>),
    /// Per element (by element tag), the coefficients of the interpolation scheme named.
    Elements {
        scheme: String,
        values: HashMap<u64, Vec<f64>>,
    },
}

/// An `$InterpolationScheme`'s basis for one element family: `f_i = Σ_j coef[i][j] u^e_j`.
struct Basis {
    coef: Vec<f64>,
    exponents: Vec<[u32; 3]>,
}

/// A volume element: its line in the file, tag, shape, order and nodes.
struct Element {
    line: usize,
    tag: u64,
    shape: Shape,
    order: u32,
    nodes: Vec<u64>,
}

/// What a `.msh` file holds: node positions, volume elements, views, interpolation schemes
/// (by name, then by Gmsh's family number: 5 tetrahedron, 7 prism, 8 hexahedron).
struct Msh {
    nodes: HashMap<u64, [f64; 3]>,
    elements: Vec<Element>,
    data: Vec<View>,
    schemes: HashMap<String, HashMap<u32, Basis>>,
}

fn parse(name: &str, text: &str) -> Result<Msh, ReadError> {
    let mut l = Lines::new(name, text, None);
    if l.next("$MeshFormat")? != "$MeshFormat" {
        l.pos -= 1;
        return Err(l.err("not a Gmsh file: no $MeshFormat"));
    }
    let format = l.next("the format")?;
    let f: Vec<&str> = format.split_whitespace().collect();
    let version = match f.first().copied() {
        Some(v @ ("4.1" | "2.2")) => v,
        Some(v) => {
            l.pos -= 1;
            return Err(l.err(format!("format {v}: ihos reads .msh 4.1 and 2.2")));
        }
        None => return Err(l.err("no format version")),
    };
    if f.get(1) != Some(&"0") {
        l.pos -= 1;
        return Err(l.err(format!(
            "a binary .msh \"{format}\": ihos reads binary files of format 4.1 with 8-byte sizes, else ASCII (Mesh.Binary = 0)"
        )));
    }
    l.skip_section("MeshFormat")?;
    let mut msh = Msh {
        nodes: HashMap::new(),
        elements: Vec::new(),
        data: Vec::new(),
        schemes: HashMap::new(),
    };
    while l.pos < l.lines.len() {
        let head = l.next("a section")?;
        match head {
            "$Nodes" if version == "4.1" => nodes41(&mut l, &mut msh)?,
            "$Nodes" => nodes22(&mut l, &mut msh)?,
            "$Elements" if version == "4.1" => elements41(&mut l, &mut msh)?,
            "$Elements" => elements22(&mut l, &mut msh)?,
            "$NodeData" => {
                let d = view(&mut l, false)?;
                msh.data.push(d);
            }
            "$ElementNodeData" => {
                let d = view(&mut l, true)?;
                msh.data.push(d);
            }
            "$InterpolationScheme" => scheme(&mut l, &mut msh)?,
            "$ElementData" => {
                l.pos -= 1;
                return Err(l.err(
                    "ElementData (one value per element) is no polynomial: ihos reads $NodeData and $ElementNodeData",
                ));
            }
            s if s.starts_with('$') && !s.starts_with("$End") => l.skip_section(&s[1..])?,
            other => {
                l.pos -= 1;
                return Err(l.err(format!("\"{other}\": expected a section ($Name)")));
            }
        }
    }
    Ok(msh)
}

fn nodes41(l: &mut Lines, msh: &mut Msh) -> Result<(), ReadError> {
    let h = l.fixed::<u64>(4, false, "the $Nodes header")?;
    let blocks = l.fits(h[0], "entity blocks")?;
    l.fits(h[1], "nodes")?;
    for _ in 0..blocks {
        let b = l.fixed::<u64>(4, false, "a node block header")?;
        let (parametric, n) = (b[2] != 0, l.fits(b[3], "nodes in a block")?);
        let mut tags = Vec::with_capacity(n);
        for _ in 0..n {
            tags.push(l.fixed::<u64>(1, false, "a node tag")?[0]);
        }
        for tag in tags {
            let x = l.fixed::<f64>(3, parametric, "node coordinates")?;
            put_node(l, msh, tag, [x[0], x[1], x[2]])?;
        }
    }
    l.skip_section("Nodes")
}

fn nodes22(l: &mut Lines, msh: &mut Msh) -> Result<(), ReadError> {
    let n = l.counted("the node count", "nodes")?;
    for _ in 0..n {
        let v = l.fixed::<f64>(4, false, "a node (tag x y z)")?;
        if v[0] < 0.0 || v[0].fract() != 0.0 {
            l.pos -= 1;
            return Err(l.err(format!("node tag {} is not a tag", v[0])));
        }
        put_node(l, msh, v[0] as u64, [v[1], v[2], v[3]])?;
    }
    l.skip_section("Nodes")
}

fn put_node(l: &Lines, msh: &mut Msh, tag: u64, x: [f64; 3]) -> Result<(), ReadError> {
    if x.iter().any(|c| !c.is_finite()) {
        return Err(l.err(format!("node {tag} has a non-finite coordinate")));
    }
    if msh.nodes.insert(tag, x).is_some() {
        return Err(l.err(format!("node {tag} is given twice")));
    }
    Ok(())
}

fn elements41(l: &mut Lines, msh: &mut Msh) -> Result<(), ReadError> {
    let h = l.fixed::<u64>(4, false, "the $Elements header")?;
    let blocks = l.fits(h[0], "entity blocks")?;
    l.fits(h[1], "elements")?;
    for _ in 0..blocks {
        let b = l.fixed::<u64>(4, false, "an element block header")?;
        let (dim, n) = (b[0], l.fits(b[3], "elements in a block")?);
        let t = u32::try_from(b[2]).unwrap_or(u32::MAX);
        let kind = if dim == 3 {
            element_type(t).map_err(|e| {
                l.pos -= 1;
                l.err(e)
            })?
        } else {
            None
        };
        for _ in 0..n {
            let line = l.lines.get(l.pos).map(|x| x.0).unwrap_or(0);
            let v = l.fixed::<u64>(2, true, "an element")?;
            if let Some((shape, order)) = kind {
                element(l, msh, line, v[0], shape, order, &v[1..])?;
            } else if dim == 3 {
                l.pos -= 1;
                return Err(l.err(format!(
                    "element type {t} is not a volume element ihos knows"
                )));
            }
        }
    }
    l.skip_section("Elements")
}

fn elements22(l: &mut Lines, msh: &mut Msh) -> Result<(), ReadError> {
    let n = l.counted("the element count", "elements")?;
    for _ in 0..n {
        let line = l.lines.get(l.pos).map(|x| x.0).unwrap_or(0);
        let v = l.fixed::<u64>(3, true, "an element (tag type tags… nodes…)")?;
        let t = u32::try_from(v[1]).unwrap_or(u32::MAX);
        let tags = usize::try_from(v[2]).unwrap_or(usize::MAX);
        let kind = element_type(t).map_err(|e| {
            l.pos -= 1;
            l.err(e)
        })?;
        if let Some((shape, order)) = kind {
            let nodes = v.get(3 + tags.min(v.len())..).unwrap_or(&[]);
            element(l, msh, line, v[0], shape, order, nodes)?;
        }
    }
    l.skip_section("Elements")
}

fn element(
    l: &mut Lines,
    msh: &mut Msh,
    line: usize,
    tag: u64,
    shape: Shape,
    order: u32,
    nodes: &[u64],
) -> Result<(), ReadError> {
    let want = shape.family().count(order);
    if nodes.len() != want {
        l.pos -= 1;
        return Err(l.err(format!(
            "{} nodes for an order-{order} {shape:?} (needs {want})",
            nodes.len()
        )));
    }
    msh.elements.push(Element {
        line,
        tag,
        shape,
        order,
        nodes: nodes.to_vec(),
    });
    Ok(())
}

/// A view block's header: its string tags (the view's name, for element node data the
/// interpolation scheme's), its time, the components per value and the count of values.
struct Header {
    names: Vec<String>,
    time: f64,
    components: usize,
    count: u64,
}

/// The tags that open a `$NodeData` or `$ElementNodeData` block (`section`).
fn header(l: &mut Lines, section: &str) -> Result<Header, ReadError> {
    let strings = l.counted("the string tag count", "string tags")?;
    let mut names = Vec::with_capacity(strings);
    for _ in 0..strings {
        names.push(l.next("a string tag")?.trim_matches('"').to_owned());
    }
    let reals = l.counted("the real tag count", "real tags")?;
    let mut time = 0.0;
    for k in 0..reals {
        let t = l.fixed::<f64>(1, false, "a real tag")?[0];
        if k == 0 {
            time = t;
        }
    }
    let ints = l.counted("the integer tag count", "integer tags")?;
    let mut tags = Vec::with_capacity(ints);
    for _ in 0..ints {
        tags.push(l.fixed::<u64>(1, false, "an integer tag")?[0]);
    }
    if tags.len() < 3 {
        return Err(l.err(format!(
            "${section} needs 3 integer tags (step, components, count)"
        )));
    }
    let components = match tags[1] {
        c @ 1..=9 => c as usize,
        c => return Err(l.err(format!("{c} components per value"))),
    };
    Ok(Header {
        names,
        time,
        components,
        count: tags[2],
    })
}

/// The view of `header` and its `values` (by node tag, or with `per_element` by element tag).
fn finish_view(
    header: Header,
    per_element: bool,
    values: HashMap<u64, Vec<f64>>,
) -> Result<View, String> {
    let name = header.names.first().cloned().unwrap_or_default();
    let values = if per_element {
        let scheme = header.names.get(1).cloned().ok_or_else(|| {
            format!("view \"{name}\": $ElementNodeData without an interpolation scheme's name")
        })?;
        Values::Elements { scheme, values }
    } else {
        Values::Nodes(values)
    };
    Ok(View {
        name,
        time: header.time,
        components: header.components,
        values,
    })
}

/// A `$NodeData` block, or with `per_element` an `$ElementNodeData` block.
fn view(l: &mut Lines, per_element: bool) -> Result<View, ReadError> {
    let section = if per_element {
        "ElementNodeData"
    } else {
        "NodeData"
    };
    let h = header(l, section)?;
    let components = h.components;
    let n = l.fits(h.count, "values")?;
    let mut values = HashMap::with_capacity(n);
    for _ in 0..n {
        let v = l.row::<f64>("a value line")?;
        let tag = v.first().copied().unwrap_or(-1.0);
        if tag < 0.0 || tag.fract() != 0.0 {
            l.pos -= 1;
            return Err(l.err(format!("tag {tag} is not a tag")));
        }
        let values_of = if per_element {
            // Element tag, the count of values per component, then the values.
            let d = v.get(1).copied().unwrap_or(-1.0);
            let want = if d >= 1.0 && d.fract() == 0.0 {
                2 + d as usize * components
            } else {
                usize::MAX
            };
            if v.len() != want {
                l.pos -= 1;
                return Err(l.err(format!(
                    "element {tag}: {} numbers where its count {d} asks for {}",
                    v.len(),
                    if want == usize::MAX {
                        "a positive count".into()
                    } else {
                        want.to_string()
                    }
                )));
            }
            v[2..].to_vec()
        } else {
            if v.len() != 1 + components {
                l.pos -= 1;
                return Err(l.err(format!(
                    "node {tag}: {} values for a {components}-component view",
                    v.len() - 1
                )));
            }
            v[1..].to_vec()
        };
        values.insert(tag as u64, values_of);
    }
    l.skip_section(section)?;
    finish_view(h, per_element, values).map_err(|m| l.err(m))
}

/// An `$InterpolationScheme`: per element family, the coefficient and exponent matrices.
fn scheme(l: &mut Lines, msh: &mut Msh) -> Result<(), ReadError> {
    let name = l.next("the scheme's name")?.trim_matches('"').to_owned();
    let families = l.counted("the family count", "families")?;
    let mut bases = HashMap::new();
    for _ in 0..families {
        let family = l.fixed::<u32>(1, false, "a family")?[0];
        let matrices = l.counted("the matrix count", "matrices")?;
        let mut read = Vec::with_capacity(matrices);
        for _ in 0..matrices {
            let rc = l.fixed::<u64>(2, false, "a matrix's rows and columns")?;
            let r = l.fits(rc[0], "rows")?;
            let c = usize::try_from(rc[1]).unwrap_or(usize::MAX);
            if c == 0 || c > 1 << 12 {
                return Err(l.err(format!("a matrix of {c} columns")));
            }
            let mut m = Vec::with_capacity(r * c);
            for _ in 0..r {
                m.extend(l.fixed::<f64>(c, false, "a matrix row")?);
            }
            read.push((r, c, m));
        }
        // Volume families only: 5 tetrahedron, 7 prism, 8 hexahedron.
        if !matches!(family, 5 | 7 | 8) {
            continue;
        }
        let [(d, dc, coef), (de, three, exp), ..] = read.as_slice() else {
            return Err(l.err(format!(
                "family {family}: expected coefficient and exponent matrices"
            )));
        };
        if d != dc || de != d || *three != 3 {
            return Err(l.err(format!(
                "family {family}: a {d}×{dc} coefficient and a {de}×{three} exponent matrix"
            )));
        }
        let exponents = exp
            .chunks_exact(3)
            .map(|e| {
                let ok = e
                    .iter()
                    .all(|&x| (0.0..=10.0).contains(&x) && x.fract() == 0.0);
                ok.then(|| [e[0] as u32, e[1] as u32, e[2] as u32])
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| {
                l.err(format!(
                    "family {family}: exponents must be whole numbers 0..=10"
                ))
            })?;
        if coef.iter().any(|c| !c.is_finite()) {
            return Err(l.err(format!("family {family}: a non-finite coefficient")));
        }
        bases.insert(
            family,
            Basis {
                coef: coef.clone(),
                exponents,
            },
        );
    }
    l.skip_section("InterpolationScheme")?;
    msh.schemes.insert(name, bases);
    Ok(())
}

/// The steps (`$NodeData` blocks, in file order) of view `field` (default: the first view):
/// their times, and the view's name.
fn chosen<'m>(name: &str, msh: &'m Msh, field: Option<&str>) -> Result<Vec<&'m View>, ReadError> {
    let Some(first) = msh.data.first() else {
        return Err(ReadError::new(
            name,
            None,
            "no $NodeData or $ElementNodeData: ihos needs a view's field (saved with the mesh)",
        ));
    };
    let view = field.unwrap_or(&first.name);
    let blocks: Vec<&View> = msh.data.iter().filter(|d| d.name == view).collect();
    if blocks.is_empty() {
        let mut names: Vec<&str> = msh.data.iter().map(|d| d.name.as_str()).collect();
        names.dedup();
        return Err(ReadError::new(
            name,
            None,
            format!("no view \"{view}\" (views: {})", names.join(", ")),
        ));
    }
    Ok(blocks)
}

/// The times of the steps of view `opts.field` (default the first) in the `.msh` file `path`.
///
/// # Errors
/// As [`read`].
pub fn steps(path: &Path, opts: &ReadOptions) -> Result<Vec<f64>, ReadError> {
    let (name, bytes) = load(path)?;
    let msh = parse_bytes(&name, &bytes)?;
    Ok(chosen(&name, &msh, opts.field.as_deref())?
        .iter()
        .map(|d| d.time)
        .collect())
}

fn load(path: &Path) -> Result<(String, Vec<u8>), ReadError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ReadError::io(&name, &e))?;
    Ok((name, bytes))
}

/// The file's sections, from its text or, for a binary `.msh` 4.1, its bytes.
fn parse_bytes(name: &str, bytes: &[u8]) -> Result<Msh, ReadError> {
    let head = b"$MeshFormat\n4.1 1 8\n";
    if bytes.starts_with(head) {
        return binary::parse(name, bytes, head.len());
    }
    let text = std::str::from_utf8(bytes).map_err(|_| {
        ReadError::new(
            name,
            None,
            "neither text nor a binary .msh 4.1 (\"4.1 1 8\")",
        )
    })?;
    parse(name, text)
}

/// The `.msh` file `path` with the first step of view `opts.field` (default the first view).
///
/// # Errors
/// A [`ReadError`] naming the file and the line or element of the first problem.
pub fn read(path: &Path, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    read_step(path, 0, opts)
}

/// The `.msh` file `path` with step `step` of view `opts.field`.
///
/// # Errors
/// As [`read`]; a step past the view's last.
pub fn read_step(path: &Path, step: usize, opts: &ReadOptions) -> Result<Dataset, ReadError> {
    let (name, bytes) = load(path)?;
    read_bytes(&name, &bytes, step, opts)
}

/// [`read_step`] on the file's bytes (`name` for messages).
///
/// # Errors
/// As [`read_step`].
pub fn read_bytes(
    name: &str,
    bytes: &[u8],
    step: usize,
    opts: &ReadOptions,
) -> Result<Dataset, ReadError> {
    let msh = parse_bytes(name, bytes)?;
    let blocks = chosen(name, &msh, opts.field.as_deref())?;
    let data = blocks.get(step).ok_or_else(|| {
        ReadError::new(
            name,
            None,
            format!(
                "view \"{}\" has no step {step} (it has {})",
                blocks[0].name,
                blocks.len()
            ),
        )
    })?;
    let field = match (opts.component, data.components) {
        (Component::Scalar, 1) => data.name.clone(),
        (Component::Scalar, c) => {
            return Err(ReadError::new(
                name,
                None,
                format!(
                    "view \"{}\" has {c} components: choose one (or magnitude)",
                    data.name
                ),
            ));
        }
        (Component::Index(i), c) if i < c => format!("{}[{i}]", data.name),
        (Component::Index(i), c) => {
            return Err(ReadError::new(
                name,
                None,
                format!("component {i} requested of a {c}-component view"),
            ));
        }
        (Component::Magnitude, _) => format!("|{}|", data.name),
    };
    if msh.elements.is_empty() {
        return Err(ReadError::new(
            name,
            None,
            "no hexahedra, tetrahedra or prisms (a surface mesh?)",
        ));
    }
    let pick = |v: &[f64]| match opts.component {
        Component::Scalar => v[0],
        Component::Index(i) => v[i],
        Component::Magnitude => v.iter().map(|x| x * x).sum::<f64>().sqrt(),
    };
    let scheme = match &data.values {
        Values::Nodes(_) => None,
        Values::Elements { scheme, .. } => {
            if opts.component == Component::Magnitude {
                return Err(ReadError::new(
                    name,
                    None,
                    format!(
                        "view \"{}\": the magnitude of an interpolation scheme's vector is no polynomial: choose a component",
                        data.name
                    ),
                ));
            }
            Some(msh.schemes.get(scheme).ok_or_else(|| {
                ReadError::new(
                    name,
                    None,
                    format!(
                        "view \"{}\": no $InterpolationScheme \"{scheme}\"",
                        data.name
                    ),
                )
            })?)
        }
    };
    let mut builder = CellBuilder::default();
    let mut locals: HashMap<(Shape, u32), Vec<[f64; 3]>> = HashMap::new();
    let mut cells = Vec::with_capacity(msh.elements.len());
    let mut range = [f64::INFINITY, f64::NEG_INFINITY];
    for e in &msh.elements {
        let at = |m: String| {
            ReadError::new(
                name,
                Some(Location::Line(e.line)),
                format!("element {}: {m}", e.tag),
            )
        };
        let local: &Vec<[f64; 3]> = locals
            .entry((e.shape, e.order))
            .or_insert_with(|| order::gmsh_nodes(e.shape, e.order));
        let world = e
            .nodes
            .iter()
            .map(|n| {
                msh.nodes
                    .get(n)
                    .copied()
                    .ok_or_else(|| at(format!("node {n} is not in $Nodes")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let geometry = builder
            .geometry(
                e.shape,
                e.order,
                "gmsh",
                &|| local.clone(),
                &world,
                opts.allow_non_affine,
            )
            .map_err(|p| at(p.to_string()))?;
        let Sampled {
            degree,
            set,
            nodes,
            values,
        } = match (&data.values, scheme) {
            (Values::Nodes(at_nodes), _) => {
                let mut values = Vec::with_capacity(e.nodes.len());
                for &n in &e.nodes {
                    let v = at_nodes.get(&n).ok_or_else(|| {
                        at(format!("node {n} has no value in view \"{}\"", data.name))
                    })?;
                    let x = pick(v);
                    if !x.is_finite() {
                        return Err(at(format!("node {n}'s value is {x}")));
                    }
                    values.push(x);
                }
                Sampled {
                    degree: e.order,
                    set: "gmsh",
                    nodes: Cow::Borrowed(local),
                    values,
                }
            }
            (Values::Elements { values, .. }, Some(bases)) => {
                let v = values
                    .get(&e.tag)
                    .ok_or_else(|| at(format!("no values in view \"{}\"", data.name)))?;
                let family = match e.shape {
                    Shape::Tetrahedron => 5,
                    Shape::Wedge => 7,
                    Shape::Hexahedron => 8,
                };
                let basis = bases.get(&family).ok_or_else(|| {
                    at(format!(
                        "the interpolation scheme has no {:?} family",
                        e.shape
                    ))
                })?;
                let c = data.components;
                let coeffs: Vec<f64> = v.chunks_exact(c).map(pick).collect();
                scheme_values(e.shape, basis, &coeffs).map_err(at)?
            }
            (Values::Elements { .. }, None) => unreachable!("a scheme view has its scheme"),
        };
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(at(format!(
                "the field is {} at local point {:?}",
                values[i], nodes[i]
            )));
        }
        for &v in &values {
            range = [range[0].min(v), range[1].max(v)];
        }
        let cell = builder
            .nodal(
                e.shape,
                degree,
                geometry,
                set,
                || nodes.into_owned(),
                &values,
            )
            .map_err(|p| at(p.to_string()))?;
        cells.push(cell);
    }
    let mut counts: HashMap<(Shape, u32), usize> = HashMap::new();
    for e in &msh.elements {
        *counts.entry((e.shape, e.order)).or_default() += 1;
    }
    let mut kinds: Vec<String> = counts
        .iter()
        .map(|((s, o), n)| format!("{n} {s:?} of order {o}"))
        .collect();
    kinds.sort();
    Ok(Dataset {
        source: name.to_owned(),
        field,
        cells,
        field_range: range,
        fit_residual: builder.max_residual,
        geometry_deviation: builder.max_deviation,
        about: vec![format!(
            "Gmsh: {}; view \"{}\", step {step} of {}, t = {}",
            kinds.join(", "),
            data.name,
            blocks.len(),
            data.time
        )],
    })
}

/// An element's field from its interpolation-scheme coefficients `v` (`Σ_i v_i f_i`, each
/// `f_i` a sum of monomials in Gmsh's reference coordinates), sampled at the equispaced nodes
/// of the degree that holds it: what the cell's polynomial is fitted to, exactly.
fn scheme_values(shape: Shape, basis: &Basis, v: &[f64]) -> Result<Sampled<'static>, String> {
    let d = basis.exponents.len();
    if v.len() != d {
        return Err(format!("{} values for a scheme of {d} functions", v.len()));
    }
    let degree = basis
        .exponents
        .iter()
        .map(|e| match shape {
            Shape::Hexahedron => e[0].max(e[1]).max(e[2]),
            Shape::Tetrahedron => e[0] + e[1] + e[2],
            Shape::Wedge => (e[0] + e[1]).max(e[2]),
        })
        .max()
        .unwrap_or(0)
        .max(1);
    if !ihos_poly::is_supported_degree(degree) {
        return Err(format!(
            "the interpolation scheme's degree {degree} is outside 1..=10"
        ));
    }
    let nodes = crate::fit::equispaced_nodes(shape, degree);
    let values = nodes
        .iter()
        .map(|&x| {
            // Gmsh's reference coordinates of ihos's local point.
            let u = match shape {
                Shape::Hexahedron => x,
                Shape::Tetrahedron => x.map(|c| 0.5 * (c + 1.0)),
                Shape::Wedge => [0.5 * (x[0] + 1.0), 0.5 * (x[1] + 1.0), x[2]],
            };
            let monomials: Vec<f64> = basis
                .exponents
                .iter()
                .map(|e| (0..3).map(|a| u[a].powi(e[a] as i32)).product())
                .collect();
            (0..d)
                .map(|i| {
                    let row = &basis.coef[i * d..(i + 1) * d];
                    v[i] * row.iter().zip(&monomials).map(|(c, m)| c * m).sum::<f64>()
                })
                .sum()
        })
        .collect();
    Ok(Sampled {
        degree,
        set: "gmsh-scheme",
        nodes: Cow::Owned(nodes),
        values,
    })
}

/// An element's field at the nodes it is fitted at: the degree, the node set's name (for the
/// fitter cache), the nodes (local coordinates; copied only to make a fitter) and the values.
struct Sampled<'a> {
    degree: u32,
    set: &'static str,
    nodes: Cow<'a, [[f64; 3]]>,
    values: Vec<f64>,
}
