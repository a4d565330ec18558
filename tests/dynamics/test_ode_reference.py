"""The compiled Verlet loop against a second integrator of the same model.

:mod:`railstab.dynamics.ode_reference` writes the wheelset with the rate form of
the Coulomb-penalty law and integrates it with solve_ivp (DOP853, rtol 1e-9:
3e-13 m from rtol 1e-11).  Measured (WS02, 1 s): max |y_Verlet - y_ODE| =
5.70e-6, 1.42e-6, 3.57e-7, 8.96e-8 m at dt = 5e-4 ... 6.25e-5 s, ratios 4.00,
3.99, 3.98: the kernel converges to the ODE solution at second order.
"""

import math

import numpy as np
import pytest

from railstab.analysis.studies import ws_model
from railstab.dynamics.ode_reference import integrate_rate_form, lateral_difference
from railstab.dynamics.simulation import build_model, run_from, static_equilibrium
from railstab.errors import RailstabInputError


@pytest.fixture(scope="module")
def ws02():
    ws, nl = ws_model("WS02", duration=1.0)
    system = build_model(ws, nl)
    equilibrium = static_equilibrium(system, nl.initial_lateral_offset, 0.0)
    return ws, nl, system, equilibrium


def test_verlet_converges_to_the_rate_form_at_second_order(ws02):
    ws, nl, system, equilibrium = ws02
    ode = integrate_rate_form(system, equilibrium, nl.duration)
    assert ode.success and ode.orthogonality_error < 1e-12
    errors = []
    for dt in (5e-4, 2.5e-4, 1.25e-4):
        result = run_from(build_model(ws, nl.replace(time_step=dt, output_step=1e-3)), equilibrium)
        assert result.status.value == "completed"
        errors.append(lateral_difference(result, ode))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert orders == pytest.approx([2.0, 2.0], abs=0.1)
    assert errors[-1] < 1e-6  # 1e-4 of the 10 mm amplitude
    assert np.max(np.abs(ode.lateral)) == pytest.approx(0.01, rel=0.05)  # a neutral oscillation


def test_rate_form_is_for_the_coulomb_penalty_law():
    ws, nl = ws_model("WS02", duration=0.1, tangential_law="creep")
    system = build_model(ws, nl)
    with pytest.raises(RailstabInputError, match="tangential_law"):
        integrate_rate_form(system, None, 0.1)
