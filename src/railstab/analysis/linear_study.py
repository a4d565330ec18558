"""The linear study behind ``railstab analyze``: critical speed, loci, responses.

:func:`run_linear_study` computes everything from a :class:`~railstab.params.Config`
and returns a :class:`LinearStudy`; :func:`write_linear_study` writes its
``results.json``, CSV tables and figures.  No physics here beyond calling
:mod:`railstab.linear`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from railstab.errors import RailstabInputError
from railstab.linear import (
    critical_speed,
    eigen_analysis,
    envelope_fit,
    linear_response,
    steady_curving,
)
from railstab.linear.stability import NoCriticalSpeed, wheelset_state_matrix

#: A response is called "critical" (neither stable nor unstable to the eye or to the envelope fit)
#: when its hunting amplitude changes by at most this fraction over the response:
#: |max Re λ| · t_end <= NEUTRAL_AMPLITUDE_CHANGE.
NEUTRAL_AMPLITUDE_CHANGE = 0.01


def response_classification(eigen, duration: float) -> str:
    """'stable', 'critical' or 'unstable' of a time response of ``duration`` [s] at the speed of
    ``eigen`` (an :class:`~railstab.linear.stability.EigenResult`).

    Critical when |max Re λ| · duration <= :data:`NEUTRAL_AMPLITUDE_CHANGE` (e.g. 74.26 m/s, 1.2e-4 1/s
    above the critical speed 74.2595 m/s: the amplitude changes by 0.06 % in 5 s); otherwise the
    classification of the eigenvalues (:func:`railstab.linear.classify`).
    """
    if abs(eigen.max_real_part) * duration <= NEUTRAL_AMPLITUDE_CHANGE:
        return "critical"
    return eigen.classification


@dataclass(frozen=True)
class EigenLoci:
    """Eigenvalues of A(V) over a speed grid."""

    speeds: np.ndarray  # [m/s]
    eigenvalues: np.ndarray  # (len(speeds), 4) [1/s], sorted by real part, descending

    @property
    def max_real_part(self) -> np.ndarray:
        return self.eigenvalues.real.max(axis=1)

    @property
    def hunting_damping_ratio(self) -> np.ndarray:
        """Damping ratio -Re/|lambda| of the least-damped oscillatory eigenvalue (NaN if none)."""
        lam = np.where(self.eigenvalues.imag > 0, self.eigenvalues, np.nan)
        best = np.nanargmax(np.where(np.isnan(lam.real), -np.inf, lam.real), axis=1)
        chosen = lam[np.arange(lam.shape[0]), best]
        with np.errstate(invalid="ignore"):
            return -chosen.real / np.abs(chosen)

    def columns(self) -> dict:
        out = {"speed_m_s": self.speeds, "max_real_part_1_s": self.max_real_part,
               "hunting_damping_ratio": self.hunting_damping_ratio}
        for k in range(self.eigenvalues.shape[1]):
            out[f"lambda{k + 1}_re_1_s"] = self.eigenvalues[:, k].real
            out[f"lambda{k + 1}_im_rad_s"] = self.eigenvalues[:, k].imag
        return out


def eigen_loci(wheelset, speeds, model: str = "full") -> EigenLoci:
    """Eigenvalues of A(V) at each speed (one batched eigenvalue call)."""
    speeds = np.asarray(speeds, dtype=float)
    stack = np.array([wheelset_state_matrix(wheelset, v, model) for v in speeds])
    eigenvalues = np.linalg.eigvals(stack)
    order = np.argsort(-eigenvalues.real, axis=1, kind="stable")
    return EigenLoci(speeds, np.take_along_axis(eigenvalues, order, axis=1))


@dataclass(frozen=True)
class LinearStudy:
    """Everything ``railstab analyze`` computes with the linear model."""

    config: object
    critical: dict  # method -> CriticalSpeedResult, or None when there is no critical speed
    no_critical_speed: str  # why there is none ("" when there is one)
    loci: EigenLoci
    responses: list  # LinearResponse per response speed
    envelopes: list  # EnvelopeFit or None per response
    eigen: list  # EigenResult per response speed
    classifications: list  # response_classification per response speed
    steady: object = None  # SteadyCurving when the track is curved
    notes: list = field(default_factory=list)

    @property
    def critical_speed(self) -> float:
        result = self.critical.get("closed-form") if self.critical else None
        return result.speed if result else math.nan

    def summary(self) -> dict:
        """The numbers of ``results.json`` (SI units, km/h where named)."""
        out = {"config_source": self.config.source, "config_sha256": self.config.sha256()}
        if self.critical:
            best = self.critical["closed-form"].to_dict()
            del best["eigenvalue_evaluations"]  # the cost of each method is in eigenvalue_problems_by_method
            out["critical_speed"] = best
            out["critical_speed_by_method"] = {m: r.speed for m, r in self.critical.items()}
            out["eigenvalue_problems_by_method"] = {m: r.evaluations for m, r in self.critical.items()}
        else:
            out["critical_speed"] = None
            out["no_critical_speed"] = self.no_critical_speed
        out["responses"] = []
        for response, envelope, eig, classification in zip(self.responses, self.envelopes, self.eigen,
                                                           self.classifications):
            hunting = eig.hunting_mode
            out["responses"].append({
                "speed_m_s": response.speed,
                "classification": classification,
                "max_real_part_1_s": eig.max_real_part,
                "hunting_eigenvalue": hunting.eigenvalue if hunting else None,
                "hunting_frequency_hz": hunting.frequency_hz if hunting else None,
                "measured_growth_rate_1_s": envelope.growth_rate if envelope else None,
                "measured_period_s": envelope.period if envelope else None,
                "final_lateral_m": float(response.lateral[-1]),
                "max_abs_lateral_m": float(np.max(np.abs(response.lateral))),
            })
        if self.steady is not None:
            out["steady_curving"] = {
                "lateral_offset_m": self.steady.lateral_offset,
                "yaw_angle_rad": self.steady.yaw_angle,
                "pure_rolling_offset_m": self.steady.pure_rolling_offset,
            }
        out["notes"] = list(self.notes)
        return out


def run_linear_study(config, methods=("closed-form", "brent", "sweep")) -> LinearStudy:
    """Critical speed (each method), eigen loci and the time responses of a config."""
    wheelset, settings = config.wheelset, config.analysis
    critical, reason, notes = {}, "", []
    for method in methods:
        try:
            critical[method] = critical_speed(
                wheelset, method=method, speed_min=settings.speed_min, speed_max=settings.speed_max,
                points=max(settings.scan_points, 50), increment=settings.sweep_step)
        except NoCriticalSpeed as exc:
            if method == "closed-form":  # over all speeds: there is none
                critical, reason = {}, exc.reason
                break
            notes.append(f"{method}: {exc.reason} (widen analysis.speed_min/speed_max)")
    speeds = np.linspace(settings.speed_min, settings.speed_max, settings.scan_points)
    responses, envelopes, eigen = [], [], []
    for speed in settings.response_speeds:
        response = linear_response(wheelset, speed, x0=[settings.initial_lateral_offset, 0, 0, 0],
                                   duration=settings.duration, step=settings.output_step)
        responses.append(response)
        eigen.append(eigen_analysis(wheelset, speed))
        try:
            envelopes.append(envelope_fit(response.time, response.lateral, skip=0.1 * settings.duration))
        except RailstabInputError:
            envelopes.append(None)
    classifications = [response_classification(eig, settings.duration) for eig in eigen]
    if "critical" in classifications:
        notes.append(f"A response is called critical when |max Re λ| · t_end ≤ {NEUTRAL_AMPLITUDE_CHANGE:g}: "
                     f"its amplitude changes by at most {NEUTRAL_AMPLITUDE_CHANGE:.0%} over the "
                     f"{settings.duration:g} s shown.")
    steady = None
    if wheelset.track_curvature != 0 or wheelset.cant != 0:
        steady = steady_curving(wheelset, settings.response_speeds[0])
    notes.append("V = 0 is singular for Carter's model (creep damping ~ 1/V); scans start at "
                 f"{settings.speed_min:g} m/s and the paper's sweep at {settings.sweep_step:g} m/s.")
    return LinearStudy(config=config, critical=critical, no_critical_speed=reason,
                       loci=eigen_loci(wheelset, speeds), responses=responses,
                       envelopes=envelopes, eigen=eigen, classifications=classifications, steady=steady,
                       notes=notes)
