"""Settings of the linear analysis (``railstab analyze``): speeds and responses."""

from __future__ import annotations

from dataclasses import dataclass

from railstab.errors import RailstabInputError
from railstab.params.base import ParameterSet
from railstab.params.fields import FieldSpec
from railstab.params.limits import MAX_OUTPUT_SAMPLES, check_time_steps

#: Most time responses of one analysis (each is a time simulation).
MAX_RESPONSE_SPEEDS = 100

ANALYSIS_FIELDS: dict[str, FieldSpec] = {
    spec.name: spec
    for spec in [
        FieldSpec("speed_min", "m/s", "V_min", "lowest speed of the eigenvalue scan", lower=1e-3, upper=1e3),
        FieldSpec("speed_max", "m/s", "V_max", "highest speed of the eigenvalue scan", lower=1e-3, upper=1e3),
        FieldSpec("scan_points", "-", "n_V", "number of speeds in the eigenvalue scan", lower=3, upper=1e6),
        FieldSpec("sweep_step", "m/s", "inc", "speed increment of the paper's sweep", lower=1e-3, upper=10.0),
        FieldSpec("initial_lateral_offset", "m", "y0", "initial lateral displacement of the responses",
                  lower=-0.1, upper=0.1),
        FieldSpec("duration", "s", "t_end", "duration of the time responses", lower=0.0, lower_open=True,
                  upper=1e4),
        FieldSpec("output_step", "s", "dt_out", "time step of the written responses", lower=1e-6,
                  upper=1e4),
    ]
}


@dataclass(frozen=True)
class AnalysisSettings(ParameterSet, table="analysis", fields=ANALYSIS_FIELDS,
                       other_fields=("response_speeds",)):
    """What ``railstab analyze`` computes.

    Attributes
    ----------
    speed_min, speed_max : float
        Eigenvalue scan range [m/s]; V = 0 is singular (creep damping ~ 1/V).
    scan_points : int
        Number of scan speeds [-].
    sweep_step : float
        Increment of the paper's critical-speed sweep [m/s].
    response_speeds : tuple of float
        Speeds of the time responses [m/s]; the paper's Figures 5-7 use 30,
        74.26 and 75 m/s.
    initial_lateral_offset : float
        y0 of the responses [m] (the paper: 0.01 m).
    duration : float
        Duration of the responses [s].
    output_step : float
        Sampling interval of the written responses [s].
    """

    speed_min: float = 1.0
    speed_max: float = 150.0
    scan_points: int = 300
    sweep_step: float = 0.01
    response_speeds: tuple = (30.0, 74.26, 75.0)
    initial_lateral_offset: float = 0.01
    duration: float = 5.0
    output_step: float = 0.001

    def __post_init__(self):
        self.check_fields()
        if self.speed_max <= self.speed_min:
            raise RailstabInputError("analysis.speed_max", self.speed_max, f"a speed > speed_min = {self.speed_min:g} m/s")
        speeds = self.response_speeds
        if isinstance(speeds, (int, float)):
            speeds = (speeds,)
        if not isinstance(speeds, (list, tuple)) or not 0 < len(speeds) <= MAX_RESPONSE_SPEEDS:
            shown = f"<a list of {len(speeds)} values>" if isinstance(speeds, (list, tuple)) and speeds else speeds
            raise RailstabInputError("analysis.response_speeds", shown,
                                     f"a list of 1 to {MAX_RESPONSE_SPEEDS} speeds > 0 [m/s]")
        speed_spec = FieldSpec("response_speeds", "m/s", "V", "", lower=0.0, lower_open=True, upper=1e3)
        object.__setattr__(self, "response_speeds", tuple(speed_spec.check(v, "analysis.") for v in speeds))
        if self.output_step > self.duration:
            raise RailstabInputError("analysis.output_step", self.output_step, f"a step <= duration = {self.duration:g} s")
        check_time_steps("analysis.output_step", self.output_step, self.duration, self.output_step,
                         what="output samples", limit=MAX_OUTPUT_SAMPLES)
