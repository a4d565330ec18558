"""Velocity-dependent forces are second order in the time step too.

The kernel evaluates the forces at the new pose with the step-end velocities
predicted from the last forces (railstab.dynamics.kernel.run_steps).  The
ws-creep model's critical speed (creep forces proportional to the creepage
velocities) then converges at second order: measured 80.1418, 80.1391,
80.1385 m/s at dt = 2e-4, 1e-4, 5e-5 s (differences in ratio 3.9); with the
half-step velocity it was first order (80.40, 80.27, 80.20 m/s at 1e-4, 5e-5,
2.5e-5 s).
"""

import pytest

from railstab.analysis.linearisation import linearised_critical_speed
from railstab.dynamics.params import nonlinear_params_from_config
from railstab.params import load_config


@pytest.mark.slow
def test_creep_critical_speed_converges_at_second_order():
    config = load_config("ws-creep")
    nl = nonlinear_params_from_config(config)
    speeds = [linearised_critical_speed(config.wheelset, nl.replace(time_step=dt, output_step=max(dt, nl.output_step)),
                                        70.0, 95.0)[0] for dt in (2e-4, 1e-4, 5e-5)]
    ratio = (speeds[0] - speeds[1]) / (speeds[1] - speeds[2])
    assert 3.0 < ratio < 5.0  # 4 for second order, 2 for the half-step velocity's first order
    assert abs(speeds[2] - speeds[1]) < 2e-3  # [m/s]; first order gave 0.07 m/s per halving
