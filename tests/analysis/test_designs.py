"""Design spaces: grids, lists, CSV tables, Monte Carlo and Latin hypercube samples."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from railstab.analysis.sweep.designs import (
    RANDOM_BLOCK,
    design_space,
    parse_distribution,
    parse_grid,
    read_design_table,
    truncnorm_ppf,
)
from railstab.errors import RailstabInputError


def test_grid_axis_is_linspace_and_geomspace():
    assert np.array_equal(parse_grid("yaw_stiffness", "0.5e6:5e6:50").values, np.linspace(0.5e6, 5e6, 50))
    assert np.array_equal(parse_grid("yaw_stiffness", "1e5:1e7:3:log").values, [1e5, 1e6, 1e7])
    assert np.array_equal(parse_grid("conicity", "0.1,0.2,0.3").values, [0.1, 0.2, 0.3])
    assert np.array_equal(parse_grid("conicity", "0.2").values, [0.2])
    assert np.array_equal(parse_grid("conicity", "0.2:0.2:1").values, [0.2])


@pytest.mark.parametrize("text, words", [
    ("1:2:0", "n >= 1"),
    ("1:2:-3", "n >= 1"),
    ("1:2:2.5", "integer"),
    ("2:1:5", "b >= a"),
    ("1:2:1", "n >= 2"),
    ("1:2", "a:b:n"),
    ("1:2:3:lin", "a:b:n"),
    ("0:1:3:log", "a > 0"),
    ("a:b:3", "number"),
    ("inf:1:3", "finite"),
])
def test_malformed_ranges_are_input_errors(text, words):
    with pytest.raises(RailstabInputError, match=words):
        parse_grid("conicity", text)


def test_values_outside_the_field_range_are_named():
    with pytest.raises(RailstabInputError, match=r"conicity.*>= 0"):
        parse_grid("conicity", "-0.1:0.3:5")
    with pytest.raises(RailstabInputError, match="mass"):
        design_space(["mass=0,1250"])


def test_unknown_names_suggest_the_closest():
    with pytest.raises(RailstabInputError, match="did you mean 'yaw_stiffness'"):
        design_space(["yaw_stifness=1e6:2e6:3"])
    with pytest.raises(RailstabInputError, match="NAME=SPEC"):
        design_space(["yaw_stiffness"])


def test_symbols_map_to_field_names_and_repeats_are_rejected():
    space = design_space(["k_psi=1e6:2e6:3", "lambda0=0.1,0.2"])
    assert space.names == ["yaw_stiffness", "conicity"]
    with pytest.raises(RailstabInputError, match="varied once"):
        design_space(["k_psi=1e6:2e6:3", "yaw_stiffness=1e6"])


def test_product_is_c_ordered_first_factor_slowest():
    space = design_space(["yaw_stiffness=1e6:3e6:3", "conicity=0.1,0.2"])
    rows = space.rows(0, space.size)
    assert space.size == 6
    assert list(rows["yaw_stiffness"]) == [1e6, 1e6, 2e6, 2e6, 3e6, 3e6]
    assert list(rows["conicity"]) == [0.1, 0.2] * 3


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 59), st.integers(0, 60))
def test_any_slice_equals_the_slice_of_the_whole(start, length):
    space = design_space(["yaw_stiffness=1e6:3e6:3", "conicity=0.1,0.2",
                          "f22=lognormal(6.79e6,0.1)", "lateral_stiffness=uniform(1e5,3e5)"], samples=10, seed=7)
    whole = space.rows(0, space.size)
    part = space.rows(start, start + length)
    for name in space.names:
        assert np.array_equal(part[name], whole[name][start:start + length])


def test_monte_carlo_is_reproducible_and_blockwise():
    space = design_space(["conicity=uniform(0.1,0.2)"], samples=RANDOM_BLOCK + 1000, seed=3)
    whole = space.rows(0, space.size)["conicity"]
    again = design_space(["conicity=uniform(0.1,0.2)"], samples=RANDOM_BLOCK + 1000, seed=3)
    straddling = again.rows(RANDOM_BLOCK - 5, RANDOM_BLOCK + 5)["conicity"]
    assert np.array_equal(straddling, whole[RANDOM_BLOCK - 5:RANDOM_BLOCK + 5])
    other_seed = design_space(["conicity=uniform(0.1,0.2)"], samples=100, seed=4).rows(0, 100)["conicity"]
    assert not np.array_equal(other_seed, whole[:100])


# Closed-form moments (Johnson, Kotz & Balakrishnan, Continuous Univariate
# Distributions vol. 1, 2nd ed., 1994: truncated normal eq. (13.134), lognormal
# eq. (14.8)); the sample mean of n draws is within 5 standard errors with
# probability 1 - 6e-7.
def _truncnorm_moments(mean, std, low, high):
    a, b = (low - mean) / std, (high - mean) / std
    z = stats.norm.cdf(b) - stats.norm.cdf(a)
    shift = (stats.norm.pdf(a) - stats.norm.pdf(b)) / z
    var = std**2 * (1 + (a * stats.norm.pdf(a) - b * stats.norm.pdf(b)) / z - shift**2)
    return mean + std * shift, math.sqrt(var)


@pytest.mark.parametrize("text, mean, std", [
    ("normal(2.5e6,1e5)", 2.5e6, 1e5),
    ("uniform(1e6,4e6)", 2.5e6, 3e6 / math.sqrt(12)),
    ("lognormal(2.5e6,0.2)", 2.5e6 * math.exp(0.02), 2.5e6 * math.sqrt((math.exp(0.04) - 1) * math.exp(0.04))),
    ("truncnorm(2.5e6,1e6,2e6,4e6)", *_truncnorm_moments(2.5e6, 1e6, 2e6, 4e6)),
])
@pytest.mark.parametrize("sampling", ["monte-carlo", "lhs"])
def test_sample_moments_match_the_distribution(text, mean, std, sampling):
    n = 20000
    values = design_space([f"yaw_stiffness={text}"], samples=n, sampling=sampling, seed=11).rows(0, n)["yaw_stiffness"]
    assert abs(values.mean() - mean) < 5 * std / math.sqrt(n)
    assert values.std(ddof=1) == pytest.approx(std, rel=0.05)
    if "truncnorm" in text:
        assert values.min() >= 2e6 and values.max() <= 4e6


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 300), st.integers(1, 4), st.integers(0, 2**31))
def test_latin_hypercube_has_one_sample_per_stratum(n, dims, seed):
    params = [f"{name}=uniform(0,1)" for name in ("conicity", "f23", "f33", "contact_angle_parameter")[:dims]]
    space = design_space(params, samples=n, sampling="lhs", seed=seed)
    rows = space.rows(0, n)
    for name in space.names:
        strata = np.floor(rows[name] * n).astype(int)
        assert np.array_equal(np.sort(strata), np.arange(n))


def test_bad_distributions_and_sample_sizes():
    with pytest.raises(RailstabInputError, match="probability 0.0013"):
        parse_distribution("conicity", "normal(0.15,0.05)")  # negative with probability Phi(-3)
    parse_distribution("yaw_stiffness", "normal(2.5e6,1e5)")  # negative with probability Phi(-25)
    with pytest.raises(RailstabInputError, match="spread"):
        parse_distribution("conicity", "truncnorm(0.15,0,0.1,0.2)")
    with pytest.raises(RailstabInputError, match="high > low"):
        parse_distribution("conicity", "uniform(0.2,0.1)")
    with pytest.raises(RailstabInputError, match=r"truncnorm\(mean, std, low, high\)"):
        parse_distribution("conicity", "truncnorm(0.15,0.01)")
    with pytest.raises(RailstabInputError, match="normal"):
        parse_distribution("conicity", "weibull(1,2)")
    with pytest.raises(RailstabInputError, match="--samples"):
        design_space(["conicity=uniform(0.1,0.2)"])
    with pytest.raises(RailstabInputError, match="--samples"):
        design_space(["conicity=0.1,0.2"], samples=10)
    with pytest.raises(RailstabInputError, match="--sampling"):
        design_space(["conicity=uniform(0.1,0.2)"], samples=10, sampling="sobol")


def test_design_table_from_csv(tmp_path):
    path = tmp_path / "designs.csv"
    path.write_text("# tolerances\nk_psi,conicity\n2.5e6,0.12\n3e6,0.2\n")
    table = read_design_table(path)
    assert table.names == ("yaw_stiffness", "conicity")
    space = design_space(["lateral_stiffness=1e5,2e5"], designs_csv=path)
    assert space.size == 4
    assert list(space.rows(0, 4)["conicity"]) == [0.12, 0.2, 0.12, 0.2]
    (tmp_path / "bad.csv").write_text("conicity,yaw_stiffness\n0.1\n")
    with pytest.raises(RailstabInputError, match="line 2"):
        read_design_table(tmp_path / "bad.csv")
    with pytest.raises(RailstabInputError, match="readable"):
        read_design_table(tmp_path / "missing.csv")


@pytest.mark.parametrize("a, b", [(-3.5, 5.0), (-1.0, 1.0), (-40.0, -38.0), (8.0, 9.0), (2.0, 30.0), (-0.5, 0.0)])
def test_truncnorm_ppf_equals_scipy(a, b):
    mean, std = 0.15, 0.02
    u = np.concatenate([np.linspace(1e-12, 1 - 1e-12, 1001), [0.5, 1e-300]])
    expected = stats.truncnorm(a, b, loc=mean, scale=std).ppf(u)
    # 1e-12 of the interval width: both sides work in double precision on the same formula's pieces
    np.testing.assert_allclose(truncnorm_ppf(u, mean, std, mean + a * std, mean + b * std), expected,
                               rtol=0, atol=1e-12 * (b - a) * std + 1e-15)
