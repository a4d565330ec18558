"""Calibration of the tangential penalty epsilon_T against a target response (WS04).

The paper [1] (§4.2, Figure 11) calibrates epsilon_T so that the nonlinear
wheelset reproduces Carter's linear response at 15 m/s and reports
epsilon_T = 3.6e7 N/m (model WS04).  Here the calibration is a least-squares
problem on the lateral displacement over a stated time window:

    J(eps_T) = sqrt( mean_{t_k in window} (y_nl(t_k; eps_T) - y_target(t_k))^2 )

minimised over log10(eps_T) within bounds.  J is not convex in general (a
phase slip of one period makes a local minimum), so the bounds are first
scanned on a logarithmic grid (this is also the misfit curve that is reported)
and ``scipy.optimize.minimize_scalar(method="bounded")`` then refines the best
grid point between its neighbours.  A run that ends early (flange contact,
derailment) is charged, for each missing sample, |y_target| plus the flange
clearance: the misfit stays finite and grows with the part of the window lost.

The tangential springs of the Coulomb-penalty law add an undamped ripple
(10-40 Hz for eps_T = 1e6-1e8 N/m) to y(t).  Against Carter's smooth response
it only adds a floor to J; against a target that has its own ripple (a
synthetic target made by the model) it makes J rough (the ripple phase drifts
with sqrt(eps_T)), so ``filter_window`` > 0 compares moving averages over that
window [s] of both signals instead (the hunting period is ~0.7 s).

References
----------
[1] P. R. R. de Campos, D. N. Higa, A. Gay Neto, "Lateral stability of railway
    vehicles and new contact formulations", §4.2, Figure 11.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from railstab.analysis.studies import PAPER_WS04_PENALTY, carter_reference
from railstab.dynamics.params import CALIBRATION_PARAMETERS
from railstab.dynamics.simulation import simulate
from railstab.errors import RailstabInputError


@dataclass
class CalibrationResult:
    """Calibrated epsilon_T and the misfit curve.

    Attributes
    ----------
    penalty : float
        Calibrated value of ``parameter`` (epsilon_T [N/m] by default).
    misfit : float
        RMS misfit at ``penalty`` [m].
    window : (float, float)
        Time window of the least squares [s].
    bounds : (float, float)
        Search bounds of epsilon_T [N/m].
    curve : list of dict
        Every evaluation (scan and refinement): penalty, misfit, status, end time.
    at_bound : bool
        The optimum is at a bound (the best match may lie outside).
    target_rms : float
        RMS of the target over the window [m] (scale of the misfit).
    paper_value : float
        The paper's WS04 value, 3.6e7 N/m.
    """

    penalty: float
    misfit: float
    window: tuple
    bounds: tuple
    curve: list
    at_bound: bool
    target_rms: float
    optimizer_success: bool
    filter_window: float = 0.0
    parameter: str = "tangential_penalty"
    paper_value: float = PAPER_WS04_PENALTY
    best_result: object = field(default=None, repr=False)

    def to_dict(self) -> dict:
        out = {k: v for k, v in self.__dict__.items() if k != "best_result"}
        out["relative_misfit"] = self.misfit / self.target_rms if self.target_rms > 0 else math.nan
        return out


def _window_mask(time, window):
    return (time >= window[0] - 1e-12) & (time <= window[1] + 1e-12)


def moving_average(time, signal, width: float):
    """Centred moving average of ``signal`` over ``width`` [s] (uniform time grid)."""
    if width <= 0.0 or signal.size < 3:
        return signal
    n = max(1, int(round(width / (time[1] - time[0]))))
    kernel = np.ones(n) / n
    padded = np.pad(signal, (n // 2, n - 1 - n // 2), mode="edge")
    return np.convolve(padded, kernel, mode="valid")


def response_misfit(result, target_time, target_lateral, window, clearance,
                    filter_window: float = 0.0) -> float:
    """RMS of y_nl - y_target over ``window`` [m] (see the module docstring)."""
    mask = _window_mask(target_time, window)
    target_smooth = moving_average(target_time, target_lateral, filter_window)
    t, y_target = target_time[mask], target_smooth[mask]
    reached = t <= result.time[-1] + 1e-12
    y = np.interp(t[reached], result.time, moving_average(result.time, result.lateral, filter_window))
    squares = np.concatenate([(y - y_target[reached]) ** 2,
                              (np.abs(y_target[~reached]) + clearance) ** 2])
    return float(math.sqrt(np.mean(squares)))


def _check_bounds(bounds):
    lo, hi = (float(b) for b in bounds)
    if not (0.0 < lo < hi and math.isfinite(hi)):
        raise RailstabInputError("bounds", bounds, "two penalties 0 < low < high [N/m]")
    return lo, hi


def _check_window(window, duration):
    t0, t1 = (float(w) for w in window)
    if not (0.0 <= t0 < t1 <= duration + 1e-12):
        raise RailstabInputError("window", window, f"0 <= start < end <= duration ({duration:g} s)")
    return t0, t1


def calibrate_tangential_penalty(wheelset, nonlinear, target=None, window=None,
                                 bounds=(1.0e6, 1.0e9), scan_points: int = 10,
                                 xatol: float = 1e-3, filter_window: float = 0.0,
                                 progress: bool = False,
                                 parameter: str = "tangential_penalty") -> CalibrationResult:
    """Least-squares calibration of epsilon_T (see the module docstring).

    Parameters
    ----------
    wheelset : WheelsetParams
    nonlinear : NonlinearParams
        The model; its ``parameter`` field is the variable.
    parameter : str
        The field calibrated, one of :data:`CALIBRATION_PARAMETERS`; default
        epsilon_T as in the paper.  ``"tangential_damping"`` calibrates c_T, the
        viscous (creep-like) part of the tangential law.
    target : (time [s], y [m]), optional
        Target response; default Carter's linear response of the same wheelset
        (:func:`railstab.analysis.studies.carter_reference`).
    window : (float, float), optional
        Least-squares window [s]; default the whole duration.
    bounds : (float, float)
        epsilon_T search bounds [N/m].
    scan_points : int
        Logarithmic grid points of the initial scan (>= 3).
    xatol : float
        Tolerance of the refinement on log10(epsilon_T).
    filter_window : float
        Moving-average window [s] applied to both responses (0: raw y(t)).
    """
    if parameter not in CALIBRATION_PARAMETERS:
        raise RailstabInputError("parameter", parameter, f"one of {', '.join(CALIBRATION_PARAMETERS)}")
    lo, hi = _check_bounds(bounds)
    window = _check_window(window or (0.0, nonlinear.duration), nonlinear.duration)
    if int(scan_points) < 3:
        raise RailstabInputError("scan_points", scan_points, "an integer >= 3")
    if target is None:
        lin = carter_reference(wheelset, nonlinear)
        target = (lin.time, lin.lateral)
    target_time, target_lateral = (np.asarray(v, float) for v in target)
    run = nonlinear.replace(duration=window[1])
    curve, results = [], {}

    def evaluate(log_penalty):
        penalty = 10.0 ** log_penalty
        result = simulate(wheelset, run.replace(**{parameter: penalty}), progress=progress)
        value = response_misfit(result, target_time, target_lateral, window,
                                nonlinear.flange_clearance, filter_window)
        curve.append({"penalty": penalty, "misfit": value, "status": result.status.value,
                      "end_time_s": result.end_time})
        results[log_penalty] = result
        return value

    grid = np.linspace(math.log10(lo), math.log10(hi), int(scan_points))
    values = np.array([evaluate(g) for g in grid])
    best = int(np.argmin(values))
    left, right = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    opt = minimize_scalar(evaluate, bounds=(left, right), method="bounded", options={"xatol": xatol})
    candidates = [(values[best], grid[best])] + [(float(opt.fun), float(opt.x))]
    misfit, log_best = min(candidates)
    mask = _window_mask(target_time, window)
    return CalibrationResult(
        penalty=10.0 ** log_best, misfit=misfit, window=window, bounds=(lo, hi),
        curve=sorted(curve, key=lambda c: c["penalty"]),
        at_bound=bool(abs(log_best - grid[0]) < 2 * xatol or abs(log_best - grid[-1]) < 2 * xatol),
        target_rms=float(math.sqrt(np.mean(target_lateral[mask] ** 2))),
        optimizer_success=bool(opt.success), filter_window=float(filter_window), parameter=parameter,
        best_result=results.get(log_best),
    )
