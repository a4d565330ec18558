"""Routh-Hurwitz stability boundaries of matrix polynomials whose terms depend on V.

The characteristic polynomial det(M s^2 + C(V) s + K(V)) of a system whose
matrices are Laurent polynomials in the speed V is computed exactly as a
polynomial in s whose coefficients are polynomials in V.  A pair of eigenvalues
crosses the imaginary axis (a Hopf point) only where the last-but-one Hurwitz
determinant Delta_{N-1} vanishes (Orlando's formula: Delta_{N-1} is, up to a
factor, the product of (lambda_i + lambda_j) over pairs i < j), so the critical
speeds are among the positive real roots of the polynomial Delta_{N-1}(V).

Polynomials in two variables are 2-D coefficient arrays ``c[i, j]`` of s^i V^j.
"""

from __future__ import annotations

import itertools

import numpy as np


def _poly2_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    from scipy.signal import convolve2d  # here: scipy.signal takes ~1 s to import, most commands never get here

    return convolve2d(a, b)


def _poly2_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((max(a.shape[0], b.shape[0]), max(a.shape[1], b.shape[1])))
    out[: a.shape[0], : a.shape[1]] += a
    out[: b.shape[0], : b.shape[1]] += b
    return out


def _permutation_sign(perm: tuple[int, ...]) -> int:
    inversions = sum(1 for i, j in itertools.combinations(range(len(perm)), 2) if perm[i] > perm[j])
    return -1 if inversions % 2 else 1


def poly2_det(entries: list[list[np.ndarray]]) -> np.ndarray:
    """Determinant of a square matrix of bivariate polynomials (Leibniz formula).

    Exact (no division); the cost grows as n!, fine for the n <= 7 of wheelset,
    bogie and Hurwitz matrices.
    """
    n = len(entries)
    total = np.zeros((1, 1))
    for perm in itertools.permutations(range(n)):
        term = np.ones((1, 1)) * _permutation_sign(perm)
        for row, col in enumerate(perm):
            term = _poly2_mul(term, entries[row][col])
            if not term.any():
                break
        total = _poly2_add(total, term)
    return total


def characteristic_coefficients(mass: dict, damping: dict, stiffness: dict) -> list[np.ndarray]:
    """Coefficients a_k(V) of det(M s^2 + C(V) s + K(V)), k = 0 .. 2n.

    Parameters
    ----------
    mass, damping, stiffness : dict of {int: ndarray (n, n)}
        Laurent polynomials in V, ``{power: matrix}``.

    Returns
    -------
    list of ndarray
        ``a[k]`` holds the V-polynomial coefficients (increasing powers) of the
        s^k coefficient of V^(n p) det(...), where p makes every power of V
        non-negative.  The factor V^(n p) > 0 does not move the roots in V > 0.
    """
    shift = -min(min(mass), min(damping), min(stiffness), 0)
    n = next(iter(mass.values())).shape[0]
    entries = [[None] * n for _ in range(n)]
    for row, col in itertools.product(range(n), range(n)):
        poly = np.zeros((3, 1))
        for s_power, matrices in ((2, mass), (1, damping), (0, stiffness)):
            for v_power, matrix in matrices.items():
                term = np.zeros((3, v_power + shift + 1))
                term[s_power, v_power + shift] = matrix[row, col]
                poly = _poly2_add(poly, term)
        entries[row][col] = poly
    det = poly2_det(entries)
    return [np.trim_zeros(det[k], "b") if k < det.shape[0] else np.zeros(1) for k in range(2 * n + 1)]


def hurwitz_determinant_polynomial(coefficients: list[np.ndarray], order: int | None = None) -> np.ndarray:
    """The Hurwitz determinant Delta_order as a polynomial in V (increasing powers).

    Parameters
    ----------
    coefficients : list of ndarray
        a_k(V) from :func:`characteristic_coefficients` (a_N the leading one).
    order : int, optional
        Which Hurwitz determinant (default N - 1, the one that vanishes at a
        Hopf point).
    """
    degree = len(coefficients) - 1
    order = degree - 1 if order is None else order
    # Hurwitz matrix H[i, j] = a_{N - (2 j - i + 1)} (0-based), zero outside 0..N.
    entries = []
    for i in range(order):
        row = []
        for j in range(order):
            k = degree - (2 * (j + 1) - (i + 1))
            coef = coefficients[k] if 0 <= k <= degree else np.zeros(1)
            row.append(np.atleast_2d(coef))
        entries.append(row)
    return poly2_det(entries)[0]


def positive_real_roots(poly: np.ndarray, imag_tol: float = 1e-7) -> np.ndarray:
    """Positive real roots of a polynomial given by increasing-power coefficients."""
    poly = np.trim_zeros(np.asarray(poly, dtype=float), "b")
    if poly.size < 2:
        return np.array([])
    poly = poly / np.max(np.abs(poly))
    roots = np.polynomial.polynomial.polyroots(poly)
    real = roots[np.abs(roots.imag) <= imag_tol * np.maximum(1.0, np.abs(roots))].real
    return np.sort(real[real > 0])
