//! The effects, applied to a rendered [`Frame`] (its per-pixel depth, normal, cell and surface
//! are a G-buffer, the same from every backend and method): lighting with the scene's lights
//! and shadow maps, surface colours and colour by a second field, the background, cell
//! edges, the outline and axis triad (depth tested against the surfaces), and the colour bar.

use ihos_core::constants::CELL_EDGE_SHADE;
use ihos_core::shade::lit;
use ihos_core::vec3::{add_scaled, dot, sub};
use ihos_core::{Camera, Frame, Mark, Projection};
use rayon::prelude::*;

use crate::colormap::Colormap;
use crate::file::Light;
use crate::font;
use crate::plan::PassKind;

/// An 8-bit colour of `c` (channels clamped to `[0, 1]`, rounded as a `Rgba8Unorm` target
/// stores them).
pub fn rgba(c: [f64; 3]) -> [u8; 4] {
    let q = c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8);
    [q[0], q[1], q[2], 255]
}

/// A directional light's view of the data, and the depth of the surfaces it sees.
pub struct ShadowMap {
    /// The light's orthographic camera.
    pub camera: Camera,
    /// The surfaces' distance from the light's eye plane per texel (infinite where none).
    pub depth: Vec<f64>,
    /// Texels a side.
    pub side: u32,
    /// A texel's world size.
    pub texel: f64,
}

/// The shadow map's side for an image of `size`: the larger side, within `256..=2048`.
pub fn shadow_side(size: (u32, u32)) -> u32 {
    size.0.max(size.1).clamp(256, 2048)
}

/// The orthographic camera of a light travelling along `direction` (unit) that sees the whole
/// bounding box `bounds` (its bounding sphere) from outside it.
pub fn light_camera(bounds: [[f64; 3]; 2], direction: [f64; 3]) -> Camera {
    let [lo, hi] = bounds;
    let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
    let diameter = ihos_mesh::affine::dist(lo, hi).max(f64::MIN_POSITIVE);
    // Up: the axis least parallel to the light.
    let axis = (0..3)
        .min_by(|&a, &b| direction[a].abs().total_cmp(&direction[b].abs()))
        .unwrap_or(0);
    let mut up = [0.0; 3];
    up[axis] = 1.0;
    Camera {
        eye: add_scaled(center, -diameter, direction),
        target: center,
        up,
        projection: Projection::Orthographic {
            height: 1.02 * diameter,
        },
    }
}

impl ShadowMap {
    /// The map of `frame`, rendered by `camera` (from [`light_camera`]), square.
    pub fn new(camera: Camera, frame: &Frame) -> Self {
        let height = match camera.projection {
            Projection::Orthographic { height } => height,
            Projection::Perspective { .. } => f64::NAN,
        };
        Self {
            camera,
            side: frame.width,
            texel: height / f64::from(frame.width),
            depth: frame.depth.clone(),
        }
    }

    /// The fraction of the 3×3 texels around `p` (a surface point whose normal makes an angle
    /// of cosine `cos` with the light) in which `p` is not behind the light's nearest surface:
    /// percentage-closer filtering, so shadow edges are a texel or two soft. The depth bias —
    /// two texels plus the depth change of a slope of that angle across 1.5 texels (the
    /// filter's reach) — keeps a surface from shadowing itself (acne) at any angle up to 83°
    /// from the light; beyond, the diffuse term is below 0.12 and the bias capped.
    pub fn visibility(&self, p: [f64; 3], cos: f64) -> f64 {
        let Some([px, py]) = self.camera.project(p, self.side, self.side) else {
            return 1.0;
        };
        let (forward, _, _) = self.camera.basis();
        let t = dot(sub(p, self.camera.eye), forward);
        let c = cos.abs().max(0.12);
        let tan = (1.0 - c * c).sqrt() / c;
        let bias = self.texel * (2.0 + 1.5 * tan);
        let (ix, iy) = (px.floor() as i64, py.floor() as i64);
        let side = i64::from(self.side);
        let mut lit = 0u32;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y) = ((ix + dx).clamp(0, side - 1), (iy + dy).clamp(0, side - 1));
                let d = self.depth[(y * side + x) as usize];
                lit += u32::from(t <= d + bias);
            }
        }
        f64::from(lit) / 9.0
    }
}

/// What the shading pass needs per surface: its base colour, or its colour map, field and
/// range.
pub enum Base<'a> {
    /// A plain colour.
    Color([f64; 3]),
    /// Colour by a field.
    Field {
        /// The colour map.
        colormap: Colormap,
        /// The field's per-cell polynomials.
        field: &'a crate::data::ColorField,
    },
}

/// How surfaces are shaded: each surface's base colour, the lights and their shadow maps
/// (`shadows[k]` for light `k`, `None` for unshadowed lights), and the cells the colour-by
/// fields are evaluated in.
pub struct Shading<'a> {
    /// The cells of the dataset.
    pub cells: &'a [ihos_mesh::Cell],
    /// Per surface (repeating), its base colour.
    pub bases: &'a [Base<'a>],
    /// The lights.
    pub lights: &'a [Light],
    /// Their shadow maps.
    pub shadows: &'a [Option<ShadowMap>],
}

impl Shading<'_> {
    /// The lit colour of a crossing of `surface` in `cell` at `p` (normal `n` facing the
    /// viewer) seen along the unit ray `dir`.
    pub fn color(
        &self,
        surface: u8,
        cell: u32,
        p: [f64; 3],
        n: [f64; 3],
        dir: [f64; 3],
    ) -> [f64; 3] {
        let base = match &self.bases[usize::from(surface) % self.bases.len()] {
            Base::Color(c) => *c,
            Base::Field { colormap, field } => {
                // A curved cell's local point by inverting its map (its affine guess where
                // that fails, which no hit of the cell's own should reach).
                let c = &self.cells[cell as usize];
                let local = c.local(p).unwrap_or_else(|| c.to_local.apply(p));
                let v = field.polys[cell as usize].value(local);
                let (lo, scale) = ihos_core::shade::colormap_scale(field.range);
                colormap.color((v - lo) * scale)
            }
        };
        let visible = |k: usize| match &self.shadows[k] {
            Some(map) => {
                let l = match self.lights[k] {
                    Light::Directional { direction, .. } => direction,
                    Light::Headlight { .. } => dir,
                };
                map.visibility(p, dot(n, l))
            }
            None => 1.0,
        };
        lit(base, n, dir, self.lights, visible)
    }
}

/// Shades every hit pixel of `frame` (seen by `camera`) with `shading`.
pub fn shade(frame: &mut Frame, camera: &Camera, shading: &Shading<'_>) {
    let (w, h) = (frame.width, frame.height);
    let view: &Frame = frame;
    let colors: Vec<Option<[u8; 4]>> = (0..view.depth.len())
        .into_par_iter()
        .map(|i| {
            if !view.hit(i) {
                return None;
            }
            let ray = camera.ray(i as u32 % w, i as u32 / w, w, h);
            let p = add_scaled(ray.origin, view.depth[i], ray.dir);
            let n = view.normal[i].map(f64::from);
            Some(rgba(shading.color(
                view.surface[i],
                view.cell[i],
                p,
                n,
                ray.dir,
            )))
        })
        .collect();
    for (i, c) in colors.into_iter().enumerate() {
        if let Some(c) = c {
            frame.color[i] = c;
        }
    }
}

/// Composites each pixel's `layers` front to back over `background` into `frame`'s colours:
/// `C = Σₖ αₖ cₖ Π_{j<k} (1 − αⱼ) + background · Πₖ (1 − αₖ)`, `cₖ` each crossing's lit colour
/// and `αₖ = opacity[surface]` (the list ends at the first opaque crossing).
pub fn composite(
    frame: &mut Frame,
    camera: &Camera,
    shading: &Shading<'_>,
    layers: &ihos_core::Layers,
    opacity: &[f64],
    background: [u8; 4],
) {
    let (w, h) = (frame.width, frame.height);
    let bg = [0, 1, 2].map(|c| f64::from(background[c]) / 255.0);
    let colors: Vec<Option<[u8; 4]>> = (0..frame.depth.len())
        .into_par_iter()
        .map(|i| {
            let px = layers.pixel(i);
            if px.is_empty() {
                return None;
            }
            let ray = camera.ray(i as u32 % w, i as u32 / w, w, h);
            let (mut acc, mut through) = ([0.0; 3], 1.0);
            for l in px {
                let p = add_scaled(ray.origin, l.t, ray.dir);
                let n = l.normal.map(f64::from);
                let c = shading.color(l.surface, l.cell, p, n, ray.dir);
                let a = opacity.get(usize::from(l.surface)).copied().unwrap_or(1.0);
                for k in 0..3 {
                    acc[k] += through * a * c[k].clamp(0.0, 1.0);
                }
                through *= 1.0 - a;
            }
            Some(rgba([0, 1, 2].map(|k| acc[k] + through * bg[k])))
        })
        .collect();
    for (i, c) in colors.into_iter().enumerate() {
        if let Some(c) = c {
            frame.color[i] = c;
        }
    }
}

/// Paints every pixel without a hit `background`.
pub fn background(frame: &mut Frame, background: [u8; 4]) {
    for i in 0..frame.depth.len() {
        if !frame.hit(i) {
            frame.color[i] = background;
        }
    }
}

/// The cell edges' continuity as a fraction of the data's diameter: a depth step between
/// neighbouring pixels up to this is a cell face on one surface, a larger one a silhouette.
pub const CELL_EDGE_CONTINUITY: f64 = 0.01;

/// Darkens the pixels where a surface crosses from one cell into the next: a hit pixel whose
/// right or lower neighbour shows the same surface in another cell at a depth within
/// `continuity` (a jump beyond it is a silhouette, not a cell face). Returns the pixels drawn.
pub fn cell_edges(frame: &mut Frame, continuity: f64) -> usize {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let mut edge = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !frame.hit(i) {
                continue;
            }
            let across = |j: usize| {
                frame.hit(j)
                    && frame.surface[j] == frame.surface[i]
                    && frame.cell[j] != frame.cell[i]
                    && (frame.depth[j] - frame.depth[i]).abs() <= continuity
            };
            edge[i] = (x + 1 < w && across(i + 1)) || (y + 1 < h && across(i + w));
        }
    }
    let mut n = 0;
    for (i, e) in edge.into_iter().enumerate() {
        if e {
            let dark = |c: u8| (f64::from(c) * CELL_EDGE_SHADE).round() as u8;
            let [r, g, b, a] = frame.color[i];
            frame.color[i] = [dark(r), dark(g), dark(b), a];
            n += 1;
        }
    }
    n
}

/// A colour that stands out against `background`: light grey on dark, dark grey on light.
pub fn contrast(background: [u8; 4]) -> [u8; 4] {
    let l = 0.2126 * f64::from(background[0])
        + 0.7152 * f64::from(background[1])
        + 0.0722 * f64::from(background[2]);
    if l > 127.0 {
        [40, 40, 40, 255]
    } else {
        [220, 220, 220, 255]
    }
}

/// The marks of the world segment `a`–`b` seen by `camera` in an image of `size`, `width`
/// pixels wide, appended to `marks`: each pixel once, at the segment's nearest distance
/// there (a line of one colour shows on a pixel wherever any of its points does), hidden
/// where a surface lies in front of it.
pub fn line(
    marks: &mut Vec<Mark>,
    camera: &Camera,
    (w, h): (u32, u32),
    [a, b]: [[f64; 3]; 2],
    color: [u8; 4],
    width: u32,
) {
    let (Some(pa), Some(pb)) = (camera.project(a, w, h), camera.project(b, w, h)) else {
        return;
    };
    let (forward, _, _) = camera.basis();
    let pixels = ((pb[0] - pa[0]).hypot(pb[1] - pa[1]) * 2.0).ceil() as usize + 1;
    let first = marks.len();
    for k in 0..=pixels.min(1 << 16) {
        let p = add_scaled(a, k as f64 / pixels as f64, sub(b, a));
        let Some([x, y]) = camera.project(p, w, h) else {
            continue;
        };
        // The depth convention of frames: along the unit ray from the eye (perspective) or
        // from the eye plane (orthographic).
        let t = match camera.projection {
            Projection::Perspective { .. } => ihos_mesh::affine::dist(p, camera.eye),
            Projection::Orthographic { .. } => dot(sub(p, camera.eye), forward),
        };
        let half = i64::from(width / 2);
        for dy in 0..i64::from(width) {
            for dx in 0..i64::from(width) {
                let (px, py) = (x.floor() as i64 + dx - half, y.floor() as i64 + dy - half);
                if px < 0 || py < 0 || px >= i64::from(w) || py >= i64::from(h) {
                    continue;
                }
                marks.push(Mark {
                    x: px as u32,
                    y: py as u32,
                    t,
                    color,
                });
            }
        }
    }
    // Each pixel once, at its nearest distance.
    let line = &mut marks[first..];
    line.sort_by(|m, n| (m.y, m.x).cmp(&(n.y, n.x)).then(m.t.total_cmp(&n.t)));
    let mut kept = first;
    for k in first..marks.len() {
        if kept == first || (marks[kept - 1].x, marks[kept - 1].y) != (marks[k].x, marks[k].y) {
            marks[kept] = marks[k];
            kept += 1;
        }
    }
    marks.truncate(kept);
}

/// The marks of `text` with its top-left corner at `(x0, y0)`, `scale` pixels per font pixel,
/// never hidden, in an image of `size`, appended to `marks`.
fn text(
    marks: &mut Vec<Mark>,
    (w, h): (u32, u32),
    text: &str,
    (x0, y0): (i64, i64),
    scale: u32,
    color: [u8; 4],
) {
    font::draw(text, x0, y0, scale, |x, y| {
        if (0..i64::from(w)).contains(&x) && (0..i64::from(h)).contains(&y) {
            marks.push(Mark {
                x: x as u32,
                y: y as u32,
                t: f64::NEG_INFINITY,
                color,
            });
        }
    });
}

/// The twelve edges of the box `[lo, hi]`.
pub fn box_edges([lo, hi]: [[f64; 3]; 2]) -> Vec<[[f64; 3]; 2]> {
    let corner = |k: usize| [0, 1, 2].map(|a| if k >> a & 1 == 1 { hi[a] } else { lo[a] });
    let mut out = Vec::new();
    for k in 0..8 {
        for a in 0..3 {
            if k >> a & 1 == 0 {
                out.push([corner(k), corner(k | 1 << a)]);
            }
        }
    }
    out
}

/// Line widths and text scales grow with the image: 1 up to 600 pixels high, then one more
/// per 600.
pub fn scale((_, h): (u32, u32)) -> u32 {
    h / 600 + 1
}

/// The colour bar's legend: its colour map, the field's range and name.
#[derive(Clone, Copy, Debug)]
pub struct Legend<'a> {
    /// The colour map.
    pub colormap: Colormap,
    /// The field's range, the bar's bottom and top.
    pub range: [f64; 2],
    /// The field's name, the bar's title.
    pub name: &'a str,
}

/// What the overlays of a frame are drawn from.
#[derive(Clone, Copy, Debug)]
pub struct Overlay<'a> {
    /// The frame's camera.
    pub camera: &'a Camera,
    /// The frame's size.
    pub size: (u32, u32),
    /// The data's bounding box.
    pub bounds: [[f64; 3]; 2],
    /// The colour of the outline and the colour bar's text ([`contrast`] of the background).
    pub ink: [u8; 4],
    /// The colour bar's legend, where a surface is coloured by a field.
    pub legend: Option<Legend<'a>>,
}

/// The overlay passes, in the order they are drawn (later ones over earlier ones).
pub const OVERLAYS: [PassKind; 3] = [PassKind::Outline, PassKind::Axes, PassKind::Colorbar];

/// The marks of overlay pass `kind` (one of [`OVERLAYS`]; none for another kind, and none
/// for the colour bar without a legend): the outline, the bounding box's twelve edges,
/// depth tested; the axis triad at the box's lowest corner, x red, y green, z blue, each a
/// quarter of the box's largest side, depth tested, named at its end; the colour bar at the
/// right edge, the map from bottom (low) to top (high) with five tick labels and the title.
pub fn overlay(kind: PassKind, o: &Overlay<'_>) -> Vec<Mark> {
    let mut marks = Vec::new();
    let s = scale(o.size);
    match kind {
        PassKind::Outline => {
            for e in box_edges(o.bounds) {
                line(&mut marks, o.camera, o.size, e, o.ink, s);
            }
        }
        PassKind::Axes => axes(&mut marks, o),
        PassKind::Colorbar => {
            if let Some(legend) = o.legend {
                colorbar(&mut marks, o.size, legend, o.ink);
            }
        }
        _ => {}
    }
    marks
}

/// The axis triad's marks (see [`overlay`]).
fn axes(marks: &mut Vec<Mark>, o: &Overlay<'_>) {
    let [lo, hi] = o.bounds;
    let len = 0.25 * (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    let colors = [[230, 60, 50, 255], [60, 190, 70, 255], [70, 120, 240, 255]];
    let s = scale(o.size);
    for (a, (color, name)) in colors.into_iter().zip(["x", "y", "z"]).enumerate() {
        let mut end = lo;
        end[a] += len;
        line(marks, o.camera, o.size, [lo, end], color, s + 1);
        let mut label = lo;
        label[a] += 1.15 * len;
        if let Some([x, y]) = o.camera.project(label, o.size.0, o.size.1) {
            let x0 = x as i64 - i64::from(font::text_width(name, s)) / 2;
            let y0 = y as i64 - i64::from(font::GLYPH_H * s) / 2;
            text(marks, o.size, name, (x0, y0), s, color);
        }
    }
}

/// Writes `text` in the frame's top-left corner, in a colour that stands out against the
/// corner's (a series' time, `ihos render --time … --label-time`). Returns the pixels drawn.
pub fn caption(frame: &mut Frame, label: &str) -> usize {
    let size = (frame.width, frame.height);
    let s = 2 * scale(size);
    let margin = i64::from(4 * s);
    let mut marks = Vec::new();
    text(
        &mut marks,
        size,
        label,
        (margin, margin),
        s,
        contrast(frame.color[0]),
    );
    frame.mark(&marks)
}

/// A tick label: enough decimals to tell ticks `step` apart, or scientific notation for very
/// large or small values.
pub fn tick_label(v: f64, step: f64) -> String {
    let big = v.abs().max(step.abs());
    if big >= 1e5 || (step.abs() < 1e-3 && v.abs() < 1e-2) {
        return format!("{v:.2e}");
    }
    let decimals = (-step.abs().log10().floor() + 1.0).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

/// The colour bar's marks (see [`overlay`]), its text in `ink`.
fn colorbar(marks: &mut Vec<Mark>, (w, h): (u32, u32), legend: Legend<'_>, ink: [u8; 4]) {
    let s = scale((w, h));
    let (w, h) = (i64::from(w), i64::from(h));
    let range = legend.range;
    let ticks: Vec<String> = (0..5)
        .map(|k| {
            tick_label(
                range[0] + (range[1] - range[0]) * f64::from(k) / 4.0,
                (range[1] - range[0]) / 4.0,
            )
        })
        .collect();
    let label_w = ticks
        .iter()
        .map(|t| font::text_width(t, s))
        .max()
        .unwrap_or(0) as i64;
    let bar_w = (h / 40).max(6);
    let margin = 6 * i64::from(s);
    let x0 = w - margin - label_w - margin / 2 - bar_w;
    let (y0, y1) = (h / 4, 3 * h / 4);
    let size = (w as u32, h as u32);
    let set = |marks: &mut Vec<Mark>, x: i64, y: i64, color: [u8; 4]| {
        if (0..w).contains(&x) && (0..h).contains(&y) {
            marks.push(Mark {
                x: x as u32,
                y: y as u32,
                t: f64::NEG_INFINITY,
                color,
            });
        }
    };
    for y in y0..=y1 {
        let c = rgba(
            legend
                .colormap
                .color((y1 - y) as f64 / (y1 - y0).max(1) as f64),
        );
        for x in x0..x0 + bar_w {
            set(marks, x, y, c);
        }
    }
    let glyph_h = i64::from(font::GLYPH_H * s);
    for (k, t) in ticks.iter().enumerate() {
        let y = y1 - (y1 - y0) * k as i64 / 4;
        for x in x0 + bar_w..x0 + bar_w + margin / 3 {
            set(marks, x, y, ink);
        }
        text(
            marks,
            size,
            t,
            (x0 + bar_w + margin / 2, y - glyph_h / 2),
            s,
            ink,
        );
    }
    let title_w = i64::from(font::text_width(legend.name, s));
    let tx = (x0 + bar_w / 2 - title_w / 2).min(w - title_w - 2).max(0);
    let ty = y0 - glyph_h - 2 * i64::from(s) - 4;
    text(marks, size, legend.name, (tx, ty), s, ink);
}

#[cfg(test)]
mod tests {
    use super::*;
    use ihos_core::constants::SHADE_AMBIENT;
    use ihos_core::shade::{palette_color, shade as core_shade};
    use ihos_core::vec3::normalize;

    #[test]
    fn one_headlight_shades_as_the_backends_do() {
        let mut rng = ihos_testkit::Rng::new(7);
        let lights = [Light::Headlight { intensity: 1.0 }];
        for k in 0..200 {
            let n = normalize([
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            ]);
            let d = normalize([
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            ]);
            let base = palette_color(k);
            assert_eq!(
                rgba(lit(base, n, d, &lights, |_| 1.0)),
                core_shade(base, n, d)
            );
        }
    }

    #[test]
    fn a_directional_light_lights_the_side_it_faces_and_shadow_removes_it() {
        let lights = [Light::Directional {
            direction: [0.0, 0.0, -1.0],
            intensity: 1.0,
        }];
        let base = [1.0, 0.5, 0.2];
        let up = lit(base, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], &lights, |_| 1.0);
        let down = lit(base, [0.0, 0.0, -1.0], [0.0, 0.0, 1.0], &lights, |_| 1.0);
        let shadowed = lit(base, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], &lights, |_| 0.0);
        assert!(up[0] > 0.9 && (down[0] - SHADE_AMBIENT).abs() < 1e-12);
        assert_eq!(shadowed, down);
    }

    #[test]
    fn layers_composite_front_to_back_over_the_background() {
        let camera = Camera::framing([[0.0; 3], [1.0; 3]]);
        let layer = |t: f64, surface: u8| ihos_core::Layer {
            t,
            normal: [0.0, 0.0, 1.0],
            cell: 0,
            surface,
        };
        let lights = [Light::Headlight { intensity: 0.0 }];
        let bases = [Base::Color([1.0, 0.0, 0.0]), Base::Color([0.0, 1.0, 0.0])];
        let shading = Shading {
            cells: &[],
            bases: &bases,
            lights: &lights,
            shadows: &[None],
        };
        let bg = [0, 0, 255, 255];
        let mut frame = Frame::new(2, 1, bg).unwrap();
        // Pixel 0: red at opacity 0.5 over green at 0.25, then the background; pixel 1: none.
        let layers =
            ihos_core::Layers::from_pixels(2, 1, vec![vec![layer(1.0, 0), layer(2.0, 1)], vec![]]);
        composite(&mut frame, &camera, &shading, &layers, &[0.5, 0.25], bg);
        let a = SHADE_AMBIENT;
        let want = rgba([0.5 * a, 0.5 * 0.25 * a, 0.5 * 0.75]);
        assert_eq!(frame.color, vec![want, bg]);
    }

    #[test]
    fn tick_labels_tell_ticks_apart() {
        assert_eq!(tick_label(0.975, 0.02), "0.975");
        assert_eq!(tick_label(1.0, 0.25), "1.00");
        assert_eq!(tick_label(-0.0, 0.5), "0.00");
        assert_eq!(tick_label(250000.0, 1000.0), "2.50e5");
        assert_eq!(tick_label(12.0, 5.0), "12.0");
    }

    #[test]
    fn a_box_has_twelve_edges_of_its_sides_lengths() {
        let e = box_edges([[0.0; 3], [1.0, 2.0, 3.0]]);
        assert_eq!(e.len(), 12);
        let total: f64 = e.iter().map(|[a, b]| ihos_mesh::affine::dist(*a, *b)).sum();
        assert!((total - 24.0).abs() < 1e-12);
    }
}
