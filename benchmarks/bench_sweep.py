"""Benchmark of parameter sweeps; prints one JSON line.

Figures:

- ``kernel_designs_per_s``: :func:`railstab.linear.critical_speed_batch` alone on
  10^6 designs (yaw stiffness x conicity grid), best of 3;
- ``end_to_end_designs_per_s``: :func:`run_sweep` of the same 10^6 designs,
  including design generation and writing partitioned Parquet, best of 2;
- ``per_design_loop_designs_per_s``: the baseline measured in the same run, the
  closed form called design by design (``critical_speed``) in a Python loop;
  ``end_to_end_speedup_vs_loop`` is the ratio (target: >= 10^6 designs/s end to end);
- ``nonlinear_like``: a sweep whose per-design work is ~1 s of real computation
  (a 3 s nonlinear WS02 simulation, ``--analysis nonlinear``; without
  :mod:`railstab.dynamics`, an eigenvalue scan of 20000 speeds + Brent) on a local
  Dask cluster of 1 and of 2 worker processes, each worker having run one design
  first (numba kernels compiled or loaded from the cache: a per-process cost,
  not a per-design one): ``speedup_1_to_2`` (target >= 1.8)
  from the run times (cluster start excluded), and the ``overhead_fraction``
  1 - (time evaluating) / (run time x workers) of the 2-worker run (target < 0.1);
- ``plain_processes_speedup_1_to_2``: the baseline, the same designs in 1 and 2
  plain processes (``multiprocessing``, no Dask): what the machine gives; the
  Dask figure is to be read against it;
- ``load_average``: the machine's 1-minute load before and after (the 2 cores are
  shared with other jobs: the speed-up cannot exceed the cores left free).

Usage: ``python benchmarks/bench_sweep.py [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import tempfile
import time

import numpy as np

from railstab.analysis.sweep import run_sweep
from railstab.linear import critical_speed, critical_speed_batch
from railstab.params import WheelsetParams, load_config

GRID = ["yaw_stiffness=0.5e6:5e6:1000", "conicity=0.05:0.4:1000"]


def best_of(repeats: int, function) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def linear_figures(quick: bool) -> dict:
    side = 300 if quick else 1000
    k, c = np.meshgrid(np.linspace(0.5e6, 5e6, side), np.linspace(0.05, 0.4, side), indexing="ij")
    designs = {"yaw_stiffness": k.ravel(), "conicity": c.ravel()}
    kernel = best_of(3, lambda: critical_speed_batch(designs))
    params = [f"yaw_stiffness=0.5e6:5e6:{side}", f"conicity=0.05:0.4:{side}"]
    with tempfile.TemporaryDirectory() as folder:
        run_sweep(params=params[:1] + ["conicity=0.1"])  # warm-up (imports)
        end_to_end = best_of(2, lambda: run_sweep(params=params, out=os.path.join(folder, "r.parquet"),
                                                  overwrite=True, load=False))
    base = WheelsetParams()
    loop_designs = 2000
    loop = best_of(1, lambda: [critical_speed(base.replace(yaw_stiffness=float(k.flat[i]),
                                                           conicity=float(c.flat[i])))
                               for i in range(loop_designs)])
    size = side * side
    return {"designs": size, "kernel_designs_per_s": size / kernel, "end_to_end_designs_per_s": size / end_to_end,
            "per_design_loop_designs_per_s": loop_designs / loop,
            "end_to_end_speedup_vs_loop": (size / end_to_end) / (loop_designs / loop),
            "target_end_to_end_designs_per_s": 1e6}


def _nonlinear_job(quick: bool):
    """(analysis, config, params, one design as a callable): the nonlinear wheelset if present."""
    designs = 6 if quick else 12
    try:
        from railstab.analysis.sweep.nonlinear import evaluate
    except ImportError:
        points = 4000 if quick else 20000
        config = load_config().with_overrides([f"analysis.scan_points={points}", "analysis.speed_max=300"])
        return ("critical-speed-brent", config, [f"yaw_stiffness=1e6:4e6:{designs}"],
                lambda: critical_speed(config.wheelset, method="brent", speed_max=300.0, points=points))
    duration = 0.5 if quick else 3.0  # ~0.3-0.8 s of wall time per simulated second (WS02, dt = 1e-4 s)
    config = load_config("ws02").with_overrides([f"nonlinear.duration={duration}"])
    # conicities around WS02's: every run goes the full duration (equal work per design)
    return ("nonlinear", config, [f"conicity=0.10:0.14:{designs}"],
            lambda: evaluate(config.to_dict(), {"conicity": 0.12}))


def _timed_on_cluster(workers: int, analysis, config, params, one_design):
    """run_sweep on a fresh local cluster whose workers have run one design (compiled kernels)."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            client.run(one_design)
            return run_sweep(config, params, analysis=analysis, scheduler=cluster.scheduler_address)


def _one_design(quick: bool) -> None:
    _nonlinear_job(quick)[3]()


def _plain_seconds(processes: int, quick: bool, designs: int) -> float:
    """Wall time of ``designs`` designs in ``processes`` plain processes (no Dask).

    Each process of the :class:`multiprocessing.Pool` runs one design first.
    """
    with multiprocessing.get_context("spawn").Pool(processes, _one_design, (quick,)) as pool:
        pool.map(time.sleep, [2.0] * processes, chunksize=1)  # every process up and warm
        start = time.perf_counter()
        pool.map(_one_design, [quick] * designs, chunksize=1)
        return time.perf_counter() - start


def nonlinear_like_figures(quick: bool, rounds: int = 2) -> dict:
    """Dask 1 vs 2 workers and plain 1 vs 2 processes, interleaved, best of ``rounds``."""
    analysis, config, params, one_design = _nonlinear_job(quick)
    one_design()  # compile / load the compiled kernels in this process
    one = best_of(1, one_design)
    dask_runs, plain = {1: [], 2: []}, {1: [], 2: []}
    for _ in range(rounds):
        for workers in (1, 2):
            result = _timed_on_cluster(workers, analysis, config, params, one_design)
            dask_runs[workers].append(result.stats)
            plain[workers].append(_plain_seconds(workers, quick, result.plan.designs.size))
    best = {w: min(runs, key=lambda r: r.run_seconds) for w, runs in dask_runs.items()}
    return {"analysis": analysis, "seconds_per_design": one, "designs": result.plan.designs.size,
            "batch_size": result.plan.batch_size, "rounds": rounds,
            "run_seconds_1_worker": [r.run_seconds for r in dask_runs[1]],
            "run_seconds_2_workers": [r.run_seconds for r in dask_runs[2]],
            "speedup_1_to_2": best[1].run_seconds / best[2].run_seconds,
            "plain_seconds_1_process": plain[1], "plain_seconds_2_processes": plain[2],
            "plain_processes_speedup_1_to_2": min(plain[1]) / min(plain[2]),
            "overhead_fraction_1_worker": best[1].overhead_fraction,
            "overhead_fraction": best[2].overhead_fraction, "target_speedup": 1.8, "target_overhead": 0.1}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes (a smoke test)")
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    out = {"benchmark": "sweep", "cpu_count": os.cpu_count(), "quick": args.quick}
    out["linear"] = linear_figures(args.quick)
    out["nonlinear_like"] = nonlinear_like_figures(args.quick)
    out["load_average"] = {"before": load_before, "after": os.getloadavg()[0]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
