"""Shared fixtures of the profile tests: the WS02 wheelset and S1002 / 60E1 tracks."""

import pytest

from railstab.dynamics.params import nonlinear_params_from_config
from railstab.params import load_config
from railstab.profiles import WheelsetTrack, rail_60e1_profile, s1002_profile


@pytest.fixture(scope="session")
def ws02():
    """(WheelsetParams, NonlinearParams) of the WS02 preset."""
    config = load_config("ws02")
    return config.wheelset, nonlinear_params_from_config(config)


@pytest.fixture(scope="session")
def make_track():
    """make_track(wheelset, inclination): S1002 on 60E1 at the wheelset's rolling radius."""
    def build(wheelset, inclination):
        return WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=wheelset.rolling_radius,
                             rail_inclination=inclination)
    return build
