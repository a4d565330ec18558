"""Compiled kernel: Newton's method on the Hopf condition of many vehicle designs, in the second-order form.

At a Hopf point of M q'' + C(V) q' + K q + (Maxwell terms) = 0 the eigenvalue i omega
has the displacement eigenvector q with

    D(omega, V) q = 0,    D = -omega^2 M + i omega C(V) + K - sum_e f_e r_e^T / (rate_e + i omega),

where C(V) = C_creep / V + C_susp + V G, K includes the Maxwell elements' series
stiffness B^T k_s B, and each Maxwell element e (force column f_e = k_s,e b_e, row
r_e = rate_e b_e^T, rate_e = k_s,e / c_e) is eliminated through its internal state
s_e = r_e q / (rate_e + i omega) (:mod:`railstab.linear.vehicle`).  This is the
first-order Hopf system (A - i omega I) v = 0 with v = (q, i omega q, s) reduced to the
n displacement unknowns: each Newton step is one complex bordered solve of n + 1
instead of 2 n + m + 1.  With a fixed normalisation c^H q = 1 the unknowns are q
(complex), omega and V (real) and the bordered system

    [[D, dD/domega q], [c^H, 0]] (dq, dmu) = r0 - dV r1,
    r0 = (-D q, 1 - c^H q),  r1 = (dD/dV q, 0),
    dD/domega = -2 omega M + i C(V) + i sum_e f_e r_e^T / (rate_e + i omega)^2,
    dD/dV = i omega (-C_creep / V^2 + G),

is solved for two right-hand sides; dmu = domega must be real, which fixes
dV = Im(x0_mu) / Im(x1_mu) (Govaerts, Numerical Methods for Bifurcations of Dynamical
Equilibria, SIAM 2000, ch. 4: the standard Hopf system).

Kernel layout (plain arrays, SI units), B designs of n coordinates and m Maxwell elements:

- ``mass`` (B, n): the diagonal of M [kg, kg m^2];
- ``matrices`` (B, 4, n, n): C_creep, C_susp, G and K (with B^T k_s B);
- ``maxwell`` (B, m, 2 n + 1): per element f_e (n), r_e (n), rate_e [1/s];
- ``normal`` (B, n) complex: c;  ``q`` (B, n) complex and ``point`` (B, 2) float
  (V [m/s], omega [rad/s]): the start, overwritten with the result.

Every compiled function here calls only functions of this file, so numba's own check
of this file's source keeps its cache right (no stamp of other sources is needed).
"""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True)
def _subtract_maxwell(work, maxwell, value, n):
    """Subtract the Maxwell elements' terms u_e v_e^T / (rate_e + lambda) at lambda = ``value`` from the
    n x n block of ``work`` (rows of ``maxwell``: u (n), v (n), rate)."""
    for e in range(maxwell.shape[0]):
        first = 1.0 / (maxwell[e, 2 * n] + value)
        for i in range(n):
            f = maxwell[e, i] * first
            for j in range(n):
                work[i, j] -= f * maxwell[e, n + j]


@nb.njit(cache=True)
def _factor(work, pivots, size):
    """LU factors of ``work`` (size x size, complex) in place by Gaussian elimination with partial pivoting.

    Row k was swapped with row ``pivots[k]`` (columns k and after) before step k; each
    step's multipliers are kept below the diagonal, so that :func:`_substitute` replays
    the elimination on right-hand sides.  The pivot is the entry of largest |Re| + |Im|
    (LAPACK's choice, its izamax), and the updates run on the real and imaginary parts
    (a view of ``work``): as complex products they took 1.5x as long.  Returns False for a
    zero pivot.
    """
    flat = work.view(np.float64)  # entry (i, j) is flat[i, 2 j] + i flat[i, 2 j + 1]
    for k in range(size):
        pivot, best = k, abs(flat[k, 2 * k]) + abs(flat[k, 2 * k + 1])
        for i in range(k + 1, size):
            value = abs(flat[i, 2 * k]) + abs(flat[i, 2 * k + 1])
            if value > best:
                pivot, best = i, value
        if best == 0.0:
            return False
        pivots[k] = pivot
        if pivot != k:
            for j in range(2 * k, 2 * size):
                flat[k, j], flat[pivot, j] = flat[pivot, j], flat[k, j]
        inverse = 1.0 / work[k, k]
        inverse_re, inverse_im = inverse.real, inverse.imag
        for i in range(k + 1, size):
            entry_re, entry_im = flat[i, 2 * k], flat[i, 2 * k + 1]
            factor_re = entry_re * inverse_re - entry_im * inverse_im
            factor_im = entry_re * inverse_im + entry_im * inverse_re
            flat[i, 2 * k], flat[i, 2 * k + 1] = factor_re, factor_im
            if factor_re != 0.0 or factor_im != 0.0:
                for j in range(k + 1, size):
                    upper_re, upper_im = flat[k, 2 * j], flat[k, 2 * j + 1]
                    flat[i, 2 * j] -= factor_re * upper_re - factor_im * upper_im
                    flat[i, 2 * j + 1] -= factor_re * upper_im + factor_im * upper_re
    return True


@nb.njit(cache=True)
def _substitute(work, pivots, rhs, size):
    """The solution of the system factored by :func:`_factor` for the two columns of ``rhs``, in place."""
    for k in range(size):
        pivot = pivots[k]
        if pivot != k:
            for j in range(2):
                rhs[k, j], rhs[pivot, j] = rhs[pivot, j], rhs[k, j]
        for i in range(k + 1, size):
            factor = work[i, k]
            if factor != 0.0:
                rhs[i, 0] -= factor * rhs[k, 0]
                rhs[i, 1] -= factor * rhs[k, 1]
    for k in range(size - 1, -1, -1):
        for j in range(2):
            total = rhs[k, j]
            for i in range(k + 1, size):
                total -= work[k, i] * rhs[i, j]
            rhs[k, j] = total / work[k, k]


@nb.njit(cache=True)
def _solve_bordered(work, rhs, size):
    """Gaussian elimination with partial pivoting of ``work`` (size x size) on the two columns of ``rhs``.

    Overwrites both; the solution is left in ``rhs``.  Returns False for a zero pivot.
    """
    pivots = np.empty(size, dtype=np.int64)
    if not _factor(work, pivots, size):
        return False
    _substitute(work, pivots, rhs, size)
    return True


#: The Hopf Newton keeps the LU factors of its bordered matrix for the next step (a chord step:
#: only the residuals are formed) after a step |dV| below this fraction of V (1e-9: tangents
#: within 2e-5 of themselves, 1e-7: 1e-3, against 5e-7 here).
CHORD_BELOW = 1e-10


@nb.njit(cache=True)
def _design_newton(mass, matrices, maxwell, normal, q, point, limits, tangent):
    """Newton on the Hopf system of one design (the module docstring); True when |dV| <= tolerance V.

    ``limits`` = (iterations, tolerance); ``tangent`` (n + 1) gets x1 of the last step: the
    solution (dq, domega) of the bordered system for the right-hand side (dD/dV q, 0).

    After a step |dV| <= CHORD_BELOW V the next one reuses the bordered matrix's LU factors
    (a chord step: the matrix it was factorised at is ~1e-10 from the current one, so the
    step differs from Newton's by about that fraction of itself times the matrix's
    condition; on the ``dtu-car``, 2000 designs within +-3 %, the speeds agreed with full
    Newton steps to 2e-15 and the tangents to 5e-7 of themselves, the crossing eigenvalue's
    first-order move needs ~1e-4).  So the step that confirms convergence, typically the
    fourth of four, costs its residuals and two triangular solves instead of a factorisation.
    """
    iterations, tolerance = limits
    n = mass.shape[0]
    m = maxwell.shape[0]
    work = np.empty((n + 1, n + 1), dtype=np.complex128)
    rhs = np.empty((n + 1, 2), dtype=np.complex128)
    pivots = np.empty(n + 1, dtype=np.int64)
    projections = np.empty(m, dtype=np.complex128)
    speed, omega = point[0], point[1]
    fresh = True
    for _ in range(iterations):
        s = 1j * omega
        inverse_speed = 1.0 / speed
        for e in range(m):
            projection = 0.0j
            for j in range(n):
                projection += maxwell[e, n + j] * q[j]
            projections[e] = projection
        # D q (the creep, suspension and gyroscopic damping combined once per entry) and
        # dD/dV q; D and dD/domega q as well where the matrix is factorised anew.  In real
        # arithmetic: a real times a complex number as complex would take four products for two
        for i in range(n):
            d_omega_re, d_omega_im = 0.0, 0.0
            d_speed_re, d_speed_im = 0.0, 0.0
            residual_re, residual_im = 0.0, 0.0
            for j in range(n):
                q_re, q_im = q[j].real, q[j].imag
                creep = matrices[0, i, j] * inverse_speed
                damping = creep + matrices[1, i, j] + speed * matrices[2, i, j]
                stiffness, dissipation = matrices[3, i, j], omega * damping  # D_ij = K_ij + i omega C_ij
                residual_re += stiffness * q_re - dissipation * q_im
                residual_im += stiffness * q_im + dissipation * q_re
                slope = omega * (matrices[2, i, j] - creep * inverse_speed)  # dD_ij/dV = i slope
                d_speed_re -= slope * q_im
                d_speed_im += slope * q_re
                if fresh:
                    work[i, j] = complex(stiffness, dissipation)
                    d_omega_re -= damping * q_im
                    d_omega_im += damping * q_re
            d_omega = complex(d_omega_re, d_omega_im) - 2.0 * omega * mass[i] * q[i]
            d_speed = complex(d_speed_re, d_speed_im)
            residual = complex(residual_re, residual_im) - omega * omega * mass[i] * q[i]
            for e in range(m):
                residual -= maxwell[e, i] * projections[e] / (maxwell[e, 2 * n] + s)
            rhs[i, 0] = -residual
            rhs[i, 1] = d_speed
            if fresh:
                work[i, i] -= omega * omega * mass[i]
                work[i, n] = d_omega
        normalised = 0.0j
        for j in range(n):
            normalised += np.conj(normal[j]) * q[j]
        rhs[n, 0] = 1.0 - normalised
        rhs[n, 1] = 0.0
        if fresh:
            _subtract_maxwell(work, maxwell, s, n)
            for e in range(m):
                rate = maxwell[e, 2 * n]
                second = 1j / ((rate + s) * (rate + s))
                for i in range(n):
                    work[i, n] += second * maxwell[e, i] * projections[e]
            for j in range(n):
                work[n, j] = np.conj(normal[j])
            work[n, n] = 0.0
            if not _factor(work, pivots, n + 1):
                return False
        _substitute(work, pivots, rhs, n + 1)
        if rhs[n, 1].imag == 0.0:
            return False
        step = rhs[n, 0].imag / rhs[n, 1].imag
        for i in range(n):
            q[i] += rhs[i, 0] - step * rhs[i, 1]
        for i in range(n + 1):
            tangent[i] = rhs[i, 1]
        omega += (rhs[n, 0] - step * rhs[n, 1]).real
        speed += step
        point[0], point[1] = speed, omega
        if not (np.isfinite(speed) and np.isfinite(omega) and speed > 0.0):
            return False
        if abs(step) <= tolerance * abs(speed):
            return True
        fresh = abs(step) > CHORD_BELOW * abs(speed)
    return False


@nb.njit(cache=True)
def hopf_newton_designs(mass, matrices, maxwell, normal, q, point, iterations, tolerance):
    """Newton on the Hopf system of every design (module docstring); ``q`` and ``point`` are overwritten.

    Returns a (B,) bool array: converged (the last |dV| <= ``tolerance`` V within ``iterations`` steps),
    and (B, n + 1) complex: each design's x1 = J^-1 (dD/dV q, 0) of its last step, with J the
    bordered matrix [[D, dD/domega q], [c^H, 0]].  Along the eigenvalue branch through the
    Hopf point, a speed change dV moves (q, omega) by -dV x1 to first order, the eigenvalue
    by mu = -i dV x1[n] (dD/domega = i dD/dlambda): the start of the eigenpair just below.

    Serial: on two shared cores numba's threads cost more than they save (measured at load
    3.4: 2000 designs 85 ms on one thread, 80 ms on two; a pilot of 64 designs 1.6 ms on one,
    24-36 ms on two, the second thread waiting for a core), and a batch makes several such
    small calls.
    """
    batch, n = mass.shape
    converged = np.zeros(batch, dtype=np.bool_)
    tangent = np.zeros((batch, n + 1), dtype=np.complex128)
    limits = (iterations, tolerance)
    for b in range(batch):
        converged[b] = _design_newton(mass[b], matrices[b], maxwell[b], normal[b], q[b], point[b], limits,
                                      tangent[b])
    return converged, tangent


@nb.njit(cache=True)
def null_vectors_designs(mass, matrices, maxwell, border, point, q):
    """Each design's displacement eigenvector at its Hopf point: q with D(omega, V) q = 0.

    ``point`` (B, 2): V [m/s] and omega [rad/s] of each design; ``border`` (2, n) complex:
    b and c of the bordered system [[D, b], [c^H, 0]] (x, mu) = (0, 1), whose x spans the
    null space of D (and mu = 0) where it is nonsingular (b outside the range of D,
    c^H q != 0).  ``q`` (B, n) complex gets x.  Returns a (B,) bool array: False where a
    pivot vanished.
    """
    batch, n = mass.shape
    ok = np.zeros(batch, dtype=np.bool_)
    work = np.empty((n + 1, n + 1), dtype=np.complex128)
    rhs = np.empty((n + 1, 2), dtype=np.complex128)
    for b in range(batch):
        speed, omega = point[b, 0], point[b, 1]
        for i in range(n):
            for j in range(n):  # i omega C(V) + K, C and K real
                damping = matrices[b, 0, i, j] / speed + matrices[b, 1, i, j] + speed * matrices[b, 2, i, j]
                work[i, j] = complex(matrices[b, 3, i, j], omega * damping)
            work[i, i] -= omega * omega * mass[b, i]
            work[i, n] = border[0, i]
            work[n, i] = np.conj(border[1, i])
            rhs[i, 0] = 0.0
            rhs[i, 1] = 0.0
        work[n, n] = 0.0
        rhs[n, 0] = 1.0
        rhs[n, 1] = 0.0
        _subtract_maxwell(work, maxwell[b], 1j * omega, n)
        ok[b] = _solve_bordered(work, rhs, n + 1)
        for i in range(n):
            q[b, i] = rhs[i, 0]
    return ok


@nb.njit(cache=True)
def _design_eigen_newton(mass, matrices, maxwell, normal, q, point, residual, iterations):
    """Newton on one eigenpair (lambda, q) of D(lambda, V) q = 0 at a fixed speed (see
    :func:`eigen_newton_designs`); ``q`` and ``point[0]`` are overwritten, ``residual`` gets D q."""
    speed = point[1].real
    n = mass.shape[0]
    m = maxwell.shape[0]
    work = np.empty((n + 1, n + 1), dtype=np.complex128)
    rhs = np.zeros((n + 1, 2), dtype=np.complex128)
    damping = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            damping[i, j] = matrices[0, i, j] / speed + matrices[1, i, j] + speed * matrices[2, i, j]
    value = point[0]
    for step in range(iterations + 1):
        # D(lambda) = lambda^2 M + lambda C(V) + K - sum_e f_e r_e^T / (rate_e + lambda) and
        # dD/dlambda = 2 lambda M + C(V) + sum_e f_e r_e^T / (rate_e + lambda)^2
        value_re, value_im = value.real, value.imag
        for i in range(n):
            for j in range(n):  # lambda C_ij + K_ij, C real (a complex product would take four products for two)
                work[i, j] = complex(value_re * damping[i, j] + matrices[3, i, j], value_im * damping[i, j])
            work[i, i] += value * value * mass[i]
        _subtract_maxwell(work, maxwell, value, n)
        for i in range(n):
            total = 0.0j
            for j in range(n):
                total += work[i, j] * q[j]
            residual[i] = total
        if step == iterations:  # the residual of the last iterate, no further step
            break
        for i in range(n):
            derivative_re, derivative_im = 0.0, 0.0
            for j in range(n):
                derivative_re += damping[i, j] * q[j].real
                derivative_im += damping[i, j] * q[j].imag
            work[i, n] = complex(derivative_re, derivative_im) + 2.0 * value * mass[i] * q[i]
        for e in range(m):
            first = 1.0 / (maxwell[e, 2 * n] + value)
            projection = 0.0j
            for j in range(n):
                projection += maxwell[e, n + j] * q[j]
            for i in range(n):
                work[i, n] += first * first * maxwell[e, i] * projection
        normalised = 0.0j
        for j in range(n):
            work[n, j] = np.conj(normal[j])
            normalised += np.conj(normal[j]) * q[j]
        work[n, n] = 0.0
        for i in range(n):
            rhs[i, 0] = -residual[i]
            rhs[i, 1] = 0.0
        rhs[n, 0] = 1.0 - normalised
        rhs[n, 1] = 0.0
        if not _solve_bordered(work, rhs, n + 1):
            return False
        for i in range(n):
            q[i] += rhs[i, 0]
        value += rhs[n, 0]
        if not (np.isfinite(value.real) and np.isfinite(value.imag)):
            return False
    point[0] = value
    return True


@nb.njit(cache=True)
def eigen_newton_designs(mass, matrices, maxwell, normal, q, point, residual, iterations):
    """Newton on one eigenpair of every design at its speed: D(lambda, V) q = 0, c^H q = 1.

    The same second-order form as the Hopf system (module docstring) with lambda complex
    and V fixed: the bordered system [[D, dD/dlambda q], [c^H, 0]] (dq, dlambda) =
    (-D q, 1 - c^H q) is solved ``iterations[b]`` times (an int array (B,)) from the start (q, lambda).
    ``point`` (B, 2) complex holds lambda [1/s] (overwritten with the result) and the
    speed V [m/s] (real); ``q`` (B, n) is overwritten with the result, ``residual`` (B, n)
    with D(lambda, V) q of the last iterate.  Returns a (B,) bool array (False where a pivot
    vanished or the iterate is not finite).  Serial: a call is short, and with two shared
    cores numba's thread pool cost more per call than it saved (measured).
    """
    batch = mass.shape[0]
    ok = np.zeros(batch, dtype=np.bool_)
    for b in range(batch):
        ok[b] = _design_eigen_newton(mass[b], matrices[b], maxwell[b], normal[b], q[b], point[b], residual[b],
                                     iterations[b])
    return ok


@nb.njit(cache=True)
def _projected_newton(matrices, maxwell, y, point, normal, iterations, tolerance):
    """Newton on the projected Hopf system of one design (see :func:`projected_newton_designs`).

    Returns the last step |dV| [m/s] (NaN where a pivot vanished or an iterate is not finite).
    """
    k = matrices.shape[1]
    m = maxwell.shape[0]
    mass, creep, suspension, gyro, stiffness = matrices[0], matrices[1], matrices[2], matrices[3], matrices[4]
    work = np.empty((k + 1, k + 1), dtype=np.complex128)
    rhs = np.empty((k + 1, 2), dtype=np.complex128)
    first = np.empty(m, dtype=np.complex128)
    speed, omega = point[0], point[1]
    step = np.inf
    for _ in range(iterations):
        s = 1j * omega
        for e in range(m):
            first[e] = 1.0 / (maxwell[e, 2 * k] + s)
        for i in range(k):
            d_omega = 0.0j
            d_speed = 0.0j
            residual = 0.0j
            for j in range(k):
                damping = creep[i, j] / speed + suspension[i, j] + speed * gyro[i, j]
                elements = 0.0j
                elements_d = 0.0j
                for e in range(m):
                    product = maxwell[e, i] * maxwell[e, k + j] * first[e]
                    elements += product
                    elements_d += product * first[e]
                p = -omega * omega * mass[i, j] + s * damping + stiffness[i, j] - elements
                work[i, j] = p
                residual += p * y[j]
                d_omega += (-2.0 * omega * mass[i, j] + 1j * damping + 1j * elements_d) * y[j]
                d_speed += s * (gyro[i, j] - creep[i, j] / (speed * speed)) * y[j]
            work[i, k] = d_omega
            rhs[i, 0] = -residual
            rhs[i, 1] = d_speed
        normalised = 0.0j
        for j in range(k):
            work[k, j] = np.conj(normal[j])
            normalised += np.conj(normal[j]) * y[j]
        work[k, k] = 0.0
        rhs[k, 0] = 1.0 - normalised
        rhs[k, 1] = 0.0
        if not _solve_bordered(work, rhs, k + 1) or rhs[k, 1].imag == 0.0:
            return np.nan
        step = rhs[k, 0].imag / rhs[k, 1].imag
        for i in range(k):
            y[i] += rhs[i, 0] - step * rhs[i, 1]
        omega += (rhs[k, 0] - step * rhs[k, 1]).real
        speed += step
        point[0], point[1] = speed, omega
        if not (np.isfinite(speed) and np.isfinite(omega) and speed > 0.0):
            return np.nan
        if abs(step) <= tolerance * speed:
            break
    return abs(step)


@nb.njit(cache=True)
def projected_newton_designs(matrices, maxwell, y, point, normal, iterations, tolerance):
    """Newton on the Hopf system projected on k modes, P(omega, V) y = 0 and c^H y = 1, of every design.

    P = -omega^2 M_p + i omega C_p(V) + K_p - sum_e f_e r_e^T / (rate_e + i omega), the
    projected (k x k, complex) matrices in ``matrices`` (B, 5, k, k): M_p, C_creep, C_susp,
    G, K; ``maxwell`` (B, m, 2 k + 1) complex: per element f_e (k), r_e (k), rate_e.  The
    module's bordered Newton (two right-hand sides, dV from Im domega = 0) on k + 1
    unknowns, each design until its step |dV| <= ``tolerance`` V.  ``y`` (B, k) complex and
    ``point`` (B, 2) (V [m/s], omega [rad/s]) hold the start and get the result; ``normal``
    (B, k) complex is each design's c.  Returns
    each design's last |dV| [m/s] (NaN where it failed).  Serial, as
    :func:`eigen_newton_designs`.
    """
    batch = matrices.shape[0]
    steps = np.empty(batch)
    for b in range(batch):
        steps[b] = _projected_newton(matrices[b], maxwell[b], y[b], point[b], normal[b], iterations, tolerance)
    return steps
