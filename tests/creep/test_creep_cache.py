"""The on-disk numba cache of the creep-law kernels settles after the first process.

A compiled function that takes another compiled function as an argument gets a
new cache entry in every process (the argument's type names the function object
of that process), and once enough stale entries pile up every call fails with
``ReferenceError: underlying object has vanished``.  The creep laws are chosen
by an integer code instead; these fresh processes share one cache folder, as
successive runs of a user's commands do.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import railstab

RUNS = 30

#: Every law through the object API and through the bifurcation model's kernels.
SCRIPT = textwrap.dedent("""
    from railstab.creep import LAWS, creep_law
    from railstab.dynamics.carter_nonlinear import FlangedWheelset, FlangedWheelsetSystem

    for name in LAWS:
        law = creep_law(name, normal_force=4e4, f11=1e6, f22=1e6, semi_axis_a=0.005, semi_axis_b=0.004)
        law.forces([1e-4, 2e-3], 1e-4)
        FlangedWheelsetSystem(FlangedWheelset(creep_law_name=name)).flow([1e-3, 0, 0, 0], 50.0, 0.01)
""")


def _cache_files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*.nb[ic]"))


@pytest.mark.slow
def test_cache_stops_growing_over_fresh_processes(tmp_path):
    cache = tmp_path / "numba-cache"
    src = str(Path(railstab.__file__).parents[1])
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache),
           "PYTHONPATH": os.pathsep.join(filter(None, [src, os.environ.get("PYTHONPATH")]))}
    counts = []
    for run in range(RUNS):
        done = subprocess.run([sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True)
        assert done.returncode == 0, f"run {run + 1}: {done.stderr[-2000:]}"
        counts.append(len(_cache_files(cache)))
        if run == 0:
            first = _cache_files(cache)
            assert any("laws" in name for name in first)  # the cache is really used
    assert _cache_files(cache) == first, f"cache files per run: {counts}"
