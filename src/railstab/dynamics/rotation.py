"""Rotation kernels: skew matrices, the exponential map, Rodrigues parameters, angles.

A rigid body's orientation is kept as its rotation matrix Q (body -> global,
``x_global = x + Q @ X_body``) and updated by *incremental* rotations: each step
multiplies Q by the rotation of a small rotation vector, so no parameterisation
singularity is ever met however far the wheelset spins (the idea behind the
incremental Rodrigues parameters of GIRAFFE [1]).  Yaw, roll and spin angles are
extracted only for output.

All functions are numba kernels (plain float64 arrays, SI units, radians).

References
----------
[1] A. Gay Neto, GIRAFFE user's manual, "rigid body" and "rotation parameters"
    (Rodrigues: Q(alpha) = I + 4/(4 + |alpha|^2) (A + A^2/2), A = skew(alpha)).
[2] J. C. Simo, L. Vu-Quoc, "On the dynamics in space of rods undergoing large
    motions", CMAME 66 (1988) (exponential map, Rodrigues formula).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def skew(v):
    """Skew-symmetric matrix of ``v``: ``skew(v) @ w`` is v x w."""
    out = np.zeros((3, 3))
    out[0, 1], out[0, 2] = -v[2], v[1]
    out[1, 0], out[1, 2] = v[2], -v[0]
    out[2, 0], out[2, 1] = -v[1], v[0]
    return out


@njit(cache=True)
def rotation_matrix(theta):
    """Rotation matrix of the rotation vector ``theta`` [rad] (exponential map).

    Notes
    -----
    Euler-Rodrigues formula, Q = I + sin(t)/t A + (1 - cos(t))/t^2 A^2 with
    A = skew(theta), t = |theta| (eq. (2.14) of [2]); the series is used for
    t < 1e-4 so the kernel is exact to rounding at small angles.
    """
    t2 = theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2
    a = skew(theta)
    if t2 < 1e-8:
        c1 = 1.0 - t2 / 6.0
        c2 = 0.5 - t2 / 24.0
    else:
        t = math.sqrt(t2)
        c1 = math.sin(t) / t
        c2 = (1.0 - math.cos(t)) / t2
    return np.eye(3) + c1 * a + c2 * (a @ a)


@njit(cache=True)
def rodrigues_matrix(alpha):
    """Rotation matrix of the Rodrigues parameters ``alpha`` (GIRAFFE's choice).

    Notes
    -----
    Q(alpha) = I + 4/(4 + |alpha|^2) (A + A^2/2), A = skew(alpha), with
    alpha = 2 tan(t/2) e for a rotation t about the unit axis e [1].
    """
    a = skew(alpha)
    factor = 4.0 / (4.0 + alpha[0] ** 2 + alpha[1] ** 2 + alpha[2] ** 2)
    return np.eye(3) + factor * (a + 0.5 * (a @ a))


@njit(cache=True)
def axis_rotation(axis, angle):
    """Rotation matrix of ``angle`` [rad] about body axis 0 (x), 1 (y) or 2 (z)."""
    c, s = math.cos(angle), math.sin(angle)
    out = np.eye(3)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    out[i, i], out[i, j] = c, -s
    out[j, i], out[j, j] = s, c
    return out


@njit(cache=True)
def orthonormalize_inplace(q):
    """Remove rounding drift from a rotation matrix in place (Gram-Schmidt on columns 0, 1)."""
    n0 = math.sqrt(q[0, 0] ** 2 + q[1, 0] ** 2 + q[2, 0] ** 2)
    for r in range(3):
        q[r, 0] /= n0
    d = q[0, 0] * q[0, 1] + q[1, 0] * q[1, 1] + q[2, 0] * q[2, 1]
    for r in range(3):
        q[r, 1] -= d * q[r, 0]
    n1 = math.sqrt(q[0, 1] ** 2 + q[1, 1] ** 2 + q[2, 1] ** 2)
    for r in range(3):
        q[r, 1] /= n1
    q[0, 2] = q[1, 0] * q[2, 1] - q[2, 0] * q[1, 1]
    q[1, 2] = q[2, 0] * q[0, 1] - q[0, 0] * q[2, 1]
    q[2, 2] = q[0, 0] * q[1, 1] - q[1, 0] * q[0, 1]


@njit(cache=True)
def orthonormalize(q):
    """The rotation matrix nearest to ``q`` after rounding drift (Gram-Schmidt on columns)."""
    out = q.copy()
    orthonormalize_inplace(out)
    return out


@njit(cache=True)
def yaw_roll_spin(q):
    """Yaw psi, roll phi and spin theta [rad] of Q = Rz(psi) Rx(phi) Ry(theta).

    Notes
    -----
    The wheelset axle is body y; its global direction is Q[:, 1] =
    (-sin psi cos phi, cos psi cos phi, sin phi), and row 2 of Q is
    (-cos phi sin theta, sin phi, cos phi cos theta).  The spin angle is in
    (-pi, pi]; unwrap it over a time series.
    """
    roll = math.asin(min(1.0, max(-1.0, q[2, 1])))
    yaw = math.atan2(-q[0, 1], q[1, 1])
    spin = math.atan2(-q[2, 0], q[2, 2])
    return yaw, roll, spin


@njit(cache=True)
def matrix_from_yaw_roll_spin(yaw, roll, spin):
    """Q = Rz(yaw) Rx(roll) Ry(spin) [rad], the inverse of :func:`yaw_roll_spin`."""
    return axis_rotation(2, yaw) @ axis_rotation(0, roll) @ axis_rotation(1, spin)
