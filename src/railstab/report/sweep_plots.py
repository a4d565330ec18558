"""Figures of parameter sweeps: stability maps, Monte Carlo histograms, sensitivities.

- :func:`stability_map_figure`: filled contours of an output (the critical
  speed) over two grid parameters; where other parameters vary too, the map
  shows the lowest value over them (the worst case);
- :func:`mode_map_figure`: over the same grid, the name of the mode that goes unstable
  (a vehicle sweep's ``unstable_mode``) at the worst-case design of each point;
- :func:`curve_figure`: an output against one grid parameter;
- :func:`histogram_figure`: the distribution of an output over random designs,
  with its 5/50/95 % percentiles;
- :func:`sensitivity_figure`: SRC and Spearman coefficients per input and the
  scatter of the output against each input.

:func:`write_sweep_plots` picks the figures that suit a sweep's designs.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from railstab.analysis.sweep.sensitivity import output_summary, sensitivities
from railstab.errors import RailstabInputError
from railstab.io import check_output_path
from railstab.report.plotting import new_figure, save_figure


def _label(name: str) -> str:
    """Axis label with the unit from the field table (``yaw_stiffness [N m/rad]``)."""
    from railstab.params import WHEELSET_FIELDS

    spec = WHEELSET_FIELDS.get(name)
    if spec is not None:
        return f"{name} {spec.symbol} [{spec.unit}]" if spec.unit != "-" else f"{name} {spec.symbol} [-]"
    for suffix, unit in _UNIT_SUFFIXES:
        if name.endswith(suffix):
            return f"{name[:-len(suffix)]} [{unit}]"
    return name


#: Output-name suffixes and their units (``critical_speed_m_s`` -> [m/s]), longest first.
_UNIT_SUFFIXES = (("_m_s", "m/s"), ("_1_s", "1/s"), ("_hz", "Hz"), ("_m", "m"), ("_s", "s"))


def map_grid(frame, x: str, y: str, value: str):
    """(x values, y values, Z[y, x]): the lowest ``value`` at each grid point, NaN if none."""
    table = frame.groupby([y, x])[value].min().unstack(x)
    return table.columns.to_numpy(float), table.index.to_numpy(float), table.to_numpy(float)


def stability_map_figure(frame, x: str, y: str, value: str = "critical_speed_m_s", levels: int = 15):
    """Filled contours of ``value`` over the grid parameters ``x`` and ``y``.

    Designs without a value (no critical speed) are shown grey.
    """
    xs, ys, z = map_grid(frame, x, y, value)
    if xs.size < 2 or ys.size < 2:
        raise RailstabInputError("stability map", f"{x} x {y}", "two parameters with >= 2 grid values each")
    fig, ax = new_figure(6.4, 4.8)
    ax.set_facecolor("0.85")
    finite = np.isfinite(z)
    if finite.sum() >= 4 and np.nanmax(z) > np.nanmin(z):
        filled = ax.contourf(xs, ys, np.ma.masked_invalid(z), levels=levels, cmap="viridis")
        lines = ax.contour(xs, ys, np.ma.masked_invalid(z), levels=filled.levels[::3], colors="k",
                           linewidths=0.6)
        ax.clabel(lines, fmt="%.0f", fontsize=7)
        fig.colorbar(filled, ax=ax, label=_label(value))
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    others = len(frame) // max(1, xs.size * ys.size)
    title = f"Stability map: {value}"
    if others > 1:
        title += f" (lowest of {others} designs per point)"
    ax.set_title(title + ("; grey: none" if not finite.all() else ""), fontsize=10)
    return fig


#: The column of a vehicle sweep naming the mode that goes unstable.
MODE_COLUMN = "unstable_mode"


def mode_grid(frame, x: str, y: str, value: str, mode: str = MODE_COLUMN):
    """(x values, y values, names[y, x]): at each grid point the ``mode`` of the design with the
    lowest ``value`` (the one the stability map shows), "" where no design has a value."""
    frame = frame.reset_index(drop=True)
    finite = frame[np.isfinite(np.asarray(frame[value], dtype=float))]
    worst = finite.loc[finite.groupby([y, x])[value].idxmin()]
    table = worst.set_index([y, x])[mode].unstack(x)
    xs, ys = np.unique(np.asarray(frame[x], float)), np.unique(np.asarray(frame[y], float))
    table = table.reindex(index=ys, columns=xs)
    names = table.to_numpy(object)
    return xs, ys, np.array([[n if isinstance(n, str) else "" for n in row] for row in names], dtype=object)


def _distinct_colours(count: int) -> list:
    """``count`` distinct colours: matplotlib's ten, or tab20's twenty for more (then repeated)."""
    from matplotlib import colormaps

    if count <= 10:
        return [f"C{k}" for k in range(count)]
    return [colormaps["tab20"](k % 20) for k in range(count)]


def mode_map_figure(frame, x: str, y: str, value: str = "critical_speed_m_s", mode: str = MODE_COLUMN):
    """The name of the unstable mode over the grid parameters ``x`` and ``y`` (one colour per name;
    grey: no design of the point has a ``value``)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    xs, ys, names = mode_grid(frame, x, y, value, mode)
    kinds = sorted({n for n in names.ravel() if n})
    index = np.full(names.shape, np.nan)
    for k, kind in enumerate(kinds):
        index[names == kind] = k
    colours = _distinct_colours(len(kinds))
    fig, ax = new_figure(7.6, 4.8)
    ax.set_facecolor("0.85")
    if kinds:
        ax.pcolormesh(xs, ys, np.ma.masked_invalid(index), cmap=ListedColormap(colours), vmin=-0.5,
                      vmax=len(kinds) - 0.5, shading="nearest")
        ax.legend([Patch(color=c) for c in colours], kinds, fontsize=7, loc="upper left",
                  bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    ax.set_title(f"Unstable mode at the lowest {value}" + ("; grey: none" if (names == "").any() else ""),
                 fontsize=10)
    return fig


def curve_figure(frame, x: str, value: str = "critical_speed_m_s"):
    """``value`` against the grid parameter ``x`` (lowest over the other parameters)."""
    series = frame.groupby(x)[value].min()
    fig, ax = new_figure()
    ax.plot(series.index.to_numpy(float), series.to_numpy(float), "o-", ms=3)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(value))
    ax.grid(alpha=0.3)
    return fig


def histogram_figure(frame, value: str = "critical_speed_m_s", bins: int = 50):
    """Histogram of ``value`` with its mean and 5/50/95 % percentiles."""
    summary = output_summary(frame[value])
    values = np.asarray(frame[value], dtype=float)
    values = values[np.isfinite(values)]
    fig, ax = new_figure()
    if values.size:
        ax.hist(values, bins=bins, color="C0", alpha=0.8)
        for key, style in (("p5", ":"), ("p50", "--"), ("p95", ":")):
            ax.axvline(summary[key], color="k", ls=style, lw=1, label=f"{key} = {summary[key]:.4g}")
        ax.legend(fontsize=8)
    ax.set_xlabel(_label(value))
    ax.set_ylabel("designs")
    title = f"{summary['count']} designs"
    if values.size:
        title += f": mean {summary['mean']:.4g}, std {summary['std']:.3g}"
    if summary["without_value"]:
        title += f"; {summary['without_value']} without a value"
    ax.set_title(title, fontsize=10)
    return fig


def sensitivity_figure(frame, inputs, value: str = "critical_speed_m_s", max_points: int = 5000):
    """Bar chart of SRC and Spearman coefficients, and scatter plots per input."""
    result = sensitivities(frame, inputs, value)
    count = len(result.inputs)
    fig, axes = new_figure(3.2 * (count + 1), 3.6, ncols=count + 1)
    axes = np.atleast_1d(axes)
    position = np.arange(count)
    axes[0].barh(position - 0.2, result.src, height=0.4, label="SRC")
    axes[0].barh(position + 0.2, result.spearman, height=0.4, label="Spearman ρ")
    axes[0].set_yticks(position, result.inputs, fontsize=8)
    axes[0].axvline(0, color="k", lw=0.8)
    axes[0].set_xlim(-1.05, 1.05)
    axes[0].set_title(f"Sensitivity of {value} (R² = {result.r_squared:.3f})", fontsize=9)
    axes[0].legend(fontsize=7)
    step = max(1, len(frame) // max_points)
    sample = frame.iloc[::step]
    for ax, name in zip(axes[1:], result.inputs):
        ax.plot(sample[name].to_numpy(float), sample[value].to_numpy(float), ".", ms=2, alpha=0.5)
        ax.set_xlabel(_label(name), fontsize=8)
        ax.set_ylabel(_label(value), fontsize=8)
        ax.grid(alpha=0.3)
    return fig


def check_plot_folder(out_dir, option: str = "--plots") -> Path:
    """``out_dir`` as a Path if the figures can go there: a writable folder, or a path where one can
    be made (checked before a sweep, so that a bad ``--plots`` does not fail after it)."""
    check_output_path(out_dir, option)
    path = Path(os.fspath(out_dir))
    existing = next((p for p in (path, *path.parents) if p.exists()), Path("."))
    if not os.access(existing, os.W_OK | os.X_OK):
        raise RailstabInputError(option, str(out_dir), f"a folder for the figures ({existing} is not writable)")
    return path


def write_sweep_plots(frame, grid_axes, random_inputs, out_dir, value: str = "critical_speed_m_s",
                      formats=("png",)) -> list:
    """The figures that suit a sweep; returns the files written.

    Parameters
    ----------
    frame : pandas.DataFrame
        The sweep's results.
    grid_axes : list of str
        The parameters varied on a grid (>= 2 values): two or more give a
        stability map over the first two (and, where the designs lose stability on
        differently named modes, a map of those names), one gives a curve.
    random_inputs : list of str
        The random parameters: a histogram of ``value`` and its sensitivities.
    out_dir : path
    value : str
        The output column to show.
    """
    if value not in frame.columns:
        raise RailstabInputError("--value", value, f"an output column of the sweep: "
                                 f"{', '.join(c for c in frame.columns if c != 'design')}")
    out_dir = check_plot_folder(out_dir)
    files = []
    axes = list(grid_axes)
    if len(axes) >= 2:
        files += save_figure(stability_map_figure(frame, axes[0], axes[1], value),
                             out_dir / f"stability_map_{axes[0]}_{axes[1]}", formats)
        if MODE_COLUMN in frame.columns and len({n for n in frame[MODE_COLUMN] if isinstance(n, str) and n}) > 1:
            files += save_figure(mode_map_figure(frame, axes[0], axes[1], value),
                                 out_dir / f"mode_map_{axes[0]}_{axes[1]}", formats)
    elif len(axes) == 1:
        files += save_figure(curve_figure(frame, axes[0], value), out_dir / f"{value}_vs_{axes[0]}", formats)
    inputs = list(random_inputs)
    if inputs:
        files += save_figure(histogram_figure(frame, value), out_dir / f"histogram_{value}", formats)
        if np.isfinite(np.asarray(frame[value], float)).sum() >= len(inputs) + 2:
            files += save_figure(sensitivity_figure(frame, inputs, value),
                                 out_dir / f"sensitivity_{value}", formats)
    return [os.fspath(f) for f in files]
