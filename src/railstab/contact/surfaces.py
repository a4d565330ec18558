"""Contact surfaces (object layer): validated construction of the surface vectors.

Each surface holds ``data``, the flat float64 vector the kernels read (layout in
:mod:`railstab.contact.kernels.layout`), its parameter ranges, and whether it is
convex or concave.  Poses are checked by :func:`check_pose`.
"""

from __future__ import annotations

import math

import numpy as np

from railstab.contact.kernels import layout as L
from railstab.contact.kernels.geometry import evaluate
from railstab.contact.planar_curves import PlanarCurve, _positive, circle
from railstab.errors import RailstabInputError

_ORTHO_TOL = 1e-9


def _range(field, value):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise RailstabInputError(field, value, "a pair (min, max) of finite numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise RailstabInputError(field, value, "finite (min, max) with min < max (a non-empty range)")
    return lo, hi


def _exponent(field, value):
    v = float(value)
    if not (math.isfinite(v) and v >= 1.0):
        raise RailstabInputError(field, value, "a finite exponent >= 1 (convex super-ellipse)")
    return v


def _curve(field, profile):
    if isinstance(profile, PlanarCurve):
        return profile
    try:
        return PlanarCurve(profile)
    except TypeError:
        raise RailstabInputError(field, profile, "a PlanarCurve or a list of Segment/Arc/Spline") from None


def _signed_area(points):
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


class Surface:
    """Base class: a parameterized surface Γ(u1, u2) in body coordinates.

    Attributes
    ----------
    data : ndarray
        Surface vector for the kernels.
    u1_range, u2_range : (float, float)
        Parameter ranges.
    convexity : str
        "convex", "concave" or "mixed" (sign of the principal curvatures with
        respect to the outward normal, sampled over the ranges).
    """

    kind: int

    def _finish(self, data, u1_range, u2_range, sign, size, period1, period2):
        data[L.S_KIND] = self.kind
        data[L.S_SIGN] = sign
        data[L.S_U1MIN], data[L.S_U1MAX] = u1_range
        data[L.S_U2MIN], data[L.S_U2MAX] = u2_range
        data[L.S_SIZE] = size
        data[L.S_PERIOD1], data[L.S_PERIOD2] = period1, period2
        self.data = data
        self.u1_range, self.u2_range = u1_range, u2_range
        self.convexity = self._convexity()
        data[L.S_CONVEX] = {"convex": 1.0, "concave": -1.0, "mixed": 0.0}[self.convexity]

    @property
    def convex(self):
        return self.convexity == "convex"

    @property
    def concave(self):
        return self.convexity == "concave"

    def evaluate(self, u1, u2, position=None, rotation=None):
        """Rows (Γ, Γ,1, Γ,2, Γ,11, Γ,12, Γ,22) as (6, 3) and the outward normal."""
        return evaluate(self.data, u1, u2, position, rotation)

    def point(self, u1, u2, position=None, rotation=None):
        return self.evaluate(u1, u2, position, rotation)[0][0].copy()

    def normal(self, u1, u2, position=None, rotation=None):
        return self.evaluate(u1, u2, position, rotation)[1]

    def principal_curvatures(self, u1, u2):
        """Principal curvatures [1/m], positive where the surface bends away from the normal."""
        rows, n = self.evaluate(u1, u2)
        first = np.array([[rows[1] @ rows[1], rows[1] @ rows[2]], [rows[1] @ rows[2], rows[2] @ rows[2]]])
        second = -np.array([[rows[3] @ n, rows[4] @ n], [rows[4] @ n, rows[5] @ n]])
        return np.sort(np.linalg.eigvals(np.linalg.solve(first, second)).real)

    def _convexity(self, samples=9):
        lo1, hi1 = self.u1_range
        lo2, hi2 = self.u2_range
        kmin, kmax = np.inf, -np.inf
        for u1 in np.linspace(lo1, hi1, samples + 2)[1:-1]:
            for u2 in np.linspace(lo2, hi2, samples + 2)[1:-1]:
                k = self.principal_curvatures(u1, u2)
                if np.all(np.isfinite(k)):
                    kmin, kmax = min(kmin, k[0]), max(kmax, k[1])
        tol = 1e-9 / self.data[L.S_SIZE]
        if kmin >= -tol:
            return "convex"
        if kmax <= tol:
            return "concave"
        return "mixed"


class RevolutionSurface(Surface):
    """Surface of revolution about body y of a profile (axial a, radius ρ) — the wheel.

    Γ(t, φ) = (ρ(t) sin φ, a(t), -ρ(t) cos φ); φ = 0 is the lowest point.

    Parameters
    ----------
    profile : PlanarCurve or list of Segment / Arc / Spline
        Profile in the (axial, radius) plane [m], in either direction; radii > 0
        (0 only at an end point: a pole, where the normal is undefined).  The
        solid is between the profile and the axis: the normal points away from it.
    angle_range : (float, float)
        Range of φ [rad]; default the full circle.
    flip_normal : bool
        The solid is outside the profile instead (the bore of a hollow body).
    """

    kind = L.KIND_REVOLUTION

    def __init__(self, profile, angle_range=(-math.pi, math.pi), flip_normal=False):
        self.profile = _curve("profile", profile)
        angle_range = _range("angle_range", angle_range)
        _, pts = self.profile.sample()
        if np.any(pts[1:-1, 1] <= 0.0) or np.any(pts[:, 1] < 0.0):
            raise RailstabInputError("profile radius", float(pts[:, 1].min()),
                                     "radii > 0 along the profile (0 allowed only at its ends, a pole)")
        closing = np.vstack([pts, [[pts[-1, 0], 0.0], [pts[0, 0], 0.0]]])
        sign = -1.0 if _signed_area(closing) > 0.0 else 1.0
        sign = -sign if flip_normal else sign
        data = np.concatenate([np.zeros(L.S_DATA), self.profile.rows.reshape(-1)])
        data[L.S_NPIECES] = len(self.profile.rows)
        self._finish(data, self.profile.t_range, angle_range, sign, float(pts[:, 1].max()),
                     0.0, 2 * math.pi)


class ExtrusionSurface(Surface):
    """Extrusion along body x of a planar section (y, z) — the rail.

    Γ(t, x) = (x, y(t), z(t)).

    Parameters
    ----------
    section : PlanarCurve or list of Segment / Arc / Spline
        Section in the (y, z) plane [m], in either direction.  The solid is the
        region the section encloses (an open section is closed by the chord
        between its end points, e.g. a rail head; a single straight segment is a
        plane with the solid on the left of its direction of travel).
    axial_range : (float, float)
        Range of x [m].
    flip_normal : bool
        The solid is outside the section instead (the inside of a tube).
    """

    kind = L.KIND_EXTRUSION

    def __init__(self, section, axial_range=(-1000.0, 1000.0), flip_normal=False):
        self.section = _curve("section", section)
        axial_range = _range("axial_range", axial_range)
        _, pts = self.section.sample()
        sign = 1.0 if _signed_area(pts) >= 0.0 else -1.0
        sign = -sign if flip_normal else sign
        data = np.concatenate([np.zeros(L.S_DATA), self.section.rows.reshape(-1)])
        data[L.S_NPIECES] = len(self.section.rows)
        size = float(np.max(np.ptp(pts, axis=0)))
        period = self.section.t_range[1] if self.section.closed else 0.0
        self._finish(data, self.section.t_range, axial_range, sign, size, period, 0.0)


def circular_rail(radius=0.04, axial_range=(-1000.0, 1000.0), center=(0.0, 0.0)):
    """The paper's rail: extrusion of a circle (radius 0.04 m in §4.2 of the paper).

    The section parameter t is arc length from the lowest point, so the crown is
    at t = π·radius.
    """
    return ExtrusionSurface(circle(_positive("rail radius", radius), center), axial_range)


class SuperEllipseExtrusion(Surface):
    """Extrusion along body x of the super-ellipse |y/a|^n + |z/b|^n = 1.

    Γ(θ, x) with the section r(θ)(cos θ, sin θ), θ the polar angle.
    """

    kind = L.KIND_SUPERELLIPSE_EXTRUSION

    def __init__(self, a, b, n, axial_range=(-1000.0, 1000.0), angle_range=(-math.pi, math.pi)):
        a, b = _positive("a", a), _positive("b", b)
        n = _exponent("n", n)
        data = np.zeros(L.S_DATA + 3)
        data[L.S_DATA:] = a, b, n
        self._finish(data, _range("angle_range", angle_range), _range("axial_range", axial_range),
                     1.0, max(a, b), 2 * math.pi, 0.0)


class SuperEllipsoid(Surface):
    """Barr super-ellipsoid (|x/a|^n2 + |y/b|^n2)^(n1/n2) + |z/c|^n1 = 1.

    Γ(η, ω) = (a X(η) X(ω), b X(η) Y(ω), c Y(η)) with (X, Y) the unit
    super-ellipse of exponent n1 (in η ∈ [-π/2, π/2]) and n2 (in ω).
    """

    kind = L.KIND_SUPERELLIPSOID

    def __init__(self, a, b, c, n1=2.0, n2=2.0, eta_range=(-0.5 * math.pi, 0.5 * math.pi),
                 omega_range=(-math.pi, math.pi)):
        a, b, c = _positive("a", a), _positive("b", b), _positive("c", c)
        n1, n2 = _exponent("n1", n1), _exponent("n2", n2)
        data = np.zeros(L.S_DATA + 5)
        data[L.S_DATA:] = a, b, c, n1, n2
        self._finish(data, _range("eta_range", eta_range), _range("omega_range", omega_range),
                     -1.0, max(a, b, c), 0.0, 2 * math.pi)


def check_pose(position, rotation, field="pose"):
    """Validated (position (3,), rotation (3, 3)) as C-contiguous float64 arrays.

    Raises :class:`RailstabInputError` for non-finite values or a matrix that is
    not a proper rotation (|RᵀR - I| > 1e-9 or det R < 0).
    """
    pos = np.ascontiguousarray(position, dtype=float)
    rot = np.ascontiguousarray(rotation, dtype=float)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)):
        raise RailstabInputError(f"{field}.position", position, "3 finite numbers [m]")
    if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
        raise RailstabInputError(f"{field}.rotation", rotation, "a finite 3x3 rotation matrix")
    err = float(np.max(np.abs(rot.T @ rot - np.eye(3))))
    if err > _ORTHO_TOL or np.linalg.det(rot) < 0.0:
        raise RailstabInputError(f"{field}.rotation", rotation,
                                 f"an orthogonal matrix with det +1 (|RᵀR - I| = {err:.2e} > {_ORTHO_TOL})")
    return pos, rot
