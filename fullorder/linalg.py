"""Banded and dense LU without pivoting (compiled), for the effective tangent in band storage (the
full-order model's) or dense (a reduced model's).

Storage: A[band + i - j, j] = a_ij for |i - j| <= band. The effective Newmark tangent M/(beta dt^2) +
K + gamma/(beta dt) C is dominated by its symmetric positive-definite part, for which elimination
without pivoting is stable; a pivot that collapses is reported so the caller can fall back to a
pivoting sparse solver.
"""

import numpy as np
from numba import njit

PIVOT_RATIO_MIN = 1e-13


@njit(cache=True, inline="always")
def band_lu_solve(a, band, rhs):
    """Factor a in place and overwrite rhs with the solution. Returns False on a collapsed pivot."""
    n = a.shape[1]
    scale = 0.0
    for j in range(n):
        scale = max(scale, abs(a[band, j]))
    for k in range(n):
        piv = a[band, k]
        if abs(piv) <= PIVOT_RATIO_MIN * scale:
            return False
        top = min(n - 1, k + band)
        for i in range(k + 1, top + 1):
            lik = a[band + i - k, k] / piv
            if lik == 0.0:
                continue
            a[band + i - k, k] = lik
            for j in range(k + 1, top + 1):
                a[band + i - j, j] -= lik * a[band + k - j, j]
            rhs[i] -= lik * rhs[k]
    for k in range(n - 1, -1, -1):
        s = rhs[k]
        for j in range(k + 1, min(n - 1, k + band) + 1):
            s -= a[band + k - j, j] * rhs[j]
        rhs[k] = s / a[band, k]
    return True


@njit(cache=True, inline="always")
def dense_lu_solve(a, rhs):
    """band_lu_solve for a dense (n, n) a (row-major: each elimination sweeps a contiguous row)."""
    n = a.shape[0]
    scale = 0.0
    for j in range(n):
        scale = max(scale, abs(a[j, j]))
    for k in range(n):
        piv = a[k, k]
        if abs(piv) <= PIVOT_RATIO_MIN * scale:
            return False
        for i in range(k + 1, n):
            lik = a[i, k] / piv
            if lik == 0.0:
                continue
            a[i, k] = lik
            for j in range(k + 1, n):
                a[i, j] -= lik * a[k, j]
            rhs[i] -= lik * rhs[k]
    for k in range(n - 1, -1, -1):
        s = rhs[k]
        for j in range(k + 1, n):
            s -= a[k, j] * rhs[j]
        rhs[k] = s / a[k, k]
    return True


def band_to_dense(a, band):
    """Dense copy of a band-stored matrix (for tests and diagnostics)."""
    n = a.shape[1]
    out = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - band), min(n, j + band + 1)):
            out[i, j] = a[band + i - j, j]
    return out
