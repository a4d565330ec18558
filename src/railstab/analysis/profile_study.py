"""Profile studies for the CLI and JSON outputs: summaries of the contact geometry, and the
equivalent conicity with Carter's critical speed at each amplitude."""

from __future__ import annotations

import math

import numpy as np

from railstab.errors import RailstabInputError
from railstab.profiles.conicity import ConicityCurve, conicity_curve, linear_parameters
from railstab.profiles.geometry import ContactGeometry, contact_geometry, flange_contact_lateral

MM = 1e-3


def _centred_row(geometry: ContactGeometry, i: int) -> dict:
    left, right = geometry.left, geometry.right
    return {
        "wheel_lateral_left_m": float(left["wheel_lateral"][i]),
        "rail_lateral_left_m": float(left["rail_lateral"][i]),
        "rolling_radius_left_m": float(left["rolling_radius"][i]),
        "contact_angle_left_rad": float(left["contact_angle"][i]),
        "half_contact_spacing_m": float(0.5 * (left["y"][i] - right["y"][i])),
        "height_m": float(geometry.height[i]),
        "secondary_gap_left_m": float(left["secondary_gap"][i]),
    }


def track_summary(track) -> dict:
    """Settings and the centred contact of ``track``."""
    geometry = contact_geometry(track, [0.0])
    return {"track": track.describe(), "centred": _centred_row(geometry, 0)}


def geometry_summary(geometry: ContactGeometry, sample_step: float = 1.0 * MM) -> dict:
    """Values at every ``sample_step`` of y, contact jumps, flange contact onset."""
    rows = []
    y = geometry.lateral
    for target in np.arange(0.0, y.max() + 1e-12, sample_step):
        for value in ((target,) if target == 0 else (-target, target)):
            i = int(np.argmin(np.abs(y - value)))
            rows.append({"lateral": float(y[i]), "delta_r": float(geometry.delta_r[i]),
                         "roll": float(geometry.roll[i]), "height": float(geometry.height[i]),
                         "contact_angle_left": float(geometry.left["contact_angle"][i]),
                         "contact_angle_right": float(geometry.right["contact_angle"][i]),
                         "wheel_lateral_left": float(geometry.left["wheel_lateral"][i]),
                         "wheel_lateral_right": float(geometry.right["wheel_lateral"][i])})
    rows.sort(key=lambda r: r["lateral"])
    two_point = geometry.two_point()
    return {"track": geometry.track.describe(), "yaw": geometry.yaw, "samples": rows,
            "jumps": geometry.jumps(), "flange_contact_lateral": flange_contact_lateral(geometry),
            "two_point_lateral": {side: geometry.lateral[mask].tolist() for side, mask in two_point.items()},
            "no_solution": int(np.count_nonzero(~np.isfinite(geometry.roll)))}


def critical_speed_curve(wheelset, curve: ConicityCurve, method: str = "closed-form") -> dict:
    """Carter critical speed of ``wheelset`` with the conicity of each amplitude.

    Parameters
    ----------
    wheelset : railstab.params.WheelsetParams
        The wheelset; its ``conicity`` is replaced by gamma_e(A).
    curve : ConicityCurve
    method : str
        Method of :func:`railstab.linear.critical_speed`.

    Returns
    -------
    dict
        ``amplitude`` [m], ``conicity`` [-], ``speed`` [m/s], ``frequency`` [Hz]
        (NaN where gamma_e is not finite or the wheelset has no critical speed).
    """
    from railstab.linear import critical_speed  # scipy's eigen solvers: only when asked for

    speed = np.full(curve.amplitude.shape, np.nan)
    frequency = np.full(curve.amplitude.shape, np.nan)
    for i, gamma in enumerate(curve.conicity):
        if not (np.isfinite(gamma) and gamma > 0):
            continue
        try:
            result = critical_speed(wheelset.replace(conicity=float(gamma)), method=method)
        except (RailstabInputError, np.linalg.LinAlgError):
            continue  # no critical speed for this conicity (or the eigen solve failed): NaN
        speed[i], frequency[i] = result.speed, result.frequency
    return {"amplitude": curve.amplitude, "conicity": curve.conicity, "speed": speed, "frequency": frequency}


def conicity_study(geometry: ContactGeometry, amplitudes, methods, wheelset=None) -> dict:
    """Equivalent conicity curves (and Carter critical speeds) from a geometry table."""
    centred = contact_geometry(geometry.track, [0.0])
    half_spacing = 0.5 * float(centred.left["y"][0] - centred.right["y"][0])
    radius = geometry.track.nominal_radius
    curves = [conicity_curve(geometry.lateral, geometry.delta_r, amplitudes, radius, half_spacing, method)
              for method in methods]
    columns = {"amplitude_m": np.asarray(amplitudes)}
    for curve in curves:
        columns[f"conicity_{curve.method}"] = curve.conicity
        columns[f"wavelength_{curve.method}_m"] = curve.wavelength
    marks = [a for a in np.arange(1, 9) * MM if a <= max(amplitudes) + 1e-12]
    summary = {"track": geometry.track.describe(), "rolling_radius": radius,
               "half_contact_spacing": half_spacing,
               "conicity_at": {c.method: {f"{a / MM:g} mm": _finite(c.at(a)) for a in marks} for c in curves}}
    if max(amplitudes) >= 3 * MM - 1e-12:
        summary["linear_parameters_at_3_mm"] = linear_parameters(geometry, 3 * MM, curves[0].method)
    study = {"curves": curves, "columns": columns, "summary": summary}
    if wheelset is not None:
        speeds = critical_speed_curve(wheelset, curves[0])
        study["speeds"] = speeds
        columns[f"critical_speed_{curves[0].method}_m_per_s"] = speeds["speed"]
        columns[f"hunting_frequency_{curves[0].method}_hz"] = speeds["frequency"]
        summary["critical_speed_at"] = {f"{a / MM:g} mm": _finite(float(np.interp(a, speeds["amplitude"],
                                                                                 speeds["speed"])))
                                        for a in marks}
    return study


def _finite(value: float):
    return float(value) if math.isfinite(value) else None
