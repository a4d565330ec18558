"""Equivalent conicity (EN 15302): closed forms, the standard's reference case E1,
S1002/60E1, wavelength and the Carter critical speed."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from railstab.analysis.profile_study import critical_speed_curve
from railstab.errors import RailstabInputError
from railstab.params import WheelsetParams
from railstab.profiles import (
    ContactTable,
    WheelsetTrack,
    conicity_curve,
    equivalent_conicity,
    harmonic_conicity,
    integration_conicity,
    rail_60e1_profile,
    s1002_profile,
)

MM = 1e-3
DATA = Path(__file__).parent / "data"


@given(st.floats(0.01, 0.5), st.floats(0.5, 5.0), st.floats(-1.0, 1.0))
@settings(max_examples=30, deadline=None)
def test_linear_delta_r_gives_the_cone_angle(gamma, amplitude_mm, offset_mm):
    y = np.linspace(-8, 8, 321) * MM
    amplitude = amplitude_mm * MM
    assert harmonic_conicity(y, 2 * gamma * y, [amplitude])[0] == pytest.approx(gamma, rel=1e-12)
    # the integration method oscillates about the equilibrium, wherever it is
    shifted = 2 * gamma * (y - offset_mm * MM)
    assert integration_conicity(y, shifted, [amplitude])[0] == pytest.approx(gamma, rel=1e-9)


def piecewise_linear(y, gamma1, gamma2, knee):
    """Delta r = 2 g1 y for |y| <= a, continued with slope 2 g2 beyond."""
    inner = 2 * gamma1 * y
    outer = np.sign(y) * (2 * gamma1 * knee + 2 * gamma2 * (np.abs(y) - knee))
    return np.where(np.abs(y) <= knee, inner, outer)


def describing_function(gamma1, gamma2, knee, amplitude):
    """First-harmonic gain of the two-slope function (Gelb & Vander Velde 1968, ch. 2)."""
    rho = np.minimum(knee / amplitude, 1.0)
    return gamma2 + (gamma1 - gamma2) * (2 / np.pi) * (np.arcsin(rho) + rho * np.sqrt(1 - rho**2))


def klingel_closed_form(gamma1, gamma2, knee, amplitude):
    """Exact wavelength of y'' = -Delta r(y) / (2 e r0) for the two-slope Delta r, as
    tan gamma_e = pi^2 / I^2 (see railstab.profiles.conicity).  With G the potential,
    G(A) = g1 a^2 + 2 g1 a (A - a) + g2 (A - a)^2; the inner part integrates to
    asin(a sqrt(g1 / G(A))) / sqrt(g1); the outer one, with u0 = g1 a / g2 and U = A - a,
    to (pi/2 - asin(u0 / (U + u0))) / sqrt(g2)."""
    a, big_a = knee, amplitude
    if big_a <= a:
        return gamma1
    g_top = gamma1 * a**2 + 2 * gamma1 * a * (big_a - a) + gamma2 * (big_a - a) ** 2
    u0 = gamma1 * a / gamma2
    inner = np.arcsin(a * np.sqrt(gamma1 / g_top)) / np.sqrt(gamma1)
    outer = (np.pi / 2 - np.arcsin(u0 / (big_a - a + u0))) / np.sqrt(gamma2)
    return np.pi**2 / (2 * (inner + outer)) ** 2


@pytest.mark.parametrize("gamma1, gamma2", [(0.05, 0.4), (0.3, 0.1)])
def test_piecewise_linear_closed_forms(gamma1, gamma2):
    knee = 2 * MM
    y = np.linspace(-10, 10, 2001) * MM  # the knee is a node: the table is exact
    delta_r = piecewise_linear(y, gamma1, gamma2, knee)
    amplitudes = np.array([1.0, 2.0, 2.5, 3.0, 5.0, 8.0]) * MM
    harmonic = harmonic_conicity(y, delta_r, amplitudes)
    # midpoint rule on 4096 angles of a function with two kinks: O(N^-2) ~ 1e-7
    assert np.allclose(harmonic, describing_function(gamma1, gamma2, knee, amplitudes), rtol=1e-6)
    integrated = integration_conicity(y, delta_r, amplitudes)
    exact = [klingel_closed_form(gamma1, gamma2, knee, a) for a in amplitudes]
    # 256-point Gauss-Legendre across the kink of the integrand: ~1e-5 relative
    assert np.allclose(integrated, exact, rtol=5e-5)
    # the two definitions differ for a nonlinear Delta r (here by up to several percent)
    assert np.max(np.abs(harmonic - integrated) / integrated) > 1e-3


def _en15302_e1():
    table = np.loadtxt(DATA / "en15302_E1_delta_r.csv", delimiter=",", comments="#", skiprows=5)
    reference = np.loadtxt(DATA / "en15302_E1_conicity.csv", delimiter=",", comments="#", skiprows=4)
    return table[:, 0] * MM, table[:, 1] * MM, reference[:, 0] * MM, reference[:, 1]


def test_en15302_reference_case_e1_integration():
    y, delta_r, amplitudes, reference = _en15302_e1()
    result = integration_conicity(y, delta_r, amplitudes)
    # tolerance: half a unit of the reference's 3rd decimal, plus the effect of the Delta r
    # table's own rounding (0.0005 mm): |d tan ge| <= 0.0005 mm * (2/pi) / A
    tolerance = 0.0005 + 0.0005 * MM * (2 / np.pi) / amplitudes
    assert np.all(np.abs(result - reference) <= tolerance)


def test_en15302_reference_case_e1_harmonic_within_annex_f():
    y, delta_r, amplitudes, reference = _en15302_e1()
    result = harmonic_conicity(y, delta_r, amplitudes)
    # EN 15302 Annex F admits +-min(0.05, 0.5 tan ge) around the reference; the harmonic
    # linearisation is within 0.0035 of it here (the reference is the Annex B integration)
    assert np.all(np.abs(result - reference) <= np.minimum(0.05, 0.5 * reference))
    assert np.max(np.abs(result - reference)) > 0.002  # the methods do differ


@pytest.fixture(scope="module")
def s1002_table():
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.46)
    return ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM).geometry()


def test_s1002_60e1_1_40_conicity(s1002_table):
    g = s1002_table
    amplitudes = np.array([2.0, 3.0, 4.0]) * MM
    value = integration_conicity(g.lateral, g.delta_r, amplitudes)
    # Plausibility band quoted in issue 6 for S1002/UIC60 1:40, gauge 1435, flange back 1360:
    # 0.1-0.2 at 3 mm (not a published value: none was found with its conditions)
    assert 0.1 < value[1] < 0.2
    # below the flange contact the conicity falls with amplitude after the tread jump
    assert value[0] > value[1] > value[2]


# TSI LOC&PAS (Commission Regulation (EU) No 1302/2014), 6.2.3.6, Tables 11 and 12: design
# limits of the equivalent conicity (EN 15302, amplitude 3 mm) on test conditions 1-4 (60E1
# at 1:20 / 1:40, gauge 1435 / 1437 mm); "the requirements are deemed met by wheelsets with
# unworn S1002 profiles and a distance between active faces SR of 1420 to 1426 mm".
# Limits: 0.20 for 230-280 km/h on conditions 1-6, 0.10 above 280 km/h on conditions 1, 3, 5, 6.
TSI_CONDITIONS = {1: (1 / 20, 1.435), 2: (1 / 40, 1.435), 3: (1 / 20, 1.437), 4: (1 / 40, 1.437)}
TSI_LIMIT = {1: 0.10, 2: 0.20, 3: 0.10, 4: 0.20}


def _tsi_conicity(condition, active_faces):
    inclination, gauge = TSI_CONDITIONS[condition]
    flange_back = active_faces - 2 * 32.5 * MM  # S1002 flange thickness (test_profiles_standard)
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.46,
                          rail_inclination=inclination, gauge=gauge, flange_back_spacing=flange_back)
    g = ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM).geometry()
    return integration_conicity(g.lateral, g.delta_r, [3 * MM])[0]


def test_tsi_presumption_for_s1002_closest_case():
    # condition 2 with the widest SR is the closest to its limit: 0.192 here
    assert _tsi_conicity(2, 1.426) <= TSI_LIMIT[2]


@pytest.mark.slow
@pytest.mark.parametrize("condition", sorted(TSI_CONDITIONS))
@pytest.mark.parametrize("active_faces", [1.420, 1.423, 1.426])
def test_tsi_presumption_for_s1002(condition, active_faces):
    assert 0.0 < _tsi_conicity(condition, active_faces) <= TSI_LIMIT[condition]


def test_wavelength_and_methods(s1002_table):
    g = s1002_table
    curve = conicity_curve(g.lateral, g.delta_r, [3 * MM], rolling_radius=0.46, half_contact_spacing=0.75,
                           method="integration")
    gamma = curve.conicity[0]
    assert curve.wavelength[0] == pytest.approx(2 * np.pi * np.sqrt(0.46 * 0.75 / gamma), rel=1e-12)
    with pytest.raises(RailstabInputError):
        equivalent_conicity(g.lateral, g.delta_r, [3 * MM], method="fourier")
    assert np.isnan(harmonic_conicity(g.lateral, g.delta_r, [20 * MM])[0])


def test_carter_critical_speed_with_equivalent_conicity():
    wheelset = WheelsetParams()
    amplitudes = np.array([1.0, 2.0]) * MM
    y = np.linspace(-5, 5, 101) * MM
    curve = conicity_curve(y, 2 * wheelset.conicity * y, amplitudes, 0.45, 0.7452)
    speeds = critical_speed_curve(wheelset, curve)
    # a linear Delta r with the Table 1 conicity returns the paper's 74.26 m/s (0.01 steps)
    assert np.allclose(speeds["speed"], 74.26, atol=0.01)
    steeper = conicity_curve(y, 4 * wheelset.conicity * y, amplitudes, 0.45, 0.7452)
    assert np.all(critical_speed_curve(wheelset, steeper)["speed"] < speeds["speed"])


def test_linear_parameters_of_a_cone_on_knife_edges():
    from railstab.profiles import (conical_wheel_profile, contact_geometry, knife_edge_rail_profile,
                                   linear_parameters)

    gamma, r0, e = 0.05, 0.46, 0.75
    # a 1 um edge: on a 1 nm one the vertical gaps between neighbouring nodes (~1e-16 m)
    # drown in the round-off of z ~ 0.46 m and the contact angle is lost; at 1 um the
    # contact stays at the wheel's slope and moves Delta r by < gamma * 1e-6 * 1e-4
    track = WheelsetTrack(conical_wheel_profile(gamma), knife_edge_rail_profile(half_width=1e-6),
                          nominal_radius=r0, rail_centre_spacing=2 * e)
    geometry = contact_geometry(track, np.linspace(-6, 6, 241) * MM)
    p = linear_parameters(geometry, 2 * MM)
    factor = e / (e - gamma * r0)  # the roll effect (test_profiles_geometry)
    assert p["conicity"] == pytest.approx(gamma * factor, rel=1e-4)
    assert p["contact_angle"] == pytest.approx(np.arctan(gamma), abs=1e-5)
    # the 1 um edge touches the cone rho*sin(delta - beta) ~ 2.5e-8 m off its tip (beta the
    # 1:40 inclination): the contact spacing moves by that, r by gamma times that
    assert p["rolling_radius"] == pytest.approx(r0, abs=3e-9)
    assert p["half_contact_spacing"] == pytest.approx(e, abs=3e-8)
    # the contact angles follow the rolled cone: delta_L - delta_R = 2 phi, so
    # epsilon0 = l phi / y = gamma e / (e - gamma r0) as well
    assert p["contact_angle_parameter"] == pytest.approx(gamma * factor, rel=1e-4)
