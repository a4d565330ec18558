"""The one range syntax: a:b:n counts points, a step is written a:b:step=s, in every option taking a range."""

from __future__ import annotations

import numpy as np
import pytest

from railstab.analysis.sweep.designs import parse_grid
from railstab.cli.bifurcation import parse_speeds
from railstab.errors import RailstabInputError
from railstab.params.ranges import parse_range


def test_a_count_includes_both_ends():
    assert np.array_equal(parse_range("1:2:3", "--x").values(), [1.0, 1.5, 2.0])
    assert np.allclose(parse_range("1:100:3:log", "--x").values(), [1.0, 10.0, 100.0])


def test_a_step_runs_from_a_up_to_b():
    rng = parse_range("1:2:step=0.4", "--x")
    assert np.allclose(rng.values(), [1.0, 1.4, 1.8]) and rng.spacing == 0.4


@pytest.mark.parametrize(("text", "reason"), [
    ("1:2:0.5", "integer number of points"),  # a step written in the place of a count
    ("1:2:1", "n >= 2"),
    ("1:2:step=0", "s > 0"),
    ("1:2:step=-1", "s > 0"),
    ("1:2:step=1:log", "no :log"),
    ("0:1e308:step=1e-300", "finite number of points"),
    ("2:1:3", "b >= a"),
    ("1:2", "a:b:n"),
])
def test_the_other_forms_are_refused_with_the_reason(text, reason):
    with pytest.raises(RailstabInputError, match=reason) as info:
        parse_range(text, "--x")
    assert info.value.field == "--x"


def test_sweep_param_takes_both_forms():
    assert np.array_equal(parse_grid("yaw_stiffness", "1e6:3e6:3").values, [1e6, 2e6, 3e6])
    assert np.allclose(parse_grid("yaw_stiffness", "1e6:3e6:step=1e6").values, [1e6, 2e6, 3e6])
    with pytest.raises(RailstabInputError, match="step="):
        parse_grid("yaw_stiffness", "1e6:3e6:0.5")


def test_bifurcation_speeds_take_both_forms():
    assert parse_speeds("40:90:51") == (40.0, 90.0, 1.0)
    assert parse_speeds("40:90:step=1") == (40.0, 90.0, 1.0)
    for old_step_form in ("40:90:1", "40:90:2"):  # one or two speeds: a step written as a count
        with pytest.raises(RailstabInputError, match="step="):
            parse_speeds(old_step_form)
