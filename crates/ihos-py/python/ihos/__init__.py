"""ihos: the exact isosurfaces of high-order finite-element data, as numpy arrays.

Read a dataset (``ihos.read`` for ``.vtu``/``.pvtu``/``.pvd`` and MFEM ``.mesh`` + ``.gf``
files, ``ihos.builtin`` for the built-in ones), ask it for its facts (``Dataset.info``) and
field values (``Dataset.probe``), and render its isosurfaces (``Dataset.render``) to an
``Image`` of numpy arrays that shows itself in Jupyter. The manual is docs/python.md.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = [
    "Error",
    "IhosOSError",
    "IhosValueError",
    "Dataset",
    "Image",
    "read",
    "builtin",
]


class Error(Exception):
    """Every error ihos raises: the library's one-line message, naming the file and place."""


class IhosOSError(Error, OSError):
    """A file that could not be read (missing, unreadable)."""


class IhosValueError(Error, ValueError):
    """Bad input: a malformed file, an unknown field, an invalid parameter or isovalue."""


# The native module raises the classes above (imported by name when an error occurs).
from . import _ihos  # noqa: E402


class Image:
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
        self.rgba: np.ndarray = frame["rgba"]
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

    def png(self) -> bytes:
        """The image as the bytes of a PNG file."""
        return _ihos.encode_png(np.ascontiguousarray(self.rgba))

    def save(self, path: str) -> None:
        """Writes the image as a PNG."""
        with open(path, "wb") as f:
            f.write(self.png())

    def _repr_png_(self) -> bytes:
        return self.png()

    def to_pil(self) -> Any:
        """The image as a Pillow ``Image`` (needs Pillow)."""
        from PIL import Image as PilImage

        return PilImage.fromarray(self.rgba, "RGBA")

    def __repr__(self) -> str:
        h, w = self.depth.shape
        return f"<ihos.Image {w}x{h}, {int(self.hit.sum())} pixels hit>"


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
        eye: Optional[Sequence[float]] = None,
        target: Optional[Sequence[float]] = None,
    ) -> Image:
        """Renders the isosurfaces ``iso`` (a value or a list; default the middle of the
        field's range) at ``size`` (width, height).

        ``method``: ``"ihos"`` (the default), ``"exact"``, ``"certified"`` or ``"linear"``;
        ``backend``: ``"auto"`` (a hardware GPU, else the CPU), ``"cpu"`` or ``"gpu"``;
        ``depth``: ``"quad"`` or ``"exact"``; ``eye`` and ``target`` place the camera (default:
        framing the data). The GIL is released while it renders.
        """
        if iso is not None and not isinstance(iso, (list, tuple, np.ndarray)):
            iso = [iso]
        isos = None if iso is None else [float(v) for v in iso]
        as3 = lambda v: None if v is None else [float(x) for x in v]  # noqa: E731
        frame = self._native.render(
            isos, tuple(size), method, backend, depth, as3(eye), as3(target)
        )
        return Image(frame)

    def __repr__(self) -> str:
        i = self.info
        return f"<ihos.Dataset {i['source']}: {i['cells']} cells, field {i['field']}>"


def read(
    path: str,
    field: Optional[str] = None,
    gf: Optional[str] = None,
    component: Optional[str | int] = None,
    allow_non_affine: bool = False,
) -> Dataset:
    """Reads a ``.vtu``, ``.pvtu``, ``.pvd`` or MFEM ``.mesh`` file (with its GridFunction
    ``gf``): ``field`` picks a point-data array (default the first), ``component`` a vector's
    component index or ``"magnitude"``; ``allow_non_affine`` reads curved cells as their best
    affine fits."""
    comp = None if component is None else str(component)
    return Dataset(_ihos.read(str(path), field, None if gf is None else str(gf), comp, allow_non_affine))


def builtin(name: str, field: Optional[str] = None) -> Dataset:
    """A built-in dataset: ``"tangle"``, ``"dg-flow"`` or ``"large"``."""
    return Dataset(_ihos.builtin(name, field))
