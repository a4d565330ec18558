"""Columns of the nonlinear time series and how they are written (CSV, Parquet).

The compiled loop writes one row of :data:`COLUMNS` per output sample.  CSV is
always written; Parquet needs the optional ``railstab[data]`` extra (pyarrow),
imported lazily: without it the Parquet file is skipped with a message.
"""

from __future__ import annotations

import functools
import sys
from pathlib import Path

import numpy as np

from railstab.io import write_bytes_atomic, write_csv_atomic

#: Rigid-body columns (global frame; roll and yaw of Q = Rz(yaw) Rx(roll) Ry(spin);
#: the spin angle is unwrapped, the time integral of the spin rate about the axle).
BODY_COLUMNS = (
    "time_s", "lateral_m", "vertical_m", "roll_rad", "yaw_rad", "spin_rad",
    "lateral_velocity_m_s", "vertical_velocity_m_s",
    "omega_x_rad_s", "omega_y_rad_s", "omega_z_rad_s", "spin_rate_rad_s",
)
#: Contact pairs of the conical model: each wheel's tread and flank against its rail
#: (a model on real profiles names its own pairs: :func:`columns_for`).
PAIRS = ("left_tread", "left_flank", "right_tread", "right_flank")
#: Per-pair columns: forces on the wheel (global), force point, normal gap,
#: stick (1) / slip (0) / no tangential force (-1), wheel profile coordinate.
PAIR_FIELDS = (
    "normal_force_N", "tangential_force_x_N", "tangential_force_y_N", "tangential_force_z_N",
    "contact_x_m", "contact_y_m", "contact_z_m", "gap_m", "stick", "profile_coordinate_m",
)


def columns_for(pairs) -> tuple:
    """Column names of a model whose pairs are named ``pairs`` (kernel order)."""
    return BODY_COLUMNS + tuple(f"{pair}_{name}" for pair in pairs for name in PAIR_FIELDS)


#: Columns of the conical (four-pair) model.
COLUMNS = columns_for(PAIRS)
N_BODY = len(BODY_COLUMNS)
N_PAIR_FIELDS = len(PAIR_FIELDS)
N_COLUMNS = len(COLUMNS)
COLUMN_INDEX = {name: k for k, name in enumerate(COLUMNS)}


@functools.lru_cache(maxsize=1)
def _notice_no_pyarrow() -> None:
    """Say once per process that the Parquet copies are skipped."""
    print("railstab: pyarrow is not installed (pip install 'railstab[data]'); time series written "
          "as CSV only", file=sys.stderr)


def write_table(path_stem: Path, rows: np.ndarray, columns=COLUMNS, parquet: bool = True) -> list[Path]:
    """Write ``<stem>.csv`` and, when pyarrow is installed, ``<stem>.parquet``.

    Returns the paths written.
    """
    path_stem = Path(path_stem)
    written = [path_stem.with_suffix(".csv")]
    write_csv_atomic(written[0], {name: rows[:, k] for k, name in enumerate(columns)})
    if parquet:
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            _notice_no_pyarrow()
            return written
        table = pa.table({name: rows[:, k] for k, name in enumerate(columns)})
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        written.append(path_stem.with_suffix(".parquet"))
        write_bytes_atomic(written[-1], sink.getvalue().to_pybytes())
    return written
