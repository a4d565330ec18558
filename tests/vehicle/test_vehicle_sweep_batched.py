"""`railstab sweep` on a vehicle's linear critical speed, batched where the varied fields allow.

The independent reference is the same analysis design by design (scan + Newton on the
crossing eigenvalue of each design's own assembled model, and its mode named from its own
eigen analysis): the batched sweep must return the same speeds to the Newton tolerances
(1e-12 of the speed; the two agree to ~1e-14), the same mode names and, for the designs it
cannot solve, the same status word for word.
"""

from __future__ import annotations

import numpy as np
import pytest

from railstab.analysis.sweep import plan_sweep, run_sweep
from railstab.analysis.sweep.evaluators import (
    VEHICLE_OUTPUTS,
    critical_speed_vehicle,
    critical_speed_vehicle_batch,
    evaluate_rows,
)
from railstab.params import load_config

CAR_FIELDS = ["vehicle.yaw damper front.damping[0]", "vehicle.primary lateral 1.stiffness[1]",
              "vehicle.wheel_rail.conicity", "vehicle.car body.mass"]


def _designs(config, names, spread, count, seed=3):
    """``count`` designs uniformly within +-``spread`` of the config's own values."""
    base = np.array([config.vehicle.field_value(n.removeprefix("vehicle.")) for n in names], dtype=float)
    values = base * np.random.default_rng(seed).uniform(1 - spread, 1 + spread, (count, len(names)))
    return {n: values[:, i] for i, n in enumerate(names)}


def _assert_same(batched: dict, alone: dict) -> None:
    np.testing.assert_allclose(batched["critical_speed_m_s"], alone["critical_speed_m_s"], rtol=1e-12)
    np.testing.assert_allclose(batched["hunting_frequency_hz"], alone["hunting_frequency_hz"], rtol=1e-10)
    assert list(batched["unstable_mode"]) == list(alone["unstable_mode"])
    assert list(batched["status"]) == list(alone["status"])


def test_the_batched_vehicle_critical_speed_equals_each_design_solved_alone():
    """+-50 % on four fields of the car (damper, primary stiffness, conicity, car-body mass):
    the designs hunt on five differently named modes, every one named as the design's own eigen
    analysis names it."""
    config = load_config("dtu-car")
    columns = _designs(config, CAR_FIELDS, 0.5, 40)
    batched = critical_speed_vehicle_batch(config.to_dict(), columns)
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    _assert_same(batched, alone)
    assert len(set(alone["unstable_mode"])) >= 4  # the test sees more than one kind of mode
    assert np.all(np.isfinite(batched["critical_speed_m_s"]))


def test_designs_the_batch_cannot_solve_get_the_status_of_the_design_alone():
    """A design with no critical speed in [analysis] (the bogie at a low conicity, up to 150 m/s)
    and one the field checks refuse (a negative damping) get NaN and the message of the design
    alone; the others are solved."""
    config = load_config("dtu-bogie")
    columns = _designs(config, ["vehicle.yaw damper.damping[0]", "vehicle.wheel_rail.conicity"], 0.6, 24)
    columns["vehicle.wheel_rail.conicity"][3] = 0.01
    columns["vehicle.yaw damper.damping[0]"][5] = -1.0
    batched = critical_speed_vehicle_batch(config.to_dict(), columns)
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    _assert_same(batched, alone)
    assert np.isnan(batched["critical_speed_m_s"][[3, 5]]).all()
    assert "destabilising crossing" in batched["status"][3]
    assert "damping" in batched["status"][5]
    assert np.isfinite(batched["critical_speed_m_s"]).sum() >= 20  # (one more has none: a low conicity drawn)
    assert batched["unstable_mode"][3] == ""


def test_a_sweep_batches_linear_fields_and_solves_others_design_by_design(tmp_path):
    """The sweep runs the batched analysis where every field enters the equations linearly, the
    design-by-design one for a position (an attachment point), under the same name; both as the
    design alone."""
    config = load_config("dtu-car")
    linear = plan_sweep(config, ["vehicle.yaw damper front.damping[0]=3e4:7e4:3"])
    assert linear.evaluator.vectorised and linear.evaluator.name == "critical-speed-vehicle"
    position = plan_sweep(config, ["vehicle.yaw damper front.at[1]=1.2:1.4:2"])
    assert not position.evaluator.vectorised and position.evaluator.name == "critical-speed-vehicle"
    result = run_sweep(config, ["vehicle.yaw damper front.damping[0]=3e4:7e4:3"], out=tmp_path / "s.parquet")
    frame = result.to_pandas()
    columns = {"vehicle.yaw damper front.damping[0]": frame["vehicle.yaw damper front.damping[0]"].to_numpy()}
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    np.testing.assert_allclose(frame["critical_speed_m_s"], alone["critical_speed_m_s"], rtol=1e-12)
    assert list(frame["unstable_mode"]) == list(alone["unstable_mode"])


def test_a_wheel_rail_field_that_the_profiles_replace_is_not_batched(tmp_path):
    """With [profiles] the wheelsets' conicity comes from the profiles, whatever the design says:
    the sweep keeps that (design by design), while a suspension field is batched on the
    profiles' values."""
    path = tmp_path / "car.toml"
    path.write_text('base = "dtu-car"\n[profiles]\nwheel = "S1002"\nrail = "60E1"\nrail_inclination = 0.025\n')
    config = load_config(path)
    assert not plan_sweep(config, ["vehicle.wheel_rail.conicity=0.1,0.2"]).evaluator.vectorised
    columns = {"vehicle.yaw damper front.damping[0]": np.array([4e4, 6e4])}
    batched = critical_speed_vehicle_batch(config.to_dict(), columns)
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    _assert_same(batched, alone)


def test_the_crossing_shape_is_the_eigenvector_of_the_state_matrix_at_the_critical_speed():
    """The bordered null vector of D(omega, V) against numpy's eigenvector of A(V) (its
    displacement part): modal assurance 1 to 1e-10."""
    from railstab.linear import critical_speed, eigen_analysis
    from railstab.linear.vehicle import VehicleModel
    from railstab.linear.vehicle_batch import VehicleBatch, crossing_shapes

    model = VehicleModel(load_config("dtu-car").vehicle)
    result = critical_speed(model, method="newton", points=40)
    mode = eigen_analysis(model, result.speed).hunting_mode
    batch = VehicleBatch(model, ["wheel_rail.conicity"])
    shape = crossing_shapes(batch.designs(batch.base_values[None, :]), np.array([result.speed]),
                            np.array([2 * np.pi * result.frequency]))[0]
    mac = abs(np.vdot(shape, mode.shape)) ** 2 / (np.vdot(shape, shape).real * np.vdot(mode.shape, mode.shape).real)
    assert mac == pytest.approx(1.0, abs=1e-10)
    assert np.max(np.abs(shape)) == pytest.approx(1.0)


def test_values_the_field_checks_refuse_between_or_across_fields_are_refused_as_alone():
    """A damping entry may be 0 or at least 100 N s/m (not an interval: 50 is refused, 0 is not),
    and an element may not have every stiffness and damping entry zero (a check across fields):
    each design gets what it gets alone."""
    config = load_config("dtu-bogie")
    stiffness, damping = "vehicle.secondary lateral.stiffness[1]", "vehicle.secondary lateral.damping[1]"
    base_k = config.vehicle.field_value(stiffness.removeprefix("vehicle."))
    base_c = config.vehicle.field_value(damping.removeprefix("vehicle."))
    columns = {stiffness: np.array([base_k, base_k, 0.0, base_k, 0.0, -1.0]),
               damping: np.array([0.0, 50.0, 0.0, base_c, base_c, base_c])}
    batched = critical_speed_vehicle_batch(config.to_dict(), columns)
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    _assert_same(batched, alone)
    assert np.isnan(batched["critical_speed_m_s"][[1, 2, 5]]).all()
    assert np.isfinite(batched["critical_speed_m_s"][[0, 3, 4]]).all()
    assert "0 or a value >= 100" in batched["status"][1] and "all zero" in batched["status"][2]


def test_a_base_design_without_a_critical_speed_is_swept_design_by_design():
    """The batch starts from the base design's crossing: with none in [analysis] the sweep runs
    design by design (and the designs that have one get it)."""
    config = load_config("dtu-bogie").with_vehicle_field("wheel_rail.conicity", 0.01)
    plan = plan_sweep(config, ["vehicle.wheel_rail.conicity=0.01:0.3:4"])
    assert not plan.evaluator.vectorised
    columns = {"vehicle.wheel_rail.conicity": np.linspace(0.01, 0.3, 4)}
    batched = critical_speed_vehicle_batch(config.to_dict(), columns)
    alone = evaluate_rows(critical_speed_vehicle, config.to_dict(), columns, outputs=VEHICLE_OUTPUTS)
    _assert_same(batched, alone)
    assert np.isnan(batched["critical_speed_m_s"][0]) and np.isfinite(batched["critical_speed_m_s"][1:]).all()


@pytest.mark.parametrize("param, said", [
    ("vehicle.secondary lateral.damping=1e4:2e4:3", "a list of 3 numbers"),
    ("vehicle.frame.name=1:2:2", "name"),
])
def test_a_field_the_batch_cannot_take_is_refused_by_the_design_checks(param, said):
    """Planning tries the batch first: a field that is no number (a whole vector, a name) falls to
    the design checks, which refuse it in one line (it was a ValueError from the batch)."""
    from railstab.errors import RailstabInputError

    with pytest.raises(RailstabInputError, match=said):
        plan_sweep(load_config("dtu-bogie"), [param])
