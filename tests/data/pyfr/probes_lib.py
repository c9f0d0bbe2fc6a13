import numpy as np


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


