"""Benchmark: the linear critical speed of the bogie vehicle, one design and batches of designs.

Prints one JSON document.  The model is the ``dtu-car`` preset (car body, two bogie
frames, four wheelsets: 17 coordinates, 34 states).  Figures, each with its baseline
measured in the same run (ratios; these machines are noisy):

- one design by the fastest exact method (a 40-point scan in one stacked eigenvalue
  call and Newton on the crossing eigenvalue), against the paper's procedure: an
  eigenvalue sweep in 0.01 m/s steps (target: <= 10 ms per design);
- a batch of designs varying three values (the front yaw dampers, a primary lateral
  stiffness, the conicity; uniform within +-``--spread``) by the batched Hopf Newton
  (:mod:`railstab.linear.vehicle_batch`: exact, each design checked), against the
  one-design method looped (target: >= 1e4 designs/s);
- the same batch and one within +-``--narrow`` with the stability certificate forced on
  and off (``certificate=True`` / ``False``, interleaved, best of ``--repeat``): how many
  designs it proves and what it saves;
- what bounds both: one eigen solution of a 34 x 34 state matrix (eigenvalues only,
  batched), of which the scan needs one per point and the batch's check one per design,
  against the certificate's own cost per design (its products and its compiled disc test);
- the batches' CPU time as well (they run on one thread: their wall time on an idle core);
- the stages of both batches (``certificate="auto"``), wall time per design in each: the
  base's critical speed and the predicted starts, the Hopf Newton, the eigenpairs just
  below, the certificates (with the cells' bases), the eigenvalue check, the rest;
- ``railstab sweep`` on the same three fields (``--sweep-designs`` Latin-hypercube designs
  within +-``--spread``, serial, Parquet): its rate after set-up (the batch, each design's
  unstable mode named, the field checks, the part files), against the same analysis
  design by design (each design's own model, scan + Newton and eigen analysis: the
  sweep's path for fields the batch cannot take) on 40 of them.

``--compare-src OTHER/src [--rounds 2]`` runs the whole benchmark with this checkout's
``src`` and another one's, alternately, and prints both reports and the ratios.

Run: python benchmarks/bench_vehicle_linear.py [--designs 2000] [--spread 0.1] [--repeat 3] [--sweep-designs 20000]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import time

import numpy as np
from timing import best_of, compare_from_argv

from railstab.linear import critical_speed
from railstab.linear.vehicle import VehicleModel
from railstab.linear.vehicle_batch import (
    VehicleBatch,
    critical_speed_batch_vehicle,
    design_state_matrices,
)
from railstab.params import load_config

PARAMETERS = ["yaw damper front.damping[0]", "primary lateral 1.stiffness[1]", "wheel_rail.conicity"]


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=2000)
    parser.add_argument("--spread", type=float, default=0.1)
    parser.add_argument("--narrow", type=float, default=0.03)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--sweep-designs", type=int, default=20000)
    args = parser.parse_args(argv)
    model = VehicleModel(load_config("dtu-car").vehicle)
    critical_speed(model, method="newton", points=40)  # imports, first calls
    one, result = best_of(lambda: critical_speed(model, method="newton", points=40), args.repeat)
    sweep, swept = best_of(lambda: critical_speed(model, method="sweep", increment=0.01, speed_max=150.0), 1)
    batch = VehicleBatch(model, PARAMETERS)
    rng = np.random.default_rng(0)
    values = batch.base_values * rng.uniform(1 - args.spread, 1 + args.spread, (args.designs, len(PARAMETERS)))
    batched, (speeds, _, counts) = best_of(lambda: critical_speed_batch_vehicle(batch, values), args.repeat)
    # the process's CPU time as well: the batch runs on one thread, so this is its wall time on an idle core
    batched_cpu = _best_cpu(lambda: critical_speed_batch_vehicle(batch, values), args.repeat)
    narrow_cpu = None
    looped_count = min(50, args.designs)
    looped, looped_speeds = best_of(lambda: [critical_speed(batch.design_model(v), method="newton", points=40).speed
                                             for v in values[:looped_count]], 1)
    agreement = float(np.max(np.abs(np.asarray(looped_speeds) - speeds[:looped_count])))
    stack = design_state_matrices(batch.designs(values), np.where(np.isfinite(speeds), speeds, result.speed))
    eigen_solve, _ = best_of(lambda: np.linalg.eigvals(stack), args.repeat)
    forced = {}
    narrow = batch.base_values * rng.uniform(1 - args.narrow, 1 + args.narrow, (args.designs, len(PARAMETERS)))
    for name, batch_values in (("wide", values), ("narrow", narrow)):
        times = {True: np.inf, False: np.inf}
        for _ in range(args.repeat):  # interleaved: this machine's speed drifts between runs
            for flag in (True, False):
                wall, out = best_of(lambda v=batch_values, f=flag: critical_speed_batch_vehicle(batch, v, certificate=f),
                                    1)
                times[flag] = min(times[flag], wall)
                if flag:
                    certified_counts = out[2]["certified"] + out[2].get("bases", 0)
        forced[name] = (times[True], times[False], certified_counts)
        if name == "narrow":
            narrow_cpu = _best_cpu(lambda v=batch_values: critical_speed_batch_vehicle(batch, v), args.repeat)
    certificate_cost = _certificate_cost(batch, values, result.speed, args.repeat)
    stages = {name: _stages(batch, batch_values, args.repeat) for name, batch_values in (("wide", values),
                                                                                       ("narrow", narrow))}
    sweep_rate, alone_rate, sweep_batches = _sweep_rates(batch, args.spread, args.sweep_designs)
    report = {
        "machine": f"{platform.machine()} {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
        "states": model.matrices.size,
        "critical_speed_m_s": result.speed,
        "one_design_newton_s": one,
        "one_design_eigen_evaluations": result.evaluations,
        "target_one_design_s": 0.010,
        "sweep_0_01_m_s_s": sweep,
        "sweep_eigen_evaluations": swept.evaluations,
        "ratio_sweep_to_newton": sweep / one,
        "newton_within_the_sweeps_last_step": bool(swept.speed - 0.01 < result.speed <= swept.speed),
        "batch_designs": args.designs,
        "batch_spread": args.spread,
        "batch_s": batched,
        "batch_designs_per_s": args.designs / batched,
        "batch_cpu_s": batched_cpu,
        "batch_designs_per_cpu_s": args.designs / batched_cpu,
        "narrow_batch_designs_per_cpu_s": args.designs / narrow_cpu,
        "target_batch_designs_per_s": 1e4,
        "batch_certified": counts["certified"],
        "batch_certified_bases": counts.get("bases", 0),
        "batch_solved_by_batched_newton": counts["newton"],
        "batch_solved_one_by_one": counts["one_by_one"],
        "looped_designs_per_s": looped_count / looped,
        "ratio_batch_to_looped_rate": (args.designs / batched) / (looped_count / looped),
        "batch_max_difference_to_looped_m_s": agreement,
        "eigvals_one_state_matrix_s": eigen_solve / args.designs,
        "scan_points": 40,
        "batch_bound_one_eigen_solution_per_design_per_s": args.designs / eigen_solve,
        "certificate_per_design_s": certificate_cost,
        "certificate_to_eigvals_cost": certificate_cost / (eigen_solve / args.designs),
        "narrow_spread": args.narrow,
        "sweep_designs": args.sweep_designs,
        "sweep_batches": sweep_batches,
        "sweep_designs_per_s": sweep_rate,
        "sweep_design_by_design_per_s": alone_rate,
        "ratio_sweep_to_design_by_design_rate": sweep_rate / alone_rate,
        "ratio_sweep_to_batch_rate": sweep_rate / (args.designs / batched),
    }
    for name, (on, off, certified) in forced.items():
        report[f"{name}_certified"] = certified
        report[f"{name}_certificate_on_designs_per_s"] = args.designs / on
        report[f"{name}_certificate_off_designs_per_s"] = args.designs / off
        report[f"{name}_ratio_on_to_off_rate"] = off / on
    for name, stage in stages.items():
        for key, value in stage.items():
            report[f"{name}_stage_{key}_per_design_us"] = 1e6 * value / args.designs
    print(json.dumps(report))
    return report


def _certificate_cost(batch: VehicleBatch, values: np.ndarray, speed: float, repeat: int) -> float:
    """Wall time [s] per design of the certificate alone (B = Z A X and the disc test), its
    eigenpairs given: what replaces the eigen solution of the check."""
    from railstab.linear.stability_certificate import StabilityCertificate

    proof = StabilityCertificate(batch.layout_basis(), batch.model.state_matrix(speed), 2)
    d = batch.designs(values)
    count, n = len(values), d.mass.shape[1]
    rng = np.random.default_rng(1)
    shapes = rng.standard_normal((count, 2, n)) + 1j * rng.standard_normal((count, 2, n))
    eigen = (np.full((count, 2), -1e-6 + 30.6j), shapes, 1e-9 * shapes)
    speeds = np.full(count, speed)
    wall, _ = best_of(lambda: proof.certify(d, values - batch.base_values[None, :], speeds, *eigen), repeat)
    return wall / count


def _sweep_rates(batch: VehicleBatch, spread: float, designs: int) -> tuple:
    """Designs per second of ``railstab sweep`` over the batch's fields (after its set-up), of the
    same analysis design by design (40 designs), and the sweep's batches."""
    import tempfile

    from railstab.analysis.sweep import run_sweep
    from railstab.analysis.sweep.evaluators import VEHICLE_OUTPUTS, critical_speed_vehicle, evaluate_rows

    config = load_config("dtu-car")
    params = [f"vehicle.{name}=uniform({float(value) * (1 - spread)!r},{float(value) * (1 + spread)!r})"
              for name, value in zip(PARAMETERS, batch.base_values)]
    with tempfile.TemporaryDirectory() as folder:
        run_sweep(config, params, samples=200, sampling="lhs", out=Path(folder) / "warm.parquet")
        result = run_sweep(config, params, samples=designs, sampling="lhs", seed=1, out=Path(folder) / "s.parquet")
    frame = result.to_pandas().iloc[:40]
    columns = {f"vehicle.{name}": frame[f"vehicle.{name}"].to_numpy() for name in PARAMETERS}
    alone, _ = best_of(lambda: evaluate_rows(critical_speed_vehicle, config.to_dict(), columns,
                                             outputs=VEHICLE_OUTPUTS), 1)
    return result.stats.designs_per_second, len(frame) / alone, result.stats.batches


def _best_cpu(function, repeat: int) -> float:
    """The shortest CPU time [s] of this process over ``repeat`` calls of ``function``."""
    best = np.inf
    for _ in range(max(1, repeat)):
        start = time.process_time()
        function()
        best = min(best, time.process_time() - start)
    return best


def _stages(batch: VehicleBatch, values: np.ndarray, repeat: int) -> dict:
    """Wall time [s] of each stage of one ``certificate="auto"`` batch (the fastest of ``repeat`` runs),
    measured by wrapping the batch module's functions for the run."""
    from railstab.linear import stability, stability_certificate
    from railstab.linear import vehicle_batch as vb

    wrapped = [(stability, "critical_speed", "start"), (vb, "projected_designs", "start"),
               (vb, "projected_hopf_newton", "start"), (vb, "hopf_newton_shapes", "hopf_newton"),
               (vb, "eigen_newton", "eigenpairs_below"), (vb, "_rightmost_below", "eigen_check"),
               (stability_certificate.StabilityCertificate, "certify", "certificate"),
               (stability_certificate.StabilityCertificate, "__init__", "certificate")]
    best, totals = {}, {}

    def timed(function, stage):
        def call(*a, **k):
            start = time.perf_counter()
            try:
                return function(*a, **k)
            finally:
                totals[stage] += time.perf_counter() - start
        return call

    originals = [(owner, name, getattr(owner, name)) for owner, name, _ in wrapped if hasattr(owner, name)]
    try:
        for owner, name, stage in wrapped:
            if hasattr(owner, name):
                setattr(owner, name, timed(getattr(owner, name), stage))
        for _ in range(repeat):
            totals.clear()
            totals.update({stage: 0.0 for _, _, stage in wrapped})
            start = time.perf_counter()
            critical_speed_batch_vehicle(batch, values)
            totals["total"] = time.perf_counter() - start
            totals["rest"] = totals["total"] - sum(v for k, v in totals.items() if k != "total")
            if totals["total"] < best.get("total", np.inf):
                best = dict(totals)
    finally:
        for owner, name, function in originals:
            setattr(owner, name, function)
    return best


if __name__ == "__main__":
    if not compare_from_argv(__file__, sys.argv[1:]):
        main()
