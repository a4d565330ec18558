"""Compiled time loop of the wheelset on rails (numba, ``cache=True``).

One explicit, fixed-step, second-order scheme ("velocity Verlet" on the
translation, the symplectic rigid-body splitting of
:mod:`railstab.dynamics.rigid_body` on the rotation):

    v   <- v + h/2 F_n / m,          pi <- pi + h/2 tau_n
    x   <- x + h v  (x_1 = V t prescribed),  Q <- free rotation of Q over h
    contact at the new pose (velocities v + h/2 F_n / m, pi + h/2 tau_n):
    local problem, normal penalty, tangential predictor from the committed
    history + Coulomb return mapping  -> F, tau
    v   <- v + h/2 F / m,            pi <- pi + h/2 tau;  commit the history

Why explicit: the tangential law is history dependent (stored gap, slip) and
non-smooth; an explicit step evaluates it once per step at the step end, so
the return mapping is exact for the committed state and no consistent tangent
of the contact law is needed.  The price is a stability limit
h < 2/omega_max, omega_max the highest contact frequency (~2000 rad/s for
epsilon_T = 1e9 N/m: the spin mode sqrt(2 eps_T r0^2/I_y)); the WS presets'
h = 2.5e-4 s is 4 times below it, and convergence is checked by halving h.
Measured order: second (velocity Verlet; the tangential gap of railstab.contact
updated by the trapezoidal rule in time): successive differences of y(t) fall
by 4.0 per halving towards the rate-form solution of
:mod:`railstab.dynamics.ode_reference`, and the envelope growth rate is
converged to 1e-5 1/s at 2.5e-4 s.  With the step-end tangents
(``tangential_gap = "end_tangent"``) it carries the first-order error
-omega^2 h / 2 (omega the hunting frequency; -0.004 1/s at h = 1e-4 s and
15 m/s).  Velocity-dependent forces (damping, creep) see the step-end
velocity predicted with the last forces, v_n+1/2 + h/2 F_n/m (second order;
with the half-step velocity the ws-creep critical speed carried an O(h) error,
80.40 / 80.27 / 80.20 m/s at h = 1e-4 / 5e-5 / 2.5e-5 s).
The longitudinal motion is prescribed: x = x0 + V t, so the longitudinal
component of the resultant force is taken by the constraint.

Records (declared in :mod:`railstab.dynamics.records`, offsets generated from
the declarations): the body ``state`` (:data:`STATE`: time, position, velocity,
rotation matrix, angular momentum, spin angle) and the ``model``
(:data:`MODEL`: mass and inertias, loads, speed, suspension, time step, event
limits, tangential and creep law) are float64 vectors; ``pairs`` (a
:class:`~railstab.dynamics.records.Pairs`) holds the pair table (:data:`PAIR`,
one row per wheel-rail link: the wheel it belongs to, the rail it touches, its
role (tread or flange part), the broad-phase window and the geometric first
guess) with each link's wheel surface, the local-solver options and the
contact law; ``track`` (:class:`~railstab.dynamics.records.Track`) the rail
surfaces and their pose; ``contacts``
(:class:`~railstab.dynamics.records.Contacts`) the per-link contact state;
``wrench`` (:class:`~railstab.dynamics.records.Wrench`) the resultant force and
moment; ``log`` (:class:`~railstab.dynamics.records.Log`) the output rows and
events of a run.  The surface, option, law and output vectors follow
:mod:`railstab.contact.kernels.layout`.  The conical model has four links: left
tread, left flank, right tread, right flank; a real profile has several pieces
per wheel (:mod:`railstab.dynamics.profiled`).  More links are more rows of
the pair table, not another kernel.

Creep law (``model[M_TANGENTIAL] = TANGENTIAL_CREEP``): with Hertz-Kalker
coefficients (``creep_coefficients = "hertz"``, ``model[M_OWN_PATCH] = 1``) every
link has its own contact patch: the Hertz ellipse of its own principal curvatures
at its contact point (both surfaces' second fundamental forms,
:mod:`railstab.contact.kernels.curvature`) and its own normal force, and Kalker's
coefficients of that ellipse (:func:`pair_patch`).  The curvatures and the patch
are evaluated again when the contact point has travelled more than
:data:`PATCH_TRAVEL` along the wheel or rail profile, and follow the load by
Hertz's scaling in between (:func:`cached_patch`).  So a profile piece carrying
part of a wheel's load gets the patch of its own curvatures and load, a flank
its own.  A single tread contact of the conical model gets the settled patch of
:func:`railstab.dynamics.simulation.contact_creep_law` (the cone-on-cylinder
Hertz ellipse; tests/dynamics/test_pair_patch.py).  With the wheelset's constant
f11..f33 (``"user"``) every link has the settled law.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L
from railstab.contact.kernels import broad_phase as B
from railstab.contact.kernels.bodies import Body, make_workspace
from railstab.contact.kernels.curvature import relative_curvatures
from railstab.contact.kernels.laws import contact_step_ws
from railstab.contact.kernels.linalg import cross
from railstab.creep.hertz import hertz_ellipse_kernel
from railstab.creep.kalker import creep_coefficients_kernel, kalker_coefficients_kernel
from railstab.creep.kinematics import creepages_kernel
from railstab.creep.laws import law_forces, scale_with_load
from railstab.creep.records import BodyMotion, ContactFrame, Creepage, Patch
from railstab.dynamics import events as E
from railstab.dynamics import outputs as O
from railstab.dynamics.records import Contacts, Field, Layout, Log, Pairs, Track, Wrench  # noqa: F401 (the records' home for callers)
from railstab.dynamics.rigid_body import free_rotation_inplace
from railstab.dynamics.rotation import yaw_roll_spin

#: The body state: time, pose, velocity, angular momentum and the unwrapped spin angle.
STATE = Layout("state", (
    Field("time", 1, "s", "time t"),
    Field("position", 3, "m", "centre of the axle, global"),
    Field("velocity", 3, "m/s", "its velocity"),
    Field("rotation", 9, "-", "rotation matrix Q body -> global, row major"),
    Field("momentum", 3, "N m s", "spatial angular momentum pi = Q I Q^T omega"),
    Field("spin", 1, "rad", "spin angle about the axle, unwrapped (time integral of the spin rate)"),
))

#: The body, its suspension to a frame moving at V, the run and the creep law.
MODEL = Layout("model", (
    Field("mass", 1, "kg", "m"),
    Field("inertia", 3, "kg m^2", "principal inertias I_x, I_y (axle), I_z"),
    Field("load", 1, "N", "downward load on the axle"),
    Field("gravity", 1, "m/s^2", "g"),
    Field("speed", 1, "m/s", "forward speed V"),
    Field("lateral_stiffness", 1, "N/m", "k_y"),
    Field("yaw_stiffness", 1, "N m/rad", "k_psi"),
    Field("time_step", 1, "s", "h"),
    Field("y_climb", 1, "m", "|y| beyond which a wheel has climbed its flange"),
    Field("y_fall", 1, "m", "|y| beyond which a wheel has left its tread"),
    Field("rise", 1, "m", "rise of a wheel above its settled height meaning derailment"),
    Field("z_ref", 1, "m", "settled height of the axle centre"),
    Field("half_spacing", 1, "m", "l, half the contact-point spacing"),
    Field("lateral_damping", 1, "N s/m", "c_y"),
    Field("yaw_damping", 1, "N m s/rad", "c_psi"),
    Field("bump_clearance", 1, "m", "lateral play before the bump stop acts"),
    Field("bump_stiffness", 1, "N/m", "bump-stop stiffness beyond the clearance (0: none)"),
    Field("tangential", 1, "-", "tangential law: TANGENTIAL_PENALTY or TANGENTIAL_CREEP"),
    Field("creep_law", 1, "-", "creep law code (railstab.creep.names.LAW_*)"),
    Field("friction", 1, "-", "friction coefficient mu of the creep law"),
    Field("creep_load", 1, "N", "normal force at which a, b and the f's are given"),
    Field("semi_axes", 2, "m", "contact-ellipse semi-axes a, b at creep_load"),
    Field("creep_coefficients", 4, "N, N, N m, N m^2", "f11, f22, f23, f33 at creep_load"),
    Field("follows_load", 1, "-", "1: a, b and the f's scale with the normal force (Hertz), 0: constant"),
    Field("creep_options", 4, "-", "options of the creep law (railstab.creep.laws)"),
    Field("vertical_stiffness", 1, "N/m", "k_z"),
    Field("vertical_damping", 1, "N s/m", "c_z"),
    Field("roll_stiffness", 1, "N m/rad", "k_phi"),
    Field("roll_damping", 1, "N m s/rad", "c_phi"),
    Field("z_frame", 1, "m", "axle height at which the vertical spring is unloaded"),
    Field("own_patch", 1, "-", "1: each pair's Hertz patch and Kalker coefficients from its own curvatures "
                               "and load (pair_patch), 0: the settled patch scaled with the load"),
    Field("reduced_modulus", 1, "Pa", "E* of the pairs' Hertz patches"),
    Field("shear_modulus", 1, "Pa", "G of the pairs' Kalker coefficients"),
    Field("poisson_ratio", 1, "-", "nu of Kalker's table"),
    Field("kalker_table", 240, "-", "Kalker's C11..C33 table, railstab.creep.kalker.kalker_table() flattened"),
    Field("hold_branch", 1, "-", "1: a loaded piece on an untouched stretch whose branch is held (H_BRANCH) "
                                 "keeps its point, no search from its geometric guess at this evaluation "
                                 "(contact_wrench, 'Branches'), 0: it searches"),
    Field("keep_same_point", 1, "-", "1: a piece's search that ends on its warm solve's point (within "
                                     "SAME_POINT) keeps the warm solve and its history (_own_contact), "
                                     "0: the search's solution may replace it"),
    Field("reach_warm_point", 1, "-", "1 (with keep_same_point): a piece's search ends once its Newton iterate "
                                      "has reached the warm solve's point (within SEARCH_REACH, _own_contact), "
                                      "0: it runs to its end"),
))

#: One row of the pair table per wheel-rail link (wheel part = body A, rail = body B, fixed).
PAIR = Layout("pair", (
    Field("t_wheel", 1, "m", "first guess: wheel profile parameter at y = 0"),
    Field("dt_wheel", 1, "-", "first guess: its derivative with respect to y"),
    Field("t_rail", 1, "m", "first guess: rail profile parameter"),
    Field("wheel", 1, "-", "wheel of the pair: WHEEL_LEFT or WHEEL_RIGHT"),
    Field("rail", 1, "-", "row of the pair's rail in the rail surfaces"),
    Field("role", 1, "-", "ROLE_TREAD or ROLE_FLANGE"),
    Field("window", 1, "m", "broad phase: solved while window < side * y < window_hi (side +1 left, -1 right)"),
    Field("piece", 1, "-", "1: one of several pieces of a wheel profile (see _no_own_contact), 0: not"),
    Field("window_hi", 1, "m", "upper end of the broad-phase window (+inf: none)"),
    Field("full_lo", 1, "m", "profile pieces: wheel parameter where the full contact stiffness starts"),
    Field("full_hi", 1, "m", "... and ends (see piece_weight; -inf / +inf: everywhere)"),
    Field("envelope", B.ENVELOPE_SIZE, "m", "broad phase: envelopes of the wheel part and its rail "
                                           "(railstab.contact.kernels.broad_phase; all 0: none, always solved)"),
))

#: One row per pair: its Hertz patch at reference curvatures (:func:`cached_patch`).
PATCH = Layout("patch", (
    Field("valid", 1, "-", "1: the row holds a patch, -1: no ellipse at this contact point, 0: empty"),
    Field("t_wheel", 1, "m", "wheel profile coordinate of the contact point at the reference"),
    Field("t_rail", 1, "m", "rail profile coordinate of the contact point at the reference"),
    Field("load", 1, "N", "normal force of the reference"),
    Field("semi_axes", 2, "m", "a, b at the reference"),
    Field("coefficients", 4, "N, N, N m, N m^2", "f11, f22, f23, f33 at the reference"),
))
#: Contact-point travel along the wheel or the rail profile [m] beyond which a pair's curvatures
#: and its Hertz patch are evaluated again (:func:`cached_patch`); below it the patch only
#: follows the load.
PATCH_TRAVEL = 1e-4

# Offsets the kernels read (numba folds these module-level ints into the code).
ST_T, ST_POS, ST_VEL = STATE["time"], STATE["position"], STATE["velocity"]
ST_Q, ST_PI, ST_SPIN = STATE["rotation"], STATE["momentum"], STATE["spin"]
STATE_SIZE = STATE.size

M_MASS, M_INERTIA, M_LOAD, M_GRAVITY = MODEL["mass"], MODEL["inertia"], MODEL["load"], MODEL["gravity"]
M_SPEED, M_DT, M_HALF = MODEL["speed"], MODEL["time_step"], MODEL["half_spacing"]
M_KY, M_CY, M_KPSI, M_CPSI = (MODEL["lateral_stiffness"], MODEL["lateral_damping"], MODEL["yaw_stiffness"],
                              MODEL["yaw_damping"])
M_KZ, M_CZ, M_KPHI, M_CPHI = (MODEL["vertical_stiffness"], MODEL["vertical_damping"], MODEL["roll_stiffness"],
                              MODEL["roll_damping"])
M_Z_FRAME, M_BUMP_CLEARANCE, M_BUMP_K = MODEL["z_frame"], MODEL["bump_clearance"], MODEL["bump_stiffness"]
M_Y_CLIMB, M_Y_FALL, M_RISE, M_Z_REF = MODEL["y_climb"], MODEL["y_fall"], MODEL["rise"], MODEL["z_ref"]
M_TANGENTIAL, M_CREEP_LAW, M_MU = MODEL["tangential"], MODEL["creep_law"], MODEL["friction"]
M_CREEP_N, M_CREEP_A, M_CREEP_F = MODEL["creep_load"], MODEL["semi_axes"], MODEL["creep_coefficients"]
M_CREEP_FOLLOWS, M_CREEP_OPT = MODEL["follows_load"], MODEL["creep_options"]
M_HOLD_BRANCH, M_KEEP_SAME, M_REACH = MODEL["hold_branch"], MODEL["keep_same_point"], MODEL["reach_warm_point"]
M_OWN_PATCH, M_ESTAR, M_SHEAR, M_NU = (MODEL["own_patch"], MODEL["reduced_modulus"], MODEL["shear_modulus"],
                                       MODEL["poisson_ratio"])
M_KALKER = MODEL["kalker_table"]
KALKER_SHAPE = (2, 3, 10, 4)  # railstab.creep.kalker.kalker_table(): branch, nu, g, C_ij
PA_VALID, PA_T_WHEEL, PA_T_RAIL, PA_LOAD = PATCH["valid"], PATCH["t_wheel"], PATCH["t_rail"], PATCH["load"]
PA_AXES, PA_F = PATCH["semi_axes"], PATCH["coefficients"]

P_T_WHEEL, P_DT_WHEEL, P_T_RAIL = PAIR["t_wheel"], PAIR["dt_wheel"], PAIR["t_rail"]
P_WHEEL, P_RAIL, P_ROLE, P_PIECE = PAIR["wheel"], PAIR["rail"], PAIR["role"], PAIR["piece"]
P_WINDOW, P_WINDOW_HI, P_FULL_LO, P_FULL_HI = PAIR["window"], PAIR["window_hi"], PAIR["full_lo"], PAIR["full_hi"]
P_ENVELOPE = PAIR["envelope"]

TANGENTIAL_PENALTY = 0  #: Coulomb-penalty law of railstab.contact (the paper's)
TANGENTIAL_CREEP = 1    #: creep law of railstab.creep at the master-master contact point

#: Local-solver budget of a profile piece's search for its own contact from the
#: geometric guess (Newton iterations per attempt, first-guess grid): the guess is
#: the rigid contact on the piece, where an own contact converges in 3-7 iterations
#: (measured); without one the search is abandoned early (most steps of such a piece).
PROBE_MAX_ITER = 12
PROBE_GRID = 2

#: Two solutions of a piece's local problem whose wheel points lie closer than this [m] are one
#: point: the solver's step tolerance is 1e-12 m (railstab.dynamics.contact_model.SOLVER_TOLERANCE),
#: and the force of a piece changes by its weight's slope (1 over the untouched stretch's length,
#: ~1 mm) times this, 1e-6 of its load, when two distinct points were so close (at a fold).
SAME_POINT = 1e-9

#: A piece's search from its geometric guess ends as soon as a Newton iterate lies within this
#: [m] of the warm solve's points, with a Newton step shorter than it (``model[M_REACH]``,
#: :func:`_own_contact`; :func:`railstab.contact.kernels.local_problem.newton_ws`, "Reach"): from
#: there Newton's iteration converges to the warm point (its error squares at each step, ~160 e^2
#: per metre measured on S1002/60E1: 1e-5 m, then 2e-8 m, then 6e-14 m), which the search would
#: then end on and leave to the warm solve (SAME_POINT).
SEARCH_REACH = 1e-5

#: Status of a profile piece whose local problem has no contact point on the piece
#: (its contact is on a neighbouring piece); -1 is "not solved" (broad phase).
NO_OWN_CONTACT = -2
#: Status of a pair whose clearance bound proved it apart (:func:`_proven_clear`): not solved.
PROVEN_CLEAR = -3
#: A pair is left unsolved when the lower bound on its vertical clearance exceeds this [m]
#: (:func:`railstab.contact.kernels.broad_phase.clearance_bound`).  The bound is evaluated at
#: the pose of the force evaluation itself, so no motion needs covering: the margin is a
#: reserve over the envelopes' own 1e-7 m slack, far below the penetrations under load
#: (N / eps_N ~ 45 um at 1e9 N/m).
CLEARANCE_MARGIN = 1e-5

WHEEL_LEFT, WHEEL_RIGHT = 0, 1
#: Roles: a tread part must always find its contact point (an intersection or a
#: non-contact stationary point is a solver failure); a flange part's contact is
#: the flange-contact event and its local problem may fail while it is separated.
ROLE_TREAD, ROLE_FLANGE = 0, 1

#: Pairs of the conical model (:mod:`railstab.dynamics.contact_model`): left tread,
#: left flank, right tread, right flank.
N_PAIRS = 4


@njit(cache=True)
def unpack_rotation(state):
    """Rotation matrix Q from the state vector (a view: writes go to the state)."""
    return state[ST_Q:ST_Q + 9].reshape(3, 3)


@njit(cache=True)
def _side(pair):
    """+1 for a pair of the left wheel, -1 for the right one."""
    return 1.0 if pair[P_WHEEL] == WHEEL_LEFT else -1.0


@njit(cache=True)
def _pair_needed(pair, y):
    """Broad phase: a pair is solved only when its wheel is within its window
    (the conical flank pairs: near flange contact; tread pairs: always, window -inf)."""
    offset = _side(pair) * y
    return offset > pair[P_WINDOW] and offset < pair[P_WINDOW_HI]


@njit(cache=True)
def _proven_clear(pair, pos, q, track, law):
    """Broad phase of a pair with envelopes: True when its wheel part is provably clear of its rail.

    The axle centre and direction are taken into the rails' frame and the lower bound
    of :func:`railstab.contact.kernels.broad_phase.clearance_bound` on the vertical
    clearance of the piece's possible contact points (points whose normal can be
    parallel to the rail's) compared with :data:`CLEARANCE_MARGIN`.  A clearance > 0
    excludes a penetrated solution of the local problem, so with the linear penalty
    law (force only at a negative gap) the pair carries no load at this evaluation;
    it is decided again at the next one, at its pose, so no motion within the step
    needs covering.  With the barrier law (force from a positive gap) no pair is skipped.
    """
    envelope = pair[P_ENVELOPE:P_ENVELOPE + B.ENVELOPE_SIZE]
    if envelope[B.E_ON] == 0.0 or law[L.L_NORMAL_LAW] != L.NORMAL_LINEAR:
        return False
    origin, rot = track.origin, track.rotation
    centre, axis = np.empty(3), np.empty(3)
    for i in range(3):
        centre[i] = (rot[0, i] * (pos[0] - origin[0]) + rot[1, i] * (pos[1] - origin[1])
                     + rot[2, i] * (pos[2] - origin[2]))
        axis[i] = rot[0, i] * q[0, 1] + rot[1, i] * q[1, 1] + rot[2, i] * q[2, 1]
    return B.clearance_bound(envelope, centre, axis, CLEARANCE_MARGIN) > CLEARANCE_MARGIN


@njit(cache=True)
def _leave_clear(k, contacts):
    """State of a pair the broad phase proved clear: no force, the tangential history reset
    as for a separated pair; the coordinates stay (a warm start, or NaN: the geometric guess)."""
    out, trial = contacts.out[k], contacts.trial[k]
    contacts.status[k] = PROVEN_CLEAR
    out[:L.GEOM_SIZE] = np.nan
    out[L.F_FORCE_A:] = 0.0
    out[L.F_STICK] = -1.0
    trial[:] = contacts.history[k]
    trial[L.H_VALID] = 0.0
    trial[L.H_GT:L.H_GT + 3] = 0.0
    trial[L.H_STEPS_VALID] = 0.0
    trial[L.H_BRANCH] = 0.0


@njit(cache=True)
def _no_own_contact(k, status, trial, coords):
    """A profile piece whose local problem found no valid contact point on the piece.

    Its contact point has jumped to another piece (out of range), or the piece has
    no contact point of its own any more: where the rigid contact jumps, the
    piece's deepest point merges with the shallowest point of the untouched
    stretch next to it and disappears (a fold: the local Newton does not converge
    or ends on the intersection curve).  No force, no tangential history, and the
    next solve restarts from the geometric guess, where the piece's own contact
    appears when the wheelset comes back.  Invalid input and a flipped normal stay
    solver failures; a wheel none of whose pieces is in contact is a loss of
    contact.  With a penalty law the load leaves the piece in one step with
    eps_N times its penetration at that moment (small when the untouched
    stretch's clearance exceeds N/eps_N; measured in tests/profiles).
    """
    s = status[k]
    if s == L.OUT_OF_RANGE or s == L.NOT_CONVERGED or s == L.INTERSECTION or s == L.NOT_A_CONTACT:
        status[k] = NO_OWN_CONTACT
        coords[k, :] = np.nan
        trial[k, :] = 0.0


@njit(cache=True)
def _smoothstep(u):
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return u * u * (3.0 - 2.0 * u)


@njit(cache=True)
def piece_weight(t, pair, wheel):
    """Contact-stiffness weight w(t) in [0, 1] of a profile piece at its contact point t [m].

    Notes
    -----
    1 on the stretch of the piece the rigid contact touches (``P_FULL_LO`` ..
    ``P_FULL_HI``), falling smoothly (C1, 3u^2 - 2u^3) to 0 at the piece's ends
    (``S_U1MIN``/``S_U1MAX`` of its surface), over the stretches the rigid contact
    never touches: a partition of the untouched stretch between neighbouring
    pieces.  The pair's normal and tangential forces are multiplied by w, i.e. its
    penalties are w eps_N, w eps_T.  A penalty contact reaches the untouched
    stretch only with a penetration of the order of N/eps_N (it vanishes in the
    rigid limit); there the load passes continuously from one piece to the next
    instead of jumping by eps_N g when the contact point leaves the piece.
    """
    lo, hi = wheel[L.S_U1MIN], wheel[L.S_U1MAX]
    if t < pair[P_FULL_LO]:
        return _smoothstep((t - lo) / (pair[P_FULL_LO] - lo))
    if t > pair[P_FULL_HI]:
        return _smoothstep((hi - t) / (hi - pair[P_FULL_HI]))
    return 1.0


@njit(cache=True)
def _own_contact(k, w, wheel_body, model, pairs, track, contacts, ws):
    """A piece whose contact point is on an untouched stretch: look for its own contact too.

    The local problem follows one point; on a piece whose point has moved onto an
    untouched stretch (weight w < 1: the neighbouring piece's penetration reaching
    over the cut) the piece's own contact on its touched stretch may have appeared
    meanwhile, deeper.  A short search from the geometric guess, with a fresh
    tangential history; the solution with the larger weighted normal force w N is
    kept, so the load changes continuously when the point changes.  With
    ``model[M_REACH]`` (and ``M_KEEP_SAME``) the search ends as soon as its Newton
    iterate has reached the warm solve's point (:data:`SEARCH_REACH`; status
    ``REACHED``): the point it would end on, where the warm solve is kept.

    ``wheel_body``: the piece's surface on the wheelset (:class:`Body`); ``ws``: the local
    solver's scratch (:func:`railstab.contact.kernels.bodies.make_workspace`).

    Returns
    -------
    float
        The weight of the kept solution.
    """
    pos, q = wheel_body.position, wheel_body.rotation
    pair, wheel, options = pairs.table[k], pairs.wheels[k], pairs.options
    scratch = np.zeros(7 + 2 * L.HISTORY_SIZE + L.OUT_SIZE)  # one allocation for the search's arrays
    x, zero = scratch[0:4], scratch[4:7]
    first_guess(pair, pos, q, x)
    fresh = scratch[7:7 + L.HISTORY_SIZE]
    alt_trial = scratch[7 + L.HISTORY_SIZE:7 + 2 * L.HISTORY_SIZE]
    alt_out = scratch[7 + 2 * L.HISTORY_SIZE:]
    max_iter, n_grid = options[L.O_MAX_ITER], options[L.O_NGRID]
    options[L.O_MAX_ITER], options[L.O_NGRID] = PROBE_MAX_ITER, PROBE_GRID
    reach = model[M_KEEP_SAME] != 0.0 and model[M_REACH] != 0.0
    if reach:  # the search ends where it reaches the warm point (status REACHED: kept below)
        options[L.O_REACH] = SEARCH_REACH
        for i in range(6):
            options[L.O_REACH_POINT + i] = contacts.out[k, L.G_PA + i]
    alt = contact_step_ws(wheel_body, _rail_body(track, pair, zero), x, options, pairs.law, (fresh, alt_trial),
                          alt_out, ws)
    options[L.O_MAX_ITER], options[L.O_NGRID] = max_iter, n_grid
    options[L.O_REACH] = 0.0
    if alt > L.PENETRATED:  # none found, or the warm point reached (REACHED)
        contacts.trial[k, L.H_BRANCH] = 1.0  # no other branch: held over the step (contact_wrench)
        return w
    if model[M_KEEP_SAME] != 0.0 and _distance(alt_out, contacts.out[k]) <= SAME_POINT:
        # the warm solve's own point: kept with its history (its Newton predictor's steps)
        contacts.trial[k, L.H_BRANCH] = 1.0
        return w
    alt_w = piece_weight(x[0], pair, wheel)
    if alt_w * alt_out[L.F_FN] <= w * contacts.out[k, L.F_FN]:
        return w
    contacts.coords[k, :] = x
    contacts.trial[k, :] = alt_trial
    contacts.out[k, :] = alt_out
    contacts.status[k] = alt
    return alt_w


@njit(cache=True)
def _distance(out_a, out_b):
    """Distance [m] between the wheel points (``G_PA``) of two output rows."""
    d0 = out_a[L.G_PA] - out_b[L.G_PA]
    d1 = out_a[L.G_PA + 1] - out_b[L.G_PA + 1]
    d2 = out_a[L.G_PA + 2] - out_b[L.G_PA + 2]
    return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True)
def _rail_body(track, pair, zero):
    """The rail of a pair as a contact body: fixed in the track's pose, at rest (``zero``:
    a zero 3-vector, allocated once per evaluation, not per pair)."""
    return Body(track.rails[int(pair[P_RAIL])], track.origin, track.rotation, zero, zero)


@njit(cache=True)
def _scale_forces(out, w):
    """Multiply the forces and moments of a pair's output row by w."""
    out[L.F_FN] *= w
    for i in range(3):
        out[L.F_FORCE_A + i] *= w
        out[L.F_MOMENT_A + i] *= w
        out[L.F_FORCE_B + i] *= w
        out[L.F_MOMENT_B + i] *= w
        out[L.F_FT + i] *= w


@njit(cache=True)
def first_guess(guess, pos, q, x):
    """Geometric start of a pair: wheel profile point guess[0] + guess[1] y at the
    wheel's lowest point (spin-dependent material angle), rail point guess[2] at x."""
    x[0] = guess[P_T_WHEEL] + guess[P_DT_WHEEL] * pos[1]
    x[1] = math.atan2(-q[2, 0], q[2, 2])
    x[2] = guess[P_T_RAIL]
    x[3] = pos[0]


@njit(cache=True)
def contact_wrench(state, omega, model, pairs, track, contacts, wrench):
    """:func:`contact_wrench_ws` with its own scratch of the local solver (same arguments, same result)."""
    contact_wrench_ws(state, omega, model, pairs, track, contacts, wrench, make_workspace())


@njit(cache=True)
def contact_wrench_ws(state, omega, model, pairs, track, contacts, wrench, ws):
    """Contact forces at the current state: every pair solved, forces summed.

    Parameters
    ----------
    state : ndarray (STATE.size,)
        The body state (:data:`STATE`).
    omega : ndarray (3,)
        Angular velocity of the wheelset, global [rad/s].
    model : ndarray (MODEL.size,)
        The model record (:data:`MODEL`).
    pairs : Pairs
        The wheel-rail links: pair table (:data:`PAIR`: wheel, rail, role,
        broad-phase window and geometric start, see :func:`first_guess`), wheel
        surfaces, local-solver options and contact law.
    track : Track
        The rail surfaces and their (fixed) pose.
    contacts : Contacts
        Per pair: coordinates (warm start in, solution out), the committed
        tangential history (read only here), its trial after this evaluation
        (commit it when the step is accepted), outputs and statuses (-1: not
        solved, outside its broad-phase window; ``NO_OWN_CONTACT``: a profile
        piece without a contact point of its own; ``PROVEN_CLEAR``: not solved, its
        clearance bound proved it apart, :func:`_proven_clear`).
    wrench : Wrench
        Output: resultant contact force [N] and moment about the axle centre [N m].
    ws : Workspace
        Scratch of the local solves (:func:`railstab.contact.kernels.bodies.make_workspace`),
        one for all pairs.

    Notes
    -----
    Each pair is one call of :func:`railstab.contact.kernels.laws.contact_step_ws`
    (local problem, penalty normal law, Coulomb-penalty tangential law); with
    the creep law (``model[M_TANGENTIAL]``) the contact law has no tangential
    penalty and :func:`creep_wrench` adds the creep forces.

    Branches.  A loaded profile piece whose point lies on an untouched stretch
    searches from its geometric guess for its own contact (:func:`_own_contact`);
    that search decides which of the piece's points carries its load.  When the
    search ends on the warm solve's own point or finds no contact (no other
    branch), the trial history notes it (``H_BRANCH`` = 1); committed, it holds
    the branch: at an evaluation with ``model[M_HOLD_BRANCH]`` = 1 such a piece
    does not search again and follows its warm start.  A caller taking several
    evaluations per step (the stages of a Runge-Kutta step) sets it after the
    step's first, so a branch the step's start found alone is not searched for
    within the step; a piece whose search found another point searches at every
    stage, and so does a piece without a warm start (holding it would delay the
    onset of its contact by up to a step).
    """
    pos = state[ST_POS:ST_POS + 3]
    vel = state[ST_VEL:ST_VEL + 3]
    q = unpack_rotation(state)
    table, options = pairs.table, pairs.options
    coords, trial, pair_out, status = contacts.coords, contacts.trial, contacts.out, contacts.status
    hold = model[M_HOLD_BRANCH] != 0.0
    zero = np.zeros(3)
    wrench.force[:] = 0.0
    wrench.torque[:] = 0.0
    for k in range(table.shape[0]):
        wheel = Body(pairs.wheels[k], pos, q, vel, omega)
        if not _pair_needed(table[k], pos[1]):
            status[k] = -1
            pair_out[k, :] = 0.0
            pair_out[k, L.F_STICK] = -1.0
            coords[k, :] = np.nan
            trial[k, :] = 0.0
            contacts.patch[k, PA_VALID] = 0.0
            continue
        # a pair penetrated at its last evaluation is solved (its bound would fail: no cost spent)
        if status[k] != L.PENETRATED and _proven_clear(table[k], pos, q, track, pairs.law):
            _leave_clear(k, contacts)
            continue
        probe = False
        if not math.isfinite(coords[k, 0]):
            first_guess(table[k], pos, q, coords[k])
            probe = table[k, P_PIECE] != 0.0
        if probe:  # a piece looking for its own contact: a short search from the guess
            max_iter, n_grid = options[L.O_MAX_ITER], options[L.O_NGRID]
            options[L.O_MAX_ITER], options[L.O_NGRID] = PROBE_MAX_ITER, PROBE_GRID
        rail = _rail_body(track, table[k], zero)
        status[k] = contact_step_ws(wheel, rail, coords[k], options, pairs.law, (contacts.history[k], trial[k]),
                                    pair_out[k], ws)
        if probe:
            options[L.O_MAX_ITER], options[L.O_NGRID] = max_iter, n_grid
        if table[k, P_PIECE] != 0.0:
            if status[k] > L.PENETRATED:
                _no_own_contact(k, status, trial, coords)
            else:
                w = piece_weight(coords[k, 0], table[k], pairs.wheels[k])
                if not hold:
                    trial[k, L.H_BRANCH] = 0.0
                if w < 1.0 and not (hold and contacts.history[k, L.H_BRANCH] != 0.0):
                    w = _own_contact(k, w, wheel, model, pairs, track, contacts, ws)
                _scale_forces(pair_out[k], w)
        if model[M_TANGENTIAL] == TANGENTIAL_CREEP and pair_out[k, L.F_FN] > 0.0:
            creep_wrench(wheel, rail, coords[k], model, pair_out[k], contacts.patch[k])
        if status[k] == L.SEPARATED or status[k] == L.PENETRATED:
            for i in range(3):
                wrench.force[i] += pair_out[k, L.F_FORCE_A + i]
                wrench.torque[i] += pair_out[k, L.F_MOMENT_A + i]


@njit(cache=True)
def pair_patch(wheel, rail, x, frame, normal_force, model):
    """Hertz patch and Kalker coefficients of one pair from its own curvatures and load.

    Parameters
    ----------
    wheel, rail : Body
        The pair's surfaces on their bodies (:class:`railstab.contact.kernels.bodies.Body`).
    x : ndarray (4,)
        The pair's solved convective coordinates.
    frame : tuple of ndarray (3,)
        (normal n from the rail into the wheel, rolling direction t1, t2 = n x t1).
    normal_force : float
        The pair's normal force N [N].
    model : ndarray (MODEL.size,)
        Reads E*, G, nu and Kalker's table (:data:`MODEL`).

    Returns
    -------
    ok : bool
        False when the relative curvatures do not close the gap (A or B <= 0: no
        Hertz ellipse) or N <= 0; the other values are then 0.
    a, b : float
        Semi-axes along t1 (rolling) and t2 [m].
    f11, f22, f23, f33 : float
        Kalker's coefficients [N, N, N m, N m^2].

    Notes
    -----
    The relative curvatures A <= B of the gap and the direction of A come from the
    principal curvatures of both surfaces at the contact point
    (:func:`railstab.contact.kernels.curvature.relative_curvatures`); the one whose
    direction is nearer t1 is the rolling one, A_x.  Then Hertz
    (:func:`railstab.creep.hertz.hertz_ellipse_kernel`, Johnson, Contact Mechanics,
    1985, §4.2), Kalker's C_ij at a/b (:func:`railstab.creep.kalker.kalker_coefficients_kernel`,
    Kalker 1990, Table E.3) and f11 = G a b C11, f22 = G a b C22,
    f23 = G (ab)^(3/2) C23, f33 = G (ab)^2 C33
    (:func:`railstab.creep.kalker.creep_coefficients_kernel`).
    """
    normal, t1, t2 = frame
    curvatures = np.empty(L.CURVATURE_SIZE)
    relative_curvatures(wheel, rail, x, normal, curvatures)
    along = 0.0
    across = 0.0
    for i in range(3):
        along += curvatures[L.C_AXIS_A + i] * t1[i]
        across += curvatures[L.C_AXIS_A + i] * t2[i]
    if abs(along) >= abs(across):
        curvature_x, curvature_y = curvatures[L.C_A], curvatures[L.C_B]
    else:
        curvature_x, curvature_y = curvatures[L.C_B], curvatures[L.C_A]
    if not (curvature_x > 0.0 and curvature_y > 0.0 and normal_force > 0.0):
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a, b, _, _ = hertz_ellipse_kernel(curvature_x, curvature_y, normal_force, model[M_ESTAR])
    table = model[M_KALKER:M_KALKER + 240].reshape(KALKER_SHAPE)
    c11, c22, c23, c33 = kalker_coefficients_kernel(a / b, model[M_NU], table)
    f11, f22, f23, f33 = creep_coefficients_kernel(a, b, model[M_SHEAR], c11, c22, c23, c33)
    return True, a, b, f11, f22, f23, f33


@njit(cache=True)
def cached_patch(wheel, rail, x, frame, normal_force, model, patch):
    """:func:`pair_patch` evaluated again only when the contact point has moved.

    Parameters: as :func:`pair_patch`; ``patch`` is the pair's row of
    ``Contacts.patch`` (:data:`PATCH`), read and updated.

    Notes
    -----
    The curvatures at the contact point change only as the point travels along the
    profiles; for fixed curvatures Hertz gives a, b ~ N^(1/3) and Kalker's C_ij
    depend on a/b only, so the patch at another load is the reference one scaled
    (:func:`railstab.creep.scale_with_load`, exact).  The pair's curvatures and
    patch are evaluated again when the wheel or rail profile coordinate of the
    contact point is more than :data:`PATCH_TRAVEL` from the reference (or there is
    no reference), also where the last evaluation gave no ellipse: between
    evaluations a pair costs a load scaling instead of ~3 us of curvatures, Hertz
    and Kalker, and the patch lags the curvatures by at most 0.1 mm of profile (the
    curvatures of a wheel or rail profile are those of its arcs or spline pieces,
    mostly constant over 0.1 mm).
    """
    if not normal_force > 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    moved = (patch[PA_VALID] == 0.0 or abs(x[0] - patch[PA_T_WHEEL]) > PATCH_TRAVEL
             or abs(x[2] - patch[PA_T_RAIL]) > PATCH_TRAVEL)
    if moved:
        ok, a, b, f11, f22, f23, f33 = pair_patch(wheel, rail, x, frame, normal_force, model)
        patch[PA_T_WHEEL], patch[PA_T_RAIL], patch[PA_LOAD] = x[0], x[2], normal_force
        if not ok:  # remembered too: a conformal stretch is not searched again at every step
            patch[PA_VALID] = -1.0
            return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        patch[PA_VALID] = 1.0
        patch[PA_AXES], patch[PA_AXES + 1] = a, b
        patch[PA_F], patch[PA_F + 1], patch[PA_F + 2], patch[PA_F + 3] = f11, f22, f23, f33
        return True, a, b, f11, f22, f23, f33
    if patch[PA_VALID] < 0.0:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    a, b, f11, f22, f23, f33 = scale_with_load(normal_force, patch[PA_LOAD], patch[PA_AXES], patch[PA_AXES + 1],
                                               patch[PA_F], patch[PA_F + 1], patch[PA_F + 2], patch[PA_F + 3])
    return True, a, b, f11, f22, f23, f33


@njit(cache=True)
def settled_patch(normal_force, model):
    """(a, b, f11, f22, f23, f33) of the model's settled creep law at ``normal_force`` [N]:
    the record's values, scaled with the load when ``model[M_CREEP_FOLLOWS]`` is 1."""
    a, b = model[M_CREEP_A], model[M_CREEP_A + 1]
    f11, f22, f23, f33 = model[M_CREEP_F], model[M_CREEP_F + 1], model[M_CREEP_F + 2], model[M_CREEP_F + 3]
    if model[M_CREEP_FOLLOWS] > 0.0:
        a, b, f11, f22, f23, f33 = scale_with_load(normal_force, model[M_CREEP_N], a, b, f11, f22, f23, f33)
    return a, b, f11, f22, f23, f33


@njit(cache=True)
def creep_forces(xi_x, xi_y, spin, normal_force, model):
    """(F_x, F_y, M_z) on the wheel from the creep law of ``model`` [N, N, N m].

    Notes
    -----
    The law is chosen by an integer code so that the time loop compiles once
    for every law; a, b and the coefficients follow the load (Hertz, a ~ N^(1/3))
    when ``model[M_CREEP_FOLLOWS]`` is 1 (:func:`railstab.creep.scale_with_load`).
    """
    a, b, f11, f22, f23, f33 = settled_patch(normal_force, model)
    options = model[M_CREEP_OPT:M_CREEP_OPT + 4]
    return law_forces(int(model[M_CREEP_LAW]), Creepage(xi_x, xi_y, spin),
                      Patch(normal_force, a, b, f11, f22, f23, f33), model[M_MU], model[M_SPEED], options)


@njit(cache=True)
def contact_frame(normal, t1, t2):
    """Rolling direction t1 (track x projected on the contact plane) and t2 = n x t1."""
    s = normal[0]
    t1[0], t1[1], t1[2] = 1.0 - s * normal[0], -s * normal[1], -s * normal[2]
    norm = math.sqrt(t1[0] ** 2 + t1[1] ** 2 + t1[2] ** 2)
    for i in range(3):
        t1[i] /= norm
    cross(normal, t1, t2)


@njit(cache=True)
def creep_wrench(wheel, rail, x, model, out, patch):
    """Add the creep forces of one pair to its output row ``out`` (layout ``F_*``).

    ``wheel``, ``rail``: the pair's surfaces on their bodies (:class:`Body`: the
    wheelset's pose and motion, the fixed rail); ``x``: its solved coordinates;
    ``patch``: its row of ``Contacts.patch`` (:func:`cached_patch`).

    Notes
    -----
    Creepages of the wheel's material point at its contact point p_A (G_PA,
    on the wheel surface: pure rolling is Omega = V / |p_A - axle|) relative to
    the fixed rail, in the contact frame (t1 rolling direction in the tilted
    contact plane, t2 = n x t1, n = G_N from the rail into the wheel),
    normalised by V (:func:`railstab.creep.creepages_kernel`):
    xi_x = v_rel.t1 / V, xi_y = v_rel.t2 / V, phi = omega.n / V.  The force
    F_x t1 + F_y t2 acts on the wheel at p = F_POINT (where the normal force
    acts: the midpoint of p_A and p_B), the spin moment M_z along n.  With
    ``model[M_OWN_PATCH]`` the law takes the pair's own Hertz patch and Kalker
    coefficients (:func:`pair_patch` through :func:`cached_patch`: the curvatures
    and the load of each pair change with the contact point), else the settled
    patch (:func:`settled_patch`); a pair whose curvatures give no ellipse falls
    back to it.
    """
    pos, vel, omega = wheel.position, wheel.velocity, wheel.angular_velocity
    n = out[L.G_N:L.G_N + 3]
    p = out[L.F_POINT:L.F_POINT + 3]
    vectors = np.empty(18)  # one allocation: t1, t2, a zero, the force, its moment, its arm
    t1, t2, zero, f, m, arm = (vectors[0:3], vectors[3:6], vectors[6:9], vectors[9:12], vectors[12:15],
                               vectors[15:18])
    zero[:] = 0.0
    contact_frame(n, t1, t2)
    xi_x, xi_y, spin = creepages_kernel(BodyMotion(vel, omega, pos), BodyMotion(zero, zero, zero),
                                        ContactFrame(out[L.G_PA:L.G_PA + 3], n, t1, t2), model[M_SPEED])
    ok = False
    if model[M_OWN_PATCH] > 0.0:
        ok, a, b, f11, f22, f23, f33 = cached_patch(wheel, rail, x, (n, t1, t2), out[L.F_FN], model, patch)
    if not ok:
        a, b, f11, f22, f23, f33 = settled_patch(out[L.F_FN], model)
    fx, fy, mz = law_forces(int(model[M_CREEP_LAW]), Creepage(xi_x, xi_y, spin),
                            Patch(out[L.F_FN], a, b, f11, f22, f23, f33), model[M_MU], model[M_SPEED],
                            model[M_CREEP_OPT:M_CREEP_OPT + 4])
    for i in range(3):
        f[i] = fx * t1[i] + fy * t2[i]
        out[L.F_FT + i] = f[i]
        out[L.F_FORCE_A + i] += f[i]
        out[L.F_FORCE_B + i] -= f[i]
        arm[i] = p[i] - pos[i]
    cross(arm, f, m)
    for i in range(3):
        out[L.F_MOMENT_A + i] += m[i] + mz * n[i]
    out[L.F_STICK] = -1.0


@njit(cache=True)
def yaw_rate(q, omega):
    """d psi/dt of Q = Rz(psi) Rx(phi) Ry(theta) from the angular velocity [rad/s].

    Notes
    -----
    omega = psi' e_z + phi' a + theta' b (a = Rz e_x, b = Q e_y the axle), so
    psi' = omega.(a x b) / (e_z.(a x b)) with a x b = (s_psi s_phi, -c_psi s_phi, c_phi).
    """
    yaw, roll, _ = yaw_roll_spin(q)
    sp, cp = math.sin(yaw), math.cos(yaw)
    sr, cr = math.sin(roll), math.cos(roll)
    return (omega[0] * sp * sr - omega[1] * cp * sr + omega[2] * cr) / cr


@njit(cache=True)
def roll_rate(q, omega):
    """d phi/dt of Q = Rz(psi) Rx(phi) Ry(theta): omega . (b x e_z) / (a . (b x e_z)) [rad/s].

    With a = Rz e_x and b = Q e_y (the axle) this is omega_x cos(psi) + omega_y sin(psi).
    """
    yaw, _, _ = yaw_roll_spin(q)
    return omega[0] * math.cos(yaw) + omega[1] * math.sin(yaw)


@njit(cache=True)
def suspension_lateral_force(y, vy, model):
    """Lateral suspension force on the wheelset [N]: spring, damper and bump stop.

    Notes
    -----
    Piecewise-linear characteristic: -k_y y - c_y y' - k_b (|y| - c_b) sign(y)
    for |y| > c_b (bump stop of stiffness k_b after the clearance c_b).
    """
    f = -model[M_KY] * y - model[M_CY] * vy
    excess = abs(y) - model[M_BUMP_CLEARANCE]
    if model[M_BUMP_K] > 0.0 and excess > 0.0:
        f -= math.copysign(model[M_BUMP_K] * excess, y)
    return f


@njit(cache=True)
def applied_wrench(state, omega, model, force, torque):
    """Add gravity, the constant load and the suspension to force/torque.

    The suspension connects the wheelset to a frame moving at V along the track
    centre line: lateral spring-damper with bump stop
    (:func:`suspension_lateral_force`), yaw spring-damper -k_psi psi - c_psi psi'
    about the vertical, vertical spring-damper -k_z (z - z_frame) - c_z z' and
    roll spring-damper -k_phi phi - c_phi phi' about the roll axis Rz(psi) e_x.
    """
    force[2] -= model[M_LOAD] + model[M_MASS] * model[M_GRAVITY]
    force[1] += suspension_lateral_force(state[ST_POS + 1], state[ST_VEL + 1], model)
    force[2] -= model[M_KZ] * (state[ST_POS + 2] - model[M_Z_FRAME]) + model[M_CZ] * state[ST_VEL + 2]
    q = unpack_rotation(state)
    yaw, roll, _ = yaw_roll_spin(q)
    torque[2] -= model[M_KPSI] * yaw + model[M_CPSI] * yaw_rate(q, omega)
    moment = model[M_KPHI] * roll + model[M_CPHI] * roll_rate(q, omega)
    torque[0] -= moment * math.cos(yaw)
    torque[1] -= moment * math.sin(yaw)


@njit(cache=True)
def angular_velocity(state, model):
    """Global angular velocity Q I^-1 Q^T pi [rad/s]."""
    q = unpack_rotation(state)
    w = np.empty(3)
    for i in range(3):
        w[i] = (q[0, i] * state[ST_PI] + q[1, i] * state[ST_PI + 1]
                + q[2, i] * state[ST_PI + 2]) / model[M_INERTIA + i]
    omega = np.empty(3)
    for r in range(3):
        omega[r] = q[r, 0] * w[0] + q[r, 1] * w[1] + q[r, 2] * w[2]
    return omega


@njit(cache=True)
def _axle_rate(state, model):
    """Spin rate: the angular velocity's component along the axle (body y) [rad/s]."""
    q = unpack_rotation(state)
    return (q[0, 1] * state[ST_PI] + q[1, 1] * state[ST_PI + 1]
            + q[2, 1] * state[ST_PI + 2]) / model[M_INERTIA + 1]


@njit(cache=True)
def _kick(state, model, force, torque, h):
    """Half-step velocity and momentum update (x velocity stays prescribed)."""
    for i in (1, 2):
        state[ST_VEL + i] += h * force[i] / model[M_MASS]
    for i in range(3):
        state[ST_PI + i] += h * torque[i]


@njit(cache=True)
def _drift(state, model, h):
    """Position and orientation update over h (spin angle with the mid-step spin rate)."""
    state[ST_SPIN] += h * _axle_rate(state, model)
    for i in range(3):
        state[ST_POS + i] += h * state[ST_VEL + i]
    free_rotation_inplace(unpack_rotation(state), state[ST_PI:ST_PI + 3],
                          model[M_INERTIA:M_INERTIA + 3], h)
    state[ST_T] += h


@njit(cache=True)
def total_wrench(state, model, pairs, track, contacts, wrench):
    """Contact plus applied forces at the current state (arguments of :func:`contact_wrench`)."""
    omega = angular_velocity(state, model)
    contact_wrench(state, omega, model, pairs, track, contacts, wrench)
    applied_wrench(state, omega, model, wrench.force, wrench.torque)


@njit(cache=True)
def _failed(status, pairs):
    """A local problem without a valid solution: any pair not converged, with invalid
    input or a flipped normal; a tread part stuck on an intersection or at a
    stationary point that is not a contact."""
    for k in range(status.shape[0]):
        s = status[k]
        if s == L.NOT_CONVERGED or s == L.INVALID_INPUT or s == L.NORMAL_FLIPPED:
            return True
        if pairs[k, P_ROLE] == ROLE_TREAD and (s == L.INTERSECTION or s == L.NOT_A_CONTACT):
            return True
    return False


@njit(cache=True)
def detect_pair_events(state, model, status, pairs, events):
    """Flag this step's events in ``events`` (N_EVENTS,) (1 = occurred).

    Loss of contact: a wheel none of whose pairs is penetrated; flange contact:
    a penetrated pair of flange role (``pairs`` is the pair table, ``P_*``).
    """
    events[:] = 0.0
    total = 0.0
    for v in state:
        total += v
    if not math.isfinite(total):
        events[E.EVENT_NON_FINITE] = 1.0
        return
    if _failed(status, pairs):
        events[E.EVENT_SOLVER_FAILURE] = 1.0
    left, right = False, False
    for k in range(status.shape[0]):
        if status[k] == L.PENETRATED:
            if pairs[k, P_WHEEL] == WHEEL_LEFT:
                left = True
            else:
                right = True
            if pairs[k, P_ROLE] == ROLE_FLANGE:
                events[E.EVENT_FLANGE_CONTACT] = 1.0
    if not (left and right):
        events[E.EVENT_LOSS_OF_CONTACT] = 1.0
    y = abs(state[ST_POS + 1])
    q = unpack_rotation(state)
    rise = state[ST_POS + 2] - model[M_Z_REF] + abs(q[2, 1]) * model[M_HALF]
    if y > model[M_Y_CLIMB] or y > model[M_Y_FALL] or rise > model[M_RISE]:
        events[E.EVENT_DERAILMENT] = 1.0


@njit(cache=True)
def write_row(state, model, pair_out, row):
    """One output row: body columns, then :data:`~railstab.dynamics.outputs.PAIR_FIELDS`
    per pair (layout :func:`railstab.dynamics.outputs.columns_for`); pairs beyond
    the row's length are not written."""
    q = unpack_rotation(state)
    yaw, roll, _ = yaw_roll_spin(q)
    omega = angular_velocity(state, model)
    row[0] = state[ST_T]
    row[1], row[2] = state[ST_POS + 1], state[ST_POS + 2]
    row[3], row[4], row[5] = roll, yaw, state[ST_SPIN]
    row[6], row[7] = state[ST_VEL + 1], state[ST_VEL + 2]
    row[8], row[9], row[10] = omega[0], omega[1], omega[2]
    row[11] = omega[0] * q[0, 1] + omega[1] * q[1, 1] + omega[2] * q[2, 1]
    pos = state[ST_POS:ST_POS + 3]
    n_pairs = min(pair_out.shape[0], (row.shape[0] - O.N_BODY) // O.N_PAIR_FIELDS)
    for k in range(n_pairs):
        j = O.N_BODY + O.N_PAIR_FIELDS * k
        out = pair_out[k]
        row[j] = out[L.F_FN]
        for i in range(3):
            row[j + 1 + i] = out[L.F_FT + i]
            row[j + 4 + i] = out[L.F_POINT + i]
        row[j + 7] = out[L.G_GAP] if out[L.F_FN] > 0.0 else np.nan
        row[j + 8] = out[L.F_STICK]
        # axial body coordinate of the wheel's contact point (profile coordinate)
        a = 0.0
        for i in range(3):
            a += q[i, 1] * (out[L.G_PA + i] - pos[i])
        row[j + 9] = a if out[L.F_FN] > 0.0 else np.nan


@njit(cache=True)
def run_steps(state, model, pairs, track, contacts, wrench, n_steps, log):
    """Advance ``n_steps`` steps; write a row of ``log.rows`` every ``log.stride`` steps.

    ``wrench`` must hold the wrench of the current state on entry (from
    :func:`total_wrench`) and holds that of the final state on return.  The
    first time of each event goes to ``log.event_times`` (-1 = not yet); an
    event of ``log.stop_mask`` ends the run.

    Returns
    -------
    (int, int, int)
        The event code that stopped the run (0: none), steps done, rows written.
    """
    h = model[M_DT]
    events = np.zeros(E.N_EVENTS)
    rows = 0
    speed = model[M_SPEED]
    force, torque = wrench.force, wrench.torque
    out, row0, stride = log.rows, log.first_row, log.stride
    predicted = np.empty_like(state)
    for n in range(n_steps):
        _kick(state, model, force, torque, 0.5 * h)
        state[ST_VEL] = speed
        _drift(state, model, h)
        # the forces at the new pose see the step-end velocities predicted with the
        # last forces (v_n+1/2 + h/2 F_n / m): the velocity-dependent forces (damping,
        # creep) then carry an O(h^2) error instead of the half-step lag's O(h)
        predicted[:] = state
        _kick(predicted, model, force, torque, 0.5 * h)
        total_wrench(predicted, model, pairs, track, contacts, wrench)
        _kick(state, model, force, torque, 0.5 * h)
        contacts.history[:, :] = contacts.trial
        detect_pair_events(state, model, contacts.status, pairs.table, events)
        stop = 0
        for code in range(1, E.N_EVENTS):
            if events[code] > 0.0:
                if log.event_times[code] < 0.0:
                    log.event_times[code] = state[ST_T]
                if log.stop_mask[code] > 0.0 and stop == 0:
                    stop = code
        if (n + 1) % stride == 0 or stop != 0:
            if row0 + rows < out.shape[0]:
                write_row(state, model, contacts.out, out[row0 + rows])
                rows += 1
        if stop != 0:
            return stop, n + 1, rows
    return 0, n_steps, rows
