"""Compiled wheel-rail link of the vehicle model by master-surface to master-surface contact.

The second link kind of :mod:`railstab.dynamics.multibody_kernels` (the first: the
tabulated contact zones of :func:`~railstab.dynamics.multibody_kernels.link_forces`).
Every wheelset of the vehicle carries the contact pairs of the single 3D wheelset on
real profiles (:func:`railstab.dynamics.profiled.profiled_pairs`: per wheel the pieces
of its profile between the rigid contact's jumps, each a surface of revolution against
its rail's extruded head), and each wheelset's pairs are solved by the 3D wheelset's
own contact evaluation, :func:`railstab.dynamics.kernel.contact_wrench` (broad phase,
the local problem of :mod:`railstab.contact.kernels`, the linear normal penalty with
damping, the pieces' stiffness weights, and the creep law at each contact point with
its own Hertz patch or the given one).  Nothing of the contact is computed here: this
module places each wheelset's pose and motion into the 3D wheelset's state record,
hands it the wheelset's rows of the contact state, and adds the resultant to the body.

Frames.  The bodies' poses are in the vehicle frame, which moves along the straight
track at V; the rails are extrusions along x, invariant along the track, so they can
stand in the vehicle frame while the wheels' velocities are their velocities over the
ground (V + x' forwards), as in the zones' link.  The wheelset's rotation is its axle
frame without the spin: a wheel's convective angle then stays at its lowest point
(the surfaces of revolution do not change with the spin), and the spin enters the
angular velocity the creep law reads, Omega = V / r0 about the axle.

History.  Each pair's local coordinates (the warm start of its Newton iteration) and
its tangential history are state kept between steps, as in the 3D wheelset: every
evaluation writes a trial history, and :func:`commit_history` makes it the committed
one at an accepted state (the first evaluation of each Runge-Kutta step).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from railstab.contact.kernels import layout as L
from railstab.contact.kernels.bodies import make_workspace
from railstab.creep.kinematics import creepages_kernel
from railstab.creep.records import BodyMotion, ContactFrame
from railstab.dynamics import kernel as K
from railstab.dynamics.records import Contacts, Pairs, Track, Wrench


class MasterLinks(NamedTuple):
    """The master-master wheel-rail links of a vehicle: the same pairs on every wheelset.

    body (nw,) int64 the wheelsets' bodies (none: the vehicle runs on the zones' link);
    table (P, PAIR.size), wheels (P, S), options (OPTIONS_SIZE,) the pair table, wheel
    surfaces and local-solver options of one wheelset (:class:`railstab.dynamics.records.Pairs`);
    laws (nw, LAW_SIZE) each wheelset's contact law (penalty and damping follow its load
    and mass); rails (2, S), origin (3,), rotation (3, 3) the rails and their pose
    (:class:`railstab.dynamics.records.Track`); coords (nw P, 4), history, trial
    (nw P, HISTORY_SIZE), out (nw P, OUT_SIZE), status (nw P,) int64, patch
    (nw P, PATCH.size) the contact state of every pair (:class:`railstab.dynamics.records.Contacts`);
    model (MODEL.size,) the 3D wheelset's model record holding the creep law (its speed
    is written at each call); slot (P, 2) int64 each pair's wheel (0 left, 1 right) and
    its column in the contact log; geometry (2,) the lateral limit |y| beyond which a
    wheelset has left the range of its contact table [m] and the taping-line half
    spacing that turns a wheel point into its profile coordinate [m]; state
    (STATE.size,) scratch; logging (2,): [0] 1 when an evaluation writes the contact
    log, [1] 1 when :func:`railstab.dynamics.multibody_kernels.integrate` has it written
    only at the evaluations it records (the first of each recorded step; the default),
    0 at every evaluation (each Runge-Kutta stage; kept to measure what that costs);
    rules (4,): the rules of :func:`begin_stage`, [0] 1 when the pieces' branches
    are held within a step, [1] 1 when the stages' Newton starts are extrapolated from
    the committed coordinates, [2] 1 when a piece's search that ends on its warm point
    keeps the warm solve, [3] 1 when that search ends as soon as it reaches the warm
    point (0, 1, 1, 1: the default, :data:`railstab.dynamics.master_links.RULES`).
    """

    body: np.ndarray
    table: np.ndarray
    wheels: np.ndarray
    options: np.ndarray
    laws: np.ndarray
    rails: np.ndarray
    origin: np.ndarray
    rotation: np.ndarray
    coords: np.ndarray
    history: np.ndarray
    trial: np.ndarray
    out: np.ndarray
    status: np.ndarray
    patch: np.ndarray
    model: np.ndarray
    slot: np.ndarray
    geometry: np.ndarray
    state: np.ndarray
    logging: np.ndarray
    rules: np.ndarray


def no_master_links() -> MasterLinks:
    """Empty :class:`MasterLinks` (no wheelset): a vehicle on the zones' link.  Its arrays have
    the types of a filled one, so both kinds run on one compiled right-hand side."""
    return MasterLinks(np.zeros(0, dtype=np.int64), np.zeros((0, K.PAIR.size)), np.zeros((0, L.S_DATA)),
                       np.zeros(L.OPTIONS_SIZE), np.zeros((0, L.LAW_SIZE)), np.zeros((0, L.S_DATA)), np.zeros(3),
                       np.eye(3), np.zeros((0, 4)), np.zeros((0, L.HISTORY_SIZE)), np.zeros((0, L.HISTORY_SIZE)),
                       np.zeros((0, L.OUT_SIZE)), np.zeros(0, dtype=np.int64), np.zeros((0, K.PATCH.size)),
                       np.zeros(K.MODEL.size), np.zeros((0, 2), dtype=np.int64), np.zeros(2),
                       np.zeros(K.STATE_SIZE), np.ones(2), np.zeros(4))


@njit(cache=True)
def _pose_into(work, i, speed, spin, state, omega):
    """The 3D wheelset's state record of body ``i``: centre, velocity over the ground, axle frame;
    ``omega`` its angular velocity with the spin ``spin`` [rad/s] about the axle."""
    for k in range(3):
        state[K.ST_POS + k] = work.centre[i, k]
        state[K.ST_VEL + k] = work.velocity[i, k]
        omega[k] = work.angular[i, k] + spin * work.rotation[i, k, 1]
        for j in range(3):
            state[K.ST_Q + 3 * k + j] = work.rotation[i, k, j]
    state[K.ST_VEL] += speed


@njit(cache=True)
def _log_pair(out, centre, rotation, velocity, omega, speed, taping, entry):
    """One pair's row of the contact log (columns of :data:`multibody_kernels.LOG_COLUMNS`)."""
    entry[:] = 0.0
    fn = out[L.F_FN]
    if not fn > 0.0:
        return
    n = out[L.G_N:L.G_N + 3]
    t1, t2 = np.empty(3), np.empty(3)
    K.contact_frame(n, t1, t2)
    p, pa = out[L.F_POINT:L.F_POINT + 3], out[L.G_PA:L.G_PA + 3]
    force, moment = out[L.F_FORCE_A:L.F_FORCE_A + 3], out[L.F_MOMENT_A:L.F_MOMENT_A + 3]
    ft = out[L.F_FT:L.F_FT + 3]
    # the spin moment: what the force at p leaves of the moment about the centre, along n
    r0, r1, r2 = p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]
    m0 = moment[0] - (r1 * force[2] - r2 * force[1])
    m1 = moment[1] - (r2 * force[0] - r0 * force[2])
    m2 = moment[2] - (r0 * force[1] - r1 * force[0])
    zero = np.zeros(3)
    xi_x, xi_y, spin = creepages_kernel(BodyMotion(velocity, omega, centre), BodyMotion(zero, zero, zero),
                                        ContactFrame(pa, n, t1, t2), speed)
    entry[0] = fn
    entry[1] = ft[0] * t1[0] + ft[1] * t1[1] + ft[2] * t1[2]
    entry[2] = ft[0] * t2[0] + ft[1] * t2[1] + ft[2] * t2[2]
    entry[3] = m0 * n[0] + m1 * n[1] + m2 * n[2]
    entry[4], entry[5], entry[6] = xi_x, xi_y, spin
    entry[7], entry[8], entry[9] = force[1], force[2], pa[1]
    entry[10] = -out[L.G_GAP]
    # the wheel point's axial coordinate in the axle frame, as the profile's lateral coordinate
    axial = (rotation[0, 1] * (pa[0] - centre[0]) + rotation[1, 1] * (pa[1] - centre[1])
             + rotation[2, 1] * (pa[2] - centre[2]))
    entry[13] = (axial if axial > 0.0 else -axial) - taping


@njit(cache=True)
def master_link_forces(master, bodies, work, speed, log):
    """Add every wheelset's master-master wheel-rail forces and moments (track frame) to ``work``.

    Per wheelset one call of :func:`railstab.dynamics.kernel.contact_wrench` on its rows of
    the contact state (warm start and trial history written); ``log`` (nw, 2, columns,
    NLOG) gets each pair's contact (:func:`_log_pair`) in its wheel's column ``slot[k, 1]``
    when ``master.logging[0]`` is 1 (else it keeps what it holds).

    Returns the largest |y| of a wheelset beyond ``master.geometry[0]`` (0 when all are
    inside): the caller's derailment test, as for the zones.
    """
    table, wheels, options, laws = master.table, master.wheels, master.options, master.laws
    track = Track(master.rails, master.origin, master.rotation)
    model, state, slot = master.model, master.state, master.slot
    coords, history, trial, out, status, patch = (master.coords, master.history, master.trial, master.out,
                                                  master.status, master.patch)
    limit, taping = master.geometry[0], master.geometry[1]
    logging = master.logging[0] > 0.0
    model[K.M_SPEED] = speed
    count = table.shape[0]
    omega = np.empty(3)
    velocity = np.empty(3)
    wrench = Wrench(np.zeros(3), np.zeros(3))
    ws = make_workspace()  # the local solver's scratch, for every pair of every wheelset
    outside = 0.0
    for w in range(master.body.shape[0]):
        i = master.body[w]
        _pose_into(work, i, speed, bodies.spin[i] * speed, state, omega)
        a, b = w * count, (w + 1) * count
        contacts = Contacts(coords[a:b], history[a:b], trial[a:b], out[a:b], status[a:b], patch[a:b])
        K.contact_wrench_ws(state, omega, model, Pairs(table, wheels, options, laws[w]), track, contacts, wrench, ws)
        for k in range(3):
            work.forces[i, k] += wrench.force[k]
            work.moments[i, k] += wrench.torque[k]
            velocity[k] = state[K.ST_VEL + k]
        if logging:
            log[w, :, :, :] = 0.0
            for k in range(count):
                _log_pair(out[a + k], work.centre[i], work.rotation[i], velocity, omega, speed, taping,
                          log[w, slot[k, 0], slot[k, 1]])
        y = abs(work.centre[i, 1])
        if y > limit:
            outside = max(outside, y)
    return outside


@njit(cache=True)
def begin_stage(master, fraction, first):
    """Set the link up for the next evaluation: a Runge-Kutta stage ``fraction`` of a step
    [-] after the last committed state, ``first`` the step's first evaluation.

    With ``rules[1]`` the local solves start from the committed coordinates
    extrapolated to the stage (``O_STAGE``, :func:`railstab.contact.kernels.laws.predict_coordinates`;
    only Newton's start changes), else from the previous stage's solution
    extrapolated by a whole step.  With ``rules[0]`` the pieces search from their
    geometric guesses only at the step's first evaluation and hold their branches at
    the others (``M_HOLD_BRANCH``, :func:`railstab.dynamics.kernel.contact_wrench`,
    "Branches"): a switching rule at the step boundaries, under which the
    right-hand side is smooth within each step, as the Runge-Kutta order needs.  With
    ``rules[2]`` a piece's search that ends on the point of its warm solve keeps the
    warm solve with its history (``M_KEEP_SAME``: the same point within the solver's
    tolerance, and the history's steps keep the Newton predictor going).  With ``rules[3]``
    (and ``rules[2]``) that search ends as soon as its Newton iterate has reached the warm
    point (``M_REACH``, :data:`railstab.dynamics.kernel.SEARCH_REACH`).
    """
    master.options[L.O_STAGE] = fraction if master.rules[1] > 0.0 else 0.0
    master.model[K.M_HOLD_BRANCH] = 1.0 if master.rules[0] > 0.0 and not first else 0.0
    master.model[K.M_KEEP_SAME] = master.rules[2]
    master.model[K.M_REACH] = master.rules[3]


@njit(cache=True)
def commit_history(master):
    """Make every pair's trial history (of the last evaluation) the committed one."""
    master.history[:, :] = master.trial


def pair_statuses(master: MasterLinks) -> np.ndarray:
    """Statuses (nw, P) of every wheelset's pairs at the last evaluation (layout and
    :mod:`railstab.dynamics.kernel` codes)."""
    return master.status.reshape(master.body.size, -1).copy()


__all__ = ["MasterLinks", "begin_stage", "commit_history", "master_link_forces", "no_master_links", "pair_statuses"]
