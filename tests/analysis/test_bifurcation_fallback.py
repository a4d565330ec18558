"""The continuation through a steep Delta r(y) (natural-continuation fallbacks), branches
started from a ramp-down cycle, and honest reporting of incomplete branches.

On the elastic S1002/60E1 1:40 table (railstab.profiles.elastic) Delta r(y) rises with a
slope ~50 at the flange onset (~6.35 mm); the pseudo-arclength corrector stalls there and
the continuation falls back to steps in the amplitude.  The fold (the nonlinear critical
speed) is checked against the ramp-down, an independent method (time integration), and
against a second branch started from the ramp-down's last hunting cycle.  The fallback
steps themselves are checked on the quintic Stuart-Landau closed form.
"""

import json
import math

import numpy as np
import pytest
from numba import njit

from railstab.analysis import bifurcation
from railstab.analysis.bifurcation import continue_from_hopf, continue_from_orbit, hopf_point, ramp_down
from railstab.analysis.nonlinear_critical_speed import BifurcationSettings, bifurcation_diagram
from railstab.dynamics.carter_nonlinear import FlangedWheelset, FlangedWheelsetSystem

MM = 1e-3
LOAD = 45371.25  # [N] per wheel, Table 1 (as tests/profiles/test_elastic_geometry.py)
RAMP_STEP = 0.5  # [m/s] speed step of the ramp-down near the fold


# ------------------------------------------------ closed form: quintic Stuart-Landau
# r' = r (p - 1 + r^2 - r^4 + d clip((r - r_a) / w, 0, 1)), theta' = 1: periodic orbits
# p(r) = 1 - r^2 + r^4 - d clip((r - r_a) / w, 0, 1), period 2 pi; with d = 0 the fold is
# at r^2 = 1/2, p = 3/4 (tests/analysis/test_bifurcation.py), with the ramp at p = 3/4 - d.


@njit(cache=True)
def _rhs(x, p, ramp_start, ramp_width, ramp_drop):
    r2 = x[0] * x[0] + x[1] * x[1]
    ramp = 0.0
    if ramp_drop != 0.0:
        ramp = ramp_drop * min(max((math.sqrt(r2) - ramp_start) / ramp_width, 0.0), 1.0)
    growth = (p - 1.0) + r2 - r2 * r2 + ramp
    out = np.empty(2)
    out[0] = growth * x[0] - x[1]
    out[1] = x[0] + growth * x[1]
    return out


@njit(cache=True)
def _flow(x0, p, duration, steps, ramp_start, ramp_width, ramp_drop):
    x = x0.copy()
    dt = duration / steps
    for _ in range(steps):
        k1 = _rhs(x, p, ramp_start, ramp_width, ramp_drop)
        k2 = _rhs(x + 0.5 * dt * k1, p, ramp_start, ramp_width, ramp_drop)
        k3 = _rhs(x + 0.5 * dt * k2, p, ramp_start, ramp_width, ramp_drop)
        k4 = _rhs(x + dt * k3, p, ramp_start, ramp_width, ramp_drop)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


class StuartLandau:
    n_states, amplitude_index, phase_index = 2, 0, 1
    dt = 2e-3

    def __init__(self, ramp_start=0.6, ramp_width=0.01, ramp_drop=0.0):
        self.ramp = (ramp_start, ramp_width, ramp_drop)

    def closed_form(self, r):
        start, width, drop = self.ramp
        return 1.0 - r**2 + r**4 - drop * min(max((r - start) / width, 0.0), 1.0)

    def rhs(self, x, p):
        return _rhs(np.asarray(x, dtype=float), p, *self.ramp)

    def flow(self, x0, p, duration):
        return _flow(np.asarray(x0, dtype=float), p, duration, max(int(np.ceil(duration / self.dt)), 1), *self.ramp)

    def simulate(self, x0, p, duration):
        steps = max(int(np.ceil(duration / 0.01)), 1)
        states = [np.asarray(x0, dtype=float)]
        for _ in range(steps):
            states.append(self.flow(states[-1], p, duration / steps))
        return np.linspace(0, duration, steps + 1), np.array(states)


def _continue(system, lowest=0.3):
    hopf = hopf_point(system, 0.2, 2.0)
    return continue_from_hopf(system, hopf, amplitude_start=0.02, amplitude_max=1.1,
                              parameter_range=(lowest, 2.0), step=1.0, max_points=300)


def test_amplitude_steps_follow_the_closed_form_through_the_fold(monkeypatch):
    """With the arclength disabled (its floor above the step, no switching back) every step is a
    fallback step in the amplitude; the branch is the closed form and the fold in V (regular
    in A) is found."""
    monkeypatch.setattr(bifurcation, "ARCLENGTH_STEP_FLOOR", 10.0)
    monkeypatch.setattr(bifurcation, "QUICK_CONVERGENCE", 0)
    system = StuartLandau()
    branch = _continue(system)
    assert branch.status == "amplitude_max"
    assert set(branch.step_kinds[1:]) == {"amplitude"}
    for orbit in branch.orbits:
        # RK4 at dt = 2e-3 over one period ~1e-10, Newton's tolerance: as test_bifurcation.py
        assert orbit.parameter == pytest.approx(system.closed_form(orbit.amplitude), abs=1e-7)
        assert orbit.period == pytest.approx(2 * math.pi, rel=1e-7)
    (fold_parameter, fold_amplitude), = branch.folds()
    assert fold_parameter == pytest.approx(0.75, abs=1e-8)
    assert fold_amplitude == pytest.approx(math.sqrt(0.5), abs=1e-4)


def test_branch_from_a_stable_cycle_follows_the_closed_form():
    """continue_from_orbit from a point near the outer stable cycle at p = 0.95 (r^2 =
    (1 + sqrt(0.8))/2): down through the fold p = 3/4 and back up the unstable inner cycles."""
    system = StuartLandau()
    branch = continue_from_orbit(system, np.array([0.6, 0.7]), 0.95, amplitude_max=1.1,
                                 parameter_range=(0.3, 0.97), direction=-1.0)
    assert branch.hopf is None and branch.status == "left the speed range"
    outer = math.sqrt((1 + math.sqrt(0.8)) / 2)
    assert branch.orbits[0].amplitude == pytest.approx(outer, abs=1e-7) and branch.orbits[0].stable
    assert branch.parameters[1] < 1.0  # first towards lower speeds
    for orbit in branch.orbits:
        assert orbit.parameter == pytest.approx(system.closed_form(orbit.amplitude), abs=1e-7)
        assert orbit.period == pytest.approx(2 * math.pi, rel=1e-7)
    (fold_parameter, fold_amplitude), = branch.folds()
    assert fold_parameter == pytest.approx(0.75, abs=1e-8)
    assert not branch.orbits[-1].stable and branch.orbits[-1].amplitude < math.sqrt(0.5)


def test_no_false_fold_across_a_sharp_bend():
    """A drop of 0.5 in p over 0.01 in r (slope 50, the flange-onset steepness of the elastic
    table) in front of the fold (now at p = 0.25).  The unstable cycles on the ramp have
    Floquet multipliers ~exp(2 pi r 50) ~ e^190: no shooting resolves them.  Without
    MAX_CORRECTION the arclength corrector jumped across the ramp and the fold to the outer
    branch and a false fold (0.327) was reported on a 'complete' branch, and the fallback in
    the speed jumped from r = 0.6 to the outer cycle r = 1.10 at the same p; now the branch
    stops at the ramp and says so."""
    system = StuartLandau(ramp_drop=0.5)
    branch = _continue(system, lowest=0.05)
    for orbit in branch.orbits:
        assert orbit.parameter == pytest.approx(system.closed_form(orbit.amplitude), abs=1e-7)
    assert branch.status == "continuation step failed"
    assert branch.amplitudes.max() < 0.6 + 0.01 and branch.folds() == []


@pytest.fixture(scope="module")
def elastic_model():
    from railstab.params import load_config
    from railstab.profiles import WheelsetTrack, rail_60e1_profile, s1002_profile
    from railstab.dynamics.profiled import elastic_flanged_wheelset
    from railstab.profiles.elastic import elastic_contact_table

    wheelset = load_config("table1").wheelset
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.45, rail_inclination=1 / 40)
    table = elastic_contact_table(track, LOAD, lateral_max=12 * MM, step=0.05 * MM)
    return elastic_flanged_wheelset(wheelset, track, geometry=table)


@pytest.fixture(scope="module")
def elastic_result(elastic_model):
    settings = BifurcationSettings(speed_min=5.0, speed_max=100.0, max_amplitude=8 * MM, max_orbits=200)
    return bifurcation_diagram(elastic_model, settings, methods=("continuation",))


@pytest.fixture(scope="module")
def elastic_ramp(elastic_model):
    """Ramp-down from 66 m/s, above the upper fold (63.6 m/s) where the rest state and the small
    cycles are gone and the motion settles on the large flange cycle; coarse steps to 30 m/s,
    then RAMP_STEP through the fold."""
    speeds = np.r_[np.arange(66.0, 30.0, -4.0), np.arange(30.0, 25.9, -RAMP_STEP)]
    return ramp_down(FlangedWheelsetSystem(elastic_model), speeds, np.array([9.45 * MM, 0.0, 0.0, 0.0]),
                     settle=3.0, measure=2.0, threshold=5e-4)


def test_continuation_passes_the_flange_onset(elastic_result):
    branch = elastic_result.branch
    assert branch.status == "amplitude_max"
    assert elastic_result.branch_complete and not elastic_result.critical_speed_is_upper_bound
    kinds = branch.step_kinds
    assert len(kinds) == len(branch.orbits)
    first = kinds.index("amplitude")  # the fallback was needed ...
    assert branch.orbits[first].amplitude > 6.0 * MM  # ... at the flange onset
    assert "arclength" in kinds[first:]  # and the arclength took over again
    # every orbit is periodic to the shooting's tolerance, whichever step produced it
    system = FlangedWheelsetSystem(elastic_result.model)
    for orbit in branch.orbits[first - 2::6]:
        end = system.flow(orbit.initial_state, orbit.parameter, orbit.period)
        assert np.max(np.abs(end - orbit.initial_state)[:2]) < 1e-8


def test_fold_below_the_flange_onset_is_the_critical_speed(elastic_result):
    lower = min(elastic_result.folds)
    speed, amplitude = lower
    assert elastic_result.nonlinear_critical_speed == speed
    assert 26.0 < speed < 28.0 and 6.5 * MM < amplitude < 7.5 * MM
    # unstable cycles on the inner side of the fold, stable ones beyond it (Floquet)
    branch = elastic_result.branch
    inner = [o.stable for o in branch.orbits if 6.45 * MM < o.amplitude < amplitude - 0.1 * MM]
    outer = [o.stable for o in branch.orbits if amplitude + 0.1 * MM < o.amplitude < 7.5 * MM]
    assert inner and not any(inner) and outer and all(outer)


def test_fold_lies_in_the_ramp_down_bracket(elastic_result, elastic_ramp):
    """The ramp-down's last hunting speed and first speed without hunting bracket the fold: the
    tolerance is the ramp's speed step RAMP_STEP (its only resolution limit at the fold)."""
    ramp = elastic_ramp
    hunting = ramp.hunting
    assert hunting[0]
    last = int(np.argmin(hunting)) - 1
    last_hunting, first_quiet = ramp.parameters[last], ramp.parameters[last + 1]
    assert first_quiet == pytest.approx(last_hunting - RAMP_STEP)
    assert first_quiet <= elastic_result.nonlinear_critical_speed <= last_hunting


def test_ramp_down_settles_on_the_stable_cycles(elastic_result, elastic_ramp):
    """Above the fold the ramp's amplitude is the continuation's stable cycle at that speed."""
    branch = elastic_result.branch
    fold_speed, fold_amplitude = min(elastic_result.folds)
    outer = [o for o in branch.orbits if o.amplitude > fold_amplitude and o.stable]
    speeds, amplitudes = np.array([o.parameter for o in outer]), np.array([o.amplitude for o in outer])
    for speed in (27.5, 28.0):
        assert speeds.min() < speed < speeds.max()
        ramp_amplitude = elastic_ramp.amplitudes[np.argmin(np.abs(elastic_ramp.parameters - speed))]
        # linear interpolation between orbits ~0.3 mm apart on a gently curved branch, and the
        # ramp's 3 s settling: 0.5 % of the amplitude
        assert ramp_amplitude == pytest.approx(np.interp(speed, speeds, amplitudes), rel=5e-3)


def test_an_incomplete_branch_reports_an_upper_bound(tmp_path):
    from railstab.report.bifurcation_outputs import write_bifurcation_section

    result = bifurcation_diagram(FlangedWheelset(), BifurcationSettings(speed_min=45.0, speed_max=85.0,
                                                                         max_orbits=20), methods=("continuation",))
    assert result.branch.status == "max_points" and not result.branch_complete
    assert result.critical_speed_is_upper_bound
    assert "branch incomplete" in result.upper_bound_reason and "max_points" in result.upper_bound_reason
    # the default branch's fold (57.95 m/s) is beyond the 20 orbits: the bound is above it
    assert result.nonlinear_critical_speed > 58.0
    text = result.critical_speed_text()
    assert text.startswith(f"≤ {result.nonlinear_critical_speed:.2f} m/s") and "max_points" in text
    assert result.critical_speed_text(short=True).endswith("(branch incomplete)")
    summary = json.loads(json.dumps(result.to_dict()))
    assert summary["nonlinear_critical_speed_is_upper_bound"] is True
    assert summary["nonlinear_critical_speed_note"] == result.upper_bound_reason
    _, section = write_bifurcation_section(result, tmp_path, figures=False)
    assert section["summary"]["nonlinear_critical_speed_is_upper_bound"] is True


def test_figure_label_says_upper_bound():
    from railstab.report.bifurcation_plots import bifurcation_figure

    result = bifurcation_diagram(FlangedWheelset(), BifurcationSettings(speed_min=45.0, speed_max=85.0,
                                                                         max_orbits=12), methods=("continuation",))
    fig = bifurcation_figure(result)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(label.startswith("nonlinear critical speed ≤") and "branch incomplete" in label for label in labels)


def test_complete_branch_is_not_a_bound(elastic_result):
    assert elastic_result.critical_speed_text() == f"{elastic_result.nonlinear_critical_speed:.2f} m/s"
    assert elastic_result.to_dict()["nonlinear_critical_speed_note"] == ""


def test_cli_prints_the_upper_bound(tmp_path, capsys):
    from railstab.cli import main

    code = main(["bifurcation", "--speeds", "45:85:step=1", "--method", "continuation", "--set",
                 "bifurcation.max_orbits=12", "--out", str(tmp_path), "--quiet"])
    out = capsys.readouterr().out
    assert code == 0
    line = next(line for line in out.splitlines() if line.startswith("nonlinear critical speed"))
    assert "≤" in line
    assert "upper bound only (branch incomplete: max_points)" in out
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["bifurcation"]["summary"]["nonlinear_critical_speed_is_upper_bound"] is True


def test_branch_from_the_ramp_down_meets_the_hopf_branch_fold(elastic_result, elastic_ramp):
    """The branch through the ramp-down's last hunting cycle (27.0 m/s) turns at the fold the
    branch from the Hopf point found: two starts, one fold, to the shooting's precision."""
    i = elastic_ramp.last_hunting_index
    branch = continue_from_orbit(FlangedWheelsetSystem(elastic_result.model), elastic_ramp.final_states[i],
                                 elastic_ramp.parameters[i], amplitude_max=8 * MM, parameter_range=(5.0, 100.0),
                                 max_points=40)
    fold = min(elastic_result.folds)
    # both folds refined by refine_fold (Newton to 1e-10 relative, Brent in A to 1e-7 A)
    assert min(branch.folds())[0] == pytest.approx(fold[0], abs=1e-6)
    assert min(branch.folds())[1] == pytest.approx(fold[1], rel=1e-4)


def test_incomplete_hopf_branch_is_completed_from_the_ramp_down(tmp_path):
    """Carter's flanged wheelset with the Hopf branch cut at 20 orbits (before its lower fold):
    the pipeline follows the cycles from the ramp-down's last hunting speed; their fold is the
    complete branch's (57.95 m/s), inside the ramp-down's 1 m/s bracket, so it is no bound."""
    from railstab.report.bifurcation_outputs import write_bifurcation_section

    settings = BifurcationSettings(speed_min=45.0, speed_max=85.0, speed_step=1.0)
    complete = bifurcation_diagram(FlangedWheelset(), settings, methods=("continuation",))
    assert complete.branch_complete and complete.ramp_branch is None
    cut = bifurcation_diagram(FlangedWheelset(), BifurcationSettings(speed_min=45.0, speed_max=85.0,
                                                                      speed_step=1.0, max_orbits=20))
    assert not cut.branch_complete and cut.ramp_branch is not None
    low, high = cut.ramp_bracket
    assert high - low == pytest.approx(1.0)
    assert cut.nonlinear_critical_speed == pytest.approx(complete.nonlinear_critical_speed, abs=1e-6)
    assert low <= cut.nonlinear_critical_speed <= high
    assert cut.fold_confirmed_by_ramp and not cut.critical_speed_is_upper_bound
    assert "ramp-down bracket" in cut.critical_speed_note
    summary = cut.to_dict()
    assert summary["ramp_branch"]["folds"] and summary["ramp_down_bracket_m_s"] == [low, high]
    files, _ = write_bifurcation_section(cut, tmp_path, figures=False)
    assert "bifurcation_ramp_branch.csv" in files["csv"]
    assert (tmp_path / "bifurcation_ramp_branch.csv").read_text().startswith("speed_m_s,amplitude_m")


@pytest.mark.slow
def test_elastic_1_20_fold_from_the_ramp_down():
    """S1002/60E1 at 1:20: the centre conicity of the elastic table is ~0.010, the Hopf point
    ~462 m/s; the branch from it stalls at 6.0 mm, where the table's slope jumps from 7 to 12
    at one 0.05 mm node, and is reported as an upper bound.  The branch through the
    ramp-down's last hunting cycle finds the fold inside the ramp-down's 1 m/s bracket."""
    from railstab.params import load_config
    from railstab.profiles import WheelsetTrack, rail_60e1_profile, s1002_profile
    from railstab.dynamics.profiled import elastic_flanged_wheelset
    from railstab.profiles.elastic import elastic_contact_table

    wheelset = load_config("table1").wheelset
    track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=0.45, rail_inclination=1 / 20)
    model = elastic_flanged_wheelset(wheelset, track, geometry=elastic_contact_table(track, LOAD))
    system = FlangedWheelsetSystem(model)
    hopf = hopf_point(system, 300.0, 600.0)
    branch = continue_from_hopf(system, hopf, 1e-4, 0.03, (5.0, 600.0), step=1.0, max_points=150)
    assert branch.status == "continuation step failed" and branch.amplitudes.max() < 6.3 * MM
    speeds = np.r_[np.arange(200.0, 60.0, -10.0), np.arange(60.0, 20.0, -1.0)]
    ramp = ramp_down(system, speeds, np.array([9.45 * MM, 0.0, 0.0, 0.0]), settle=3.0, measure=2.0,
                     threshold=5e-4)
    i = ramp.last_hunting_index
    second = continue_from_orbit(system, ramp.final_states[i], ramp.parameters[i], amplitude_max=0.03,
                                 parameter_range=(5.0, 600.0), max_points=60)
    speed, amplitude = min(second.folds())
    assert ramp.parameters[i + 1] <= speed <= ramp.parameters[i]
    assert 6.5 * MM < amplitude < 7.5 * MM
