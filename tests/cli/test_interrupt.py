"""Ctrl-C during a 3D wheelset run ends the command: exit 130, nothing reported, ``--out`` as it was.

A real ``railstab`` process (the CLI entry point, in a subprocess) gets a real
SIGINT while its first 3D run is going.  The child announces that run on stderr
(a wrapper around :func:`railstab.dynamics.simulation.run_from`), so the signal
arrives during the 3D phase whatever the machine's speed.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import railstab

STARTED = "test: 3D run started"
CHILD = f"""
import sys
import railstab.dynamics.simulation as simulation
from railstab.cli import main

run_from = simulation.run_from

def announced(*args, **kwargs):
    print({STARTED!r}, file=sys.stderr, flush=True)
    return run_from(*args, **kwargs)

simulation.run_from = announced
sys.exit(main(sys.argv[1:]))
"""
SOURCE = str(Path(railstab.__file__).resolve().parents[1])


def interrupt_during_3d_run(argv, cwd, timeout=600.0):
    """(exit status, stdout, stderr) of ``railstab *argv`` sent SIGINT once its first 3D run started."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SOURCE, os.environ.get("PYTHONPATH", "")])}
    child = subprocess.Popen([sys.executable, "-c", CHILD, *argv], cwd=cwd, env=env, text=True,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    lines, output, started = [], [], threading.Event()

    def read_stderr():
        for line in child.stderr:
            lines.append(line)
            if line.strip() == STARTED:
                started.set()

    readers = [threading.Thread(target=read_stderr, daemon=True),
               threading.Thread(target=lambda: output.append(child.stdout.read()), daemon=True)]
    for reader in readers:
        reader.start()
    try:
        # the first run compiles the kernels (1-2 min, once); the timeout only guards against a hang
        if not started.wait(timeout):
            pytest.fail(f"no 3D run started: {''.join(lines)}")
        time.sleep(0.5)  # inside the time loop
        child.send_signal(signal.SIGINT)
        child.wait(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    for reader in readers:
        reader.join(timeout=10)
    return child.returncode, "".join(output), "".join(lines)


def previous_results(folder: Path, command: str) -> dict:
    """A results folder of ``command`` from an earlier run: {name: text}."""
    files = {".railstab-run.json": json.dumps({"command": command}), "results.json": '{"old": true}'}
    folder.mkdir()
    for name, text in files.items():
        (folder / name).write_text(text)
    return files


def assert_untouched(tmp_path: Path, out: Path, files: dict):
    assert sorted(os.listdir(tmp_path)) == [out.name]  # no staging folder left beside it
    assert {p.name: p.read_text() for p in out.iterdir()} == files


def test_ctrl_c_in_analyze_3d_phase(tmp_path):
    out = tmp_path / "res"
    files = previous_results(out, "analyze")
    code, stdout, stderr = interrupt_during_3d_run(
        ["analyze", "--no-figures", "--set", "analysis.response_speeds=[30]", "--set", "bifurcation.speed_min=50",
         "--set", "nonlinear.duration=60", "--out", str(out)], tmp_path)
    assert code == 130, stderr
    assert stderr.strip().endswith("railstab: interrupted") and "Traceback" not in stderr, stderr
    assert "wrote" not in stdout and "completed" not in stdout, stdout
    assert_untouched(tmp_path, out, files)


def test_ctrl_c_in_simulate_nonlinear(tmp_path):
    out = tmp_path / "res"
    files = previous_results(out, "simulate nonlinear")
    code, stdout, stderr = interrupt_during_3d_run(
        ["simulate", "nonlinear", "ws02", "--set", "nonlinear.duration=60", "--out", str(out)], tmp_path)
    assert code == 130, stderr
    assert stderr.strip().endswith("railstab: interrupted") and "Traceback" not in stderr, stderr
    assert stdout == "", stdout
    assert_untouched(tmp_path, out, files)


def test_ctrl_c_with_a_new_out_leaves_nothing(tmp_path):
    code, _, stderr = interrupt_during_3d_run(
        ["simulate", "nonlinear", "ws02", "--set", "nonlinear.duration=60", "--out", "new/res"], tmp_path)
    assert code == 130, stderr
    assert os.listdir(tmp_path) == []


def test_ctrl_c_a_library_swallows_still_ends_the_command(monkeypatch, capsys):
    """Ctrl-C while numba compiles (a cold cache): the KeyboardInterrupt lands in a ctypes
    callback of its compiler, where Python can only hand it to the unraisable hook, and the
    compile then fails with an error of its own ("no compiled object yet").  The command still
    ends as interrupted: exit 130, one line, no traceback.  Imitated here in-process."""
    from types import SimpleNamespace

    from railstab.cli import config_cmds, main

    def compiling(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(30)
        except KeyboardInterrupt as exc:
            sys.unraisablehook(SimpleNamespace(exc_type=KeyboardInterrupt, exc_value=exc, exc_traceback=None,
                                               err_msg="Exception ignored on calling ctypes callback function",
                                               object=None))
        raise RuntimeError("no compiled object yet")

    assert_ends_as_interrupted(monkeypatch, capsys, compiling)
    # any other error is still an error
    monkeypatch.setattr(config_cmds, "run_presets", lambda args: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        main(["presets"])


def test_ctrl_c_handed_to_the_unraisable_hook_by_python_itself_prints_one_line(monkeypatch, capsys):
    """The same, with the interpreter itself calling the hook (as it does for the ctypes callback:
    an exception it cannot raise, here from a ``__del__``): the hook must not raise the
    KeyboardInterrupt again inside itself, where the interpreter prints "Exception ignored in
    sys.unraisablehook" with a traceback; the command still ends at the next chance, also where
    the library goes on."""

    def compiling(args):
        ctrl_c_swallowed_by_the_interpreter()
        for _ in range(5000):  # the compiler goes on, and would finish: the interrupt must end it
            time.sleep(0.001)
        return 0

    assert_ends_as_interrupted(monkeypatch, capsys, compiling)


class _Callback:
    def __del__(self):
        raise self.exc


def ctrl_c_swallowed_by_the_interpreter() -> None:
    """A Ctrl-C whose KeyboardInterrupt the interpreter hands to sys.unraisablehook (raised in a
    ``__del__``, as numba's compiler gets it in a ctypes callback)."""
    try:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(30)
    except KeyboardInterrupt as exc:
        callback = _Callback()
        callback.exc = exc
        del callback


def assert_ends_as_interrupted(monkeypatch, capsys, command):
    """``railstab presets`` running ``command`` ends with exit 130 and one line on stderr."""
    from railstab.cli import config_cmds, main

    monkeypatch.setattr(config_cmds, "run_presets", command)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a railstab process
    try:
        assert main(["presets"]) == 130
    finally:
        signal.signal(signal.SIGINT, previous)
    assert capsys.readouterr().err.strip() == "railstab: interrupted"


def test_a_swallowed_ctrl_c_is_not_raised_again_once_the_command_ends_on_it(monkeypatch, capsys):
    """The library fails on its own error at once after the hook, and the "interrupted" line takes
    longer to write than the hook's re-raise waits: the KeyboardInterrupt still to come is dropped
    (it escaped main() with a traceback)."""

    def compiling(args):
        ctrl_c_swallowed_by_the_interpreter()
        raise RuntimeError("no compiled object yet")

    class SlowStderr:
        def __init__(self, stream):
            self.stream = stream

        def write(self, text):
            time.sleep(0.05)
            return self.stream.write(text)

        def flush(self):
            self.stream.flush()

    monkeypatch.setattr(sys, "stderr", SlowStderr(sys.stderr))
    assert_ends_as_interrupted(monkeypatch, capsys, compiling)
    time.sleep(0.05)  # nothing left to arrive after main() returned
