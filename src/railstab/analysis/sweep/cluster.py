"""Running the batches of a sweep on Dask (optional extra ``railstab[sweep]``).

``scheduler="local"`` starts an in-process :class:`distributed.LocalCluster` with
one single-threaded worker process per core; ``"tcp://HOST:PORT"`` (or
``"tls://HOST:PORT"``, with the certificates of :func:`scheduler_security`)
connects to a running scheduler (dask-jobqueue, Kubernetes, ``dask scheduler`` +
``dask worker``), which needs nothing more from railstab than being importable on
the workers.  Connecting to a scheduler trusts it and its workers completely:
Dask sends pickled functions and data both ways, and unpickling runs code, so
connect only to schedulers you control (TLS authenticates them; it does not make
an untrusted one safe).  Only a bounded window of batches is in flight at a time (a few per
worker thread), so the designs of a huge sweep are never all in memory and a
killed client loses at most that window.  Tasks lost with a killed worker are
rerun by the scheduler on the others (``retries`` more if they fail).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import functools
import logging
import os
import ssl
import warnings
from pathlib import Path

from railstab.errors import RailstabInputError

#: In-flight batches per worker thread.
WINDOW_PER_THREAD = 2

#: Resubmissions of a failed batch before the sweep stops.
RETRIES = 3


def import_distributed():
    """The ``distributed`` module, or a clear message saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise RailstabInputError(
            "--scheduler", "dask", "Dask installed for distributed sweeps: pip install 'railstab[sweep]' "
            "(or --scheduler serial to run in this process)") from None
    return distributed


#: The TLS options of the command line and the arguments of :class:`distributed.security.Security`.
TLS_OPTIONS = {"--tls-ca-file": "tls_ca_file", "--tls-cert": "tls_client_cert", "--tls-key": "tls_client_key"}


def scheduler_security(scheduler: str, tls_ca_file=None, tls_cert=None, tls_key=None):
    """The :class:`distributed.security.Security` of a connection to ``scheduler``.

    Parameters
    ----------
    scheduler : str
        The scheduler address (``tls://HOST:PORT`` needs TLS credentials).
    tls_ca_file, tls_cert, tls_key : path, optional
        PEM files: the certificate authority that signed the scheduler's certificate,
        and the client's own certificate and key (Dask's TLS authenticates both ends,
        so the CA file and a certificate are both needed).
        Without them, Dask's configuration ``distributed.comm.tls.ca-file`` /
        ``distributed.comm.tls.client.cert`` / ``.key`` applies (``~/.config/dask/*.yaml``
        or ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``...).

    Raises
    ------
    RailstabInputError
        A file that is not a readable PEM file, TLS files for a scheduler that is not
        ``tls://``, or a ``tls://`` scheduler without credentials.
    """
    import_distributed()
    from distributed.security import Security

    files = {option: value for option, value in zip(TLS_OPTIONS, (tls_ca_file, tls_cert, tls_key))
             if value is not None}
    tls = str(scheduler).startswith("tls://")
    if files and not tls:
        option, value = next(iter(files.items()))
        raise RailstabInputError(option, str(value), "TLS files for a tls://HOST:PORT scheduler only")
    for option, value in files.items():
        if not Path(value).is_file():
            raise RailstabInputError(option, str(value), "an existing PEM file")
    security = Security(**{TLS_OPTIONS[o]: str(v) for o, v in files.items()}, require_encryption=tls or None)
    try:
        context = security.get_connection_args("client").get("ssl_context")
    except (OSError, ssl.SSLError, ValueError) as exc:
        option = next(iter(files), "distributed.comm.tls")
        raise RailstabInputError(option, str(files.get(option, "Dask configuration")),
                                 f"PEM certificate and key files that load ({exc})") from None
    if tls and context is None:
        raise RailstabInputError("--scheduler", scheduler, "TLS credentials for a tls:// scheduler (Dask's TLS "
                                 "authenticates both ends): --tls-ca-file and --tls-cert (with --tls-key unless "
                                 "the key is in the certificate file), or Dask's distributed.comm.tls.* "
                                 "configuration")
    return security


@functools.cache
def _bounded_client():
    """A :class:`distributed.Client` whose whole start, handshake included, ends within its timeout.

    ``Client(timeout=...)`` bounds only the TCP connect: a scheduler that accepts the
    connection and never answers the handshake would keep it waiting far longer.
    """
    distributed = import_distributed()

    class BoundedClient(distributed.Client):
        def start(self, **kwargs):
            try:
                super().start(callback_timeout=kwargs.get("timeout"), **kwargs)
            except BaseException:
                # A client that never connected has nothing to close; marked closed, its
                # finaliser does not try (and print a traceback when that times out).
                with contextlib.suppress(Exception):
                    self.close(timeout=1)
                self.status = "closed"
                raise

    return BoundedClient


@contextlib.contextmanager
def dask_client(scheduler: str, workers: int | None = None, timeout: float = 10.0, security=None):
    """A connected :class:`distributed.Client` (and its local cluster, if any).

    The client's own log of a lost scheduler (a traceback) is silenced: the
    sweep reports it in one line.

    Parameters
    ----------
    scheduler : str
        ``"local"`` or a scheduler address.
    workers : int, optional
        Worker processes of a local cluster.
    timeout : float
        Seconds the connection may take, the handshake included [s].
    security : distributed.security.Security, optional
        TLS credentials (:func:`scheduler_security`; default: Dask's configuration).

    Raises
    ------
    RailstabInputError
        The scheduler cannot be reached within ``timeout`` [s].
    """
    distributed = import_distributed()
    with contextlib.ExitStack() as stack:
        address = scheduler
        if scheduler == "local":
            with warnings.catch_warnings():  # the scheduler's HTTP routes warn if :8787 is taken
                warnings.filterwarnings("ignore", message="Port .* is already in use")
                address = distributed.LocalCluster(
                    n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                    dashboard_address=None, silence_logs=logging.ERROR)
            stack.callback(address.close, timeout=timeout)
        # A lost scheduler is reported by one RailstabInputError line; Dask's own client-side
        # loggers would print tracebacks for it (distributed.batched logs one at INFO).
        for name in ("distributed.client", "distributed.batched", "distributed.comm"):
            stack.enter_context(_quiet_logs(name))
        if security is None and scheduler != "local":
            security = scheduler_security(scheduler)
        try:
            client = _bounded_client()(address, timeout=timeout, set_as_default=False, security=security)
        except (OSError, TimeoutError, ValueError) as exc:
            raise RailstabInputError("--scheduler", scheduler, f"a reachable Dask scheduler address "
                                     f"(tcp://HOST:PORT); could not connect within {timeout:g} s "
                                     f"({exc.__class__.__name__})") from None
        stack.callback(client.close, timeout=timeout)
        yield client


@contextlib.contextmanager
def _quiet_logs(name: str):
    """Only CRITICAL messages of the logger ``name`` while in the block."""
    logger = logging.getLogger(name)
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        logger.setLevel(level)


def worker_threads(client) -> int:
    """Total worker threads of the cluster now (at least 1)."""
    return max(1, sum(client.nthreads().values()))


def run_on_dask(client, function, tasks, on_result, key_prefix: str):
    """Run ``function(*args)`` for each ``(batch, args)`` of ``tasks``; stream results.

    ``on_result(batch, result)`` is called on the client as each batch finishes,
    in completion order.  At most ``WINDOW_PER_THREAD`` batches per worker thread
    are in flight.

    Raises
    ------
    RailstabInputError
        The scheduler became unreachable (the parts written so far are kept).
    """
    distributed = import_distributed()
    tasks = iter(tasks)
    batches = {}

    def submit_next():
        item = next(tasks, None)
        if item is None:
            return None
        batch, args = item
        future = client.submit(function, *args, key=f"{key_prefix}-{batch:06d}", pure=False,
                               retries=RETRIES)
        batches[future.key] = batch
        return future

    window = WINDOW_PER_THREAD * worker_threads(client)
    first = [f for f in (submit_next() for _ in range(window)) if f is not None]
    pending = distributed.as_completed(first, loop=client.loop)
    try:
        for future in pending:
            result = future.result()
            on_result(batches.pop(future.key), result)
            future.release()
            while pending.count() < WINDOW_PER_THREAD * worker_threads(client):
                future = submit_next()
                if future is None:
                    break
                pending.add(future)
    except (OSError, distributed.comm.CommClosedError, concurrent.futures.CancelledError) as exc:
        raise RailstabInputError("--scheduler", str(client.scheduler.address), "a scheduler that stays "
                                 f"reachable; lost it ({exc.__class__.__name__}). The finished batches are "
                                 "saved: rerun the same command to resume") from None
    except distributed.KilledWorker as exc:
        raise RailstabInputError("--scheduler", str(client.scheduler.address), f"workers that survive a batch; "
                                 f"{exc.args[0] if exc.args else 'a batch'} killed {RETRIES + 1} or more "
                                 "(out of memory?). The finished batches are saved: rerun to resume") from None
    finally:
        for future in list(pending.futures):
            future.cancel()
