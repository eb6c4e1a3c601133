"""Small dense linear algebra for the compiled kernels: LU with partial pivoting, and the null
space of a wide matrix by Householder QR (:func:`null_basis`).

The engine's systems are tiny (n = nx, at most a few tens), where a loop compiled by numba
beats a LAPACK call through Python by an order of magnitude.  Without numba these run as
plain Python, only slower.
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit
def lu_factor(A, piv):
    """Factor the square A (n, n) in place as P A = L U; piv (n,) int64 receives P.

    Returns the sign of the permutation (+-1.0), or 0.0 when a pivot is exactly zero.
    """
    n = A.shape[0]
    sign = 1.0
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            v = abs(A[i, k])
            if v > big:
                big = v
                p = i
        piv[k] = p
        if big == 0.0:
            return 0.0
        if p != k:
            sign = -sign
            for j in range(n):
                t = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = t
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            f = A[i, k] * inv
            A[i, k] = f
            if f != 0.0:
                for j in range(k + 1, n):
                    A[i, j] -= f * A[k, j]
    return sign


@njit
def lu_solve(LU, piv, b):
    """Solve A z = b in place (b (n,)) with the factors of :func:`lu_factor`."""
    n = LU.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            t = b[k]
            b[k] = b[p]
            b[p] = t
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= LU[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * b[j]
        b[i] = s / LU[i, i]


@njit
def lu_det(LU, sign):
    """det(A) from its factors and the permutation sign."""
    d = sign
    for i in range(LU.shape[0]):
        d *= LU[i, i]
    return d


@njit
def null_basis(Fx, out):
    """Householder QR of Fx^T (nx, nf); writes the last d = nx - nf columns of Q into out (nx, d):
    an orthonormal basis of ker(Fx), the tangent space of a chart (:meth:`Manifold.tangent_basis`).

    Reflectors follow LAPACK's dlarfg (beta = -sign(alpha) |x|, v_0 = 1).  Returns False
    when Fx is rank deficient (some |R_jj| <= 1e-10 max(1, max |Fx|)) or not finite.
    """
    nf, nx = Fx.shape
    A = Fx.T.copy()  # (nx, nf)
    scale = 1.0
    for i in range(nf):
        for j in range(nx):
            v = abs(Fx[i, j])
            if not v < np.inf:
                return False
            if v > scale:
                scale = v
    taus = np.zeros(nf)
    for j in range(nf):
        alpha = A[j, j]
        xn = 0.0
        for i in range(j + 1, nx):
            xn += A[i, j] * A[i, j]
        if xn == 0.0:
            taus[j] = 0.0
            beta = alpha
        else:
            beta = -math.copysign(math.sqrt(alpha * alpha + xn), alpha)
            taus[j] = (beta - alpha) / beta
            f = 1.0 / (alpha - beta)
            for i in range(j + 1, nx):
                A[i, j] *= f
            # apply H_j = I - tau v v^T (v = [1, A[j+1:, j]]) to the remaining columns
            for c in range(j + 1, nf):
                w = A[j, c]
                for i in range(j + 1, nx):
                    w += A[i, j] * A[i, c]
                w *= taus[j]
                A[j, c] -= w
                for i in range(j + 1, nx):
                    A[i, c] -= w * A[i, j]
        A[j, j] = beta
        if abs(beta) <= 1e-10 * scale:
            return False
    d = nx - nf
    for i in range(nx):
        for c in range(d):
            out[i, c] = 1.0 if i == nf + c else 0.0
    for j in range(nf - 1, -1, -1):
        t = taus[j]
        if t == 0.0:
            continue
        for c in range(d):
            w = out[j, c]
            for i in range(j + 1, nx):
                w += A[i, j] * out[i, c]
            w *= t
            out[j, c] -= w
            for i in range(j + 1, nx):
                out[i, c] -= w * A[i, j]
    return True
