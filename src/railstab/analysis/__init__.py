"""Analyses on the models: critical speeds, bifurcation, studies and parameter sweeps.

- :mod:`~railstab.analysis.linear_study`: the linear study of the main job;
- :mod:`~railstab.analysis.bifurcation`, :mod:`~railstab.analysis.nonlinear_critical_speed`:
  the nonlinear critical speed by continuation and ramp-down;
- :mod:`~railstab.analysis.studies`: the paper's models WS01-WS04, Carter's reference,
  dt convergence; :mod:`~railstab.analysis.calibration`: the fit of WS04 to Carter;
- :mod:`~railstab.analysis.equivalence`, :mod:`~railstab.analysis.linearisation`: the
  effective Carter parameters of the 3D model's contact and its step-map linearisation;
- :mod:`~railstab.analysis.profile_study`: summaries and conicity studies of real profiles;
- :mod:`~railstab.analysis.sweep`: parameter studies over many designs;
- :mod:`~railstab.analysis.config_tables`: the config tables the analyses read.
"""

from railstab.lazy import homes_of, lazy_attributes

#: Public attributes by submodule, imported on first use (:mod:`railstab.lazy`).
_HOMES = homes_of({
    "studies": "PAPER_WS04_PENALTY WS_MODELS ConvergenceStudy WSRuns carter_reference "
               "convergence_study run_ws_models ws_model",
})
__getattr__, __dir__ = lazy_attributes(__name__, _HOMES)

__all__ = sorted(_HOMES)
