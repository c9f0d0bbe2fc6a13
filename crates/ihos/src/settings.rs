//! Settings resolution, written once for every front end: a parameter preset, then the scene
//! file, then the caller's [`Overrides`] (the CLI's flags, the viewer's, a program's), each
//! deciding only what the ones after it leave unset. [`Settings::resolve`] gives the result
//! without the data; [`crate::Job::open`] loads the data and frames the camera.

use std::path::Path;

use ihos_core::{BackendChoice, Camera, Coverage, DepthMode, Method, Params, params::PRESETS};
use ihos_scene::file::CameraSpec;
use ihos_scene::{DataSpec, Scene, Surface};

use crate::Error;

/// The built-in dataset rendered when neither the overrides nor a scene name data.
pub const DEFAULT_BUILTIN: &str = "dg-flow";

/// The settings a caller gives over the scene file; `None` (or empty) leaves the choice to
/// the scene, then to the preset and the defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// The data. Without a file or a built-in, its field, GridFunction and component apply to
    /// the default built-in ([`DEFAULT_BUILTIN`]) when there is no scene, and are an error
    /// with a scene (whose `[data]` names the field).
    pub data: Option<DataSpec>,
    /// Isovalues: the scene's surfaces take them in order (kept colours and effects), extra
    /// ones are plain surfaces, and surfaces beyond them are dropped.
    pub iso: Vec<f64>,
    /// Image size.
    pub size: Option<(u32, u32)>,
    /// The method.
    pub method: Option<Method>,
    /// Where it runs.
    pub backend: Option<BackendChoice>,
    /// A parameter preset ([`PRESETS`]).
    pub preset: Option<String>,
    /// `n_s`.
    pub n_s: Option<u32>,
    /// `n_i`.
    pub n_i: Option<u32>,
    /// `n_N1`.
    pub n_n1: Option<u32>,
    /// `ε1`.
    pub eps1: Option<f64>,
    /// `n_N2`.
    pub n_n2: Option<u32>,
    /// `ε2`.
    pub eps2: Option<f64>,
    /// `s_q`.
    pub s_q: Option<f64>,
    /// Seed placement.
    pub coverage: Option<Coverage>,
    /// FTLE quad sizing.
    pub ftle: Option<bool>,
    /// Phase 2's depth test.
    pub depth: Option<DepthMode>,
    /// The linearised baseline's sub-cells a side (`K`, default 4).
    pub subdiv: Option<u32>,
    /// Camera keys; a projection (`fov` or `ortho`) given here replaces the scene's.
    pub camera: CameraSpec,
}

/// The settings resolved, before the data is loaded.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The scene, with the overrides' data and isovalues applied.
    pub scene: Scene,
    /// Image size.
    pub size: (u32, u32),
    /// The method's parameters, with the scene's clip planes.
    pub params: Params,
    /// The method.
    pub method: Method,
    /// Where it runs.
    pub backend: BackendChoice,
    /// Phase 2's depth test.
    pub depth: DepthMode,
    /// The linearised baseline's sub-cells a side.
    pub subdiv: u32,
    /// The camera keys, the overrides' over the scene's (framed by the data when loaded).
    pub camera: CameraSpec,
}

/// The linearised baseline's default sub-cells a side.
pub const DEFAULT_SUBDIV: u32 = 4;

impl Settings {
    /// Resolves `overrides` over the scene file `scene` (none: a plain scene) over the preset;
    /// `size` is the image size when neither gives one.
    ///
    /// # Errors
    /// An unreadable or invalid scene file (one line naming the file, line and key), an
    /// unknown preset, a parameter out of range, a field named without its data.
    pub fn resolve(
        scene: Option<&Path>,
        overrides: &Overrides,
        size: (u32, u32),
    ) -> Result<Self, Error> {
        let scene = match scene {
            Some(path) => Scene::read(path)?,
            None => Scene::default(),
        };
        Self::resolve_scene(scene, overrides, size)
    }

    /// [`Settings::resolve`] over a scene already read (e.g. parsed from text:
    /// [`Scene::parse`]).
    ///
    /// # Errors
    /// As [`Settings::resolve`], but for reading the scene.
    pub fn resolve_scene(
        mut scene: Scene,
        overrides: &Overrides,
        size: (u32, u32),
    ) -> Result<Self, Error> {
        let o = overrides;
        if let Some(v) = o.iso.iter().find(|v| !v.is_finite()) {
            return Err(Error::Settings(format!(
                "isovalue {v}: isovalues must be finite"
            )));
        }
        let subdiv = o.subdiv.unwrap_or(DEFAULT_SUBDIV);
        if !(1..=ihos_cpu::linear::MAX_SUBDIV).contains(&subdiv) {
            return Err(Error::Settings(format!(
                "subdiv {subdiv}: expected 1..={} sub-cells a side",
                ihos_cpu::linear::MAX_SUBDIV
            )));
        }
        apply_data(&mut scene, o.data.as_ref())?;
        apply_isovalues(&mut scene, &o.iso);
        if let Some((w, h)) = o.size {
            ihos_core::frame::check_size(w, h)?;
        }
        let m = &scene.method;
        let preset = o
            .preset
            .as_deref()
            .or(m.preset.as_deref())
            .unwrap_or("paper");
        let mut p = Params::preset(preset).ok_or_else(|| {
            Error::Settings(format!(
                "unknown preset \"{preset}\" (choose from {})",
                PRESETS.join(", ")
            ))
        })?;
        p.n_s = o.n_s.or(m.ns).unwrap_or(p.n_s);
        p.n_i = o.n_i.or(m.ni).unwrap_or(p.n_i);
        p.n_n1 = o.n_n1.or(m.nn1).unwrap_or(p.n_n1);
        p.eps1 = o.eps1.or(m.eps1).unwrap_or(p.eps1);
        p.n_n2 = o.n_n2.or(m.nn2).unwrap_or(p.n_n2);
        p.eps2 = o.eps2.or(m.eps2).unwrap_or(p.eps2);
        p.s_q = o.s_q.or(m.sq).unwrap_or(p.s_q);
        p.coverage = o.coverage.or(m.coverage).unwrap_or_default();
        p.ftle = o.ftle.or(m.ftle).unwrap_or(false);
        p.clip = scene.clip;
        p.validate().map_err(ihos_core::CoreError::from)?;
        let (fov, ortho) = if o.camera.fov.is_some() || o.camera.ortho.is_some() {
            (o.camera.fov, o.camera.ortho)
        } else {
            (scene.camera.fov, scene.camera.ortho)
        };
        let camera = CameraSpec {
            eye: o.camera.eye.or(scene.camera.eye),
            target: o.camera.target.or(scene.camera.target),
            up: o.camera.up.or(scene.camera.up),
            fov,
            ortho,
        };
        Ok(Self {
            size: o.size.or(scene.size).unwrap_or(size),
            params: p,
            method: o.method.or(m.name).unwrap_or_default(),
            backend: o.backend.or(m.backend).unwrap_or_default(),
            depth: o.depth.or(m.depth).unwrap_or_default(),
            subdiv,
            camera,
            scene,
        })
    }

    /// The camera of these settings for data within `bounds`: the automatic framing, then
    /// the camera keys.
    ///
    /// # Errors
    /// A camera that cannot render (coincident eye and target, up along the view, …).
    pub fn camera(&self, bounds: [[f64; 3]; 2]) -> Result<Camera, Error> {
        let c = self.camera.over(Camera::framing(bounds));
        c.validate().map_err(ihos_core::CoreError::from)?;
        Ok(c)
    }
}

/// The overrides' data into `scene`: a file or built-in replaces the scene's data; a field
/// alone applies to the default built-in without a scene file, and is an error with one.
fn apply_data(scene: &mut Scene, data: Option<&DataSpec>) -> Result<(), Error> {
    let has_scene = !scene.path.as_os_str().is_empty();
    let names_source = |d: &DataSpec| d.file.is_some() || d.builtin.is_some();
    let names_field = |d: &DataSpec| {
        d.field.is_some() || d.gf.is_some() || d.soln.is_some() || d.component.is_some()
    };
    match data {
        Some(d) if names_source(d) => scene.data = d.clone(),
        Some(d) if has_scene && names_field(d) => {
            return Err(Error::Settings(format!(
                "{}: a field, GridFunction or component given over a scene file needs its data file or built-in too (else the scene's [data] names the field)",
                scene.path.display()
            )));
        }
        Some(d) if has_scene => scene.data.allow_non_affine |= d.allow_non_affine,
        data => {
            if !has_scene {
                scene.data = DataSpec {
                    builtin: Some(DEFAULT_BUILTIN.to_owned()),
                    ..data.cloned().unwrap_or_default()
                };
            }
        }
    }
    Ok(())
}

/// The overrides' isovalues onto the scene's surfaces, in order.
fn apply_isovalues(scene: &mut Scene, iso: &[f64]) {
    if iso.is_empty() {
        return;
    }
    scene.surfaces.truncate(iso.len());
    for (k, &v) in iso.iter().enumerate() {
        match scene.surfaces.get_mut(k) {
            Some(s) => s.iso = v,
            None => scene.surfaces.push(Surface::plain(v)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_file(text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("ihos-settings-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!(
            "{:x}.toml",
            text.len() * 7919 + text.bytes().map(usize::from).sum::<usize>()
        ));
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn overrides_beat_the_scene_which_beats_the_preset() {
        let path = scene_file(
            "[data]\nbuiltin = \"tangle\"\n[image]\nsize = [64, 48]\n[method]\npreset = \"fast\"\nns = 343\nsq = 1.25\ndepth = \"exact\"\nname = \"certified\"\n[[surface]]\niso = 0.5\ncolor = [1.0, 0.0, 0.0]\n[[surface]]\niso = 1.0\n",
        );
        let plain = Settings::resolve(Some(&path), &Overrides::default(), (512, 512)).unwrap();
        let fast = Params::preset("fast").unwrap();
        assert_eq!(plain.size, (64, 48));
        assert_eq!((plain.params.n_s, plain.params.s_q), (343, 1.25));
        assert_eq!((plain.params.n_i, plain.params.eps2), (fast.n_i, fast.eps2));
        assert_eq!(
            (plain.method, plain.depth),
            (Method::Certified, DepthMode::Exact)
        );
        assert_eq!(plain.scene.data.builtin.as_deref(), Some("tangle"));
        let o = Overrides {
            iso: vec![0.25],
            n_s: Some(64),
            preset: Some("paper".into()),
            method: Some(Method::Ihos),
            size: Some((32, 32)),
            ..Overrides::default()
        };
        let over = Settings::resolve(Some(&path), &o, (512, 512)).unwrap();
        let paper = Params::default();
        assert_eq!((over.params.n_s, over.params.s_q), (64, 1.25));
        assert_eq!(over.params.n_i, paper.n_i);
        assert_eq!(
            (over.method, over.depth, over.size),
            (Method::Ihos, DepthMode::Exact, (32, 32))
        );
        assert_eq!(
            over.scene.surfaces.len(),
            1,
            "one isovalue keeps the first surface"
        );
        assert_eq!(over.scene.surfaces[0].iso, 0.25);
        assert_eq!(over.scene.surfaces[0].color, plain.scene.surfaces[0].color);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn without_a_scene_the_default_builtin_takes_the_field() {
        let o = Overrides {
            data: Some(DataSpec {
                field: Some("pressure".into()),
                ..DataSpec::default()
            }),
            ..Overrides::default()
        };
        let s = Settings::resolve(None, &o, (8, 8)).unwrap();
        assert_eq!(s.scene.data.builtin.as_deref(), Some(DEFAULT_BUILTIN));
        assert_eq!(s.scene.data.field.as_deref(), Some("pressure"));
        assert_eq!(
            (s.method, s.backend, s.size),
            (Method::Ihos, BackendChoice::Auto, (8, 8))
        );
    }

    #[test]
    fn bad_settings_are_named_in_one_line() {
        let path = scene_file("[data]\nbuiltin = \"tangle\"\n");
        for (o, says) in [
            (
                Overrides {
                    subdiv: Some(0),
                    ..Overrides::default()
                },
                "subdiv 0: expected 1..=64",
            ),
            (
                Overrides {
                    preset: Some("slow".into()),
                    ..Overrides::default()
                },
                "unknown preset \"slow\"",
            ),
            (
                Overrides {
                    n_s: Some(0),
                    ..Overrides::default()
                },
                "n_s = 0",
            ),
            (
                Overrides {
                    iso: vec![f64::NAN],
                    ..Overrides::default()
                },
                "must be finite",
            ),
            (
                Overrides {
                    data: Some(DataSpec {
                        field: Some("p".into()),
                        ..DataSpec::default()
                    }),
                    ..Overrides::default()
                },
                "needs its data file or built-in too",
            ),
        ] {
            let e = Settings::resolve(Some(&path), &o, (8, 8))
                .unwrap_err()
                .to_string();
            assert!(e.contains(says) && e.lines().count() == 1, "{e}");
        }
        std::fs::remove_file(&path).unwrap();
    }
}
