"""Curved test meshes with an analytic answer, made with PyMFEM (`pip install mfem`, 4.10).

For each shape (hexahedra, tetrahedra, prisms): a 2x2x1 Cartesian mesh of [0,1]^3 given
order-3 H1 geometry (`SetCurvature(3)`), bent into a quarter of a thick cylindrical shell
(r = 1 + x, angle = pi/2 * y, z), then the field |x|^2 interpolated in L2 at order 6 — with
geometry of order 3 the field is a polynomial of order 6 in the reference coordinates, so
the interpolant is |x|^2 exactly and its isosurfaces are spheres about the origin. Written
as MFEM native files (`Mesh.Print`, `GridFunction.Save`) with probes: 100 points at random
reference coordinates of random elements, their world position by MFEM's own element
transformation and the value by `GridFunction::GetValue` (columns x,y,z,cell,value); and as
MFEM's ParaView export (`ParaViewDataCollection`, high-order output: VTK Lagrange cells).

Also one of MFEM's own example meshes, `toroid-hex.mesh` (hexahedra with H1_3D_P3 nodes,
from the PyMFEM wheel's `mfem/external/ser/data`), copied unchanged, with the field
`x*y + z^2 + 0.5*x` interpolated onto L2_3D_P2 and probes as above.

And two of MFEM's example meshes whose geometry is in the legacy `Cubic` collection
(equispaced order-3 nodes): `escher-p3.mesh` (tetrahedra) and `fichera-q3.mesh` (hexahedra),
read by MFEM and printed again (MFEM re-orients elements when it reads a mesh, and the field
belongs to the mesh as MFEM holds it), with `sin(x) + y*z` on L2_3D_P2 and probes as above.

Run from this directory: python3 make.py
"""

import math
import os
import random
import shutil

import mfem.ser as mfem

random.seed(20261224)


def bend(x, y, z):
    r, a = 1.0 + x, 0.5 * math.pi * y
    return (r * math.cos(a), r * math.sin(a), z)


class Bend(mfem.VectorPyCoefficient):
    def EvalValue(self, p):
        return bend(p[0], p[1], p[2])


def reference_point(geom):
    """A random point of MFEM's reference element of `geom`."""
    while True:
        a, b, c = random.random(), random.random(), random.random()
        if geom == mfem.Geometry.CUBE:
            return a, b, c
        if geom == mfem.Geometry.TETRAHEDRON and a + b + c <= 1.0:
            return a, b, c
        if geom == mfem.Geometry.PRISM and a + b <= 1.0:
            return a, b, c


def write(name, mesh, gf, print_mesh=True):
    if print_mesh:
        mesh.Print(name + ".mesh", 17)
    gf.Save(name + ".gf", 17)
    with open(name + ".probes.csv", "w") as out:
        out.write("# written by tests/data/curved/make.py with PyMFEM 4.10:"
                  " world points by the element transformation, values by GetValue\n")
        out.write("x,y,z,cell,value\n")
        for _ in range(100):
            e = random.randrange(mesh.GetNE())
            ip = mfem.IntegrationPoint()
            ip.Set3(*reference_point(mesh.GetElementBaseGeometry(e)))
            t = mesh.GetElementTransformation(e)
            x = [float(c) for c in t.Transform(ip)]
            v = gf.GetValue(e, ip)
            out.write(f"{x[0]!r},{x[1]!r},{x[2]!r},{e},{v!r}\n")


class Field(mfem.PyCoefficient):
    def __init__(self, f):
        super().__init__()
        self.f = f

    def EvalValue(self, p):
        return self.f(p[0], p[1], p[2])


def radius_squared(x, y, z):
    return x * x + y * y + z * z


for kind, element in [("hex", mfem.Element.HEXAHEDRON), ("tet", mfem.Element.TETRAHEDRON),
                      ("prism", mfem.Element.WEDGE)]:
    mesh = mfem.Mesh.MakeCartesian3D(2, 2, 1, element, 1.0, 1.0, 1.0)
    mesh.SetCurvature(3)
    mesh.Transform(Bend(3))
    fec = mfem.L2_FECollection(6, 3)
    space = mfem.FiniteElementSpace(mesh, fec)
    gf = mfem.GridFunction(space)
    gf.ProjectCoefficient(Field(radius_squared))
    write(f"shell-{kind}-g3", mesh, gf)
    # MFEM's own VTK Lagrange export of the same mesh and field (the cells at the field's
    # order 6, binary Float64 with zlib), from the objects in memory: MFEM re-orients
    # tetrahedra when it reads a mesh file, so a reloaded mesh no longer matches the field.
    dc = mfem.ParaViewDataCollection(f"shell-{kind}-g3", mesh)
    dc.SetPrefixPath("paraview")
    dc.SetLevelsOfDetail(6)
    dc.SetHighOrderOutput(True)
    dc.SetDataFormat(mfem.VTKFormat_BINARY)
    dc.RegisterField("r2", gf)
    dc.SetCycle(0)
    dc.SetTime(0.0)
    dc.Save()
    shutil.move(f"paraview/shell-{kind}-g3/Cycle000000/proc000000.vtu", f"shell-{kind}-g3.vtu")
    shutil.rmtree("paraview")

source = os.path.join(os.path.dirname(mfem.__file__), "external/ser/data/toroid-hex.mesh")
shutil.copyfile(source, "toroid-hex.mesh")
mesh = mfem.Mesh("toroid-hex.mesh")
space = mfem.FiniteElementSpace(mesh, mfem.L2_FECollection(2, 3))
gf = mfem.GridFunction(space)
gf.ProjectCoefficient(Field(lambda x, y, z: x * y + z * z + 0.5 * x))
write("toroid-hex", mesh, gf, print_mesh=False)

for name in ["escher-p3", "fichera-q3"]:
    mesh = mfem.Mesh(os.path.join(os.path.dirname(mfem.__file__), f"external/ser/data/{name}.mesh"))
    space = mfem.FiniteElementSpace(mesh, mfem.L2_FECollection(2, 3))
    gf = mfem.GridFunction(space)
    gf.ProjectCoefficient(Field(lambda x, y, z: math.sin(x) + y * z))
    write(name, mesh, gf)
