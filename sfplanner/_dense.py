"""Small dense linear algebra for the compiled kernels: LU with partial pivoting.

The engine's systems are tiny (n = nx, at most a few tens), where a loop compiled by numba
beats a LAPACK call through Python by an order of magnitude.  Without numba these run as
plain Python, only slower.
"""
from __future__ import annotations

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
