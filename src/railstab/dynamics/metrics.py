"""Measures of a lateral response: growth rate, period and amplitude.

The nonlinear responses carry a small high-frequency ripple (the tangential
contact springs: 20-200 Hz) on top of the hunting oscillation (~1.4 Hz), so
maxima-based fits count ripple maxima as cycles.  The measure here is cycle
based: upward zero crossings of y(t) with hysteresis (a crossing counts only
after y has gone below -``hysteresis`` x max|y| since the previous one); the
period is the mean spacing of the crossings (each located by linear
interpolation); the amplitude of each cycle is max|y| over it; the growth rate
sigma is the least-squares slope of log(cycle amplitude) against the cycle's
mid time.  For an exact y0 e^{sigma t} cos(omega t) it returns sigma to
O((sigma/omega)^2) and 2 pi/omega to rounding (tested).  Linear and nonlinear
responses are measured by the same code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Full cycles (between upward zero crossings) needed for a growth rate and a period.
MIN_CYCLES = 2


@dataclass(frozen=True)
class ResponseMetrics:
    """Growth rate sigma [1/s], period [s] and amplitudes [m] of y(t).

    ``growth_rate`` and ``period`` are NaN with fewer than :data:`MIN_CYCLES` full cycles.
    """

    growth_rate: float
    period: float
    cycles: int
    max_abs: float
    final_amplitude: float
    end_time: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    def growth_text(self) -> str:
        """"growth +0.001 1/s, period 0.7055 s", or why there are none (a response too short)."""
        if math.isfinite(self.growth_rate):
            return f"growth {self.growth_rate:+.4g} 1/s, period {self.period:.4g} s"
        # The first cycle starts at the first upward zero crossing, about half a period in.
        return (f"growth and period too short to measure: need >= {MIN_CYCLES} full cycles (about "
                f"{MIN_CYCLES + 1} periods of simulated time); {self.cycles} measured in {self.end_time:g} s")


def upward_crossings(time: np.ndarray, signal: np.ndarray, hysteresis: float = 0.2) -> np.ndarray:
    """Times [s] of the upward zero crossings of ``signal``, with hysteresis.

    A crossing counts once the signal has gone below -hysteresis x (max |y| since
    the previous crossing), so ripple near zero is ignored whatever the growth.
    """
    crossings, armed, peak = [], False, 0.0
    for k in range(1, signal.size):
        peak = max(peak, abs(signal[k]))
        if signal[k] < -hysteresis * peak:
            armed = True
        if armed and signal[k - 1] < 0.0 <= signal[k]:
            frac = -signal[k - 1] / (signal[k] - signal[k - 1])
            crossings.append(time[k - 1] + frac * (time[k] - time[k - 1]))
            armed, peak = False, 0.0
    return np.array(crossings)


def response_metrics(time: np.ndarray, signal: np.ndarray, skip: float = 0.0,
                     hysteresis: float = 0.2) -> ResponseMetrics:
    """Measure an oscillating response (see the module docstring).

    Parameters
    ----------
    time : ndarray
        t [s].
    signal : ndarray
        y(t) [m].
    skip : float
        Ignore the part before ``skip`` [s].
    hysteresis : float
        Fraction of max|y| that must be passed below zero before the next
        upward crossing counts [-].
    """
    time, signal = np.asarray(time, float), np.asarray(signal, float)
    keep = time >= skip
    time, signal = time[keep], signal[keep]
    if signal.size < 3:
        return ResponseMetrics(math.nan, math.nan, 0, math.nan, math.nan, float(time[-1]) if time.size else math.nan)
    crossings = upward_crossings(time, signal, hysteresis)
    sigma = period = math.nan
    amplitudes, mids = [], []
    for t0, t1 in zip(crossings[:-1], crossings[1:]):
        cycle = (time >= t0) & (time <= t1)
        amplitudes.append(np.max(np.abs(signal[cycle])))
        mids.append(0.5 * (t0 + t1))
    if len(amplitudes) >= MIN_CYCLES:
        period = float(np.mean(np.diff(crossings)))
        sigma = float(np.polyfit(mids, np.log(amplitudes), 1)[0])
    last = time >= time[-1] - (period if math.isfinite(period) else 0.0)
    return ResponseMetrics(
        growth_rate=sigma, period=period, cycles=len(amplitudes),
        max_abs=float(np.max(np.abs(signal))), final_amplitude=float(np.max(np.abs(signal[last]))),
        end_time=float(time[-1]),
    )
