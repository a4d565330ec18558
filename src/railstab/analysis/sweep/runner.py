"""Parameter studies: an analysis run over grids, lists or random samples of designs.

:func:`run_sweep` evaluates one analysis (:mod:`~railstab.analysis.sweep.evaluators`)
for every design of a :class:`~railstab.analysis.sweep.designs.DesignSpace`, batch by
batch.  Batch ``b`` holds designs ``b * batch_size ... (b + 1) * batch_size - 1``;
its results are written as soon as it finishes (:mod:`~railstab.analysis.sweep.store`),
so a sweep interrupted in any way resumes where it stopped and its result is the
same, row for row, as an uninterrupted single-process run.

Execution (``scheduler``):

``"serial"``
    batches one after the other in this process (the default for vectorised
    analyses: the linear critical speed of 10^6 designs takes well under a second
    and needs no Dask);
``"local"``
    an in-process Dask cluster, one worker process per core (the default for
    per-design analyses);
``"tcp://HOST:PORT"``
    an existing Dask cluster.

The batch size is a function of the sweep's definition only (the analysis'
cost estimate aims at about :data:`TARGET_BATCH_SECONDS` of work per batch),
never of the machine, so a sweep resumed on another cluster is batched the same.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from railstab.analysis.sweep.designs import DesignSpace, GridAxis, design_space
from railstab.analysis.sweep.evaluators import (
    VEHICLE_ANALYSES,
    Evaluator,
    for_designs,
    get_evaluator,
    run_batch,
    warm_up,
)
from railstab.analysis.sweep.store import (
    FORMATS,
    MANIFEST,
    check_output,
    load_sweep,
    prepare_output,
    read_manifest,
    table_of,
    write_part,
    write_summary,
)
from railstab.errors import RailstabInputError
from railstab.io import to_jsonable
from railstab.params import Config, load_config
from railstab.progress import progress_bar

#: Work per batch [s] the default batch size aims at for per-design analyses:
#: large against Dask's ~ms scheduling cost per task, small enough to balance
#: the load and to lose little on an interruption.
TARGET_BATCH_SECONDS = 2.0

#: Designs per batch of vectorised analyses (one part file of a few MB).
VECTORISED_BATCH = 2**18

#: A per-design sweep is cut into at least this many batches (load balance).
MIN_BATCHES = 32

SCHEDULERS = ("serial", "local", "tcp://HOST:PORT", "tls://HOST:PORT")


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep computes and how it is cut into batches."""

    config: Config
    designs: DesignSpace
    evaluator: Evaluator
    batch_size: int

    @property
    def batches(self) -> int:
        return math.ceil(self.designs.size / self.batch_size)

    def definition(self) -> dict:
        """Everything that determines the results (hashed into the manifest)."""
        return to_jsonable({"config": self.config.to_dict(), "designs": self.designs.definition(),
                            "analysis": self.evaluator.name})

    def definition_sha256(self) -> str:
        text = json.dumps(self.definition(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    def batch_range(self, batch: int) -> tuple[int, int]:
        start = batch * self.batch_size
        return start, min(start + self.batch_size, self.designs.size)

    def manifest(self, fmt: str) -> dict:
        return {"railstab_sweep": 1, "definition_sha256": self.definition_sha256(),
                "designs": self.designs.size, "batch_size": self.batch_size, "batches": self.batches,
                "format": fmt, "parameters": self.designs.names, "analysis": self.evaluator.name,
                "definition": self.definition()}


def default_batch_size(evaluator: Evaluator, config_dict: dict, size: int) -> int:
    """Designs per batch: ~TARGET_BATCH_SECONDS of work, at least MIN_BATCHES batches."""
    per_design = max(float(evaluator.seconds_per_design(config_dict)), 1e-9)
    by_cost = max(1, round(TARGET_BATCH_SECONDS / per_design))
    if evaluator.vectorised:  # one process: batches only for the part files and the progress
        return max(1, min(VECTORISED_BATCH, by_cost, size))
    return max(1, min(by_cost, math.ceil(size / MIN_BATCHES)))


def plan_sweep(config=None, params=(), designs_csv=None, samples=None, sampling="monte-carlo", seed=0,
               analysis="critical-speed", batch_size=None) -> SweepPlan:
    """Validate a sweep's inputs into a :class:`SweepPlan` (no computation)."""
    config = config if isinstance(config, Config) else load_config(config)
    designs = design_space(params, designs_csv, samples, sampling, seed)
    if config.vehicle is not None and analysis in VEHICLE_ANALYSES:
        # Carter's closed form, the wheelset's simulation and its continuation are a wheelset's;
        # on a vehicle the same questions have their own analyses
        analysis = VEHICLE_ANALYSES[analysis]
    evaluator = for_designs(get_evaluator(analysis), config, designs.names)
    if evaluator.wheelset_only:
        others = [n for n in designs.names if "." in n]
        if others:
            raise RailstabInputError("--param", others[0], f"a [wheelset] field: the {evaluator.name} "
                                     "analysis depends on no other table")
    config_dict = config.to_dict()
    _check_designs(evaluator, config_dict, designs)
    if batch_size is None:
        batch_size = default_batch_size(evaluator, config_dict, designs.size)
    elif isinstance(batch_size, bool) or int(batch_size) != batch_size or batch_size < 1:
        raise RailstabInputError("--batch-size", batch_size, "an integer >= 1")
    return SweepPlan(config, designs, evaluator, int(batch_size))


def _check_designs(evaluator: Evaluator, config_dict: dict, designs: DesignSpace) -> None:
    """Fail before the sweep on what the analysis will refuse.

    The first design, and each value of every grid axis of another table than
    ``[wheelset]`` (those values are not checked by the field table), go through
    the analysis' ``check``.  Wheelset values are checked by the design space.
    """
    if evaluator.check is None:
        return
    first = {k: float(v[0]) for k, v in designs.rows(0, 1).items()}
    evaluator.check(config_dict, first)
    for axis in designs.factors:
        if isinstance(axis, GridAxis) and "." in axis.name:
            for value in axis.values[1:]:
                evaluator.check(config_dict, {**first, axis.name: float(value)})


@dataclass
class SweepStats:
    """How a sweep ran.

    ``wall_seconds`` is the whole sweep; ``setup_seconds`` the part of it that does not
    grow with the number of designs: the one-off start-up of this process (the analysis'
    and pyarrow's imports, ~0.5 s the first time), preparing ``out`` and, on Dask,
    starting or reaching the cluster.  ``designs_per_second`` is the rate without it, which a larger sweep
    approaches.
    """

    designs: int = 0
    batches: int = 0
    batches_computed: int = 0
    batches_resumed: int = 0
    wall_seconds: float = 0.0
    setup_seconds: float = 0.0
    run_seconds: float = 0.0
    compute_seconds: float = 0.0
    workers: int = 1
    scheduler: str = "serial"

    @property
    def designs_per_second(self) -> float:
        """Designs computed (not resumed) per second of the sweep after its set-up."""
        seconds = self.wall_seconds - self.setup_seconds
        computed = self.designs * self.batches_computed / self.batches if self.batches else 0
        return computed / seconds if seconds > 0 and computed else math.nan

    @property
    def overhead_fraction(self) -> float:
        """1 - (time spent evaluating) / (wall time x workers): scheduling, I/O, idling.

        The wall time is ``run_seconds``, from when the cluster is up to the last
        result (starting and closing a local cluster are left out: they do not
        grow with the sweep).
        """
        capacity = self.run_seconds * self.workers
        return 1.0 - self.compute_seconds / capacity if capacity > 0 else math.nan

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        out["designs_per_second"] = self.designs_per_second
        out["overhead_fraction"] = self.overhead_fraction
        return out


@dataclass
class SweepResult:
    """The outcome of :func:`run_sweep`.

    ``frame`` holds the results (a pandas DataFrame with ``design``, the varied
    parameters and the outputs, ordered by design) when they were kept in memory
    or read back from ``out``.
    """

    plan: SweepPlan
    stats: SweepStats
    out: Path | None = None
    frame: object = None
    files: list = field(default_factory=list)

    def to_pandas(self):
        if self.frame is None and self.out is not None:
            self.frame = load_sweep(self.out)
        return self.frame


def _tasks(plan: SweepPlan, todo: list, inflight: dict):
    """(batch, arguments of run_batch) for each batch; its designs are kept in ``inflight``."""
    config_dict = plan.config.to_dict()
    for batch in todo:
        inflight[batch] = plan.designs.rows(*plan.batch_range(batch))
        yield batch, (plan.evaluator, config_dict, inflight[batch])


def run_sweep(config=None, params=(), *, designs_csv=None, samples=None, sampling="monte-carlo", seed=0,
              analysis="critical-speed", out=None, format="parquet", scheduler=None, workers=None,
              batch_size=None, overwrite=False, progress=False, connect_timeout=10.0, security=None,
              callback=None, load=True) -> SweepResult:
    """Run a parameter study.

    Parameters
    ----------
    config : Config, path or preset name, optional
        The fixed parameters (default: the paper's Table 1 wheelset).
    params : list of "name=spec" or dict {name: spec}
        Varied parameters (:mod:`railstab.analysis.sweep.designs`): ``"yaw_stiffness=0.5e6:5e6:50"``,
        ``"conicity=0.1,0.2"``, ``"conicity=truncnorm(0.15,0.02,0.05,0.3)"``, or arrays.
    designs_csv : path, optional
        A CSV table of designs (crossed with ``params``).
    samples, sampling, seed
        Size, method ("monte-carlo" or "lhs") and seed of the random designs.
    analysis : str
        A registered analysis (``"critical-speed"``, ``"critical-speed-brent"``,
        ``"nonlinear"``, ``"bifurcation"``, ``"critical-speed-vehicle"``, ``"nonlinear-vehicle"``) or
        ``"package.module:function"``.  On a config with a ``[vehicle]`` table ``"critical-speed"``
        runs ``"critical-speed-vehicle"`` and ``"nonlinear"`` / ``"bifurcation"`` run
        ``"nonlinear-vehicle"`` (:data:`~railstab.analysis.sweep.evaluators.VEHICLE_ANALYSES`).
    out : path, optional
        Output folder (partitioned Parquet, or CSV parts with ``format="csv"``);
        an existing folder of the same sweep is resumed.  Without it the results
        are kept in memory only.
    scheduler : {"serial", "local"} or "tcp://HOST:PORT", "tls://HOST:PORT", optional
        Default: serial for vectorised analyses, local Dask cluster otherwise.  A
        scheduler runs pickled code: connect only to one you control.
    workers : int, optional
        Worker processes of a local cluster (default: one per core).
    batch_size : int, optional
        Designs per batch (default: :func:`default_batch_size`).
    overwrite : bool
        Replace another sweep found in ``out``.
    progress : bool
        A tqdm progress bar with ETA on stderr.
    connect_timeout : float
        Seconds the connection to a scheduler may take, the handshake included [s].
    security : distributed.security.Security, optional
        TLS credentials of a ``tls://`` scheduler
        (:func:`railstab.analysis.sweep.cluster.scheduler_security`; default: Dask's
        configuration ``distributed.comm.tls.*``).
    callback : callable, optional
        ``callback(batch, done, total)`` after each batch is written.
    load : bool
        Read the results back into ``SweepResult.frame`` at the end.

    Returns
    -------
    SweepResult
    """
    plan = plan_sweep(config, params, designs_csv, samples, sampling, seed, analysis, batch_size)
    if batch_size is None and out is not None:
        plan = _batching_of_existing(plan, out)
    if format not in FORMATS:
        raise RailstabInputError("--format", format, f"one of {', '.join(FORMATS)}")
    scheduler = _check_scheduler(scheduler or ("serial" if plan.evaluator.vectorised else "local"))
    manifest = plan.manifest(format)
    done = check_output(out, manifest, overwrite) if out is not None else set()
    todo = [b for b in range(plan.batches) if b not in done]
    stats = SweepStats(designs=plan.designs.size, batches=plan.batches, batches_resumed=len(done),
                       scheduler=scheduler)
    began = time.perf_counter()
    if todo:
        _warm_up(plan)
    # Connect first: a scheduler that cannot be reached leaves --out as it was.
    with _executor(plan, scheduler if todo else "serial", workers, connect_timeout, security, stats) as execute:
        if out is not None:
            prepare_output(out, manifest, overwrite)
        collector = _Collector(plan, stats, out, format, _progress_bar(plan, done, progress), callback)
        stats.setup_seconds = time.perf_counter() - began
        try:
            if todo:
                execute(_tasks(plan, todo, collector.inflight), collector.on_result)
        finally:
            collector.bar.close()
    stats.wall_seconds = time.perf_counter() - began
    result = SweepResult(plan=plan, stats=stats, out=Path(out) if out is not None else None)
    if out is not None:
        write_summary(out, {"definition_sha256": plan.definition_sha256(), "stats": stats.to_dict()})
        result.frame = load_sweep(out) if load else None
    else:
        result.frame = _frame(collector.memory)
    return result


def _warm_up(plan: SweepPlan) -> None:
    """Do once, in this process, what the first batch would do for the first time: import a
    vectorised analysis' kernels (one design) and pyarrow's conversions, so that this one-off
    cost is counted as set-up, not as the rate of the sweep."""
    first = plan.designs.rows(0, 1)
    outputs = plan.evaluator.batch(plan.config.to_dict(), first) if plan.evaluator.vectorised else {}
    table_of(np.arange(1), {**first, **outputs})


def _check_scheduler(scheduler: str) -> str:
    if scheduler in ("serial", "local") or str(scheduler).startswith(("tcp://", "tls://", "inproc://")):
        return scheduler
    raise RailstabInputError("--scheduler", scheduler, f"one of {', '.join(SCHEDULERS)}")


class _Collector:
    """Receives finished batches on the client: part file (or memory), stats, progress."""

    def __init__(self, plan: SweepPlan, stats: SweepStats, out, fmt: str, bar, callback):
        self.plan, self.stats, self.out, self.fmt, self.bar, self.callback = plan, stats, out, fmt, bar, callback
        self.inflight = {}  # batch -> its designs, from submission to result
        self.memory = {}  # batch -> table, without an output folder

    def on_result(self, batch: int, result) -> None:
        outputs, seconds = result
        start, stop = self.plan.batch_range(batch)
        table = table_of(np.arange(start, stop), {**self.inflight.pop(batch), **outputs})
        if self.out is not None:
            write_part(self.out, batch, self.fmt, table)
        else:
            self.memory[batch] = table
        self.stats.batches_computed += 1
        self.stats.compute_seconds += seconds
        self.bar.update(stop - start)
        if self.callback is not None:
            done = self.stats.batches_computed + self.stats.batches_resumed
            self.callback(batch, done, self.plan.batches)


def _batching_of_existing(plan: SweepPlan, out) -> SweepPlan:
    """The plan with the batch size of the same sweep found in ``out`` (if any).

    A resumed sweep keeps its batches even if the default batch size has changed
    since (another railstab version, another cost estimate).
    """
    manifest = Path(out) / MANIFEST
    if not manifest.exists():
        return plan
    old = read_manifest(out)
    if old.get("definition_sha256") != plan.definition_sha256() or not isinstance(old.get("batch_size"), int):
        return plan
    return dataclasses.replace(plan, batch_size=old["batch_size"])


@contextlib.contextmanager
def _executor(plan, scheduler, workers, connect_timeout, security, stats):
    """``execute(tasks, on_result)``: run the ``(batch, args)`` of ``tasks`` with ``scheduler``
    and call ``on_result`` on each; a Dask scheduler is connected on entering the block."""
    if scheduler == "serial":
        def execute(tasks, on_result):
            began = time.perf_counter()
            for batch, args in tasks:
                on_result(batch, run_batch(*args))
            stats.run_seconds = time.perf_counter() - began

        yield execute
        return
    from railstab.analysis.sweep.cluster import dask_client, run_on_dask, worker_threads

    with dask_client(scheduler, workers, connect_timeout, security) as client:
        client.run(warm_up, plan.evaluator)  # import the analysis' modules on every worker

        def execute(tasks, on_result):
            began = time.perf_counter()
            stats.workers = worker_threads(client)
            run_on_dask(client, run_batch, tasks, on_result,
                        key_prefix=f"railstab-sweep-{plan.definition_sha256()[:16]}")
            stats.run_seconds = time.perf_counter() - began

        yield execute


def _frame(tables: dict):
    import pyarrow as pa

    ordered = [tables[b] for b in sorted(tables)]
    return pa.concat_tables(ordered, promote_options="permissive").to_pandas() if ordered else None


def _progress_bar(plan: SweepPlan, done: set, enabled: bool):
    """A bar on a terminal, whole lines elsewhere (:mod:`railstab.progress`); a silent one if disabled."""
    initial = int(sum(np.subtract(*plan.batch_range(b)[::-1]) for b in done))
    return progress_bar(plan.designs.size, f"sweep {plan.evaluator.name}", "design", enabled, initial,
                        dynamic_ncols=True)


def plot_roles(designs_definition: dict) -> tuple[list, list]:
    """(grid axes with >= 2 values, inputs spread by random sampling or a table).

    ``designs_definition`` is :meth:`DesignSpace.definition` (also in the manifest).
    """
    grid, spread = [], []
    for factor in designs_definition["factors"]:
        if factor["kind"] == "grid" and factor["size"] > 1:
            grid.append(factor["name"])
        elif factor["kind"] == "random":
            spread += [d["name"] for d in factor["distributions"]]
        elif factor["kind"] == "table":
            spread += list(factor["names"])
    return grid, spread
