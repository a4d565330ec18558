"""Real profiles in the nonlinear master-master wheelset (railstab.dynamics)."""

import numpy as np
import pytest

from railstab.dynamics import kernel as K
from railstab.dynamics.simulation import run_from
from railstab.params import load_config
from railstab.profiles import ContactTable, contact_geometry, integration_conicity
from railstab.errors import RailstabInputError
from railstab.dynamics.profiled import profiled_model, settle

MM = 1e-3


def test_static_equilibrium_tends_to_the_rigid_geometry(ws02, make_track):
    wheelset, nonlinear = ws02
    track = make_track(wheelset, 1 / 40)
    table = ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM)
    lateral = np.array([2.0, 3.0, -4.0]) * MM
    rigid = table.lookup(lateral).roll
    errors = {}
    for penalty in (1e8, 1e10):
        system = profiled_model(wheelset, nonlinear.replace(normal_penalty=penalty), track, table=table)
        equilibria = [settle(system, table, y) for y in lateral]
        assert all(eq.converged for eq in equilibria)
        roll = np.array([eq.roll for eq in equilibria])
        errors[penalty] = np.max(np.abs(roll - rigid) / np.abs(rigid))
        load = (nonlinear.vertical_load + wheelset.mass * nonlinear.gravity) / 2
        for eq in equilibria:  # one tread piece per wheel carries the wheelset, penetrated by ~ N / eps_N
            gaps = np.array(eq.gaps)
            treads = [np.nanmin(gaps[system.pairs_of(wheel, K.ROLE_TREAD)]) for wheel in (K.WHEEL_LEFT, K.WHEEL_RIGHT)]
            assert np.all(np.array(treads) < 0) and np.allclose(-np.array(treads), load / penalty, rtol=0.1)
    # the penalty solution converges to the rigid one linearly in the penetration N/eps_N
    # (0.45 mm -> 4.5 um): 100x stiffer, >= 50x closer; within 1 % at eps_N = 1e10 N/m
    assert errors[1e10] < errors[1e8] / 50
    assert errors[1e10] < 0.01


@pytest.mark.slow
def test_kinematic_wavelength_on_real_profiles(ws02, make_track):
    """Unrestrained wheelset, 15 m/s, S1002 on 60E1 1:20 (no contact jump within +-6 mm):
    the oscillation is Klingel's kinematic one, whose wavelength for a nonlinear Delta r
    is the EN 15302 Annex B integral over the rigid table."""
    wheelset, nonlinear = ws02
    track = make_track(wheelset, 1 / 20)
    table = ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM)
    run = nonlinear.replace(duration=4.0, initial_lateral_offset=3 * MM)
    system = profiled_model(wheelset, run, track, table=table)
    result = run_from(system, settle(system, table, 3 * MM))
    assert result.status.value == "completed"
    t, y = result.rows[:, 0], result.rows[:, 1]
    down = np.flatnonzero((y[:-1] > 0) & (y[1:] <= 0))
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    crossings = np.sort(np.concatenate([t[down] + (t[down + 1] - t[down]) * y[down] / (y[down] - y[down + 1]),
                                        t[up] + (t[up + 1] - t[up]) * y[up] / (y[up] - y[up + 1])]))
    assert len(crossings) >= 3
    wavelength = 2 * np.mean(np.diff(crossings)) * run.speed
    centred = contact_geometry(track, [0.0])
    e = 0.5 * (centred.left["y"][0] - centred.right["y"][0])
    r0 = centred.left["rolling_radius"][0]
    geometry = table.geometry()
    gamma = integration_conicity(geometry.lateral, geometry.delta_r, [0.5 * (y.max() - y.min())])[0]
    # tolerance as railstab.dynamics' own kinematic-period test of the cone (1 %): penalty
    # penetration and creep inertia are not in the kinematic model
    assert wavelength == pytest.approx(2 * np.pi * np.sqrt(e * r0 / gamma), rel=0.01)


def test_bifurcation_model_on_real_profiles(make_track):
    """The flanged Carter wheelset with the S1002/60E1 1:40 Delta r table: its rest state
    loses stability where Carter's linear model with the table's slope at y = 0 does."""
    from railstab.analysis.bifurcation import hopf_point
    from railstab.dynamics.carter_nonlinear import FlangedWheelsetSystem
    from railstab.linear import critical_speed
    from railstab.dynamics.profiled import flanged_wheelset

    wheelset = load_config("table1").wheelset
    track = make_track(wheelset, 1 / 40)
    table = ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM)
    model = flanged_wheelset(wheelset, track, table=table)
    assert model.flange_clearance == pytest.approx(6.3 * MM, abs=0.05 * MM)
    g = table.geometry()
    i = int(np.argmin(np.abs(g.lateral)))
    local = (g.delta_r[i + 1] - g.delta_r[i - 1]) / (4 * (g.lateral[i + 1] - g.lateral[i]))
    hopf = hopf_point(FlangedWheelsetSystem(model), 5.0, 150.0)
    # the Hopf search brackets and refines to ~1e-8 relative; the rest Jacobian is taken by
    # finite differences (1e-11 m) of the same piecewise-linear table
    assert hopf.parameter == pytest.approx(critical_speed(wheelset.replace(conicity=local)).speed, rel=1e-6)


def test_flanged_wheelset_takes_the_elastic_table_by_default(make_track):
    """Without a rigid table the bifurcation model uses the elastic Delta r(y) of
    railstab.profiles.elastic (the same as elastic_flanged_wheelset); an unknown
    geometry name is an input error naming the field."""
    from railstab.profiles.elastic import elastic_contact_table
    from railstab.dynamics.profiled import flanged_wheelset

    wheelset = load_config("table1").wheelset
    track = make_track(wheelset, 1 / 40)
    model = flanged_wheelset(wheelset, track)
    elastic = elastic_contact_table(track, wheelset.normal_load, lateral_max=20e-3)
    finite = np.isfinite(elastic.delta_r)
    np.testing.assert_array_equal(model.rolling_radius_difference[1], elastic.delta_r[finite])
    with pytest.raises(RailstabInputError, match="profiles.contact_geometry"):
        flanged_wheelset(wheelset, track, geometry="soft")
