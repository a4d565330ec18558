"""Planar curves for contact surfaces: straight segments, circular arcs, splines.

A curve is a chain of pieces, each a function of one parameter t; consecutive
pieces share their end points.  Segments and arcs are parameterized by arc
length, spline intervals by chord length.  The curve's coordinates are (a, b):
(axial position, radius) for a surface of revolution, (y, z) for the section of
an extrusion.  All lengths in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railstab.contact.kernels import layout as L
from railstab.errors import RailstabInputError

_JOIN_TOL = 1e-9  # [m] largest gap allowed between consecutive pieces


def _finite_vector(field, value, size):
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.size != size or not np.all(np.isfinite(arr)):
        raise RailstabInputError(field, value, f"{size} finite numbers")
    return arr


def _positive(field, value):
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise RailstabInputError(field, value, "a finite number > 0")
    return v


@dataclass(frozen=True)
class Segment:
    """Straight segment from ``start`` to ``end`` (a cone on a revolution) [m]."""

    start: tuple
    end: tuple

    def rows(self, t0):
        p0 = _finite_vector("segment.start", self.start, 2)
        p1 = _finite_vector("segment.end", self.end, 2)
        length = float(np.hypot(*(p1 - p0)))
        if not length > 0.0:
            raise RailstabInputError("segment.end", self.end, "a point different from segment.start")
        d = (p1 - p0) / length
        row = np.zeros(L.PIECE_WIDTH)
        row[:3] = L.PIECE_POLY, t0, t0 + length
        row[3:5] = p0[0], d[0]
        row[7:9] = p0[1], d[1]
        return [row]


@dataclass(frozen=True)
class Arc:
    """Circular arc of ``center`` and ``radius`` from ``start_angle`` to ``end_angle`` [rad].

    The angle is measured from the a axis towards the b axis; the arc runs in the
    direction of increasing angle when ``end_angle > start_angle``.
    """

    center: tuple
    radius: float
    start_angle: float
    end_angle: float

    def rows(self, t0):
        c = _finite_vector("arc.center", self.center, 2)
        radius = _positive("arc.radius", self.radius)
        a0, a1 = float(self.start_angle), float(self.end_angle)
        if not (math.isfinite(a0) and math.isfinite(a1)) or a0 == a1 or abs(a1 - a0) > 2 * math.pi + 1e-12:
            raise RailstabInputError("arc.end_angle", self.end_angle,
                                     "a finite angle different from start_angle by at most 2 pi")
        row = np.zeros(L.PIECE_WIDTH)
        row[:3] = L.PIECE_ARC, t0, t0 + radius * abs(a1 - a0)
        row[3:8] = c[0], c[1], radius, a0, math.copysign(1.0, a1 - a0)
        return [row]


@dataclass(frozen=True)
class Spline:
    """Natural cubic spline through ``points`` (N x 2, N >= 3), chord-length parameter [m]."""

    points: tuple

    def rows(self, t0):
        from scipy.interpolate import CubicSpline

        pts = np.asarray(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 3 or not np.all(np.isfinite(pts)):
            raise RailstabInputError("spline.points", self.points, "at least 3 finite (a, b) points")
        chord = np.hypot(*np.diff(pts, axis=0).T)
        if np.any(chord <= 0.0):
            raise RailstabInputError("spline.points", self.points, "distinct consecutive points")
        t = t0 + np.concatenate([[0.0], np.cumsum(chord)])
        sa = CubicSpline(t, pts[:, 0], bc_type="natural")
        sb = CubicSpline(t, pts[:, 1], bc_type="natural")
        rows = []
        for i in range(len(chord)):
            row = np.zeros(L.PIECE_WIDTH)
            row[:3] = L.PIECE_POLY, t[i], t[i + 1]
            row[3:7] = sa.c[::-1, i]
            row[7:11] = sb.c[::-1, i]
            rows.append(row)
        return rows


def tangent_arcs(start, start_direction, arcs):
    """A chain of tangent circular arcs (e.g. a rail head), as a list of :class:`Arc`.

    Parameters
    ----------
    start : (float, float)
        First point (a, b) [m].
    start_direction : float
        Direction of the tangent at ``start``, angle from the a axis [rad].
    arcs : sequence of (radius, turn)
        Radius [m] and signed turning angle [rad] of each arc; turn > 0 turns
        towards increasing angle (counter-clockwise).
    """
    p = _finite_vector("tangent_arcs.start", start, 2)
    heading = float(start_direction)
    pieces = []
    for k, (radius, turn) in enumerate(arcs):
        radius = _positive(f"tangent_arcs.arcs[{k}].radius", radius)
        turn = float(turn)
        if not (math.isfinite(turn) and turn != 0.0):
            raise RailstabInputError(f"tangent_arcs.arcs[{k}].turn", turn, "a finite angle != 0")
        s = math.copysign(1.0, turn)
        normal_angle = heading + s * math.pi / 2  # towards the centre
        centre = p + radius * np.array([math.cos(normal_angle), math.sin(normal_angle)])
        a0 = normal_angle + math.pi
        pieces.append(Arc(tuple(centre), radius, a0, a0 + turn))
        heading += turn
        p = centre + radius * np.array([math.cos(a0 + turn), math.sin(a0 + turn)])
    return pieces


class PlanarCurve:
    """A chain of :class:`Segment`, :class:`Arc` and :class:`Spline` pieces.

    Attributes
    ----------
    rows : ndarray (n, PIECE_WIDTH)
        Piece table consumed by the kernels.
    t_range : (float, float)
        Parameter range [m].
    closed : bool
        True when the last point coincides with the first.
    """

    def __init__(self, pieces):
        pieces = list(pieces)
        if not pieces:
            raise RailstabInputError("profile", pieces, "at least one segment, arc or spline")
        rows, t0 = [], 0.0
        for piece in pieces:
            new = piece.rows(t0)
            rows.extend(new)
            t0 = new[-1][2]
        self.rows = np.array(rows)
        self.t_range = (0.0, float(t0))
        for i in range(len(self.rows) - 1):
            end = self.point(self.rows[i, 2], piece=i)
            start = self.point(self.rows[i + 1, 1], piece=i + 1)
            if np.hypot(*(end - start)) > _JOIN_TOL:
                raise RailstabInputError(f"profile piece {i + 1}", tuple(start),
                                         f"a piece starting where piece {i} ends, at {tuple(end)}")
        gap = self.point(self.t_range[0]) - self.point(self.t_range[1])
        self.closed = bool(np.hypot(*gap) <= _JOIN_TOL)

    def point(self, t, piece=None):
        """(a, b) at parameter t [m] (optionally evaluating a given piece)."""
        from railstab.contact.kernels.geometry import planar_curve

        rows = self.rows if piece is None else self.rows[piece:piece + 1]
        data = np.concatenate([np.zeros(L.S_DATA), rows.reshape(-1)])
        data[L.S_NPIECES] = len(rows)
        c = np.empty(6)
        planar_curve(data, float(t), c)
        return c[:2].copy()

    def sample(self, per_piece=16):
        """Points along the curve, ``per_piece`` per piece plus the end point."""
        ts = [np.linspace(r[1], r[2], per_piece, endpoint=False) for r in self.rows]
        ts.append([self.t_range[1]])
        t = np.concatenate(ts)
        return t, np.array([self.point(v) for v in t])


def circle(radius, center=(0.0, 0.0)):
    """Full circle, counter-clockwise from angle -π/2 (its lowest point) [m]."""
    return PlanarCurve([Arc(tuple(center), radius, -math.pi / 2, 3 * math.pi / 2)])
