"""Build a small MFEM ParaViewDataCollection time-series fixture with PyMFEM.

Run from this directory:  venv/bin/python make.py
Writes  out/hex/  (order-3 H1 on an 18-hex Cartesian mesh)
and     out/tet/  (order-3 H1 on the same box split into tetrahedra),
each holding a ParaViewDataCollection "run" at 4 times plus per-step probe CSVs.
"""
import math
import os
import shutil

import numpy as np
import mfem
import mfem.ser as mfem_ser

ORDER = 3
TIMES = [0.0, 0.5, 1.0, 1.5]
NPROBES = 30
SX, SY, SZ = 1.5, 1.2, 0.8
SEED = 20261224


def f(x, y, z, t):
    return math.sin(2 * x) * math.cos(3 * y) * math.exp(-z) * (1 + t) + 0.5 * t


class FCoef(mfem_ser.PyCoefficient):
    def __init__(self):
        super().__init__()
        self.t = 0.0

    def EvalValue(self, x):
        return f(x[0], x[1], x[2], self.t)


def build(kind, outdir):
    mesh = mfem_ser.Mesh.MakeCartesian3D(3, 3, 2, mfem_ser.Element.HEXAHEDRON,
                                         SX, SY, SZ)
    if kind == "tet":
        # each hex -> 6 tets (MFEM's standard split); 108 tets
        mesh = mfem_ser.Mesh.MakeSimplicial(mesh)
    fec = mfem_ser.H1_FECollection(ORDER, 3)
    fes = mfem_ser.FiniteElementSpace(mesh, fec)
    gf = mfem_ser.GridFunction(fes)
    coef = FCoef()

    if os.path.exists(outdir):
        shutil.rmtree(outdir)
    os.makedirs(outdir)

    dc = mfem_ser.ParaViewDataCollection("run", mesh)
    dc.SetPrefixPath(outdir)
    dc.SetLevelsOfDetail(ORDER)
    dc.SetHighOrderOutput(True)
    dc.SetDataFormat(mfem_ser.VTKFormat_BINARY)
    dc.SetCompression(True)
    dc.RegisterField("u", gf)

    # probe locations: random element + random reference point strictly inside
    # the reference element, mapped to physical space by the element transformation
    seed = SEED + (0 if kind == "hex" else 1)
    rng = np.random.default_rng(seed)
    probes = []  # (elem, ip, x, y, z)
    ne = mesh.GetNE()
    for _ in range(NPROBES):
        e = int(rng.integers(ne))
        if kind == "hex":
            r = rng.uniform(0.05, 0.95, 3)
        else:
            while True:
                r = rng.uniform(0.02, 0.9, 3)
                if r.sum() < 0.95:
                    break
        ip = mfem_ser.IntegrationPoint()
        ip.Set3(float(r[0]), float(r[1]), float(r[2]))
        T = mesh.GetElementTransformation(e)
        T.SetIntPoint(ip)
        # PyMFEM's Transform(ip) returns the physical point as a numpy array
        X = np.asarray(T.Transform(ip), dtype=float)
        probes.append((e, ip, X[0], X[1], X[2]))

    # cross-check with Mesh.FindPoints (physical -> element/reference point)
    pts = np.array([[p[2], p[3], p[4]] for p in probes])
    count, fp_elems, fp_ips = mesh.FindPoints(pts, warn=False)
    assert count == NPROBES, count

    for k, t in enumerate(TIMES):
        coef.t = t
        gf.ProjectCoefficient(coef)
        dc.SetCycle(k)
        dc.SetTime(t)
        dc.Save()

        rows = []
        maxdiff_fp = 0.0
        maxerr_exact = 0.0
        for i, (e, ip, x, y, z) in enumerate(probes):
            v = gf.GetValue(e, ip)
            v2 = gf.GetValue(int(fp_elems[i]), fp_ips[i])
            maxdiff_fp = max(maxdiff_fp, abs(v - v2))
            maxerr_exact = max(maxerr_exact, abs(v - f(x, y, z, t)))
            rows.append((x, y, z, v))
        path = os.path.join(outdir, "run.step%d.probes.csv" % k)
        with open(path, "w") as fh:
            fh.write("# %s (PyMFEM %s); kind=%s, H1 order %d; cycle=%d time=%.17g; "
                     "value = GridFunction.GetValue(elem, ip) at a random reference "
                     "point ip of a random element (seed %d), x,y,z = "
                     "ElementTransformation.Transform(ip); FindPoints cross-check "
                     "max |diff| = %.3g; max |value - f_exact| = %.3g\n"
                     % (mfem_ser.__name__, mfem.__version__, kind, ORDER, k, t,
                        seed, maxdiff_fp, maxerr_exact))
            fh.write("x,y,z,value\n")
            for x, y, z, v in rows:
                fh.write("%.17g,%.17g,%.17g,%.17g\n" % (x, y, z, v))
        print(kind, k, t, "FindPoints diff", maxdiff_fp, "interp err", maxerr_exact)


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    build("hex", os.path.join(here, "out", "hex"))
    build("tet", os.path.join(here, "out", "tet"))
