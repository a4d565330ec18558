"""Suspension elements and the creep tangential law of the 3D wheelset (issue 5)."""

import math

import numpy as np
import pytest

from railstab.analysis.studies import ws_model
from railstab.contact.kernels import layout as L
from railstab.dynamics import events as E
from railstab.dynamics import kernel as K
from railstab.dynamics import outputs as O
from railstab.dynamics.metrics import response_metrics
from railstab.dynamics.params import NonlinearParams
from railstab.dynamics.rotation import matrix_from_yaw_roll_spin
from railstab.dynamics.simulation import _static_wrench, build_model, make_state, simulate, static_equilibrium
from railstab.errors import RailstabInputError
from railstab.params import load_config


@pytest.fixture(scope="module")
def table1():
    return load_config("table1").wheelset


def _free_flight(wheelset, nonlinear, y0=0.0, yaw0=0.0, duration=2.0, system=None, z_offset=0.0, roll0=0.0):
    """Wheelset 0.2 m above the rails (no contact), no gravity: only the suspension acts."""
    system = system or build_model(wheelset, nonlinear)
    system.model[K.M_LOAD] = system.model[K.M_GRAVITY] = 0.0
    state = make_state((0.0, y0, wheelset.rolling_radius + 0.2 + z_offset), yaw0, roll0, 0.0, system.model, 1.0)
    contacts = system.fresh_contact_state()
    args = (system.pairs, system.track, contacts, K.Wrench(np.zeros(3), np.zeros(3)))
    K.total_wrench(state, system.model, *args)
    n = int(round(duration / nonlinear.time_step))
    rows = np.full((n + 1, O.N_COLUMNS), np.nan)
    K.run_steps(state, system.model, *args, n, K.Log(rows, 0, 1, np.zeros(E.N_EVENTS), np.full(E.N_EVENTS, -1.0)))
    rows = rows[:n]
    assert contacts.status[0] == contacts.status[2] == L.SEPARATED and np.all(rows[:, O.COLUMN_INDEX["left_tread_normal_force_N"]] == 0)
    return rows[:, O.COLUMN_INDEX["time_s"]], rows


def _column(rows, name):
    return rows[:, O.COLUMN_INDEX[name]]


def test_lateral_spring_damper_is_a_damped_oscillator(table1):
    """m y'' + c_y y' + k_y y = 0: omega_d = sqrt(k/m - (c/2m)^2), decay c/(2m) (closed form)."""
    c_y = 2.0e3
    nl = NonlinearParams(lateral_damping=c_y, time_step=1e-4, flange_clearance=0.03)
    time, rows = _free_flight(table1, nl, y0=0.005)
    m, k = table1.mass, table1.lateral_stiffness
    decay = c_y / (2.0 * m)
    omega_d = math.sqrt(k / m - decay**2)
    exact = 0.005 * np.exp(-decay * time) * (np.cos(omega_d * time) + decay / omega_d * np.sin(omega_d * time))
    # velocity Verlet with a velocity-dependent force lagging half a step: O(h) phase error
    assert np.max(np.abs(_column(rows, "lateral_m") - exact)) < 2e-3 * 0.005
    metrics = response_metrics(time, _column(rows, "lateral_m"))
    assert metrics.period == pytest.approx(2.0 * math.pi / omega_d, rel=1e-4)
    assert metrics.growth_rate == pytest.approx(-decay, rel=1e-2)


def test_yaw_spring_natural_frequency(table1):
    """I_z psi'' + k_psi psi = 0: period 2 pi sqrt(I_z / k_psi) (closed form)."""
    nl = NonlinearParams(time_step=1e-4, flange_clearance=0.03)
    time, rows = _free_flight(table1, nl, yaw0=0.002, duration=0.5)
    metrics = response_metrics(time, _column(rows, "yaw_rad"))
    assert metrics.period == pytest.approx(2.0 * math.pi * math.sqrt(table1.yaw_inertia / table1.yaw_stiffness),
                                           rel=1e-5)
    assert np.max(np.abs(_column(rows, "yaw_rad"))) == pytest.approx(0.002, rel=1e-6)


def _bump_stop_period(m, k, kb, clearance, amplitude):
    """Period of the piecewise-linear oscillator released at rest from y = A > c_b."""
    w1, w2 = math.sqrt(k / m), math.sqrt((k + kb) / m)
    y_e = kb * clearance / (k + kb)  # centre of the stiff branch
    t_stiff = math.acos((clearance - y_e) / (amplitude - y_e)) / w2
    v_c = (amplitude - y_e) * w2 * math.sin(w2 * t_stiff)  # speed at y = c_b
    t_soft = math.atan2(clearance * w1, v_c) / w1  # from y = c_b to 0 on the soft branch
    return 4.0 * (t_stiff + t_soft)


def test_bump_stop_piecewise_linear_period(table1):
    """Lateral spring plus a bump stop beyond c_b: the period of the piecewise-linear oscillator."""
    nl = NonlinearParams(bump_stop_clearance=0.004, bump_stop_stiffness=2.0e6, time_step=1e-4,
                         flange_clearance=0.03)
    time, rows = _free_flight(table1, nl, y0=0.008)
    metrics = response_metrics(time, _column(rows, "lateral_m"))
    expected = _bump_stop_period(table1.mass, table1.lateral_stiffness, 2.0e6, 0.004, 0.008)
    assert metrics.period == pytest.approx(expected, rel=1e-4)
    assert expected < 2.0 * math.pi * math.sqrt(table1.mass / table1.lateral_stiffness)  # the stop acts


@pytest.mark.parametrize("yaw,roll,rates", [(0.01, 0.002, (0.3, -0.7, 33.0)), (-0.2, 0.1, (1.0, 2.0, -5.0))])
def test_yaw_rate_from_angular_velocity(yaw, roll, rates):
    """psi' of Q = Rz Rx Ry from omega, against a central difference of the angles (spin included)."""
    h = 1e-6
    spin = 0.4
    q = lambda t: matrix_from_yaw_roll_spin(yaw + rates[0] * t, roll + rates[1] * t, spin + rates[2] * t)  # noqa
    dq = (q(h) - q(-h)) / (2.0 * h)
    w = dq @ q(0.0).T
    omega = np.array([w[2, 1], w[0, 2], w[1, 0]])
    assert K.yaw_rate(q(0.0), omega) == pytest.approx(rates[0], rel=1e-7)


def test_new_fields_validated():
    with pytest.raises(RailstabInputError, match="nonlinear.lateral_damping"):
        NonlinearParams(lateral_damping=-1.0)
    with pytest.raises(RailstabInputError, match="nonlinear.tangential_law"):
        NonlinearParams(tangential_law="viscous")
    with pytest.raises(RailstabInputError, match="nonlinear.creep_law"):
        NonlinearParams(creep_law="kalker-ish")
    with pytest.raises(RailstabInputError, match="nonlinear.creep_coefficients"):
        NonlinearParams(creep_coefficients="table")
    assert NonlinearParams(creep_law="she").creep_law == "shen_hedrick_elkins"


def test_ws_models_have_no_suspension_and_the_penalty_law():
    for name in ("WS01", "WS02", "WS03", "WS04"):
        ws, nl = ws_model(name)
        assert ws.lateral_stiffness == ws.yaw_stiffness == 0.0
        assert nl.tangential_law == "coulomb_penalty"
        assert nl.lateral_damping == nl.yaw_damping == nl.bump_stop_stiffness == 0.0


@pytest.fixture(scope="module")
def small_creep_runs(table1):
    """0.4 s at 40 m/s from y0 = 0.1 mm: creepages ~3e-5, i.e. ~2 % of the saturation mu N / f11."""
    _, nl = ws_model("WS02")
    nl = nl.replace(tangential_law="creep", speed=40.0, initial_lateral_offset=1e-4, duration=0.4,
                    normal_damping=2e4, output_step=1e-3)
    return {law: simulate(table1, nl.replace(creep_law=law)) for law in
            ("linear", "shen_hedrick_elkins", "polach", "fastsim")}


@pytest.mark.parametrize("law", ["shen_hedrick_elkins", "fastsim"])
def test_each_creep_law_is_linear_at_small_creepage(small_creep_runs, law):
    """The laws' small-creepage slope is Kalker's f11, f22: the 3D responses coincide.

    Tolerance: the laws' own nonlinearity at u = f xi/(mu N) ~ 0.02 (SHE:
    1 - u/3, ~0.7 %) and FASTSIM's 20 x 20 discretisation (~1 % on the slope).
    Polach is not in this list: its combined creepage xi_y + phi a takes the
    spin of the tilted contact (phi = sin(delta0)/r0 = 0.26 1/m, a = 7 mm:
    1.8e-3, as large as the saturation creepage mu N / f22 = 2e-3) whatever
    f23, so on this conical tread it is never in its linear range (test below).
    """
    ref, run = small_creep_runs["linear"], small_creep_runs[law]
    assert ref.status.value == run.status.value == "completed"
    scale = np.max(np.abs(ref.lateral))
    assert np.max(np.abs(run.lateral - ref.lateral)) < 0.01 * scale
    lateral_force = lambda r: r.column("left_tread_tangential_force_y_N")  # noqa: E731
    assert np.max(np.abs(lateral_force(run) - lateral_force(ref))) < 0.03 * np.max(np.abs(lateral_force(ref)))


def test_polach_saturates_by_the_spin_of_the_tilted_contact(small_creep_runs):
    """Polach's creep force is below the linear law's at the same small xi (spin share),
    by more than the 1 % within which SHE and FASTSIM follow the linear law."""
    ref, run = small_creep_runs["linear"], small_creep_runs["polach"]
    force = lambda r: np.max(np.abs(r.column("left_tread_tangential_force_x_N")[50:]))  # noqa: E731
    assert force(run) < 0.97 * force(ref)


def test_creep_law_pure_rolling_centred(table1):
    """Centred, yaw 0, spin V/r(0): no creepage, so no tangential force and no lateral motion."""
    _, nl = ws_model("WS02")
    result = simulate(table1, nl.replace(tangential_law="creep", initial_lateral_offset=0.0, duration=0.1,
                                         normal_damping=2e4, speed=40.0))
    assert result.status.value == "completed"
    assert np.max(np.abs(result.lateral)) < 1e-9


def test_vertical_and_roll_springs_natural_frequencies(table1):
    """Free flight on vertical and roll springs: periods 2 pi sqrt(m/k_z), 2 pi sqrt(I_x/k_phi)."""
    k_z, k_phi = 1.0e6, 5.0e5
    nl = NonlinearParams(vertical_stiffness=k_z, roll_stiffness=k_phi, time_step=1e-4, flange_clearance=0.03)
    system = build_model(table1, nl)
    z_frame = system.model[K.M_Z_FRAME]
    assert z_frame == pytest.approx(static_equilibrium(build_model(table1, nl.replace(vertical_stiffness=0.0)),
                                                       0.0).vertical, abs=1e-12)
    system.model[K.M_Z_FRAME] = table1.rolling_radius + 0.2  # spring unloaded in the air
    time, rows = _free_flight(table1, nl, duration=1.0, system=system, z_offset=0.003, roll0=0.004)
    vertical = response_metrics(time, _column(rows, "vertical_m") - system.model[K.M_Z_FRAME])
    assert vertical.period == pytest.approx(2.0 * math.pi * math.sqrt(table1.mass / k_z), rel=1e-4)
    roll = response_metrics(time, _column(rows, "roll_rad"))
    assert roll.period == pytest.approx(2.0 * math.pi * math.sqrt(table1.roll_inertia / k_phi), rel=1e-4)


def test_roll_spring_enters_the_static_equilibrium():
    """Settled at y = 10 mm with a roll spring: the contacts' roll moment equals k_phi phi and
    the vertical contact force the weight (the spring is unloaded at the centred height)."""
    ws, nl = ws_model("WS02")
    k_phi = 2.0e6
    base = static_equilibrium(build_model(ws, nl), 0.01)
    eq = static_equilibrium(build_model(ws, nl.replace(roll_stiffness=k_phi, vertical_stiffness=1e6)), 0.01)
    assert eq.converged
    assert abs(eq.roll) < abs(base.roll)  # the spring holds the wheelset back
    system = build_model(ws, nl.replace(roll_stiffness=k_phi, vertical_stiffness=1e6))
    _, torque, _, _ = _static_wrench(system, eq.vertical, eq.roll, 0.01, 0.0)
    assert torque[0] == pytest.approx(k_phi * eq.roll, rel=1e-6)
    z_frame = system.model[K.M_Z_FRAME]
    weight = nl.vertical_load + ws.mass * nl.gravity
    assert eq.vertical_contact_force == pytest.approx(weight + 1e6 * (eq.vertical - z_frame), rel=1e-9)
