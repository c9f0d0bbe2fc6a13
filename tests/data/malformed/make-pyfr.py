"""Makes the malformed PyFR files of this folder from the good fixtures in ../pyfr/ (h5py 3.16).

Run from this folder: `python make-pyfr.py`. Each `pyfr-*.pyfrs` is read with ../pyfr/box3.pyfrm,
each `pyfr-*.pyfrm` with ../pyfr/dev-0.50.pyfrs (crates/ihos-mesh/tests/it/readers.rs).
"""
import shutil

import h5py
import numpy as np

SOLN, MESH = "../pyfr/dev-0.50.pyfrs", "../pyfr/box3.pyfrm"


def soln(name, edit):
    shutil.copy(SOLN, name)
    with h5py.File(name, "r+") as f:
        edit(f)


def mesh(name, edit):
    shutil.copy(MESH, name)
    with h5py.File(name, "r+") as f:
        edit(f)


def config(f, old, new):
    text = f["config"][()].decode().replace(old, new)
    del f["config"]
    f["config"] = np.bytes_(text)


def stats(f, old, new):
    text = f["stats"][()].decode().replace(old, new)
    del f["stats"]
    f["stats"] = np.bytes_(text)


def replace(f, key, data, pts=True):
    attrs = dict(f[key].attrs)
    del f[key]
    f[key] = data
    if pts:
        for k, v in attrs.items():
            f[key].attrs[k] = v


with open(SOLN, "rb") as src:
    whole = src.read()
with open("pyfr-truncated.pyfrs", "wb") as out:
    out.write(whole[: len(whole) // 3])
with open("pyfr-text.pyfrs", "w") as out:
    out.write("[soln]\nthis is not HDF5\n")

soln("pyfr-missing-soln.pyfrs", lambda f: f.__delitem__("soln/p2-hex"))
soln("pyfr-other-mesh.pyfrs", lambda f: (f.__delitem__("mesh-uuid"),
                                          f.__setitem__("mesh-uuid", np.bytes_("00000000-0000-0000-0000-000000000000"))))
soln("pyfr-order-11.pyfrs", lambda f: config(f, "order = 2", "order = 11"))
soln("pyfr-order-mismatch.pyfrs", lambda f: (config(f, "order = 2", "order = 3"),
                                              f.move("soln/p2-hex", "soln/p3-hex")))
soln("pyfr-no-fields.pyfrs", lambda f: stats(f, "fields = rho,rhou,rhov,rhow,E\n", ""))


def nan(f):
    d = f["soln/p2-hex"][()]
    d[13, 0, 4] = np.nan
    replace(f, "soln/p2-hex", d)


soln("pyfr-nan.pyfrs", nan)
soln("pyfr-no-pts.pyfrs", lambda f: f["soln/p2-hex"].attrs.__delitem__("pts"))


def same_pts(f):
    pts = f["soln/p2-hex"].attrs["pts"]
    pts[1] = pts[0]
    f["soln/p2-hex"].attrs["pts"] = pts


soln("pyfr-repeated-pts.pyfrs", same_pts)
soln("pyfr-wrong-rows.pyfrs", lambda f: replace(f, "soln/p2-hex", f["soln/p2-hex"][:26]))


def absurd(f):
    attrs = dict(f["soln/p2-hex"].attrs)
    first = f["soln/p2-hex"][0]
    del f["soln/p2-hex"]
    d = f.create_dataset("soln/p2-hex", shape=(10**9, 5, 27), dtype="f8", chunks=(1, 5, 27))
    d[0] = first
    for k, v in attrs.items():
        d.attrs[k] = v


soln("pyfr-absurd-rows.pyfrs", absurd)


def v2(f):
    d = f["soln/p2-hex"][()]
    del f["soln"]
    f["soln_hex_p0"] = d.swapaxes(0, 2)


soln("pyfr-v2.pyfrs", v2)


def v2_mesh(f):
    del f["eles"]
    f["spt_hex_p0"] = np.zeros((8, 27, 3))


mesh("pyfr-v2.pyfrm", v2_mesh)


def node_out_of_range(f):
    e = f["eles/hex"][()]
    e["nodes"][5, 2] = 10**6
    replace(f, "eles/hex", e)


mesh("pyfr-node-out-of-range.pyfrm", node_out_of_range)
mesh("pyfr-pyramid.pyfrm", lambda f: f.move("eles/hex", "eles/pyr"))


def planar(f):
    n = f["nodes"][()]
    dt = np.dtype([("location", "<f8", (2,)), ("valency", "<u2")])
    flat = np.zeros(n.shape, dtype=dt)
    flat["location"] = n["location"][:, :2]
    replace(f, "nodes", flat, pts=False)


mesh("pyfr-2d.pyfrm", planar)
