"""Small dense linear algebra for the compiled kernels: LU with partial pivoting, Cholesky, triangular solves.

Sizes are passed explicitly (``n``) so that one work array serves systems of several sizes.
"""

from __future__ import annotations

import numpy as np

from heubr_gait.compiled.cache import njit

_SINGULAR = 0.0
"""A pivot of exactly this magnitude makes a system singular (as LAPACK's ``gesv`` reports it)."""


@njit(cache=True, error_model="numpy")
def lu_solve(G: np.ndarray, r: np.ndarray, n: int) -> bool:
    """Solve ``G[:n, :n] x = r[:n]`` in place (``r`` becomes ``x``) by LU with partial pivoting; False if singular."""
    for col in range(n):
        piv = col
        big = abs(G[col, col])
        for i in range(col + 1, n):
            if abs(G[i, col]) > big:
                big = abs(G[i, col])
                piv = i
        if big == _SINGULAR:
            return False
        if piv != col:
            for j in range(n):
                tmp = G[col, j]
                G[col, j] = G[piv, j]
                G[piv, j] = tmp
            tmp = r[col]
            r[col] = r[piv]
            r[piv] = tmp
        for i in range(col + 1, n):
            factor = G[i, col] / G[col, col]
            if factor != 0.0:
                for j in range(col + 1, n):
                    G[i, j] -= factor * G[col, j]
                r[i] -= factor * r[col]
    for i in range(n - 1, -1, -1):
        acc = r[i]
        for j in range(i + 1, n):
            acc -= G[i, j] * r[j]
        r[i] = acc / G[i, i]
    return True


@njit(cache=True, error_model="numpy")
def cholesky(H: np.ndarray, L: np.ndarray, n: int) -> bool:
    """``L`` lower triangular with ``H = L L^T``; False if ``H`` is not positive definite."""
    for i in range(n):
        for j in range(i + 1):
            acc = H[i, j]
            for p in range(j):
                acc -= L[i, p] * L[j, p]
            if i == j:
                if not acc > 0.0:
                    return False
                L[i, i] = np.sqrt(acc)
            else:
                L[i, j] = acc / L[j, j]
        for j in range(i + 1, n):
            L[i, j] = 0.0
    return True


@njit(cache=True, error_model="numpy")
def forward(L: np.ndarray, x: np.ndarray, n: int) -> None:
    """``x <- L^{-1} x`` in place."""
    for i in range(n):
        acc = x[i]
        for j in range(i):
            acc -= L[i, j] * x[j]
        x[i] = acc / L[i, i]


@njit(cache=True, error_model="numpy")
def backward(L: np.ndarray, x: np.ndarray, n: int) -> None:
    """``x <- L^{-T} x`` in place."""
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, n):
            acc -= L[j, i] * x[j]
        x[i] = acc / L[i, i]


@njit(cache=True, error_model="numpy")
def spd_solve(G: np.ndarray, r: np.ndarray, n: int) -> bool:
    """Solve ``G[:n, :n] x = r[:n]`` in place for a symmetric positive definite ``G``; False if it is not.

    ``G`` is given by its lower triangle (overwritten by the Cholesky factor, in place: :func:`cholesky` reads
    each entry before it writes it); ``r`` becomes ``x``.
    """
    if not cholesky(G, G, n):
        return False
    forward(G, r, n)
    backward(G, r, n)
    return True
