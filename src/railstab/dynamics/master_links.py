"""Object layer of the vehicle's master-master wheel-rail link: the 3D wheelset's pairs on every axle.

:func:`master_links` packs, for a vehicle on a track's profiles, the records of
:mod:`railstab.dynamics.master_link_kernels`: the contact pairs of the single 3D
wheelset on real profiles (:func:`railstab.dynamics.profiled.profiled_pairs`: per
wheel the pieces of its profile between the rigid contact's jumps, S1002/60E1 1:40:
four, each with the broad-phase envelopes of :func:`~railstab.dynamics.contact_model.pair_envelope`),
the rails' extruded heads, the local-solver options of the 3D wheelset
(:func:`~railstab.dynamics.contact_model.solver_options`), and per wheelset its
contact law and contact state.

Normal law.  The 3D wheelset's linear penalty f_N = eps_N (-g) + c_N (-g') with its
bounce damping c_N = zeta sqrt(2 eps_N m) (:func:`railstab.dynamics.profiled.bounce_damping`,
m the wheelset's mass, zeta ``contact_damping_ratio``).  The penalty is the secant
of the zones' Hertz law at the wheel's static load N0: eps_N = N0 / delta0 with
delta0 = (N0 / K)^(2/3) the approach of the centred wheelset's tread zone (K its
Hertz constant), so both links carry N0 at the same approach and the wheelset stands
at the same height on either (its bounce is sqrt(1.5) slower on the penalty: the
Hertz law's tangent stiffness is 1.5 N0 / delta0).

Creep.  The law, friction and options of the zones' link; with
``creep_coefficients = "zones"`` each contact takes the Hertz patch of its own
principal curvatures at its own load (the 3D wheelset's ``pair_patch`` on the
exact surfaces, where the zones take the tabulated curvatures of their profile
point), with ``"law"`` the given coefficients, constant or scaled with the load as
the law says (the zones' ``PATCH_GIVEN``/``PATCH_GIVEN_SCALED``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from railstab.contact.kernels import layout as L
from railstab.dynamics import kernel as K
from railstab.dynamics.master_link_kernels import MasterLinks, begin_stage

MM = 1e-3
#: Spline knot spacing of the master-master link's wheel and rail surfaces [m] (the 3D
#: wheelset's: departs from the exact S1002 by < 1e-6 m, against ~1e-4 m of approach).
SURFACE_STEP = 0.5 * MM
#: The stage rules a link starts with (``MasterLinks.rules``, :func:`set_savings`): branches
#: searched at every stage, stage starts, the kept warm point and the searches' reach on.
RULES = (0.0, 1.0, 1.0, 1.0)
#: The rails reach this far beyond the vehicle's wheelsets along x [m] (the rails stand in
#: the vehicle frame, the wheels stay near their nominal x).
RAIL_REACH = 5.0


def master_links(vehicle, track, table, zones, law, wheelsets, *, contact_damping_ratio: float,
                 creep_coefficients: str) -> MasterLinks:
    """The :class:`~railstab.dynamics.master_link_kernels.MasterLinks` of ``vehicle`` on ``track``.

    Parameters
    ----------
    vehicle : railstab.params.vehicle.Vehicle
    track : railstab.profiles.track.WheelsetTrack
    table : railstab.profiles.geometry.ContactTable
        The rigid contact table the zones were built on (cuts, first guesses, windows).
    zones : railstab.profiles.zones.ZoneTable
        The zones of the same table (the Hertz constant of the centred tread contact).
    law : railstab.creep.laws.CreepLaw
        The creep law of the zones' link (:func:`railstab.dynamics.multibody.law_for`).
    wheelsets : ndarray of int
        The wheelsets' body indices, in the order of the vehicle's wheelsets.
    contact_damping_ratio : float
        zeta of the bounce damping [-].
    creep_coefficients : {"zones", "law"}
        Each contact's own Hertz patch, or the law's coefficients (module notes).
    """
    from railstab.contact import ContactLaw
    from railstab.dynamics.contact_model import (
        pair_envelope,
        pair_table,
        solver_options,
        stack_surfaces,
    )
    from railstab.dynamics.profiled import (
        SIDES,
        bounce_damping,
        profiled_pairs,
        secant_penalty,
    )
    from railstab.dynamics.simulation import pack_creep_law
    from railstab.profiles.surfaces import rail_surface

    _, wheels, pairs = profiled_pairs(track, table, step=SURFACE_STEP)
    reach = max(abs(b.x) for b in vehicle.wheelsets) + RAIL_REACH
    rails = [rail_surface(track, side, reach, SURFACE_STEP) for side in SIDES]
    pairs = [dataclasses.replace(p, envelope=pair_envelope(w, rails[p.rail])) for p, w in zip(pairs, wheels)]
    slot = np.zeros((len(pairs), 2), dtype=np.int64)
    seen = [0, 0]
    for k, p in enumerate(pairs):
        side = SIDES.index(p.wheel)
        slot[k] = side, seen[side]
        seen[side] += 1
    centre = int(np.argmin(np.abs(zones.lateral)))
    primary = int(np.nanargmin(zones.values[0, :, centre, 0]))
    hertz = float(zones.values[0, primary, centre, 15])
    laws = []
    for body in vehicle.wheelsets:
        penalty = secant_penalty(hertz, body.wheel_rail.normal_load)
        damping = bounce_damping(body, penalty, contact_damping_ratio)
        laws.append(ContactLaw(normal_penalty=penalty, normal_damping=damping, tangential_penalty=0.0,
                               tangential_damping=0.0, friction=law.friction, normal_law="linear").to_array())
    model = K.MODEL.pack(speed=1.0, tangential=K.TANGENTIAL_CREEP)
    pack_creep_law(model, law, own_patches=creep_coefficients == "zones")
    nw, count = len(wheelsets), len(pairs)
    rows = nw * count
    return MasterLinks(np.asarray(wheelsets, dtype=np.int64), pair_table(pairs), stack_surfaces(wheels),
                       solver_options(list(wheels) + rails), np.array(laws), stack_surfaces(rails), np.zeros(3),
                       np.eye(3), np.full((rows, 4), np.nan), np.zeros((rows, L.HISTORY_SIZE)),
                       np.zeros((rows, L.HISTORY_SIZE)), np.zeros((rows, L.OUT_SIZE)),
                       np.zeros(rows, dtype=np.int64), np.zeros((rows, K.PATCH.size)), model, slot,
                       np.array([float(zones.lateral[-1]), track.taping_half_spacing]), np.zeros(K.STATE_SIZE),
                       np.ones(2), np.array(RULES))


def log_columns(master: MasterLinks) -> int:
    """Columns of the contact log a wheel needs for its pairs."""
    return int(master.slot[:, 1].max()) + 1 if master.slot.size else 0


def reset(master: MasterLinks) -> None:
    """Every pair back to its geometric first guess with no history (the start of a run)."""
    master.coords[:] = np.nan
    master.history[:] = 0.0
    master.trial[:] = 0.0
    master.out[:] = 0.0
    master.status[:] = 0
    master.patch[:] = 0.0
    begin_stage(master, 1.0, True)  # the run's first evaluation: a step's first


def set_savings(master: MasterLinks, *, finer_angles: bool = True, output_log: bool = True,
                step_branches: bool = False, stage_starts: bool = True, same_point: bool = True,
                search_reach: bool = True) -> None:
    """Switch the link's savings on (the default; ``step_branches`` off) or off, to measure what they save.

    ``finer_angles``: the broad phase's normals' test goes on to its finer angle tables
    (:mod:`railstab.contact.kernels.broad_phase`, "Finer angles"), so a profile piece
    beside a contact-point jump is proven clear instead of searched from its guess;
    ``output_log``: the contact log is written only at the evaluations a run records
    (:func:`railstab.dynamics.multibody_kernels.integrate`); ``stage_starts``: each
    Runge-Kutta stage's local solves start from the committed coordinates extrapolated
    to the stage (else from the previous stage's solution extrapolated by a whole step);
    ``same_point``: a piece's search from its geometric guess that ends on the point of
    its warm solve (within :data:`railstab.dynamics.kernel.SAME_POINT`) keeps the warm
    solve and its history, so its next solves keep their predicted starts;
    ``search_reach`` (with ``same_point``): that search ends as soon as its Newton iterate
    lies within :data:`railstab.dynamics.kernel.SEARCH_REACH` of the warm solve's points
    with a Newton step shorter than that and two iterations of its budget left, from where
    it converges to the warm point (the rest of its iterations, its classification and its
    forces are not computed; over 0.5 s of the dtu-car's hunting 7545 of 8109 searches
    reached it, and all 7545 end within 2.5e-10 m of it run to their end; the runs with
    and without are identical to the bit).
    None of these changes a force beyond the local solver's tolerance.
    ``step_branches``: the pieces search from their geometric guesses only at a step's
    first evaluation and keep their branches at its other stages
    (:func:`railstab.dynamics.master_link_kernels.begin_stage`).  It changes the motion, by
    as much as the time step's own error (the dtu-car's hunting from 3 mm at 60 m/s over
    0.1 s: 3.0e-7 m on the front wheelset against 2.3e-7 m between 0.4 and 0.2 ms steps,
    tests/vehicle/test_master_link_savings.py), so it is off unless asked for.
    All off: the link as it was before the savings, bit for bit.
    """
    from railstab.contact.kernels import broad_phase as B

    master.table[:, K.P_ENVELOPE + B.E_FINE_ON] = np.where(
        master.table[:, K.P_ENVELOPE + B.E_ON] > 0.0, 1.0 if finer_angles else 0.0, 0.0)
    master.logging[1] = 1.0 if output_log else 0.0
    master.rules[:] = [float(step_branches), float(stage_starts), float(same_point), float(search_reach)]
    begin_stage(master, 1.0, True)
