"""``railstab simulate nonlinear`` with a ``[profiles]`` table: the wheelset on real profiles."""

import json

import pytest

from railstab.cli import main

CONFIG = """base = "ws02"

[nonlinear]
model = "S1002_60E1"
initial_lateral_offset = 0.003
normal_penalty = 1.0e9
normal_damping = 2.2e5
duration = 0.05

[profiles]
wheel = "S1002"
rail = "60E1"
rail_inclination = 0.025
"""


def test_simulate_nonlinear_on_profiles_writes_the_pieces(tmp_path):
    config = tmp_path / "s1002.toml"
    config.write_text(CONFIG)
    out = tmp_path / "out"
    assert main(["simulate", "nonlinear", str(config), "--out", str(out), "--quiet", "--no-parquet"]) == 0
    summary = json.loads((out / "S1002_60E1_summary.json").read_text())
    assert summary["status"] == "completed"
    assert [p["name"] for p in summary["profiles"]["pairs"]] == [
        f"{side}_{role}" for side in ("left", "right")
        for role in ("tread_0", "tread_1", "flange_2", "flange_3")]
    header = (out / "S1002_60E1_timeseries.csv").read_text().splitlines()[0].split(",")
    assert "left_flange_2_normal_force_N" in header and "left_tread_normal_force_N" not in header
    rows = (out / "S1002_60E1_timeseries.csv").read_text().splitlines()[1:]
    left = header.index("left_tread_1_normal_force_N")  # y0 = 3 mm: the inner tread carries the left wheel
    assert all(float(row.split(",")[left]) > 0 for row in rows)
    # Carter's reference response uses the profiles' EN 15302 conicity at |y0| = 3 mm
    # (S1002/60E1 1:40, 1435/1360: 0.177, README and tests/profiles/test_conicity*)
    assert summary["profiles"]["equivalent_conicity"] == pytest.approx(0.177, abs=5e-4)
    assert (out / "lateral_responses.csv").exists()


@pytest.mark.parametrize("option", [["--convergence"], ["--critical-speed", "10", "20"]])
def test_conical_only_options_are_refused_with_profiles(tmp_path, capsys, option):
    config = tmp_path / "s1002.toml"
    config.write_text(CONFIG)
    assert main(["simulate", "nonlinear", str(config), "--out", str(tmp_path / "o"), "--quiet", *option]) == 2
    assert "[profiles]" in capsys.readouterr().err
