"""Elastic multi-point contact geometry: Hertz on a parabolic patch, cone on knife edges, the
stiff limit, load balance, mirror symmetry, continuity across the rigid contact jumps."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import fsolve

from railstab.creep.hertz import hertz_contact
from railstab.errors import RailstabInputError
from railstab.profiles import (
    ContactTable,
    WheelsetTrack,
    conical_wheel_profile,
    contact_geometry,
    knife_edge_rail_profile,
    rail_60e1_profile,
    s1002_profile,
)
from railstab.profiles.elastic import (
    FORCE_TOLERANCE,
    YOUNG_MODULUS,
    elastic_contact_geometry,
    elastic_contact_table,
)

MM = 1e-3
LOAD = 45371.25  # [N] per wheel, Table 1 (78480 N / 2 + half the 1250 kg wheelset weight)
R0 = 0.45


@pytest.fixture(scope="module")
def track_40():
    return WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=R0, rail_inclination=1 / 40)


@pytest.fixture(scope="module")
def table_40(track_40):
    return elastic_contact_table(track_40, LOAD, lateral_max=12 * MM, step=0.05 * MM)


@pytest.fixture(scope="module")
def rigid_jumps(track_40):
    """|y| of the rigid contact-point jumps on the left wheel (0.23, 4.99, 6.26 mm)."""
    rigid = ContactTable.build(track_40, lateral_max=8 * MM, step=0.05 * MM).geometry()
    return sorted(j["lateral"] for j in rigid.jumps() if j["side"] == "left")


def test_each_wheel_carries_its_load(table_40):
    assert table_40.converged.all()
    for side in ("left", "right"):
        assert np.max(np.abs(getattr(table_40, side)["vertical_force"] / LOAD - 1)) <= FORCE_TOLERANCE
    assert np.allclose(table_40.vertical_load, 2 * LOAD, rtol=2 * FORCE_TOLERANCE, atol=0)


def test_mirror_symmetry_of_the_table(table_40):
    # mirrored profiles give mirrored iterations; the solver stops at a force residual of
    # FORCE_TOLERANCE (1e-7 of Q), i.e. ~1e-7 of the ~6e-5 m approach: ~1e-11 m
    g = table_40
    assert np.max(np.abs(g.delta_r + g.delta_r[::-1])) < 1e-10
    assert np.max(np.abs(g.roll + g.roll[::-1])) < 1e-10
    assert np.max(np.abs(g.height - g.height[::-1])) < 1e-10
    assert np.allclose(g.left["normal_force"], g.right["normal_force"][::-1], rtol=1e-6)


@settings(max_examples=8, deadline=None)
@given(st.floats(0.0, 10.0))
def test_mirror_symmetry_anywhere(track_40, y_mm):
    g = elastic_contact_geometry(track_40, [y_mm * MM, -y_mm * MM], LOAD)
    assert g.converged.all()
    assert g.delta_r[0] == pytest.approx(-g.delta_r[1], abs=1e-10)
    assert g.roll[0] == pytest.approx(-g.roll[1], abs=1e-10)


def test_parabolic_patch_carries_hertz_load():
    """A cylinder (cone of slope 0) on rails with a circular head R = 0.3 m, centred: one
    patch whose gap is h = x^2/(2 r0) + y^2/(2 R); its approach is Hertz's (Johnson 1985 §4.2,
    railstab.creep.hertz).  The strips (0.025 mm, ~600 across the ~7 mm half-width patch) and
    the circle's departure from a parabola (delta/R ~ 3e-4) leave < 1e-3."""
    radius = 0.3
    track = WheelsetTrack(conical_wheel_profile(0.0), knife_edge_rail_profile(half_width=radius),
                          nominal_radius=R0, rail_centre_spacing=1.5)
    g = elastic_contact_geometry(track, [0.0], LOAD)
    assert g.converged.all()
    assert g.left["contacts"][0] == 1
    approach = g.points["left"]["penetration"][0, 0]
    expected = hertz_contact(LOAD, (1 / R0, 0.0), (0.0, 1 / radius), young_modulus=YOUNG_MODULUS).penetration
    assert approach == pytest.approx(expected, rel=1e-3)
    assert g.height[0] == pytest.approx(R0 - approach, abs=1e-3 * approach)


def cone_on_lowered_knife_edges(gamma, lateral, r0, spacing, half_taping, lower_left, lower_right):
    """Rigid cone r = r0 - gamma s on point rails at (+-e, -a_L), (-e, -a_R).

    The rigid closed form of tests/profiles/test_profiles_geometry.py with each rail point
    lowered: sin(phi)(e - y) + cos(phi)(z + a_L) = r_L, cos(phi)(z + a_R) - sin(phi)(e + y) = r_R,
    contacts at Y_L = cos(phi)(e - y) - sin(phi)(z + a_L), Y_R = -cos(phi)(e + y) - sin(phi)(z + a_R).
    """
    e, l = spacing / 2, half_taping

    def radii(phi, z, y, a_l, a_r):
        y_l = math.cos(phi) * (e - y) - math.sin(phi) * (z + a_l)
        y_r = -math.cos(phi) * (e + y) - math.sin(phi) * (z + a_r)
        return r0 - gamma * (y_l - l), r0 - gamma * (-y_r - l)

    out = []
    for y, a_l, a_r in zip(lateral, lower_left, lower_right):
        def equations(u):
            phi, z = u
            r_l, r_r = radii(phi, z, y, a_l, a_r)
            return [math.sin(phi) * (e - y) + math.cos(phi) * (z + a_l) - r_l,
                    math.cos(phi) * (z + a_r) - math.sin(phi) * (e + y) - r_r]

        phi, z = fsolve(equations, [gamma * y / e, r0], xtol=1e-12)
        r_l, r_r = radii(phi, z, y, a_l, a_r)
        out.append((phi, z, r_l - r_r))
    return np.array(out).T


@pytest.mark.parametrize("gamma", [0.05, 0.2])
def test_cone_on_knife_edges(gamma):
    """Hertz points of constant K on knife edges: the wheelset sinks by the approaches
    a = (Q / (K cos^2.5 a))^(2/3)... and its pose is the rigid closed form on rails
    lowered by those approaches; Delta r departs from the rigid 2 gamma y form only by the
    difference of the two approaches."""
    stiffness = 1e11  # [N/m^1.5], the order of Hertz's constant of a wheel on a rail
    r0, spacing = 0.46, 1.5
    track = WheelsetTrack(conical_wheel_profile(gamma), knife_edge_rail_profile(half_width=1e-9),
                          nominal_radius=r0, rail_centre_spacing=spacing)
    y = np.linspace(-8, 8, 9) * MM
    g = elastic_contact_geometry(track, y, LOAD, stiffness=stiffness)
    assert g.converged.all()
    a_l, a_r = -g.points["left"]["vertical_gap"][:, 0], -g.points["right"]["vertical_gap"][:, 0]
    # each point: N = K delta^1.5, delta = a cos(angle), vertical part = Q
    for side, a in (("left", a_l), ("right", a_r)):
        p = g.points[side]
        cos_a = np.cos(p["contact_angle"][:, 0])
        assert np.allclose(p["normal_force"][:, 0], stiffness * (a * cos_a) ** 1.5, rtol=1e-12)
        assert np.allclose(p["normal_force"][:, 0] * cos_a, LOAD, rtol=FORCE_TOLERANCE)
    phi, z, delta_r = cone_on_lowered_knife_edges(gamma, y, r0, spacing, track.taping_half_spacing, a_l, a_r)
    # as the rigid test: the 1 nm knife edge lets the contact wander by < 1 nm
    assert np.allclose(g.delta_r, delta_r, atol=2e-9, rtol=0)
    assert np.allclose(g.roll, phi, atol=2e-9, rtol=0)
    assert np.allclose(g.height, z, atol=2e-9, rtol=0)
    rigid = contact_geometry(track, y)
    # the approaches differ by the roll's tilt of the contact normals; the roll changes by
    # (a_L - a_R)/(2e), which moves both contacts by ~ r0 times that along the cones
    bound = gamma * r0 * np.abs(a_l - a_r) / (spacing / 2) * 1.1 + 2e-9
    assert np.all(np.abs(g.delta_r - rigid.delta_r) <= bound)


def _away_from(y, jumps, margin):
    return np.min(np.abs(np.abs(y)[:, None] - np.asarray(jumps)[None, :]), axis=1) > margin


def test_stiff_limit_is_the_rigid_geometry(track_40, rigid_jumps):
    """On the tread (|y| <= 6 mm), away from the contact jumps, the elastic Delta r tends to
    the rigid one linearly in the approach delta ~ E^(-2/3) (the strips weight the radius
    over a patch of half-width ~ sqrt(delta / B), whose mean radius departs from the rigid
    point's by O(delta)), and by less than delta itself."""
    y = np.arange(-6.0, 6.01, 0.5) * MM
    y = y[_away_from(y, rigid_jumps, 0.15 * MM)]
    rigid = contact_geometry(track_40, y)
    errors, approaches = [], []
    for factor in (1e2, 1e3):
        g = elastic_contact_geometry(track_40, y, LOAD, young_modulus=YOUNG_MODULUS * factor)
        assert g.converged.all()
        errors.append(np.max(np.abs(g.delta_r - rigid.delta_r)))
        approaches.append(max(np.nanmax(g.points[s]["penetration"]) for s in ("left", "right")))
    assert errors[1] <= approaches[1]
    assert errors[1] <= 2 * errors[0] * approaches[1] / approaches[0]


def test_continuous_across_the_rigid_jumps(track_40, rigid_jumps):
    """Near each rigid jump of S1002/60E1 1:40 (0.23, 4.99, 6.26 mm; Delta r jumps by
    0.43, 2.17, 5.70 mm across +-1 um) the elastic Delta r is continuous: its largest step
    between neighbours shrinks with the spacing (a jump would stay), and on the 0.05 mm
    table it is a fraction of the rigid jump (measured 0.023, 0.19, 2.1 mm: 5, 9, 37 %; the
    flange's 70 degree contact makes its Delta r steep, slope ~ 50, but not discontinuous)."""
    rigid_steps, elastic_steps = [], []
    for centre in rigid_jumps:
        steps = {}
        for h in (0.05 * MM, 0.01 * MM):
            y = centre + np.arange(-0.25 * MM, 0.25 * MM + 1e-12, h)
            g = elastic_contact_geometry(track_40, y, LOAD)
            assert g.converged.all()
            steps[h] = np.max(np.abs(np.diff(g.delta_r)))
        rigid = contact_geometry(track_40, [centre - 1e-6, centre + 1e-6])
        rigid_steps.append(abs(rigid.delta_r[1] - rigid.delta_r[0]))
        elastic_steps.append(steps[0.05 * MM])
        assert steps[0.01 * MM] <= 0.3 * steps[0.05 * MM]  # Lipschitz: 0.2 expected, a jump: 1
    assert np.all(np.array(elastic_steps) <= 0.5 * np.array(rigid_steps))


def test_load_transfers_continuously_across_the_5mm_jump(track_40):
    """Where the rigid contact jumps from the tread (s ~ -17.7 mm) to the flange root
    (s ~ -28.6 mm) at y = 4.99 mm, the two elastic patches share the load: the root's grows
    and the tread's shrinks monotonically once both touch, in steps of < 5 % of Q per
    0.01 mm (measured 1.6 %; a rigid jump moves 100 % in one step)."""
    y = np.arange(4.6, 5.4001, 0.01) * MM
    g = elastic_contact_geometry(track_40, y, LOAD)
    assert g.converged.all()
    p = g.points["left"]
    s, force = p["wheel_lateral"], np.nan_to_num(p["normal_force"])
    root = np.sum(np.where(s < -23 * MM, force, 0.0), axis=1)
    tread = np.sum(np.where(s >= -23 * MM, force, 0.0), axis=1)
    assert np.allclose(root + tread, g.left["normal_force"], rtol=1e-12)
    assert root[0] < 0.02 * LOAD and tread[-1] < 0.35 * LOAD  # the load has moved over
    sharing = root[:-1] > 0  # before, the tread's normal force grows slightly with its angle
    assert np.all(np.diff(root) >= 0) and np.all(np.diff(tread)[sharing] < 0)
    assert np.max(np.abs(np.diff(root))) < 0.05 * LOAD


def test_hopf_point_is_carters_with_the_local_conicity(track_40, table_40):
    """The flanged Carter wheelset on the elastic table loses stability at rest where Carter's
    linear model with the table's slope at y = 0 does (as for the rigid table)."""
    from railstab.analysis.bifurcation import hopf_point
    from railstab.dynamics.carter_nonlinear import FlangedWheelsetSystem
    from railstab.linear import critical_speed
    from railstab.params import load_config
    from railstab.dynamics.profiled import elastic_flanged_wheelset

    wheelset = load_config("table1").wheelset
    model = elastic_flanged_wheelset(wheelset, track_40, geometry=table_40)
    assert model.flange_clearance == pytest.approx(6.3 * MM, abs=0.05 * MM)  # the rigid onset
    g = table_40
    i = int(np.argmin(np.abs(g.lateral)))
    local = (g.delta_r[i + 1] - g.delta_r[i - 1]) / (4 * (g.lateral[i + 1] - g.lateral[i]))
    hopf = hopf_point(FlangedWheelsetSystem(model), 5.0, 150.0)
    # Hopf search to ~1e-8 relative; rest Jacobian by 1e-11 m differences of the same table
    assert hopf.parameter == pytest.approx(critical_speed(wheelset.replace(conicity=local)).speed, rel=1e-6)


@pytest.mark.parametrize("field, kwargs", [
    ("elastic.wheel_load", {"wheel_load": -1.0}),
    ("elastic.young_modulus", {"young_modulus": 0.0}),
    ("elastic.poisson_ratio", {"poisson_ratio": 0.7}),
    ("elastic.stiffness", {"stiffness": -5.0}),
])
def test_bad_inputs(track_40, field, kwargs):
    arguments = {"wheel_load": LOAD, **kwargs}
    load = arguments.pop("wheel_load")
    with pytest.raises(RailstabInputError, match=field):
        elastic_contact_geometry(track_40, [0.0], load, **arguments)


@pytest.mark.slow
def test_continuation_passes_the_rigid_jumps(track_40, table_40):
    """On the rigid table the branch of S1002/60E1 1:40 stops at the 5 mm contact jump
    (profiles.nonlinear.flanged_wheelset); on the elastic one it grows past it, turns at a
    fold above the Hopf speed, and its stable cycles are what a direct simulation settles on."""
    from railstab.analysis.nonlinear_critical_speed import BifurcationSettings, bifurcation_diagram
    from railstab.dynamics.carter_nonlinear import FlangedWheelsetSystem
    from railstab.params import load_config
    from railstab.dynamics.profiled import elastic_flanged_wheelset

    wheelset = load_config("table1").wheelset
    model = elastic_flanged_wheelset(wheelset, track_40, geometry=table_40)
    settings = BifurcationSettings(speed_min=5.0, speed_max=100.0, max_amplitude=0.03, max_orbits=40)
    result = bifurcation_diagram(model, settings, methods=("continuation",))
    branch = result.branch
    assert branch.amplitudes.max() > 5.5 * MM
    assert any(speed > result.hopf.parameter + 5.0 and 4 * MM < amplitude < 5 * MM
               for speed, amplitude in result.folds)
    system = FlangedWheelsetSystem(model)
    stable = [o for o in branch.orbits if o.stable and 2 * MM < o.amplitude < 4 * MM]
    assert stable
    orbit = stable[len(stable) // 2]
    _, states = system.simulate(1.2 * orbit.initial_state, orbit.parameter, 30.0)
    settled = np.max(np.abs(states[-len(states) // 10:, 0]))
    # the orbit is exact to the shooting tolerance; 30 s are ~200 periods, the perturbation
    # decays with the leading Floquet multiplier per period
    assert settled == pytest.approx(orbit.amplitude, rel=0.01)
