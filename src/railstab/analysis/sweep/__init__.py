"""Parameter studies: one analysis run over grids, lists or random samples of designs.

- :mod:`~railstab.analysis.sweep.designs`: the design space (grids, lists, CSV, samples);
- :mod:`~railstab.analysis.sweep.evaluators`: the analyses a sweep can run per design;
- :mod:`~railstab.analysis.sweep.nonlinear`, :mod:`~railstab.analysis.sweep.bifurcation`:
  the evaluators on the nonlinear models;
- :mod:`~railstab.analysis.sweep.runner`: :func:`run_sweep`, batch by batch, resumable;
- :mod:`~railstab.analysis.sweep.store`: the batches on disk (Parquet);
- :mod:`~railstab.analysis.sweep.cluster`: execution on a Dask cluster;
- :mod:`~railstab.analysis.sweep.sensitivity`: sensitivity indices of a finished sweep.
"""

from railstab.lazy import homes_of, lazy_attributes

#: Public attributes by submodule, imported on first use (:mod:`railstab.lazy`).
_HOMES = homes_of({
    "runner": "SCHEDULERS SweepPlan SweepResult SweepStats default_batch_size plan_sweep plot_roles run_sweep",
})
__getattr__, __dir__ = lazy_attributes(__name__, _HOMES)

__all__ = sorted(_HOMES)
