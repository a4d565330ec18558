"""The nonlinear wheelset as a sweep analysis: one time simulation per design.

``--analysis nonlinear`` runs :func:`railstab.dynamics.simulation.simulate` (the
wheelset on rails with master-master contact, paper §4.2) for each design, from
the ``[wheelset]`` and ``[nonlinear]`` tables of the config with the design's
values put in (``--param nonlinear.speed=20:120:11``, ``--param conicity=...``),
and keeps scalar measures of the lateral response y(t)
(:func:`railstab.dynamics.metrics.response_metrics`) and how the run ended.

References
----------
[1] P. R. R. de Campos, D. N. Higa, A. Gay Neto, "Lateral stability of railway
    vehicles and new contact formulations", §4.2.
"""

from __future__ import annotations

from railstab.analysis.sweep.designs import design_config
from railstab.dynamics.params import NonlinearParams, nonlinear_params_from_config
from railstab.dynamics.simulation import simulate

#: Wall time per integration step of the compiled loop on one core [s]
#: (measured: 10^4 steps of WS02 in 0.44 s on the 2-core development machine).
SECONDS_PER_STEP = 5e-5


def evaluate(config_dict: dict, design: dict) -> dict:
    """Simulate one design; growth rate [1/s], period [s], amplitudes [m], end state.

    A run that ends early (flange contact, derailment, loss of contact, solver
    failure) keeps the measures of the part simulated and says so in ``status``.
    """
    config = design_config(config_dict, design)
    result = simulate(config.wheelset, nonlinear_params_from_config(config))
    metrics = result.metrics()
    return {"growth_rate_1_s": metrics.growth_rate, "period_s": metrics.period, "cycles": float(metrics.cycles),
            "max_abs_lateral_m": metrics.max_abs, "final_amplitude_m": metrics.final_amplitude,
            "end_time_s": result.end_time, "status": result.status.value}


def check(config_dict: dict, design: dict) -> None:
    """Raise :class:`~railstab.errors.RailstabInputError` if the design's tables are invalid."""
    nonlinear_params_from_config(design_config(config_dict, design))


def seconds_per_design(config_dict: dict) -> float:
    """Cost estimate [s]: the number of time steps x :data:`SECONDS_PER_STEP`."""
    table = config_dict.get("nonlinear", {})
    defaults = NonlinearParams()
    duration = float(table.get("duration", defaults.duration))
    step = float(table.get("time_step", defaults.time_step))
    return SECONDS_PER_STEP * duration / step
