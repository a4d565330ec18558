"""The master-master link's savings leave the vehicle's motion as it was.

The savings (:func:`railstab.dynamics.master_links.set_savings`): the broad phase's
normals' test on finer angle tables (a profile piece beside a contact-point jump proven
clear instead of searched from its geometric guess at every evaluation), the contact
log written only at the evaluations a run records, the Runge-Kutta stages' Newton starts
extrapolated from the committed coordinates, a piece's search that ends on its warm
point keeping the warm solve, that search ending where it reaches the warm point, and
the pieces' branches held within a step.  Reference:
the same vehicle, state and contact state with them switched off (the link as it was),
in the same process; for the branches, which change the motion, the time step's own
error (the same run at half the step).
"""

from __future__ import annotations

import numpy as np
import pytest

from railstab.contact.kernels import layout as L
from railstab.contact.kernels.laws import contact_step
from railstab.dynamics import kernel as K
from railstab.dynamics.master_links import reset, set_savings
from railstab.dynamics.multibody import (
    equilibrium,
    offset_state,
    simulate,
    vehicle_system,
)
from railstab.dynamics.multibody_kernels import Recorder, integrate
from railstab.dynamics.multibody_params import MultibodyParams
from railstab.params import load_config

SPEED = 60.0
DURATION = 0.5
#: The savings that came with the stage rules, off: the link as the finer angles' and the
#: log's tests compare it.
STAGE_RULES_OFF = dict(step_branches=False, stage_starts=False, same_point=False, search_reach=False)
#: The local solver's step tolerance [m] (railstab.dynamics.contact_model.SOLVER_TOLERANCE).
TOLERANCE = 1e-12


@pytest.fixture(scope="module")
def car():
    """dtu-car on S1002/60E1 1:40, master-master pairs, Polach: the hunting run of
    benchmarks/bench_vehicle.py (3 mm on the front wheelset at 60 m/s)."""
    params = MultibodyParams(creep_law="polach", contact="master_master")
    system = vehicle_system(load_config("dtu-car"), params)
    return system, offset_state(system, equilibrium(system, SPEED), 3e-3, [0]), params.time_step


def _run(system, state, step, **savings):
    set_savings(system.model.master, **savings)
    try:
        return simulate(system, state, SPEED, DURATION, step, output_step=1e-3)
    finally:
        set_savings(system.model.master)


@pytest.mark.slow
def test_savings_leave_the_hunting_run(car):
    """0.5 s of the hunting car with and without the savings.

    A piece the finer angles prove clear has no penetrated solution (tests/profiles:
    the local solver from a grid of starts finds none), so it carries no force either way,
    and its next solve starts from the same geometric guess as after a search that found
    nothing; the log is written at the same recorded evaluations.  So both runs solve the
    same local problems from the same starts.  Bound: were the contact points only alike
    to the solver's step tolerance, each of a wheelset's P pairs could differ by eps_N x tol
    of force, which moves the wheelset (mass m) by at most P eps_N tol T^2 / (2 m) and
    changes its velocity by P eps_N tol T / m over the run's T = 0.5 s; the normal forces
    of the log by eps_N (tol + that displacement).  Measured: identical to the bit.
    """
    system, state, step = car
    new = _run(system, state, step, **STAGE_RULES_OFF)
    old = _run(system, state, step, finer_angles=False, output_log=False, **STAGE_RULES_OFF)
    assert new.status == old.status == "completed"
    master = system.model.master
    pairs = master.table.shape[0]
    penalty = float(master.laws[:, L.L_EPS_N].max())
    mass = min(float(system.model.bodies.mass[i]) for i in master.body)
    force = pairs * penalty * TOLERANCE
    moved, rate = force * DURATION**2 / (2.0 * mass), force * DURATION / mass
    nb = system.body_count
    translations = np.array([6 * i + k for i in range(nb) for k in range(3)])
    assert np.max(np.abs(new.states[:, translations] - old.states[:, translations])) <= moved
    assert np.max(np.abs(new.states[:, 6 * nb + translations] - old.states[:, 6 * nb + translations])) <= rate
    loads_new, loads_old = new.contacts[..., 0], old.contacts[..., 0]
    assert np.max(np.abs(loads_new - loads_old)) <= penalty * (TOLERANCE + moved)
    assert np.ptp(new.coordinate("wheelset 1.y")) > 4e-3  # hunting: the tread's jumps are crossed


def _steps(system, state, step, steps, savings, seen):
    """Advance ``steps`` steps one at a time with ``savings``; ``seen(master)`` after each
    (the link holds the step's last evaluation, the fourth Runge-Kutta stage)."""
    master = system.model.master
    set_savings(master, **savings)
    reset(master)
    current = state.copy()
    try:
        for _ in range(steps):
            recorder = Recorder(np.zeros((1, current.size)), np.zeros((1,) + system.model.links.log.shape), 1,
                                np.zeros(2, dtype=np.int64))
            integrate(system.model, current, np.full(1, SPEED), step, recorder)
            seen(master)
    finally:
        set_savings(master)
    return current


def _statuses(system, state, step, steps, **savings):
    """Counts of the pairs' statuses at the last evaluation of each of ``steps`` steps."""
    counts = {}

    def count(master):
        for code in master.status:
            counts[int(code)] = counts.get(int(code), 0) + 1

    _steps(system, state, step, steps, savings, count)
    return counts


def test_finer_angles_prove_pieces_clear_that_were_searched(car):
    """Over the first 0.1 s of the hunting run the finer angles turn most evaluations of a
    piece without a contact of its own (searched from its guess at ~40 Newton iterations)
    into pieces proven clear (no search); the loaded pieces are the same."""
    system, state, step = car
    steps = round(0.1 / step)
    old = _statuses(system, state, step, steps, finer_angles=False, **STAGE_RULES_OFF)
    new = _statuses(system, state, step, steps, **STAGE_RULES_OFF)
    assert new.get(L.PENETRATED, 0) == old.get(L.PENETRATED, 0)
    searched_old, searched_new = old.get(K.NO_OWN_CONTACT, 0), new.get(K.NO_OWN_CONTACT, 0)
    assert searched_old > 0
    assert searched_new < 0.5 * searched_old
    assert new.get(K.PROVEN_CLEAR, 0) + searched_new == old.get(K.PROVEN_CLEAR, 0) + searched_old


def test_thin_log_is_the_full_log_at_the_recorded_evaluations(car):
    """The contact log of a run equals the one written at every evaluation, row by row."""
    system, state, step = car
    thin = simulate(system, state, SPEED, 0.02, step, output_step=4 * step)
    set_savings(system.model.master, output_log=False)
    try:
        full = simulate(system, state, SPEED, 0.02, step, output_step=4 * step)
    finally:
        set_savings(system.model.master)
    assert system.model.master.logging[0] == 1.0  # an evaluation after a run writes the log
    np.testing.assert_array_equal(thin.contacts, full.contacts)
    np.testing.assert_array_equal(thin.states, full.states)


def _iterations(system, state, step, steps, **savings):
    """Mean Newton iterations of a loaded pair's solve at the last stage of each step."""
    total = [0.0, 0]

    def count(master):
        loaded = master.status == L.PENETRATED
        total[0] += float(master.out[loaded, L.G_ITER].sum())
        total[1] += int(loaded.sum())

    _steps(system, state, step, steps, savings, count)
    return total[0] / total[1]


def test_stage_starts_leave_one_newton_iteration(car):
    """Started from the committed coordinates extrapolated to the stage (a parabola through
    three committed points: off the stage's solution by O(h^2) of the stage's own state,
    ~1e-7 m, inside the quadratic-convergence test's sqrt(tol x size)), a loaded piece's
    solve converges at its first iteration, where the previous stage's solution
    extrapolated by a whole step started it a step's motion off (two to four).  The
    pieces on an untouched stretch keep that start only when their search, finding the
    warm point again, leaves them their history (``same_point``)."""
    system, state, step = car
    steps = round(0.05 / step)
    old = _iterations(system, state, step, steps, step_branches=False, stage_starts=False, same_point=False)
    starts = _iterations(system, state, step, steps, step_branches=False, same_point=False)
    new = _iterations(system, state, step, steps, step_branches=False)
    assert new < 1.5 < 2.0 < old
    assert new < starts


def _translations(system):
    nb = system.body_count
    return np.array([6 * i + k for i in range(nb) for k in range(3)])


def test_exact_stage_savings_stay_within_the_solver_tolerance(car):
    """The stage starts and the kept warm point change only Newton's start: over 0.1 s
    (before the tread's first contact-point jump, where any difference is amplified) the
    motion stays within the bound of test_savings_leave_the_hunting_run."""
    system, state, step = car
    duration = 0.1
    kept = dict(finer_angles=True, output_log=True, step_branches=False)
    new = simulate_with(system, state, step, duration, **kept)
    old = simulate_with(system, state, step, duration, **kept, stage_starts=False, same_point=False,
                        search_reach=False)
    master = system.model.master
    force = master.table.shape[0] * float(master.laws[:, L.L_EPS_N].max()) * TOLERANCE
    mass = min(float(system.model.bodies.mass[i]) for i in master.body)
    t = _translations(system)
    assert 0.0 < np.max(np.abs(new.states[:, t] - old.states[:, t])) <= force * duration**2 / (2.0 * mass)


def simulate_with(system, state, step, duration, **savings):
    set_savings(system.model.master, **savings)
    try:
        return simulate(system, state, SPEED, duration, step, output_step=4 * step)
    finally:
        set_savings(system.model.master)


def test_switch_restores_the_run_bit_for_bit(car):
    """All savings off and on again: the run with them on is repeated to the bit (no state
    of the switch is left behind), and the one with them off differs (the switch acts)."""
    system, state, step = car
    off = {name: False for name in ("finer_angles", "output_log", "step_branches", "stage_starts", "same_point",
                                    "search_reach")}
    first = simulate_with(system, state, step, 0.05, step_branches=True)
    plain = simulate_with(system, state, step, 0.05, **off)
    again = simulate_with(system, state, step, 0.05, step_branches=True)
    np.testing.assert_array_equal(first.states, again.states)
    np.testing.assert_array_equal(first.contacts, again.contacts)
    assert np.max(np.abs(first.states - plain.states)) > 0.0


def _searches(master, work, bodies, reach):
    """Every search a loaded piece on an untouched stretch makes at the link's last evaluation,
    repeated from its geometric guess: (status, Newton iterations, distance [m] of its wheel
    point from the warm solve's) each, with the search's reach (``reach`` [m]) or without (0)."""
    from railstab.contact.kernels.bodies import Body
    from railstab.dynamics.master_link_kernels import _pose_into

    count = master.table.shape[0]
    options = master.options.copy()
    options[L.O_MAX_ITER], options[L.O_NGRID] = K.PROBE_MAX_ITER, K.PROBE_GRID
    state, omega, zero = np.zeros(K.STATE_SIZE), np.zeros(3), np.zeros(3)
    found = []
    for w, body in enumerate(master.body):
        _pose_into(work, body, SPEED, bodies.spin[body] * SPEED, state, omega)
        pos, vel, q = state[K.ST_POS:K.ST_POS + 3], state[K.ST_VEL:K.ST_VEL + 3], state[K.ST_Q:K.ST_Q + 9].reshape(3, 3)
        for k in range(count):
            row, pair = w * count + k, master.table[k]
            if master.status[row] != L.PENETRATED or pair[K.P_PIECE] == 0.0:
                continue
            if not K.piece_weight(master.coords[row, 0], pair, master.wheels[k]) < 1.0:
                continue
            x, out = np.zeros(4), np.zeros(L.OUT_SIZE)
            K.first_guess(pair, pos, q, x)
            options[L.O_REACH] = reach
            options[L.O_REACH_POINT:L.O_REACH_POINT + 6] = master.out[row, L.G_PA:L.G_PA + 6]
            status = contact_step(Body(master.wheels[k], pos, q, vel, omega),
                                  Body(master.rails[int(pair[K.P_RAIL])], master.origin, master.rotation, zero, zero),
                                  x, options, master.laws[w], np.zeros(L.HISTORY_SIZE), np.zeros(L.HISTORY_SIZE), out)
            gap = out[L.G_PA:L.G_PA + 3] - master.out[row, L.G_PA:L.G_PA + 3]
            found.append((status, out[L.G_ITER], float(np.sqrt(gap @ gap))))
    return found


def test_search_reach_ends_where_the_search_would(car):
    """Over the first 0.2 s of the hunting run, every search of a loaded piece on an untouched
    stretch (at each step's last stage) is made twice, from the same geometric guess: to its
    end, and with the reach (ending where a Newton iterate lies within SEARCH_REACH of the warm
    solve's points with a Newton step shorter than that).  Each search that reached the warm
    point ends there when run to its end (its wheel point within SAME_POINT of the warm one's,
    which keeps the warm solve), and did no more iterations (fewer in all); those that did not reach it
    end as before.  The link's outcome is the same either way, so the run is repeated to the
    bit with the reach switched off."""
    system, state, step = car
    pairs = []

    def both(master):
        full = _searches(master, system.model.work, system.model.bodies, 0.0)
        reached = _searches(master, system.model.work, system.model.bodies, K.SEARCH_REACH)
        pairs.extend(zip(full, reached))

    _steps(system, state, step, round(0.2 / step), {}, both)
    hits = [(f, r) for f, r in pairs if r[0] == L.REACHED]
    assert len(hits) > 0.5 * len(pairs) > 100
    for full, reached in hits:
        assert full[0] == L.PENETRATED and full[2] <= K.SAME_POINT
        assert reached[1] <= full[1]
    assert sum(r[1] for _, r in hits) < sum(f[1] for f, _ in hits)
    for full, reached in pairs:
        if reached[0] != L.REACHED:
            np.testing.assert_array_equal(reached, full)  # a failed search's distance is NaN in both
    with_reach = simulate_with(system, state, step, 0.2)
    without = simulate_with(system, state, step, 0.2, search_reach=False)
    np.testing.assert_array_equal(with_reach.states, without.states)
    np.testing.assert_array_equal(with_reach.contacts, without.contacts)


#: Span [s] of the branch rule's test: the hunting's first 0.1 s, before the motion's
#: sensitivity to any difference (1e-13 m grows to 1e-5 m by 1 s) hides the rule's own.
BRANCH_SPAN = 0.1


def test_step_branches_stay_within_the_time_step_error(car):
    """Branches held within a step (a piece's search at the step's first stage only, when
    it found no other point) against the search at every stage.  Where a piece's point
    switches within a step, the held rule switches at the next step's start: up to a step
    late where the search at every stage resolves the switch to a stage (half a step), so
    the switches' timing error at most doubles.  Bound: the two motions differ by less than
    twice the time step's own error, the difference of the run at the step and at half
    the step (measured: 1.3 times, so the rule is not well inside that error and is off
    by default)."""
    system, state, step = car
    span = BRANCH_SPAN
    held = simulate_with(system, state, step, span, step_branches=True)
    every = simulate_with(system, state, step, span, step_branches=False)
    half = simulate_with(system, state, 0.5 * step, span, step_branches=False)
    t = _translations(system)
    rows = min(held.states.shape[0], half.states[::2].shape[0])
    branch = np.max(np.abs(held.states[:rows, t] - every.states[:rows, t]))
    error = np.max(np.abs(every.states[:rows, t] - half.states[::2][:rows, t]))
    assert held.status == every.status == "completed"
    assert 0.0 < branch < 2.0 * error
