"""Make small Gmsh .msh fixtures (high-order volume meshes + scalar fields + probe oracle).

Run:  venv/bin/python make_fixtures.py      (from /work/fixtures/gmsh)

Everything is deterministic (numpy RNG with fixed seeds).  Output goes to ./out/.
"""
import math
import os

import gmsh
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "out")
os.makedirs(OUT, exist_ok=True)
NPROBE = 50
LOG = []


def log(*a):
    s = " ".join(str(x) for x in a)
    print(s)
    LOG.append(s)


def p(name):
    return os.path.join(OUT, name)


# ---------------------------------------------------------------- geometry ---

def mesh_hex_box(order):
    """Box [0,2]x[0,1]x[0,1.5], 2x2x2 transfinite hexahedra."""
    gmsh.model.add("hexbox")
    gmsh.model.occ.addBox(0, 0, 0, 2, 1, 1.5)
    gmsh.model.occ.synchronize()
    for _, c in gmsh.model.getEntities(1):
        gmsh.model.mesh.setTransfiniteCurve(c, 3)  # 3 nodes -> 2 elements per edge
    for _, s in gmsh.model.getEntities(2):
        gmsh.model.mesh.setTransfiniteSurface(s)
        gmsh.model.mesh.setRecombine(2, s)
    gmsh.model.mesh.setTransfiniteVolume(1)
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(order)


def mesh_hex_curved(order):
    """Quarter cylindrical annulus 1<=r<=2, 0<=theta<=pi/2, 0<=z<=1; 3x4x2 hexes."""
    gmsh.model.add("hexcurved")
    g = gmsh.model.geo
    c = g.addPoint(0, 0, 0)
    p1 = g.addPoint(1, 0, 0)
    p2 = g.addPoint(2, 0, 0)
    p3 = g.addPoint(0, 2, 0)
    p4 = g.addPoint(0, 1, 0)
    l1 = g.addLine(p1, p2)
    a1 = g.addCircleArc(p2, c, p3)
    l2 = g.addLine(p3, p4)
    a2 = g.addCircleArc(p4, c, p1)
    cl = g.addCurveLoop([l1, a1, l2, a2])
    s = g.addPlaneSurface([cl])
    g.mesh.setTransfiniteCurve(l1, 4)
    g.mesh.setTransfiniteCurve(l2, 4)
    g.mesh.setTransfiniteCurve(a1, 5)
    g.mesh.setTransfiniteCurve(a2, 5)
    g.mesh.setTransfiniteSurface(s)
    g.mesh.setRecombine(2, s)
    g.extrude([(2, s)], 0, 0, 1, numElements=[2], recombine=True)
    g.synchronize()
    gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)  # (default) high-order nodes snapped to the CAD arcs
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(order)


def mesh_tet_box(order):
    """Unit cube, unstructured tetrahedra (coarse)."""
    gmsh.model.add("tetbox")
    gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
    gmsh.model.occ.synchronize()
    gmsh.option.setNumber("Mesh.MeshSizeMin", 1.0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 1.0)
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(order)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", 1e22)


def mesh_prism(order):
    """Unit square triangulated (size 0.5) extruded to z in [0,1] with 2 layers -> prisms."""
    gmsh.model.add("prism")
    g = gmsh.model.geo
    pts = [g.addPoint(x, y, 0, 0.5) for x, y in [(0, 0), (1, 0), (1, 1), (0, 1)]]
    lines = [g.addLine(pts[i], pts[(i + 1) % 4]) for i in range(4)]
    s = g.addPlaneSurface([g.addCurveLoop(lines)])
    g.extrude([(2, s)], 0, 0, 1, numElements=[2], recombine=True)
    g.synchronize()
    gmsh.model.mesh.generate(3)
    gmsh.model.mesh.setOrder(order)


# ------------------------------------------------------------------ fields ---

def f_hex_q3(x, y, z):  # in Q3 (degree <= 3 in each variable): exact on affine hex64
    return 1.0 + x**3 - 2.0 * x * y**2 * z + 0.5 * y**3 * z**3 - 0.25 * x**2 * z


def f_curved(x, y, z):  # smooth, not polynomial in reference coords of curved hex27
    return np.sin(x) * np.cos(0.7 * y) + (x * x + y * y) * z


def f_tet_p4(x, y, z):  # total degree 4: exact on (affine) tet35
    return x**4 - 3.0 * x**2 * y * z + y**2 * z**2 + 2.0 * z - 1.0 + 0.5 * x * y


def f_prism(x, y, z):  # in P2(x,y) x P2(z): exact on affine prism18
    return 1.0 + x**2 - x * y + 2.0 * y**2 * z**2 - z


def g_deg4(x, y, z):  # total-degree-4 polynomial for the ElementNodeData/InterpolationScheme views
    return (x**4 - 2.0 * x * y * z**2 + 0.5 * y**3 * x + z**4 - 1.5 * y**2
            + 0.25 * x * z + 3.0 * y - 0.75)


def f_time(x, y, z, t):  # smooth time-dependent field for the time series
    return np.sin(math.pi * x / 2.0) * np.cos(math.pi * y) * np.exp(-z) * (1.0 + t) + t


TIMES = [0.0, 0.5, 1.25]

# monomials u^a v^b w^c with a+b+c <= 4, ordered by total degree then lexicographic (a desc)
EXP4 = [(a, b, n - a - b) for n in range(5) for a in range(n, -1, -1) for b in range(n - a, -1, -1)]
assert len(EXP4) == 35


def mono(uvw, exps):
    u, v, w = uvw[:, 0], uvw[:, 1], uvw[:, 2]
    return np.stack([u**a * v**b * w**c for a, b, c in exps], axis=1)


# ------------------------------------------------------------------ helpers ---

def vol_elements():
    """(elementType, elementTags, nodeTags) of the single 3D element type."""
    types, tags, nodes = gmsh.model.mesh.getElements(3)
    assert len(types) == 1, types
    return int(types[0]), np.array(tags[0], dtype=np.int64), np.array(nodes[0], dtype=np.int64)


def node_coords():
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    return np.array(tags, dtype=np.int64), np.array(xyz).reshape(-1, 3)


def describe_mesh(name):
    types, tags, nodes = gmsh.model.mesh.getElements()
    ntags, _ = node_coords()
    log(f"  {name}: {len(ntags)} nodes")
    for t, tt in zip(types, tags):
        nm, dim, order, nn, _, _ = gmsh.model.mesh.getElementProperties(t)
        log(f"    type {t:3d} '{nm}' dim {dim} order {order}: {len(tt)} elements, {nn} nodes each")


def ref_samples(family, n, rng):
    """n random points strictly inside the reference element."""
    if family == "Hexahedron":
        return rng.uniform(-0.9, 0.9, size=(n, 3))
    if family == "Tetrahedron":
        pts = []
        while len(pts) < n:
            q = rng.uniform(0.02, 0.96, size=3)
            if q.sum() < 0.96:
                pts.append(q)
        return np.array(pts)
    if family == "Prism":
        pts = []
        while len(pts) < n:
            q = rng.uniform(0.02, 0.96, size=2)
            if q.sum() < 0.96:
                pts.append([q[0], q[1], rng.uniform(-0.9, 0.9)])
        return np.array(pts)
    raise ValueError(family)


def interp_values(family, etype, func, coef, rng):
    """Per-element values v (len d) so that sum_i v_i f_i(u,v,w) ~= func(x(u,v,w)),
    f_i = sum_j coef[i][j] mono_j.  Least squares at 80 sample points per element
    (exact when func o x is in the monomial span, e.g. affine elements)."""
    uvw = ref_samples(family, 80, rng)
    _, _, coord = gmsh.model.mesh.getJacobians(etype, uvw.ravel().tolist())
    coord = np.array(coord).reshape(-1, len(uvw), 3)
    M = mono(uvw, EXP4)  # (80, 35)
    vals, maxres = [], 0.0
    for xyz in coord:
        rhs = func(xyz[:, 0], xyz[:, 1], xyz[:, 2])
        a, *_ = np.linalg.lstsq(M, rhs, rcond=None)  # monomial coefficients
        maxres = max(maxres, float(np.max(np.abs(M @ a - rhs))))
        v = np.linalg.solve(coef.T, a)  # coef^T v = a
        vals.append(v)
    return vals, maxres


def make_coef(kind):
    d = len(EXP4)
    if kind == "identity":
        return np.eye(d)
    # non-identity, well conditioned: unit upper-triangular with a few off-diagonals
    C = np.eye(d)
    for i in range(d - 1):
        C[i, i + 1] = 0.5
    for i in range(d - 3):
        C[i, i + 3] = -0.25
    C *= 1.0 + 0.1 * np.arange(d)[:, None] / d  # scale rows
    return C


def write_view(tag, fname, version=4.1, binary=0):
    gmsh.option.setNumber("Mesh.MshFileVersion", version)
    gmsh.option.setNumber("Mesh.Binary", binary)
    gmsh.view.write(tag, p(fname))
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 0)
    log(f"  wrote {fname} ({os.path.getsize(p(fname))} bytes)")


def write_mesh(fname, version=4.1, binary=0):
    gmsh.option.setNumber("Mesh.MshFileVersion", version)
    gmsh.option.setNumber("Mesh.Binary", binary)
    gmsh.write(p(fname))
    gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
    gmsh.option.setNumber("Mesh.Binary", 0)
    log(f"  wrote {fname} ({os.path.getsize(p(fname))} bytes)")


def probe_csv(tag, fname, pts, how, exact=None, step=-1, tol_exact=None):
    rows, maxerr = [], 0.0
    for x, y, z in pts:
        vals, dist = gmsh.view.probe(tag, x, y, z, step=step, numComp=1, distanceMax=0.0, dim=3)
        assert len(vals) == 1, (fname, x, y, z, vals)
        assert dist == 0.0, (fname, dist)
        v = vals[0]
        if exact is not None:
            maxerr = max(maxerr, abs(v - exact(x, y, z)))
        rows.append((x, y, z, v))
    vmin = min(r[3] for r in rows)
    vmax = max(r[3] for r in rows)
    with open(p(fname), "w") as f:
        f.write("# " + how + f"; gmsh {gmsh.option.getString('General.Version')}"
                f"; gmsh.view.probe(view, x, y, z, step={step}, numComp=1, distanceMax=0, dim=3)"
                + (f"; max |probe - analytic| = {maxerr:.3e}" if exact is not None else "") + "\n")
        f.write("x,y,z,value\n")
        for r in rows:
            f.write(",".join(repr(float(c)) for c in r) + "\n")
    msg = f"  wrote {fname}: 50 probes, value range [{vmin:.6g}, {vmax:.6g}]"
    if exact is not None:
        msg += f", max|probe-analytic| = {maxerr:.3e}"
        if tol_exact is not None:
            assert maxerr < tol_exact, (fname, maxerr)
    log(msg)
    return rows


def interp_csv(fname, pts, data, how, exact=None, tol_exact=None):
    """Oracle for ElementNodeData+InterpolationScheme views.  gmsh.view.probe (and the Probe
    plugin) IGNORE the interpolation scheme of model-based ElementNodeData (they treat the
    values as nodal Lagrange values), so the value is computed here as
    sum_i v_i sum_j coef[i][j] u^a_j v^b_j w^c_j with (u,v,w) from Gmsh's own inverse map
    gmsh.model.mesh.getElementByCoordinates(x,y,z,dim=3,strict=True)."""
    vals_by_el, coef = data
    rows, maxerr = [], 0.0
    for x, y, z in pts:
        et, _, _, u, v, w = gmsh.model.mesh.getElementByCoordinates(x, y, z, dim=3, strict=True)
        m = mono(np.array([[u, v, w]]), EXP4)[0]
        val = float(vals_by_el[et] @ coef @ m)
        if exact is not None:
            maxerr = max(maxerr, abs(val - exact(x, y, z)))
        rows.append((x, y, z, val))
    with open(p(fname), "w") as f:
        f.write("# " + how + f"; gmsh {gmsh.option.getString('General.Version')}; value = sum_i v_i sum_j coef[i][j] u^e[j][0] v^e[j][1] w^e[j][2] "
                "with the element's values v, the file's coef/exp matrices, and (u,v,w) from gmsh.model.mesh.getElementByCoordinates(x,y,z,dim=3,strict=True) "
                "(gmsh.view.probe ignores $InterpolationScheme for model-based ElementNodeData, so it cannot be the oracle)"
                + (f"; max |value - analytic| = {maxerr:.3e}" if exact is not None else "") + "\n")
        f.write("x,y,z,value\n")
        for r in rows:
            f.write(",".join(repr(float(c)) for c in r) + "\n")
    log(f"  wrote {fname}: 50 points, max|value-analytic| = {maxerr:.3e}")
    if tol_exact is not None:
        assert maxerr < tol_exact, (fname, maxerr)


def check_nodal(tag, pts, func, step=0):
    """Cross-check gmsh.view.probe on NodeData against sum_k N_k(u,v,w) f(node_k),
    N_k from gmsh.model.mesh.getBasisFunctions(type, uvw, 'Lagrange')."""
    ntags, xyz = node_coords()
    idx = {int(t): i for i, t in enumerate(ntags)}
    maxd = 0.0
    for x, y, z in pts:
        et, ety, enodes, u, v, w = gmsh.model.mesh.getElementByCoordinates(x, y, z, dim=3, strict=True)
        _, bf, _ = gmsh.model.mesh.getBasisFunctions(ety, [u, v, w], "Lagrange")
        nv = np.array([func(*xyz[idx[int(n)]]) for n in enodes])
        mine = float(np.dot(bf, nv))
        pr = gmsh.view.probe(tag, x, y, z, step=step, numComp=1, dim=3)[0][0]
        maxd = max(maxd, abs(mine - pr))
    log(f"  cross-check probe vs getBasisFunctions Lagrange interpolation (step {step}): max diff {maxd:.2e}")
    assert maxd < 1e-9


def locate_csv(fname, pts):
    with open(p(fname), "w") as f:
        f.write("# element containing each probe point: gmsh.model.mesh.getElementByCoordinates(x,y,z,dim=3,strict=True) "
                "-> element tag/type and (u,v,w); (u2,v2,w2) = gmsh.model.mesh.getLocalCoordinatesInElement(tag,x,y,z)\n")
        f.write("x,y,z,element,type,u,v,w,u2,v2,w2\n")
        maxd = 0.0
        for x, y, z in pts:
            et, ety, _, u, v, w = gmsh.model.mesh.getElementByCoordinates(x, y, z, dim=3, strict=True)
            u2, v2, w2 = gmsh.model.mesh.getLocalCoordinatesInElement(et, x, y, z)
            maxd = max(maxd, abs(u - u2), abs(v - v2), abs(w - w2))
            f.write(",".join([repr(float(x)), repr(float(y)), repr(float(z)), str(et), str(ety)]
                             + [repr(float(c)) for c in (u, v, w, u2, v2, w2)]) + "\n")
    log(f"  wrote {fname} (max |uvw - uvw2| = {maxd:.2e})")


def add_nodedata(name, func, step=0, time=0.0, tag=None):
    ntags, xyz = node_coords()
    vals = func(xyz[:, 0], xyz[:, 1], xyz[:, 2])
    if tag is None:
        tag = gmsh.view.add(name)
    gmsh.view.addModelData(tag, step, gmsh.model.getCurrent(), "NodeData", ntags.tolist(),
                           [[float(v)] for v in vals], time=time, numComponents=1)
    return tag


def add_interp(name, family, func, coefkind, rng):
    etype, etags, _ = vol_elements()
    coef = make_coef(coefkind)
    vals, maxres = interp_values(family, etype, func, coef, rng)
    tag = gmsh.view.add(name)
    gmsh.view.addModelData(tag, 0, gmsh.model.getCurrent(), "ElementNodeData", etags.tolist(),
                           [v.tolist() for v in vals], numComponents=1)
    exp = np.array(EXP4, dtype=float)
    gmsh.view.setInterpolationMatrices(tag, family, len(EXP4), coef.ravel().tolist(), exp.ravel().tolist())
    log(f"  {name}: {len(etags)} elements x {len(EXP4)} coefficients, coef={coefkind}, "
        f"least-squares fit residual {maxres:.2e}")
    return tag, (dict(zip(etags.tolist(), vals)), coef)


# ---------------------------------------------------------- probe points ---

def pts_box(rng, lo, hi, margin=0.03):
    lo, hi = np.array(lo), np.array(hi)
    return rng.uniform(lo + margin, hi - margin, size=(NPROBE, 3))


def pts_annulus(rng):
    r = rng.uniform(1.08, 1.92, NPROBE)  # chords of the order-2 mesh stay within ~1e-3 of arcs
    th = rng.uniform(0.05, math.pi / 2 - 0.05, NPROBE)
    z = rng.uniform(0.03, 0.97, NPROBE)
    return np.stack([r * np.cos(th), r * np.sin(th), z], axis=1)


# ------------------------------------------------------------------- main ---

def main():
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    log(f"gmsh {gmsh.option.getString('General.Version')}")

    # ---- 1. hex-o3 (box, affine hex64) -----------------------------------
    gmsh.clear()
    mesh_hex_box(3)
    describe_mesh("hex-o3")
    write_mesh("hex-o3.msh")
    write_mesh("hex-o3.v22.msh", version=2.2)
    write_mesh("hex-o3.bin.msh", binary=1)
    rng = np.random.default_rng(1)
    pts = pts_box(rng, (0, 0, 0), (2, 1, 1.5))
    t = add_nodedata("hex-o3 nodedata f_hex_q3", f_hex_q3)
    write_view(t, "hex-o3.nodedata.msh")
    write_view(t, "hex-o3.nodedata.v22.msh", version=2.2)
    write_view(t, "hex-o3.nodedata.bin.msh", binary=1)
    probe_csv(t, "hex-o3.nodedata.probes.csv", pts,
              "NodeData f=1+x^3-2*x*y^2*z+0.5*y^3*z^3-0.25*x^2*z at the 343 nodes of hex-o3 (hex64), "
              "interpolated by gmsh with the hex64 Lagrange basis; same view in hex-o3.nodedata{,.v22,.bin}.msh",
              exact=f_hex_q3, tol_exact=1e-9)
    check_nodal(t, pts, f_hex_q3)
    ti, idata = add_interp("hex-o3 interp g_deg4", "Hexahedron", g_deg4, "identity", rng)
    write_view(ti, "hex-o3.interp.msh")
    interp_csv("hex-o3.interp.probes.csv", pts, idata,
              "ElementNodeData + InterpolationScheme (Hexahedron, d=35 monomials u^a v^b w^c, a+b+c<=4, identity coef) "
              "for g=x^4-2xyz^2+0.5xy^3+z^4-1.5y^2+0.25xz+3y-0.75 on hex-o3",
              exact=g_deg4, tol_exact=1e-9)
    tt = None
    for k, tm in enumerate(TIMES):
        tt = add_nodedata("hex-o3 timeseries", lambda x, y, z: f_time(x, y, z, tm), step=k, time=tm, tag=tt)
    write_view(tt, "hex-o3.timeseries.msh")
    for k, tm in enumerate(TIMES):
        probe_csv(tt, f"hex-o3.timeseries.step{k}.probes.csv", pts,
                  f"NodeData time series step {k} (time={tm}) f=sin(pi*x/2)*cos(pi*y)*exp(-z)*(1+t)+t at hex-o3 nodes, "
                  "gmsh hex64 interpolation (not exact: f is not in Q3)",
                  exact=lambda x, y, z: f_time(x, y, z, tm), step=k)
        check_nodal(tt, pts, lambda x, y, z: f_time(x, y, z, tm), step=k)
    locate_csv("hex-o3.locate.csv", pts)

    # ---- 2. hex-o2-curved (quarter annulus, hex27) -------------------------
    gmsh.clear()
    mesh_hex_curved(2)
    describe_mesh("hex-o2-curved")
    # check nodes really lie on the arcs
    ntags, xyz = node_coords()
    r = np.hypot(xyz[:, 0], xyz[:, 1])
    on = np.minimum(np.abs(r - 1), np.abs(r - 2))
    log(f"  nodes with |r-1|<1e-12 or |r-2|<1e-12: {int(np.sum(on < 1e-12))} of {len(r)}")
    write_mesh("hex-o2-curved.msh")
    rng = np.random.default_rng(2)
    pts = pts_annulus(rng)
    t = add_nodedata("hex-o2-curved nodedata", f_curved)
    write_view(t, "hex-o2-curved.nodedata.msh")
    probe_csv(t, "hex-o2-curved.nodedata.probes.csv", pts,
              "NodeData f=sin(x)*cos(0.7y)+(x^2+y^2)*z at the nodes of the curved hex27 mesh hex-o2-curved, "
              "gmsh hex27 interpolation with curved (isoparametric) geometry",
              exact=f_curved)
    check_nodal(t, pts, f_curved)
    ti, idata = add_interp("hex-o2-curved interp g_deg4", "Hexahedron", g_deg4, "nonidentity", rng)
    write_view(ti, "hex-o2-curved.interp.msh")
    interp_csv("hex-o2-curved.interp.probes.csv", pts, idata,
              "ElementNodeData + InterpolationScheme (Hexahedron, d=35, non-identity coef) on curved hex27; "
              "per-element least-squares fit of g_deg4 in (u,v,w) (not exact, element map is curved)",
              exact=g_deg4)
    locate_csv("hex-o2-curved.locate.csv", pts)

    # ---- 3. tet-o4 ----------------------------------------------------------
    gmsh.clear()
    mesh_tet_box(4)
    describe_mesh("tet-o4")
    write_mesh("tet-o4.msh")
    rng = np.random.default_rng(3)
    pts = pts_box(rng, (0, 0, 0), (1, 1, 1))
    t = add_nodedata("tet-o4 nodedata", f_tet_p4)
    write_view(t, "tet-o4.nodedata.msh")
    probe_csv(t, "tet-o4.nodedata.probes.csv", pts,
              "NodeData f=x^4-3x^2yz+y^2z^2+2z-1+0.5xy at the nodes of tet-o4 (tet35), gmsh tet35 interpolation",
              exact=f_tet_p4, tol_exact=1e-9)
    check_nodal(t, pts, f_tet_p4)
    ti, idata = add_interp("tet-o4 interp g_deg4", "Tetrahedron", g_deg4, "nonidentity", rng)
    write_view(ti, "tet-o4.interp.msh")
    interp_csv("tet-o4.interp.probes.csv", pts, idata,
              "ElementNodeData + InterpolationScheme (Tetrahedron, d=35, non-identity coef) for g_deg4 on tet-o4",
              exact=g_deg4, tol_exact=1e-9)
    locate_csv("tet-o4.locate.csv", pts)

    # ---- 4. pri-o2 ----------------------------------------------------------
    gmsh.clear()
    mesh_prism(2)
    describe_mesh("pri-o2")
    write_mesh("pri-o2.msh")
    rng = np.random.default_rng(4)
    pts = pts_box(rng, (0, 0, 0), (1, 1, 1))
    t = add_nodedata("pri-o2 nodedata", f_prism)
    write_view(t, "pri-o2.nodedata.msh")
    probe_csv(t, "pri-o2.nodedata.probes.csv", pts,
              "NodeData f=1+x^2-xy+2y^2z^2-z at the nodes of pri-o2 (prism18), gmsh prism18 interpolation",
              exact=f_prism, tol_exact=1e-9)
    check_nodal(t, pts, f_prism)
    ti, idata = add_interp("pri-o2 interp g_deg4", "Prism", g_deg4, "nonidentity", rng)
    write_view(ti, "pri-o2.interp.msh")
    interp_csv("pri-o2.interp.probes.csv", pts, idata,
              "ElementNodeData + InterpolationScheme (Prism, d=35, non-identity coef) for g_deg4 on pri-o2",
              exact=g_deg4, tol_exact=1e-9)
    locate_csv("pri-o2.locate.csv", pts)

    gmsh.finalize()
    with open(p("make_fixtures.log"), "w") as f:
        f.write("\n".join(LOG) + "\n")


if __name__ == "__main__":
    main()
