"""ihos: the exact isosurfaces of high-order finite-element data, as numpy arrays.

Read a dataset (``ihos.read`` for ``.vtu``/``.pvtu``/``.pvd`` and MFEM ``.mesh`` + ``.gf``
files, ``ihos.builtin`` for the built-in ones, ``ihos.from_arrays`` for cells already in
memory), ask it for its facts (``Dataset.info``) and field values (``Dataset.probe``), and
render its isosurfaces (``Dataset.render``, or ``Dataset.session`` for many views) from a
``Camera`` to an ``Image`` of numpy arrays that shows itself in Jupyter. The manual is
docs/python.md.
"""

from __future__ import annotations

import math
import os
import re
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = [
    "Error",
    "IhosOSError",
    "IhosValueError",
    "Camera",
    "Dataset",
    "Image",
    "Picture",
    "Sweep",
    "Session",
    "Series",
    "read",
    "series",
    "builtin",
    "from_arrays",
    "render_scene",
    "scene_toml",
]

# A progress callback: called with (what, done, total) as a render moves on.
Progress = Callable[[str, int, int], Any]


class Error(Exception):
    """Every error ihos raises: the library's one-line message, naming the file and place."""


class IhosOSError(Error, OSError):
    """A file that could not be read (missing, unreadable)."""


class IhosValueError(Error, ValueError):
    """Bad input: a malformed file, an unknown field, an invalid parameter or isovalue."""


# The native module raises the classes above (imported by name when an error occurs).
from . import _ihos  # noqa: E402


class Picture:
    """An RGBA picture: ``rgba`` (H, W, 4) uint8, row-major, ``y`` down. Shows itself in
    Jupyter."""

    def __init__(self, rgba: np.ndarray):
        self.rgba: np.ndarray = rgba

    def png(self) -> bytes:
        """The picture as the bytes of a PNG file."""
        return _ihos.encode_png(np.ascontiguousarray(self.rgba))

    def save(self, path: str) -> None:
        """Writes the picture as a PNG."""
        with open(path, "wb") as f:
            f.write(self.png())

    def _repr_png_(self) -> bytes:
        return self.png()

    def to_pil(self) -> Any:
        """The picture as a Pillow ``Image`` (needs Pillow)."""
        from PIL import Image as PilImage

        return PilImage.fromarray(self.rgba, "RGBA")

    def __repr__(self) -> str:
        h, w = self.rgba.shape[:2]
        return f"<ihos.Picture {w}x{h}>"


class Image(Picture):
    """One rendered frame.

    Arrays (row-major, ``y`` down): ``rgba`` (H, W, 4) uint8, the shaded colours;
    ``depth`` (H, W) float64, the distance along each pixel's unit view ray, ``inf`` where
    nothing was hit; ``normal`` (H, W, 3) float32, the unit world normal facing the viewer
    (zero where nothing was hit); ``cell`` (H, W) uint32, the cell hit (``2**32 - 1`` where
    none); ``surface`` (H, W) uint8, which isovalue was hit (255 where none). ``report`` is a
    dict of the render's counts and times (seconds), ``warnings`` the hazards ``ihos render``
    would print.
    """

    def __init__(self, frame: Dict[str, Any]):
        super().__init__(frame["rgba"])
        self.depth: np.ndarray = frame["depth"]
        self.normal: np.ndarray = frame["normal"]
        self.cell: np.ndarray = frame["cell"]
        self.surface: np.ndarray = frame["surface"]
        self.report: Dict[str, Any] = frame["report"]
        self.warnings: List[str] = list(frame["warnings"])

    @property
    def hit(self) -> np.ndarray:
        """(H, W) bool: where a surface was hit."""
        return np.isfinite(self.depth)

    def __repr__(self) -> str:
        h, w = self.depth.shape
        return f"<ihos.Image {w}x{h}, {int(self.hit.sum())} pixels hit>"


class Camera:
    """A look-at camera: ``eye`` looking at ``target`` with ``up`` upwards, perspective with
    a vertical field of view ``fov`` (degrees), or orthographic showing a height ``ortho``
    (world units) when that is given."""

    def __init__(
        self,
        eye: Sequence[float],
        target: Sequence[float],
        up: Sequence[float] = (0.0, 0.0, 1.0),
        fov: float = 30.0,
        ortho: Optional[float] = None,
    ):
        self.eye = tuple(float(x) for x in eye)
        self.target = tuple(float(x) for x in target)
        self.up = tuple(float(x) for x in up)
        self.fov = float(fov)
        self.ortho = None if ortho is None else float(ortho)

    @staticmethod
    def _of(d: Dict[str, Any]) -> "Camera":
        return Camera(d["eye"], d["target"], d["up"], d.get("fov", 30.0), d.get("ortho"))

    @staticmethod
    def framing(ds: "Dataset") -> "Camera":
        """The camera renders use by default: the data's bounding box framed from a raised
        three-quarter view."""
        return Camera._of(ds._native.framing())

    def _args(self) -> Tuple[Any, ...]:
        fov = None if self.ortho is not None else self.fov
        return (list(self.eye), list(self.target), list(self.up), fov, self.ortho)

    def orbit(self, dx: float, dy: float) -> "Camera":
        """This camera turned ``dx`` degrees about its up direction and ``dy`` degrees up
        (stopping short of the poles), the distance to the target kept — as the viewer's
        mouse orbits."""
        return Camera._of(_ihos.orbit(self._args(), float(dx), float(dy)))

    def __repr__(self) -> str:
        view = f"ortho={self.ortho}" if self.ortho is not None else f"fov={self.fov}"
        return f"ihos.Camera(eye={self.eye}, target={self.target}, up={self.up}, {view})"


def _camera_args(
    camera: Optional[Camera], eye: Optional[Sequence[float]], target: Optional[Sequence[float]]
) -> Tuple[Any, ...]:
    if camera is not None:
        if eye is not None or target is not None:
            raise IhosValueError("camera: give a Camera or eye and target, not both")
        return camera._args()
    as3 = lambda v: None if v is None else [float(x) for x in v]  # noqa: E731
    return (as3(eye), as3(target), None, None, None)


def _isos(iso: Optional[Sequence[float] | float]) -> Optional[List[float]]:
    if iso is None:
        return None
    if not isinstance(iso, (list, tuple, np.ndarray)):
        iso = [iso]
    return [float(v) for v in iso]


class Session:
    """Many frames of one dataset's isosurfaces with the same settings
    (``Dataset.session``): phase 1 runs for the first frame only; each further frame, from
    another camera, is phase 2 alone (``report["phase1_s"]`` is 0)."""

    def __init__(self, native: Any):
        self._native = native

    @property
    def camera(self) -> Camera:
        """The session's first camera (the default of ``render``)."""
        return Camera._of(self._native.camera())

    def render(self, camera: Optional[Camera] = None, progress: Optional[Progress] = None) -> Image:
        """A frame from ``camera`` (default the session's first); ``progress`` as in
        ``Dataset.render``."""
        args = (None, None, None, None, None) if camera is None else camera._args()
        return Image(self._native.render(args, progress))


def _cell(text: str) -> Any:
    """A CSV cell of the sweep as a Python value: None (empty), a bool, an int, a float or the
    text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


class Sweep:
    """What accuracy costs in time on one dataset (``Dataset.sweep``): every setting of the
    grid timed and compared with the exact renderer's frame.

    ``columns``: the columns of ``ihos sweep``'s ``sweep.csv`` (method, backend, the settings,
    the times in seconds, holes, false hits and wrong pixels in percent, the depth errors of
    the scene diameter, ``error_p99`` — the 99th percentile of the per-pixel error, a hole or a
    false hit counting 1 —, ``pareto``); ``rows``: one dict per setting, keyed by them (None
    where a method has no such setting); ``table``: the rows as a pandas ``DataFrame`` where
    pandas is installed, else the list; ``markdown``: the table ``ihos sweep`` writes as
    ``sweep.md``; ``pareto``: the plot of error p99 against time (a ``Picture``: shows itself
    in Jupyter, ``save(path)``). ``docs/accuracy.md`` says how to read them.
    """

    def __init__(self, native: Dict[str, Any]):
        self.columns: List[str] = list(native["columns"])
        self.rows: List[Dict[str, Any]] = [
            {c: _cell(v) for c, v in zip(self.columns, row)} for row in native["rows"]
        ]
        self.markdown: str = native["markdown"]
        self.pareto = Picture(native["pareto"])

    @property
    def table(self) -> Any:
        """The rows as a pandas ``DataFrame`` (where pandas is installed; else the list)."""
        try:
            import pandas
        except ImportError:
            return self.rows
        return pandas.DataFrame(self.rows, columns=self.columns)

    def _repr_markdown_(self) -> str:
        return self.markdown

    def __repr__(self) -> str:
        front = sum(1 for r in self.rows if r["pareto"])
        return f"<ihos.Sweep {len(self.rows)} settings, {front} on the Pareto front>"


class Dataset:
    """A dataset read once and prepared for every render (cell ranges, bounds)."""

    def __init__(self, native: Any):
        self._native = native

    @property
    def info(self) -> Dict[str, Any]:
        """Source, field, cell count, curved cells and their geometry orders, polynomial
        degrees (degree: cell count), the field's range and the bounding box."""
        return self._native.info()

    def probe(self, points: Any) -> np.ndarray:
        """The field at each of the (N, 3) world points (NaN where no cell holds one)."""
        pts = np.ascontiguousarray(np.atleast_2d(np.asarray(points, dtype=np.float64)))
        return self._native.probe(pts)

    def render(
        self,
        iso: Optional[Sequence[float] | float] = None,
        size: Tuple[int, int] = (512, 512),
        method: str = "ihos",
        backend: str = "auto",
        depth: str = "quad",
        camera: Optional[Camera] = None,
        eye: Optional[Sequence[float]] = None,
        target: Optional[Sequence[float]] = None,
        progress: Optional[Progress] = None,
    ) -> Image:
        """Renders the isosurfaces ``iso`` (a value or a list; default the middle of the
        field's range) at ``size`` (width, height).

        ``method``: ``"ihos"`` (the default), ``"exact"``, ``"certified"`` or ``"linear"``;
        ``backend``: ``"auto"`` (a hardware GPU, else the CPU), ``"cpu"`` or ``"gpu"``;
        ``depth``: ``"quad"`` or ``"exact"``; ``camera`` a ``Camera``, or ``eye`` and
        ``target`` alone (default: ``Camera.framing(self)``). ``progress(what, done, total)``
        is called as the render moves on (e.g. to drive a tqdm bar). The GIL is released
        while it renders; Ctrl-C cancels it (``KeyboardInterrupt``).
        """
        frame = self._native.render(
            _isos(iso), tuple(size), method, backend, depth,
            _camera_args(camera, eye, target), progress,
        )
        return Image(frame)

    def session(
        self,
        iso: Optional[Sequence[float] | float] = None,
        size: Tuple[int, int] = (512, 512),
        method: str = "ihos",
        backend: str = "auto",
        depth: str = "quad",
        camera: Optional[Camera] = None,
    ) -> Session:
        """A ``Session`` of many frames with these settings (as ``render``'s), phase 1
        computed once."""
        return Session(
            self._native.session(
                _isos(iso), tuple(size), method, backend, depth, _camera_args(camera, None, None)
            )
        )

    def sweep(
        self,
        iso: Optional[float] = None,
        size: Tuple[int, int] = (256, 256),
        quick: bool = True,
        reps: Optional[int] = None,
        backend: str = "auto",
        progress: Optional[Progress] = None,
    ) -> Sweep:
        """What accuracy costs in time, as ``ihos sweep`` measures it: at the isovalue ``iso``
        (default the middle of the field's range) and ``size``, from the framing camera, the
        ``quick`` grid (a first look) or the whole one, each setting timed over ``reps``
        repetitions after a warm-up (default 1 quick, else 3) and compared with the exact
        renderer; iHOS's GPU rows where ``backend`` is ``"auto"`` and a GPU device opens (or
        ``"gpu"``; ``"cpu"``: none). ``progress(what, done, total)`` counts the settings;
        Ctrl-C stops between them."""
        return Sweep(
            self._native.sweep(
                None if iso is None else float(iso), tuple(size), quick, reps, backend, progress
            )
        )

    def __repr__(self) -> str:
        i = self.info
        return f"<ihos.Dataset {i['source']}: {i['cells']} cells, field {i['field']}>"


def read(
    path: str,
    field: Optional[str] = None,
    gf: Optional[str] = None,
    component: Optional[str | int] = None,
    allow_non_affine: bool = False,
    soln: Optional[str] = None,
) -> Dataset:
    """Reads a ``.vtu``, ``.pvtu``, ``.pvd`` or MFEM ``.mesh`` file (with its GridFunction
    ``gf``), or PyFR's own files: a ``.pyfrm`` mesh with its solution ``soln`` (``.pyfrs``), or
    a ``.pyfrs`` alone (its mesh found beside it by ``mesh-uuid``). ``field`` picks a point-data
    array (default the first; for PyFR ``rho``, ``rhou``, …, ``E``, ``u``, ``v``, ``w``, ``p``
    or ``velocity``), ``component`` a vector's component index or ``"magnitude"``;
    ``allow_non_affine`` reads curved cells as their best affine fits."""
    comp = None if component is None else str(component)
    opt = lambda p: None if p is None else str(p)
    return Dataset(_ihos.read(str(path), field, opt(gf), comp, allow_non_affine, opt(soln)))


class Series:
    """A run's time steps, as ``series`` lists them: ``times``, ``len()``, ``series[i]`` (a
    ``Dataset``, read when asked for) and iteration over ``(time, Dataset)`` pairs, each step
    read in its turn."""

    def __init__(self, native: Any) -> None:
        self._native = native
        self.times: List[float] = list(native.times())

    def __len__(self) -> int:
        return len(self.times)

    def __getitem__(self, i: int) -> Dataset:
        if i < 0:
            i += len(self.times)
        return Dataset(self._native.load(i))

    def __iter__(self) -> Iterator[Tuple[float, Dataset]]:
        for i, t in enumerate(self.times):
            yield t, self[i]

    def __repr__(self) -> str:
        return f"<ihos.Series of {len(self.times)} steps, t = {self.times[0]} … {self.times[-1]}>"


def series(
    path: str,
    field: Optional[str] = None,
    component: Optional[str | int] = None,
    allow_non_affine: bool = False,
    soln: Optional[str] = None,
) -> Series:
    """A run's time steps: a ``.pvd`` collection (ParaView's, MFEM's ParaView data
    collections), or PyFR solutions by a pattern — ``series("mesh.pyfrm", soln="run-*.pyfrs")``
    or ``series("run-*.pyfrs")`` — in time order; any other data is a series of one step.
    ``field``, ``component`` and ``allow_non_affine`` as for ``read``."""
    comp = None if component is None else str(component)
    opt = lambda p: None if p is None else str(p)
    return Series(_ihos.series(str(path), field, comp, allow_non_affine, opt(soln)))


def builtin(name: str, field: Optional[str] = None) -> Dataset:
    """A built-in dataset: ``"tangle"``, ``"dg-flow"`` or ``"large"``."""
    return Dataset(_ihos.builtin(name, field))


def from_arrays(
    kind: str | Sequence[Tuple[str, Any, Any]],
    points: Any = None,
    values: Any = None,
    field: str = "field",
    allow_non_affine: bool = False,
) -> Dataset:
    """A dataset from arrays in memory: cells of ``kind`` (``"hexahedron"``,
    ``"tetrahedron"`` or ``"wedge"``), ``points`` of shape (cells, nodes, 3) — each cell's
    Lagrange nodes, the shape's vertices first in VTK's order, then (affine cells) the other
    nodes in any order or (curved cells) in VTK's Lagrange order — and the field's
    ``values`` at them, of shape (cells, nodes); the degree follows from ``nodes``. Cells of
    several kinds: a list of ``(kind, points, values)`` as the first argument."""
    blocks = kind if points is None and not isinstance(kind, str) else [(kind, points, values)]
    native = [
        (
            str(k),
            np.ascontiguousarray(np.asarray(p, dtype=np.float64)),
            np.ascontiguousarray(np.asarray(v, dtype=np.float64)),
        )
        for k, p, v in blocks
    ]
    for b, (_, p, v) in enumerate(native):
        if p.ndim != 3 or v.ndim != 2:
            raise IhosValueError(
                f"block {b}: points of shape {p.shape} and values of shape {v.shape}: "
                "expected (cells, nodes, 3) and (cells, nodes)"
            )
    return Dataset(_ihos.from_arrays(native, field, allow_non_affine))


def render_scene(
    scene: Union[str, "os.PathLike[str]", Mapping[str, Any]],
    size: Optional[Tuple[int, int]] = None,
    backend: Optional[str] = None,
    progress: Optional[Progress] = None,
) -> Image:
    """Renders a scene as ``ihos render --scene`` does: a scene file (``.toml``: its data,
    surfaces, lights, effects and camera; the schema is in docs/guide.md), or a dict of the
    same tables and keys (``{"data": {"builtin": "tangle"}, "surface": [{"iso": 0.0}]}``; its
    relative paths from the current folder, its errors naming ``<scene dict>`` and a line of
    ``scene_toml(scene)``), at ``size`` when given (else the scene's, else 512x512) on
    ``backend`` when given (else the scene's); ``progress`` and Ctrl-C as in
    ``Dataset.render``."""
    size = None if size is None else tuple(size)
    if isinstance(scene, Mapping):
        return Image(_ihos.render_scene(None, size, backend, progress, scene_toml(scene)))
    return Image(_ihos.render_scene(os.fspath(scene), size, backend, progress))


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(key: Any) -> str:
    if not isinstance(key, str):
        raise IhosValueError(f"scene key {key!r}: keys are strings")
    if _BARE_KEY.match(key):
        return key
    return _toml_string(key)


def _toml_string(text: str) -> str:
    escaped = []
    for ch in text:
        if ch in ('"', "\\"):
            escaped.append("\\" + ch)
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            escaped.append(f"\\u{ord(ch):04x}")
        else:
            escaped.append(ch)
    return '"' + "".join(escaped) + '"'


def _toml_value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise IhosValueError(f"scene key {where}: {value} is not a finite number")
        return repr(float(value))
    if isinstance(value, (str, os.PathLike)):
        return _toml_string(os.fspath(value))
    if isinstance(value, Mapping):
        items = (f"{_toml_key(k)} = {_toml_value(v, f'{where}.{k}')}" for k, v in value.items())
        return "{ " + ", ".join(items) + " }"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise IhosValueError(
        f"scene key {where}: a {type(value).__name__} (expected a number, string, bool, list "
        "or dict)"
    )


def scene_toml(scene: Mapping[str, Any]) -> str:
    """The scene file a dict of scene tables is (``render_scene`` renders a dict as this
    text): each table under its header, each list of tables (``surface``, ``light``...) as
    ``[[name]]`` entries, nested tables inline."""
    lines: List[str] = []
    for key, value in scene.items():
        name = _toml_key(key)
        if isinstance(value, Mapping):
            lines.append(f"[{name}]")
            lines.extend(f"{_toml_key(k)} = {_toml_value(v, f'{key}.{k}')}" for k, v in value.items())
        elif isinstance(value, (list, tuple)) and all(isinstance(v, Mapping) for v in value):
            for i, table in enumerate(value):
                lines.append(f"[[{name}]]")
                lines.extend(
                    f"{_toml_key(k)} = {_toml_value(v, f'{key}[{i}].{k}')}" for k, v in table.items()
                )
        else:
            raise IhosValueError(
                f"scene key {key}: a scene's top level holds tables (dicts) and lists of tables"
            )
    return "\n".join(lines) + "\n"
