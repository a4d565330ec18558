"""Benchmark: elastic multi-point contact table of S1002 on 60E1 (1:40, gauge 1435, flange
back 1360), |y| <= 12 mm in 0.05 mm steps (481 equilibria), against the rigid table of the
same grid built in the same run.

Prints one JSON line: ``elastic_s`` (:func:`railstab.profiles.elastic.elastic_contact_table`,
compiled kernels loaded), ``rigid_s`` (:meth:`ContactTable.build`), their ratio, the
milliseconds per elastic equilibrium and the kernel evaluations it costs.

Run: python benchmarks/bench_elastic.py
"""

from __future__ import annotations

import json
import platform

from railstab.profiles import ContactTable, WheelsetTrack, rail_60e1_profile, s1002_profile
from railstab.profiles.elastic import elastic_contact_geometry, elastic_contact_table
from timing import best_of  # benchmarks/timing.py

MM = 1e-3
LOAD = 45371.25  # [N] per wheel, Table 1


def main() -> None:
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.45, rail_inclination=1 / 40)
    elastic_contact_geometry(track, [0.0, 1e-4], LOAD)  # compile / load cache
    ContactTable.build(track, lateral_max=0.2 * MM, step=0.1 * MM)
    elastic_s, table = best_of(lambda: elastic_contact_table(track, LOAD, lateral_max=12 * MM, step=0.05 * MM))
    rigid_s, _ = best_of(lambda: ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM))
    solves = len(table.lateral)
    print(json.dumps({
        "benchmark": "elastic_contact",
        "machine": platform.machine(), "python": platform.python_version(),
        "elastic_s": round(elastic_s, 3), "rigid_s": round(rigid_s, 3),
        "elastic_over_rigid": round(elastic_s / rigid_s, 2), "solves": solves,
        "per_equilibrium_ms": round(elastic_s / solves * 1e3, 3),
        "converged": int(table.converged.sum()),
    }))


if __name__ == "__main__":
    main()
