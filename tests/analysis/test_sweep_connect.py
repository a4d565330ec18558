"""Connecting to a Dask scheduler: bounded by the timeout, handshake included; TLS credentials.

Every server here listens on 127.0.0.1 only and is closed by its fixture.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import threading

import distributed
import pandas as pd
import pytest

from railstab.analysis.sweep import run_sweep
from railstab.analysis.sweep.cluster import dask_client, scheduler_security
from railstab.errors import RailstabInputError

#: Longest a bounded connection attempt may take before the test calls it a hang [s]; the
#: attempts use a 2 s timeout, Dask's own handshake wait would be 75 s or more.
HANG = 40.0


@pytest.fixture
def silent_server():
    """A TCP server on 127.0.0.1 that accepts connections and never sends a byte."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted = []

    def accept():
        while True:
            try:
                accepted.append(server.accept()[0])
            except OSError:  # closed by the fixture
                return

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}", accepted
    server.close()
    for conn in accepted:
        conn.close()
    thread.join(timeout=5)


def _attempt(function):
    """Run ``function`` in a thread; its exception, or AssertionError if it hangs."""
    outcome = {}

    def run():
        try:
            function()
        except BaseException as exc:  # noqa: BLE001 - handed back to the test
            outcome["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=HANG)
    assert not thread.is_alive(), "the connection attempt did not end within its timeout"
    return outcome.get("error")


def test_a_scheduler_that_never_answers_is_given_up_after_the_timeout(silent_server):
    address, accepted = silent_server

    def connect():
        with dask_client(address, timeout=2.0):
            pass

    error = _attempt(connect)
    assert isinstance(error, RailstabInputError) and "could not connect within 2 s" in str(error)
    assert accepted, "the client never reached the server"


def test_a_sweep_to_a_silent_scheduler_writes_nothing(silent_server, tmp_path):
    address, _ = silent_server
    out = tmp_path / "r"
    error = _attempt(lambda: run_sweep(None, ["conicity=0.1,0.2"], analysis="critical-speed-brent",
                                       scheduler=address, connect_timeout=2.0, out=out))
    assert isinstance(error, RailstabInputError)
    assert not out.exists()


def _openssl(*args, cwd):
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=60)


def _certificates(folder, name):
    """A certificate authority and a certificate for 127.0.0.1 signed by it (PEM files)."""
    folder.mkdir()
    _openssl("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", "ca.key", "-out", "ca.pem", "-days", "2",
             "-subj", f"/CN={name}-ca", cwd=folder)
    _openssl("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "node.key", "-out", "node.csr", "-subj",
             "/CN=127.0.0.1", cwd=folder)
    (folder / "san.cnf").write_text("subjectAltName=IP:127.0.0.1\n")
    _openssl("x509", "-req", "-in", "node.csr", "-CA", "ca.pem", "-CAkey", "ca.key", "-CAcreateserial",
             "-out", "node.pem", "-days", "2", "-extfile", "san.cnf", cwd=folder)
    return {k: str(folder / f) for k, f in (("ca", "ca.pem"), ("cert", "node.pem"), ("key", "node.key"))}


@pytest.fixture(scope="module")
def tls_cluster(tmp_path_factory):
    """An in-process Dask cluster (one thread worker) that speaks only TLS, and its certificates."""
    if shutil.which("openssl") is None:
        pytest.skip("the openssl command is needed to make test certificates")
    files = _certificates(tmp_path_factory.mktemp("tls") / "pki", "railstab-test")
    security = distributed.security.Security(
        tls_ca_file=files["ca"], tls_scheduler_cert=files["cert"], tls_scheduler_key=files["key"],
        tls_worker_cert=files["cert"], tls_worker_key=files["key"], tls_client_cert=files["cert"],
        tls_client_key=files["key"], require_encryption=True)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://",
                                  host="127.0.0.1", security=security, dashboard_address=None) as cluster:
        yield cluster.scheduler_address, files


def test_a_sweep_over_tls_equals_the_serial_run(tls_cluster):
    address, files = tls_cluster
    assert address.startswith("tls://127.0.0.1:")
    security = scheduler_security(address, files["ca"], files["cert"], files["key"])
    remote = run_sweep(None, ["conicity=0.1,0.2"], analysis="critical-speed-brent", scheduler=address,
                       security=security, connect_timeout=10.0)
    serial = run_sweep(None, ["conicity=0.1,0.2"], analysis="critical-speed-brent", scheduler="serial")
    pd.testing.assert_frame_equal(remote.frame, serial.frame)


def test_a_scheduler_of_another_authority_is_refused(tls_cluster, tmp_path):
    address, _ = tls_cluster
    stranger = _certificates(tmp_path / "pki", "stranger")
    security = scheduler_security(address, stranger["ca"], stranger["cert"], stranger["key"])
    error = _attempt(lambda: run_sweep(None, ["conicity=0.1,0.2"], analysis="critical-speed-brent",
                                       scheduler=address, security=security, connect_timeout=2.0))
    assert isinstance(error, RailstabInputError) and "could not connect" in str(error)


def test_dask_configuration_supplies_the_credentials(tls_cluster):
    import dask

    address, files = tls_cluster
    with dask.config.set({"distributed.comm.tls.ca-file": files["ca"],
                          "distributed.comm.tls.client.cert": files["cert"],
                          "distributed.comm.tls.client.key": files["key"]}):
        result = run_sweep(None, ["conicity=0.1,0.2"], analysis="critical-speed-brent", scheduler=address,
                           connect_timeout=10.0)
    assert list(result.frame["status"]) == ["completed", "completed"]
