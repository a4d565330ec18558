"""Nonlinear-model parameters (validation, presets) and the wheel/rail geometry."""

import math

import numpy as np
import pytest

from railstab.dynamics.params import NonlinearParams, nonlinear_params_from_config
from railstab.dynamics.wheel_geometry import wheel_geometry
from railstab.errors import RailstabInputError
from railstab.params import WheelsetParams, load_config


@pytest.mark.parametrize("name, eps_t", [("ws01", 1e7), ("ws02", 1e8), ("ws03", 1e9), ("ws04", 3.6e7)])
def test_presets_are_table2(name, eps_t):
    # paper Table 2 and §4.2: eps_N = 1e8 N/m, V = 15 m/s, mu = 0.3, 78480 N, y0 = 0.01 m
    config = load_config(name)
    params = nonlinear_params_from_config(config)
    assert params.tangential_penalty == eps_t
    assert (params.normal_penalty, params.speed, params.friction_coefficient) == (1e8, 15.0, 0.3)
    assert (params.vertical_load, params.initial_lateral_offset) == (78480.0, 0.01)
    assert params.model == name.upper()
    ws = config.wheelset
    assert (ws.lateral_stiffness, ws.yaw_stiffness) == (0.0, 0.0)
    assert (ws.mass, ws.roll_inertia, ws.spin_inertia, ws.yaw_inertia) == (1250.0, 700.0, 115.0, 700.0)


@pytest.mark.parametrize("field, value", [
    ("tangential_penalty", -1.0), ("normal_penalty", 0.0), ("speed", "fast"), ("time_step", 0.1),
    ("friction_coefficient", float("nan")), ("stop_on", ["landing"]), ("stop_on", "derailment"),
])
def test_bad_values_name_the_field(field, value):
    with pytest.raises(RailstabInputError, match=field):
        NonlinearParams().replace(**{field: value})


def test_unknown_field_suggests_the_closest():
    with pytest.raises(RailstabInputError, match="tangential_penalty"):
        NonlinearParams.from_dict({"tangential_penalti": 1e7})


def test_symbol_alias_and_output_step_check():
    assert NonlinearParams().replace(epsilon_T=5e7).tangential_penalty == 5e7
    with pytest.raises(RailstabInputError, match="output_step"):
        NonlinearParams(time_step=1e-3, output_step=1e-4)


def _distance_to_line(point, p0, p1):
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    rel = point - p0
    return abs(rel[0] * d[1] - rel[1] * d[0])


@pytest.mark.parametrize("clearance, angle", [(0.015, math.radians(70)), (0.008, math.radians(65)),
                                              (0.02, math.radians(75))])
def test_flank_touches_the_rail_at_the_clearance(clearance, angle):
    """Profile-plane check: the rail circle touches tread and flank lines when the wheel
    is displaced by the clearance (independent of the closed form: distances to lines)."""
    ws = WheelsetParams()
    nl = NonlinearParams(flange_clearance=clearance, flange_angle=angle)
    geo = wheel_geometry(ws, nl)
    radius = nl.rail_radius
    tread0, tread1 = np.array(geo.tread[:2]), np.array(geo.tread[2:])
    flank0, flank1 = np.array(geo.flank[:2]), np.array(geo.flank[2:])
    # wheel coordinates (a, rho below the axle): rail centre at a = y_c - c, and at the
    # radius-below-axle that keeps it R from the (infinite) tread line
    centre_a = geo.rail_centre_y - clearance
    # find the depth b (as "radius" coordinate) at which the distance to the tread line is R
    depths = np.linspace(0.40, 0.52, 200001)
    dist = np.array([_distance_to_line(np.array([centre_a, b]), tread0, tread1) for b in depths[::1000]])
    b_guess = depths[::1000][np.argmin(np.abs(dist - radius) + (depths[::1000] < tread0[1]) * 1.0)]
    fine = depths[np.abs(depths - b_guess) < 0.002]
    dist = np.array([_distance_to_line(np.array([centre_a, b]), tread0, tread1) for b in fine])
    b = fine[np.argmin(np.abs(dist - radius))]
    assert _distance_to_line(np.array([centre_a, b]), flank0, flank1) == pytest.approx(radius, abs=2e-6)


def test_nominal_contact_point_geometry():
    ws, nl = WheelsetParams(), NonlinearParams()
    geo = wheel_geometry(ws, nl)
    delta = math.atan(0.1174)
    # the circle's top-inner point at angle delta from the crown is l from the centre line, z = 0
    point = np.array([geo.rail_centre_y - nl.rail_radius * math.sin(delta),
                      geo.rail_centre_z + nl.rail_radius * math.cos(delta)])
    np.testing.assert_allclose(point, [0.7452, 0.0], atol=1e-15)
    assert geo.flank.rho0 == pytest.approx(0.45 + 0.028)
    assert geo.tread.a1 == pytest.approx(0.7452 + 0.065)
