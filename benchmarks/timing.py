"""Timing helper shared by the benchmark scripts (run as ``python benchmarks/<name>.py``)."""

from __future__ import annotations

import time


def best_of(function, repeat: int = 3):
    """(shortest wall time [s] of ``repeat`` calls, result of the last call)."""
    best, result = float("inf"), None
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def _is_time(key: str, value) -> bool:
    """A measured wall-time figure (smaller is faster): ``*_s`` and ``*_us`` keys, per-step and
    per-second costs; not the targets, simulated times, time steps or speeds."""
    not_a_time = key.startswith("target") or "simulated_s" in key or "time_step" in key or key.endswith("_m_s")
    return isinstance(value, (int, float)) and not isinstance(value, bool) and not not_a_time and (
        key.endswith(("_s", "_us")) or "us_per_step" in key or "wall_per" in key)


def compare_checkouts(script: str, argv: list, compare_src: str, rounds: int = 2) -> dict:
    """Run a benchmark script against this checkout's ``src`` and another one, in the same run.

    The script runs in subprocesses with each ``src`` first on ``PYTHONPATH``,
    alternately (baseline, current, baseline, ...), ``rounds`` times each, every
    checkout with its own numba cache directory (so that the other checkout's
    tree is not written to); the last line of its output is its JSON report.

    Returns
    -------
    dict
        ``current`` and ``baseline`` reports (time figures: best of the rounds,
        others: last round) and ``ratio_current_to_baseline`` per time figure
        (> 1: the current checkout is slower).
    """
    import json
    import os
    import subprocess
    import sys
    import tempfile
    from pathlib import Path

    current_src = Path(script).resolve().parents[1] / "src"
    sources = {"baseline": Path(compare_src).resolve(), "current": current_src}
    reports = {name: {} for name in sources}
    with tempfile.TemporaryDirectory() as caches:
        for _ in range(max(1, rounds)):
            for name, src in sources.items():
                env = {**os.environ, "PYTHONPATH": str(src), "NUMBA_CACHE_DIR": str(Path(caches) / name)}
                out = subprocess.run([sys.executable, script, *argv], env=env, capture_output=True, text=True)
                if out.returncode != 0:
                    raise RuntimeError(f"{script} with {src} failed:\n{out.stderr[-2000:]}")
                report = json.loads(out.stdout.strip().splitlines()[-1])
                best = reports[name]
                for key, value in report.items():
                    keep_best = _is_time(key, value) and isinstance(best.get(key), (int, float))
                    best[key] = min(best[key], value) if keep_best else value
    ratios = {key: round(value / reports["baseline"][key], 3) for key, value in reports["current"].items()
              if _is_time(key, value) and _is_time(key, reports["baseline"].get(key)) and reports["baseline"][key]}
    return {"compare_src": str(sources["baseline"]), "rounds": rounds, "current": reports["current"],
            "baseline": reports["baseline"], "ratio_current_to_baseline": ratios}


def compare_from_argv(script: str, argv: list) -> bool:
    """Handle ``--compare-src DIR [--rounds N]`` of a benchmark: print the comparison and return True.

    The other arguments are passed on to both runs.  Returns False (nothing run)
    without ``--compare-src``.
    """
    import json

    if "--compare-src" not in argv:
        return False
    rest = list(argv)
    i = rest.index("--compare-src")
    compare_src = rest[i + 1]
    del rest[i:i + 2]
    rounds = 2
    if "--rounds" in rest:
        j = rest.index("--rounds")
        rounds = int(rest[j + 1])
        del rest[j:j + 2]
    print(json.dumps(compare_checkouts(script, rest, compare_src, rounds)))
    return True
