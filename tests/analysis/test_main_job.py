"""The main job as a library call (``railstab.analyze``) and what it says while it runs."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import railstab
from railstab.cli import main
from railstab.main_job import (
    BIFURCATION_PHASE,
    COMPILING_NOTICE,
    LINEAR_PHASE,
    WRITE_PHASE,
    AnalysisResult,
)

SRC = str(Path(railstab.__file__).parents[1])


def _env(**extra) -> dict:
    path = os.pathsep.join(filter(None, [SRC, os.environ.get("PYTHONPATH")]))
    return {**os.environ, "PYTHONPATH": path, **extra}


def _cli_result_lines(out: str) -> list[str]:
    """stdout of ``railstab analyze`` without its last line (the files written)."""
    lines = out.rstrip("\n").split("\n")
    assert lines[-1].startswith("  wrote ")
    return lines[:-1]


def test_library_summary_is_what_analyze_prints(tmp_path, capsys):
    code = main(["analyze", "--skip-nonlinear", "--no-figures", "--quiet", "--out", str(tmp_path)])
    out, err = capsys.readouterr()
    assert code == 0 and err == ""  # --quiet: no phase lines
    result = railstab.analyze("table1", skip_nonlinear=True)
    assert isinstance(result, AnalysisResult)
    assert result.summary().split("\n") == _cli_result_lines(out)
    assert "74.2595 m/s (267.33 km/h)" in result.summary()


def test_result_numbers_and_results_folder(tmp_path, capsys):
    result = railstab.analyze("table1", overrides=["yaw_stiffness=5e6"], skip_nonlinear=True, progress=True)
    assert capsys.readouterr().err.split("\n")[0] == LINEAR_PHASE
    data = result.to_dict()
    assert data["config"]["wheelset"]["yaw_stiffness"] == 5e6
    assert data["linear"]["critical_speed"]["critical_speed_m_s"] > 74.26  # stiffer yaw: faster
    assert "bifurcation" not in data and "nonlinear" not in data
    files = result.write(tmp_path / "out", figures=False)
    written = json.loads((tmp_path / "out" / "results.json").read_text())
    speed = data["linear"]["critical_speed"]["critical_speed_m_s"]
    assert written["linear"]["critical_speed"]["critical_speed_m_s"] == pytest.approx(speed, rel=1e-12)
    assert "results.json" in files["json"] and not list((tmp_path / "out").glob("*.png"))


def test_import_railstab_and_the_parser_stay_light():
    """`import railstab` and building the CLI parser import none of the heavy libraries."""
    script = textwrap.dedent("""
        import sys
        import railstab
        light = [m for m in ("numpy", "scipy", "numba", "matplotlib") if m in sys.modules]
        import railstab.cli
        railstab.cli.build_parser()
        parser = [m for m in ("scipy", "numba", "matplotlib", "pandas", "dask") if m in sys.modules]
        print(light, parser)
    """)
    done = subprocess.run([sys.executable, "-c", script], env=_env(), capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[] []"


def test_cold_numba_cache_is_detected_and_announced(tmp_path):
    script = textwrap.dedent("""
        from railstab.main_job import announce_compilation
        from railstab.creep.laws import scale_with_load
        from railstab.numba_cache import is_cached
        before = is_cached(scale_with_load)
        announce_compilation(scale_with_load, estimate="~1 s")
        scale_with_load(2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
        announce_compilation(scale_with_load)
        print(before, is_cached(scale_with_load))
    """)
    env = _env(NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    runs = [subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
            for _ in range(2)]
    assert [r.stdout.split() for r in runs] == [["False", "True"], ["True", "True"]]
    assert [r.stderr for r in runs] == ["compiling kernels (once, ~1 s)…\n", ""]


@pytest.mark.slow
def test_analyze_says_what_it_does_as_it_happens(tmp_path):
    """Without a terminal: the header first, then one line per phase while the process still
    works, then the results - and the same lines as the library's summary."""
    command = [sys.executable, "-m", "railstab", "analyze", "--skip-ws", "--no-figures", "--out", str(tmp_path)]
    process = subprocess.Popen(command, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               bufsize=1)
    lines, running = [], {}
    for line in process.stdout:
        line = line.rstrip("\n")
        lines.append(line)
        running[line] = process.poll() is None
    assert process.wait() == 0, "\n".join(lines)
    phases = [line for line in lines if line in (LINEAR_PHASE, BIFURCATION_PHASE, WRITE_PHASE)
              or line.startswith(COMPILING_NOTICE)]
    assert [p for p in phases if not p.startswith(COMPILING_NOTICE)] == [LINEAR_PHASE, BIFURCATION_PHASE,
                                                                        WRITE_PHASE]
    assert lines[0] == "railstab analyze: table1 (preset:table1)" and lines[1] == LINEAR_PHASE
    assert running[LINEAR_PHASE] and running[BIFURCATION_PHASE]  # announced before the work, not after
    results = [line for line in lines if line not in phases]
    assert results.index("  critical speed       74.2595 m/s (267.33 km/h)  [closed form]") == 1
    summary = railstab.analyze("table1", skip_ws=True).summary()
    assert summary.split("\n") == _cli_result_lines("\n".join(results))
