"""The nonlinear critical speed as a sweep analysis: one bifurcation diagram per design.

``--analysis bifurcation`` runs
:func:`railstab.analysis.nonlinear_critical_speed.bifurcation_diagram` (Hopf
point of the rest state, then the branch of hunting cycles by shooting and
pseudo-arclength continuation) for the flanged wheelset
(:class:`railstab.dynamics.carter_nonlinear.FlangedWheelset`) of each design,
built from the ``[wheelset]`` and ``[bifurcation]`` tables with the design's
values put in (``--param bifurcation.flange_clearance=...``).  Only the
continuation runs (the ramp-down is that module's independent check).
"""

from __future__ import annotations

from railstab.analysis.nonlinear_critical_speed import BifurcationSettings, bifurcation_diagram, bifurcation_inputs
from railstab.analysis.sweep.designs import design_config

#: Wall time per orbit of the continuation [s] (measured: 74 orbits in 2.5 s on
#: the 2-core development machine, Table 1 wheelset).
SECONDS_PER_ORBIT = 0.035


def _model_and_settings(config_dict: dict, design: dict):
    return bifurcation_inputs(design_config(config_dict, design))


def evaluate(config_dict: dict, design: dict) -> dict:
    """Nonlinear and linear (Hopf) critical speeds [m/s], Hopf frequency [Hz], branch facts."""
    model, settings = _model_and_settings(config_dict, design)
    result = bifurcation_diagram(model, settings, methods=("continuation",))
    return {"nonlinear_critical_speed_m_s": result.nonlinear_critical_speed,
            "hopf_speed_m_s": result.hopf.parameter,
            "hopf_frequency_hz": result.to_dict()["hopf_frequency_hz"],
            "folds": float(len(result.folds)), "orbits": float(len(result.branch.orbits)),
            "hopf_type": result.hopf_type, "status": f"continuation: {result.branch.status}"}


def check(config_dict: dict, design: dict) -> None:
    """Raise :class:`~railstab.errors.RailstabInputError` if the design's tables are invalid."""
    _model_and_settings(config_dict, design)


def seconds_per_design(config_dict: dict) -> float:
    """Cost estimate [s]: the largest number of orbits x :data:`SECONDS_PER_ORBIT`."""
    table = config_dict.get("bifurcation", {})
    return SECONDS_PER_ORBIT * float(table.get("max_orbits", BifurcationSettings().max_orbits))
