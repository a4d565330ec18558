"""Track and wheel-profile geometry of the nonlinear wheelset (paper §4.2, Figure 8).

Frames: x forward, y left, z up.  The wheelset body frame has its origin at the
centre of the axle, body y along the axle.  Each wheel is a surface of
revolution about body y whose profile is the planar curve (a, rho) = (axial
body coordinate [m], radius [m]); each rail is the extrusion along x of a circle
of radius ``rail_radius``.

Profile of the left wheel (the right wheel is its mirror image a -> -a):

- tread: the cone rho = r0 - gamma (a - l), from the flank junction a_j to
  l + tread_width;
- flank: the cone rho = rho_j + tan(alpha_f) (a_j - a), from a_j inwards up to
  the flange top rho = r0 + flange_height.

Rails: the centre of each rail's circle is placed where a circle of radius R
touches the tread of the centred, unloaded wheelset at the nominal contact point
(a = l, rho = r0, directly below the axle at height r0): the normal of the cone
is tilted by the contact angle delta = atan(gamma) towards the track centre, so
the circle's centre is at y = +-(l + R sin delta), z = -R cos delta, and the
nominal contact points are l from the track centre line, at z = 0.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class ProfileSegment(NamedTuple):
    """A straight piece of a wheel profile from (a0, rho0) to (a1, rho1) [m]."""

    a0: float
    rho0: float
    a1: float
    rho1: float


class WheelGeometry(NamedTuple):
    """Tread and flank of the left wheel and the left rail's centre [m]."""

    tread: ProfileSegment
    flank: ProfileSegment
    rail_centre_y: float
    rail_centre_z: float
    contact_angle: float


def contact_angle(conicity: float) -> float:
    """Tread contact angle delta = atan(gamma) [rad] of a conical wheel."""
    return math.atan(conicity)


def flank_junction(half_spacing: float, conicity: float, rail_radius: float,
                   flange_clearance: float, flange_angle: float) -> float:
    """Axial coordinate a_j [m] where the tread cone meets the flank cone.

    Parameters
    ----------
    half_spacing : float
        l, distance of the nominal contact point from the track centre [m].
    conicity : float
        gamma [-].
    rail_radius : float
        R [m].
    flange_clearance : float
        Lateral displacement of the wheel towards its rail at which the flank
        touches the rail while the tread is still in contact [m].
    flange_angle : float
        alpha_f [rad], flank angle to the axle.

    Notes
    -----
    In the profile plane the rail's centre stays at distance R from the tread
    line (tread contact) and reaches distance R from the flank line; both
    conditions are linear in the displacement, which gives
    a_j = a_c + R (1/cos delta - 1/cos alpha_f) / (tan alpha_f - gamma), with
    a_c = l + R sin delta - flange_clearance the centre's axial coordinate at
    flank contact.
    """
    delta = contact_angle(conicity)
    a_c = half_spacing + rail_radius * math.sin(delta) - flange_clearance
    lift = rail_radius * (1.0 / math.cos(delta) - 1.0 / math.cos(flange_angle))
    return a_c + lift / (math.tan(flange_angle) - conicity)


def wheel_geometry(wheelset, nonlinear, junction: float | None = None) -> WheelGeometry:
    """Profile segments of the left wheel and rail placement from the parameters.

    Parameters
    ----------
    wheelset : WheelsetParams
        Uses ``rolling_radius`` r0, ``half_contact_spacing`` l, ``conicity`` gamma.
    nonlinear : NonlinearParams
        Uses the rail radius and the flange dimensions.
    junction : float, optional
        Axial coordinate a_j of the tread/flank junction [m]; default the
        profile-plane value of :func:`flank_junction` (no roll, no penetration),
        which :func:`railstab.dynamics.simulation.build_model` then corrects so
        that the settled wheelset touches with its flank at exactly the clearance.
    """
    r0, l, gamma = wheelset.rolling_radius, wheelset.half_contact_spacing, wheelset.conicity
    radius = nonlinear.rail_radius
    a_j = junction if junction is not None else flank_junction(
        l, gamma, radius, nonlinear.flange_clearance, nonlinear.flange_angle)
    rho_j = r0 - gamma * (a_j - l)
    a_outer = l + nonlinear.tread_width
    tread = ProfileSegment(a_j, rho_j, a_outer, r0 - gamma * (a_outer - l))
    rho_top = r0 + nonlinear.flange_height
    a_top = a_j - (rho_top - rho_j) / math.tan(nonlinear.flange_angle)
    flank = ProfileSegment(a_top, rho_top, a_j, rho_j)
    delta = contact_angle(gamma)
    return WheelGeometry(tread, flank, l + radius * math.sin(delta), -radius * math.cos(delta), delta)
