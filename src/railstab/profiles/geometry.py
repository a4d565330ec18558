"""Rigid contact geometry of a wheelset on track versus lateral displacement and yaw.

:func:`contact_geometry` solves the rigid contact (both wheels touching, no
penetration) for an array of lateral displacements with the compiled kernel of
:mod:`railstab.profiles.kernels`; :class:`ContactGeometry` holds the result
(contact points on wheel and rail, rolling radii and their difference, contact
angles, roll and height, secondary contacts, contact-point jumps);
:class:`ContactTable` tabulates it on a uniform grid for fast lookup.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from railstab.errors import RailstabInputError
from railstab.params.limits import check_memory
from railstab.profiles import kernels
from railstab.profiles.track import WheelsetTrack, kernel_inputs

MM = 1e-3
SIDES = ("left", "right")

#: Quantities of each wheel, in the column order of the kernel.
SIDE_QUANTITIES = kernels.SIDE_COLUMNS


class WheelDifferences:
    """Left-minus-right quantities of a geometry whose ``left``/``right`` dicts hold
    ``rolling_radius`` [m] and ``contact_angle`` [rad] per lateral displacement."""

    @property
    def delta_r(self) -> np.ndarray:
        """Rolling-radius difference r_L - r_R [m]."""
        return self.left["rolling_radius"] - self.right["rolling_radius"]

    @property
    def contact_angle_difference(self) -> np.ndarray:
        """delta_L - delta_R [rad]."""
        return self.left["contact_angle"] - self.right["contact_angle"]


@dataclass(frozen=True)
class ContactGeometry(WheelDifferences):
    """Rigid wheelset-track contact geometry at a set of lateral displacements.

    Attributes
    ----------
    lateral : ndarray (n,)
        Wheelset lateral displacement y [m] (positive to the left).
    yaw : float
        Yaw angle psi [rad].
    roll : ndarray (n,)
        Wheelset roll phi [rad] (positive lifts the left wheel).
    height : ndarray (n,)
        Height of the axle centre above the plane of the rail tops [m].
    left, right : dict of ndarray
        Per wheel: ``wheel_lateral`` (contact on the wheel profile, s from the
        taping line) [m], ``rail_lateral`` (on the rail profile, from its centre
        line, field side positive) [m], ``rolling_radius`` [m], ``contact_angle``
        [rad] (positive towards the flange), ``x, y, z`` of the contact point
        (track frame) [m], ``secondary_gap`` (smallest gap of a second local
        minimum, >= 0) [m], ``secondary_wheel_lateral`` [m], ``secondary_y`` [m].
    track : WheelsetTrack
        The inputs.
    """

    lateral: np.ndarray
    yaw: float
    roll: np.ndarray
    height: np.ndarray
    left: dict
    right: dict
    track: WheelsetTrack = field(repr=False)

    @property
    def vertical_displacement(self) -> np.ndarray:
        """Height change from the centred wheelset z(y) - z(0) [m] (NaN without y = 0 data)."""
        return self.height - _centred_value(self, self.height)

    def two_point(self, tolerance: float = 0.01 * MM) -> dict:
        """Where a second contact (tread + flange) is within ``tolerance`` [m]: bool arrays."""
        return {side: getattr(self, side)["secondary_gap"] <= tolerance for side in SIDES}

    def jumps(self, threshold: float = 1.0 * MM, resolution: float = 1e-6) -> list[dict]:
        """Contact-point jumps: where the contact on a wheel moves discontinuously.

        Neighbouring displacements whose wheel contact points differ by more than
        ``threshold`` [m] are bisected (direct solves) down to ``resolution`` [m];
        if the contact still moves by more than ``threshold`` there, it is a jump.

        Returns
        -------
        list of dict
            ``side``, ``lateral`` (y of the jump) [m], ``wheel_from``/``wheel_to``
            and ``rail_from``/``rail_to`` (contact positions either side) [m].
        """
        found = []
        for side in SIDES:
            s = getattr(self, side)["wheel_lateral"]
            big = np.flatnonzero(np.abs(np.diff(s)) > threshold)
            for i in big:
                jump = _bisect_jump(self.track, self.yaw, side, self.lateral[i], self.lateral[i + 1],
                                    threshold, resolution)
                if jump is not None:
                    found.append(jump)
        return sorted(found, key=lambda j: (j["side"], j["lateral"]))

    def to_columns(self) -> dict:
        """Flat {name: array} with SI units in the names, for CSV/DataFrames."""
        out = {"lateral_m": self.lateral, "yaw_rad": np.full_like(self.lateral, self.yaw),
               "roll_rad": self.roll, "height_m": self.height, "delta_r_m": self.delta_r}
        for side in SIDES:
            for key, values in getattr(self, side).items():
                unit = "rad" if key == "contact_angle" else "m"
                out[f"{side}_{key}_{unit}"] = values
        return out

    def to_pandas(self):
        """The columns of :meth:`to_columns` as a pandas DataFrame (pandas: ``railstab[data]``)."""
        from railstab.optional import require_pandas

        return require_pandas().DataFrame(self.to_columns())


def _centred_value(geometry: ContactGeometry, values: np.ndarray) -> float:
    finite = np.isfinite(values)
    y = geometry.lateral[finite]
    if y.size == 0 or not (y.min() <= 0.0 <= y.max()):
        return math.nan
    return float(np.interp(0.0, y, values[finite]))


def _solve(track: WheelsetTrack, lateral: np.ndarray, yaw: float, inputs=None) -> np.ndarray:
    wl, rl, wr, rr, grid = inputs if inputs is not None else kernel_inputs(track)
    return kernels.contact_table_kernel(np.ascontiguousarray(lateral, dtype=float), float(yaw),
                                        wl, rl, wr, rr, grid, track.secondary_separation)


def _geometry_from_array(track, lateral, yaw, table) -> ContactGeometry:
    n = kernels.NSIDE
    left = {key: table[:, 2 + i] for i, key in enumerate(SIDE_QUANTITIES)}
    right = {key: table[:, 2 + n + i] for i, key in enumerate(SIDE_QUANTITIES)}
    return ContactGeometry(lateral=lateral, yaw=float(yaw), roll=table[:, 0], height=table[:, 1],
                           left=left, right=right, track=track)


def contact_geometry(track: WheelsetTrack, lateral, yaw: float = 0.0) -> ContactGeometry:
    """Rigid contact geometry of ``track`` at the lateral displacements ``lateral``.

    Parameters
    ----------
    track : WheelsetTrack
        Profiles and track settings.
    lateral : array_like
        Lateral displacements y of the wheelset [m].
    yaw : float
        Yaw angle psi [rad] (|psi| < 0.1).

    Returns
    -------
    ContactGeometry
        NaN entries where no rigid contact solution exists (a wheel off its rail).

    Notes
    -----
    For each y the roll phi and the height z are found such that the minimum
    vertical distance between each wheel's contact locus and its rail is zero:
    the classic rigid-contact formulation behind EN 15302's Delta r function.
    See :mod:`railstab.profiles.kernels` for the algorithm and its accuracy.

    References
    ----------
    EN 15302:2008+A1:2010, Railway applications - Method for determining the
    equivalent conicity (the Delta r function of a wheelset on track).
    """
    lateral = _check_lateral(lateral)
    yaw = _check_yaw(yaw)
    return _geometry_from_array(track, lateral, yaw, _solve(track, lateral, yaw))


def _check_lateral(lateral) -> np.ndarray:
    values = np.atleast_1d(np.asarray(lateral, dtype=float))
    if values.ndim != 1 or not np.all(np.isfinite(values)) or np.any(np.abs(values) > 0.05):
        raise RailstabInputError("lateral", lateral, "finite lateral displacements |y| <= 0.05 m")
    return values


def _check_yaw(yaw) -> float:
    try:
        value = float(yaw)
    except (TypeError, ValueError):
        raise RailstabInputError("yaw", yaw, "a finite angle |psi| <= 0.1 rad") from None
    if not (math.isfinite(value) and abs(value) <= 0.1):
        raise RailstabInputError("yaw", yaw, "a finite angle |psi| <= 0.1 rad")
    return value


def _bisect_jump(track, yaw, side, y0, y1, threshold, resolution):
    inputs = kernel_inputs(track)
    column = 2 + (0 if side == "left" else kernels.NSIDE)
    solve = lambda y: _solve(track, np.array([y]), yaw, inputs)[0]  # noqa: E731
    a, b = solve(y0), solve(y1)
    while y1 - y0 > resolution:
        mid = 0.5 * (y0 + y1)
        m = solve(mid)
        if abs(m[column] - a[column]) > abs(b[column] - m[column]):
            y1, b = mid, m
        else:
            y0, a = mid, m
    if abs(b[column] - a[column]) <= threshold:
        return None
    return {"side": side, "lateral": 0.5 * (y0 + y1),
            "wheel_from": a[column], "wheel_to": b[column],
            "rail_from": a[column + 1], "rail_to": b[column + 1]}


# --- tabulation ----------------------------------------------------------------------

@dataclass(frozen=True)
class ContactTable:
    """Contact geometry tabulated on a uniform grid of y (and optionally yaw).

    Lookups interpolate linearly (bilinearly with yaw); across a contact-point jump
    the interpolated contact position is meaningless, the radii and angles are the
    averages of both sides.

    Attributes
    ----------
    lateral : ndarray (n,)
        Uniform grid of y [m].
    yaw : ndarray (k,)
        Uniform grid of yaw [rad] (a single value for a 1-D table).
    values : ndarray (k, n, NCOL)
        Kernel output at each grid point.
    track : WheelsetTrack
    """

    lateral: np.ndarray
    yaw: np.ndarray
    values: np.ndarray
    track: WheelsetTrack = field(repr=False)

    @classmethod
    def build(cls, track: WheelsetTrack, lateral_max: float = 10.0 * MM, step: float = 0.05 * MM,
              yaw_max: float = 0.0, yaw_points: int = 1) -> "ContactTable":
        """Tabulate ``track`` for |y| <= lateral_max [m] with ``step`` [m], and for
        ``yaw_points`` yaw angles in [-yaw_max, yaw_max] [rad]."""
        if not (0 < step <= lateral_max <= 0.05):
            raise RailstabInputError("table step", step, f"0 < step <= lateral_max = {lateral_max} <= 0.05 m")
        count = int(round(lateral_max / step))
        check_memory("table step", step, (2 * count + 1) * max(yaw_points, 1), 8 * (2 + 2 * kernels.NSIDE),
                     "table rows")
        lateral = step * np.arange(-count, count + 1)
        yaw = np.linspace(-yaw_max, yaw_max, yaw_points) if yaw_points > 1 else np.array([0.0])
        inputs = kernel_inputs(track)
        values = np.stack([_solve(track, lateral, _check_yaw(psi), inputs) for psi in yaw])
        return cls(lateral=lateral, yaw=yaw, values=values, track=track)

    def geometry(self, yaw_index: int = 0) -> ContactGeometry:
        """The tabulated rows of one yaw angle as a :class:`ContactGeometry`."""
        return _geometry_from_array(self.track, self.lateral, self.yaw[yaw_index], self.values[yaw_index])

    def lookup(self, lateral, yaw: float = 0.0) -> ContactGeometry:
        """Interpolated geometry at ``lateral`` [m] (and ``yaw`` [rad]) inside the table."""
        lateral = _check_lateral(lateral)
        if lateral.min() < self.lateral[0] or lateral.max() > self.lateral[-1]:
            raise RailstabInputError("lateral", lateral, f"values inside the table, |y| <= {self.lateral[-1]:g} m")
        rows = lookup_rows(self.lateral[0], self.lateral[1] - self.lateral[0], self.values,
                           self.yaw, lateral, float(yaw))
        return _geometry_from_array(self.track, lateral, yaw, rows)


def _lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """a (1 - t) + b t, keeping infinite values (no secondary contact) where both ends agree."""
    with np.errstate(invalid="ignore"):
        out = a * (1 - t) + b * t
    out = np.where(t == 0, a, out)
    return np.where(np.isinf(a) & (a == b), a, out)


def lookup_rows(y0: float, dy: float, values: np.ndarray, yaw_grid: np.ndarray,
                lateral: np.ndarray, yaw: float) -> np.ndarray:
    """Linear (and yaw-bilinear) interpolation of table rows; plain arrays [SI]."""
    u = np.clip((lateral - y0) / dy, 0.0, values.shape[1] - 1 - 1e-12)
    i = np.floor(u).astype(int)
    t = (u - i)[:, None]
    if len(yaw_grid) == 1:
        return _lerp(values[0][i], values[0][i + 1], t)
    w = np.clip((yaw - yaw_grid[0]) / (yaw_grid[1] - yaw_grid[0]), 0.0, len(yaw_grid) - 1 - 1e-12)
    k = int(math.floor(w))
    v = np.array(w - k)
    lower = _lerp(values[k][i], values[k][i + 1], t)
    upper = _lerp(values[k + 1][i], values[k + 1][i + 1], t)
    return _lerp(lower, upper, v)


#: Contact angle above which a contact is on the flange [rad].
FLANGE_ANGLE = math.radians(45.0)


def flange_contact_lateral(geometry: ContactGeometry) -> float | None:
    """Smallest |y| [m] at which a contact angle exceeds 45 degrees (flange contact)."""
    angles = np.maximum(geometry.left["contact_angle"], geometry.right["contact_angle"])
    flange = np.abs(geometry.lateral[np.nan_to_num(angles) > FLANGE_ANGLE])
    return float(flange.min()) if flange.size else None
