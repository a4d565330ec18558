"""The ramp-down's one-line summary says where the hunting vanishes, or why it cannot."""

import numpy as np

from railstab.analysis.bifurcation import RampDown

SPEEDS = np.array([60.0, 59.0, 58.0, 57.0])


def _ramp(amplitudes):
    return RampDown(parameters=SPEEDS, amplitudes=np.array(amplitudes), decay=np.ones(4), threshold=1e-4)


def test_vanishing_speed_is_the_midpoint_of_the_last_hunting_and_first_quiet_speeds():
    assert _ramp([5e-3, 5e-3, 5e-3, 0.0]).describe() == "hunting vanishes at 57.50 m/s"


def test_hunting_down_to_the_lowest_speed_asks_for_a_lower_range():
    text = _ramp([5e-3] * 4).describe()
    assert "persists down to the ramp's lowest speed, 57.00 m/s" in text
    assert np.isnan(_ramp([5e-3] * 4).vanishing_parameter)


def test_no_hunting_at_all():
    assert _ramp([0.0] * 4).describe() == "no sustained hunting at any speed of the ramp"
