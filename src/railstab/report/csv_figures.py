"""Figures drawn straight from a CSV table of a results folder.

The report embeds the figure files a run wrote; when a section names a CSV table
and columns but no figure file (``railstab analyze --no-figures``, or a nonlinear
run that writes tables only), the report draws the columns with
:func:`csv_figure`.  Column names carry their unit as a suffix (``time_s``,
``y_m``, ``left_normal_n``), which labels the axes.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from railstab.errors import RailstabInputError
from railstab.report.html_parts import split_unit
from railstab.report.plotting import new_figure, plt


def read_csv_columns(path: Path) -> dict[str, np.ndarray]:
    """The named columns of a railstab CSV file (one header line, numbers below)."""
    try:
        with open(path, encoding="utf-8") as handle:
            names = handle.readline().strip().split(",")
            data = np.loadtxt(handle, delimiter=",", ndmin=2)
    except (OSError, ValueError) as exc:
        raise RailstabInputError("results file", path.name, f"a readable CSV table ({exc})") from None
    if data.shape[1] != len(names):
        raise RailstabInputError("results file", path.name, f"{len(names)} columns in every row")
    return {name: data[:, k] for k, name in enumerate(names)}


#: Units drawn in a smaller one, as the figures railstab draws itself do (displacements in mm).
DISPLAY_UNITS = {"m": ("mm", 1e3)}


def _axis_label(column: str) -> str:
    label, unit = split_unit(column)
    unit = DISPLAY_UNITS.get(unit, (unit,))[0]
    return f"{label} [{unit}]" if unit else label


def _common_label(columns: list[str]) -> str:
    """The y-axis label of several columns: the words their labels share at the end, and the unit
    if they share it (``left_tread_normal_force_n``, ``right_tread_normal_force_n`` -> tread
    normal force [N])."""
    labels = [split_unit(c)[0].split() for c in columns]
    shared = []
    for words in zip(*(reversed(label) for label in labels)):
        if len(set(words)) > 1:
            break
        shared.insert(0, words[0])
    units = {DISPLAY_UNITS.get(split_unit(c)[1], (split_unit(c)[1],))[0] for c in columns}
    unit = f" [{units.pop()}]" if len(units) == 1 and "" not in units else ""
    return (" ".join(shared) + unit).strip()


def _display(column: str, values: np.ndarray) -> np.ndarray:
    return values * DISPLAY_UNITS.get(split_unit(column)[1], ("", 1.0))[1]


def figure_png(fig) -> bytes:
    """PNG bytes of a figure (closed afterwards)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=130)
    plt.close(fig)
    return buffer.getvalue()


def csv_figure(path: Path, x: str, y: list[str], title: str = "", style: str = "line") -> bytes:
    """PNG of columns ``y`` against column ``x`` of a CSV table.

    Parameters
    ----------
    path : Path
        The CSV file.
    x : str
        Name of the abscissa column (e.g. ``time_s``).
    y : list of str
        Names of the ordinate columns, drawn on one axes.
    title : str
        Figure title.
    style : {"line", "points"}
        Lines (time series) or markers (bifurcation branches, scattered points).
    """
    columns = read_csv_columns(path)
    for name in [x, *y]:
        if name not in columns:
            raise RailstabInputError(f"{path.name} column", name, f"one of {', '.join(columns)}")
    fig, ax = new_figure(7.0, 3.6)
    for name in y:
        values = _display(name, columns[name])
        if style == "points":
            ax.plot(_display(x, columns[x]), values, ".", ms=3, label=_axis_label(name))
        else:
            ax.plot(_display(x, columns[x]), values, lw=1.0, label=_axis_label(name))
    ax.set_xlabel(_axis_label(x))
    ax.set_ylabel(_axis_label(y[0]) if len(y) == 1 else _common_label(y))
    if len(y) > 1:  # below the axes: a legend inside would cover the data
        fig.legend(loc="outside lower center", ncol=min(len(y), 3), fontsize="small", frameon=False)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    return figure_png(fig)
