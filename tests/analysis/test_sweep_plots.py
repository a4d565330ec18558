"""Sensitivity measures (against closed forms) and the sweep figures."""

import math
import os

import numpy as np
import pandas as pd
import pytest

from railstab.analysis.sweep import plot_roles, run_sweep
from railstab.analysis.sweep.sensitivity import output_summary, sensitivities
from railstab.errors import RailstabInputError
from railstab.report.sweep_plots import map_grid, stability_map_figure, write_sweep_plots


def test_src_of_a_linear_model_is_its_variance_share():
    # Y = 3 X1 - 2 X2 + 0 X3, X uniform on [0, 1] and [0, 2], X3 normal: exactly linear, so
    # SRC_i = b_i sigma_i / sigma_Y with the sample sigmas and R^2 = 1 (Saltelli et al. 2008, §1.2.3).
    rng = np.random.default_rng(0)
    frame = pd.DataFrame({"x1": rng.random(4000), "x2": 2 * rng.random(4000), "x3": rng.standard_normal(4000)})
    frame["y"] = 3 * frame.x1 - 2 * frame.x2
    result = sensitivities(frame, ["x1", "x2", "x3"], "y")
    sigma = frame.std(ddof=0)
    np.testing.assert_allclose(result.src, [3 * sigma.x1 / sigma.y, -2 * sigma.x2 / sigma.y, 0.0], atol=1e-12)
    assert result.r_squared == pytest.approx(1.0, abs=1e-12)
    assert np.sum(result.src[:2] ** 2) == pytest.approx(1.0, abs=0.02)  # independent inputs
    assert abs(result.spearman[2]) < 0.05


def test_spearman_sees_monotonic_nonlinear_dependence():
    x = np.linspace(0.1, 3.0, 200)
    frame = pd.DataFrame({"x": x, "z": np.cos(7 * x), "y": np.exp(4 * x)})
    result = sensitivities(frame, ["x", "z"], "y")
    assert result.spearman[0] == pytest.approx(1.0)
    assert result.r_squared < 1.0


def test_nan_outputs_are_left_out_and_counted():
    frame = pd.DataFrame({"x": np.arange(10.0), "y": [np.nan, *np.arange(9.0)]})
    result = sensitivities(frame, ["x"], "y")
    assert (result.used, result.left_out) == (9, 1)
    summary = output_summary(frame.y)
    assert summary["without_value"] == 1 and summary["p50"] == 4.0
    with pytest.raises(RailstabInputError, match="varying"):
        sensitivities(frame.assign(x=1.0), ["x"], "y")


def test_figures_for_grid_and_monte_carlo_sweeps(tmp_path):
    grid = run_sweep(params=["yaw_stiffness=0.5e6:5e6:12", "conicity=0.05:0.4:10", "lateral_stiffness=1e5,3e5"])
    roles = plot_roles(grid.plan.designs.definition())
    assert roles == (["yaw_stiffness", "conicity", "lateral_stiffness"], [])
    files = write_sweep_plots(grid.frame, *roles, tmp_path)
    assert [p.rsplit("/", 1)[1] for p in files] == ["stability_map_yaw_stiffness_conicity.png"]
    mc = run_sweep(params=["conicity=uniform(0.08,0.3)", "yaw_stiffness=lognormal(2.5e6,0.2)"], samples=500)
    files = write_sweep_plots(mc.frame, *plot_roles(mc.plan.designs.definition()), tmp_path)
    assert len(files) == 2
    for path in files:
        with open(path, "rb") as handle:
            assert handle.read(8) == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(RailstabInputError, match="--value"):
        write_sweep_plots(mc.frame, [], ["conicity"], tmp_path, value="growth")


def test_stability_map_shows_the_lowest_value_over_other_parameters():
    frame = pd.DataFrame({"a": [1.0, 1, 2, 2] * 2, "b": [1.0, 2, 1, 2] * 2, "c": [0.0] * 4 + [1.0] * 4,
                          "v": [5.0, 6, 7, 8, 1, 9, math.nan, 9]})
    xs, ys, z = map_grid(frame, "a", "b", "v")
    assert list(xs) == [1.0, 2.0] and list(ys) == [1.0, 2.0]
    np.testing.assert_array_equal(z, [[1.0, 7.0], [6.0, 8.0]])  # z[b, a]; NaN skipped by min
    fig = stability_map_figure(frame, "a", "b", "v")
    assert "lowest of 2" in fig.axes[0].get_title()


def test_the_mode_map_names_the_mode_of_each_points_worst_design(tmp_path):
    """At each grid point the mode of the design the stability map shows (the lowest value over the
    other parameter), "" where no design has one; written beside the stability map only where the
    modes differ."""
    from railstab.report.sweep_plots import mode_grid

    frame = pd.DataFrame({"a": [1.0, 1, 2, 2] * 2, "b": [1.0, 2, 1, 2] * 2, "c": [0.0] * 4 + [1.0] * 4,
                          "critical_speed_m_s": [5.0, 6, 7, math.nan, 1, 9, 8, math.nan],
                          "unstable_mode": ["bogie hunting", "car-body hunting", "bogie hunting", "",
                                            "wheelset hunting", "bogie hunting", "car-body hunting", ""]})
    xs, ys, names = mode_grid(frame, "a", "b", "critical_speed_m_s")
    assert list(xs) == [1.0, 2.0] and list(ys) == [1.0, 2.0]
    assert names.tolist() == [["wheelset hunting", "bogie hunting"], ["car-body hunting", ""]]  # [b, a]
    files = write_sweep_plots(frame, ["a", "b"], [], tmp_path)
    names_written = [os.path.basename(f) for f in files]
    assert "mode_map_a_b.png" in names_written and "stability_map_a_b.png" in names_written
    one_mode = frame.assign(unstable_mode="bogie hunting")
    assert [os.path.basename(f) for f in write_sweep_plots(one_mode, ["a", "b"], [], tmp_path / "one")] == [
        "stability_map_a_b.png"]
