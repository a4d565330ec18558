"""Cross-check of the whole 3D model against Carter's linear theory.

With a tangential *damper* c_T = f11 / V in place of the tangential spring
(eps_T -> small), the contact law is viscous: f_t = -c_T v_slip = -f11 v_slip / V,
which is Kalker's linear creep law with f11 = f22 = c_T V.  The nonlinear 3D
wheelset (contact geometry, rolling kinematics, free spin, gyroscopic terms,
gravitational stiffness of the circular rails) must then hunt like Carter's
wheelset with f22 = f11 and the lateral gravitational stiffness k_g measured on
the settled 3D model.  Measured: growth 0.0702 / 0.0734 1/s at dt = 2e-4 / 1e-4 s
(Richardson 0.0766) vs 0.0834 1/s; period 0.7059 vs 0.7081 s.  The residual
differences are terms Carter's 2-DOF model leaves out: the equivalent conicity of
a cone on a 0.04 m circle (~1.0067 gamma: period -0.34 %), the yaw gravitational
stiffness and the free spin.
"""

import math

import pytest

from railstab.analysis.studies import ws_model
from railstab.dynamics.simulation import build_model, simulate, static_equilibrium
from railstab.linear import eigen_analysis


@pytest.mark.slow
def test_viscous_tangential_law_reproduces_carters_hunting():
    ws, nl = ws_model("WS02", duration=5.0)
    damping = ws.f11 / nl.speed
    nl = nl.replace(tangential_penalty=1e4, tangential_damping=damping, initial_lateral_offset=0.002)
    sigma, period = [], []
    for dt in (2e-4, 1e-4):
        result = simulate(ws, nl.replace(time_step=dt))
        assert result.status.value == "completed"
        assert (result.column("left_tread_stick") == 1.0).all()  # linear regime, no saturation
        metrics = result.metrics()
        sigma.append(metrics.growth_rate)
        period.append(metrics.period)
    extrapolated = 2 * sigma[1] - sigma[0]
    eq = static_equilibrium(build_model(ws, nl), lateral=0.002)
    k_g = -eq.residual_lateral_force / 0.002
    assert 2.5e4 < k_g < 4e4  # ~32 kN/m: normal-force tilt and load transfer on circular rails
    carter = ws.replace(f22=ws.f11, lateral_stiffness=k_g)
    lam = max((m.eigenvalue for m in eigen_analysis(carter, nl.speed).modes), key=lambda z: z.real)
    assert extrapolated == pytest.approx(lam.real, rel=0.15)
    assert period[1] == pytest.approx(2 * math.pi / lam.imag, rel=0.005)
