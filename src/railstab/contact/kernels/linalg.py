"""Small dense linear algebra for the 4x4 local contact problem (no LAPACK call)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def cross(a, b, out):
    """out <- a x b for 3-vectors (out must not alias a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def jacobi_eigh(a, w, v, max_sweeps=30):
    """Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations.

    Parameters
    ----------
    a : ndarray (n, n)
        Symmetric matrix; overwritten (its diagonal ends as the eigenvalues).
    w : ndarray (n,)
        Output eigenvalues, ascending.
    v : ndarray (n, n)
        Output eigenvectors as columns, in the order of ``w``.

    Notes
    -----
    Classical cyclic Jacobi (Golub & Van Loan, Matrix Computations, the
    symmetric eigenvalue problem chapter); for
    n = 4 a handful of sweeps reach machine precision.
    """
    n = a.shape[0]
    if n == 4:  # the local problem's size: a constant the compiler unrolls the loops with
        _jacobi_sweeps(a, w, v, max_sweeps, 4)
    else:
        _jacobi_sweeps(a, w, v, max_sweeps, n)


@njit(cache=True, inline="always")
def _jacobi_sweeps(a, w, v, max_sweeps, n):
    """The sweeps of :func:`jacobi_eigh` on the n x n matrix ``a`` (inlined: a constant n gives
    loops of known length, with the same operations in the same order)."""
    for i in range(n):
        for j in range(n):
            v[i, j] = 1.0 if i == j else 0.0
    for _ in range(max_sweeps):
        off = 0.0
        scale = 0.0
        for i in range(n):
            scale += a[i, i] * a[i, i]
            for j in range(i + 1, n):
                off += a[i, j] * a[i, j]
        if off <= 1e-30 * scale or off == 0.0:
            break
        for p in range(n):
            for q in range(p + 1, n):
                if a[p, q] != 0.0:
                    _rotate(a, v, p, q, n)
    for i in range(n):
        w[i] = a[i, i]
    _sort_ascending(w, v)


@njit(cache=True, inline="always")
def _rotate(a, v, p, q, n):
    """The Jacobi rotation that zeroes a[p, q], applied to ``a`` (both sides) and ``v``."""
    theta = (a[q, q] - a[p, p]) / (2.0 * a[p, q])
    t = (1.0 if theta >= 0.0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    for k in range(n):
        akp, akq = a[k, p], a[k, q]
        a[k, p] = c * akp - s * akq
        a[k, q] = s * akp + c * akq
    for k in range(n):
        apk, aqk = a[p, k], a[q, k]
        a[p, k] = c * apk - s * aqk
        a[q, k] = s * apk + c * aqk
    for k in range(n):
        vkp, vkq = v[k, p], v[k, q]
        v[k, p] = c * vkp - s * vkq
        v[k, q] = s * vkp + c * vkq


@njit(cache=True)
def _sort_ascending(w, v):
    n = w.shape[0]
    for i in range(1, n):
        j = i
        while j > 0 and w[j - 1] > w[j]:
            w[j - 1], w[j] = w[j], w[j - 1]
            for k in range(n):
                v[k, j - 1], v[k, j] = v[k, j], v[k, j - 1]
            j -= 1


@njit(cache=True)
def solve_inplace(a, b):
    """Solve a x = b by Gaussian elimination with partial pivoting; x in ``b``.

    ``a`` is overwritten.  Returns False when a pivot is exactly zero.
    """
    n = a.shape[0]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[p, k]):
                p = i
        if a[p, k] == 0.0:
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            for j in range(k, n):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    back_substitute(a, b)
    return True


@njit(cache=True)
def back_substitute(a, b):
    """Solve the upper-triangular system held in ``a`` for ``b`` in place."""
    n = a.shape[0]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= a[k, j] * b[j]
        b[k] = s / a[k, k]


@njit(cache=True)
def symmetric_solve_inertia(a, b, perm):
    """Solve a x = b (a symmetric, overwritten; x in b) and count a's negative eigenvalues.

    Gaussian elimination with symmetric (diagonal) pivoting, P a Pᵀ = L D Lᵀ: by
    Sylvester's law of inertia the signs of the pivots D are those of the
    eigenvalues.  Returns the number of negative pivots, or -1 when the largest
    remaining diagonal pivot is negligible (1e-14 relative), in which case the
    caller falls back to :func:`jacobi_eigh`.
    """
    n = a.shape[0]
    if n == 4:  # the local problem's size: a constant the compiler unrolls the loops with
        nneg = _symmetric_eliminate(a, b, perm, 4)
        if nneg >= 0:  # P undone without a temporary array
            b0, b1, b2, b3 = b[0], b[1], b[2], b[3]
            b[perm[0]] = b0
            b[perm[1]] = b1
            b[perm[2]] = b2
            b[perm[3]] = b3
        return nneg
    nneg = _symmetric_eliminate(a, b, perm, n)
    if nneg >= 0:
        tmp = b.copy()
        for k in range(n):
            b[perm[k]] = tmp[k]
    return nneg


@njit(cache=True, inline="always")
def _symmetric_eliminate(a, b, perm, n):
    """The elimination and back substitution of :func:`symmetric_solve_inertia` on n x n (inlined:
    a constant n gives loops of known length, the same operations in the same order); x is
    left permuted (P x).  Returns the number of negative pivots, -1 for a negligible one."""
    scale = 0.0
    for i in range(n):
        perm[i] = i
        scale = max(scale, abs(a[i, i]))
    nneg = 0
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(a[i, i]) > abs(a[p, p]):
                p = i
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            for j in range(n):
                a[j, k], a[j, p] = a[j, p], a[j, k]
            b[k], b[p] = b[p], b[k]
            perm[k], perm[p] = perm[p], perm[k]
        d = a[k, k]
        if not abs(d) > 1e-14 * scale:
            return -1
        if d < 0.0:
            nneg += 1
        for i in range(k + 1, n):
            f = a[i, k] / d
            for j in range(k + 1, n):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):  # back_substitute
        total = b[k]
        for j in range(k + 1, n):
            total -= a[k, j] * b[j]
        b[k] = total / a[k, k]
    return nneg
