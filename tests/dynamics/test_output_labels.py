"""What the nonlinear outputs say: which wheelset Carter's reference is, what the wheels roll on,
the speed, and "too short to measure" instead of NaN."""

from __future__ import annotations

import io
import json
import sys
import warnings
from types import SimpleNamespace

import numpy as np

from railstab.analysis.studies import carter_label, track_text, ws_model
from railstab.cli import main
from railstab.cli.common import shown_folder
from railstab.dynamics.metrics import MIN_CYCLES, response_metrics
from railstab.params import WheelsetParams
from railstab.report.csv_figures import _axis_label, _common_label

PROFILES = """base = "table1"
[nonlinear]
normal_penalty = 1.0e9
normal_damping = 2.2e5
time_step = 1.0e-4
initial_lateral_offset = 0.003
duration = 0.05
[profiles]
wheel = "S1002"
rail = "60E1"
rail_inclination = 0.025
"""


def test_carter_of_the_ws_models_is_the_unrestrained_wheelset():
    wheelset, _ = ws_model("WS02")
    assert "unrestrained: k_y = k_psi = 0" in carter_label(wheelset)
    assert "k_psi = 2.5e+06 N m/rad" in carter_label(WheelsetParams())


def test_track_text_names_the_profiles():
    assert track_text(SimpleNamespace(extra={})) == "conical wheels on circular rails"
    profiled = SimpleNamespace(extra={"profiles": {"wheel": "S1002", "rail": "60E1", "rail_inclination": 0.025}})
    assert track_text(profiled) == "S1002 wheels on 60E1 1:40 rails"


def test_a_response_too_short_says_so():
    t = np.linspace(0.0, 1.0, 1001)
    metrics = response_metrics(t, np.cos(2 * np.pi * t / 0.7))  # 1.4 periods
    assert metrics.cycles < MIN_CYCLES and np.isnan(metrics.growth_rate)
    assert metrics.growth_text().startswith(f"growth and period too short to measure: need >= {MIN_CYCLES}")
    longer = response_metrics(np.linspace(0, 5, 5001), np.cos(2 * np.pi * np.linspace(0, 5, 5001) / 0.7))
    assert "too short" not in longer.growth_text() and "period 0.7 s" in longer.growth_text()


def test_simulate_nonlinear_for_one_second_prints_no_nan(tmp_path, capsys):
    assert main(["simulate", "nonlinear", "ws02", "--duration", "1", "--out", str(tmp_path / "o") + "/"]) == 0
    out = capsys.readouterr().out
    assert "nan" not in out and "too short to measure" in out
    assert "WS02 (conical wheels on circular rails, V = 15 m/s)" in out
    assert f"wrote {tmp_path / 'o'}/ (" in out  # one slash, whether --out ends with one or not


def test_a_run_on_profiles_is_named_by_them(tmp_path, capsys):
    config = tmp_path / "s1002.toml"
    config.write_text(PROFILES)
    out = tmp_path / "out"
    assert main(["simulate", "nonlinear", str(config), "--out", str(out), "--no-parquet"]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith("S1002_60E1 (S1002 wheels on 60E1 1:40 rails, V = 15 m/s): ")
    summary = json.loads((out / "S1002_60E1_summary.json").read_text())
    assert summary["model"] == "S1002_60E1" and summary["profiles"]["wheel"] == "S1002"
    assert not list(out.glob("WS02*"))


def test_axis_labels_of_drawn_figures():
    assert _axis_label("lateral_m") == "lateral [mm]"
    assert _axis_label("time_s") == "time [s]"
    assert _common_label(["left_tread_normal_force_N", "right_tread_normal_force_N"]) == "tread normal force [N]"
    assert _common_label(["y_m", "psi_rad"]) == ""


def test_shown_folder_has_one_slash():
    assert shown_folder("results/") == shown_folder("results") == "results/"


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_the_progress_bar_ends_at_its_total(monkeypatch):
    # 1 s at 3e-4 s is 3334 steps, 1.0002 s: a bar counting seconds passed its total of 1 s.
    from tqdm import TqdmWarning

    from railstab.dynamics.simulation import simulate

    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    wheelset, params = ws_model("WS02", duration=1.0, time_step=3e-4, output_step=3e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TqdmWarning)
        simulate(wheelset, params, progress=True)
    last = terminal.getvalue().rstrip().split("\r")[-1]
    assert "100%" in last and "1.00/1.00 s" in last and "-" not in last.split("[")[-1]
