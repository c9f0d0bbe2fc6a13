//! [`Plan`]: the passes a scene needs and nothing else, each with the key that asked for it
//! and what it creates; and [`Ran`], what the renderer did when it ran them (measured).

use std::fmt;
use std::time::Duration;

use ihos_core::Method;

use crate::SceneError;
use crate::file::{Light, Scene};

/// A kind of pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassKind {
    /// The isosurfaces' samples (iHOS), active cells and BVH (exact), per isovalue set.
    Phase1,
    /// The frame: per pixel colour, depth, normal, cell and surface; with translucent
    /// surfaces, every crossing per pixel through the first opaque one (layers).
    Phase2,
    /// A second field read for colouring.
    ColorField,
    /// A directional light's shadow map: phase 2 from the light.
    Shadow,
    /// Surface colours, colour maps and the scene's lights (and shadows) per hit pixel.
    Shading,
    /// The background colour.
    Background,
    /// Element boundaries on the surfaces.
    CellEdges,
    /// The bounding box.
    Outline,
    /// The axis triad.
    Axes,
    /// The colour bar.
    Colorbar,
}

/// One planned pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedPass {
    /// Its kind.
    pub kind: PassKind,
    /// What it does.
    pub what: String,
    /// The scene key (or default) that asked for it.
    pub why: String,
    /// What it creates (buffers, pipelines, per-pixel work).
    pub creates: String,
}

/// The passes of one scene, in the order they run.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The passes.
    pub passes: Vec<PlannedPass>,
}

/// Whether the scene's lights are the default single headlight of intensity 1.
fn default_lights(lights: &[Light]) -> bool {
    lights.is_empty() || lights == [Light::Headlight { intensity: 1.0 }]
}

/// The lights a scene is lit by: its own, or one headlight.
pub fn lights_of(scene: &Scene) -> Vec<Light> {
    if scene.lights.is_empty() {
        vec![Light::Headlight { intensity: 1.0 }]
    } else {
        scene.lights.clone()
    }
}

impl Plan {
    /// The plan of `scene` rendered by `method` (iHOS on the GPU when `gpu`) at `size`.
    ///
    /// # Errors
    /// A translucent surface (opacity below 1) for a method that does not draw layers (the
    /// certified method, the linear baseline): one line naming the surface.
    pub fn new(
        scene: &Scene,
        method: Method,
        gpu: bool,
        size: (u32, u32),
    ) -> Result<Self, SceneError> {
        let gpu = gpu && method == Method::Ihos;
        let translucent = scene.surfaces.iter().position(|s| s.opacity < 1.0);
        if let Some(k) = translucent {
            if !matches!(method, Method::Ihos | Method::Exact) {
                return Err(SceneError::Invalid(format!(
                    "{}: [[surface]] {} opacity {}: translucent surfaces are drawn by the iHOS and exact methods only",
                    scene.path.display(),
                    k + 1,
                    scene.surfaces[k].opacity
                )));
            }
        }
        let mut passes = Vec::new();
        let mut add = |kind, what: String, why: String, creates: String| {
            passes.push(PlannedPass {
                kind,
                what,
                why,
                creates,
            });
        };
        let n = scene.surfaces.len().max(1);
        let mut surfaces = if scene.surfaces.is_empty() {
            "default: one surface at the middle of the field's range".to_owned()
        } else {
            format!("[[surface]] iso ×{n}")
        };
        let (p1, mut p2) = match method {
            Method::Ihos => (
                format!(
                    "phase 1 on the {}: seeds projected onto {n} isosurface(s)",
                    if gpu { "GPU" } else { "CPU" }
                ),
                format!(
                    "phase 2 on the {}: quads rasterised, fragments refined along view rays",
                    if gpu { "GPU" } else { "CPU" }
                ),
            ),
            Method::Exact => (
                "active cells and their BVH".to_owned(),
                "exact ray casting (root isolation per cell)".to_owned(),
            ),
            Method::Certified => (
                "phase 1 (CPU) and the exact renderer's BVH".to_owned(),
                "phase 2 (CPU), every hit verified, the rest traced exactly".to_owned(),
            ),
            Method::Linear => (
                "marching tetrahedra on each active cell's sub-cells".to_owned(),
                "ray casting the triangles".to_owned(),
            ),
        };
        add(
            PassKind::Phase1,
            p1,
            surfaces.clone(),
            match method {
                Method::Ihos if gpu => "sample buffers per (family, degree) batch".into(),
                Method::Ihos => "samples".into(),
                Method::Linear => "triangles".into(),
                _ => "a BVH over the active cells".into(),
            },
        );
        let (w, h) = size;
        let mut frame = format!("a {w}x{h} frame (colour, depth, normal, cell, surface)");
        if let Some(k) = translucent {
            p2.push_str(", keeping every crossing per pixel through the first opaque surface");
            frame.push_str(" and per pixel its layers, front to back");
            if gpu {
                frame.push_str(
                    "; depth peeling: a per-pixel peel buffer and up to 8 peel passes (phase2_fragment_peel pipelines)",
                );
            }
            surfaces.push_str(&format!("; [[surface]] {} opacity", k + 1));
        }
        let clip = scene.clip.planes().len();
        let why2 = if clip > 0 {
            frame.push_str(&match method {
                Method::Ihos if gpu => format!(
                    "; the clip test ({clip} plane(s)) compiled in: CLIPPED pipeline variants"
                ),
                Method::Ihos => {
                    format!("; the clip test ({clip} plane(s)) per quad and fragment")
                }
                _ => format!("; each ray searched only where {clip} plane(s) keep it"),
            });
            format!("{surfaces}; [[clip]] ×{clip}")
        } else {
            surfaces
        };
        add(PassKind::Phase2, p2, why2, frame);
        for (k, s) in scene.surfaces.iter().enumerate() {
            if let Some(by) = &s.color_by {
                add(
                    PassKind::ColorField,
                    format!("read field \"{}\" for surface {}", by.field, k + 1),
                    format!("[[surface]] {} color_by", k + 1),
                    "one polynomial per cell of the second field".into(),
                );
            }
        }
        let lights = lights_of(scene);
        if scene.effects.shadows {
            let side = crate::effects::shadow_side(size);
            for (k, l) in lights.iter().enumerate() {
                if matches!(l, Light::Directional { .. }) {
                    add(
                        PassKind::Shadow,
                        format!(
                            "shadow map of light {}: phase 2 from the light (surfaces reused)",
                            k + 1
                        ),
                        format!("[effects] shadows, [[light]] {} direction", k + 1),
                        format!(
                            "a {side}x{side} depth map ({:.1} MiB)",
                            (u64::from(side) * u64::from(side) * 8) as f64 / 1048576.0
                        ),
                    );
                }
            }
        }
        let coloured = scene
            .surfaces
            .iter()
            .any(|s| s.color.is_some() || s.color_by.is_some());
        if coloured
            || !default_lights(&scene.lights)
            || scene.effects.shadows
            || translucent.is_some()
        {
            let mut why = Vec::new();
            if translucent.is_some() {
                why.push("[[surface]] opacity");
            }
            if scene.surfaces.iter().any(|s| s.color.is_some()) {
                why.push("[[surface]] color");
            }
            if scene.surfaces.iter().any(|s| s.color_by.is_some()) {
                why.push("[[surface]] color_by");
            }
            if !default_lights(&scene.lights) {
                why.push("[[light]]");
            }
            if scene.effects.shadows {
                why.push("[effects] shadows");
            }
            let composite = if translucent.is_some() {
                ", layers composited front to back"
            } else {
                ""
            };
            add(
                PassKind::Shading,
                format!("shading with {} light(s){composite}", lights.len()),
                why.join(", "),
                "per hit pixel: base colour (and field value), lights, shadow lookups".into(),
            );
        }
        if scene.background.is_some() {
            add(
                PassKind::Background,
                "background colour".into(),
                "[image] background".into(),
                "per pixel without a hit".into(),
            );
        }
        if scene.effects.cell_edges {
            add(
                PassKind::CellEdges,
                "element boundaries on the surfaces".into(),
                "[effects] cell_edges".into(),
                "per hit pixel: a comparison of cell ids with two neighbours".into(),
            );
        }
        if scene.effects.outline {
            add(
                PassKind::Outline,
                "the domain's bounding box".into(),
                "[effects] outline".into(),
                "12 depth-tested lines".into(),
            );
        }
        if scene.effects.axes {
            add(
                PassKind::Axes,
                "axis triad".into(),
                "[effects] axes".into(),
                "3 depth-tested lines and their names".into(),
            );
        }
        if scene.effects.colorbar {
            if let Some((k, s)) = scene
                .surfaces
                .iter()
                .enumerate()
                .find(|(_, s)| s.color_by.is_some())
            {
                let by = s.color_by.as_ref().map(|b| b.field.as_str()).unwrap_or("");
                add(
                    PassKind::Colorbar,
                    format!("colour bar of \"{by}\""),
                    format!("[effects] colorbar, [[surface]] {} color_by", k + 1),
                    "a legend with five tick labels".into(),
                );
            }
        }
        Ok(Self { passes })
    }

    /// How many passes of `kind` the plan holds.
    pub fn count(&self, kind: PassKind) -> usize {
        self.passes.iter().filter(|p| p.kind == kind).count()
    }
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "render plan ({} passes):", self.passes.len())?;
        for (k, p) in self.passes.iter().enumerate() {
            writeln!(f, "  {}. {}", k + 1, p.what)?;
            writeln!(f, "     why: {}", p.why)?;
            writeln!(f, "     creates: {}", p.creates)?;
        }
        Ok(())
    }
}

/// What the renderer did for one pass, measured as it ran.
#[derive(Clone, Debug, PartialEq)]
pub struct Ran {
    /// The pass's kind.
    pub kind: PassKind,
    /// Its wall-clock time (phase 1 is zero when surfaces were reused; GPU pipeline creation
    /// is excluded, as in `ihos render`'s report).
    pub time: Duration,
    /// The buffers it allocated: name and bytes.
    pub buffers: Vec<(String, u64)>,
    /// Pixels it wrote (0 for passes that write none of the final image).
    pub pixels: usize,
}

/// The measured passes as a table: each pass's time and what it allocated.
pub fn report(ran: &[Ran]) -> String {
    let mut s = String::from("passes run:\n");
    for (k, r) in ran.iter().enumerate() {
        let bytes: u64 = r.buffers.iter().map(|b| b.1).sum();
        let made = if r.buffers.is_empty() {
            String::new()
        } else {
            format!(", allocated {:.1} MiB", bytes as f64 / 1048576.0)
        };
        let px = if r.pixels > 0 {
            format!(", {} pixels", r.pixels)
        } else {
            String::new()
        };
        s.push_str(&format!(
            "  {}. {:?}: {:.2?}{made}{px}\n",
            k + 1,
            r.kind,
            r.time
        ));
    }
    s
}
