"""One CLI grammar: --json prints valid JSON, --quiet is accepted, the old spellings still work."""

from __future__ import annotations

import json

import pytest

from railstab.cli import build_parser, commands, main


def _simulate_linear(tmp_path, *options):
    return main(["simulate", "linear", "--speed", "30", "--duration", "0.5", "--out", str(tmp_path / "out"),
                 *options])


def test_simulate_linear_json_is_the_written_summary(tmp_path, capsys):
    assert _simulate_linear(tmp_path, "--json") == 0
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "out" / "response_V30.json").read_text())
    assert printed == written
    assert printed["speed_m_s"] == 30.0 and printed["duration_s"] == 0.5


def test_simulate_linear_quiet_still_prints_the_result(tmp_path, capsys):
    assert _simulate_linear(tmp_path, "--quiet") == 0
    printed = capsys.readouterr()
    assert printed.out.startswith("V = 30 m/s") and printed.err == ""


@pytest.mark.parametrize("option", ["--output-step", "--dt"])
def test_simulate_linear_output_step_and_its_old_spelling(tmp_path, option):
    assert _simulate_linear(tmp_path, option, "0.01") == 0
    csv = next((tmp_path / "out").glob("*.csv")).read_text().splitlines()
    assert len(csv) == 1 + 51  # header and t = 0, 0.01, ..., 0.5 s


@pytest.mark.parametrize("option", ["--quiet", "--no-progress"])
def test_sweep_quiet_and_its_old_spelling(tmp_path, capsys, option):
    argv = ["sweep", "--param", "conicity=0.1,0.2", "--out", str(tmp_path / "s"), option, "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["stats"]["designs"] == 2
    assert captured.err == ""
    assert build_parser().parse_args(["sweep", option]).quiet


def test_help_shows_the_new_spellings_only(capsys):
    assert main(["simulate", "linear", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--output-step" in text and "--dt" not in text
    assert main(["sweep", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--quiet" in text and "--no-progress" not in text


def _json_of(argv, capsys) -> dict:
    """Run ``argv`` with --json; its stdout must be one JSON document and nothing else."""
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_every_linear_command_prints_json(tmp_path, capsys):
    assert _json_of(["critical-speed"], capsys)["critical_speed_m_s"] == pytest.approx(74.26, abs=0.01)
    assert _json_of(["eigen", "--speed", "30"], capsys)["speed_m_s"] == 30.0
    creep = _json_of(["creep-curve", "--law", "polach", "--points", "5", "--out", str(tmp_path / "creep")], capsys)
    assert creep == json.loads((tmp_path / "creep" / "summary.json").read_text())
    analysis = _json_of(["analyze", "--skip-nonlinear", "--no-figures", "--quiet", "--out", str(tmp_path / "a")],
                        capsys)
    written = json.loads((tmp_path / "a" / "results.json").read_text())["linear"]
    assert analysis["linear"]["critical_speed"] == written["critical_speed"]


def test_nonlinear_commands_print_json(tmp_path, capsys):
    run = _json_of(["simulate", "nonlinear", "--model", "WS02", "--duration", "0.02", "--dt", "4e-4",
                    "--out", str(tmp_path / "nl"), "--no-parquet"], capsys)
    assert [r["model"] for r in run["runs"]] == ["WS02"]
    calibration = _json_of(["calibrate", "--duration", "0.04", "--dt", "4e-4", "--bounds", "1e6", "1e8",
                            "--scan-points", "3", "--out", str(tmp_path / "cal"), "--no-parquet"], capsys)
    assert calibration == json.loads((tmp_path / "cal" / "calibration.json").read_text())


@pytest.mark.parametrize("argv", [
    ["critical-speed"],
    ["eigen", "--speed", "30"],
    ["creep-curve", "--points", "5", "--out", "{tmp}/creep"],
    ["config", "check", "table1"],
    ["analyze", "--skip-nonlinear", "--no-figures", "--out", "{tmp}/analyze"],
    ["profile", "conicity", "--out", "{tmp}/conicity"],
])
def test_quiet_is_accepted_and_leaves_stderr_empty(tmp_path, capsys, argv):
    argv = [a.format(tmp=tmp_path) for a in argv]
    assert main([*argv, "--quiet"]) == 0
    printed = capsys.readouterr()
    assert printed.err == "" and printed.out  # the results still print


# Commands that compute no numbers: they list, copy or plot what exists.
WITHOUT_JSON = {("presets",), ("config", "show"), ("config", "check"), ("report",), ("sweep-plot",)}


def test_every_command_takes_quiet_and_every_computing_command_json():
    found = dict(commands(build_parser()))
    assert len(found) >= 15  # the walk found the nested commands (simulate linear, profile conicity...)
    for words, parser in found.items():
        options = {option for action in parser._actions for option in action.option_strings}
        assert "--quiet" in options, words
        assert ("--json" in options) != (words in WITHOUT_JSON), words
