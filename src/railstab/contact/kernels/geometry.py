"""Parameterized surfaces Γ(u1, u2) with analytic first and second derivatives.

Every surface is a flat float64 vector (layout in :mod:`.layout`).  The kernels
write the point and its derivatives into a (6, 3) array ``rows``:
``rows[0] = Γ``, ``rows[1] = Γ,1``, ``rows[2] = Γ,2``, ``rows[3] = Γ,11``,
``rows[4] = Γ,12``, ``rows[5] = Γ,22``.  The outward unit normal is
``sign · (Γ,1 × Γ,2) / |Γ,1 × Γ,2|``.

Body frames
-----------
* revolution: axis = body y, Γ(t, φ) = (ρ(t) sin φ, a(t), -ρ(t) cos φ); φ = 0 is
  the lowest point, the profile is the planar curve (a, ρ) = (axial, radius);
* extrusion: axis = body x, Γ(t, x) = (x, y(t), z(t)); the section is the planar
  curve (y, z);
* super-ellipse extrusion: section r(θ)(cos θ, sin θ) with
  |y/a|^n + |z/b|^n = 1, Γ(θ, x);
* super-ellipsoid (Barr): Γ(η, ω) = (a X(η) X'(ω), b X(η) Y'(ω), c Y(η)) with
  (X, Y) unit super-ellipses of exponents n1 (η) and n2 (ω).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L


@njit(cache=True)
def piece_index(surface, t):
    """Index of the profile piece containing curve parameter ``t`` (bisection on the piece ends).

    Below the first piece the first one is used, above the last the last one, so
    that a Newton iterate slightly outside the range sees a smooth extension.
    A spline profile has hundreds of pieces (S1002 at 0.5 mm knots: ~300), so the
    search is a bisection, not a scan.
    """
    lo, hi = 0, int(surface[L.S_NPIECES]) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if t < surface[L.S_DATA + L.PIECE_WIDTH * mid + 2]:  # t below the end t1 of piece mid
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True)
def planar_curve(surface, t, c):
    """Evaluate the piecewise planar curve at ``t``: c = (a, b, a', b', a'', b'').

    Notes
    -----
    A polynomial piece is a(τ) = Σ a_k τ^k, b(τ) = Σ b_k τ^k with τ = t - t0 (a
    straight segment or a cubic spline interval).  An arc piece of centre
    (ca, cb), radius R, start angle α0 and direction s = ±1 is parameterized by
    arc length: α = α0 + s (t - t0)/R, (a, b) = (ca, cb) + R (cos α, sin α).
    """
    k = L.S_DATA + L.PIECE_WIDTH * piece_index(surface, t)
    tau = t - surface[k + 1]
    if surface[k] == L.PIECE_POLY:
        a0, a1, a2, a3 = surface[k + 3], surface[k + 4], surface[k + 5], surface[k + 6]
        b0, b1, b2, b3 = surface[k + 7], surface[k + 8], surface[k + 9], surface[k + 10]
        c[0] = a0 + tau * (a1 + tau * (a2 + tau * a3))
        c[1] = b0 + tau * (b1 + tau * (b2 + tau * b3))
        c[2] = a1 + tau * (2.0 * a2 + 3.0 * a3 * tau)
        c[3] = b1 + tau * (2.0 * b2 + 3.0 * b3 * tau)
        c[4] = 2.0 * a2 + 6.0 * a3 * tau
        c[5] = 2.0 * b2 + 6.0 * b3 * tau
    else:
        ca, cb, radius = surface[k + 3], surface[k + 4], surface[k + 5]
        s = surface[k + 7]
        alpha = surface[k + 6] + s * tau / radius
        ca_, sa_ = math.cos(alpha), math.sin(alpha)
        c[0] = ca + radius * ca_
        c[1] = cb + radius * sa_
        c[2] = -s * sa_
        c[3] = s * ca_
        c[4] = -ca_ / radius
        c[5] = -sa_ / radius


@njit(cache=True)
def _abs_pow_derivatives(x, dx, n):
    """|x|^n and its first two derivatives along θ, with x = cos θ or sin θ.

    ``dx`` is dx/dθ (so d²x/dθ² = -x).  Returns (f, f', f'').
    """
    ax = max(abs(x), 1e-12)
    f = ax**n
    sgn = 1.0 if x >= 0.0 else -1.0
    d1 = n * sgn * ax ** (n - 1.0) * dx
    d2 = n * (n - 1.0) * ax ** (n - 2.0) * dx * dx - n * f
    return f, d1, d2


@njit(cache=True)
def superellipse_polar(theta, a, b, n, c):
    """Point of |y/a|^n + |z/b|^n = 1 at polar angle θ and its θ-derivatives.

    Writes c = (y, z, y', z', y'', z'').

    Notes
    -----
    r(θ) = f^(-1/n) with f = |cos θ / a|^n + |sin θ / b|^n; (y, z) = r (cos θ,
    sin θ).  Smooth for n >= 2; for 1 <= n < 2 the curvature is singular where
    the curve crosses the axes.
    """
    co, si = math.cos(theta), math.sin(theta)
    fc, fc1, fc2 = _abs_pow_derivatives(co, -si, n)
    fs, fs1, fs2 = _abs_pow_derivatives(si, co, n)
    an, bn = a**n, b**n
    f = fc / an + fs / bn
    f1 = fc1 / an + fs1 / bn
    f2 = fc2 / an + fs2 / bn
    m = -1.0 / n
    r = f**m
    r1 = m * f ** (m - 1.0) * f1
    r2 = m * ((m - 1.0) * f ** (m - 2.0) * f1 * f1 + f ** (m - 1.0) * f2)
    c[0] = r * co
    c[1] = r * si
    c[2] = r1 * co - r * si
    c[3] = r1 * si + r * co
    c[4] = r2 * co - 2.0 * r1 * si - r * co
    c[5] = r2 * si + 2.0 * r1 * co - r * si


@njit(cache=True)
def _revolution(surface, t, phi, rows, c):
    planar_curve(surface, t, c)
    a, rho, da, drho, dda, ddrho = c[0], c[1], c[2], c[3], c[4], c[5]
    co, si = math.cos(phi), math.sin(phi)
    rows[0, 0], rows[0, 1], rows[0, 2] = rho * si, a, -rho * co
    rows[1, 0], rows[1, 1], rows[1, 2] = drho * si, da, -drho * co
    rows[2, 0], rows[2, 1], rows[2, 2] = rho * co, 0.0, rho * si
    rows[3, 0], rows[3, 1], rows[3, 2] = ddrho * si, dda, -ddrho * co
    rows[4, 0], rows[4, 1], rows[4, 2] = drho * co, 0.0, drho * si
    rows[5, 0], rows[5, 1], rows[5, 2] = -rho * si, 0.0, rho * co


@njit(cache=True)
def _extrusion_rows(x, c, rows):
    rows[0, 0], rows[0, 1], rows[0, 2] = x, c[0], c[1]
    rows[1, 0], rows[1, 1], rows[1, 2] = 0.0, c[2], c[3]
    rows[2, 0], rows[2, 1], rows[2, 2] = 1.0, 0.0, 0.0
    rows[3, 0], rows[3, 1], rows[3, 2] = 0.0, c[4], c[5]
    for j in range(3):
        rows[4, j] = 0.0
        rows[5, j] = 0.0


@njit(cache=True)
def _superellipsoid(surface, eta, omega, rows, c):
    d = L.S_DATA
    a, b, cc, n1, n2 = surface[d], surface[d + 1], surface[d + 2], surface[d + 3], surface[d + 4]
    superellipse_polar(eta, 1.0, 1.0, n1, c)
    x1, y1, x1d, y1d, x1dd, y1dd = c[0], c[1], c[2], c[3], c[4], c[5]
    superellipse_polar(omega, 1.0, 1.0, n2, c)
    x2, y2, x2d, y2d, x2dd, y2dd = c[0], c[1], c[2], c[3], c[4], c[5]
    rows[0, 0], rows[0, 1], rows[0, 2] = a * x1 * x2, b * x1 * y2, cc * y1
    rows[1, 0], rows[1, 1], rows[1, 2] = a * x1d * x2, b * x1d * y2, cc * y1d
    rows[2, 0], rows[2, 1], rows[2, 2] = a * x1 * x2d, b * x1 * y2d, 0.0
    rows[3, 0], rows[3, 1], rows[3, 2] = a * x1dd * x2, b * x1dd * y2, cc * y1dd
    rows[4, 0], rows[4, 1], rows[4, 2] = a * x1d * x2d, b * x1d * y2d, 0.0
    rows[5, 0], rows[5, 1], rows[5, 2] = a * x1 * x2dd, b * x1 * y2dd, 0.0


@njit(cache=True)
def surface_body(surface, u1, u2, rows, c):
    """Γ and its derivatives in body coordinates at (u1, u2) into ``rows`` (6, 3).

    ``c`` is a scratch array of 6 floats.
    """
    kind = int(surface[L.S_KIND])
    if kind == L.KIND_REVOLUTION:
        _revolution(surface, u1, u2, rows, c)
    elif kind == L.KIND_EXTRUSION:
        planar_curve(surface, u1, c)
        _extrusion_rows(u2, c, rows)
    elif kind == L.KIND_SUPERELLIPSE_EXTRUSION:
        d = L.S_DATA
        superellipse_polar(u1, surface[d], surface[d + 1], surface[d + 2], c)
        _extrusion_rows(u2, c, rows)
    else:
        _superellipsoid(surface, u1, u2, rows, c)


@njit(cache=True)
def surface_world(surface, position, rotation, u1, u2, body, rows, c):
    """Γ and its derivatives in world coordinates: x = position + rotation @ Γ.

    ``body`` is a (6, 3) scratch array, ``rows`` the (6, 3) output.
    """
    surface_body(surface, u1, u2, body, c)
    # the rotation and each body row read once into locals (stores to ``rows`` could alias them)
    r00, r01, r02 = rotation[0, 0], rotation[0, 1], rotation[0, 2]
    r10, r11, r12 = rotation[1, 0], rotation[1, 1], rotation[1, 2]
    r20, r21, r22 = rotation[2, 0], rotation[2, 1], rotation[2, 2]
    for r in range(6):
        b0, b1, b2 = body[r, 0], body[r, 1], body[r, 2]
        rows[r, 0] = r00 * b0 + r01 * b1 + r02 * b2
        rows[r, 1] = r10 * b0 + r11 * b1 + r12 * b2
        rows[r, 2] = r20 * b0 + r21 * b1 + r22 * b2
    for i in range(3):
        rows[0, i] += position[i]


@njit(cache=True)
def unit_normal(surface, rows, n):
    """Outward unit normal from the tangent rows; returns |Γ,1 × Γ,2| (0 if degenerate)."""
    sgn = surface[L.S_SIGN]
    n[0] = rows[1, 1] * rows[2, 2] - rows[1, 2] * rows[2, 1]
    n[1] = rows[1, 2] * rows[2, 0] - rows[1, 0] * rows[2, 2]
    n[2] = rows[1, 0] * rows[2, 1] - rows[1, 1] * rows[2, 0]
    norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    if norm > 0.0:
        for i in range(3):
            n[i] *= sgn / norm
    return norm


def evaluate(surface, u1, u2, position=None, rotation=None):
    """Convenience wrapper (not compiled): rows (6, 3) and outward normal (3,)."""
    position = np.zeros(3) if position is None else np.asarray(position, dtype=float)
    rotation = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    body, rows, c, n = np.empty((6, 3)), np.empty((6, 3)), np.empty(6), np.empty(3)
    surface_world(surface, position, rotation, float(u1), float(u2), body, rows, c)
    unit_normal(surface, rows, n)
    return rows, n
