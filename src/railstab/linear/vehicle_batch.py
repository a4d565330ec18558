"""Critical speeds of many vehicle designs at once: Newton on the Hopf condition, in array operations.

For a batch of designs that differ in values entering the equations linearly
(suspension stiffness and damping, masses and inertias, one wheel-rail field), the
matrices of every design are the base design's plus a linear combination of
per-parameter increments, so a whole batch is assembled in a few array operations.

The critical speed of each design is then found by Newton's method on the Hopf
condition itself.  In the first-order form the unknowns are the eigenvector v
(complex), the frequency omega and the speed V, the equations

    (A(V) - i omega I) v = 0,      c^H v = 1   (c a fixed normalisation),

(Govaerts, Numerical Methods for Bifurcations of Dynamical Equilibria, SIAM 2000,
ch. 4: the standard Hopf system).  It is solved in the second-order form
D(omega, V) q = 0 on the n displacements, the Maxwell states eliminated, by the
compiled kernel of :mod:`railstab.linear.hopf_kernel` (one complex bordered solve of
n + 1 a step instead of 2 n + m + 1).  Each design starts from its Hopf point in the
span of the base design's lightly damped modes at its crossing (a k x k projected
Newton, :func:`projected_hopf_newton`): a vehicle's two bogies hunt at almost the same
speed, and a design's crossing mode is a mix of the base's two, which the base's own
eigenvector is not.  Newton then converges quadratically; each design is checked by
the eigenvalues of A just below the speed found (all with negative real parts: the
crossing is where stability is lost, not a later one), and designs that fail either
test are solved again from their own modes, and then one by one (scan + Newton on the
crossing eigenvalue), so every value returned is exact.  That check, one eigen
solution of A per design, is most of the cost of a batch.

The certified path replaces it where it can: each design is solved once, on the candidate
whose projected Hopf point is the lowest, its eigenpairs of the candidate modes just
below that speed are found (the crossing one from the Hopf Newton's last step, to first
order along its branch; the others by Newton, :func:`eigen_newton`, kept away from the
crossing mode's eigenvector), and the Gershgorin discs of A in an eigenvector basis,
those columns replaced by the design's own eigenvectors and scaled at best, must all lie
in Re z < 0 (:mod:`railstab.linear.stability_certificate`).  The basis is the base
design's; the designs it does not prove (far from the base, where its basis no longer
nearly diagonalises A) are grouped in cells of the parameter space, and a design of each
cell, checked by its own eigen solution, lends its eigenvectors to the others
(:func:`_certify_batch`).  A design no certificate proves takes the checked path above
(its Hopf point reused), so the certificate changes what a batch costs, never what it
returns.  ``certificate="auto"`` keeps each step only where a pilot shows that it pays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from railstab.errors import RailstabInputError
from railstab.linear.state_terms import state_matrices
from railstab.linear.vehicle import VehicleMatrices, VehicleModel

#: Newton iterations of the batched Hopf solve, and its stop test on |dV| / V.
NEWTON_ITERATIONS = 8
NEWTON_TOLERANCE = 1e-13
#: Iterations of the projected (k x k) Hopf Newton that predicts each design's start, and the
#: relative last step below which its prediction is used.
PREDICTOR_ITERATIONS = 12
PREDICTOR_TOLERANCE = 1e-6
#: Modes at the base design's crossing with a damping ratio below this are candidates.
CANDIDATE_DAMPING = 0.02
#: At most this many of them (the least damped first).
CANDIDATES = 2
#: The check below the crossing: max Re(lambda(V (1 - CHECK_BELOW))) < 0.
CHECK_BELOW = 1e-6

_PIECES = ("mass", "creep", "suspension", "gyro", "stiffness", "maxwell_stiffness", "maxwell_force",
           "maxwell_rate_b", "maxwell_rate")


def pieces(m: VehicleMatrices) -> dict:
    """The arrays the state matrix is made of; each is linear in the linear fields of a vehicle."""
    b, ks, c = m.maxwell_b, m.maxwell_stiffness, m.maxwell_damping
    rate = ks / c if ks.size else ks
    return {"mass": np.diag(m.mass).copy(), "creep": m.creep_damping, "suspension": m.suspension_damping,
            "gyro": m.gyroscopic, "stiffness": m.stiffness, "maxwell_stiffness": b.T @ (ks[:, None] * b),
            "maxwell_force": b.T * ks[None, :], "maxwell_rate_b": rate[:, None] * b, "maxwell_rate": rate}


def batch_state_matrices(p: dict, speeds: np.ndarray) -> np.ndarray:
    """A(V) of every design: ``p`` holds the pieces with a leading batch axis, ``speeds`` (B,)."""
    flat = np.array([_flat({k: v[i] for k, v in p.items()}) for i in range(len(p["mass"]))])
    n, m = p["mass"].shape[1], p["maxwell_rate"].shape[1]
    return design_state_matrices(Designs(flat[:, :n], flat[:, n:n + 4 * n * n].reshape(len(flat), 4, n, n),
                                         flat[:, n + 4 * n * n:].reshape(len(flat), m, 2 * n + 1)), speeds)


class VehicleBatch:
    """A base vehicle and the parameters a batch of designs varies.

    Parameters
    ----------
    model : VehicleModel
        The base design.
    parameters : list of str
        Vehicle paths as ``--set vehicle.<path>`` takes them (``"<element>.stiffness[1]"``,
        ``"<body>.mass"``, ``"wheel_rail.conicity"``); each must enter the equations
        linearly and independently of the others (checked by second and mixed
        differences of the assembled pieces; a field that does not — a position, a
        Maxwell damping, two wheel-rail fields that multiply — is refused).
    """

    def __init__(self, model: VehicleModel, parameters: list):
        self.model, self.parameters = model, list(parameters)
        self.base_values = np.array([model.vehicle.field_value(p) for p in self.parameters], dtype=float)
        self.base = pieces(model.matrices)
        self.increments = []
        for j, name in enumerate(self.parameters):
            step = abs(self.base_values[j]) or 1.0
            one, two = (pieces(_changed(model, {name: self.base_values[j] + k * step}).matrices) for k in (1, 2))
            increment = {k: (one[k] - self.base[k]) / step for k in _PIECES}
            second = max(_norm(two[k] - 2 * one[k] + self.base[k]) / max(_norm(one[k] - self.base[k]), 1e-300)
                         for k in _PIECES)
            if second > 1e-9:
                raise RailstabInputError("--param", f"vehicle.{name}", "a field that enters the equations "
                                         "linearly (suspension stiffness or damping, mass, inertia, one wheel-rail "
                                         "field) for the batched critical speed; use critical-speed-vehicle")
            self.increments.append(increment)
        self._check_independent()
        # the kernel layout is linear in the pieces, so a design's arrays are the base's plus
        # the parameter increments times the changes: one matrix product for a batch
        self._flat_base = _flat(self.base)
        self._flat_increments = np.array([_flat(inc) for inc in self.increments]).reshape(len(self.parameters), -1)

    def _check_independent(self) -> None:
        for i in range(len(self.parameters)):
            for j in range(i + 1, len(self.parameters)):
                steps = {self.parameters[i]: self.base_values[i] * 1.5 or 1.0,
                         self.parameters[j]: self.base_values[j] * 1.5 or 1.0}
                exact = pieces(_changed(self.model, steps).matrices)
                linear = self.pieces_of(np.array([[*(steps.get(p, v) for p, v in
                                                     zip(self.parameters, self.base_values))]]))
                if max(_norm(exact[k] - linear[k][0]) / max(_norm(exact[k]), 1e-300) for k in _PIECES) > 1e-9:
                    raise RailstabInputError("--param", f"vehicle.{self.parameters[j]}",
                                             f"a field that does not multiply vehicle.{self.parameters[i]} in the "
                                             "equations (for the batched critical speed; use critical-speed-vehicle)")

    def pieces_of(self, values: np.ndarray) -> dict:
        """The pieces of every design: ``values`` (B, P) of the parameters."""
        delta = np.asarray(values, dtype=float) - self.base_values[None, :]
        out = {}
        for k in _PIECES:
            total = np.broadcast_to(self.base[k], (delta.shape[0],) + self.base[k].shape).copy()
            for j, increment in enumerate(self.increments):
                if np.any(increment[k]):
                    total += delta[:, j].reshape((-1,) + (1,) * increment[k].ndim) * increment[k]
            out[k] = total
        return out

    def designs(self, values: np.ndarray) -> Designs:
        """Every design in the layout of :mod:`railstab.linear.hopf_kernel`: ``values`` (B, P)."""
        delta = np.asarray(values, dtype=float) - self.base_values[None, :]
        # einsum, not a matrix product: as one BLAS call of the batch it runs on threads that
        # then compete with the serial kernels for the two shared cores
        return self._unflat(self._flat_base[None, :] + np.einsum("bp,pl->bl", delta, self._flat_increments))

    def layout_basis(self, values=None) -> Designs:
        """The base design and the per-unit increment of each parameter (P + 1 rows) as :class:`Designs`.

        Anything linear in a design's arrays (a projection) is that of row 0 plus the
        parameter changes times that of the other rows.  With ``values`` (P,), row 0 is
        that design instead of the base (the changes are then counted from it).
        """
        first = self._flat_base if values is None else (
            self._flat_base + (np.asarray(values, dtype=float) - self.base_values) @ self._flat_increments)
        return self._unflat(np.vstack([first[None, :], self._flat_increments]))

    def _unflat(self, flat: np.ndarray) -> Designs:
        """Views of (B, L) flat rows as :class:`Designs` (no copy)."""
        n, m = self.base["mass"].size, self.base["maxwell_rate"].size
        return Designs(flat[:, :n], flat[:, n:n + 4 * n * n].reshape(len(flat), 4, n, n),
                       flat[:, n + 4 * n * n:].reshape(len(flat), m, 2 * n + 1))

    def design_model(self, values) -> VehicleModel:
        """One design as a vehicle model (the slow, exact path)."""
        return _changed(self.model, dict(zip(self.parameters, map(float, values))))


def _norm(a) -> float:
    return float(np.max(np.abs(a))) if np.size(a) else 0.0


def _changed(model: VehicleModel, values: dict) -> VehicleModel:
    return VehicleModel(model.vehicle.replace_fields(values), model.model)


class Designs(NamedTuple):
    """A batch of B designs in the layout of :mod:`railstab.linear.hopf_kernel`.

    Attributes
    ----------
    mass : ndarray (B, n)
        The diagonal of M [kg, kg m^2].
    matrices : ndarray (B, 4, n, n)
        C_creep, C_susp, G and K (with the Maxwell elements' B^T k_s B).
    maxwell : ndarray (B, m, 2 n + 1)
        Per Maxwell element: f_e = k_s b_e (n), r_e = (k_s / c) b_e (n), rate k_s / c [1/s].
    """

    mass: np.ndarray
    matrices: np.ndarray
    maxwell: np.ndarray

    def take(self, index) -> Designs:
        """The designs at ``index``."""
        return Designs(self.mass[index], self.matrices[index], self.maxwell[index])


def _flat(p: dict) -> np.ndarray:
    """The pieces of one design (no batch axis) as one vector in the order of :class:`Designs`."""
    matrices = np.stack([p["creep"], p["suspension"], p["gyro"], p["stiffness"] + p["maxwell_stiffness"]])
    maxwell = np.concatenate([p["maxwell_force"].T, p["maxwell_rate_b"], p["maxwell_rate"][:, None]], axis=1)
    return np.concatenate([p["mass"], matrices.ravel(), maxwell.ravel()])


def design_state_matrices(d: Designs, speeds: np.ndarray) -> np.ndarray:
    """A(V) of every design at its speed (B,): the state matrix of :mod:`railstab.linear.vehicle`
    (:func:`railstab.linear.state_terms.state_matrices`)."""
    return state_matrices(d.mass, d.matrices, d.maxwell, speeds)


def hopf_newton(d: Designs, speed0, omega0, q0: np.ndarray,
                iterations: int = NEWTON_ITERATIONS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton on the Hopf system of every design from (V0, omega0, q0) (one for all, or one per design).

    ``q0`` are displacements (n,) or (B, n) (the first n entries of a first-order
    eigenvector); :func:`railstab.linear.hopf_kernel.hopf_newton_designs` iterates.
    Returns the speeds [m/s], frequencies omega [rad/s] and a converged mask.
    """
    speed, omega, _, ok = hopf_newton_shapes(d, speed0, omega0, q0, iterations)
    return speed, omega, ok


def hopf_newton_shapes(d: Designs, speed0, omega0, q0: np.ndarray, iterations: int = NEWTON_ITERATIONS,
                       tangent: bool = False) -> tuple:
    """:func:`hopf_newton` that also returns the displacements q (B, n) of each Hopf eigenvector
    (and with ``tangent`` each one's x1 (B, n + 1) of the last step, see
    :func:`railstab.linear.hopf_kernel.hopf_newton_designs`)."""
    # here: numba only for batches
    from railstab.linear.hopf_kernel import hopf_newton_designs

    batch, n = d.mass.shape
    q = np.array(np.broadcast_to(q0, (batch, n)), dtype=complex)
    normal = q / np.einsum("bi,bi->b", q.conj(), q).real[:, None]  # so that c^H q0 = 1
    point = np.empty((batch, 2))
    point[:, 0], point[:, 1] = speed0, omega0
    converged, x1 = hopf_newton_designs(d.mass, d.matrices, d.maxwell, normal, q, point, iterations,
                                        NEWTON_TOLERANCE)
    speed, omega = point[:, 0], point[:, 1]
    ok = converged & np.isfinite(speed) & (speed > 0) & (omega > 0)
    return (speed, omega, q, ok, x1) if tangent else (speed, omega, q, ok)


def crossing_shapes(d: Designs, speeds: np.ndarray, omegas: np.ndarray) -> np.ndarray:
    """The displacements q (B, n) of each design's eigenvector at its Hopf point (V, omega), largest entry 1.

    q spans the null space of D(omega, V) (the module docstring of
    :mod:`railstab.linear.hopf_kernel`), found as x of the bordered system
    [[D, b], [c^H, 0]] (x, mu) = (0, 1), nonsingular where b is outside the range of D and c
    not orthogonal to q (fixed pseudo-random b and c: with probability one;
    :func:`railstab.linear.hopf_kernel.null_vectors_designs`).  ``speeds`` [m/s] and
    ``omegas`` [rad/s] (B,) finite; a row of NaN where the bordered matrix was singular.
    """
    from railstab.linear.hopf_kernel import null_vectors_designs

    batch, n = d.mass.shape
    rng = np.random.default_rng(20261218)
    border = rng.standard_normal((2, n)) + 1j * rng.standard_normal((2, n))
    point = np.column_stack([np.asarray(speeds, dtype=float), np.asarray(omegas, dtype=float)])
    q = np.empty((batch, n), dtype=complex)
    ok = null_vectors_designs(d.mass, d.matrices, d.maxwell, border, point, q)
    q[~ok] = np.nan
    largest = q[np.arange(batch), np.argmax(np.abs(np.nan_to_num(q)), axis=1)]
    return q / largest[:, None]


def eigen_newton(d: Designs, speeds: np.ndarray, lam0: np.ndarray, q0: np.ndarray, iterations,
                 away: np.ndarray | None = None) -> tuple:
    """Newton on one eigenpair of every design at its speed, from (lambda0, q0) (B,), (B, n).

    ``iterations``: Newton steps, one for all or per design (B,) (0: only the residual).
    ``away`` (B, n): displacements the result must not be parallel to (another eigenvector
    of the design, found already; a row of zeros: none).  The normalisation c^H q = 1 then
    takes c = q0 with that direction removed (:func:`_deflated`), so the iteration cannot converge to it: with
    two nearly equal modes (a vehicle's two bogies) a start between them otherwise finds
    the same one twice.

    Returns lambda (B,), the displacements q (B, n), D(lambda, V) q (B, n) of the result
    and a mask of the finite ones (:func:`railstab.linear.hopf_kernel.eigen_newton_designs`).
    """
    from railstab.linear.hopf_kernel import eigen_newton_designs

    q = np.array(q0, dtype=complex)
    normal = _deflated(q, [] if away is None else [(away, np.any(away != 0, axis=1))])  # c^H q0 = 1
    point = np.empty((len(q), 2), dtype=complex)
    point[:, 0], point[:, 1] = lam0, np.asarray(speeds, dtype=float)
    residual = np.empty_like(q)
    steps = np.ascontiguousarray(np.broadcast_to(np.asarray(iterations, dtype=np.int64), (len(q),)))
    ok = eigen_newton_designs(d.mass, d.matrices, d.maxwell, normal, q, point, residual, steps)
    return point[:, 0].copy(), q, residual, ok


def _real_times(stack: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """``stack`` (..., n) real times ``basis`` (n, k) complex, as two real matrix products."""
    flat = stack.reshape(-1, stack.shape[-1])
    return (flat @ basis.real + 1j * (flat @ basis.imag)).reshape(stack.shape[:-1] + (basis.shape[1],))


def _projected(d: Designs, right: np.ndarray, left: np.ndarray) -> dict:
    """W^H X Q of every design's M, C_creep, C_susp, G, K and Maxwell rows (k x k each; Q = ``right``, W = ``left``)."""
    n = d.mass.shape[1]
    wh = left.conj().T
    mass = np.einsum("kn,bn,nl->bkl", wh, d.mass, right)
    matrices = np.einsum("kn,bxnl->bxkl", wh, _real_times(d.matrices, right))
    return {"mass": mass, "creep": matrices[:, 0], "suspension": matrices[:, 1], "gyro": matrices[:, 2],
            "stiffness": matrices[:, 3], "force": _real_times(d.maxwell[:, :, :n], left.conj()),
            "row": _real_times(d.maxwell[:, :, n:2 * n], right), "rate": d.maxwell[:, :, 2 * n]}


def projected_designs(batch: VehicleBatch, values: np.ndarray, right: np.ndarray, left: np.ndarray) -> dict:
    """:func:`_projected` of every design from those of the base and the increments (linear in the arrays)."""
    basis = _projected(batch.layout_basis(), right, left)
    delta = np.asarray(values, dtype=float) - batch.base_values[None, :]
    return {key: value[0][None] + np.tensordot(delta, value[1:], axes=1) for key, value in basis.items()}


def projected_hopf_newton(pr: dict, speed0: float, omega0: float, mode: int,
                          iterations: int = PREDICTOR_ITERATIONS, away: list = ()) -> tuple:
    """The Hopf point of every design in the span of the base design's candidate modes.

    Galerkin-Petrov projection of D(omega, V) (:mod:`railstab.linear.hopf_kernel`) on the
    right eigenvectors Q of the base design's candidate modes, tested with their left
    ones W: P(omega, V) = W^H D Q (k x k), and the same bordered Newton on P y = 0,
    c^H y = 1 from y = e_mode, (V0, omega0).  With two nearly equal modes (the two
    bogies hunting) a design's crossing mode is a mix of the base's two: this start
    is close to it where the base's own eigenvector is not.

    ``away``: the predictions (V, omega, y, converged) of other modes, found already.  c is
    e_mode with the span of their converged y removed (each design's own), so that this
    Newton cannot converge to their Hopf points again: where the two bogie modes are
    nearly equal, both starts e_mode otherwise slid to the same one, the later crossing
    on the ``dtu-car`` (108 of 2000 designs within +-10 %), and no start predicted the earlier.

    Returns speeds [m/s], omegas [rad/s], coefficients y (B, k) and a mask of the
    designs where it converged (a start for the full Newton, nothing more).
    """
    from railstab.linear.hopf_kernel import projected_newton_designs

    batch, k = pr["mass"].shape[:2]
    y = np.zeros((batch, k), dtype=complex)
    y[:, mode] = 1.0
    normal = _deflated(y, [(p[2], p[3]) for p in away])
    point = np.empty((batch, 2))
    point[:, 0], point[:, 1] = speed0, omega0
    # each design until its own step is 1e-3 of the tolerance (the start then is as good as its
    # projection allows), compiled: 2000 designs took 8-12 iterations of the batch in array operations
    matrices = np.ascontiguousarray(np.stack([pr[key] for key in ("mass", "creep", "suspension", "gyro", "stiffness")],
                                             axis=1), dtype=complex)
    maxwell = np.ascontiguousarray(np.concatenate([pr["force"], pr["row"], pr["rate"][:, :, None]], axis=2),
                                   dtype=complex)
    steps = projected_newton_designs(matrices, maxwell, y, point, normal, iterations, 1e-3 * PREDICTOR_TOLERANCE)
    speed, omega = point[:, 0], point[:, 1]
    ok = np.isfinite(speed) & (speed > 0) & (omega > 0) & (steps <= PREDICTOR_TOLERANCE * speed)
    return speed, omega, y, ok


def _deflated(start: np.ndarray, away: list) -> np.ndarray:
    """Normalisation vectors c (B, k) with c^H ``start`` = 1 and c orthogonal to the span of ``away``.

    ``away``: (y (B, k), mask (B,)) pairs, the vectors each design's c must be orthogonal to
    where its mask is set (modified Gram-Schmidt, one vector at a time).  Where ``start``
    itself lies (nearly) in that span, c is ``start`` (the Newton then is not deflated).
    """
    basis = []
    for y, mask in away:
        v = np.where(mask[:, None], y, 0.0)
        for u in basis:
            v = v - np.einsum("bi,bi->b", u.conj(), v)[:, None] * u
        size = np.sqrt(np.einsum("bi,bi->b", v.conj(), v).real)
        basis.append(v / np.where(size > 0, size, 1.0)[:, None])
    normal = np.array(start, dtype=complex)
    for u in basis:
        normal = normal - np.einsum("bi,bi->b", u.conj(), normal)[:, None] * u
    # c^H start = |start|^2 - |its part in the span|^2: kept where 1e-6 of |start|^2 remains
    fits = np.einsum("bi,bi->b", normal.conj(), start).real > 1e-6 * np.einsum("bi,bi->b", start.conj(), start).real
    normal = np.where(fits[:, None], normal, start)
    return normal / np.einsum("bi,bi->b", normal.conj(), start).conj()[:, None]


def _stable_below(d: Designs, speeds: np.ndarray) -> np.ndarray:
    """True where ``speeds`` is finite and every eigenvalue just below it has a negative real part."""
    return _rightmost_below(d, speeds)[0]


def _rightmost_below(d: Designs, speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`_stable_below`, the eigenvalue of largest real part just below each speed)."""
    ok = np.isfinite(speeds)
    below = np.where(ok, speeds * (1 - CHECK_BELOW), 1.0)
    values = np.linalg.eigvals(design_state_matrices(d, below))
    rightmost = values[np.arange(len(values)), np.argmax(values.real, axis=1)]
    return ok & (rightmost.real < 0), rightmost


def _eigenvectors(d: Designs, speeds: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The eigenvectors of A(V) of each design for its eigenvalue ``values`` (B,), by inverse iteration.

    Two steps with the shift moved off the eigenvalue by 1e-8 of its size (so that the
    factorisation is not singular): the eigenvector's component grows 1e8 times faster than
    any other's.
    """
    a = design_state_matrices(d, speeds).astype(complex)
    size = a.shape[1]
    shift = values * (1 + 1e-8) + 1e-8 * np.abs(values)
    a[:, np.arange(size), np.arange(size)] -= shift[:, None]
    x = np.ones((len(values), size, 1), dtype=complex)
    for _ in range(2):
        x = np.linalg.solve(a, x)
        x /= np.linalg.norm(x, axis=1, keepdims=True)
    return x[:, :, 0]


def _own_start_newton(d: Designs, speed0: float, speed_min: float, speed_max: float):
    """Newton from each design's own two least-damped oscillatory modes at ``speed0``."""
    batch, n = d.mass.shape
    values, vectors = np.linalg.eig(design_state_matrices(d, np.full(batch, speed0)))
    score = np.where(values.imag > 0, values.real, -np.inf)
    order = np.argsort(-score, axis=1)
    speeds, omegas = np.full(batch, np.inf), np.full(batch, np.nan)
    rows = np.arange(batch)
    for rank in range(2):
        k = order[:, rank]
        found, omega, converged = hopf_newton(d, speed0, values[rows, k].imag, vectors[rows, :n, k])
        better = converged & (found >= speed_min) & (found <= speed_max) & (found < speeds)
        speeds[better], omegas[better] = found[better], omega[better]
    return np.where(np.isfinite(speeds), speeds, np.nan), omegas


#: Newton steps on each eigenpair at the certificate's speed: the crossing mode starts from its
#: Hopf point moved along its branch to first order (a relative change CHECK_BELOW away, so the
#: start's error is ~CHECK_BELOW^2 already, as after one Newton step from the Hopf point: on the
#: ``dtu-car``, 2000 designs within +-3 % and +-10 %, both proved the same designs; the
#: residual is computed all the same), the other candidates at their projected Hopf points (in
#: the span of the base's modes; 600 designs within +-3 %: 2 steps proved as many as 3, 1 step
#: 1 % fewer).
CERTIFICATE_STEPS_CROSSING = 0
CERTIFICATE_STEPS_OTHERS = 2
#: ... and this many more for the other candidates whose residual |D(lambda) q| is still above
#: CERTIFICATE_SLOW |lambda|^2 max(M) |q| (a start between the two nearly equal bogie modes; on the
#: ``dtu-car``, 2000 designs within +-10 %, cells of 7 %: 2 steps for all proved 1587 of them, 4
#: for all 1695, 6 for all 1745, 2 and 4 more where the residual is large 1781).
CERTIFICATE_SLOW = 1e-8
CERTIFICATE_STEPS_SLOW = 4
#: ``certificate="auto"``: the certificate is tried on this many designs first, and on the
#: others only if at least this fraction of them passed (measured on the ``dtu-car``: 2000
#: designs varied +-3 % passed 95 % and ran 1.2-1.3x faster with it; varied +-10 % passed
#: 19 %, and trying it on all made the batch 0.6x as fast).
CERTIFICATE_PILOT = 64
CERTIFICATE_PASS_RATE = 0.8
#: The designs the base's certificate does not prove are grouped in cells of about this width
#: (relative to the base's values; wider where the batch is sparse) and each cell of at least
#: CLUSTER_MIN of them gets a certificate in the basis of one of its designs (a basis costs one
#: eigen solution with vectors and the certificate's products, a few eigenvalue checks).
#: Measured on the ``dtu-car``, 2000 designs within +-10 % (serial CPU time, best of 3; before
#: the unproven designs were also tried on their other candidate): width
#: 0.05: 1837 proven (47 bases), 319 ms; 0.07: 1840 (26), 288 ms; 0.1: 1839 (8), 270 ms; 0.14 (one
#: cell): 934, 448 ms; without the certificate 509 ms.  CLUSTER_MIN 8 or 32 changed nothing there.
CLUSTER_WIDTH = 0.1
CLUSTER_MIN = 16


def critical_speed_batch_vehicle(batch: VehicleBatch, values: np.ndarray, speed_min: float = 1.0,
                                 speed_max: float = 150.0, certificate="auto") -> tuple:
    """Exact critical speeds [m/s] and hunting frequencies [Hz] of a batch of vehicle designs.

    Parameters
    ----------
    batch : VehicleBatch
    values : ndarray (B, P)
        The parameters of each design.
    speed_min, speed_max : float
        The range searched by the one-by-one path [m/s].
    certificate : {"auto", True, False}
        Try first the certified path (:func:`_certify_batch`: one Hopf Newton per design
        on its candidate mode predicted to cross first, its stability just below proven by
        :class:`railstab.linear.stability_certificate.StabilityCertificate` in the base's
        eigenvector basis, or in that of a design of its cell); designs it does not prove,
        and every design with ``False``, take the checked path (Newton from every
        candidate, the eigenvalues just below the speed, then one by one).  ``"auto"``
        tries the base's certificate on the first :data:`CERTIFICATE_PILOT` designs and
        on the others only if :data:`CERTIFICATE_PASS_RATE` of them passed, and the
        cells only if the largest one passed that fraction.  Every path returns the same
        (exact) speeds.

    Returns
    -------
    speeds, frequencies : ndarray (B,)
        NaN where a design has no critical speed in the range.
    counts : dict
        ``{"certified": designs solved by the batched Newton and proven stable just below by
        a certificate, "bases": those checked by their own eigen solution as a cell's
        basis, "newton": all solved by the batched Newton (certified, bases or checked by
        their eigenvalues), "one_by_one": the others}``.
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    d = batch.designs(values)
    a0, lam, right, candidates, start = _base_start(batch, values, speed_min, speed_max)
    speeds = np.full(len(values), np.nan)
    frequencies = np.full(len(values), np.nan)
    certified = np.zeros(len(values), dtype=bool)
    bases = np.zeros(len(values), dtype=bool)
    known = None
    if certificate and len(candidates):
        from railstab.linear.stability_certificate import StabilityCertificate

        proof = StabilityCertificate(batch.layout_basis(), a0, len(candidates), eigen=(lam, right),
                                     modes=candidates)
        if proof.available:
            certified, bases, crossings = _certify_batch(batch, values, d, start, proof, certificate == "auto",
                                                         speed_min, speed_max)
            known = (crossings.first, crossings.found, crossings.omega, crossings.converged & crossings.computed,
                     crossings.computed & ~crossings.converged)
            proven = certified | bases
            speeds[proven] = crossings.found[proven]
            frequencies[proven] = crossings.omega[proven] / (2 * np.pi)
    rest = np.flatnonzero(~(certified | bases))
    newton = int(certified.sum() + bases.sum())
    if rest.size:
        found, frequency, counts = _checked_path(batch, values[rest], d.take(rest), start.take(rest),
                                                 speed_min, speed_max,
                                                 None if known is None else tuple(a[rest] for a in known))
        speeds[rest], frequencies[rest] = found, frequency
        newton += counts["newton"]
    return speeds, frequencies, {"certified": int(certified.sum()), "bases": int(bases.sum()), "newton": newton,
                                 "one_by_one": len(values) - newton}


def _base_start(batch: VehicleBatch, values: np.ndarray, speed_min: float, speed_max: float) -> tuple:
    """The base design's crossing and every design's predicted starts.

    Every lightly damped mode at the base crossing may be the one that crosses first in a
    design (a vehicle's two bogies hunt at almost the same speed): each is predicted at its
    Hopf point in the span of those modes (the displacements q = v[:n] of the right
    eigenvectors; the left null vectors of D are M^-1 times the velocity part of A's left
    ones), each mode's prediction kept away from those of the modes before it.

    Returns the base's A(V0) at its critical speed V0, its eigenvalues and right
    eigenvectors, the candidate modes (indices into them) and the :class:`_Start` of ``values``.
    """
    from scipy.linalg import eig

    from railstab.linear.stability import critical_speed

    base = critical_speed(batch.model, method="newton", speed_min=speed_min, speed_max=speed_max, points=40)
    a0 = batch.model.state_matrix(base.speed)
    lam, left, right = eig(a0, left=True, right=True)
    n = batch.model.matrices.mass.shape[0]
    light = np.flatnonzero((lam.imag > 0) & (-lam.real <= CANDIDATE_DAMPING * np.abs(lam)))
    candidates = light[np.argsort(-lam.real[light])][:CANDIDATES]
    basis = right[:n, candidates]
    projected = projected_designs(batch, values, basis,
                                  left[n:2 * n, candidates] / np.diag(batch.model.matrices.mass)[:, None])
    predictions = []
    for mode, k in enumerate(candidates):
        predictions.append(projected_hopf_newton(projected, base.speed, lam[k].imag, mode, away=predictions))
    return a0, lam, right, candidates, _Start(base.speed, lam[candidates], basis, predictions)


class _Start(NamedTuple):
    """The base's crossing speed, its candidate eigenvalues (k,) and displacements (n, k), and per
    candidate the projected prediction (V0, omega0, y, converged) of every design."""

    speed: float
    values: np.ndarray
    basis: np.ndarray
    predictions: list

    def take(self, index) -> _Start:
        return self._replace(predictions=[tuple(a[index] for a in p) for p in self.predictions])


class _Crossings(NamedTuple):
    """Per design (arrays over the batch): what :func:`_crossing_eigenpairs` found, and where it ran."""

    first: np.ndarray
    found: np.ndarray
    omega: np.ndarray
    converged: np.ndarray
    below: np.ndarray
    values: np.ndarray
    shapes: np.ndarray
    residuals: np.ndarray
    ok: np.ndarray
    computed: np.ndarray

    @classmethod
    def empty(cls, count: int, k: int, n: int) -> _Crossings:
        return cls(np.zeros(count, dtype=int), np.full(count, np.nan), np.full(count, np.nan),
                   np.zeros(count, dtype=bool), np.full(count, np.nan), np.zeros((count, k), dtype=complex),
                   np.zeros((count, k, n), dtype=complex), np.zeros((count, k, n), dtype=complex),
                   np.zeros(count, dtype=bool), np.zeros(count, dtype=bool))

    def solve(self, d: Designs, start: _Start, index: np.ndarray, speed_min: float, speed_max: float,
              first=None) -> None:
        """:func:`_crossing_eigenpairs` of the designs at ``index``, stored in place."""
        first, found, omega, converged, below, (values, shapes, residuals), ok = _crossing_eigenpairs(
            d.take(index), start.take(index), speed_min, speed_max, first)
        for array, value in zip(self, (first, found, omega, converged, below, values, shapes, residuals, ok, True)):
            array[index] = value

    def check(self, index: np.ndarray) -> tuple:
        """The arguments of :meth:`StabilityCertificate.certify` after ``delta``: speeds and eigenpairs."""
        return self.below[index], self.values[index], self.shapes[index], self.residuals[index]


def _certify_batch(batch: VehicleBatch, values: np.ndarray, d: Designs, start: _Start, proof, auto: bool,
                   speed_min: float, speed_max: float) -> tuple:
    """The certified path of a batch: Hopf points, their eigenpairs just below, and the certificates.

    Each design is solved once on its candidate predicted to cross first
    (:func:`_crossing_eigenpairs`) and tried against ``proof``, the certificate in the
    base design's eigenvector basis.  The designs it does not prove are grouped in
    cells of the parameter space (:func:`_cells`); in each cell of at least
    :data:`CLUSTER_MIN` of them one design's own eigen solution just below its speed
    checks that design and serves as the basis of a certificate for the others
    (:func:`_cell_certificate`).  With ``auto`` the base is tried on a pilot of
    :data:`CERTIFICATE_PILOT` designs first and on the others only if
    :data:`CERTIFICATE_PASS_RATE` of them passed; the cells only if the largest one's
    certificate passed that fraction (a certificate that fails costs its work and then
    the eigenvalue check).

    Returns (certified, bases, crossings): masks of the designs proven by a certificate
    and of those checked by their own eigen solution as a cell's basis (both stable just
    below their exact Hopf points), and the :class:`_Crossings` of the batch for the
    checked path to reuse.
    """
    count, n = d.mass.shape
    crossings = _Crossings.empty(count, len(start.predictions), n)
    delta = values - batch.base_values[None, :]
    certified = np.zeros(count, dtype=bool)
    bases = np.zeros(count, dtype=bool)
    split = min(count, CERTIFICATE_PILOT) if auto else count
    for index in (slice(0, split), slice(split, count)):  # slices: the designs' arrays are views, not copies
        if index.stop > index.start and (index.start == 0 or certified[:split].mean() >= CERTIFICATE_PASS_RATE):
            crossings.solve(d, start, index, speed_min, speed_max)
            certified[index] = crossings.ok[index] & proof.certify(d.take(index), delta[index],
                                                                    *crossings.check(index))
    todo = np.flatnonzero(~certified)
    cells = [todo[g] for g in _cells(_relative(batch, values[todo]), CLUSTER_WIDTH, 2 * CLUSTER_MIN)]
    groups = [g for g in cells if len(g) >= CLUSTER_MIN]
    proofs = []
    for number, members in enumerate(groups):
        if number <= 1:  # the largest cell alone (with "auto" its outcome decides), then all the others at once
            need = np.concatenate(cells[:1] if number == 0 else cells[1:])
            need = need[~crossings.computed[need]]
            if need.size:
                crossings.solve(d, start, need, speed_min, speed_max)
        proven, base, stable, cell_proof = _cell_certificate(batch, values, d, crossings, members,
                                                             len(start.predictions))
        certified[members] = proven
        if stable:
            certified[base], bases[base] = False, True
        if cell_proof is not None:
            proofs.append((values[base], cell_proof))  # the changes it takes are counted from its basis design
        if auto and number == 0 and proven.mean() < CERTIFICATE_PASS_RATE:
            return certified, bases, crossings
    # the designs of the cells too small for a basis of their own: the basis of the nearest design that has one
    rest = np.concatenate([g for g in cells if len(g) < CLUSTER_MIN] or [np.zeros(0, dtype=int)])
    if rest.size and proofs:
        need = rest[~crossings.computed[rest]]
        if need.size:
            crossings.solve(d, start, need, speed_min, speed_max)
        rest = rest[crossings.ok[rest]]
        _certify_nearest(batch, values, d, crossings, rest, proofs, certified)
    # a design still not proven whose other candidate crosses earlier (the prediction chose the
    # later of the two bogie modes, and the certificate cannot prove an unstable mode stable):
    # its other candidates' Hopf points, each certified in the nearest basis where it is lower
    proofs.append((batch.base_values, proof))
    left = np.flatnonzero(~certified & ~bases & crossings.ok)
    if auto and (certified | bases).mean() < CERTIFICATE_PASS_RATE:  # the certificates did not pay: no more
        left = left[:0]
    k = len(start.predictions)
    for other in range(1, k):
        if not left.size:
            break
        again = _Crossings.empty(len(left), k, n)
        local = np.arange(len(left))
        again.solve(d.take(left), start.take(left), local, speed_min, speed_max,
                    (crossings.first[left] + other) % k)
        earlier = again.ok & (again.found < crossings.found[left])
        for array, value in zip(crossings, again):
            array[left[earlier]] = value[earlier]
        proven = np.zeros(count, dtype=bool)
        _certify_nearest(batch, values, d, crossings, left[earlier], proofs, proven)
        certified |= proven
        left = left[~proven[left]]
    return certified, bases, crossings


def _certify_nearest(batch: VehicleBatch, values: np.ndarray, d: Designs, crossings: _Crossings, index: np.ndarray,
                     proofs: list, certified: np.ndarray) -> None:
    """Certify the designs ``index`` each in the nearest of ``proofs`` ((values of its basis design,
    certificate) pairs), in place in ``certified``."""
    if not index.size or not proofs:
        return
    centres = _relative(batch, np.array([v for v, _ in proofs]))
    relative = _relative(batch, values[index])
    nearest = np.argmin(np.sum((relative[:, None, :] - centres[None, :, :]) ** 2, axis=2), axis=1)
    for j, (centre, cell_proof) in enumerate(proofs):
        chosen = index[nearest == j]
        if chosen.size:
            certified[chosen] = cell_proof.certify(d.take(chosen), values[chosen] - centre[None, :],
                                                   *crossings.check(chosen))


def _relative(batch: VehicleBatch, values: np.ndarray) -> np.ndarray:
    """The parameter changes of each design relative to the base's values (B, P) (absolute where a base value is 0)."""
    scale = np.where(batch.base_values != 0.0, np.abs(batch.base_values), 1.0)
    return (values - batch.base_values[None, :]) / scale[None, :]


def _cells(relative: np.ndarray, width: float, fill: int) -> list:
    """The designs (indices into ``relative``, (B, P)) grouped in a grid over their bounding box, the
    largest group first.

    Each side is divided into round(range / ``width``) (at least one) equal cells, and the
    most divided side one fewer while the grid would hold fewer than ``fill`` designs a
    cell on average (a sparse batch gets wider cells rather than cells too small for a basis).
    """
    if not len(relative):
        return []
    low, high = relative.min(axis=0), relative.max(axis=0)
    divisions = np.maximum(1, np.round((high - low) / width)).astype(int)
    while len(relative) < fill * np.prod(divisions.astype(float)) and divisions.max() > 1:
        divisions[np.argmax(divisions)] -= 1
    span = np.where(high > low, high - low, 1.0)
    index = np.minimum(((relative - low) / span * divisions).astype(int), divisions - 1)
    _, label, sizes = np.unique(index, axis=0, return_inverse=True, return_counts=True)
    order = np.argsort(label.ravel(), kind="stable")
    groups = np.split(order, np.cumsum(sizes)[:-1])
    return sorted(groups, key=len, reverse=True)


def _cell_certificate(batch: VehicleBatch, values: np.ndarray, d: Designs, crossings: _Crossings,
                      members: np.ndarray, count: int) -> tuple:
    """A certificate for the designs ``members`` in the eigenvector basis of one of them.

    The member nearest to the cell's mean whose eigenpairs converged is the basis: its
    state matrix just below its Hopf point is solved once (eigenvalues and right
    eigenvectors), which checks that design itself (every eigenvalue in Re < 0: the check
    of :func:`_stable_below`, on the same matrix), and the certificate
    (:class:`~railstab.linear.stability_certificate.StabilityCertificate`, its ``count``
    candidate columns those nearest to the design's own refined eigenvalues) then tries
    the other members.  Returns (the members proven: certified, or the basis checked by
    its eigenvalues; the basis design's index into the batch, -1 if none; whether its
    eigenvalues showed it stable; the certificate, None if there is none).
    """
    from scipy.linalg import eig

    from railstab.linear.stability_certificate import StabilityCertificate

    proven = np.zeros(len(members), dtype=bool)
    usable = np.flatnonzero(crossings.ok[members])
    if not usable.size:
        return proven, -1, False, None
    relative = _relative(batch, values[members[usable]])
    pick = usable[np.argmin(np.sum((relative - relative.mean(axis=0)) ** 2, axis=1))]
    base = members[pick]
    a = design_state_matrices(d.take([base]), crossings.below[[base]])[0]
    lam, right = eig(a)
    if not np.all(np.isfinite(lam)):
        return proven, -1, False, None
    proven[pick] = bool(np.max(lam.real) < 0)
    modes = [int(np.argmin(np.abs(lam - crossings.values[base, j]))) for j in range(count)]
    proof = None
    if len(set(modes)) == count:
        proof = StabilityCertificate(batch.layout_basis(values[base]), a, count, eigen=(lam, right), modes=modes)
        others = usable[usable != pick]
        index = members[others]
        if index.size:
            proven[others] = proof.certify(d.take(index), values[index] - values[base][None, :],
                                           *crossings.check(index))
    return proven, base, bool(proven[pick]), proof


def _crossing_eigenpairs(d: Designs, start: _Start, speed_min: float, speed_max: float, first=None) -> tuple:
    """The Hopf point of each design's candidate predicted to cross first (or ``first`` (B,), the
    candidate to take), and every candidate's eigenpair just below it (what
    :meth:`StabilityCertificate.certify` takes).

    Returns the candidate tried per design, its speeds [m/s], omegas [rad/s], a mask of the
    designs where its Hopf Newton converged from the prediction, the speeds just below,
    (values, shapes, residuals) and a mask of the designs where all converged.
    """
    batch = len(d.mass)
    k = len(start.predictions)
    predicted = np.array([np.where(p[3], p[0], np.inf) for p in start.predictions])  # (k, B)
    if first is None:
        first = np.argmin(predicted, axis=0)
    rows = np.arange(batch)
    chosen = [np.stack([p[i] for p in start.predictions])[first, rows] for i in range(3)]
    usable = np.isfinite(predicted[first, rows])
    speed0 = np.where(usable, chosen[0], start.speed)
    q0 = np.einsum("bk,nk->bn", chosen[2], start.basis)
    found, omega, q, converged, x1 = hopf_newton_shapes(d, speed0, chosen[1], q0, tangent=True)
    converged &= usable
    ok = converged & (found >= speed_min) & (found <= speed_max)
    below = np.where(ok, found * (1 - CHECK_BELOW), start.speed)
    n = d.mass.shape[1]
    # the crossing eigenpair just below, to first order along its branch from the Hopf point
    # (x1 of the Hopf Newton's last step: no further solve)
    change = np.where(ok, below - found, 0.0)[:, None]
    crossing_value = 1j * omega - 1j * change[:, 0] * x1[:, n]
    crossing_shape = q - change * x1[:, :n]
    values = np.empty((batch, k), dtype=complex)
    shapes = np.empty((batch, k, n), dtype=complex)
    residuals = np.empty_like(shapes)
    for mode, (v0, w0, y, good) in enumerate(start.predictions):
        crossing = first == mode
        lam0 = np.where(crossing, crossing_value, np.where(good, 1j * w0, start.values[mode]))
        shape0 = np.where(crossing[:, None], crossing_shape, np.where(good[:, None], y @ start.basis.T,
                                                                      start.basis[:, mode][None, :]))
        # the others away from the crossing mode's eigenvector (they would find it again); all
        # designs in one call, their steps per design
        steps = np.where(crossing, CERTIFICATE_STEPS_CROSSING, CERTIFICATE_STEPS_OTHERS)
        away = np.where(crossing[:, None], 0.0, q)
        lam, shape, residual, finite = eigen_newton(d, below, lam0, shape0, steps, away)
        # a start between two nearly equal modes converges slowly: more steps where needed
        scale = np.abs(lam) ** 2 * np.max(d.mass, axis=1) * np.max(np.abs(shape), axis=1)
        slow = np.flatnonzero(~crossing & finite & (np.max(np.abs(residual), axis=1) > CERTIFICATE_SLOW * scale))
        if slow.size:
            lam[slow], shape[slow], residual[slow], finite[slow] = eigen_newton(
                d.take(slow), below[slow], lam[slow], shape[slow], CERTIFICATE_STEPS_SLOW, away[slow])
        values[:, mode], shapes[:, mode], residuals[:, mode] = lam, shape, residual
        ok &= finite
    return first, found, omega, converged, below, (values, shapes, residuals), ok


def _checked_path(batch: VehicleBatch, values: np.ndarray, d: Designs, start: _Start, speed_min: float,
                  speed_max: float, known=None) -> tuple:
    """Newton from every candidate, each design checked by its eigenvalues just below, then one by one.

    ``known`` = (candidate, speeds, omegas, converged, failed) per design from the certified
    path: the Hopf points it found from the same starts are taken instead of solved again,
    and where its Newton failed from the same (predicted) start the base's own start is
    tried at once.
    """
    from railstab.linear.stability import NoCriticalSpeed, critical_speed

    n = d.mass.shape[1]
    basis = start.basis
    speeds = np.full(values.shape[0], np.inf)
    omegas = np.full(values.shape[0], np.nan)
    for mode, (v0, w0, y, predicted) in enumerate(start.predictions):
        lam_k = start.values[mode]
        start_q = np.where(predicted[:, None], y @ basis.T, basis[:, mode][None, :])
        found, omega = np.full(len(values), np.nan), np.full(len(values), np.nan)
        converged = np.zeros(len(values), dtype=bool)
        have = np.zeros(len(values), dtype=bool) if known is None else (known[0] == mode) & known[3]
        failed = np.zeros(len(values), dtype=bool) if known is None else (known[0] == mode) & known[4] & predicted
        if np.any(have):
            found[have], omega[have], converged[have] = known[1][have], known[2][have], True
        todo = np.flatnonzero(~have & ~failed)
        if todo.size:
            found[todo], omega[todo], converged[todo] = hopf_newton(
                d.take(todo), np.where(predicted, v0, start.speed)[todo], np.where(predicted, w0, lam_k.imag)[todo],
                start_q[todo])
        again = np.flatnonzero(predicted & ~converged)  # the prediction misled: the base's own start
        if again.size:
            found[again], omega[again], converged[again] = hopf_newton(d.take(again), start.speed, lam_k.imag,
                                                                       basis[:, mode])
        better = converged & (found >= speed_min) & (found <= speed_max) & (found < speeds)
        speeds[better], omegas[better] = found[better], omega[better]
    ok, rightmost = _rightmost_below(d, speeds)
    # a design that failed the check on an oscillatory eigenvalue unstable just below the speed
    # found loses stability earlier on that mode (both starts reached the later of two nearly
    # equal bogie modes): Newton from that eigenvalue and its eigenvector, checked again
    retry = np.flatnonzero(~ok & np.isfinite(speeds) & (rightmost.imag > 0))
    if retry.size:
        sub = d.take(retry)
        below = speeds[retry] * (1 - CHECK_BELOW)
        try:
            shape0 = _eigenvectors(sub, below, rightmost[retry])[:, :n]
        except np.linalg.LinAlgError:
            shape0 = None
        if shape0 is not None:
            found, omega, converged = hopf_newton(sub, below, rightmost[retry].imag, shape0)
            good = converged & (found >= speed_min) & (found < speeds[retry])
            good[good] = _stable_below(sub.take(np.flatnonzero(good)), found[good])
            speeds[retry[good]], omegas[retry[good]] = found[good], omega[good]
            ok[retry[good]] = True
    retry = np.flatnonzero(~ok)
    if retry.size:  # a start of each design's own: its modes at the base design's critical speed
        sub = d.take(retry)
        found, omega = _own_start_newton(sub, start.speed, speed_min, speed_max)
        better = _stable_below(sub, found)
        speeds[retry[better]], omegas[retry[better]] = found[better], omega[better]
        ok[retry[better]] = True
    frequencies = omegas / (2 * np.pi)
    speeds[~ok] = np.nan
    for i in np.flatnonzero(~ok):
        try:
            result = critical_speed(batch.design_model(values[i]), method="newton", speed_min=speed_min,
                                    speed_max=speed_max, points=40)
            speeds[i], frequencies[i] = result.speed, result.frequency
        except NoCriticalSpeed:
            speeds[i] = frequencies[i] = np.nan
    return speeds, frequencies, {"newton": int(ok.sum()), "one_by_one": int((~ok).sum())}
