"""A wheel or rail profile: a point list with an evaluator, CSV input/output, smoothing.

Profile files are CSV point lists in millimetres (SI inside, mm only in profile files):
two columns ``lateral_mm, height_mm``, optional ``#`` comment lines and an optional
header line of names.  Coordinates follow :mod:`railstab.profiles.standard`: a wheel
from the taping line (field side positive, flange negative, height radially
outward); a rail from its centre line (field side positive, gauge side negative,
height up).  Bad files raise :class:`~railstab.errors.RailstabInputError` naming the
file and the line.
"""

from __future__ import annotations

import dataclasses
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.interpolate import CubicSpline, make_smoothing_spline

from railstab.errors import RailstabInputError
from railstab.io import write_text_atomic
from railstab.params.limits import read_input_text

MM = 1e-3
KINDS = ("wheel", "rail")
MIN_POINTS = 10

#: Plausible extents [m] of a profile, to catch files in the wrong unit.
WIDTH_RANGE = {"wheel": (0.05, 0.25), "rail": (0.02, 0.20)}
HEIGHT_RANGE = {"wheel": (0.005, 0.08), "rail": (0.002, 0.20)}


@dataclass(frozen=True)
class Profile:
    """A wheel or rail profile in its own frame [m].

    Attributes
    ----------
    name : str
        Label ("S1002", a file name).
    kind : str
        ``"wheel"`` or ``"rail"``.
    lateral, height : ndarray
        The points (s, h) [m], in the order along the profile (a wheel: s increasing).
    source : str
        Where the profile comes from (standard, file path).
    function : callable or None
        Exact evaluator ``s -> (h, dh/ds)`` of a wheel profile (analytic profiles);
        without it a wheel is evaluated by a cubic spline through the points.
    """

    name: str
    kind: str
    lateral: np.ndarray
    height: np.ndarray
    source: str = ""
    function: Callable | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise RailstabInputError("profile.kind", self.kind, f"one of {', '.join(KINDS)}")
        object.__setattr__(self, "lateral", np.asarray(self.lateral, dtype=float))
        object.__setattr__(self, "height", np.asarray(self.height, dtype=float))

    @property
    def points(self) -> np.ndarray:
        """(n, 2) array of (lateral, height) [m]."""
        return np.column_stack([self.lateral, self.height])

    def evaluate(self, lateral) -> tuple[np.ndarray, np.ndarray]:
        """Height h(s) [m] and slope dh/ds [-] of a wheel profile at ``lateral`` [m]."""
        if self.kind != "wheel":
            raise RailstabInputError("profile.kind", self.kind, "a wheel profile for evaluate()")
        if self.function is not None:
            return self.function(lateral)
        spline = CubicSpline(self.lateral, self.height)
        lateral = np.asarray(lateral, dtype=float)
        return spline(lateral), spline(lateral, 1)

    def replace(self, **changes) -> "Profile":
        """A copy with some attributes changed."""
        return dataclasses.replace(self, **changes)

    def to_csv_text(self) -> str:
        """The profile as CSV text in mm (loads back with :func:`read_profile_csv`)."""
        buffer = io.StringIO()
        buffer.write(f"# railstab {self.kind} profile: {self.name}\n")
        if self.source:
            buffer.write(f"# source: {self.source}\n")
        buffer.write("# lateral: from the taping line (wheel) or the rail centre line (rail), "
                     "field side positive\n" if self.kind == "wheel" else
                     "# lateral: from the rail centre line, field side positive; height up\n")
        buffer.write("lateral_mm,height_mm\n")
        np.savetxt(buffer, self.points / MM, delimiter=",", fmt="%.6f")
        return buffer.getvalue()


def write_profile_csv(profile: Profile, path: str | os.PathLike) -> None:
    """Write ``profile`` as a CSV point list in mm, atomically."""
    write_text_atomic(path, profile.to_csv_text())


def _parse_rows(lines: list[str], where: str) -> tuple[np.ndarray, np.ndarray]:
    """Numeric rows and their 1-based line numbers; comments and one header skipped."""
    rows, numbers, header_seen = [], [], False
    for number, raw in enumerate(lines, start=1):
        text = raw.split("#", 1)[0].strip()
        if not text:
            continue
        fields = [item.strip() for item in text.replace(";", ",").replace("\t", ",").split(",")]
        fields = [item for item in fields if item] if len(fields) > 2 else fields
        if len(fields) == 1:
            fields = text.split()
        try:
            values = [float(item) for item in fields]
        except ValueError:
            if not rows and not header_seen:
                header_seen = True
                continue
            raise RailstabInputError(f"{where}:{number}", raw.strip(), "two numbers: lateral_mm, height_mm") from None
        if len(values) != 2:
            raise RailstabInputError(f"{where}:{number}", raw.strip(), "two numbers: lateral_mm, height_mm")
        if not all(np.isfinite(values)):
            raise RailstabInputError(f"{where}:{number}", raw.strip(), "finite numbers (no NaN or inf)")
        rows.append(values)
        numbers.append(number)
    return np.array(rows, dtype=float).reshape(-1, 2), np.array(numbers, dtype=int)


def check_points(points: np.ndarray, lines: np.ndarray, kind: str, where: str) -> np.ndarray:
    """Validate a profile point list [m]; return it ordered along increasing lateral.

    Checks: enough points; no duplicated consecutive points; plausible width and
    height (a unit error shows as a head 72 m or 0.072 mm wide); a wheel strictly
    monotone in the lateral coordinate; a rail not self-intersecting and monotone
    over its upper surface (between its two lateral extremes).  Errors name
    ``where`` and the file line of the offending point.
    """
    if len(points) < MIN_POINTS:
        raise RailstabInputError(where, f"{len(points)} points", f"at least {MIN_POINTS} points")
    if points[-1, 0] < points[0, 0]:
        points, lines = points[::-1], lines[::-1]
    step = np.hypot(*np.diff(points, axis=0).T)
    if np.any(step == 0.0):
        i = int(np.argmax(step == 0.0)) + 1
        raise RailstabInputError(f"{where}:{lines[i]}", tuple(points[i] / MM), "no duplicated points")
    _check_extent(points, kind, where)
    if kind == "wheel":
        _check_monotone(points, lines, 0, len(points), where)
    else:
        _check_self_intersection(points, lines, where)
        _check_rail_head(points, lines, where)
    return points


def _check_extent(points: np.ndarray, kind: str, where: str) -> None:
    width = np.ptp(points[:, 0])
    height = np.ptp(points[:, 1])
    (w_lo, w_hi), (h_lo, h_hi) = WIDTH_RANGE[kind], HEIGHT_RANGE[kind]
    if not w_lo <= width <= w_hi:
        raise RailstabInputError(f"{where} (width)", f"{width / MM:g} mm",
                                 f"a {kind} profile {w_lo / MM:g}-{w_hi / MM:g} mm wide (coordinates in mm)")
    if not h_lo <= height <= h_hi:
        raise RailstabInputError(f"{where} (height range)", f"{height / MM:g} mm",
                                 f"a {kind} profile {h_lo / MM:g}-{h_hi / MM:g} mm high (coordinates in mm)")


def _check_monotone(points, lines, start, stop, where) -> None:
    step = np.diff(points[start:stop, 0])
    if np.any(step <= 0):
        i = start + int(np.argmax(step <= 0)) + 1
        raise RailstabInputError(f"{where}:{lines[i]}", tuple(np.round(points[i] / MM, 6)),
                                 "lateral coordinates strictly monotone along the profile "
                                 "(a wheel everywhere, a rail over its head between the widest points)")


def upper_surface(lateral: np.ndarray, height: np.ndarray) -> slice:
    """The part of a rail polyline seen from above: from its highest point outwards
    on both sides for as long as the lateral coordinate keeps moving outwards."""
    top = int(np.argmax(height))
    step = np.diff(lateral)
    direction = 1.0 if lateral[-1] > lateral[0] else -1.0
    forward = np.flatnonzero(direction * step[top:] <= 0)
    backward = np.flatnonzero(direction * step[:top][::-1] <= 0)
    stop = top + (forward[0] if forward.size else len(step) - top) + 1
    start = top - (backward[0] if backward.size else top)
    return slice(start, stop)


def _check_rail_head(points, lines, where) -> None:
    """The head seen from above (from the top outwards while the lateral coordinate
    keeps moving out) must span the whole width: a fold in the head is an error."""
    part = upper_surface(points[:, 0], points[:, 1])
    low, high = int(np.argmin(points[:, 0])), int(np.argmax(points[:, 0]))
    for extreme, end in ((low, part.start), (high, part.stop - 1)):
        if points[end, 0] != points[extreme, 0]:
            i = end + (1 if end == part.stop - 1 else -1)
            raise RailstabInputError(f"{where}:{lines[i]}", tuple(np.round(points[i] / MM, 6)),
                                     "a rail head whose lateral coordinate moves steadily outwards from "
                                     "the top to the widest points (no folds)")


def _check_self_intersection(points, lines, where) -> None:
    """Raise if two non-adjacent segments of the polyline cross (O(n^2) vectorised)."""
    a, b = points[:-1], points[1:]
    d = b - a
    for i in range(len(a) - 2):
        j = np.arange(i + 2, len(a))
        r, s = d[i], d[j]
        denom = r[0] * s[:, 1] - r[1] * s[:, 0]
        q = a[j] - a[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (q[:, 0] * s[:, 1] - q[:, 1] * s[:, 0]) / denom
            u = (q[:, 0] * r[1] - q[:, 1] * r[0]) / denom
        hit = (denom != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        if hit.any():
            k = int(j[np.argmax(hit)]) + 1
            raise RailstabInputError(f"{where}:{lines[k]}", tuple(np.round(points[k] / MM, 6)),
                                     f"a profile that does not cross itself (crosses the segment at line {lines[i + 1]})")


def read_profile_csv(path: str | os.PathLike, kind: str, name: str | None = None) -> Profile:
    """Load a measured or exported profile from a CSV point list in mm.

    Parameters
    ----------
    path : path-like
        The CSV file (``lateral_mm, height_mm`` per line).
    kind : str
        ``"wheel"`` or ``"rail"``.
    name : str, optional
        Label; default the file name.

    Raises
    ------
    RailstabInputError
        Unreadable file, a non-numeric, NaN or incomplete line, too few points,
        duplicated or non-monotone coordinates, a self-intersecting polyline, or
        an extent that shows the wrong unit; the message names the file and line.
    """
    if kind not in KINDS:
        raise RailstabInputError("profile kind", kind, f"one of {', '.join(KINDS)}")
    where = str(path)
    lines = read_input_text(path, "profile file").splitlines()
    values, numbers = _parse_rows(lines, where)
    points = check_points(values * MM, numbers, kind, where)
    return Profile(name or Path(path).stem, kind, points[:, 0], points[:, 1], source=where)


def smooth_profile(profile: Profile, wavelength: float, step: float = 0.1 * MM) -> Profile:
    """Smooth a measured profile: a penalised spline in arc length, resampled.

    Parameters
    ----------
    profile : Profile
        The profile to smooth.
    wavelength : float
        Cut-off wavelength [m]: undulations much shorter than it are removed,
        much longer ones kept (half-power at ``wavelength``).
    step : float
        Spacing of the resampled points along the arc [m].

    Notes
    -----
    Each coordinate is fitted by :func:`scipy.interpolate.make_smoothing_spline`
    as a function of the arc length u, minimising sum (x_i - f(u_i))^2 +
    lam * int f''^2 du.  For points spaced h apart the filter's response to a
    wave number k is 1 / (1 + lam h k^4), so lam = 1 / (h k_c^4) with
    k_c = 2 pi / wavelength puts the half-power point at the cut-off.
    """
    if not (wavelength > 0 and np.isfinite(wavelength)):
        raise RailstabInputError("smoothing wavelength", wavelength, "a finite length > 0 [m]")
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(profile.points, axis=0).T))])
    spacing = arc[-1] / (len(arc) - 1)
    lam = 1.0 / (spacing * (2 * np.pi / wavelength) ** 4)
    fit_s = make_smoothing_spline(arc, profile.lateral, lam=lam)
    fit_h = make_smoothing_spline(arc, profile.height, lam=lam)
    new_arc = np.linspace(0.0, arc[-1], max(int(arc[-1] / step), MIN_POINTS) + 1)
    lateral, height = fit_s(new_arc), fit_h(new_arc)
    order = np.argsort(lateral) if profile.kind == "wheel" else slice(None)
    return Profile(f"{profile.name} (smoothed {wavelength / MM:g} mm)", profile.kind,
                   lateral[order], height[order], source=profile.source)
