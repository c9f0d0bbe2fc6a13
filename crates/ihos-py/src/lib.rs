//! The Python package's native module, `ihos._ihos`, on the library's front door (the `ihos`
//! crate): datasets read from the files the library reads or built in, their facts and probes,
//! and frames rendered with the GIL released, returned as numpy arrays. The Python layer
//! (`python/ihos/__init__.py`) wraps them in `ihos.Dataset` and `ihos.Image` and defines the
//! exceptions; docs/python.md is the manual.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use ihos::{
    BackendChoice, Camera, CameraSpec, ComponentSpec, DataSpec, FrameRequest, Isovalues, Job,
    LagrangeBlock, Orbit, Overrides, PreparedDataset, Progress, Projection, Renderer, Scene,
    Settings, Shape,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray2, PyReadonlyArray3};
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

/// A dataset: the data a file or built-in holds (`spec`), or arrays gave (`None`), prepared
/// once for every render.
#[pyclass(module = "ihos._ihos", frozen)]
struct Data {
    spec: Option<DataSpec>,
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
        spec: Some(spec),
        data: job.data,
    })
}

/// The data of a file as `read` and `series` name it; `component` an index or `magnitude`.
fn file_spec(
    path: PathBuf,
    field: Option<String>,
    gf: Option<PathBuf>,
    soln: Option<PathBuf>,
    component: Option<String>,
    allow_non_affine: bool,
) -> PyResult<DataSpec> {
    let component = (component.as_deref())
        .map(|c| c.parse::<ComponentSpec>())
        .transpose()
        .map_err(|e| IhosValueError::new_err(format!("component {e}")))?;
    Ok(DataSpec {
        file: Some(path),
        gf,
        soln,
        field,
        component,
        allow_non_affine,
        ..DataSpec::default()
    })
}

/// Reads a `.vtu`, `.pvtu`, `.pvd`, MFEM `.mesh` (with `gf`), PyFR `.pyfrm` (with `soln`),
/// `.pyfrs` or Gmsh `.msh` file.
#[pyfunction]
#[pyo3(signature = (path, field=None, gf=None, component=None, allow_non_affine=false, soln=None))]
fn read(
    py: Python<'_>,
    path: PathBuf,
    field: Option<String>,
    gf: Option<PathBuf>,
    component: Option<String>,
    allow_non_affine: bool,
    soln: Option<PathBuf>,
) -> PyResult<Data> {
    let spec = file_spec(path, field, gf, soln, component, allow_non_affine)?;
    py.detach(|| open(spec))
}

/// A run's time steps (a `.pvd`, or PyFR solutions by a pattern): their times, each step's
/// data read only when asked for.
#[pyclass(module = "ihos._ihos", frozen)]
struct Steps {
    series: ihos::Series,
}

#[pymethods]
impl Steps {
    /// The steps' times, in order.
    fn times(&self) -> Vec<f64> {
        self.series.steps.iter().map(|s| s.time).collect()
    }

    /// Step `i`'s data, read and prepared now.
    fn load(&self, py: Python<'_>, i: usize) -> PyResult<Data> {
        let step = self.series.steps.get(i).ok_or_else(|| {
            IhosValueError::new_err(format!(
                "no step {i} (the series has {})",
                self.series.steps.len()
            ))
        })?;
        let spec = step.spec.clone();
        py.detach(|| open(spec))
    }
}

/// The steps of a series named like [`read`]'s data.
#[pyfunction]
#[pyo3(signature = (path, field=None, component=None, allow_non_affine=false, soln=None))]
fn series(
    py: Python<'_>,
    path: PathBuf,
    field: Option<String>,
    component: Option<String>,
    allow_non_affine: bool,
    soln: Option<PathBuf>,
) -> PyResult<Steps> {
    let spec = file_spec(path, field, None, soln, component, allow_non_affine)?;
    let series = py
        .detach(|| ihos::Series::open(&spec))
        .map_err(|e| to_py(&e))?;
    Ok(Steps { series })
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

/// Renders a scene (its data, surfaces, lights, effects and camera; docs/guide.md, "Scene
/// files"): the file `path`, or the scene `text` (TOML; its relative paths from the current
/// folder, its errors naming `<scene dict>`, which the Python package writes a dict as), at
/// `size` when given (else the scene's, else 512²), `progress` and Ctrl-C as for
/// `Data.render`.
#[pyfunction]
#[pyo3(signature = (path, size=None, backend=None, progress=None, text=None))]
fn render_scene<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    size: Option<(u32, u32)>,
    backend: Option<&str>,
    progress: Option<Bound<'py, PyAny>>,
    text: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let backend = backend.map(parse::<BackendChoice>).transpose()?;
    let overrides = Overrides {
        size,
        backend,
        ..Overrides::default()
    };
    let made = py.detach(move || -> Result<_, ihos::Error> {
        let job = match text {
            Some(text) => {
                let scene = Scene::parse(&text, Path::new("<scene dict>"))?;
                Job::open_scene(scene, &overrides, (512, 512))?
            }
            None => Job::open(path.as_deref(), &overrides, (512, 512))?,
        };
        let request = job.frame_request();
        let renderer = Renderer::new(job)?;
        let described = renderer.describe();
        Ok((renderer, request, described))
    });
    let (mut renderer, request, described) = made.map_err(|e| to_py(&e))?;
    render_frame(py, &described, progress.as_ref(), |watch| {
        renderer.render(&request, watch)
    })
}

/// The frame `render` makes, run [`interruptible`], as the dict `ihos.Image` wraps
/// (`described`: the backend's name).
fn render_frame<'py>(
    py: Python<'py>,
    described: &str,
    progress: Option<&Bound<'py, PyAny>>,
    render: impl FnOnce(&Watch) -> Result<ihos::Rendered, ihos::Error> + Send,
) -> PyResult<Bound<'py, PyDict>> {
    let out = interruptible(py, progress, render)?;
    frame_dict(py, &out.map_err(|e| to_py(&e))?, described)
}

/// The shape a Python name gives (VTK's and Gmsh's names and the short ones).
fn shape_named(name: &str) -> PyResult<Shape> {
    match name {
        "hexahedron" | "hex" => Ok(Shape::Hexahedron),
        "tetrahedron" | "tetra" | "tet" => Ok(Shape::Tetrahedron),
        "wedge" | "prism" => Ok(Shape::Wedge),
        _ => Err(IhosValueError::new_err(format!(
            "cell kind {name:?}: one of hexahedron, tetrahedron, wedge"
        ))),
    }
}

/// A dataset from arrays: `blocks` of (kind, points `(cells, nodes, 3)`, values `(cells,
/// nodes)`), each cell's nodes as VTK orders Lagrange nodes (see docs/python.md).
#[pyfunction]
#[pyo3(signature = (blocks, field="field", allow_non_affine=false))]
fn from_arrays(
    py: Python<'_>,
    blocks: Vec<(String, PyReadonlyArray3<'_, f64>, PyReadonlyArray2<'_, f64>)>,
    field: &str,
    allow_non_affine: bool,
) -> PyResult<Data> {
    let mut owned = Vec::with_capacity(blocks.len());
    for (b, (kind, points, values)) in blocks.iter().enumerate() {
        let shape = shape_named(kind)?;
        let (p, v) = (points.as_array(), values.as_array());
        let (cells, nodes) = (p.shape()[0], p.shape()[1]);
        if p.shape()[2] != 3 || v.shape() != [cells, nodes] {
            return Err(IhosValueError::new_err(format!(
                "block {b}: points of shape {:?} and values of shape {:?}: expected (cells, \
                 nodes, 3) and (cells, nodes)",
                p.shape(),
                v.shape()
            )));
        }
        let pts: Vec<[f64; 3]> = p.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
        owned.push((shape, nodes, pts, v.iter().copied().collect::<Vec<f64>>()));
    }
    let field = field.to_owned();
    let data = py.detach(move || {
        let blocks: Vec<LagrangeBlock<'_>> = owned
            .iter()
            .map(|(shape, nodes, points, values)| LagrangeBlock {
                shape: *shape,
                nodes: *nodes,
                points,
                values,
            })
            .collect();
        ihos::from_lagrange("arrays", &field, &blocks, allow_non_affine)
            .map(|ds| Arc::new(PreparedDataset::new(ds)))
    });
    let data = data.map_err(|e| to_py(&e))?;
    Ok(Data { spec: None, data })
}

/// A camera as Python passes it: eye, target, up, and a field of view (perspective) or a
/// visible height (orthographic); `None` fields keep the base camera's.
type CameraArgs = (
    Option<[f64; 3]>,
    Option<[f64; 3]>,
    Option<[f64; 3]>,
    Option<f64>,
    Option<f64>,
);

/// The [`CameraSpec`] of Python's camera arguments.
fn camera_spec((eye, target, up, fov, ortho): CameraArgs) -> CameraSpec {
    CameraSpec {
        eye,
        target,
        up,
        fov,
        ortho,
    }
}

/// A camera as the dict Python's `ihos.Camera` is made from.
fn camera_dict<'py>(py: Python<'py>, c: &Camera) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("eye", c.eye)?;
    d.set_item("target", c.target)?;
    d.set_item("up", c.up)?;
    match c.projection {
        Projection::Perspective { fov_y } => d.set_item("fov", fov_y)?,
        Projection::Orthographic { height } => d.set_item("ortho", height)?,
    }
    Ok(d)
}

/// The camera of Python's arguments over `base`, checked.
fn camera_over(args: CameraArgs, base: Camera) -> PyResult<Camera> {
    let c = camera_spec(args).over(base);
    c.validate()
        .map_err(|e| IhosValueError::new_err(format!("camera: {e}")))?;
    Ok(c)
}

/// The camera `camera` orbited: `dx` degrees about its up direction, `dy` degrees up
/// (stopping short of the poles), as the viewer orbits.
#[pyfunction]
fn orbit<'py>(
    py: Python<'py>,
    camera: CameraArgs,
    dx: f64,
    dy: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let base = Camera::framing([[0.0; 3], [1.0; 3]]);
    let mut o = Orbit::new(&camera_over(camera, base)?);
    o.rotate(dx, dy);
    camera_dict(py, &o.camera())
}

/// What a render reports while it runs, and whether its caller has cancelled it: the
/// [`Progress`] the library's renders take, read by the Python thread that waits.
#[derive(Default)]
struct Watch {
    cancel: AtomicBool,
    what: Mutex<&'static str>,
    total: AtomicU64,
    done: AtomicU64,
}

impl Progress for Watch {
    fn start(&self, what: &'static str, total: u64) {
        if let Ok(mut w) = self.what.lock() {
            *w = what;
        }
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
    }
    fn finish(&self) {
        self.done
            .store(self.total.load(Ordering::Relaxed), Ordering::Relaxed);
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// How often the waiting Python thread looks at signals and progress.
const POLL: Duration = Duration::from_millis(20);

/// The work's state as `(what, done, total)`, once it has begun.
fn state(watch: &Watch) -> Option<(&'static str, u64, u64)> {
    let what = watch.what.lock().map(|w| *w).ok()?;
    (!what.is_empty()).then(|| {
        let done = watch.done.load(Ordering::Relaxed);
        (what, done, watch.total.load(Ordering::Relaxed))
    })
}

/// Runs `work` on a worker thread while this thread, with the GIL released between looks,
/// checks every [`POLL`] for signals — Ctrl-C cancels the work ([`Progress::cancelled`]) and,
/// once it has stopped, raises `KeyboardInterrupt` — and calls `progress(what, done, total)`
/// whenever the work moved on, and once more with the state it ended in.
fn interruptible<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&Watch) -> T + Send,
) -> PyResult<T> {
    let watch = Watch::default();
    let mut shown = None;
    let mut failure: Option<PyErr> = None;
    let mut report = |failure: &mut Option<PyErr>| {
        let now = state(&watch);
        if let (Some(callback), Some(s)) = (progress, now)
            && now != shown
        {
            shown = now;
            if let Err(e) = callback.call1(s) {
                watch.cancel.store(true, Ordering::Relaxed);
                failure.get_or_insert(e);
            }
        }
    };
    let out = std::thread::scope(|scope| {
        let worker = scope.spawn(|| work(&watch));
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(POLL));
            if failure.is_none() {
                if let Err(e) = py.check_signals() {
                    watch.cancel.store(true, Ordering::Relaxed);
                    failure = Some(e);
                }
            }
            report(&mut failure);
        }
        worker.join()
    });
    report(&mut failure);
    let out = out.map_err(|_| IhosValueError::new_err("internal error: the render panicked"))?;
    match failure {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// A mode enum parsed from its name (`ihos_core::modes`), or `IhosValueError` naming the
/// parameter and the choices.
fn parse<T: std::str::FromStr>(name: &str) -> PyResult<T>
where
    T::Err: std::fmt::Display,
{
    name.parse()
        .map_err(|e: T::Err| IhosValueError::new_err(e.to_string()))
}

impl Data {
    /// A renderer of the isosurfaces `iso` (default: the middle of the field's range) at
    /// `size` (width, height) by `method` on `backend`, with quad or exact `depth`, and its
    /// first frame's request (the camera: `camera` over a view framing the data).
    #[expect(
        clippy::too_many_arguments,
        reason = "the keyword arguments of a render"
    )]
    fn renderer(
        &self,
        py: Python<'_>,
        iso: Option<Vec<f64>>,
        size: (u32, u32),
        method: &str,
        backend: &str,
        depth: &str,
        camera: CameraArgs,
    ) -> PyResult<(Renderer, FrameRequest, String)> {
        let (method, backend, depth) = (parse(method)?, parse(backend)?, parse(depth)?);
        let overrides = Overrides {
            data: self.spec.clone(),
            iso: iso.unwrap_or_default(),
            size: Some(size),
            method: Some(method),
            backend: Some(backend),
            depth: Some(depth),
            camera: camera_spec(camera),
            ..Overrides::default()
        };
        let data = Arc::clone(&self.data);
        let made = py.detach(move || -> Result<_, ihos::Error> {
            let settings = Settings::resolve(None, &overrides, size)?;
            let job = Job::with_prepared(settings, data)?;
            let request = job.frame_request();
            let renderer = Renderer::new(job)?;
            let described = renderer.describe();
            Ok((renderer, request, described))
        });
        made.map_err(|e| to_py(&e))
    }
}

#[pymethods]
impl Data {
    /// The dataset's facts: source, field, cells, curved cells and their geometry orders,
    /// polynomial degrees, the field's range, the bounding box, and what the files say about
    /// themselves (`about`: a PyFR run's solver, order, point sets and time).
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
        d.set_item("about", &ds.about)?;
        Ok(d)
    }

    /// The camera that frames the data (renders' default), as a dict.
    fn framing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        camera_dict(py, &Camera::framing(self.data.bounds()))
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

    /// What accuracy costs in time on this dataset ([`ihos::sweep`]): at `iso` (default the
    /// middle of the field's range), `size`, the framing camera; the `quick` grid or the
    /// whole; `reps` timed repetitions after each warm-up (default 1 quick, else 3); iHOS's
    /// GPU rows where `backend` is `auto` and a device opens, or `gpu`. Returns the CSV's
    /// columns, its rows of cells, the Markdown table and the Pareto plot's `(H, W, 4)`
    /// pixels as a dict (`ihos.Sweep` wraps it); `progress` and Ctrl-C as for renders.
    #[pyo3(signature = (iso=None, size=(256, 256), quick=true, reps=None, backend="auto", progress=None))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python method's keyword arguments"
    )]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        iso: Option<f64>,
        size: (u32, u32),
        quick: bool,
        reps: Option<u32>,
        backend: &str,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let [f0, f1] = self.data.dataset().field_range;
        let iso = iso.unwrap_or(0.5 * (f0 + f1));
        let isos = Isovalues::new(vec![iso]).map_err(|e| IhosValueError::new_err(e.to_string()))?;
        ihos_core::frame::check_size(size.0, size.1)
            .map_err(|e| IhosValueError::new_err(e.to_string()))?;
        let choice = parse::<BackendChoice>(backend)?;
        let (gpu, _) = py
            .detach(|| ihos::sweep::device(choice))
            .map_err(|e| to_py(&e))?;
        let title = format!(
            "what accuracy costs: {}, iso {iso}, {}x{}",
            self.data.dataset().source,
            size.0,
            size.1
        );
        let job = ihos::sweep::Sweep {
            data: Arc::clone(&self.data),
            isos,
            camera: Camera::framing(self.data.bounds()),
            size,
            quick,
            reps: reps.unwrap_or(if quick { 1 } else { 3 }),
            gpu,
        };
        let rows = interruptible(py, progress.as_ref(), |watch| ihos::sweep::run(&job, watch))?
            .map_err(|e| to_py(&e))?;
        let cost = py
            .detach(|| ihos::sweep::curved_cost(&job))
            .map_err(|e| to_py(&e))?;
        let d = PyDict::new(py);
        d.set_item("columns", ihos::sweep::COLUMNS.to_vec())?;
        let cells: Vec<Vec<String>> = rows.iter().map(ihos::sweep::cells).collect();
        d.set_item("rows", cells)?;
        d.set_item(
            "markdown",
            ihos::sweep::report(&rows, &title, cost.as_ref()),
        )?;
        let plot = ihos::sweep::pareto_plot(&rows, &title);
        let (h, w) = (plot.height as usize, plot.width as usize);
        d.set_item(
            "pareto",
            Array3::from_shape_vec((h, w, 4), plot.pixels.as_flattened().to_vec())
                .map_err(|e| IhosValueError::new_err(e.to_string()))?
                .into_pyarray(py),
        )?;
        Ok(d)
    }

    /// Renders one frame (see [`Data::renderer`]; `progress(what, done, total)` is called as
    /// the render moves on, Ctrl-C cancels it); returns the frame's arrays, the report and the
    /// warnings as a dict (`ihos.Image` wraps it).
    #[pyo3(signature = (iso=None, size=(512, 512), method="ihos", backend="auto", depth="quad", camera=(None, None, None, None, None), progress=None))]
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
        camera: CameraArgs,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (mut renderer, request, described) =
            self.renderer(py, iso, size, method, backend, depth, camera)?;
        render_frame(py, &described, progress.as_ref(), |watch| {
            renderer.render(&request, watch)
        })
    }

    /// A session of many frames of the same isosurfaces and settings (see [`Data::renderer`]):
    /// phase 1 runs for the first frame only, later frames with another camera are phase 2.
    #[pyo3(signature = (iso=None, size=(512, 512), method="ihos", backend="auto", depth="quad", camera=(None, None, None, None, None)))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the keyword arguments of a render"
    )]
    fn session(
        &self,
        py: Python<'_>,
        iso: Option<Vec<f64>>,
        size: (u32, u32),
        method: &str,
        backend: &str,
        depth: &str,
        camera: CameraArgs,
    ) -> PyResult<Session> {
        let (renderer, request, described) =
            self.renderer(py, iso, size, method, backend, depth, camera)?;
        Ok(Session {
            renderer: Mutex::new(renderer),
            request,
            described,
        })
    }
}

/// Many frames of one dataset and settings, phase 1 reused while only the camera changes.
#[pyclass(module = "ihos._ihos", frozen)]
struct Session {
    renderer: Mutex<Renderer>,
    /// The first frame's request: its camera is the default of later ones.
    request: FrameRequest,
    described: String,
}

#[pymethods]
impl Session {
    /// The session's default camera, as a dict.
    fn camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        camera_dict(py, &self.request.camera)
    }

    /// Renders a frame from `camera` (over the session's default camera); as `Data.render`.
    #[pyo3(signature = (camera=(None, None, None, None, None), progress=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        camera: CameraArgs,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let request = FrameRequest {
            camera: camera_over(camera, self.request.camera)?,
            ..self.request
        };
        // The lock is taken on the worker thread, never while holding the GIL.
        render_frame(py, &self.described, progress.as_ref(), |watch| {
            let mut renderer = match self.renderer.lock() {
                Ok(r) => r,
                Err(poisoned) => poisoned.into_inner(),
            };
            renderer.render(&request, watch)
        })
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
    rgba: PyReadonlyArray3<'py, u8>,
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
    m.add_class::<Steps>()?;
    m.add_function(wrap_pyfunction!(series, m)?)?;
    m.add_class::<Session>()?;
    m.add_function(wrap_pyfunction!(builtin, m)?)?;
    m.add_function(wrap_pyfunction!(from_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(orbit, m)?)?;
    m.add_function(wrap_pyfunction!(render_scene, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    Ok(())
}
