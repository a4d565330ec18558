"""The nonlinear critical speed of the flanged wheelset: continuation vs ramp-down."""

import json

import numpy as np
import pytest

from railstab.analysis.nonlinear_critical_speed import BifurcationSettings, bifurcation_diagram
from railstab.cli import main
from railstab.dynamics.carter_nonlinear import FlangedWheelset
from railstab.linear import critical_speed
from railstab.params import WheelsetParams

SETTINGS = BifurcationSettings(speed_min=45.0, speed_max=85.0, speed_step=1.0)
LINEAR = critical_speed(WheelsetParams()).speed


@pytest.fixture(scope="module")
def default_result():
    return bifurcation_diagram(FlangedWheelset(), SETTINGS)


def test_hopf_is_the_linear_critical_speed(default_result):
    assert default_result.hopf.parameter == pytest.approx(LINEAR, rel=1e-7)


def test_ramp_down_vanishes_between_fold_and_hopf(default_result):
    """Issue 5: the ramp-down amplitude vanishes at a speed between the fold and the Hopf point."""
    fold = default_result.nonlinear_critical_speed
    vanish = default_result.ramp.vanishing_parameter
    step = SETTINGS.speed_step
    assert fold < LINEAR
    assert fold - step <= vanish <= default_result.hopf.parameter
    assert abs(vanish - fold) <= step  # the two methods agree to the ramp's resolution


def test_branch_orbits_are_periodic_and_stability_changes_at_folds(default_result):
    from railstab.dynamics.carter_nonlinear import FlangedWheelsetSystem

    system = FlangedWheelsetSystem(default_result.model)
    for orbit in default_result.branch.orbits[::10]:
        end = system.flow(orbit.initial_state, orbit.parameter, orbit.period)
        assert np.max(np.abs(end - orbit.initial_state)[:2]) < 1e-8
    stable = default_result.branch.stable
    speeds = default_result.branch.parameters
    lowest = int(np.argmin(speeds))
    # Unstable cycles just above the lower fold on the inner side, stable ones beyond it.
    assert not stable[lowest - 3] and stable[min(lowest + 3, len(stable) - 1)]


def test_plain_cones_have_no_fold_below_hopf():
    cones = FlangedWheelset(flange_root_conicity=0.1174)
    result = bifurcation_diagram(cones, SETTINGS, methods=("continuation",))
    assert result.hopf_type == "supercritical"
    assert result.nonlinear_critical_speed == pytest.approx(result.hopf.parameter, rel=1e-9)


@pytest.mark.slow
def test_fold_converges_with_time_step():
    from railstab.analysis.bifurcation import continue_from_hopf, hopf_point
    from railstab.dynamics import carter_nonlinear as cn

    folds = []
    for factor in (1.0, 0.5):
        model = FlangedWheelset()
        system = cn.FlangedWheelsetSystem(model, time_step=factor * cn.default_time_step(model, 60.0))
        hopf = hopf_point(system, 45.0, 85.0)
        branch = continue_from_hopf(system, hopf, 1e-4, 0.015, (45.0, 85.0), step=1.0, max_points=120)
        folds.append(min(v for v, _ in branch.folds()))
    assert abs(folds[0] - folds[1]) < 0.01  # [m/s]


def test_cli_writes_outputs(tmp_path, capsys):
    code = main(["bifurcation", "--speeds", "50:80:step=2", "--method", "continuation", "--out", str(tmp_path), "--json"])
    out = capsys.readouterr().out
    assert code == 0
    summary = json.loads(out)
    assert summary["nonlinear_critical_speed_m_s"] < summary["linear_critical_speed_m_s"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["bifurcation"]["summary"] == summary
    assert (tmp_path / "report.html").stat().st_size > 0
    assert (tmp_path / "bifurcation.png").stat().st_size > 0
    assert (tmp_path / "bifurcation_branch.csv").read_text().startswith("speed_m_s,amplitude_m")


@pytest.mark.parametrize("argv, field", [
    (["bifurcation", "--speeds", "80:50:1"], "--speeds"),
    (["bifurcation", "--speeds", "a:b"], "--speeds"),
    (["bifurcation", "--speeds", "10:30:step=1"], "speeds"),  # no Hopf point in range
    (["bifurcation", "--set", "bifurcation.friction=-1"], "friction"),
])
def test_cli_bad_input(tmp_path, capsys, argv, field):
    code = main(argv + ["--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and field in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()
