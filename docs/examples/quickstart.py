"""docs/python.md's worked example: a PyFR run's density, its facts, a probe, two renders
(iHOS and the exact renderer) and what they differ by. Run from anywhere:

    python docs/examples/quickstart.py [OUTPUT_DIR]
"""

import pathlib
import sys

import numpy as np

import ihos

root = pathlib.Path(__file__).resolve().parents[2]
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")

# A PyFR Taylor–Green vortex exported with `pyfr export -p double` (degree-4 hexahedra).
ds = ihos.read(root / "tests" / "data" / "pyfr-tgv-hex-p4.vtu")
print(ds.info["cells"], "cells, density in", ds.info["range"])

# The field at points of your choosing (NaN outside the mesh).
print("density at the origin:", ds.probe([[0.0, 0.0, 0.0]])[0])

# The isosurface rho = 1.02, on the CPU; in Jupyter, `img` alone displays it.
img = ds.render(iso=1.02, size=(256, 256), backend="cpu")
print(img, "phase 1 %.3f s, phase 2 %.3f s" % (img.report["phase1_s"], img.report["phase2_s"]))
img.save(str(out / "tgv.png"))

# What accuracy costs: the exact renderer's picture of the same view, and the depth error.
exact = ds.render(iso=1.02, size=(256, 256), method="exact")
both = img.hit & exact.hit
print("pixels that differ in coverage:", int(np.sum(img.hit != exact.hit)))
print("largest depth difference: %.1e" % np.max(np.abs(img.depth[both] - exact.depth[both])))
