"""Benchmark: start-up time of ``railstab`` commands (fresh processes, warm disk caches).

Prints one JSON document.  Each command runs as ``python -m railstab ...`` in a
subprocess, ``--repeat`` times, and its best wall time is reported with two
baselines measured in the same run: ``python -c pass`` (the interpreter) and
``python -c "import numpy"`` (the least any numerical command pays), and the
ratios to them.  Commands whose work is start-up (``--help``, ``presets``,
``critical-speed``: the closed form takes milliseconds) show what importing
costs; targets: ``railstab --help`` < 0.5 s, ``railstab critical-speed`` < 1.5 s.

``--compare-src DIR`` also times the commands with another checkout's ``src``
(e.g. the main branch) first on ``PYTHONPATH``, in the same run: before/after.

Run: python benchmarks/bench_startup.py [--repeat 5] [--compare-src ../main/src]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

#: Command (arguments of ``railstab``) -> target [s] or None.
COMMANDS = {
    "--help": 0.5,
    "presets": None,
    "config show table1": None,
    "critical-speed": 1.5,
    "critical-speed --json --method brent": None,
    "eigen --speed 75": None,
    "creep-curve --help": None,
    "simulate nonlinear --help": None,
    "sweep --help": None,
}
BASELINES = {"python -c pass": ["-c", "pass"], "python -c 'import numpy'": ["-c", "import numpy"]}


def _best(arguments: list[str], src: Path, repeat: int) -> float:
    """Shortest wall time [s] of ``python <arguments>`` with ``src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(src), os.environ.get("PYTHONPATH")]))}
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, *arguments], env=env, stdout=subprocess.DEVNULL, check=True)
        best = min(best, time.perf_counter() - start)
    return best


def _commands(src: Path, repeat: int, baseline: dict) -> dict:
    out = {}
    for command, target in COMMANDS.items():
        seconds = _best(["-m", "railstab", *command.split()], src, repeat)
        out[command] = {"best_s": round(seconds, 4),
                        "ratio_vs_python": round(seconds / baseline["python -c pass"], 2),
                        "ratio_vs_numpy": round(seconds / baseline["python -c 'import numpy'"], 2),
                        "target_s": target, "meets_target": None if target is None else seconds < target}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per command (best reported)")
    parser.add_argument("--compare-src", type=Path, default=None,
                        help="another checkout's src folder to time the same commands with (before/after)")
    args = parser.parse_args()
    baseline = {name: round(_best(arguments, SRC, args.repeat), 4) for name, arguments in BASELINES.items()}
    report = {"benchmark": "startup", "python": platform.python_version(), "cpus": os.cpu_count(),
              "repeat": args.repeat, "baseline_s": baseline, "commands": _commands(SRC, args.repeat, baseline)}
    if args.compare_src is not None:
        before = _commands(args.compare_src.resolve(), args.repeat, baseline)
        report["compare_src"] = str(args.compare_src)
        report["compared"] = {command: {"best_s": row["best_s"],
                                        "speedup": round(row["best_s"] / report["commands"][command]["best_s"], 2)}
                              for command, row in before.items()}
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
