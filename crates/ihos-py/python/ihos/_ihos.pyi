"""Type stubs of the native module (the public API is ``ihos``'s)."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

class Data:
    def info(self) -> Dict[str, Any]: ...
    def probe(self, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def render(
        self,
        iso: Optional[List[float]] = None,
        size: Tuple[int, int] = (512, 512),
        method: str = "ihos",
        backend: str = "auto",
        depth: str = "quad",
        eye: Optional[List[float]] = None,
        target: Optional[List[float]] = None,
    ) -> Dict[str, Any]: ...

def read(
    path: str,
    field: Optional[str] = None,
    gf: Optional[str] = None,
    component: Optional[str] = None,
    allow_non_affine: bool = False,
) -> Data: ...
def builtin(name: str, field: Optional[str] = None) -> Data: ...
def encode_png(rgba: npt.NDArray[np.uint8]) -> bytes: ...
