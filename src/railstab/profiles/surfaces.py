"""Real profiles as master surfaces of :mod:`railstab.contact`.

- :func:`wheel_surface`: a wheel of a :class:`WheelsetTrack` as a
  :class:`~railstab.contact.RevolutionSurface` in the wheelset body frame (body y
  along the axle, origin at the axle centre): the profile (axial a = Y, radius
  rho = r0 + h(s)) as a natural cubic spline, optionally only a part of it (tread
  or flange) so that tread and flange can be separate contact pairs;
- :func:`wheel_piece_surface`: a piece of a wheel profile with straight
  extensions beyond its ends and its contact range narrowed to the piece (one
  contact pair per piece; a contact point that has left the piece is found on an
  extension and reported out of range);
- :func:`rail_surface`: a rail's upper surface, inclined and placed by gauge, as a
  :class:`~railstab.contact.ExtrusionSurface` in the track frame;
- :func:`first_guess`: convective coordinates (t_wheel, angle, t_rail, x) of the
  rigid contact point of a :class:`ContactGeometry` row, a warm start for the local
  contact problem.

The spline runs through profile samples ``step`` apart (default 0.1 mm): at the
S1002 section limits, where the curvature jumps, it departs from the exact profile
by ~ step^2 * jump / 24 ~ 3e-8 m.
"""

from __future__ import annotations

import math

import numpy as np

from railstab.errors import RailstabInputError
from railstab.profiles.track import WheelsetTrack, rail_samples

MM = 1e-3


def _spline_points(a: np.ndarray, b: np.ndarray) -> tuple:
    from railstab.contact import Spline

    return Spline(tuple(map(tuple, np.column_stack([a, b]))))


def _chord_parameter(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(a), np.diff(b)))])


def wheel_points(track: WheelsetTrack, side: str, lateral_range=None, step: float = 0.1 * MM):
    """(profile s, axial a, radius rho) samples of one wheel [m], a increasing.

    ``lateral_range`` = (s_min, s_max) restricts the wheel profile coordinate s.
    """
    wheel = track.sides()[side][0]
    lo, hi = float(wheel.lateral.min()), float(wheel.lateral.max())
    if lateral_range is not None:
        lo, hi = max(lo, lateral_range[0]), min(hi, lateral_range[1])
        if not hi - lo > 4 * step:
            raise RailstabInputError("lateral_range", lateral_range, f"a part of the wheel within [{lo}, {hi}] m")
    s = np.linspace(lo, hi, int(math.ceil((hi - lo) / step)) + 1)
    height, _ = wheel.evaluate(s)
    axial = track.taping_half_spacing + s
    if side == "right":
        axial, s, height = -axial[::-1], s[::-1], height[::-1]
    return s, axial, track.nominal_radius + height


def wheel_surface(track: WheelsetTrack, side: str = "left", lateral_range=None, step: float = 0.1 * MM):
    """The wheel as a :class:`~railstab.contact.RevolutionSurface` (body frame) [m].

    Parameters
    ----------
    track : WheelsetTrack
    side : str
        ``"left"`` or ``"right"``.
    lateral_range : (float, float), optional
        Part of the profile (s from the taping line) [m], e.g. (-0.026, 0.060) for
        the S1002 tread and (-0.070, -0.026) for its flange.
    step : float
        Spacing of the spline knots along s [m].
    """
    from railstab.contact import RevolutionSurface

    _, axial, radius = wheel_points(track, side, lateral_range, step)
    return RevolutionSurface([_spline_points(axial, radius)])


#: Length of the straight extensions of a wheel piece beyond its ends [m].
PIECE_EXTENSION = 20.0 * MM


def _end_tangents(spline):
    """Unit tangents (a, rho) of a :class:`~railstab.contact.Spline` at its first and last knot."""
    rows = spline.rows(0.0)
    first, last = rows[0], rows[-1]
    h = last[2] - last[1]
    d0 = np.array([first[4], first[8]])
    d1 = np.array([last[4] + 2 * last[5] * h + 3 * last[6] * h**2, last[8] + 2 * last[9] * h + 3 * last[10] * h**2])
    return d0 / np.hypot(*d0), d1 / np.hypot(*d1)


def wheel_parameter(track: WheelsetTrack, side: str, lateral_range, lateral, step: float = 0.1 * MM,
                    extension: float = PIECE_EXTENSION) -> np.ndarray:
    """Profile parameter t [m] of :func:`wheel_piece_surface` at profile coordinates s [m]."""
    s, axial, radius = wheel_points(track, side, lateral_range, step)
    order = np.argsort(s)
    return extension + np.interp(lateral, s[order], _chord_parameter(axial, radius)[order])


def wheel_piece_surface(track: WheelsetTrack, side: str, lateral_range, step: float = 0.1 * MM,
                        extension: float = PIECE_EXTENSION):
    """A piece ``lateral_range`` = (s_min, s_max) [m] of a wheel profile as a contact surface
    with straight (conical) extensions of length ``extension`` [m] beyond its ends.

    The contact range of the surface is the piece; the extensions continue the
    piece's end tangents (C1), so that the local contact problem of
    :mod:`railstab.contact` still has a smooth, well-posed solution when the
    piece's contact point has left it (a contact-point jump to another piece)
    and classifies it as out of range (no force).  Parameter: chord length from
    the start of the first extension (:func:`wheel_parameter`).
    """
    from railstab.contact import RevolutionSurface, Segment
    from railstab.contact.kernels import layout as L

    _, axial, radius = wheel_points(track, side, lateral_range, step)
    spline = _spline_points(axial, radius)
    d0, d1 = _end_tangents(spline)
    start, end = np.array([axial[0], radius[0]]), np.array([axial[-1], radius[-1]])
    surface = RevolutionSurface([Segment(tuple(start - extension * d0), tuple(start)), spline,
                                 Segment(tuple(end), tuple(end + extension * d1))])
    length = float(_chord_parameter(axial, radius)[-1])
    surface.data[L.S_U1MIN], surface.data[L.S_U1MAX] = extension, extension + length
    surface.u1_range = (extension, extension + length)
    return surface


def rail_points(track: WheelsetTrack, side: str, step: float = 0.1 * MM):
    """(y, z) of a rail's upper surface on track [m], y increasing, ``step`` apart."""
    rows, y0, dy = rail_samples(track, side)
    y = y0 + dy * np.arange(rows.shape[1])
    every = max(int(round(step / dy)), 1)
    keep = np.unique(np.r_[np.arange(0, len(y), every), len(y) - 1])
    return y[keep], rows[0][keep]


def rail_surface(track: WheelsetTrack, side: str = "left", length: float = 10.0, step: float = 0.1 * MM):
    """The rail's upper surface as a :class:`~railstab.contact.ExtrusionSurface` (track frame).

    Parameters
    ----------
    track : WheelsetTrack
    side : str
        ``"left"`` or ``"right"``.
    length : float
        Extrusion range x in [-length, length] [m].
    step : float
        Spacing of the spline knots [m].
    """
    from railstab.contact import ExtrusionSurface

    y, z = rail_points(track, side, step)
    return ExtrusionSurface([_spline_points(y, z)], axial_range=(-length, length))


def first_guess(track: WheelsetTrack, geometry, index: int, side: str = "left",
                lateral_range=None, step: float = 0.1 * MM) -> np.ndarray:
    """Convective coordinates (t_wheel, angle, t_rail, x) of the rigid contact of row ``index``.

    For the surfaces of :func:`wheel_surface` and :func:`rail_surface` built with
    the same ``lateral_range`` and ``step``.
    """
    data = getattr(geometry, side)
    s, axial, radius = wheel_points(track, side, lateral_range, step)
    t_wheel = _chord_parameter(axial, radius)
    order = np.argsort(s)
    wheel_t = float(np.interp(data["wheel_lateral"][index], s[order], t_wheel[order]))
    y, z = rail_points(track, side, step)
    rail_t = float(np.interp(data["y"][index], y, _chord_parameter(y, z)))
    angle = math.atan2(data["x"][index], radius.mean())
    return np.array([wheel_t, angle, rail_t, float(data["x"][index])])
