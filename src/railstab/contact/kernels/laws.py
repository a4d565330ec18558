"""Normal and tangential contact laws and the contact step kernel.

Notes
-----
Normal law (linear penalty, as in Gay Neto et al. [1]): with the signed gap
g_n (< 0 penetrated) and its rate ġ_n, f_n = max(0, -ε_N g_n - c_N ġ_n) while
g_n < 0.  Barrier law (GIRAFFE ``Interface_1`` [3]): f_n = ε_1 (g_b - g_n)^n for
f g_b < g_n <= g_b, continued below f g_b by the straight line of slope -ε_N that
matches value and slope there (ε_1 = ε_N / (n (g_b - f g_b)^(n-1))), so that
the force starts smoothly at the positive gap g_b.

Tangential law (Gay Neto, Pimenta & Wriggers 2017 [2]): the tangential gap is
updated incrementally, g_t = R(n_old -> n) g_t,old + P(n) (d_A - d_B) with
d_A = Γ_A,α(ζ) (ζ_old - ζ)^α, d_B = Γ_B,β(θ) (θ_old - θ)^β: the previous
material points seen from the current contact points, to first order, i.e. the
tangent-plane part of Γ_A(ζ_old) - Γ_B(θ_old) of [2] without its curvature
(second-order) terms.  Those terms carry the normal curvature of the surfaces
into the tangent plane whenever the contact plane is tilted (a cone on a
cylinder) and leave a gap of order ρ Δφ² sin γ per step in pure rolling; the
first-order form is the time integral of the exact slip rate
-(Γ_A,α ζ̇^α - Γ_B,β θ̇^β) = P(v_A - v_B), so rigid rolling without slip gives
no gap for any step size (the chord form remains available,
``TANGENT_CHORD``, to reproduce GIRAFFE).  The tangents Γ_A,α, Γ_B,β are the
average of those at the last step and at this one (``TANGENT_TRAPEZOIDAL``, the
trapezoidal rule of that time integral: second order in the time step); with the
step-end tangents alone (``TANGENT_END_TANGENT``, "end_tangent") the slip of a
yawing wheel is computed with the yaw half a step ahead, a first-order error
(:func:`trapezoidal_drift`).  R is the smallest rotation taking n_old to n.
Elastic predictor f_t = -ε_T g_t - c_T P(v_A - v_B); Coulomb check
|f_t| <= μ f_n; on slip f_t is scaled to μ f_n and the stored gap to
μ f_n / ε_T along f_t (radial return).

References
----------
[1] A. Gay Neto, P. M. Pimenta, P. Wriggers, Comput. Methods Appl. Mech. Engrg. (2016).
[2] A. Gay Neto, P. M. Pimenta, P. Wriggers, "A master-surface to master-surface
    formulation for beam to beam contact. Part II: frictional interaction",
    Comput. Methods Appl. Mech. Engrg. (2017).
[3] GIRAFFE, github.com/alfredogneto/GIRAFFE, src/Interface_1.cpp (BSD-3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L
from railstab.contact.kernels.geometry import surface_world
from railstab.contact.kernels.bodies import Body, make_workspace  # noqa: F401 (Body: the argument type)
from railstab.contact.kernels.local_problem import solve_local_ws


@njit(cache=True)
def normal_force(gap, gap_rate, law):
    """Normal force magnitude f_n >= 0 [N] from the signed gap [m] and its rate [m/s]."""
    eps, damping = law[L.L_EPS_N], law[L.L_C_N]
    if law[L.L_NORMAL_LAW] == L.NORMAL_BARRIER:
        elastic = barrier_force(gap, eps, law[L.L_BARRIER_GAP], law[L.L_BARRIER_EXP],
                                law[L.L_BARRIER_FACTOR])
        if gap >= law[L.L_BARRIER_GAP]:
            return 0.0
    else:
        if gap >= 0.0:
            return 0.0
        elastic = -eps * gap
    return max(elastic - damping * gap_rate, 0.0)


@njit(cache=True)
def barrier_force(gap, eps, gb, n, factor):
    """Elastic part of the barrier law (see the module Notes) [N]."""
    if gap >= gb:
        return 0.0
    gbb = factor * gb
    eps1 = eps / (n * (gb - gbb) ** (n - 1.0))
    if gap > gbb:
        return eps1 * (gb - gap) ** n
    return eps1 * (gb - gbb) ** n + eps * (gbb - gap)


@njit(cache=True)
def rotate_to_normal(n_old, n_new, v, out):
    """Rotate v by the smallest rotation taking unit n_old to unit n_new.

    Rodrigues: R = I + [k]x + [k]x² / (1 + c), k = n_old × n_new, c = n_old·n_new.
    """
    # Written out in scalars: this runs for every pair and step, and three scratch
    # vectors for the shared ``cross`` would be three allocations each time.
    k0 = n_old[1] * n_new[2] - n_old[2] * n_new[1]
    k1 = n_old[2] * n_new[0] - n_old[0] * n_new[2]
    k2 = n_old[0] * n_new[1] - n_old[1] * n_new[0]
    c = n_old[0] * n_new[0] + n_old[1] * n_new[1] + n_old[2] * n_new[2]
    kv0 = k1 * v[2] - k2 * v[1]
    kv1 = k2 * v[0] - k0 * v[2]
    kv2 = k0 * v[1] - k1 * v[0]
    f = 1.0 / (1.0 + c) if c > -1.0 + 1e-12 else 0.0
    out[0] = v[0] + kv0 + f * (k1 * kv2 - k2 * kv1)
    out[1] = v[1] + kv1 + f * (k2 * kv0 - k0 * kv2)
    out[2] = v[2] + kv2 + f * (k0 * kv1 - k1 * kv0)


@njit(cache=True)
def project_tangent(n, v):
    """v <- (I - n nᵀ) v, in place."""
    s = n[0] * v[0] + n[1] * v[1] + n[2] * v[2]
    for i in range(3):
        v[i] -= s * n[i]


@njit(cache=True)
def _wrapped_difference(a, b, period):
    d = a - b
    if period > 0.0:
        d -= period * math.floor(d / period + 0.5)
    return d


@njit(cache=True)
def chord_drift(a, b, x_old, drift):
    """Γ_A(ζ_old) - Γ_B(θ_old) in the current configuration (GIRAFFE's chord form) [m]."""
    sb, pos_b, rot_b = b.surface, b.position, b.rotation
    body, ra, rb, c = np.empty((6, 3)), np.empty((6, 3)), np.empty((6, 3)), np.empty(6)
    surface_world(a.surface, a.position, a.rotation, x_old[0], x_old[1], body, ra, c)
    surface_world(sb, pos_b, rot_b, x_old[2], x_old[3], body, rb, c)
    for i in range(3):
        drift[i] = ra[0, i] - rb[0, i]


@njit(cache=True)
def _coordinate_steps(sa, sb, x, x_old):
    """(ζ_old - ζ, θ_old - θ) per coordinate, periodic differences wrapped."""
    return (_wrapped_difference(x_old[0], x[0], sa[L.S_PERIOD1]),
            _wrapped_difference(x_old[1], x[1], sa[L.S_PERIOD2]),
            _wrapped_difference(x_old[2], x[2], sb[L.S_PERIOD1]),
            _wrapped_difference(x_old[3], x[3], sb[L.S_PERIOD2]))


@njit(cache=True)
def material_drift_rows(sa, ra, sb, rb, x, x_old, drift):
    """d_A - d_B = Γ_A,α (ζ_old - ζ)^α - Γ_B,β (θ_old - θ)^β from the world rows at ``x`` [m].

    The previous material points relative to the current contact points, to first
    order (periodic coordinate differences wrapped).
    """
    da1, da2, db1, db2 = _coordinate_steps(sa, sb, x, x_old)
    for i in range(3):
        drift[i] = ra[1, i] * da1 + ra[2, i] * da2 - rb[1, i] * db1 - rb[2, i] * db2


@njit(cache=True)
def trapezoidal_drift(sa, ra, sb, rb, x, history, drift):
    """d_A - d_B with the tangents averaged between the last step and this one [m].

    Notes
    -----
    The slip of a step is the time integral -∫ (Γ_A,α ζ̇^α - Γ_B,β θ̇^β) dt
    (module Notes).  :func:`material_drift_rows` evaluates the tangents at the
    step end, a one-sided rule whose error per step is ½ (dΓ_A,α/dt) Δt Δζ^α:
    for the rolling wheel that is the yaw rate times the rolling distance, i.e.
    the lateral slip is computed with the yaw half a step ahead, a first-order
    error in Δt.  In stick, where a stiff ε_T enforces the kinematic constraint
    ẏ = V ψ, the constraint becomes ẏ = V ψ(t + Δt/2): an envelope growth-rate
    error -ω² Δt / 2 at the hunting frequency ω (measured on WS02/WS03 to 1 %;
    smaller for a soft ε_T that does not enforce the constraint).  The trapezoidal rule,
    ½ (Γ_old + Γ) Δx with the tangents stored at the last step
    (``H_TANGENTS``), is second order.
    """
    x_old = history[L.H_COORDS:L.H_COORDS + 4]
    material_drift_rows(sa, ra, sb, rb, x, x_old, drift)  # with the tangents of this step
    da1, da2, db1, db2 = _coordinate_steps(sa, sb, x, x_old)
    old = history[L.H_TANGENTS:L.H_TANGENTS + 12]
    for i in range(3):
        before = old[i] * da1 + old[3 + i] * da2 - old[6 + i] * db1 - old[9 + i] * db2
        drift[i] = 0.5 * (drift[i] + before)


@njit(cache=True)
def coulomb(gt, vt, fn, law, ft, gt_store):
    """Elastic predictor and radial return; returns (stick flag, slip increment [m]).

    ``gt`` trial tangential gap [m], ``vt`` tangential relative velocity [m/s],
    ``fn`` normal force [N]; writes the tangential force on A ``ft`` [N] and the
    gap to store ``gt_store`` [m].  Stick flag 1 stick, 0 slip.
    """
    eps, damping, mu = law[L.L_EPS_T], law[L.L_C_T], law[L.L_MU]
    for i in range(3):
        ft[i] = -eps * gt[i] - damping * vt[i]
        gt_store[i] = gt[i]
    norm = math.sqrt(ft[0] ** 2 + ft[1] ** 2 + ft[2] ** 2)
    limit = mu * fn
    if norm <= limit:
        return 1, 0.0
    scale = limit / norm
    slip = 0.0
    for i in range(3):
        ft[i] *= scale
        new = -ft[i] / eps if eps > 0.0 else 0.0
        slip += (gt[i] - new) ** 2
        gt_store[i] = new
    return 0, math.sqrt(slip)


@njit(cache=True)
def _point_velocity(vel, omega, position, p, out):
    out[0] = vel[0] + omega[1] * (p[2] - position[2]) - omega[2] * (p[1] - position[1])
    out[1] = vel[1] + omega[2] * (p[0] - position[0]) - omega[0] * (p[2] - position[2])
    out[2] = vel[2] + omega[0] * (p[1] - position[1]) - omega[1] * (p[0] - position[0])


@njit(cache=True)
def _moment(p, position, f, out):
    """out = (p - position) x f."""
    r0, r1, r2 = p[0] - position[0], p[1] - position[1], p[2] - position[2]
    out[0] = r1 * f[2] - r2 * f[1]
    out[1] = r2 * f[0] - r0 * f[2]
    out[2] = r0 * f[1] - r1 * f[0]


@njit(cache=True)
def _zero_forces(out):
    for k in range(L.F_FORCE_A, L.OUT_SIZE):
        out[k] = 0.0
    out[L.F_STICK] = -1.0


@njit(cache=True)
def contact_step(a, b, x, options, law, history_in, history_out, out):
    """Local solve plus normal and tangential forces of one contact pair; never raises.

    Parameters
    ----------
    a, b : Body
        Surfaces A and B on their bodies (:class:`~railstab.contact.kernels.bodies.Body`):
        surface vector, position of the reference point (centre of mass) [m],
        rotation body -> world [-], velocity of the reference point [m/s] and
        angular velocity [rad/s], world frame.
    x : ndarray (4,)
        Convective coordinates: warm start in, solution out.
    options : ndarray (OPTIONS_SIZE,)
        Solver options (layout ``O_*``).
    law : ndarray (LAW_SIZE,)
        Contact law parameters (layout ``L_*``).
    history_in : ndarray (HISTORY_SIZE,)
        Committed history of the pair (last accepted time step); read only.
    history_out : ndarray (HISTORY_SIZE,)
        Trial history after this evaluation; copy it into ``history_in`` when the
        time step is accepted.
    out : ndarray (OUT_SIZE,)
        Geometry (``G_*``) and forces (``F_*``): force and moment on A about its
        reference point, the same on B (equal and opposite force), normal force,
        tangential force, stick flag, dissipation of this step.

    Returns
    -------
    int
        Status code; forces are zero unless ``status <= PENETRATED``.
    """
    return contact_step_ws(a, b, x, options, law, (history_in, history_out), out, make_workspace())


@njit(cache=True)
def contact_step_ws(a, b, x, options, law, histories, out, ws):
    """:func:`contact_step` on the scratch ``ws`` (:func:`~railstab.contact.kernels.bodies.make_workspace`,
    reused from pair to pair: every array of it is written before it is read), ``histories`` =
    (history_in, history_out); the same result."""
    history_in, history_out = histories
    history_out[:] = history_in
    # fields read once (each read of a named-tuple field takes a reference)
    sa, pos_a, vel_a, omega_a = a.surface, a.position, a.velocity, a.angular_velocity
    sb, pos_b, vel_b, omega_b = b.surface, b.position, b.velocity, b.angular_velocity
    ra, rb = ws.rows[1], ws.rows[2]
    was_in_contact = history_in[L.H_VALID] != 0.0
    if was_in_contact and options[L.O_PREDICT] != 0.0:
        predict_coordinates(history_in, x, options[L.O_STAGE])
    status = solve_local_ws(a, b, x, options, out[:L.GEOM_SIZE], ws)
    _zero_forces(out)
    if status > L.PENETRATED:
        return status
    _store_step(sa, sb, x, was_in_contact, history_in, history_out)
    n = out[L.G_N:L.G_N + 3]  # geometry slots: not written by the force assembly
    n_old = history_in[L.H_NORMAL:L.H_NORMAL + 3]
    if was_in_contact and n[0] * n_old[0] + n[1] * n_old[1] + n[2] * n_old[2] < 0.0:
        return L.NORMAL_FLIPPED
    vrel = _relative_velocity(vel_a, omega_a, pos_a, vel_b, omega_b, pos_b, out, ws.vec3[4:7])
    gap_rate = vrel[0] * n[0] + vrel[1] * n[1] + vrel[2] * n[2]
    fn = normal_force(out[L.G_GAP], gap_rate, law)
    out[L.F_GN_RATE] = gap_rate
    _reset_history(x, n, ra, rb, history_out)
    if fn <= 0.0:
        return status
    vectors = ws.vec3[0:3]  # the solver's normals and gap, free after the solve
    vectors[:, :] = 0.0
    gt, ft, store = vectors[0], vectors[1], vectors[2]
    if was_in_contact:
        tangential_gap(a, b, (ra, rb), x, n, history_in, int(law[L.L_TANGENT_GAP]), gt)
    project_tangent(n, vrel)
    stick, slip = coulomb(gt, vrel, fn, law, ft, store)
    _assemble(fn, n, ft, gt, pos_a, pos_b, out)
    out[L.F_STICK] = stick
    out[L.F_DISSIPATION] = slip * law[L.L_MU] * fn
    _commit_contact(history_in, store, slip, out[L.F_DISSIPATION], history_out)
    return status


@njit(cache=True)
def _relative_velocity(vel_a, omega_a, pos_a, vel_b, omega_b, pos_b, out, velocities):
    """v_A(p_A) - v_B(p_B) of the material contact points [m/s] (row 2 of the scratch
    ``velocities`` (3, 3), returned); F_POINT written too."""
    va, vb, vrel = velocities[0], velocities[1], velocities[2]
    _point_velocity(vel_a, omega_a, pos_a, out[L.G_PA:L.G_PA + 3], va)
    _point_velocity(vel_b, omega_b, pos_b, out[L.G_PB:L.G_PB + 3], vb)
    for i in range(3):
        vrel[i] = va[i] - vb[i]
        out[L.F_POINT + i] = 0.5 * (out[L.G_PA + i] + out[L.G_PB + i])
    return vrel


@njit(cache=True)
def tangential_gap(a, b, rows, x, n, history, rule, gt):
    """g_t = R(n_old -> n) g_t,old + P(n)(d_A - d_B) (module Notes) into ``gt`` [m].

    ``a``, ``b``: the surfaces on their bodies (:class:`~railstab.contact.kernels.bodies.Body`);
    ``rows``: (world rows of A, of B) at the current coordinates ``x``;
    ``rule``: ``TANGENT_TRAPEZOIDAL`` (tangents averaged over the step),
    ``TANGENT_END_TANGENT`` (tangents at the step end) or ``TANGENT_CHORD``
    (GIRAFFE's chord Γ_A(ζ_old) - Γ_B(θ_old)).
    """
    sa, sb = a.surface, b.surface
    ra, rb = rows
    drift = np.empty(3)
    rotate_to_normal(history[L.H_NORMAL:L.H_NORMAL + 3], n, history[L.H_GT:L.H_GT + 3], gt)
    x_old = history[L.H_COORDS:L.H_COORDS + 4]
    if rule == L.TANGENT_CHORD:
        chord_drift(a, b, x_old, drift)
    elif rule == L.TANGENT_TRAPEZOIDAL:
        trapezoidal_drift(sa, ra, sb, rb, x, history, drift)
    else:
        material_drift_rows(sa, ra, sb, rb, x, x_old, drift)
    for i in range(3):
        gt[i] += drift[i]
    project_tangent(n, gt)


@njit(cache=True)
def _assemble(fn, n, ft, gt, pos_a, pos_b, out):
    """Force f = f_n n + f_t on A and -f on B at F_POINT; moments about each reference point."""
    f, mf = out[L.F_FORCE_A:L.F_FORCE_A + 3], out[L.F_FORCE_B:L.F_FORCE_B + 3]
    for i in range(3):
        f[i] = fn * n[i] + ft[i]
        mf[i] = -f[i]
        out[L.F_FT + i] = ft[i]
        out[L.F_GT + i] = gt[i]
    point = out[L.F_POINT:L.F_POINT + 3]
    _moment(point, pos_a, f, out[L.F_MOMENT_A:L.F_MOMENT_A + 3])
    _moment(point, pos_b, mf, out[L.F_MOMENT_B:L.F_MOMENT_B + 3])
    out[L.F_FN] = fn


@njit(cache=True)
def predict_coordinates(history, x, stage):
    """Start of the local solve: ``x`` extrapolated in time from the last committed steps.

    Parameters
    ----------
    history : ndarray (HISTORY_SIZE,)
        The committed history (``H_COORDS``, ``H_STEP``, ``H_STEP_PREV``, ``H_STEPS_VALID``).
    x : ndarray (4,)
        Warm start in, extrapolated start out.
    stage : float
        ``options[O_STAGE]``: 0 when the evaluation is one step after the committed one and
        ``x`` is the committed solution (one evaluation per step); c in (0, 1] when it lies c
        steps after the committed state and ``x`` may be a later stage's solution (the
        stages of a Runge-Kutta step: 1, 1/2, 1/2, 1 for the classical one): the start is
        then extrapolated from the committed coordinates ``H_COORDS``.

    Notes
    -----
    Backward-difference interpolation through the last three committed points,
    x(c) = x_n + c D_n + c (c + 1) / 2 (D_n - D_(n-1)) (D the stored steps): at c = 1
    the quadratic extrapolation x_n + 2 D_n - D_(n-1) when the two last steps were in
    contact, linear x_n + c D_n after one; the steps D are stored wrapped, so a
    periodic coordinate (the wheel's material angle, which advances by V dt / r
    per step) is extrapolated across its wrap.  Only the Newton start changes:
    the error of the start, O(dt^3) instead of O(dt), usually leaves one Newton
    iteration (about a third of the cost of a warm-started contact step).  With two
    or more evaluations per step the warm ``x`` is the previous stage's solution, not
    the committed one, and extrapolating it by a whole step would start Newton about
    one step's motion off.
    """
    valid = history[L.H_STEPS_VALID]
    c = 1.0 if stage == 0.0 else stage
    # written so that c = 1 gives x + (2 D_n - D_(n-1)) to the bit
    ahead, behind = 0.5 * c * (c + 3.0), 0.5 * c * (c + 1.0)
    for k in range(4):
        base = x[k] if stage == 0.0 else history[L.H_COORDS + k]
        step = history[L.H_STEP + k]
        if valid >= 2.0:
            x[k] = base + (ahead * step - behind * history[L.H_STEP_PREV + k])
        elif valid >= 1.0:
            x[k] = base + c * step


@njit(cache=True)
def _store_step(sa, sb, x, was_in_contact, history_in, history_out):
    """Coordinate steps for :func:`predict_coordinates` (``H_STEP``, ``H_STEP_PREV``);
    the count restarts when the pair was not in contact (its coordinates may be stale)."""
    steps = _coordinate_steps(sa, sb, history_in[L.H_COORDS:L.H_COORDS + 4], x)
    for k in range(4):
        history_out[L.H_STEP_PREV + k] = history_in[L.H_STEP + k]
        history_out[L.H_STEP + k] = steps[k]
    history_out[L.H_STEPS_VALID] = min(history_in[L.H_STEPS_VALID] + 1.0, 2.0) if was_in_contact else 0.0


@njit(cache=True)
def _reset_history(x, n, ra, rb, history_out):
    """History of a pair not (or not yet) in contact: coordinates, normal and tangents, no gap."""
    history_out[L.H_VALID] = 0.0
    for k in range(4):
        history_out[L.H_COORDS + k] = x[k]
    for i in range(3):
        history_out[L.H_NORMAL + i] = n[i]
        history_out[L.H_GT + i] = 0.0
        history_out[L.H_TANGENTS + i] = ra[1, i]
        history_out[L.H_TANGENTS + 3 + i] = ra[2, i]
        history_out[L.H_TANGENTS + 6 + i] = rb[1, i]
        history_out[L.H_TANGENTS + 9 + i] = rb[2, i]


@njit(cache=True)
def _commit_contact(history_in, store, slip, dissipation, history_out):
    history_out[L.H_VALID] = 1.0
    for i in range(3):
        history_out[L.H_GT + i] = store[i]
    history_out[L.H_DISSIPATION] = history_in[L.H_DISSIPATION] + dissipation
    history_out[L.H_SLIP] = history_in[L.H_SLIP] + slip
