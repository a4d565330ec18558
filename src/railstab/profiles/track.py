"""A wheelset on track: wheel and rail profiles placed by gauge, flange back spacing
and rail inclination, sampled into the arrays of :mod:`railstab.profiles.kernels`.

Frames (README, Conventions): x forward, y lateral (left), z up.  The rails are placed so
that their gauge points (on the gauge face, ``gauge_depth`` below the top of the
inclined rail) are ``gauge`` apart; the wheels so that the backs of the flanges
(s = -70 mm for S1002) are ``flange_back_spacing`` apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from railstab.errors import RailstabInputError
from railstab.params.base import ParameterSet
from railstab.params.fields import FieldSpec
from railstab.profiles.profile import Profile, upper_surface

MM = 1e-3

#: Validated settings of a wheelset on track (also the ``[profiles]`` TOML table).
TRACK_FIELDS: dict[str, FieldSpec] = {
    spec.name: spec
    for spec in [
        FieldSpec("nominal_radius", "m", "r0", "rolling radius at the taping line", lower=0.2, upper=0.8),
        FieldSpec("gauge", "m", "G", "track gauge between the gauge points", lower=1.0, upper=1.8),
        FieldSpec("flange_back_spacing", "m", "FBS", "distance between the backs of the flanges",
                  lower=0.9, upper=1.8),
        FieldSpec("rail_inclination", "-", "1/n", "rail cant towards the track centre, tan of the angle",
                  lower=-0.1, upper=0.1),
        FieldSpec("gauge_depth", "m", "z_G", "depth of the gauge point below the top of the rail",
                  lower=0.0, upper=0.03),
        FieldSpec("flange_back", "m", "s_FB", "wheel profile lateral coordinate of the flange back",
                  lower=-0.2, upper=0.0),
        FieldSpec("wheel_step", "m", "ds_w", "sampling step of the wheel profiles", lower=1e-7, upper=5e-4),
        FieldSpec("rail_step", "m", "ds_r", "sampling step of the rail envelopes", lower=1e-7, upper=5e-4),
        FieldSpec("secondary_separation", "m", "d2", "min distance of a second contact from the first",
                  lower=0.0, upper=0.05),
    ]
}


@dataclass(frozen=True)
class WheelsetTrack(ParameterSet, table="profiles", fields=TRACK_FIELDS,
                    other_fields=("wheel", "rail", "wheel_right", "rail_right", "rail_centre_spacing")):
    """Wheel and rail profiles of a wheelset on straight track.

    Attributes
    ----------
    wheel, rail : Profile
        Profiles of the left wheel and rail (own frames, field side positive).
    wheel_right, rail_right : Profile or None
        Right-hand profiles; ``None`` means the mirror image of the left ones.
    nominal_radius : float
        r0, rolling radius at the taping line [m].
    gauge : float
        Track gauge [m] (1.435 standard).
    flange_back_spacing : float
        Distance between the flange backs [m] (1.360 standard).
    rail_inclination : float
        tan of the rail cant towards the track centre [-] (1/40 or 1/20).
    gauge_depth : float
        Depth of the gauge points below the rail top [m] (0.014, EN 13848-1).
    flange_back : float
        Lateral coordinate of the flange back in the wheel profile [m] (-0.070).
    wheel_step, rail_step : float
        Sampling steps of wheel profiles and rail envelopes [m].
    secondary_separation : float
        Distance along the wheel profile beyond which a second local minimum of
        the gap counts as a separate contact (tread + flange) [m].
    rail_centre_spacing : float or None
        If given, the rail centre lines are this far apart [m] instead of being
        placed by the gauge (for rails without a gauge face, e.g. knife edges).
    """

    wheel: Profile
    rail: Profile
    wheel_right: Profile | None = None
    rail_right: Profile | None = None
    nominal_radius: float = 0.46
    gauge: float = 1.435
    flange_back_spacing: float = 1.360
    rail_inclination: float = 1.0 / 40.0
    gauge_depth: float = 0.014
    flange_back: float = -0.070
    wheel_step: float = 0.025 * MM
    rail_step: float = 0.01 * MM
    secondary_separation: float = 2.0 * MM
    rail_centre_spacing: float | None = None

    def __post_init__(self):
        self.check_fields()
        for name in ("wheel", "wheel_right"):
            _check_kind(getattr(self, name), "wheel", name)
        for name in ("rail", "rail_right"):
            _check_kind(getattr(self, name), "rail", name)
        if self.rail_centre_spacing is not None:
            spacing = FieldSpec("rail_centre_spacing", "m", "", "", lower=0.5, upper=2.5)
            object.__setattr__(self, "rail_centre_spacing", spacing.check(self.rail_centre_spacing, "profiles."))

    @property
    def taping_half_spacing(self) -> float:
        """Half the distance between the taping lines [m] (0.75 m standard)."""
        return self.flange_back_spacing / 2 - self.flange_back

    def sides(self) -> dict:
        """Wheel and rail profiles of each side: {"left": (wheel, rail), "right": ...}."""
        return {"left": (self.wheel, self.rail),
                "right": (self.wheel_right or self.wheel, self.rail_right or self.rail)}

    def describe(self) -> dict:
        """Settings and profile names, for JSON summaries."""
        out = {key: getattr(self, key) for key in TRACK_FIELDS}
        out.update(wheel=self.wheel.name, rail=self.rail.name,
                   wheel_right=(self.wheel_right or self.wheel).name,
                   rail_right=(self.rail_right or self.rail).name,
                   rail_centre_spacing=self.rail_centre_spacing)
        return out


def _check_kind(profile, kind, name):
    if profile is None and name.endswith("_right"):
        return
    if not isinstance(profile, Profile) or profile.kind != kind:
        raise RailstabInputError(f"profiles.{name}", getattr(profile, "name", profile), f"a {kind} profile")


# --- sampling for the kernels ------------------------------------------------------

def wheel_samples(track: WheelsetTrack, side: str) -> np.ndarray:
    """(4, m) samples of one wheel: axial Y [m], radius [m], dr/dY [-], profile s [m].

    Y is measured from the wheelset centre (left positive), increasing along the row.
    """
    wheel = track.sides()[side][0]
    lo, hi = float(wheel.lateral.min()), float(wheel.lateral.max())
    s = np.linspace(lo, hi, int(math.ceil((hi - lo) / track.wheel_step)) + 1)
    height, slope = wheel.evaluate(s)
    radius = track.nominal_radius + height
    axial = track.taping_half_spacing + s
    if side == "right":
        axial, slope = -axial, -slope
    order = np.argsort(axial)
    return np.ascontiguousarray(np.vstack([axial, radius, slope, s])[:, order])


@dataclass(frozen=True)
class RailHead:
    """A rail profile as cubic splines S(u), Z(u) in arc length u, turned by ``beta``.

    ``rows`` are dense points of its upper surface (:func:`upper_surface`) in the
    turned frame: s' (lateral), z' (height, 0 at the top), s (the profile's own
    lateral coordinate) and u; ``top`` is the turned height removed from z'.
    """

    lateral: CubicSpline
    height: CubicSpline
    beta: float
    rows: np.ndarray
    top: float

    def turned(self, u) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """s'(u), z'(u) (re-levelled) and their derivatives along u."""
        c, s = math.cos(self.beta), math.sin(self.beta)
        a, b = self.lateral(u), self.height(u)
        da, db = self.lateral(u, 1), self.height(u, 1)
        return a * c - b * s, a * s + b * c - self.top, da * c - db * s, da * s + db * c


def rail_head(rail: Profile, inclination: float, step: float = 1e-5) -> RailHead:
    """The :class:`RailHead` of ``rail`` turned by atan(inclination) towards the gauge side.

    The point list is interpolated by cubic splines in arc length (measured rails
    come ~0.1-0.5 mm apart: their chords would quantise the contact angle to the
    chord directions, 4e-3 rad on the R13 gauge corner at 0.1 mm) and sampled at
    most ``step`` [m] (and 1/16000 of the profile length) apart.
    """
    points = rail.points
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    lateral, height = CubicSpline(arc, points[:, 0]), CubicSpline(arc, points[:, 1])
    spacing = min(step, arc[-1] / 16000)
    u = np.linspace(0.0, arc[-1], int(math.ceil(arc[-1] / spacing)) + 1)
    head = RailHead(lateral, height, math.atan(inclination), np.empty((4, 0)), 0.0)
    s_in, z_in, _, _ = head.turned(u)
    part = upper_surface(s_in, z_in)
    rows = np.vstack([s_in[part], z_in[part], lateral(u[part]), u[part]])
    if rows[0, -1] < rows[0, 0]:
        rows = rows[:, ::-1]
    top = float(rows[1].max())
    rows[1] -= top
    return RailHead(lateral, height, head.beta, rows, top)


def rail_envelope(rail: Profile, inclination: float, step: float = 1e-5) -> np.ndarray:
    """Upper surface of an inclined rail in its own frame: (3, k) rows s', z', s [m].

    The profile is turned by atan(inclination) towards the gauge side (s < 0)
    about its origin, re-levelled so that its highest point is at z' = 0, and cut
    to :func:`upper_surface` (what a wheel can reach from above; an undercut
    flank, or a flank made vertical by the inclination, is left out); see
    :func:`rail_head`.
    """
    return rail_head(rail, inclination, step).rows[:3]


def gauge_point(envelope: np.ndarray, depth: float, name: str) -> float:
    """Lateral s' of the gauge point: on the gauge side (s' < s' of the top), ``depth``
    below the top [m]."""
    top = int(np.argmax(envelope[1]))
    s_side, z_side = envelope[0, : top + 1], envelope[1, : top + 1]
    if z_side[0] > -depth:
        raise RailstabInputError(f"rail profile {name}", f"gauge face {-z_side[0] / MM:.1f} mm deep",
                                 f"a gauge face reaching {depth / MM:g} mm below the top (or rail_centre_spacing)")
    return float(np.interp(-depth, z_side, s_side))


def rail_samples(track: WheelsetTrack, side: str) -> tuple[np.ndarray, float, float]:
    """Rail envelope of one side on a uniform global-y grid.

    Returns
    -------
    rows : ndarray (3, q)
        z [m] above the rail-top plane, dz/dy [-], rail profile lateral s [m].
    y0, dy : float
        Global y of the first node and the node spacing [m].
    """
    rail = track.sides()[side][1]
    head = rail_head(rail, track.rail_inclination, track.rail_step)
    envelope = head.rows
    sign = 1.0 if side == "left" else -1.0
    if track.rail_centre_spacing is not None:
        origin = sign * track.rail_centre_spacing / 2
    else:
        origin = sign * (track.gauge / 2 - gauge_point(envelope, track.gauge_depth, rail.name))
    # nodes anchored at the field-side end: mirrored rails get mirrored nodes exactly
    width = envelope[0, -1] - envelope[0, 0]
    step = min(track.rail_step, width / 4000)
    count = int(math.floor(width / step)) + 1
    local = envelope[0, -1] - step * np.arange(count)[::-1]
    z, slope, s = _on_grid(head, local)
    rows = np.vstack([z, slope * sign, s])
    if side == "right":
        rows = rows[:, ::-1]
    y0 = origin + sign * (local[0] if side == "left" else local[-1])
    return np.ascontiguousarray(rows), float(y0), float(step)


def _on_grid(head: RailHead, local: np.ndarray):
    """z', dz'/ds' and s of the spline upper surface at the turned laterals ``local``
    (Newton on s'(u) = local from the dense points' linear estimate)."""
    u = np.interp(local, head.rows[0], head.rows[3])
    for _ in range(4):
        s_in, _, ds, _ = head.turned(u)
        u = u - (s_in - local) / ds
    _, z_in, ds, dz = head.turned(u)
    return z_in, dz / ds, head.lateral(u)


def kernel_inputs(track: WheelsetTrack) -> tuple:
    """(left wheel, left rail, right wheel, right rail, grid) for the kernels."""
    rl, yl, dl = rail_samples(track, "left")
    rr, yr, dr = rail_samples(track, "right")
    grid = np.array([yl, dl, yr, dr])
    return wheel_samples(track, "left"), rl, wheel_samples(track, "right"), rr, grid
