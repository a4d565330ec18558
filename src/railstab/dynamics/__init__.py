"""Nonlinear 3D rigid wheelset on rails with master-master contact (paper §4.2).

- :mod:`~railstab.dynamics.rotation`, :mod:`~railstab.dynamics.rigid_body`:
  rotation kernels and the symplectic 6-DOF rigid-body splitting;
- :mod:`~railstab.dynamics.params`: :class:`NonlinearParams` (the ``[nonlinear]``
  table: contact, speed, loads, wheel profile, time step, events);
- :mod:`~railstab.dynamics.track`: wheel profile (conical tread + flank) and rails;
- :mod:`~railstab.dynamics.contact_model`: the surfaces, laws and pair table of
  :mod:`railstab.contact` (four pairs for the conical model; any number through
  :func:`~railstab.dynamics.simulation.wheelset_on_rails`, e.g. real-profile pieces);
- :mod:`~railstab.dynamics.kernel`: the compiled explicit time loop (second order);
- :mod:`~railstab.dynamics.ode_reference`: the same model in rate form with
  ``solve_ivp``, the independent check of the time integration;
- :mod:`~railstab.dynamics.simulation`: assembly, static equilibrium,
  :func:`simulate` -> :class:`NonlinearResult`;
- :mod:`~railstab.dynamics.studies`: WS01-WS04, Carter's reference, dt convergence;
- :mod:`~railstab.dynamics.carter_nonlinear`: Carter's wheelset with flange and
  saturating creep (bifurcation studies);
- :mod:`~railstab.dynamics.equivalence`: the effective Carter parameters of the
  model's contact (lambda_e, k_g, delta0, dphi/dy), Carter with the 3D creepage
  kinematics, the decomposition of the critical speed, the 3D critical speed
  from time simulations;
- :mod:`~railstab.dynamics.linearisation`: the step-map Jacobian about pure
  rolling, its eigenvalues and critical speed.

Tangential laws (``[nonlinear] tangential_law``): the paper's Coulomb-penalty
law, or a creep law of :mod:`railstab.creep` (``creep_law``) on the creepages of
the wheel's contact point; suspension to a frame moving at V: the wheelset's
k_y, k_psi plus ``lateral_damping``, ``yaw_damping`` and a lateral bump stop.
"""

from railstab.lazy import homes_of, lazy_attributes

#: Public attributes by submodule, imported on first use (:mod:`railstab.lazy`).
_HOMES = homes_of({
    "metrics": "ResponseMetrics response_metrics",
    "params": "NONLINEAR_FIELDS NonlinearParams nonlinear_params_from_config",
    "simulation": "NonlinearResult StaticEquilibrium build_model simulate static_equilibrium",
    "studies": "PAPER_WS04_PENALTY WS_MODELS ConvergenceStudy WSRuns carter_reference "
               "convergence_study run_ws_models ws_model",
})
__getattr__, __dir__ = lazy_attributes(__name__, _HOMES)

__all__ = [
    "ConvergenceStudy", "NONLINEAR_FIELDS", "NonlinearParams", "NonlinearResult", "PAPER_WS04_PENALTY",
    "ResponseMetrics", "StaticEquilibrium", "WSRuns", "WS_MODELS", "build_model", "carter_reference",
    "convergence_study", "nonlinear_params_from_config", "response_metrics", "run_ws_models", "simulate",
    "static_equilibrium", "ws_model",
]
