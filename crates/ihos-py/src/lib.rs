//! The Python package's native module, `ihos._ihos`, on the library's front door (the `ihos`
//! crate): datasets read from the files the library reads or built in, their facts and probes,
//! and frames rendered with the GIL released, returned as numpy arrays. The Python layer
//! (`python/ihos/__init__.py`) wraps them in `ihos.Dataset` and `ihos.Image` and defines the
//! exceptions; docs/python.md is the manual.

use std::path::PathBuf;
use std::sync::Arc;

use ihos::{
    BackendChoice, ComponentSpec, DataSpec, DepthMode, Job, Method, NoProgress, Overrides,
    PreparedDataset, Renderer, Settings,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

pyo3::import_exception!(ihos, IhosOSError);
pyo3::import_exception!(ihos, IhosValueError);

/// The library's error as the Python exception of its kind: `ihos.IhosOSError` (an `OSError`)
/// when a file could not be read, else `ihos.IhosValueError` (a `ValueError`); both are
/// `ihos.Error`. The message is the library's one line.
fn to_py(e: &(dyn std::error::Error + 'static)) -> PyErr {
    let mut source = Some(e);
    while let Some(s) = source {
        let unread = s
            .downcast_ref::<ihos::ReadError>()
            .is_some_and(|r| r.io.is_some());
        if unread || s.downcast_ref::<std::io::Error>().is_some() {
            return IhosOSError::new_err(e.to_string());
        }
        source = s.source();
    }
    IhosValueError::new_err(e.to_string())
}

/// A dataset: the data a file or built-in holds, prepared once for every render.
#[pyclass(module = "ihos._ihos", frozen)]
struct Data {
    spec: DataSpec,
    data: Arc<PreparedDataset>,
}

/// The data of `spec`, read and prepared.
fn open(spec: DataSpec) -> PyResult<Data> {
    let overrides = Overrides {
        data: Some(spec.clone()),
        ..Overrides::default()
    };
    let job = Job::open(None, &overrides, (512, 512)).map_err(|e| to_py(&e))?;
    Ok(Data {
        spec,
        data: job.data,
    })
}

/// Reads a `.vtu`, `.pvtu`, `.pvd` or MFEM `.mesh` (with `gf`) file.
#[pyfunction]
#[pyo3(signature = (path, field=None, gf=None, component=None, allow_non_affine=false))]
fn read(
    py: Python<'_>,
    path: PathBuf,
    field: Option<String>,
    gf: Option<PathBuf>,
    component: Option<String>,
    allow_non_affine: bool,
) -> PyResult<Data> {
    let component = component
        .map(|c| match c.as_str() {
            "magnitude" => Ok(ComponentSpec::Magnitude),
            i => i.parse().map(ComponentSpec::Index).map_err(|_| {
                IhosValueError::new_err(format!("component {c:?}: an index or \"magnitude\""))
            }),
        })
        .transpose()?;
    let spec = DataSpec {
        file: Some(path),
        gf,
        field,
        component,
        allow_non_affine,
        ..DataSpec::default()
    };
    py.detach(|| open(spec))
}

/// One of the built-in datasets (`tangle`, `dg-flow`, `large`).
#[pyfunction]
#[pyo3(signature = (name, field=None))]
fn builtin(py: Python<'_>, name: String, field: Option<String>) -> PyResult<Data> {
    let spec = DataSpec {
        field,
        ..DataSpec::builtin(&name)
    };
    py.detach(|| open(spec))
}

/// `name` as one of `choices`, or an error naming the parameter and the choices.
fn choose<T: Copy>(what: &str, name: &str, choices: &[(&str, T)]) -> PyResult<T> {
    choices
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
            IhosValueError::new_err(format!("{what} {name:?}: one of {}", names.join(", ")))
        })
}

#[pymethods]
impl Data {
    /// The dataset's facts: source, field, cells, curved cells and their geometry orders,
    /// polynomial degrees, the field's range and the bounding box.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let ds = self.data.dataset();
        let d = PyDict::new(py);
        d.set_item("source", &ds.source)?;
        d.set_item("field", &ds.field)?;
        d.set_item("cells", ds.cells.len())?;
        let (curved, orders) = ds.curved_cells();
        d.set_item("curved_cells", curved)?;
        d.set_item("geometry_orders", orders)?;
        let mut degrees = std::collections::BTreeMap::new();
        for c in &ds.cells {
            *degrees.entry(c.poly.degree()).or_insert(0usize) += 1;
        }
        d.set_item("degrees", degrees)?;
        d.set_item("range", ds.field_range)?;
        d.set_item("bounds", self.data.bounds())?;
        Ok(d)
    }

    /// The field at each of the `(N, 3)` world points: the value of the cell that holds it,
    /// NaN where no cell does.
    fn probe<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let points = points.as_array();
        if points.ncols() != 3 {
            return Err(IhosValueError::new_err(format!(
                "points of shape {:?}: expected (N, 3)",
                points.shape()
            )));
        }
        let rows: Vec<[f64; 3]> = points
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect();
        let data = Arc::clone(&self.data);
        let values = py.detach(move || {
            let ds = data.dataset();
            rows.iter()
                .map(|&p| {
                    ds.locate(p, 1e-9)
                        .and_then(|c| ds.cells[c].value_at(p))
                        .unwrap_or(f64::NAN)
                })
                .collect::<Vec<f64>>()
        });
        Ok(PyArray1::from_vec(py, values))
    }

    /// Renders the isosurfaces `iso` (default: the middle of the field's range) at `size`
    /// (width, height) by `method` on `backend`, from `eye` towards `target` (default: a view
    /// framing the data), with quad or exact `depth`; returns the frame's arrays, the report
    /// and the warnings as a dict (`ihos.Image` wraps it).
    #[pyo3(signature = (iso=None, size=(512, 512), method="ihos", backend="auto", depth="quad", eye=None, target=None))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the keyword arguments of a render"
    )]
    fn render<'py>(
        &self,
        py: Python<'py>,
        iso: Option<Vec<f64>>,
        size: (u32, u32),
        method: &str,
        backend: &str,
        depth: &str,
        eye: Option<[f64; 3]>,
        target: Option<[f64; 3]>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let method = choose(
            "method",
            method,
            &[
                ("ihos", Method::Ihos),
                ("exact", Method::Exact),
                ("certified", Method::Certified),
                ("linear", Method::Linear),
            ],
        )?;
        let backend = choose(
            "backend",
            backend,
            &[
                ("auto", BackendChoice::Auto),
                ("cpu", BackendChoice::Cpu),
                ("gpu", BackendChoice::Gpu),
            ],
        )?;
        let depth = choose(
            "depth",
            depth,
            &[("quad", DepthMode::Quad), ("exact", DepthMode::Exact)],
        )?;
        let mut overrides = Overrides {
            data: Some(self.spec.clone()),
            iso: iso.unwrap_or_default(),
            size: Some(size),
            method: Some(method),
            backend: Some(backend),
            depth: Some(depth),
            ..Overrides::default()
        };
        overrides.camera.eye = eye;
        overrides.camera.target = target;
        let data = Arc::clone(&self.data);
        let rendered = py.detach(move || -> Result<_, ihos::Error> {
            let settings = Settings::resolve(None, &overrides, size)?;
            let job = Job::with_prepared(settings, data)?;
            let request = job.frame_request();
            let mut renderer = Renderer::new(job)?;
            let out = renderer.render(&request, &NoProgress)?;
            Ok((out, renderer.describe()))
        });
        let (out, described) = rendered.map_err(|e| to_py(&e))?;
        frame_dict(py, &out, &described)
    }
}

/// The rendered frame as numpy arrays, with its report and warnings.
fn frame_dict<'py>(
    py: Python<'py>,
    out: &ihos::Rendered,
    backend: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let f = &out.frame;
    let (h, w) = (f.height as usize, f.width as usize);
    let shape = |e: numpy::ndarray::ShapeError| IhosValueError::new_err(e.to_string());
    let d = PyDict::new(py);
    let rgba: Vec<u8> = f.color.as_flattened().to_vec();
    d.set_item(
        "rgba",
        Array3::from_shape_vec((h, w, 4), rgba)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    d.set_item(
        "depth",
        Array2::from_shape_vec((h, w), f.depth.clone())
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    let normal: Vec<f32> = f.normal.as_flattened().to_vec();
    d.set_item(
        "normal",
        Array3::from_shape_vec((h, w, 3), normal)
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    d.set_item(
        "cell",
        Array2::from_shape_vec((h, w), f.cell.clone())
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    d.set_item(
        "surface",
        Array2::from_shape_vec((h, w), f.surface.clone())
            .map_err(shape)?
            .into_pyarray(py),
    )?;
    let r = &out.report;
    let report = PyDict::new(py);
    report.set_item("backend", backend)?;
    report.set_item("active_cells", r.active_cells)?;
    report.set_item("seeds", r.phase1.seeds)?;
    report.set_item("samples", r.phase1.samples)?;
    report.set_item("quads", r.phase2.quads)?;
    report.set_item("hits", r.phase2.hits)?;
    report.set_item("upload_s", r.timings.upload.as_secs_f64())?;
    report.set_item("phase1_s", r.timings.phase1.as_secs_f64())?;
    report.set_item("phase2_s", r.timings.phase2.as_secs_f64())?;
    report.set_item("pipelines_s", r.timings.pipelines.as_secs_f64())?;
    let work = PyDict::new(py);
    for c in r.phase2.work.iter() {
        work.set_item(c.many, c.n)?;
    }
    report.set_item("work", work)?;
    d.set_item("report", report)?;
    let warnings: Vec<String> = out.warnings.iter().map(ToString::to_string).collect();
    d.set_item("warnings", warnings)?;
    Ok(d)
}

/// The PNG file's bytes of an `(H, W, 4)` uint8 array.
#[pyfunction]
fn encode_png<'py>(
    py: Python<'py>,
    rgba: numpy::PyReadonlyArray3<'py, u8>,
) -> PyResult<Bound<'py, PyBytes>> {
    let a = rgba.as_array();
    let [h, w, c] = [a.shape()[0], a.shape()[1], a.shape()[2]];
    if c != 4 {
        return Err(IhosValueError::new_err(format!(
            "an image of shape {:?}: expected (H, W, 4)",
            a.shape()
        )));
    }
    let pixels: Vec<[u8; 4]> = a
        .as_standard_layout()
        .as_slice()
        .unwrap_or_default()
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    let (w, h) = (
        u32::try_from(w).unwrap_or(u32::MAX),
        u32::try_from(h).unwrap_or(u32::MAX),
    );
    let bytes = ihos::encode_rgba_png(w, h, &pixels).map_err(|e| to_py(&e))?;
    Ok(PyBytes::new(py, &bytes))
}

/// The native module.
#[pymodule]
#[pyo3(name = "_ihos")]
fn ihos_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Data>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(builtin, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    Ok(())
}
