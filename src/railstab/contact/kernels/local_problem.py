"""The local contact problem: stationary points of W = ½|Γ_A(ζ) - Γ_B(θ)|².

Notes
-----
With g = Γ_A - Γ_B and the convective coordinates x = (ζ1, ζ2, θ1, θ2), the
stationarity conditions and the Hessian are (the local contact problem of
Gay Neto, Pimenta & Wriggers [1], written here for rigid surfaces):

    r = [g·Γ_A,1, g·Γ_A,2, -g·Γ_B,1, -g·Γ_B,2] = 0
    H = Jᵀ J + blockdiag(g·Γ_A,αβ, -g·Γ_B,αβ),  J = [Γ_A,1 Γ_A,2 -Γ_B,1 -Γ_B,2].

The iteration works in scaled coordinates y_i = |t_i| x_i (lengths).  Each step is
a Newton step on the eigenbasis of the scaled Hessian whose curvature is
modified where it has the wrong sign for the wanted stationary point (GIRAFFE's
"Hessian modification"): a separated contact is a minimum of W (no negative
eigenvalue), a penetrated contact a saddle with (n_free - 2) negative eigenvalues
(the relative "rolling" directions, on which g stays fixed to first order and
H reduces to the curvature terms, negative when penetrated).  Where the
curvature is wrong and the gradient vanishes - a point on the intersection curve,
W = 0 - the step moves along the eigenvector that deepens the signed gap, the
search for the penetrated point of [1].  Steps are limited to a trust radius.
From a warm start the curvature already has the right signs and the iteration is
Newton's method, quadratically convergent.

References
----------
[1] A. Gay Neto, P. M. Pimenta, P. Wriggers, "A master-surface to master-surface
    formulation for beam to beam contact. Part I: frictionless interaction",
    Comput. Methods Appl. Mech. Engrg. (2016).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L
from railstab.contact.kernels.bodies import Solver, at_rest, make_workspace, solver_settings  # noqa: F401 (re-exported)
from railstab.contact.kernels.geometry import surface_world, unit_normal
from railstab.contact.kernels.linalg import jacobi_eigh, solve_inplace, symmetric_solve_inertia

_EIG_FLOOR = 1e-9      # smallest |curvature| used in a modified step (scaled units)
_OPPOSED = -0.5        # normals of a contact pair must satisfy nA·nB < this
_TOUCH = 1e-10         # |g| below _TOUCH x size: the surfaces touch or intersect
_ALIGNED = 1e-7        # |nA + nB| below this: normals opposed (a touching point)
_PUSH = 0.05           # step off the intersection curve, fraction of the trust radius

MODE_AUTO = 0          #: separated or penetrated from the sign of the gap at each iterate
MODE_SEPARATED = 1     #: minimise W (stops on the intersection curve)
MODE_PENETRATED = 2    #: seek the penetrated saddle


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _rowdot(rows, i, v):
    return rows[i, 0] * v[0] + rows[i, 1] * v[1] + rows[i, 2] * v[2]


@njit(cache=True)
def _rowrow(ra, i, rb, j):
    return ra[i, 0] * rb[j, 0] + ra[i, 1] * rb[j, 1] + ra[i, 2] * rb[j, 2]


@njit(cache=True)
def pair_derivatives(ra, rb, g, r, h):
    """Gap vector g, gradient r and Hessian h of W from the world rows of A and B."""
    for i in range(3):
        g[i] = ra[0, i] - rb[0, i]
    r[0] = _rowdot(ra, 1, g)
    r[1] = _rowdot(ra, 2, g)
    r[2] = -_rowdot(rb, 1, g)
    r[3] = -_rowdot(rb, 2, g)
    h[0, 0] = _rowrow(ra, 1, ra, 1) + _rowdot(ra, 3, g)
    h[0, 1] = _rowrow(ra, 1, ra, 2) + _rowdot(ra, 4, g)
    h[1, 1] = _rowrow(ra, 2, ra, 2) + _rowdot(ra, 5, g)
    h[2, 2] = _rowrow(rb, 1, rb, 1) - _rowdot(rb, 3, g)
    h[2, 3] = _rowrow(rb, 1, rb, 2) - _rowdot(rb, 4, g)
    h[3, 3] = _rowrow(rb, 2, rb, 2) - _rowdot(rb, 5, g)
    h[0, 2] = -_rowrow(ra, 1, rb, 1)
    h[0, 3] = -_rowrow(ra, 1, rb, 2)
    h[1, 2] = -_rowrow(ra, 2, rb, 1)
    h[1, 3] = -_rowrow(ra, 2, rb, 2)
    for i in range(4):
        for j in range(i):
            h[i, j] = h[j, i]


@njit(cache=True)
def contact_normal(na, nb, m, frozen):
    """Contact normal m (from B towards A).

    m = (nB - nA)/|nB - nA| (symmetric in A and B); when a surface is
    degenerated into curves (a frozen coordinate) its surface normal is not the
    contact normal, and m is the other surface's normal (nB, or -nA).
    """
    a_curve = frozen[0] or frozen[1]
    b_curve = frozen[2] or frozen[3]
    for i in range(3):
        if a_curve and not b_curve:
            m[i] = nb[i]
        elif b_curve and not a_curve:
            m[i] = -na[i]
        else:
            m[i] = nb[i] - na[i]
    norm = math.sqrt(_dot(m, m))
    if norm > 0.0:
        for i in range(3):
            m[i] /= norm
    return norm


@njit(cache=True)
def _tangent_scale(ra, rb, d):
    d[0] = math.sqrt(_rowrow(ra, 1, ra, 1))
    d[1] = math.sqrt(_rowrow(ra, 2, ra, 2))
    d[2] = math.sqrt(_rowrow(rb, 1, rb, 1))
    d[3] = math.sqrt(_rowrow(rb, 2, rb, 2))
    for i in range(4):
        if not d[i] > 1e-300:
            d[i] = 1.0


@njit(cache=True)
def _scaled_system(r, h, d, frozen, rs, hs):
    """Scaled gradient/Hessian (y_i = d_i x_i); frozen coordinates decoupled."""
    res = 0.0
    for i in range(4):
        rs[i] = 0.0 if frozen[i] else r[i] / d[i]
        res = max(res, abs(rs[i]))
        for j in range(4):
            if frozen[i] or frozen[j]:
                hs[i, j] = 1.0 if i == j else 0.0
            else:
                hs[i, j] = h[i, j] / (d[i] * d[j])
    return res


@njit(cache=True)
def _gap_rate(ra, rb, m, d, v, i):
    """d(signed gap)/dy along eigenvector column i of v (first order in the step)."""
    s = 0.0
    for k in range(3):
        dg = (ra[1, k] * v[0, i] / d[0] + ra[2, k] * v[1, i] / d[1]
              - rb[1, k] * v[2, i] / d[2] - rb[2, k] * v[3, i] / d[3])
        s += dg * m[k]
    return s


@njit(cache=True)
def _modified_step(eigen, frame, frozen, target, push):
    """Step y (scaled) on the eigenbasis of the scaled Hessian.

    ``eigen``: (eigenvalues w ascending, eigenvectors v as columns, scaled gradient rs,
    step y out); ``frame``: (world rows of A and B, contact normal m, tangent scales d).

    Directions 0..target-1 must carry negative curvature, the others positive;
    where the curvature is wrong its magnitude is used (Hessian modification);
    on a direction that should carry negative curvature but does not, the step
    goes towards a smaller signed gap, by at most ``push`` (by ``push`` when the
    gradient vanishes, as on the intersection curve W = 0).
    """
    w, v, rs, y = eigen
    ra, rb, m, d = frame
    for k in range(4):
        y[k] = 0.0
    for i in range(4):
        ri = v[0, i] * rs[0] + v[1, i] * rs[1] + v[2, i] * rs[2] + v[3, i] * rs[3]
        lam = w[i]
        if i < target and lam >= -_EIG_FLOOR:
            # wrong curvature for the saddle: Newton-sized step towards a smaller gap
            rate = _gap_rate(ra, rb, m, d, v, i)
            alpha = 0.0
            if abs(rate) > 1e-6:
                size = min(abs(ri) / max(abs(lam), _EIG_FLOOR), push)
                if size < 1e-3 * push:
                    size = push
                alpha = -size if rate > 0.0 else size
        elif i < target:
            alpha = -ri / lam  # Newton along a negative-curvature direction
        else:
            alpha = -ri / max(abs(lam), _EIG_FLOOR)
        for k in range(4):
            y[k] += alpha * v[k, i]
    for k in range(4):
        if frozen[k]:
            y[k] = 0.0


@njit(cache=True)
def count_free(frozen):
    n = 0
    for k in range(4):
        if not frozen[k]:
            n += 1
    return n


@njit(cache=True)
def _target_inertia(mode, gap, nfree):
    """Negative eigenvalues wanted: 0 for a minimum, n_free - 2 for the penetrated saddle."""
    if mode == MODE_PENETRATED or (mode == MODE_AUTO and gap < 0.0):
        return max(nfree - 2, 0)
    return 0


@njit(cache=True)
def newton(a, b, x, solver, mode):
    """:func:`newton_ws` with its own workspace (same arguments, same result)."""
    return newton_ws(a, b, x, solver, mode, make_workspace())


@njit(cache=True)
def newton_ws(a, b, x, solver, mode, ws):
    """Trust-region Newton iteration with Hessian modification, ``x`` updated in place.

    Parameters
    ----------
    a, b : Body
        Surfaces A and B on their bodies (:class:`~railstab.contact.kernels.bodies.Body`;
        velocities not read).
    x : ndarray (4,)
        Convective coordinates (ζ1, ζ2, θ1, θ2), start value in, iterate out.
    solver : Solver
        ``frozen`` coordinates, tolerance ``tol`` [m] on the scaled step, iteration
        limit ``max_iter``, trust radius ``trust`` [m] (largest scaled step).
    mode : int
        ``MODE_AUTO``, ``MODE_SEPARATED`` or ``MODE_PENETRATED``.
    ws : Workspace
        Scratch arrays (:func:`make_workspace`); the world rows at the last iterate
        are left in ``ws.rows[1]``, ``ws.rows[2]``.

    Returns
    -------
    int
        Iterations used, negative when not converged, 0 when the iterate left the
        parameter ranges by more than 10 trust radii (no solution in range).

    Notes
    -----
    Reach.  With ``solver.reach`` = r > 0 (not in ``MODE_SEPARATED``) the iteration
    ends, ``ws.vec4[6, 0]`` set to 1, at an iterate whose points on A and B lie within
    r of ``solver.target`` (a known solution's) where the step is a Newton step of
    length <= r and at least two iterations are left: from there the iteration is
    Newton's on a non-degenerate solution and converges to it within them (the error
    squares at each step; measured on the wheel-rail pieces, e_(k+1) ~ 160 e_k^2 per
    metre: 1e-5 m -> 2e-8 m, below the quadratic test's sqrt(tol size)).
    """
    # the records are unpacked once: reading a field of a named tuple takes a reference
    # (an atomic count update), too many inside the iteration
    sa, pos_a, rot_a, sb, pos_b, rot_b = a.surface, a.position, a.rotation, b.surface, b.position, b.rotation
    frozen, tol, max_iter, trust = solver.frozen, solver.tol, solver.max_iter, solver.trust
    reach, goal = solver.reach, solver.target
    rows, mats, vec3, vec4, c, perm = ws
    body, ra, rb = rows[0], rows[1], rows[2]
    na, nb, m, g = vec3[0], vec3[1], vec3[2], vec3[3]
    h, hs, v, work = mats[0], mats[1], mats[2], mats[3]
    r, rs, d, w, y, x_accepted = vec4[0], vec4[1], vec4[2], vec4[3], vec4[4], vec4[5]
    vec4[6, 0] = 0.0
    reaching = reach > 0.0 and mode != MODE_SEPARATED
    nfree = count_free(frozen)
    size = min(sa[L.S_SIZE], sb[L.S_SIZE])
    delta = trust
    prev_res = np.inf
    w_accepted = np.inf
    x_accepted[:] = x
    for it in range(1, max_iter + 1):
        surface_world(sa, pos_a, rot_a, x[0], x[1], body, ra, c)
        surface_world(sb, pos_b, rot_b, x[2], x[3], body, rb, c)
        unit_normal(sa, ra, na)
        unit_normal(sb, rb, nb)
        pair_derivatives(ra, rb, g, r, h)
        _tangent_scale(ra, rb, d)
        contact_normal(na, nb, m, frozen)
        if mode == MODE_SEPARATED:
            # a minimisation: W is the merit function of the trust region
            w_now = 0.5 * _dot(g, g)
            if w_now > w_accepted:
                x[:] = x_accepted
                delta = max(0.25 * delta, 1e-9 * trust)
                continue
            w_accepted = w_now
            x_accepted[:] = x
            if math.sqrt(2.0 * w_now) < size * _TOUCH:
                return it
        target = _target_inertia(mode, _dot(g, m), nfree)
        res = _scaled_system(r, h, d, frozen, rs, hs)
        # Newton when the inertia of hs is the target, else the modified step on its eigenbasis
        for i in range(4):
            y[i] = -rs[i]
            for j in range(4):
                work[i, j] = hs[i, j]
        newton_step = symmetric_solve_inertia(work, y, perm) == target
        if not newton_step:
            jacobi_eigh(hs, w, v)
            _modified_step((w, v, rs, y), (ra, rb, m, d), frozen, target, _PUSH * trust)
        ynorm = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
        if reaching and newton_step and it < max_iter - 1 and ynorm <= reach and _near(ra, rb, goal, reach):
            vec4[6, 0] = 1.0
            return it
        if mode == MODE_SEPARATED:
            if ynorm >= delta:
                delta = min(2.0 * delta, trust)
        elif res > prev_res:
            delta = max(0.25 * delta, 1e-6 * trust)
        else:
            delta = min(2.0 * delta, trust)
        prev_res = res
        if ynorm > delta:
            for k in range(4):
                y[k] *= delta / ynorm
            ynorm = delta
        for k in range(4):
            x[k] += y[k] / d[k]
        if not math.isfinite(x[0] + x[1] + x[2] + x[3]):
            return -it
        if _far_outside(sa, sb, x, frozen, d, 10.0 * trust):
            return 0
        # quadratic convergence: the error left after a Newton step is ~ |y|²/size
        if ynorm <= tol or (newton_step and ynorm * ynorm <= tol * size):
            return it
    return -max_iter


@njit(cache=True)
def _near(ra, rb, goal, reach):
    """The points ra[0] (on A) and rb[0] (on B) each within ``reach`` [m] of ``goal``'s (6,)."""
    da, db = 0.0, 0.0
    for i in range(3):
        da += (ra[0, i] - goal[i]) ** 2
        db += (rb[0, i] - goal[3 + i]) ** 2
    return da <= reach * reach and db <= reach * reach


@njit(cache=True)
def _wrap(value, lo, hi, period):
    """Map a periodic coordinate into [lo, lo + period) or around the range centre."""
    if period <= 0.0:
        return value
    if hi - lo >= period * (1.0 - 1e-12):
        base = lo
    else:
        base = 0.5 * (lo + hi) - 0.5 * period
    return base + (value - base) % period


@njit(cache=True)
def wrap_coordinates(sa, sb, x):
    """Wrap the periodic coordinates of ``x`` in place (see :func:`_wrap`)."""
    x[0] = _wrap(x[0], sa[L.S_U1MIN], sa[L.S_U1MAX], sa[L.S_PERIOD1])
    x[1] = _wrap(x[1], sa[L.S_U2MIN], sa[L.S_U2MAX], sa[L.S_PERIOD2])
    x[2] = _wrap(x[2], sb[L.S_U1MIN], sb[L.S_U1MAX], sb[L.S_PERIOD1])
    x[3] = _wrap(x[3], sb[L.S_U2MIN], sb[L.S_U2MAX], sb[L.S_PERIOD2])


@njit(cache=True)
def _far_outside(sa, sb, x, frozen, d, distance):
    """True if a free, non-periodic coordinate is beyond its range by > distance [m]."""
    for k in range(4):
        if frozen[k]:
            continue
        s = sa if k < 2 else sb
        j = L.S_U1MIN + 2 * (k % 2)
        if s[L.S_PERIOD1 + (k % 2)] > 0.0:
            continue
        excess = max(s[j] - x[k], x[k] - s[j + 1], 0.0)
        if excess * d[k] > distance:
            return True
    return False


@njit(cache=True)
def _range_flag_one(value, lo, hi, band):
    if lo <= value <= hi:
        return 0
    if lo - band <= value <= hi + band:
        return 1
    return 2


@njit(cache=True)
def range_flag(sa, sb, x, frozen, band):
    """0 all free coordinates inside their ranges, 1 some in the band, 2 some outside."""
    flag = 0
    for k in range(4):
        if frozen[k]:
            continue
        s = sa if k < 2 else sb
        j = L.S_U1MIN + 2 * (k % 2)
        flag = max(flag, _range_flag_one(x[k], s[j], s[j + 1], band))
    return flag


@njit(cache=True)
def classify(a, b, x, solver, geom):
    """:func:`classify_ws` with its own workspace."""
    return classify_ws(a, b, x, solver, geom, make_workspace())


@njit(cache=True)
def classify_ws(a, b, x, solver, geom, ws):
    """Evaluate the solution ``x``: fill ``geom`` (layout ``G_*``), return the status.

    Reads ``solver.frozen`` and ``solver.band`` (the range band).
    """
    sa, sb, frozen, band = a.surface, b.surface, solver.frozen, solver.band
    rows, mats, vec3, vec4, c, perm = ws
    body, ra, rb = rows[0], rows[1], rows[2]
    na, nb, m, g = vec3[0], vec3[1], vec3[2], vec3[3]
    h, hs, v, work = mats[0], mats[1], mats[2], mats[3]
    r, rs, d, w, y = vec4[0], vec4[1], vec4[2], vec4[3], vec4[4]
    surface_world(sa, a.position, a.rotation, x[0], x[1], body, ra, c)
    surface_world(sb, b.position, b.rotation, x[2], x[3], body, rb, c)
    unit_normal(sa, ra, na)
    unit_normal(sb, rb, nb)
    pair_derivatives(ra, rb, g, r, h)
    _tangent_scale(ra, rb, d)
    contact_normal(na, nb, m, frozen)
    res = _scaled_system(r, h, d, frozen, rs, hs)
    work[:] = hs
    y[:] = rs
    nneg = symmetric_solve_inertia(work, y, perm)
    if nneg < 0:
        jacobi_eigh(hs, w, v)
        nneg = 0
        for i in range(4):
            if w[i] < 0.0:
                nneg += 1
    nfree = count_free(frozen)
    gn = _dot(g, m)
    for i in range(3):
        geom[L.G_PA + i] = ra[0, i]
        geom[L.G_PB + i] = rb[0, i]
        geom[L.G_N + i] = m[i]
    geom[L.G_GAP] = gn
    geom[L.G_W] = 0.5 * _dot(g, g)
    geom[L.G_NNEG] = nneg
    geom[L.G_RESIDUAL] = res
    geom[L.G_NFREE] = nfree
    flag = range_flag(sa, sb, x, frozen, band)
    geom[L.G_RANGE] = flag
    size = min(sa[L.S_SIZE], sb[L.S_SIZE])
    gnorm = math.sqrt(_dot(g, g))
    touching = gnorm < _TOUCH * size
    if touching:
        mis = math.sqrt((na[0] + nb[0]) ** 2 + (na[1] + nb[1]) ** 2 + (na[2] + nb[2]) ** 2)
        if mis > _ALIGNED:
            return L.INTERSECTION
    elif _dot(na, nb) > (_OPPOSED if nfree == 4 else 0.0):
        return L.NOT_A_CONTACT
    elif sa[L.S_CONVEX] > 0.0 and sb[L.S_CONVEX] > 0.0:
        expected = max(nfree - 2, 0) if gn < 0.0 else 0
        if nneg != expected:
            return L.NOT_A_CONTACT
    if flag == 2:
        return L.OUT_OF_RANGE
    return L.SEPARATED if gn > 0.0 else L.PENETRATED


@njit(cache=True)
def _body_point(position, rotation, p, q):
    """q = rotationᵀ (p - position): world point p in body coordinates."""
    for i in range(3):
        q[i] = (rotation[0, i] * (p[0] - position[0]) + rotation[1, i] * (p[1] - position[1])
                + rotation[2, i] * (p[2] - position[2]))


@njit(cache=True)
def focus_point(surface, position, rotation, toward, out):
    """Point of a surface's body near which contact with a body at ``toward`` is sought.

    The reference point for compact surfaces; for an extrusion, the point of its
    axis nearest ``toward`` (clamped to the axial range).
    """
    kind = int(surface[L.S_KIND])
    if kind == L.KIND_EXTRUSION or kind == L.KIND_SUPERELLIPSE_EXTRUSION:
        q = np.empty(3)
        _body_point(position, rotation, toward, q)
        xa = min(max(q[0], surface[L.S_U2MIN]), surface[L.S_U2MAX])
        for i in range(3):
            out[i] = position[i] + rotation[i, 0] * xa
    else:
        for i in range(3):
            out[i] = position[i]


@njit(cache=True)
def _clamped_window(centre, half, lo, hi, win, j):
    a = max(centre - half, lo)
    b = min(centre + half, hi)
    if b < a:
        a = b = min(max(centre, lo), hi)
    win[j] = a
    win[j + 1] = b


@njit(cache=True)
def sampling_window(surface, position, rotation, target, other_size, win):
    """Parameter window [u1lo, u1hi, u2lo, u2hi] of the geometric first guess.

    Revolution: the half of the circumference facing ``target`` (φ0 from the
    direction of the target point); extrusions: ± ``other_size`` along the axis
    around the projection of ``target``; full ranges otherwise.
    """
    kind = int(surface[L.S_KIND])
    lo1, hi1 = surface[L.S_U1MIN], surface[L.S_U1MAX]
    lo2, hi2 = surface[L.S_U2MIN], surface[L.S_U2MAX]
    win[0], win[1], win[2], win[3] = lo1, hi1, lo2, hi2
    q = np.empty(3)
    _body_point(position, rotation, target, q)
    if kind == L.KIND_REVOLUTION:
        phi0 = _wrap(math.atan2(q[0], -q[2]), lo2, hi2, surface[L.S_PERIOD2])
        _clamped_window(phi0, 0.5 * math.pi, lo2, hi2, win, 2)
    elif kind == L.KIND_EXTRUSION or kind == L.KIND_SUPERELLIPSE_EXTRUSION:
        _clamped_window(q[0], other_size, lo2, hi2, win, 2)


@njit(cache=True)
def _sample(side, win, fixed, fixed_frozen, n, pts, nrm, par):
    """n x n points, normals and parameters of a surface over the window ``win``;
    a frozen coordinate (``fixed_frozen``) keeps its value in ``fixed``."""
    surface, position, rotation = side.surface, side.position, side.rotation
    body, rows, c, nn = np.empty((6, 3)), np.empty((6, 3)), np.empty(6), np.empty(3)
    k = 0
    for i in range(n):
        u1 = fixed[0] if fixed_frozen[0] else win[0] + (win[1] - win[0]) * (i + 0.5) / n
        for j in range(n):
            u2 = fixed[1] if fixed_frozen[1] else win[2] + (win[3] - win[2]) * (j + 0.5) / n
            surface_world(surface, position, rotation, u1, u2, body, rows, c)
            unit_normal(surface, rows, nn)
            for a in range(3):
                pts[k, a] = rows[0, a]
                nrm[k, a] = nn[a]
            par[k, 0], par[k, 1] = u1, u2
            k += 1


@njit(cache=True)
def first_guess(a, b, x, frozen, n):
    """Geometric first guess: best pair of an n x n sampling of each surface.

    The score |pA - pB| + ℓ (1 + nA·nB), ℓ the smaller characteristic length,
    prefers close points with opposed normals.  Frozen coordinates keep ``x``.
    """
    sa, pos_a, rot_a = a.surface, a.position, a.rotation
    sb, pos_b, rot_b = b.surface, b.position, b.rotation
    size = min(sa[L.S_SIZE], sb[L.S_SIZE])
    fa, fb, win = np.empty(3), np.empty(3), np.empty(4)
    focus_point(sb, pos_b, rot_b, pos_a, fb)
    focus_point(sa, pos_a, rot_a, pos_b, fa)
    pa, na, qa = np.empty((n * n, 3)), np.empty((n * n, 3)), np.empty((n * n, 2))
    pb, nb, qb = np.empty((n * n, 3)), np.empty((n * n, 3)), np.empty((n * n, 2))
    sampling_window(sa, pos_a, rot_a, fb, sb[L.S_SIZE], win)
    _sample(a, win, x[0:2], frozen[0:2], n, pa, na, qa)
    sampling_window(sb, pos_b, rot_b, fa, sa[L.S_SIZE], win)
    _sample(b, win, x[2:4], frozen[2:4], n, pb, nb, qb)
    best, ia, ib = np.inf, 0, 0
    for i in range(n * n):
        for j in range(n * n):
            dx, dy, dz = pa[i, 0] - pb[j, 0], pa[i, 1] - pb[j, 1], pa[i, 2] - pb[j, 2]
            dot = na[i, 0] * nb[j, 0] + na[i, 1] * nb[j, 1] + na[i, 2] * nb[j, 2]
            score = math.sqrt(dx * dx + dy * dy + dz * dz) + size * (1.0 + dot)
            if score < best:
                best, ia, ib = score, i, j
    x[0], x[1], x[2], x[3] = qa[ia, 0], qa[ia, 1], qb[ib, 0], qb[ib, 1]


@njit(cache=True)
def _finite(a):
    s = 0.0
    for v in a.flat:
        s += v
    return math.isfinite(s)


@njit(cache=True)
def _finite_header(surface):
    """The surface header (kind, ranges, sizes) is finite.  The piece data are not scanned
    on every solve (a spline profile has thousands of floats); a NaN there makes the
    Newton iterate non-finite, reported as ``NOT_CONVERGED``."""
    s = 0.0
    for k in range(L.S_DATA):
        s += surface[k]
    return math.isfinite(s)


@njit(cache=True)
def _penetrated_search(a, b, x, solver, geom, ws):
    """From a point of the intersection curve to the penetrated solution."""
    x0 = ws.vec4[8]
    x0[:] = x
    it1 = common_normal_newton_ws(a, b, x, solver, ws)
    if ws.vec4[6, 0] != 0.0:
        geom[L.G_ITER] = abs(it1)
        return L.REACHED
    if it1 < 0:
        x[:] = x0
    it2 = newton_ws(a, b, x, solver, MODE_PENETRATED, ws)
    status = L.NOT_CONVERGED if it2 != 0 else L.OUT_OF_RANGE
    if ws.vec4[6, 0] != 0.0:
        status = L.REACHED
    elif it2 > 0:
        status = classify_ws(a, b, x, solver, geom, ws)
    geom[L.G_ITER] = abs(it1) + abs(it2)
    return status


@njit(cache=True)
def _cold_solve(a, b, x, solver, geom, ws):
    """Geometric first guess, minimisation of W, and the penetrated search if needed."""
    first_guess(a, b, x, solver.frozen, solver.n_grid)
    it = newton_ws(a, b, x, solver, MODE_SEPARATED, ws)
    used = abs(it)
    status = L.NOT_CONVERGED if it != 0 else L.OUT_OF_RANGE
    if it > 0:
        status = classify_ws(a, b, x, solver, geom, ws)
    if status == L.INTERSECTION:
        status = _penetrated_search(a, b, x, solver, geom, ws)
        used += int(geom[L.G_ITER])
    if status <= L.PENETRATED:
        wrap_coordinates(a.surface, b.surface, x)
        status = classify_ws(a, b, x, solver, geom, ws)
    geom[L.G_ITER] = used
    return status


@njit(cache=True)
def solve_local(a, b, x, options, geom):
    """Solve the local contact problem of the pair (A, B); never raises.

    See :func:`solve_local_ws` (this wrapper allocates the workspace).
    """
    return solve_local_ws(a, b, x, options, geom, make_workspace())


@njit(cache=True)
def solve_local_ws(a, b, x, options, geom, ws):
    """Solve the local contact problem of the pair (A, B); never raises.

    On success the world rows of A and B at the solution are left in ``ws.rows[1]``
    and ``ws.rows[2]`` (used by the tangential law).

    Parameters
    ----------
    a, b : Body
        Surfaces A and B on their bodies (:class:`~railstab.contact.kernels.bodies.Body`:
        surface vector, reference-point position [m], rotation body -> world; the
        velocities are not read; :func:`~railstab.contact.kernels.bodies.at_rest`).
    x : ndarray (4,)
        Convective coordinates (ζ1, ζ2, θ1, θ2): warm start in (when
        ``options[O_WARM] = 1``; frozen coordinates are always read), solution out.
    options : ndarray (OPTIONS_SIZE,)
        Solver options, layout ``O_*`` (see :func:`railstab.contact.default_options`).
    geom : ndarray (GEOM_SIZE,)
        Output: points, normal, signed gap and diagnostics, layout ``G_*``.

    Returns
    -------
    int
        Status code (layout ``SEPARATED`` ... ``REACHED``); success is
        ``status <= PENETRATED``.  On failure ``x`` keeps the last iterate.  ``REACHED``
        (only with ``options[O_REACH]`` > 0): an iterate reached the known solution
        ``O_REACH_POINT`` (:func:`newton_ws`, "Reach"); ``geom`` then holds only ``G_ITER``.
    """
    solver = solver_settings(options)
    geom[:] = np.nan
    geom[L.G_ITER] = 0
    if not (_finite_header(a.surface) and _finite_header(b.surface) and _finite(a.position)
            and _finite(b.position) and _finite(a.rotation) and _finite(b.rotation) and _finite(options)):
        return L.INVALID_INPUT
    status = L.NOT_CONVERGED
    x_start = ws.vec4[7]
    x_start[:] = x
    used = 0
    if options[L.O_WARM] != 0.0 and _finite(x):
        it = newton_ws(a, b, x, solver, MODE_AUTO, ws)
        used = abs(it)
        if ws.vec4[6, 0] != 0.0:
            geom[L.G_ITER] = used
            return L.REACHED
        if it > 0:
            wrap_coordinates(a.surface, b.surface, x)
            status = classify_ws(a, b, x, solver, geom, ws)
        if status > L.PENETRATED:
            # a warm start outside the region where W has the saddle's curvature
            x[:] = x_start
            status = _penetrated_search(a, b, x, solver, geom, ws)
            used += int(geom[L.G_ITER])
            if status == L.REACHED:
                geom[L.G_ITER] = used
                return status
            if status <= L.PENETRATED:
                wrap_coordinates(a.surface, b.surface, x)
    if status > L.PENETRATED:
        for k in range(4):
            x[k] = x_start[k] if math.isfinite(x_start[k]) else 0.0
        status = _cold_solve(a, b, x, solver, geom, ws)
        used += int(geom[L.G_ITER])
    geom[L.G_ITER] = used
    return status


@njit(cache=True)
def _normal_derivatives(surface, rows, n, dn):
    """Derivatives n,1 and n,2 of the outward unit normal (rows of ``dn``, (2, 3))."""
    sgn = surface[L.S_SIGN]
    big0 = rows[1, 1] * rows[2, 2] - rows[1, 2] * rows[2, 1]
    big1 = rows[1, 2] * rows[2, 0] - rows[1, 0] * rows[2, 2]
    big2 = rows[1, 0] * rows[2, 1] - rows[1, 1] * rows[2, 0]
    norm = math.sqrt(big0 * big0 + big1 * big1 + big2 * big2)
    for b in range(2):
        # N,b = Γ,1b x Γ,2 + Γ,1 x Γ,2b with Γ,11 = rows[3], Γ,12 = rows[4], Γ,22 = rows[5]
        r1b = 3 + b
        r2b = 4 + b
        nb0 = (rows[r1b, 1] * rows[2, 2] - rows[r1b, 2] * rows[2, 1]
               + rows[1, 1] * rows[r2b, 2] - rows[1, 2] * rows[r2b, 1])
        nb1 = (rows[r1b, 2] * rows[2, 0] - rows[r1b, 0] * rows[2, 2]
               + rows[1, 2] * rows[r2b, 0] - rows[1, 0] * rows[r2b, 2])
        nb2 = (rows[r1b, 0] * rows[2, 1] - rows[r1b, 1] * rows[2, 0]
               + rows[1, 0] * rows[r2b, 1] - rows[1, 1] * rows[r2b, 0])
        proj = (n[0] * nb0 + n[1] * nb1 + n[2] * nb2) * sgn
        dn[b, 0] = (sgn * nb0 - proj * n[0]) / norm
        dn[b, 1] = (sgn * nb1 - proj * n[1]) / norm
        dn[b, 2] = (sgn * nb2 - proj * n[2]) / norm


@njit(cache=True)
def _common_normal_system(rp, rq, normal_p, g, s_p, freeq, f, jac):
    """Residual and Jacobian of the common-normal conditions (see common_normal_newton_ws).

    ``normal_p``: (n_P, its derivatives n_P,1 and n_P,2 as rows of a (2, 3) array).
    Unknown order: (p1, p2, q1, q2); equations: g·Γ_P,β (β = 1, 2) and
    Γ_Q,α·n_P (α = 1, 2); rows of a frozen Q coordinate are replaced by identity.
    """
    n_p, dn_p = normal_p
    for beta in range(2):
        f[beta] = _rowdot(rp, 1 + beta, g)
        for delta in range(2):
            jac[beta, delta] = s_p * _rowrow(rp, 1 + delta, rp, 1 + beta) + _rowdot(rp, 3 + beta + delta, g)
        for gamma in range(2):
            jac[beta, 2 + gamma] = -s_p * _rowrow(rq, 1 + gamma, rp, 1 + beta)
    for alpha in range(2):
        row = 2 + alpha
        if not freeq[alpha]:
            f[row] = 0.0
            for k in range(4):
                jac[row, k] = 0.0
            jac[row, row] = 1.0
            continue
        f[row] = _rowdot(rq, 1 + alpha, n_p)
        for delta in range(2):
            jac[row, delta] = _rowdot(rq, 1 + alpha, dn_p[delta])
        for gamma in range(2):
            jac[row, 2 + gamma] = _rowdot(rq, 3 + alpha + gamma, n_p) if freeq[gamma] else 0.0
    for k in range(2):
        if not freeq[k]:
            for i in range(4):
                jac[i, 2 + k] = 0.0
            jac[2 + k, 2 + k] = 1.0


@njit(cache=True)
def common_normal_newton_ws(a, b, x, solver, ws):
    """Newton on the common-normal conditions, ``x`` in place (penetrated search).

    Notes
    -----
    With P a surface whose two coordinates are free and Q the other one, the
    contact conditions are written as g·Γ_P,β = 0 (the gap along n_P) and
    Γ_Q,α·n_P = 0 (Q's tangents in P's tangent plane, i.e. n_Q ∥ n_P).  Unlike
    ∇W = 0 these equations have no root on the intersection curve g = 0 where
    the normals are not parallel, so Newton from an intersection point reaches
    the penetrated solution; it is then polished by :func:`newton`.

    Parameters: as :func:`newton_ws` (``solver``: frozen coordinates, tolerance,
    iteration limit, trust radius, reach; ``ws``: scratch, its ``vec4[6, 0]`` set to 1
    when the iteration ended on ``solver.target``, as there: within ``solver.reach`` of
    its points with a Newton step of at most that length).

    Returns
    -------
    int
        Iterations used, negative if not converged (or no surface has two free
        coordinates).
    """
    frozen, tol, max_iter, trust = solver.frozen, solver.tol, solver.max_iter, solver.trust
    reach, goal = solver.reach, solver.target
    ws.vec4[6, 0] = 0.0
    p_is_b = not (frozen[2] or frozen[3])
    if not p_is_b and (frozen[0] or frozen[1]):
        return -1
    sp, pos_p, rot_p = (b.surface, b.position, b.rotation) if p_is_b else (a.surface, a.position, a.rotation)
    sq, pos_q, rot_q = (a.surface, a.position, a.rotation) if p_is_b else (b.surface, b.position, b.rotation)
    ip = 2 if p_is_b else 0
    iq = 0 if p_is_b else 2
    s_p = -1.0 if p_is_b else 1.0
    freeq = np.empty(2, dtype=np.bool_)
    freeq[0], freeq[1] = not frozen[iq], not frozen[iq + 1]
    body, rp, rq, c = ws.rows[0], ws.rows[1], ws.rows[2], ws.c
    vec3, vec4 = ws.vec3, ws.vec4
    n_p, g, f, dx = vec3[0], vec3[1], vec4[0], vec4[1]
    dn_p, jac, d = vec3[2:4], ws.mats[0], vec4[2]
    for it in range(1, max_iter + 1):
        surface_world(sp, pos_p, rot_p, x[ip], x[ip + 1], body, rp, c)
        surface_world(sq, pos_q, rot_q, x[iq], x[iq + 1], body, rq, c)
        unit_normal(sp, rp, n_p)
        _normal_derivatives(sp, rp, n_p, dn_p)
        for i in range(3):
            g[i] = s_p * (rp[0, i] - rq[0, i])
        _common_normal_system(rp, rq, (n_p, dn_p), g, s_p, freeq, f, jac)
        for k in range(4):
            dx[k] = -f[k]
        if not solve_inplace(jac, dx):
            return -it
        for k in range(2):
            d[k] = math.sqrt(_rowrow(rp, 1 + k, rp, 1 + k))
            d[2 + k] = math.sqrt(_rowrow(rq, 1 + k, rq, 1 + k)) if freeq[k] else 0.0
        ynorm = math.sqrt(sum_sq_scaled(dx, d))
        if (reach > 0.0 and it < max_iter - 1 and ynorm <= reach
                and (_near(rq, rp, goal, reach) if p_is_b else _near(rp, rq, goal, reach))):
            vec4[6, 0] = 1.0
            return it
        scale = min(1.0, trust / ynorm) if ynorm > 0.0 else 1.0
        x[ip] += scale * dx[0]
        x[ip + 1] += scale * dx[1]
        if freeq[0]:
            x[iq] += scale * dx[2]
        if freeq[1]:
            x[iq + 1] += scale * dx[3]
        if not math.isfinite(x[0] + x[1] + x[2] + x[3]):
            return -it
        if ynorm <= tol:
            return it
    return -max_iter


@njit(cache=True)
def sum_sq_scaled(v, d):
    s = 0.0
    for k in range(v.shape[0]):
        s += (v[k] * d[k]) ** 2
    return s
