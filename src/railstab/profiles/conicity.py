"""Equivalent conicity (EN 15302) from the rolling-radius difference function.

Two methods, both working on a tabulated Delta r(y) interpolated linearly:

``"harmonic"`` - harmonic linearisation (describing function).  The equivalent
    conicity at amplitude A is the slope of the first Fourier coefficient of
    Delta r over a harmonic motion y = A sin(theta):

        tan gamma_e(A) = 1 / (2 pi A) * int_0^2pi Delta r(A sin theta) sin theta d theta.

    This is also the least-squares regression Delta r ~ 2 tan gamma_e y (+ c)
    weighted with the time a harmonic motion spends at each y (the density
    1 / (pi sqrt(A^2 - y^2))): the normal equation of that regression is exactly
    the Fourier integral above, and the constant c does not change the slope
    because sin theta and 1 are orthogonal over a period.

``"integration"`` - EN 15302 Annex B: the nonlinear kinematic (Klingel) equation
    y'' = -Delta r(y) / (2 e r0) is integrated over one oscillation between the
    turning points y_min < y_max with y_max - y_min = 2 A and equal "potential"
    G(y) = int Delta r dy at both; the wavelength is

        lambda = 2 sqrt(e r0) * I,   I = int_{y_min}^{y_max} dy / sqrt(G(y_max) - G(y)),

    and Klingel's formula lambda = 2 pi sqrt(e r0 / tan gamma_e) gives
    tan gamma_e = pi^2 / I^2, independent of e and r0.  The turning-point
    singularities are removed by y = y0 + (y_t - y0) sin(phi) on each side of the
    equilibrium y0 (Delta r(y0) = 0), then Gauss-Legendre quadrature.

For a linear Delta r = 2 gamma y both give gamma exactly; they differ for a
nonlinear Delta r (tests/profiles/test_conicity.py checks each against its
closed form for a piecewise-linear Delta r, and both against the reference
results of EN 15302 Annex E, case E1).

References
----------
EN 15302:2008+A1:2010, Railway applications - Method for determining the
equivalent conicity (Annex B: Klingel integration; Annex C: linear regression).
A. Gelb, W.E. Vander Velde, Multiple-Input Describing Functions and Nonlinear
System Design, McGraw-Hill 1968 (the describing function of a static nonlinearity).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from railstab.errors import RailstabInputError

METHODS = ("harmonic", "integration")
_THETA_POINTS = 4096
_GAUSS_POINTS = 256


def _finite_table(lateral, delta_r) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(lateral, dtype=float)
    d = np.asarray(delta_r, dtype=float)
    if y.shape != d.shape or y.ndim != 1:
        raise RailstabInputError("delta_r", d.shape, f"an array of the shape of lateral {y.shape}")
    keep = np.isfinite(y) & np.isfinite(d)
    y, d = y[keep], d[keep]
    if y.size < 3 or np.any(np.diff(y) <= 0):
        raise RailstabInputError("lateral", "table", "at least 3 finite, strictly increasing values")
    return y, d


def harmonic_conicity(lateral, delta_r, amplitude, centre: float = 0.0) -> np.ndarray:
    """Equivalent conicity by harmonic linearisation of Delta r(y) [-].

    Parameters
    ----------
    lateral : array_like
        Increasing lateral displacements y of the table [m].
    delta_r : array_like
        Rolling-radius difference r_L - r_R at ``lateral`` [m].
    amplitude : array_like
        Amplitudes A of the harmonic motion [m]; NaN where centre +- A leaves the table.
    centre : float
        Centre of the motion [m].

    Notes
    -----
    tan gamma_e = (1 / 2 pi A) int_0^2pi Delta r(centre + A sin t) sin t dt,
    midpoint rule with 4096 points (the interpolant is piecewise linear, so the
    error is O(N^-2) ~ 1e-7 relative).
    """
    y, d = _finite_table(lateral, delta_r)
    amplitude = np.atleast_1d(np.asarray(amplitude, dtype=float))
    theta = (np.arange(_THETA_POINTS) + 0.5) * (2 * np.pi / _THETA_POINTS)
    sin = np.sin(theta)
    out = np.full(amplitude.shape, np.nan)
    for i, a in enumerate(amplitude):
        if not (a > 0) or centre - a < y[0] or centre + a > y[-1]:
            continue
        values = np.interp(centre + a * sin, y, d)
        out[i] = np.mean(values * sin) / a
    return out


def antiderivative(lateral: np.ndarray, delta_r: np.ndarray, y) -> np.ndarray:
    """G(y) = int_{lateral[0]}^{y} Delta r dy' of the piecewise-linear interpolant [m^2].

    Exact (piecewise quadratic), so G(y_max) - G(y) keeps its precision near y_max.
    """
    nodes = np.concatenate([[0.0], np.cumsum(0.5 * (delta_r[1:] + delta_r[:-1]) * np.diff(lateral))])
    y = np.asarray(y, dtype=float)
    i = np.clip(np.searchsorted(lateral, y) - 1, 0, len(lateral) - 2)
    h = lateral[i + 1] - lateral[i]
    t = y - lateral[i]
    slope = (delta_r[i + 1] - delta_r[i]) / h
    return nodes[i] + delta_r[i] * t + 0.5 * slope * t * t


def equilibrium(lateral: np.ndarray, delta_r: np.ndarray) -> float:
    """y0 where Delta r changes sign (closest to y = 0) [m]."""
    change = np.flatnonzero(np.sign(delta_r[:-1]) * np.sign(delta_r[1:]) <= 0)
    if change.size == 0:
        raise RailstabInputError("delta_r", "one-signed", "a Delta r function that changes sign")
    i = change[np.argmin(np.abs(lateral[change]))]
    d0, d1 = delta_r[i], delta_r[i + 1]
    if d0 == d1:
        return float(lateral[i])
    return float(lateral[i] + (lateral[i + 1] - lateral[i]) * d0 / (d0 - d1))


def _crossing(y, d, nodes, level, lo, hi):
    """The u in [y[lo], y[hi]] where the piecewise-quadratic G(u) = level, G monotone there
    (the exact inverse: a quadratic in the bracketing interval)."""
    values = nodes[lo: hi + 1]
    increasing = values[-1] >= values[0]
    k = np.searchsorted(values if increasing else values[::-1], level)
    k = (k if increasing else len(values) - k) - 1
    i = lo + int(np.clip(k, 0, hi - lo - 1))
    h = y[i + 1] - y[i]
    a, b, c = 0.5 * (d[i + 1] - d[i]) / h, d[i], nodes[i] - level
    if abs(a) * h < 1e-12 * max(abs(b), 1e-300):
        t = -c / b if b != 0 else 0.0
    else:
        root = math.sqrt(max(b * b - 4 * a * c, 0.0))
        t = (2 * -c) / (b + math.copysign(root, b)) if b != 0 or root != 0 else 0.0
    return y[i] + min(max(t, 0.0), h)


def _turning_points(y, d, y0, amplitude):
    """(y_min, y_max) with y_max - y_min = 2 A and G(y_min) = G(y_max), or None."""
    nodes = np.concatenate([[0.0], np.cumsum(0.5 * (d[1:] + d[:-1]) * np.diff(y))])
    g0 = float(antiderivative(y, d, y0))
    split = int(np.searchsorted(y, y0))  # y[split - 1] < y0 <= y[split]
    at_node = split < len(y) and y[split] == y0
    left = np.concatenate([nodes[:split], [g0]])
    y_left = np.concatenate([y[:split], [y0]])
    d_left = np.concatenate([d[:split], [0.0]])
    start = split + 1 if at_node else split
    right = np.concatenate([[g0], nodes[start:]])
    y_right = np.concatenate([[y0], y[start:]])
    d_right = np.concatenate([[0.0], d[start:]])
    if len(y_left) < 2 or len(y_right) < 2:
        return None
    top = min(left[0], right[-1])

    def lower(level):
        return _crossing(y_left, d_left, left, level, 0, len(y_left) - 1)

    def upper(level):
        return _crossing(y_right, d_right, right, level, 0, len(y_right) - 1)

    if upper(top) - lower(top) < 2 * amplitude:
        return None
    # scipy.optimize only here: Carter's model imports this module for Klingel's wavelength
    from scipy.optimize import brentq

    width = lambda level: upper(level) - lower(level) - 2 * amplitude  # noqa: E731
    level = brentq(width, g0, top, xtol=1e-30, rtol=1e-15, maxiter=200)
    return lower(level), upper(level)


def _potential_drop(y, d, nodes, u, y_turn):
    """G(y_turn) - G(u) = int_u^{y_turn} Delta r dy of the piecewise-linear interpolant [m^2].

    Summed from the partial segments at both ends and the node differences between
    them, so that it keeps its relative precision as u -> y_turn (no difference of
    two large antiderivative values)."""
    lo, hi = np.minimum(u, y_turn), np.maximum(u, y_turn)
    i = np.clip(np.searchsorted(y, lo, side="right") - 1, 0, len(y) - 2)
    j = np.clip(np.searchsorted(y, hi, side="right") - 1, 0, len(y) - 2)
    value = lambda x, k: d[k] + (d[k + 1] - d[k]) * (x - y[k]) / (y[k + 1] - y[k])  # noqa: E731
    d_lo, d_hi = value(lo, i), value(hi, j)
    same = i == j
    inside = 0.5 * (hi - lo) * (d_lo + d_hi)
    across = (0.5 * (y[i + 1] - lo) * (d_lo + d[i + 1]) + (nodes[j] - nodes[np.minimum(i + 1, j)])
              + 0.5 * (hi - y[j]) * (d[j] + d_hi))
    total = np.where(same, inside, across)
    return np.where(u <= y_turn, total, -total)


@functools.lru_cache(maxsize=4)
def _gauss_legendre(count: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(count)


def _half_integral(y, d, nodes, y0, y_turn):
    """int dy / sqrt(G(y_turn) - G(y)) from y0 to y_turn (either side), by y = y0 + (y_turn - y0) sin p."""
    points, weights = _gauss_legendre(_GAUSS_POINTS)
    p = 0.25 * np.pi * (points + 1.0)
    span = y_turn - y0
    u = y0 + span * np.sin(p)
    gap = _potential_drop(y, d, nodes, u, y_turn)  # G(y_turn) - G(u) > 0 on both sides
    integrand = abs(span) * np.cos(p) / np.sqrt(np.maximum(gap, 1e-300))
    return 0.25 * np.pi * float(np.dot(weights, integrand))


def integration_conicity(lateral, delta_r, amplitude) -> np.ndarray:
    """Equivalent conicity by integrating the nonlinear Klingel equation (EN 15302 Annex B) [-].

    Parameters
    ----------
    lateral : array_like
        Increasing lateral displacements y of the table [m].
    delta_r : array_like
        r_L - r_R at ``lateral`` [m].
    amplitude : array_like
        Amplitudes A = (y_max - y_min) / 2 of the kinematic oscillation [m]; NaN
        where the oscillation leaves the table.

    Notes
    -----
    tan gamma_e = pi^2 / I^2 with I = int dy / sqrt(G(y_max) - G(y)) (module
    docstring); EN 15302:2008+A1:2010, Annex B.
    """
    y, d = _finite_table(lateral, delta_r)
    y0 = equilibrium(y, d)
    amplitude = np.atleast_1d(np.asarray(amplitude, dtype=float))
    out = np.full(amplitude.shape, np.nan)
    for i, a in enumerate(amplitude):
        if not a > 0:
            continue
        turning = _turning_points(y, d, y0, a)
        if turning is None:
            continue
        nodes = np.concatenate([[0.0], np.cumsum(0.5 * (d[1:] + d[:-1]) * np.diff(y))])
        total = _half_integral(y, d, nodes, y0, turning[1]) + _half_integral(y, d, nodes, y0, turning[0])
        out[i] = (np.pi / total) ** 2
    return out


def equivalent_conicity(lateral, delta_r, amplitude, method: str = "integration") -> np.ndarray:
    """Equivalent conicity tan gamma_e at each amplitude [-] by ``method`` (see module).

    The default, EN 15302 Annex B integration, reproduces the standard's reference
    results of Annex E (case E1) to their rounding (0.0005); the harmonic
    linearisation departs from them by up to 0.0033 at 6 mm (tests/profiles).
    """
    if method not in METHODS:
        raise RailstabInputError("conicity method", method, f"one of {', '.join(METHODS)}")
    if method == "harmonic":
        return harmonic_conicity(lateral, delta_r, amplitude)
    return integration_conicity(lateral, delta_r, amplitude)


@dataclass(frozen=True)
class ConicityCurve:
    """Equivalent conicity versus amplitude, with Klingel's wavelength.

    Attributes
    ----------
    amplitude : ndarray
        Lateral amplitudes [m].
    conicity : ndarray
        tan gamma_e [-].
    wavelength : ndarray
        Klingel wavelength 2 pi sqrt(r0 l / tan gamma_e) [m].
    method : str
    rolling_radius, half_contact_spacing : float
        r0 and l used in the wavelength [m].
    """

    amplitude: np.ndarray
    conicity: np.ndarray
    wavelength: np.ndarray
    method: str
    rolling_radius: float
    half_contact_spacing: float
    extra: dict = field(default_factory=dict)

    def at(self, amplitude: float) -> float:
        """Conicity interpolated at ``amplitude`` [m]."""
        return float(np.interp(amplitude, self.amplitude, self.conicity))

    def to_columns(self) -> dict:
        out = {"amplitude_m": self.amplitude, "conicity": self.conicity, "wavelength_m": self.wavelength}
        out.update(self.extra)
        return out


def klingel_wavelength(rolling_radius: float, half_contact_spacing: float, conicity: float) -> float:
    """Klingel's kinematic wavelength L = 2 pi sqrt(r0 l / lambda0) [m] (Klingel 1883).

    Parameters
    ----------
    rolling_radius : float
        r0 [m].
    half_contact_spacing : float
        l [m].
    conicity : float
        lambda0 [-]; zero gives an infinite wavelength.
    """
    if conicity <= 0:
        return math.inf
    return 2 * math.pi * math.sqrt(rolling_radius * half_contact_spacing / conicity)


def conicity_curve(lateral, delta_r, amplitude, rolling_radius: float, half_contact_spacing: float,
                   method: str = "integration") -> ConicityCurve:
    """Equivalent conicity and Klingel wavelength over ``amplitude`` [m].

    Parameters
    ----------
    lateral, delta_r : array_like
        The Delta r(y) table [m].
    amplitude : array_like
        Amplitudes [m] (EN 15302 evaluates 1-8 mm; 3 mm is the reference value).
    rolling_radius : float
        r0 [m].
    half_contact_spacing : float
        l, half the lateral distance between the contact points [m].
    method : str
        ``"integration"`` (EN 15302 Annex B, default) or ``"harmonic"``.
    """
    amplitude = np.atleast_1d(np.asarray(amplitude, dtype=float))
    conicity = equivalent_conicity(lateral, delta_r, amplitude, method)
    wavelength = np.array([klingel_wavelength(rolling_radius, half_contact_spacing, c)
                           if np.isfinite(c) else math.nan for c in conicity])
    return ConicityCurve(amplitude, conicity, wavelength, method, rolling_radius, half_contact_spacing)


def linear_parameters(geometry, amplitude: float, method: str = "integration") -> dict:
    """Parameters of Carter's linear wheelset equivalent to ``geometry`` at ``amplitude``.

    Parameters
    ----------
    geometry : ContactGeometry
        A rigid contact table over y (zero yaw), covering +-amplitude.
    amplitude : float
        Lateral amplitude [m].
    method : str
        Conicity method (see :func:`equivalent_conicity`).

    Returns
    -------
    dict
        Fields of :class:`~railstab.params.WheelsetParams`: ``conicity`` [-] (EN 15302),
        ``rolling_radius`` and ``half_contact_spacing`` of the centred wheelset [m],
        ``contact_angle`` delta0 [rad] and ``contact_angle_parameter`` epsilon0 [-].

    Notes
    -----
    epsilon0 is defined by delta_L - delta_R = 2 epsilon0 y / l (railstab.params);
    it is linearised like Delta r, by the first harmonic of delta_L - delta_R over
    y = A sin(theta): epsilon0 = l * (1 / 2 pi A) int (delta_L - delta_R) sin(theta).
    """
    y = geometry.lateral
    centre = int(np.argmin(np.abs(y)))
    half = 0.5 * float(geometry.left["y"][centre] - geometry.right["y"][centre])
    gain = harmonic_conicity(y, geometry.contact_angle_difference, [amplitude])[0]
    return {
        "conicity": float(equivalent_conicity(y, geometry.delta_r, [amplitude], method)[0]),
        "rolling_radius": float(0.5 * (geometry.left["rolling_radius"][centre]
                                       + geometry.right["rolling_radius"][centre])),
        "half_contact_spacing": half,
        "contact_angle": float(0.5 * (geometry.left["contact_angle"][centre]
                                      + geometry.right["contact_angle"][centre])),
        "contact_angle_parameter": float(half * gain),
    }
