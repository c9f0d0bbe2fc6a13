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

# Data already in memory: a DG-style array of cells, each with its own Lagrange nodes (the
# vertices first, in VTK's order) and the field's values there — here 8 degree-2 hexahedra
# over [-1, 1]^3 carrying |x|^2, so the isosurface 0.64 is the sphere of radius 0.8.
vertices = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2)]
lattice = [(i, j, k) for k in range(3) for j in range(3) for i in range(3)]
order = vertices + [ijk for ijk in lattice if ijk not in vertices]
corners = [(x, y, z) for z in (-1, 0) for y in (-1, 0) for x in (-1, 0)]
points = np.array([[[c[a] + 0.5 * n[a] for a in range(3)] for n in order] for c in corners])
sphere = ihos.from_arrays("hexahedron", points, np.sum(points**2, axis=-1), field="r2")

# Many views of one dataset: a session computes phase 1 once, each orbit step is phase 2.
session = sphere.session(iso=0.64, size=(128, 128), backend="cpu")
camera = session.camera
for step in range(4):
    frame = session.render(camera)
    print("orbit step %d: %d pixels, phase 1 %.3f s" % (step, frame.hit.sum(), frame.report["phase1_s"]))
    camera = camera.orbit(30, 0)
frame.save(str(out / "sphere.png"))
