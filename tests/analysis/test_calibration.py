"""Calibration of the tangential penalty (WS04): recovery of a known epsilon_T."""

import math

import numpy as np
import pytest

from railstab.analysis.calibration import (
    calibrate_tangential_penalty,
    moving_average,
    response_misfit,
)
from railstab.analysis.studies import ws_model
from railstab.dynamics.simulation import simulate
from railstab.errors import RailstabInputError


@pytest.fixture(scope="module")
def short_ws04():
    return ws_model("WS04", duration=1.5, time_step=4e-4)


def test_recovers_a_known_penalty_from_a_synthetic_target(short_ws04):
    """Target = the model's own response at eps_T = 5e6 N/m (not on the scan grid)."""
    ws, nl = short_ws04
    truth = 5.0e6
    target = simulate(ws, nl.replace(tangential_penalty=truth))
    result = calibrate_tangential_penalty(ws, nl, target=(target.time, target.lateral),
                                          bounds=(1e6, 1e8), scan_points=7, filter_window=0.1)
    assert result.penalty == pytest.approx(truth, rel=1e-2)
    assert result.misfit < 1e-3 * result.target_rms
    assert not result.at_bound
    penalties = [c["penalty"] for c in result.curve]
    assert penalties == sorted(penalties) and len(penalties) >= 7


def test_misfit_of_a_run_against_itself_is_zero_and_grows_with_lost_time(short_ws04):
    ws, nl = short_ws04
    run = simulate(ws, nl.replace(duration=0.5))
    assert response_misfit(run, run.time, run.lateral, (0.0, 0.5), 0.015) == 0.0
    cut = simulate(ws, nl.replace(duration=0.25))
    lost = response_misfit(cut, run.time, run.lateral, (0.0, 0.5), 0.015)
    assert lost > 0.015 * math.sqrt(0.45)  # half the window charged |y| + clearance


def test_moving_average_keeps_a_constant_and_removes_ripple():
    t = np.arange(0.0, 2.0, 1e-3)
    np.testing.assert_allclose(moving_average(t, np.full(t.size, 3.0), 0.1), 3.0)
    ripple = np.sin(2 * math.pi * 20.0 * t)  # 2 periods per window
    inner = slice(100, -100)
    assert np.max(np.abs(moving_average(t, ripple, 0.1)[inner])) < 1e-2


@pytest.mark.parametrize("kwargs, field", [({"bounds": (1e8, 1e6)}, "bounds"),
                                           ({"window": (0.0, 99.0)}, "window"),
                                           ({"scan_points": 2}, "scan_points")])
def test_bad_calibration_input(short_ws04, kwargs, field):
    ws, nl = short_ws04
    with pytest.raises(RailstabInputError, match=field):
        calibrate_tangential_penalty(ws, nl, **kwargs)


@pytest.mark.slow
def test_a_viscous_tangential_law_can_be_calibrated_to_carter_a_penalty_cannot():
    """Against Carter's response (y0 = 2 mm, linear regime), calibrating c_T of a nearly
    spring-free tangential law finds a value of the order of f11/V and a small misfit;
    calibrating eps_T (the paper's WS04) leaves the misfit of a neutral oscillation."""
    ws, nl = ws_model("WS02", duration=3.0, time_step=2e-4)
    nl = nl.replace(initial_lateral_offset=0.002)
    viscous = calibrate_tangential_penalty(ws, nl.replace(tangential_penalty=1e4), bounds=(1e5, 3e6),
                                           scan_points=5, parameter="tangential_damping")
    assert 0.5 < viscous.penalty / (ws.f11 / nl.speed) < 1.0  # measured 0.70 over 4 s
    assert viscous.misfit < 0.1 * viscous.target_rms
    elastic = calibrate_tangential_penalty(ws, nl, bounds=(1e6, 1e9), scan_points=4)
    assert elastic.misfit > 2.0 * viscous.misfit
