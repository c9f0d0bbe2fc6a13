//! Loading a scene's data: the dataset of a [`DataSpec`] (a file or a built-in) and the second
//! fields that surfaces are coloured by ([`ColorField`]), checked to live on the same cells and
//! kept across renders ([`ColorFields`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use ihos_core::{DatasetId, PreparedDataset};
use ihos_mesh::vtu::{Component, ReadOptions};
use ihos_mesh::{Dataset, builtin};
use ihos_poly::Poly;

use crate::SceneError;
use crate::file::{ColorBy, ComponentSpec, DataSpec};

/// Loads the dataset of `spec`, or says in one line why it cannot.
///
/// # Errors
/// An unknown built-in or field, a missing or unreadable file, a file type ihos does not
/// read; the readers' own errors name the file and the byte offset or cell.
pub fn load(spec: &DataSpec) -> Result<Dataset, SceneError> {
    if let Some(name) = &spec.builtin {
        let fields = builtin::fields(name);
        if fields.is_empty() {
            return Err(SceneError::Data(format!(
                "unknown built-in dataset \"{name}\" (choose from {})",
                builtin::NAMES.join(", ")
            )));
        }
        let field = spec.field.as_deref().unwrap_or(fields[0]);
        return builtin::builtin_field(name, field).ok_or_else(|| {
            SceneError::Data(format!(
                "built-in {name} has no field \"{field}\" (choose from {})",
                fields.join(", ")
            ))
        });
    }
    let file = spec.file.as_ref().ok_or_else(|| {
        SceneError::Data("no input: name a data file or a built-in dataset".into())
    })?;
    // A pattern of solutions names a series: its step, one file.
    if crate::series::is_pattern(file)
        || spec.soln.as_deref().is_some_and(crate::series::is_pattern)
    {
        let series = crate::series::Series::open(spec)?;
        let i = spec.step.unwrap_or(0);
        let step = series.steps.get(i).ok_or_else(|| {
            SceneError::Data(format!(
                "{}: no step {i} (it has {})",
                file.display(),
                series.steps.len()
            ))
        })?;
        return load(&step.spec);
    }
    load_step(spec, file)
}

/// The dataset of `spec`, whose `file` is `file` and names one step (no pattern).
fn load_step(spec: &DataSpec, file: &Path) -> Result<Dataset, SceneError> {
    let component = match spec.component {
        None => Component::Scalar,
        Some(ComponentSpec::Magnitude) => Component::Magnitude,
        Some(ComponentSpec::Index(i)) => Component::Index(i),
    };
    let hint = |source: ihos_mesh::ReadError| {
        let hint = if source.to_string().contains("off their affine map") {
            " (allow_non_affine accepts them through their best affine fits)"
        } else {
            ""
        };
        SceneError::Read { source, hint }
    };
    let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
    if spec.soln.is_some() && ext != "pyfrm" {
        return Err(SceneError::Data(format!(
            "{}: a solution (--soln) goes with a PyFR mesh (.pyfrm)",
            file.display()
        )));
    }
    let opts = ReadOptions {
        field: spec.field.clone(),
        component,
        allow_non_affine: spec.allow_non_affine,
    };
    match ext {
        "mesh" => {
            let gf = spec.gf.as_ref().ok_or_else(|| {
                SceneError::Data(format!(
                    "{}: an MFEM mesh needs its field: a GridFunction file (.gf)",
                    file.display()
                ))
            })?;
            let index = match component {
                Component::Scalar => 0,
                Component::Index(i) => i,
                Component::Magnitude => {
                    return Err(SceneError::Data(
                        "the magnitude component is not supported for MFEM input yet".into(),
                    ));
                }
            };
            ihos_mesh::mfem::read(file, gf, index, spec.allow_non_affine).map_err(hint)
        }
        "pvd" => ihos_mesh::vtu::read_step(file, spec.step.unwrap_or(0), &opts).map_err(hint),
        "vtu" | "pvtu" => ihos_mesh::vtu::read(file, &opts).map_err(hint),
        "msh" => ihos_mesh::gmsh::read_step(file, spec.step.unwrap_or(0), &opts).map_err(hint),
        "pyfrm" => {
            let soln = spec.soln.as_ref().ok_or_else(|| {
                SceneError::Data(format!(
                    "{}: a PyFR mesh needs its solution: a .pyfrs file",
                    file.display()
                ))
            })?;
            ihos_mesh::pyfr::read(file, soln, &opts).map_err(hint)
        }
        "pyfrs" => {
            let mesh = ihos_mesh::pyfr::find_mesh(file).map_err(hint)?;
            ihos_mesh::pyfr::read(&mesh, file, &opts).map_err(hint)
        }
        _ => Err(SceneError::Data(format!(
            "{}: unknown file type (expected .vtu, .pvtu, .pvd, .mesh, .pyfrm, .pyfrs or .msh)",
            file.display()
        ))),
    }
}

/// A second field on the dataset's cells, for colouring: one polynomial per cell (in the
/// cell's local coordinates, any degree) and the range mapped onto the colour map.
#[derive(Clone, Debug)]
pub struct ColorField {
    /// Its name, as the legend shows it.
    pub name: String,
    /// One polynomial per cell of the dataset, in the same order.
    pub polys: Vec<Poly>,
    /// The values at the ends of the colour map.
    pub range: [f64; 2],
}

impl ColorField {
    /// The bytes its polynomials hold (f64 coefficients).
    pub fn bytes(&self) -> u64 {
        self.polys.iter().map(|p| 8 * p.coeffs().len() as u64).sum()
    }
}

/// Loads the field `by` of the data of `spec` and checks that it lives on `on`'s cells (same
/// count, same geometry). For MFEM data `by.field` is a GridFunction file, relative to
/// `scene_dir`.
///
/// # Errors
/// What [`load`] reports, and a field on other cells (naming the first cell that differs).
pub fn load_color_field(
    spec: &DataSpec,
    by: &ColorBy,
    on: &Dataset,
    scene_dir: &Path,
) -> Result<ColorField, SceneError> {
    let mut other = spec.clone();
    other.component = by.component;
    let is_mesh = spec
        .file
        .as_ref()
        .is_some_and(|f| f.extension().is_some_and(|e| e == "mesh"));
    if is_mesh {
        other.gf = Some(scene_dir.join(&by.field));
    } else {
        other.field = Some(by.field.clone());
    }
    let ds = load(&other)?;
    if ds.cells.len() != on.cells.len() {
        return Err(SceneError::Data(format!(
            "color_by \"{}\": {} cells, the data has {}",
            by.field,
            ds.cells.len(),
            on.cells.len()
        )));
    }
    if let Some(k) = (0..ds.cells.len()).find(|&k| ds.cells[k].to_world != on.cells[k].to_world) {
        return Err(SceneError::Data(format!(
            "color_by \"{}\": cell {k} differs from the data's cell {k}: a field on another mesh",
            by.field
        )));
    }
    Ok(ColorField {
        name: ds.field.clone(),
        range: by.range.unwrap_or(ds.field_range),
        polys: ds.cells.into_iter().map(|c| c.poly).collect(),
    })
}

/// The colouring fields read for one dataset, kept across renders (a viewer's frames, a
/// sweep's, a notebook's renders): each field of the data is read from its file once, not on
/// every render. It holds the fields of the last dataset asked for, so that a series' steps
/// do not pile up.
#[derive(Debug, Default)]
pub struct ColorFields {
    /// The dataset they live on, and per field its spec (the colour map left out: it does not
    /// change the field), the data's spec and folder, and the field.
    loaded: std::sync::Mutex<Option<Loaded>>,
}

/// What names one colouring field of a dataset.
type FieldKey = (ColorBy, DataSpec, PathBuf);

/// A dataset's colouring fields, each with its key.
type Loaded = (DatasetId, Vec<(FieldKey, Arc<ColorField>)>);

impl ColorFields {
    /// The field that colours surface `k` (0-based) of `scene`, `by`, on the cells of `on`:
    /// read once per dataset ([`load_color_field`]), then kept.
    ///
    /// # Errors
    /// What [`load_color_field`] reports, as one line naming the scene file and the surface.
    pub fn of_surface(
        &self,
        scene: &crate::Scene,
        k: usize,
        by: &ColorBy,
        on: &PreparedDataset,
    ) -> Result<Arc<ColorField>, SceneError> {
        let dir = scene.path.parent().unwrap_or(Path::new("")).to_path_buf();
        let key = (
            ColorBy {
                colormap: crate::Colormap::default(),
                ..by.clone()
            },
            scene.data.clone(),
            dir,
        );
        let mut loaded = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
        if loaded.as_ref().is_none_or(|(id, _)| *id != on.id()) {
            *loaded = Some((on.id(), Vec::new())); // another dataset: release the old fields
        }
        let (_, fields) = loaded.as_mut().expect("set above");
        if let Some((_, f)) = fields.iter().find(|(k, _)| *k == key) {
            return Ok(Arc::clone(f));
        }
        let field = load_color_field(&scene.data, by, on.dataset(), &key.2).map_err(|e| {
            SceneError::Data(format!(
                "{}: [[surface]] {} color_by: {e}",
                scene.path.display(),
                k + 1
            ))
        })?;
        let field = Arc::new(field);
        fields.push((key, Arc::clone(&field)));
        Ok(field)
    }
}
