"""Benchmark: contact-geometry table of S1002 on 60E1 (1:40, gauge 1435, flange back 1360).

Prints one JSON line:

* ``table_s`` — :meth:`ContactTable.build` for |y| <= 10 mm in 0.05 mm steps (401
  rigid-contact solves) with the compiled kernel, ``per_solve_ms`` per lateral position;
* the baseline in the same run: the same algorithm in plain Python (every kernel of
  ``railstab.profiles.kernels`` replaced by its ``.py_func``) on 3 positions, per solve,
  and the ratio;
* ``lookup_us`` — interpolated lookup of 1e5 positions in the table, per position;
* ``conicity_ms`` — EN 15302 integration method over 15 amplitudes from the table.

Run: python benchmarks/bench_profiles.py
"""

from __future__ import annotations

import contextlib
import json
import platform

import numpy as np
from numba.core.registry import CPUDispatcher

from railstab.profiles import (
    ContactTable,
    WheelsetTrack,
    integration_conicity,
    kernels,
    rail_60e1_profile,
    s1002_profile,
)
from railstab.profiles.track import kernel_inputs
from timing import best_of  # benchmarks/timing.py

MM = 1e-3


@contextlib.contextmanager
def pure_python():
    """Swap every compiled kernel of railstab.profiles.kernels for its Python function."""
    saved = {name: obj for name, obj in vars(kernels).items() if isinstance(obj, CPUDispatcher)}
    try:
        for name, obj in saved.items():
            setattr(kernels, name, obj.py_func)
        yield
    finally:
        for name, obj in saved.items():
            setattr(kernels, name, obj)


def main() -> None:
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.46)
    ContactTable.build(track, lateral_max=0.2 * MM, step=0.1 * MM)  # compile / load cache
    table_s, table = best_of(lambda: ContactTable.build(track, lateral_max=10 * MM, step=0.05 * MM))
    solves = len(table.lateral)

    inputs = kernel_inputs(track)
    lateral = np.array([-3.0, 0.5, 4.0]) * MM
    with pure_python():
        python_s, _ = best_of(lambda: kernels.contact_table_kernel(lateral, 0.0, *inputs, 0.002), repeat=1)

    queries = np.random.default_rng(0).uniform(-9.9, 9.9, 100_000) * MM
    lookup_s, _ = best_of(lambda: table.lookup(queries))
    geometry = table.geometry()
    amplitudes = np.arange(1, 8.01, 0.5) * MM
    conicity_s, _ = best_of(lambda: integration_conicity(geometry.lateral, geometry.delta_r, amplitudes))

    per_solve = table_s / solves
    python_per_solve = python_s / len(lateral)
    print(json.dumps({
        "benchmark": "profiles",
        "machine": platform.machine(), "python": platform.python_version(),
        "table_s": round(table_s, 4), "solves": solves, "per_solve_ms": round(per_solve * 1e3, 4),
        "python_per_solve_ms": round(python_per_solve * 1e3, 2),
        "speedup_vs_python": round(python_per_solve / per_solve, 1),
        "lookup_us": round(lookup_s / queries.size * 1e6, 4),
        "conicity_ms": round(conicity_s * 1e3, 3),
    }))


if __name__ == "__main__":
    main()
