"""``railstab simulate nonlinear`` and ``railstab calibrate``: outputs, statuses, bad input."""

import json

import pytest

from railstab.cli import main


def test_simulate_two_models_writes_series_summaries_and_figure(tmp_path, capsys):
    out = tmp_path / "fig10"
    code = main(["simulate", "nonlinear", "--model", "WS01", "ws03", "--duration", "0.2", "--dt", "4e-4",
                 "--out", str(out), "--quiet"])
    assert code == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".railstab-run.json", "WS01_summary.json", "WS01_timeseries.csv", "WS01_timeseries.parquet",
                     "WS03_summary.json", "WS03_timeseries.csv", "WS03_timeseries.parquet",
                     "carter_linear.csv", "lateral_response.png", "lateral_responses.csv"]
    summary = json.loads((out / "WS03_summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["nonlinear"]["tangential_penalty"] == 1e9
    assert summary["equilibrium"]["converged"] is True
    printed = capsys.readouterr()
    assert printed.err == ""  # --quiet: no progress or notices; the results still print
    assert [line.split(" ")[0] for line in printed.out.splitlines()[:2]] == ["WS01", "WS03"]
    header = (out / "lateral_responses.csv").read_text().splitlines()[0]
    assert header == "time_s,carter_lateral_m,WS01_lateral_m,WS03_lateral_m"


def test_run_that_ends_early_keeps_its_results_and_exits_3(tmp_path):
    out = tmp_path / "flange"
    code = main(["simulate", "nonlinear", "--model", "WS01", "--duration", "2", "--dt", "4e-4",
                 "--set", "nonlinear.flange_clearance=0.0104", "--out", str(out), "--quiet", "--no-parquet"])
    assert code == 3
    summary = json.loads((out / "WS01_summary.json").read_text())
    assert summary["status"] == "flange_contact"
    assert 0 < summary["end_time_s"] < 2
    rows = (out / "WS01_timeseries.csv").read_text().splitlines()
    assert float(rows[-1].split(",")[0]) == pytest.approx(summary["end_time_s"], abs=1e-9)
    code = main(["simulate", "nonlinear", "--model", "WS01", "--duration", "2", "--dt", "4e-4",
                 "--set", "nonlinear.flange_clearance=0.0104", "--continue-on", "flange_contact",
                 "--out", str(tmp_path / "on"), "--quiet", "--no-parquet"])
    assert code == 0


@pytest.mark.parametrize("argv, words", [
    (["simulate", "nonlinear", "ws02", "--model", "WS01"], "not both"),
    (["simulate", "nonlinear"], "CONFIG"),
    (["simulate", "nonlinear", "--model", "WS07"], "WS01, WS02"),
    (["simulate", "nonlinear", "--model", "WS02", "--dt", "zero"], "--dt"),
    (["simulate", "nonlinear", "--model", "WS02", "--set", "nonlinear.speed=-3"], "nonlinear.speed"),
    (["calibrate", "--bounds", "1e8", "1e6"], "bounds"),
    (["calibrate", "--model", "WS01", "WS02"], "single model"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, words):
    assert main(argv + ["--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railstab: error:") and words in err and "\n" not in err
    assert not (tmp_path / "x").exists()


def test_calibrate_writes_curve_and_calibrated_response(tmp_path, capsys):
    out = tmp_path / "cal"
    code = main(["calibrate", "--duration", "0.4", "--dt", "4e-4", "--bounds", "1e6", "1e8",
                 "--scan-points", "3", "--out", str(out), "--no-parquet"])
    assert code == 0
    result = json.loads((out / "calibration.json").read_text())
    assert 1e6 <= result["penalty"] <= 1e8 and result["paper_value"] == 3.6e7
    assert (out / "misfit_curve.png").exists() and (out / "calibrated_response.png").exists()
    assert "calibrated tangential_penalty" in capsys.readouterr().out


def test_user_config_file_inherits_a_preset(tmp_path):
    config = tmp_path / "mine.toml"
    config.write_text('base = "ws02"\n\n[nonlinear]\nmodel = "MINE"\ntangential_penalty = 5.0e7\n'
                      'duration = 0.1\ntime_step = 2.0e-4\n')
    out = tmp_path / "mine"
    assert main(["simulate", "nonlinear", str(config), "--out", str(out), "--quiet", "--no-parquet"]) == 0
    summary = json.loads((out / "MINE_summary.json").read_text())
    assert summary["nonlinear"]["tangential_penalty"] == 5e7
    assert summary["nonlinear"]["normal_penalty"] == 1e8  # inherited from ws02
    assert summary["end_time_s"] == pytest.approx(0.1)


def test_model_preset_wins_over_a_folder_of_the_same_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ws02").mkdir()  # e.g. a previous --out ws02
    assert main(["simulate", "nonlinear", "--model", "WS02", "--duration", "0.02", "--out", "run",
                 "--quiet", "--no-parquet"]) == 0
