"""Sweeps on a real Dask cluster: a scheduler and two workers on 127.0.0.1.

The scheduler and the workers are separate processes (``python -m
distributed.cli.dask_scheduler`` / ``dask_worker --nworkers 1 --nthreads 1``) on
free ports, torn down by the fixture's finaliser; every wait has a timeout.
"""

import os
import signal
import socket
import subprocess
import sys
import time

import distributed
import numpy as np
import pandas as pd
import pytest

from railstab.analysis.sweep import run_sweep
from railstab.analysis.sweep.store import load_sweep
from railstab.params import load_config

pytestmark = pytest.mark.slow


STARTUP_TIMEOUT = 60.0  # [s] the machine is shared: Python start-up can be slow
# Should this test process die without its finalisers, the scheduler exits after this
# idle time and the workers 30 s after losing it (--death-timeout).
IDLE_TIMEOUT = "300s"
# 24 designs of ~15 ms (300 scan points) ... and ~50 ms (1000 scan points).
GRID = ["yaw_stiffness=1e6:4e6:6", "conicity=0.08:0.3:4"]
SLOW_GRID = ["yaw_stiffness=1e6:4e6:8", "conicity=0.08:0.3:6"]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.1)
    raise TimeoutError(f"timed out after {timeout:g} s waiting for {what}")


class Cluster:
    """A scheduler process and worker processes (no nanny: killing the pid kills the worker)."""

    def __init__(self, tmp_path):
        self.tmp_path = tmp_path
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.processes = []
        self.scheduler = self._spawn("scheduler", [
            "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(self.port),
            "--no-dashboard", "--idle-timeout", IDLE_TIMEOUT])
        _wait_for(self._listening, STARTUP_TIMEOUT, "the scheduler")
        self.workers = [self.start_worker(f"w{i}") for i in range(2)]
        self.wait_for_workers(2)

    def _spawn(self, name, args):
        log = open(self.tmp_path / f"{name}.log", "w")
        process = subprocess.Popen([sys.executable, *args], stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL)
        self.processes.append(process)
        return process

    def _listening(self) -> bool:
        with socket.socket() as sock:
            return sock.connect_ex(("127.0.0.1", self.port)) == 0

    def start_worker(self, name):
        return self._spawn(name, [
            "-m", "distributed.cli.dask_worker", self.address, "--nworkers", "1", "--nthreads", "1",
            "--no-nanny", "--no-dashboard", "--name", name, "--death-timeout", "30",
            "--local-directory", str(self.tmp_path / name)])

    def wait_for_workers(self, count):
        with distributed.Client(self.address, timeout=STARTUP_TIMEOUT) as client:
            client.wait_for_workers(count, timeout=STARTUP_TIMEOUT)

    def close(self):
        """Kill the workers (nothing to save), then stop the scheduler."""
        for process in self.processes[1:]:
            if process.poll() is None:
                process.kill()
        self.scheduler.terminate()
        for process in self.processes:
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=5)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    cluster = Cluster(tmp_path_factory.mktemp("dask"))
    try:
        yield cluster
    finally:
        cluster.close()


def _config(scan_points):
    return load_config().with_overrides([f"analysis.scan_points={scan_points}", "analysis.speed_max=300"])


def test_distributed_results_equal_the_serial_run(cluster, tmp_path):
    config = _config(300)
    serial = run_sweep(config, GRID, analysis="critical-speed-brent", scheduler="serial").frame
    remote = run_sweep(config, GRID, analysis="critical-speed-brent", scheduler=cluster.address,
                       out=tmp_path / "remote")
    assert remote.stats.workers == 2 and remote.stats.batches_computed == 24
    pd.testing.assert_frame_equal(remote.frame, serial)
    # the vectorised closed form on the cluster too, several designs per batch
    params = ["yaw_stiffness=0.5e6:5e6:100", "conicity=0.05:0.4:100"]
    vectorised = run_sweep(params=params, scheduler=cluster.address, batch_size=1500).frame
    pd.testing.assert_frame_equal(vectorised, run_sweep(params=params).frame)


def test_a_worker_killed_mid_sweep(cluster, tmp_path):
    config = _config(1000)
    killed = []

    def kill_one_worker(batch, done, total):
        if done == 4 and not killed:
            victim = cluster.workers[0]
            os.kill(victim.pid, signal.SIGKILL)
            victim.wait(timeout=10)
            killed.append(victim.pid)

    try:
        result = run_sweep(config, SLOW_GRID, analysis="critical-speed-brent", scheduler=cluster.address,
                           out=tmp_path / "r", batch_size=1, callback=kill_one_worker)
    finally:
        cluster.workers[0] = cluster.start_worker("w0-replacement")
        cluster.wait_for_workers(2)
    assert killed
    frame = result.frame
    assert list(frame.design) == list(range(48))
    # against the closed form (an independent method): Brent's xtol 1e-12 m/s
    closed = run_sweep(params=SLOW_GRID).frame
    np.testing.assert_allclose(frame.critical_speed_m_s, closed.critical_speed_m_s, rtol=1e-9)


def test_a_client_killed_mid_sweep_resumes_without_duplicates(cluster, tmp_path):
    out = tmp_path / "resumed.parquet"
    args = [sys.executable, "-m", "railstab", "sweep", "--set", "analysis.scan_points=1000",
            "--set", "analysis.speed_max=300", "--analysis", "critical-speed-brent", "--batch-size", "2",
            "--scheduler", cluster.address, "--out", str(out), "--quiet"]
    for spec in SLOW_GRID:
        args += ["--param", spec]
    client = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        _wait_for(lambda: len(list(out.glob("part-*.parquet"))) >= 3 or client.poll() is not None,
                  STARTUP_TIMEOUT, "three part files")
        assert client.poll() is None, client.stderr.read().decode()
        client.send_signal(signal.SIGKILL)
        client.wait(timeout=10)
    finally:
        if client.poll() is None:
            client.kill()
            client.wait(timeout=10)
    written = len(list(out.glob("part-*.parquet")))
    assert 3 <= written < 24
    config = _config(1000)
    resumed = run_sweep(config, SLOW_GRID, analysis="critical-speed-brent", scheduler=cluster.address,
                        out=out, batch_size=2)
    assert resumed.stats.batches_resumed == written
    assert resumed.stats.batches_computed == 24 - written
    frame = load_sweep(out)
    assert list(frame.design) == list(range(48))  # none missing, none twice
    serial = run_sweep(config, SLOW_GRID, analysis="critical-speed-brent", scheduler="serial").frame
    pd.testing.assert_frame_equal(frame, serial)


def test_an_unreachable_scheduler_fails_fast_with_exit_2(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    start = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "railstab", "sweep", "--param", "conicity=0.1,0.2",
                           "--analysis", "critical-speed-brent", "--scheduler", address, "--connect-timeout", "2",
                           "--out", str(tmp_path / "r"), "--quiet"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "could not connect within 2 s" in done.stderr and "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1  # nothing from the client's finaliser at exit
    assert not (tmp_path / "r").exists()  # nothing written before the connection
    assert time.monotonic() - start < 45  # 2 s timeout + interpreter start-up on a loaded machine


def test_local_cluster_default(tmp_path):
    config = _config(300)
    local = run_sweep(config, GRID, analysis="critical-speed-brent", workers=2, out=tmp_path / "l")
    assert local.stats.scheduler == "local" and local.stats.workers == 2
    serial = run_sweep(config, GRID, analysis="critical-speed-brent", scheduler="serial").frame
    pd.testing.assert_frame_equal(local.frame, serial)


def test_a_scheduler_lost_mid_sweep_ends_with_a_message(tmp_path):
    own = Cluster.__new__(Cluster)  # a cluster of its own: this test kills its scheduler
    own.tmp_path, own.port, own.processes = tmp_path, _free_port(), []
    own.address = f"tcp://127.0.0.1:{own.port}"
    client = None
    own.scheduler = own._spawn("scheduler", ["-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                             "--port", str(own.port), "--no-dashboard", "--idle-timeout",
                                             IDLE_TIMEOUT])
    try:
        _wait_for(own._listening, STARTUP_TIMEOUT, "the scheduler")
        own.workers = [own.start_worker("only")]
        own.wait_for_workers(1)
        out = tmp_path / "r"
        args = [sys.executable, "-m", "railstab", "sweep", "--set", "analysis.scan_points=1000",
                "--analysis", "critical-speed-brent", "--batch-size", "1", "--scheduler", own.address,
                "--out", str(out), "--quiet", *sum((["--param", p] for p in SLOW_GRID), [])]
        client = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        _wait_for(lambda: len(list(out.glob("part-*"))) >= 2 or client.poll() is not None, STARTUP_TIMEOUT,
                  "two part files")
        own.scheduler.kill()
        _, err = client.communicate(timeout=60)
        assert client.returncode == 2, err
        assert "rerun the same command to resume" in err and "Traceback" not in err
    finally:
        if client is not None and client.poll() is None:
            client.kill()
            client.wait(timeout=10)
        own.close()
