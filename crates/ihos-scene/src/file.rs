//! The scene file: TOML, read with serde; unknown keys are errors, and every error is one line
//! naming the file, the line and the key. The schema is written once, in the user guide
//! (`docs/guide.md`, "Scene files"); the tests below parse its examples.

use std::path::{Path, PathBuf};

pub use ihos_core::shade::Light;
use ihos_core::{ClipPlanes, Plane};
use serde::Deserialize;
use serde::de::{self, Deserializer};

use crate::SceneError;
use crate::colormap::Colormap;

/// Where the data comes from: a file (relative paths taken from the scene file's folder) or a
/// built-in dataset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DataSpec {
    /// A `.vtu`, `.pvtu`, `.pvd`, MFEM `.mesh`, PyFR `.pyfrm` (with [`DataSpec::soln`]) or
    /// `.pyfrs` file (its mesh found beside it).
    pub file: Option<PathBuf>,
    /// A built-in dataset (`tangle`, `dg-flow`, `large`).
    pub builtin: Option<String>,
    /// The MFEM GridFunction of a `.mesh` file.
    pub gf: Option<PathBuf>,
    /// The PyFR solution (`.pyfrs`) of a `.pyfrm` file; a pattern (`run-*.pyfrs`) names a
    /// series ([`crate::series`]).
    pub soln: Option<PathBuf>,
    /// The step of a series (a `.pvd`'s, or of a pattern of solutions) to read; the first
    /// when `None`.
    pub step: Option<usize>,
    /// The field (point-data array, or a built-in's field); default the first.
    pub field: Option<String>,
    /// A vector field's component (index or magnitude).
    pub component: Option<ComponentSpec>,
    /// Read curved cells as their best affine fits (renderable, approximate geometry).
    pub allow_non_affine: bool,
}

impl DataSpec {
    /// The built-in dataset `name`, its first field.
    pub fn builtin(name: &str) -> Self {
        Self {
            builtin: Some(name.to_owned()),
            ..Self::default()
        }
    }

    /// The file `path` (`.vtu`, `.pvtu`, `.pvd`; a `.mesh` needs [`DataSpec::gf`] too), its
    /// first scalar field.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            file: Some(path.into()),
            ..Self::default()
        }
    }
}

/// A vector field's component.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComponentSpec {
    /// Component `i` (0-based).
    Index(usize),
    /// The Euclidean norm.
    Magnitude,
}

impl std::str::FromStr for ComponentSpec {
    type Err = String;

    /// An index (`0`, `1`, …) or `magnitude`, as the command line and the Python package give
    /// it; the error is `"x": expected a component index or "magnitude"`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "magnitude" => Ok(ComponentSpec::Magnitude),
            _ => s
                .parse()
                .map(ComponentSpec::Index)
                .map_err(|_| format!("\"{s}\": expected a component index or \"magnitude\"")),
        }
    }
}

/// The camera as the file gives it; what is missing comes from the default framing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraSpec {
    /// The eye.
    pub eye: Option<[f64; 3]>,
    /// The point looked at.
    pub target: Option<[f64; 3]>,
    /// The up direction.
    pub up: Option<[f64; 3]>,
    /// Perspective vertical field of view, degrees.
    pub fov: Option<f64>,
    /// Orthographic visible height.
    pub ortho: Option<f64>,
}

impl CameraSpec {
    /// `base` with what this gives in place of its own (a field of view makes it a
    /// perspective camera, a visible height an orthographic one).
    pub fn over(&self, base: ihos_core::Camera) -> ihos_core::Camera {
        let mut c = base;
        c.eye = self.eye.unwrap_or(c.eye);
        c.target = self.target.unwrap_or(c.target);
        c.up = self.up.unwrap_or(c.up);
        if let Some(fov_y) = self.fov {
            c.projection = ihos_core::Projection::Perspective { fov_y };
        }
        if let Some(height) = self.ortho {
            c.projection = ihos_core::Projection::Orthographic { height };
        }
        c
    }
}

/// Colouring a surface by a second field.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorBy {
    /// The field: a point-data array of the data file, a built-in's field, or for MFEM data a
    /// GridFunction file (relative to the scene file).
    pub field: String,
    /// A vector field's component.
    pub component: Option<ComponentSpec>,
    /// The colour map.
    pub colormap: Colormap,
    /// The values mapped to the ends of the colour map (default: the field's nodal range).
    pub range: Option<[f64; 2]>,
}

/// One isosurface.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// The isovalue.
    pub iso: f64,
    /// Its colour (RGB in `[0, 1]`; default: the palette's colour of its index).
    pub color: Option<[f64; 3]>,
    /// Opacity in `(0, 1]`; below 1 the surface is translucent.
    pub opacity: f64,
    /// Colour by a second field instead of `color`.
    pub color_by: Option<ColorBy>,
}

impl Surface {
    /// An opaque surface of `iso` in its palette colour.
    pub fn plain(iso: f64) -> Self {
        Self {
            iso,
            color: None,
            opacity: 1.0,
            color_by: None,
        }
    }
}

/// The effects a scene can ask for; all off by default except the colour bar (drawn only when
/// a surface is coloured by a field).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Effects {
    /// The domain's bounding box drawn.
    pub outline: bool,
    /// An axis triad (x red, y green, z blue) at the box's lowest corner.
    pub axes: bool,
    /// Shadows cast by the isosurfaces from the directional lights.
    pub shadows: bool,
    /// Element boundaries drawn on the surfaces.
    pub cell_edges: bool,
    /// The legend of a colour-by field.
    pub colorbar: bool,
}

impl Default for Effects {
    fn default() -> Self {
        Self {
            outline: false,
            axes: false,
            shadows: false,
            cell_edges: false,
            colorbar: true,
        }
    }
}

/// The `[method]` table: the method and the parameters of `ihos render`, each optional
/// (command-line flags override them).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSpec {
    /// `ihos`, `exact`, `certified` or `linear`.
    pub name: Option<ihos_core::Method>,
    /// `auto`, `cpu` or `gpu`.
    pub backend: Option<ihos_core::BackendChoice>,
    /// A parameter preset (`paper`, `paper-large`, `fast`).
    pub preset: Option<String>,
    /// n_s.
    pub ns: Option<u32>,
    /// n_i.
    pub ni: Option<u32>,
    /// n_N1.
    pub nn1: Option<u32>,
    /// ε1.
    pub eps1: Option<f64>,
    /// n_N2.
    pub nn2: Option<u32>,
    /// ε2.
    pub eps2: Option<f64>,
    /// s_q.
    pub sq: Option<f64>,
    /// `adaptive` or `fixed`.
    pub coverage: Option<ihos_core::Coverage>,
    /// FTLE quad sizing.
    pub ftle: Option<bool>,
    /// `quad` or `exact`.
    pub depth: Option<ihos_core::DepthMode>,
}

/// A scene, checked: what to load, how to look at it, what to draw. The default is the
/// scene of a plain `ihos render`: no data named, default camera and lights, no effects.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The scene file (for messages).
    pub path: PathBuf,
    /// The data.
    pub data: DataSpec,
    /// Image size in pixels.
    pub size: Option<(u32, u32)>,
    /// Background colour (RGB in `[0, 1]`); default ihos's dark grey.
    pub background: Option<[f64; 3]>,
    /// The camera.
    pub camera: CameraSpec,
    /// The isosurfaces (none: one at the middle of the field's range).
    pub surfaces: Vec<Surface>,
    /// Clip planes.
    pub clip: ClipPlanes,
    /// The lights (none: one headlight).
    pub lights: Vec<Light>,
    /// The effects.
    pub effects: Effects,
    /// The method and its parameters.
    pub method: MethodSpec,
}

// ---- the file's tables ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScene {
    data: DataTable,
    #[serde(default)]
    image: ImageTable,
    #[serde(default)]
    camera: CameraTable,
    #[serde(default)]
    surface: Vec<SurfaceTable>,
    #[serde(default)]
    clip: Vec<ClipTable>,
    #[serde(default)]
    light: Vec<LightTable>,
    #[serde(default)]
    effects: EffectsTable,
    #[serde(default)]
    method: MethodSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DataTable {
    file: Option<PathBuf>,
    builtin: Option<String>,
    gf: Option<PathBuf>,
    soln: Option<PathBuf>,
    field: Option<String>,
    component: Option<Component>,
    #[serde(default)]
    allow_non_affine: bool,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageTable {
    size: Option<Size>,
    background: Option<Rgb>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    eye: Option<Finite3>,
    target: Option<Finite3>,
    up: Option<Finite3>,
    fov: Option<f64>,
    ortho: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceTable {
    iso: Finite,
    color: Option<Rgb>,
    opacity: Option<Opacity>,
    color_by: Option<String>,
    component: Option<Component>,
    colormap: Option<Colormap>,
    range: Option<Range>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ClipTable {
    point: Finite3,
    normal: Finite3,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightTable {
    direction: Option<Finite3>,
    #[serde(default)]
    headlight: bool,
    intensity: Option<Intensity>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct EffectsTable {
    outline: Option<bool>,
    axes: Option<bool>,
    shadows: Option<bool>,
    cell_edges: Option<bool>,
    colorbar: Option<bool>,
}

// ---- values checked while they are read (the error then carries their position) ----

/// A finite number.
struct Finite(f64);
impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v.is_finite() {
            Ok(Self(v))
        } else {
            Err(de::Error::custom(format!("{v}: expected a finite number")))
        }
    }
}

/// Three finite numbers.
struct Finite3([f64; 3]);
impl<'de> Deserialize<'de> for Finite3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 3]>::deserialize(d)?;
        if v.iter().all(|x| x.is_finite()) {
            Ok(Self(v))
        } else {
            Err(de::Error::custom("expected three finite numbers"))
        }
    }
}

/// An RGB colour in `[0, 1]`.
struct Rgb([f64; 3]);
impl<'de> Deserialize<'de> for Rgb {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 3]>::deserialize(d)?;
        if v.iter().all(|x| (0.0..=1.0).contains(x)) {
            Ok(Self(v))
        } else {
            Err(de::Error::custom(
                "expected a colour [r, g, b] with each channel in [0, 1]",
            ))
        }
    }
}

/// An image size `[width, height]`, each side in `1..=8192`.
struct Size((u32, u32));
impl<'de> Deserialize<'de> for Size {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let [w, h] = <[u32; 2]>::deserialize(d)?;
        if (1..=8192).contains(&w) && (1..=8192).contains(&h) {
            Ok(Self((w, h)))
        } else {
            Err(de::Error::custom(
                "expected [width, height], each side 1..=8192",
            ))
        }
    }
}

/// An opacity in `(0, 1]`.
struct Opacity(f64);
impl<'de> Deserialize<'de> for Opacity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v > 0.0 && v <= 1.0 {
            Ok(Self(v))
        } else {
            Err(de::Error::custom(format!(
                "{v}: expected an opacity in (0, 1]"
            )))
        }
    }
}

/// A light's intensity, finite and non-negative.
struct Intensity(f64);
impl<'de> Deserialize<'de> for Intensity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f64::deserialize(d)?;
        if v >= 0.0 && v.is_finite() {
            Ok(Self(v))
        } else {
            Err(de::Error::custom(format!(
                "{v}: expected a non-negative intensity"
            )))
        }
    }
}

/// A value range `[lo, hi]`, `lo < hi`, finite.
struct Range([f64; 2]);
impl<'de> Deserialize<'de> for Range {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 2]>::deserialize(d)?;
        if v[0] < v[1] && v.iter().all(|x| x.is_finite()) {
            Ok(Self(v))
        } else {
            Err(de::Error::custom("expected [lo, hi] with lo < hi"))
        }
    }
}

/// `component = 0` or `component = "magnitude"`.
struct Component(ComponentSpec);
impl<'de> Deserialize<'de> for Component {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Index(u32),
            Name(String),
        }
        match Raw::deserialize(d)? {
            Raw::Index(i) => Ok(Self(ComponentSpec::Index(i as usize))),
            Raw::Name(n) => n.parse().map(Self).map_err(de::Error::custom),
        }
    }
}

// ---- reading ----

/// The line (1-based) of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The line of `key` in the `index`-th table named `table` (`[table]` or `[[table]]`), or of
/// the table's header where the key is missing; `None` without such a table.
fn locate(text: &str, table: &str, index: usize, key: &str) -> Option<usize> {
    let mut seen = 0usize;
    let mut header = None;
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            let name = t.trim_matches(|c| c == '[' || c == ']').trim();
            if header.is_some() {
                break; // past the table: the key is missing
            }
            if name == table {
                if seen == index {
                    header = Some(n + 1);
                }
                seen += 1;
            }
        } else if header.is_some() {
            let k = t.split('=').next().unwrap_or("").trim();
            if k == key {
                return Some(n + 1);
            }
        }
    }
    header
}

impl Scene {
    /// Reads and checks the scene file at `path`.
    ///
    /// # Errors
    /// One line: `FILE:LINE: message` naming the key, for a file that cannot be read, bad
    /// TOML, an unknown key, a value of the wrong kind or range, or keys that contradict each
    /// other.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses the scene `text` of the file `path` (relative paths in it are taken from the
    /// file's folder).
    ///
    /// # Errors
    /// As [`Scene::read`].
    pub fn parse(text: &str, path: &Path) -> Result<Self, SceneError> {
        Self::checked(text, path).map_err(SceneError::Invalid)
    }

    /// [`Scene::parse`], its message one line naming the file, the line and the key.
    fn checked(text: &str, path: &Path) -> Result<Self, String> {
        let file: FileScene = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| line_of(text, s.start));
            let message = e.message().lines().collect::<Vec<_>>().join(" ");
            // The line itself, when short, names the key (a value's error does not).
            let quoted = line
                .and_then(|l| text.lines().nth(l - 1))
                .map(str::trim)
                .filter(|l| !l.is_empty() && l.len() <= 80)
                .map(|l| format!(" (`{l}`)"))
                .unwrap_or_default();
            let line = line.map(|l| format!(":{l}")).unwrap_or_default();
            format!("{}{line}: {message}{quoted}", path.display())
        })?;
        let at = |table: &str, index: usize, key: &str, message: String| {
            let line = locate(text, table, index, key)
                .map(|l| format!(":{l}"))
                .unwrap_or_default();
            format!("{}{line}: [{table}] {key}: {message}", path.display())
        };
        let dir = path.parent().unwrap_or(Path::new(""));
        let resolve = |p: PathBuf| if p.is_absolute() { p } else { dir.join(p) };
        let d = file.data;
        match (&d.file, &d.builtin) {
            (Some(_), Some(_)) => {
                return Err(at(
                    "data",
                    0,
                    "builtin",
                    "give either file or builtin, not both".into(),
                ));
            }
            (None, None) => {
                return Err(at(
                    "data",
                    0,
                    "file",
                    "missing: give file = \"…\" or builtin = \"…\"".into(),
                ));
            }
            _ => {}
        }
        let data = DataSpec {
            file: d.file.map(resolve),
            builtin: d.builtin,
            gf: d.gf.map(resolve),
            soln: d.soln.map(resolve),
            step: None,
            field: d.field,
            component: d.component.map(|c| c.0),
            allow_non_affine: d.allow_non_affine,
        };
        let c = file.camera;
        if c.fov.is_some() && c.ortho.is_some() {
            return Err(at(
                "camera",
                0,
                "ortho",
                "give either fov or ortho, not both".into(),
            ));
        }
        if let Some(f) = c.fov.filter(|f| !(*f > 0.0 && *f < 180.0)) {
            return Err(at(
                "camera",
                0,
                "fov",
                format!("{f}: expected degrees in (0, 180)"),
            ));
        }
        if let Some(h) = c.ortho.filter(|h| !(*h > 0.0 && h.is_finite())) {
            return Err(at(
                "camera",
                0,
                "ortho",
                format!("{h}: expected a positive height"),
            ));
        }
        let camera = CameraSpec {
            eye: c.eye.map(|v| v.0),
            target: c.target.map(|v| v.0),
            up: c.up.map(|v| v.0),
            fov: c.fov,
            ortho: c.ortho,
        };
        let mut surfaces = Vec::new();
        for (k, s) in file.surface.into_iter().enumerate() {
            let color_by = match s.color_by {
                Some(field) => Some(ColorBy {
                    field,
                    component: s.component.map(|c| c.0),
                    colormap: s.colormap.unwrap_or_default(),
                    range: s.range.map(|r| r.0),
                }),
                None => {
                    for (key, given) in [
                        ("colormap", s.colormap.is_some()),
                        ("range", s.range.is_some()),
                        ("component", s.component.is_some()),
                    ] {
                        if given {
                            return Err(at("surface", k, key, "needs color_by".into()));
                        }
                    }
                    None
                }
            };
            if color_by.is_some() && s.color.is_some() {
                return Err(at(
                    "surface",
                    k,
                    "color",
                    "give either color or color_by, not both".into(),
                ));
            }
            surfaces.push(Surface {
                iso: s.iso.0,
                color: s.color.map(|c| c.0),
                opacity: s.opacity.map_or(1.0, |o| o.0),
                color_by,
            });
        }
        if surfaces.len() > ihos_core::MAX_SURFACES {
            return Err(at(
                "surface",
                0,
                "iso",
                format!(
                    "{} surfaces: at most {}",
                    surfaces.len(),
                    ihos_core::MAX_SURFACES
                ),
            ));
        }
        let mut planes = Vec::new();
        for (k, c) in file.clip.iter().enumerate() {
            if c.normal.0 == [0.0; 3] {
                return Err(at("clip", k, "normal", "must not be zero".into()));
            }
            planes.push(Plane {
                point: c.point.0,
                normal: c.normal.0,
            });
        }
        let clip = ClipPlanes::new(&planes).map_err(|e| at("clip", 0, "point", e.to_string()))?;
        let mut lights = Vec::new();
        for (k, l) in file.light.into_iter().enumerate() {
            let intensity = l.intensity.map_or(1.0, |i| i.0);
            lights.push(match (l.direction, l.headlight) {
                (Some(_), true) => {
                    return Err(at(
                        "light",
                        k,
                        "headlight",
                        "a headlight has no direction: give one of them".into(),
                    ));
                }
                (None, false) => {
                    return Err(at(
                        "light",
                        k,
                        "direction",
                        "missing: give direction = [x, y, z] or headlight = true".into(),
                    ));
                }
                (None, true) => Light::Headlight { intensity },
                (Some(d), false) => {
                    let n = ihos_core::vec3::normalize(d.0);
                    if d.0 == [0.0; 3] || n.iter().any(|x| !x.is_finite()) {
                        return Err(at("light", k, "direction", "must not be zero".into()));
                    }
                    Light::Directional {
                        direction: n,
                        intensity,
                    }
                }
            });
        }
        let e = file.effects;
        let effects = Effects {
            outline: e.outline.unwrap_or(false),
            axes: e.axes.unwrap_or(false),
            shadows: e.shadows.unwrap_or(false),
            cell_edges: e.cell_edges.unwrap_or(false),
            colorbar: e.colorbar.unwrap_or(true),
        };
        if effects.shadows
            && !lights
                .iter()
                .any(|l| matches!(l, Light::Directional { .. }))
        {
            return Err(at("effects", 0, "shadows", "needs a [[light]] with a direction (a headlight's shadows hide behind what it lights)".into()));
        }
        let choices = |key: &str, v: &Option<String>, allowed: &[&str]| match v {
            Some(v) if !allowed.contains(&v.as_str()) => Err(at(
                "method",
                0,
                key,
                format!("\"{v}\": choose from {}", allowed.join(", ")),
            )),
            _ => Ok(()),
        };
        choices("preset", &file.method.preset, &ihos_core::params::PRESETS)?;
        Ok(Self {
            path: path.to_owned(),
            data,
            size: file.image.size.map(|s| s.0),
            background: file.image.background.map(|b| b.0),
            camera,
            surfaces,
            clip,
            lights,
            effects,
            method: file.method,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, String> {
        Scene::parse(text, Path::new("dir/s.toml")).map_err(|e| e.to_string())
    }

    /// Components parse from an index or `magnitude`, in files as from the command line;
    /// anything else is an error naming what it takes.
    #[test]
    fn components_parse_from_an_index_or_magnitude() {
        assert_eq!("2".parse(), Ok(ComponentSpec::Index(2)));
        assert_eq!("magnitude".parse(), Ok(ComponentSpec::Magnitude));
        let e = "norm".parse::<ComponentSpec>().unwrap_err();
        assert_eq!(e, "\"norm\": expected a component index or \"magnitude\"");
        let file = "[data]\nbuiltin = \"dg-flow\"\ncomponent = \"norm\"\n";
        assert!(
            parse(file).unwrap_err().contains(&e),
            "{}",
            parse(file).unwrap_err()
        );
    }

    #[test]
    fn a_full_scene_reads_with_its_defaults() {
        let s = parse(
            r#"
[data]
file = "run.vtu"
field = "Density"
[image]
size = [320, 200]
background = [1.0, 1.0, 1.0]
[camera]
eye = [8.0, 6.0, -10.0]
fov = 40.0
[[surface]]
iso = 1.02
color = [0.85, 0.55, 0.3]
opacity = 0.5
[[surface]]
iso = 0.99
color_by = "Pressure"
colormap = "cividis"
[[clip]]
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
[[light]]
direction = [-1.0, -2.0, 1.0]
[effects]
outline = true
shadows = true
[method]
name = "ihos"
sq = 0.75
"#,
        )
        .unwrap();
        assert_eq!(s.data.file, Some(PathBuf::from("dir/run.vtu")));
        assert_eq!(s.size, Some((320, 200)));
        assert_eq!(s.surfaces.len(), 2);
        assert_eq!(s.surfaces[0].opacity, 0.5);
        let by = s.surfaces[1].color_by.as_ref().unwrap();
        assert_eq!(
            (by.field.as_str(), by.colormap),
            ("Pressure", Colormap::Cividis)
        );
        assert!(matches!(
            s.lights[0],
            Light::Directional { intensity: 1.0, .. }
        ));
        assert!(s.effects.outline && s.effects.shadows && s.effects.colorbar);
        assert!(!s.effects.cell_edges);
        assert_eq!(s.method.sq, Some(0.75));
    }

    /// The fenced ```` ```toml ```` blocks of `text`, each with the line its text starts on.
    fn toml_blocks(text: &str) -> Vec<(usize, String)> {
        let mut blocks = Vec::new();
        let mut open: Option<(usize, String)> = None;
        for (n, line) in text.lines().enumerate() {
            match open.as_mut() {
                None if line.trim() == "```toml" => open = Some((n + 2, String::new())),
                None => {}
                Some(_) if line.trim() == "```" => blocks.extend(open.take()),
                Some((_, body)) => {
                    body.push_str(line);
                    body.push('\n');
                }
            }
        }
        assert!(open.is_none(), "a ```toml block is not closed");
        blocks
    }

    /// The user guide's scene examples (`docs/guide.md`, the one full copy of the schema) are
    /// scene files the parser reads, and the schema's example means what the guide says.
    #[test]
    fn the_guide_s_scene_examples_parse() {
        const GUIDE: &str = include_str!("../../../docs/guide.md");
        let blocks = toml_blocks(GUIDE);
        assert!(
            blocks.len() >= 2,
            "docs/guide.md: {} ```toml blocks",
            blocks.len()
        );
        let scenes: Vec<Scene> = blocks
            .iter()
            .map(|(line, text)| parse(text).unwrap_or_else(|e| panic!("docs/guide.md:{line}: {e}")))
            .collect();
        // The schema's example is the one that reads a file.
        let schema = scenes
            .iter()
            .find(|s| s.data.file.is_some())
            .expect("the schema's example names a data file");
        assert_eq!(schema.data.file, Some(PathBuf::from("dir/run.vtu")));
        assert_eq!(schema.data.component, Some(ComponentSpec::Index(0)));
        assert_eq!(schema.size, Some((1024, 1024)));
        assert_eq!(schema.camera.fov, Some(40.0));
        let isos: Vec<f64> = schema.surfaces.iter().map(|s| s.iso).collect();
        assert_eq!(isos, [1.02, 0.99]);
        assert_eq!(schema.surfaces[0].opacity, 0.4);
        let by = schema.surfaces[1].color_by.as_ref().unwrap();
        assert_eq!(
            (by.field.as_str(), by.colormap, by.component, by.range),
            (
                "Pressure",
                Colormap::Viridis,
                Some(ComponentSpec::Magnitude),
                Some([0.9, 1.1])
            )
        );
        assert_eq!(schema.clip.planes().len(), 1);
        assert!(matches!(
            schema.lights[..],
            [Light::Directional { intensity: 1.0, .. }]
        ));
        assert!(schema.effects.colorbar && !schema.effects.shadows);
        assert_eq!(schema.method.name, Some(ihos_core::Method::Ihos));
        assert_eq!(schema.method.sq, Some(1.5));
        // The smallest scene: a built-in and one surface.
        assert!(
            scenes
                .iter()
                .any(|s| s.data.builtin.as_deref() == Some("tangle")
                    && s.surfaces.len() == 1
                    && s.surfaces[0].iso == 0.0)
        );
    }

    #[test]
    fn bad_scenes_give_one_line_naming_the_line_and_key() {
        let cases = [
            ("[data]\nbuiltin = \"tangle\"\ncolr = 1\n", ":3:", "colr"),
            (
                "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\ncolor = [2.0, 0.0, 0.0]\n",
                ":5:",
                "[0, 1]",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\nopacity = 0.0\n",
                ":5:",
                "opacity",
            ),
            ("[data]\n", ":1:", "file"),
            (
                "[data]\nbuiltin = \"tangle\"\nfile = \"x.vtu\"\n",
                ":2:",
                "builtin",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[effects]\nshadows = true\n",
                ":4:",
                "shadows",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[[clip]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n",
                ":5:",
                "zero",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[method]\nname = \"fast\"\n",
                ":4:",
                "name",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0.0\ncolormap = \"viridis\"\n",
                ":5:",
                "color_by",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[[surface]]\niso = 0\ncolor_by = \"p\"\ncolormap = \"jet\"\n",
                ":6:",
                "jet",
            ),
            (
                "[data]\nbuiltin = \"tangle\"\n[camera]\nfov = 200.0\n",
                ":4:",
                "fov",
            ),
            ("[data\nbuiltin = 1\n", ":1:", "s.toml"),
        ];
        for (text, line, word) in cases {
            let e = parse(text).unwrap_err();
            assert!(!e.contains('\n'), "one line: {e}");
            assert!(e.starts_with("dir/s.toml:"), "{e}");
            assert!(e.contains(line) && e.contains(word), "{text:?}: {e}");
        }
    }
}
