"""Type stubs of the native module (the public API is ``ihos``'s)."""

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

# eye, target, up, field of view (perspective) or visible height (orthographic); None: default.
CameraArgs = Tuple[
    Optional[List[float]], Optional[List[float]], Optional[List[float]], Optional[float], Optional[float]
]
Progress = Optional[Callable[[str, int, int], Any]]

class Data:
    def info(self) -> Dict[str, Any]: ...
    def framing(self) -> Dict[str, Any]: ...
    def probe(self, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def sweep(
        self,
        iso: Optional[float] = None,
        size: Tuple[int, int] = (256, 256),
        quick: bool = True,
        reps: Optional[int] = None,
        backend: str = "auto",
        progress: Progress = None,
    ) -> Dict[str, Any]: ...
    def render(
        self,
        iso: Optional[List[float]] = None,
        size: Tuple[int, int] = (512, 512),
        method: str = "ihos",
        backend: str = "auto",
        depth: str = "quad",
        camera: CameraArgs = (None, None, None, None, None),
        progress: Progress = None,
    ) -> Dict[str, Any]: ...
    def session(
        self,
        iso: Optional[List[float]] = None,
        size: Tuple[int, int] = (512, 512),
        method: str = "ihos",
        backend: str = "auto",
        depth: str = "quad",
        camera: CameraArgs = (None, None, None, None, None),
    ) -> "Session": ...

class Session:
    def camera(self) -> Dict[str, Any]: ...
    def render(
        self, camera: CameraArgs = (None, None, None, None, None), progress: Progress = None
    ) -> Dict[str, Any]: ...

class Steps:
    def times(self) -> List[float]: ...
    def load(self, i: int) -> Data: ...

def series(
    path: str,
    field: Optional[str] = None,
    component: Optional[str] = None,
    allow_non_affine: bool = False,
    soln: Optional[str] = None,
) -> Steps: ...
def read(
    path: str,
    field: Optional[str] = None,
    gf: Optional[str] = None,
    component: Optional[str] = None,
    allow_non_affine: bool = False,
    soln: Optional[str] = None,
) -> Data: ...
def builtin(name: str, field: Optional[str] = None) -> Data: ...
def from_arrays(
    blocks: Sequence[Tuple[str, npt.NDArray[np.float64], npt.NDArray[np.float64]]],
    field: str = "field",
    allow_non_affine: bool = False,
) -> Data: ...
def render_scene(
    path: Optional[str],
    size: Optional[Tuple[int, int]] = None,
    backend: Optional[str] = None,
    progress: Progress = None,
    text: Optional[str] = None,
) -> Dict[str, Any]: ...
def orbit(camera: CameraArgs, dx: float, dy: float) -> Dict[str, Any]: ...
def encode_png(rgba: npt.NDArray[np.uint8]) -> bytes: ...
