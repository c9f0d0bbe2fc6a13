"""Probe PyFR solutions with PyFR's own reader, shape classes and bases.

usage: python probes.py CASE MESH.pyfrm SOLN.pyfrs OUT.csv [seed]

For 50 random (element, reference point) pairs: x,y,z = PyFR's shape-point
basis (shapes.<Type>Shape.sbasis, i.e. the Lagrange basis through std_ele(k)
nodes, k from the number of nodes per element) evaluated at the reference
point and applied to mesh.spts; rho = PyFR's solution basis
(shapes.<Type>Shape.ubasis, Lagrange through the soln-pts of the config)
applied to the stored density (variable 0 of /soln/p<k>-<type>).
Also checks the result against an independent monomial-Vandermonde
interpolation through the stored `pts` attribute and the raw /nodes table.
"""
import sys
import numpy as np
import h5py
from mpi4py import MPI  # noqa: F401  (PyFR's reader uses COMM_WORLD)

import pyfr
from pyfr.readers.native import NativeReader
from pyfr.shapes import BaseShape
from pyfr.util import subclass_where

case, meshf, solnf, outf = sys.argv[1:5]
seed = int(sys.argv[5]) if len(sys.argv) > 5 else 12345
rng = np.random.default_rng(seed)
NPROBE = 50
MARGIN = 0.05


def rand_ref(etype, n):
    if etype == 'hex':
        return rng.uniform(-1 + MARGIN, 1 - MARGIN, (n, 3))
    if etype == 'tet':
        # barycentric (Dirichlet) with every coordinate >= MARGIN/2
        lam = rng.dirichlet([1, 1, 1, 1], n)*(1 - 2*MARGIN) + MARGIN/2
        V = np.array([[-1, -1, -1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]],
                     float)
        return lam @ V
    if etype == 'pri':
        lam = rng.dirichlet([1, 1, 1], n)*(1 - 3*MARGIN) + MARGIN
        V = np.array([[-1, -1], [1, -1], [-1, 1]], float)
        z = rng.uniform(-1 + MARGIN, 1 - MARGIN, (n, 1))
        return np.hstack([lam @ V, z])
    raise ValueError(etype)


def monomials(etype, order, pts):
    """Monomial basis spanning PyFR's space for etype at polynomial order."""
    x, y, z = np.asarray(pts, float).T
    if etype == 'hex':
        degs = [(i, j, k) for i in range(order + 1) for j in range(order + 1)
                for k in range(order + 1)]
    elif etype == 'tet':
        degs = [(i, j, k) for i in range(order + 1) for j in range(order + 1)
                for k in range(order + 1) if i + j + k <= order]
    elif etype == 'pri':
        degs = [(i, j, k) for i in range(order + 1) for j in range(order + 1)
                for k in range(order + 1) if i + j <= order]
    return np.array([x**i*y**j*z**k for i, j, k in degs]).T


def lagrange_indep(etype, order, nodes, at):
    V = monomials(etype, order, nodes)
    return np.linalg.solve(V.T, monomials(etype, order, at).T).T


reader = NativeReader(meshf, construct_con=False)
soln = reader.load_soln(solnf)
cfg = soln['config']
order = cfg.getint('solver', 'order')

rows = []
report = []
with h5py.File(meshf, 'r') as fm, h5py.File(solnf, 'r') as fs:
    etypes = list(reader.mesh.spts)
    for etype in etypes:
        spts = reader.mesh.spts[etype]          # (nspts, neles_local, ndims)
        eidxs = reader.mesh.eidxs[etype]        # global index of each column
        usol = soln[etype]                      # (nupts, nvars, neles_local)
        nspts, neles = spts.shape[:2]
        shape = subclass_where(BaseShape, name=etype)(nspts, cfg)
        g2l = {g: l for l, g in enumerate(eidxs)}

        n = NPROBE // len(etypes)
        cells = np.sort(rng.integers(0, neles, n))
        refs = rand_ref(etype, n)
        assert all(shape.valid_spt(r, tol=-1e-3) for r in refs)

        mop = shape.sbasis.nodal_basis_at(refs)   # (n, nspts)
        uop = shape.ubasis.nodal_basis_at(refs)   # (n, nupts)

        # independent check: raw HDF5 + monomial Vandermonde
        ek = f'soln/p{order}-{etype}'
        raw = fs[ek][()].astype(float)             # (neles, nvars, nupts)
        upts = fs[ek].attrs['pts']
        enodes = fm[f'eles/{etype}']['nodes']
        nloc = fm['nodes']['location']
        gorder = shape.nsptsord
        gpts = np.array(shape.std_ele(gorder), float)
        dx = drho = 0.0

        for k, (c, r) in enumerate(zip(cells, refs)):
            l = g2l[c]
            x = mop[k] @ spts[:, l, :]
            rho = uop[k] @ usol[:, 0, l].astype(float)
            rows.append((*x, c, rho, *r))

            xi = lagrange_indep(etype, gorder, gpts, r[None])[0] @ nloc[enodes[c]]
            ri = lagrange_indep(etype, order, upts, r[None])[0] @ raw[c, 0]
            dx = max(dx, np.abs(xi - x).max())
            drho = max(drho, abs(ri - rho))
        report.append(f'{etype}: neles={neles} nspts={nspts} (geom order '
                      f'{gorder}) nupts={usol.shape[0]} eidxs==arange: '
                      f'{bool(np.all(eidxs == np.arange(neles)))}; indep '
                      f'check max|dx|={dx:.3g} max|drho|={drho:.3g}')

ptsname = cfg.get(f'solver-elements-{etypes[0]}', 'soln-pts')
with open(outf, 'w') as f:
    f.write(f'# {case}: {NPROBE} probes of {solnf.split("/")[-1]} on '
            f'{meshf.split("/")[-1]}; PyFR {pyfr.__version__}; seed {seed}. '
            f'cell = 0-based row of /eles/<type> (= row of /soln/p{order}-'
            f'<type>). Random reference points strictly inside PyFR\'s '
            f'reference element (margin {MARGIN}). x,y,z = pyfr.shapes.'
            f'<Type>Shape(nspts, cfg).sbasis.nodal_basis_at(ref) @ '
            f'pyfr.readers.native.NativeReader(mesh).mesh.spts[etype][:, e]; '
            f'rho = <Type>Shape.ubasis.nodal_basis_at(ref) @ NativeReader.'
            f'load_soln(soln)[etype][:, 0, e] (soln-pts {ptsname}, order '
            f'{order}; stored values cast to float64 before evaluation). '
            f'Ref coords (r,s,t) in {case}.probes_ref.csv. Cross-check: '
            + ' | '.join(report) + '\n')
    f.write('x,y,z,cell,rho\n')
    for x, y, z, c, rho, *_ in rows:
        f.write(f'{x:.17g},{y:.17g},{z:.17g},{c},{rho:.17g}\n')

with open(outf.replace('.probes.csv', '.probes_ref.csv'), 'w') as f:
    f.write(f'# reference coordinates (PyFR reference element) of the rows '
            f'of {outf.split("/")[-1]}, same order\n')
    f.write('cell,r,s,t\n')
    for *_, c, rho, r, s, t in rows:
        f.write(f'{c},{r:.17g},{s:.17g},{t:.17g}\n')

print('\n'.join(report))
