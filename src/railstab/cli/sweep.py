"""``railstab sweep`` (parameter studies) and ``railstab sweep-plot`` (their figures)."""

from __future__ import annotations

import argparse
import math

from railstab.analysis.sweep.designs import DISTRIBUTIONS, SAMPLING_METHODS
from railstab.analysis.sweep.evaluators import available_analyses, get_evaluator
from railstab.cli.common import add_config_arguments, config_from_args, option_number, printed_json
from railstab.errors import RailstabInputError
from railstab.io import check_output_path

#: Upper limit of ``--samples`` and ``--batch-size``: the memory budget of the
#: design space (railstab.analysis.sweep.designs) is the finer limit.
_MAX_COUNT = 10**12

_PARAM_HELP = ("a varied parameter, repeatable: NAME=a:b:n (n points from a to b; a:b:n:log for "
               "geometric spacing; a:b:step=s for steps of s), NAME=v1,v2,..., or a distribution for random designs: "
               + ", ".join(f"{k}({','.join(v[0])})" for k, v in DISTRIBUTIONS.items())
               + ". NAME is a [wheelset] field or symbol (yaw_stiffness, k_psi) or table.field "
               "(nonlinear.speed)")


def register(subparsers) -> None:
    sweep = subparsers.add_parser(
        "sweep", help="parameter study: an analysis over grids, lists or random designs -> Parquet",
        description="Run an analysis for every design of a grid / list / CSV table / Monte Carlo or "
        "Latin hypercube sample, streaming results to a folder of Parquet parts. Rerunning the same "
        "command resumes an interrupted sweep.")
    add_config_arguments(sweep)
    sweep.add_argument("--param", dest="params", action="append", default=[], metavar="NAME=SPEC",
                       help=_PARAM_HELP)
    sweep.add_argument("--designs", metavar="FILE.csv", help="a CSV table of designs (header: parameter names)")
    sweep.add_argument("--samples", type=option_number("--samples", 1, _MAX_COUNT, integer=True),
                       help="number of random designs (with distribution parameters)")
    sweep.add_argument("--sampling", choices=SAMPLING_METHODS, default="monte-carlo",
                       help="random sampling: plain Monte Carlo or Latin hypercube (default monte-carlo)")
    sweep.add_argument("--seed", type=option_number("--seed", 0, 2**63 - 1, integer=True), default=0,
                       help="seed of the random designs (default 0)")
    sweep.add_argument("--analysis", default="critical-speed", metavar="NAME",
                       help=f"what to compute per design: {', '.join(available_analyses())}, or "
                       "package.module:function (default critical-speed, vectorised). On a config with a "
                       "[vehicle] table critical-speed runs critical-speed-vehicle (batched where every "
                       "field varied enters the equations linearly: stiffness, damping, mass, inertia, one "
                       "wheel-rail field), nonlinear and bifurcation run nonlinear-vehicle (a ramp-down of the "
                       "multibody model per design)")
    sweep.add_argument("--out", default="railstab-sweep.parquet",
                       help="output folder of part files (default ./railstab-sweep.parquet)")
    sweep.add_argument("--format", choices=("parquet", "csv"), default="parquet", help="part file format")
    sweep.add_argument("--scheduler", metavar="serial|local|tcp://HOST:PORT",
                       help="serial (this process), local (Dask cluster on this machine) or the address of "
                       "a running Dask scheduler, tcp:// or tls:// (default: serial for critical-speed, local "
                       "otherwise). A scheduler runs pickled code both ways: connect only to one you control")
    sweep.add_argument("--workers", type=option_number("--workers", 1, 1024, integer=True),
                       help="worker processes of a local cluster (default: one per core)")
    sweep.add_argument("--batch-size", type=option_number("--batch-size", 1, _MAX_COUNT, integer=True),
                       help="designs per batch / part file (default: by cost)")
    sweep.add_argument("--connect-timeout", default="10",
                       type=option_number("--connect-timeout", 0.0, 3600.0, "s", lower_open=True),
                       help="seconds the connection to a scheduler may take, handshake included (default 10)")
    tls = sweep.add_argument_group("TLS of a tls:// scheduler (default: Dask's distributed.comm.tls.* config)")
    tls.add_argument("--tls-ca-file", metavar="PEM", help="certificate authority of the scheduler's certificate")
    tls.add_argument("--tls-cert", metavar="PEM", help="this client's certificate")
    tls.add_argument("--tls-key", metavar="PEM", help="this client's private key")
    sweep.add_argument("--overwrite", action="store_true", help="replace the sweep found in --out")
    sweep.add_argument("--no-progress", dest="quiet", action="store_true", help=argparse.SUPPRESS)
    sweep.add_argument("--plots", metavar="DIR", help="write figures (stability map / histogram / sensitivities)")
    sweep.add_argument("--value", default=None, help="output column of the figures (default: the first output)")
    sweep.add_argument("--json", action="store_true", help="print the summary as JSON")
    sweep.set_defaults(func=run_sweep_command)

    plot = subparsers.add_parser("sweep-plot", help="figures of a finished sweep folder")
    plot.add_argument("results", metavar="RESULTS", help="the --out folder of a sweep")
    plot.add_argument("--out", default=None, help="figure folder (default RESULTS_plots)")
    plot.add_argument("--value", default=None, help="output column (default: the first output)")
    plot.set_defaults(func=run_sweep_plot)


def _security(args):
    """TLS credentials of a remote scheduler (None: serial, local, or Dask's configuration)."""
    if args.scheduler in (None, "serial", "local"):
        if args.tls_ca_file or args.tls_cert or args.tls_key:
            raise RailstabInputError("--tls-ca-file", args.tls_ca_file or args.tls_cert or args.tls_key,
                                     "TLS files with --scheduler tls://HOST:PORT only")
        return None
    from railstab.analysis.sweep.cluster import scheduler_security

    return scheduler_security(args.scheduler, args.tls_ca_file, args.tls_cert, args.tls_key)


def run_sweep_command(args) -> int:
    from railstab.analysis.sweep import run_sweep
    from railstab.report.sweep_plots import check_plot_folder

    config = config_from_args(args)
    check_output_path(args.out, "--out")  # the store keeps its own resume checks
    get_evaluator(args.analysis).check_output(args.value)
    if args.plots is not None:
        check_plot_folder(args.plots)
    progress = {"done": 0, "total": 0}

    def callback(batch, done, total):
        progress.update(done=done, total=total)

    try:
        result = run_sweep(
            config, args.params, designs_csv=args.designs, samples=args.samples,
            sampling=args.sampling, seed=args.seed, analysis=args.analysis, out=args.out, format=args.format,
            scheduler=args.scheduler, workers=args.workers, batch_size=args.batch_size, overwrite=args.overwrite,
            progress=not args.quiet, connect_timeout=args.connect_timeout,
            security=_security(args), callback=callback, load=False)
    except KeyboardInterrupt:
        if progress["total"]:
            print(f"railstab sweep: {progress['done']} of {progress['total']} batches are saved in {args.out}; "
                  "rerun the same command to resume", flush=True)
        raise
    summary = _summary(result, args.value, args.plots is not None)
    if args.plots and summary["value"] is not None:
        summary["figures"] = _plots(result.frame, result.plan.designs.definition(), args.plots, summary["value"])
    if not printed_json(args, summary):
        _print_summary(summary)
    return 0


def _load(out, parameters, value, with_parameters: bool):
    """(outputs, value column, DataFrame of what the summary and the figures need).

    The value is a numeric output (the first one by default); None when the sweep has none
    (every design failed, and the analysis did not declare its outputs).
    """
    from railstab.analysis.sweep.store import load_sweep, part_columns

    outputs = [c for c in part_columns(out) if c != "design" and c not in parameters]
    numeric = [c for c in part_columns(out, numeric=True) if c in outputs]
    if value is None:
        value = next(iter(numeric), None)
    elif value not in numeric:
        raise RailstabInputError("--value", value, f"a numeric output column: {', '.join(numeric) or 'none'}")
    status = ["status"] if "status" in outputs else []
    frame = load_sweep(out, columns=[*(parameters if with_parameters else []), *([value] if value else []), *status])
    return outputs, value, frame


def _summary(result, value, with_parameters: bool) -> dict:
    from railstab.analysis.sweep.sensitivity import output_summary, status_counts

    stats = result.stats
    outputs, value, result.frame = _load(result.out, result.plan.designs.names, value, with_parameters)
    frame = result.frame
    values = frame[value] if value is not None else [math.nan] * len(frame)
    return {"out": str(result.out), "analysis": result.plan.evaluator.name,
            "definition_sha256": result.plan.definition_sha256(), "parameters": result.plan.designs.names,
            "outputs": outputs, "value": value, "stats": stats.to_dict(), "summary": output_summary(values),
            "statuses": status_counts(frame["status"]) if "status" in frame else {}}


def _print_summary(summary: dict) -> None:
    stats, values = summary["stats"], summary["summary"]
    print(f"railstab sweep: {summary['analysis']} over {stats['designs']} designs "
          f"({', '.join(summary['parameters'])}) -> {summary['out']}")
    print(f"  batches  {stats['batches_computed']} computed, {stats['batches_resumed']} resumed, "
          f"of {stats['batches']} ({stats['scheduler']}, {stats['workers']} worker(s))")
    rate = stats["designs_per_second"]
    running = stats["wall_seconds"] - stats["setup_seconds"]
    print(f"  time     {stats['wall_seconds']:.3f} s: {stats['setup_seconds']:.3f} s set-up (imports, output folder"
          f"{', cluster' if stats['scheduler'] != 'serial' else ''}; once per run), {running:.3f} s for the designs"
          + (f", {rate:,.0f} designs/s" if math.isfinite(rate) else ""))
    if "mean" in values:
        print(f"  {summary['value']}: mean {values['mean']:.6g}, min {values['min']:.6g}, "
              f"p5 {values['p5']:.6g}, p50 {values['p50']:.6g}, p95 {values['p95']:.6g}, max {values['max']:.6g}")
    if values["without_value"]:
        print(f"  {values['without_value']} of {values['count']} designs have no "
              f"{summary['value'] or 'numeric output'} (NaN)")
    for status, count in summary["statuses"].items():
        if status != "completed":
            print(f"  {count} design(s): {status}")
    for path in summary.get("figures", []):
        print(f"  figure   {path}")


def _plots(frame, designs_definition, out_dir, value) -> list:
    from railstab.analysis.sweep import plot_roles
    from railstab.report.sweep_plots import write_sweep_plots

    grid, spread = plot_roles(designs_definition)
    return write_sweep_plots(frame, grid, spread, out_dir, value)


def run_sweep_plot(args) -> int:
    from railstab.analysis.sweep.store import read_manifest
    from railstab.report.sweep_plots import check_plot_folder

    out_dir = check_plot_folder(args.out or f"{str(args.results).rstrip('/')}_plots", "--out")
    manifest = read_manifest(args.results)
    _, value, frame = _load(args.results, manifest["parameters"], args.value, with_parameters=True)
    if value is None:
        raise RailstabInputError("RESULTS", args.results, "a sweep with a numeric output to plot (no design "
                                 "has one; see the status column)")
    for path in _plots(frame, manifest["definition"]["designs"], out_dir, value):
        print(path)
    return 0
