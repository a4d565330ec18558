"""``railstab report RESULTS_DIR``: rebuilds report.html; non-results folders exit 2 with a message."""

from __future__ import annotations

import json
import shutil

import pytest

from railstab.cli import EXIT_INPUT_ERROR, main


def test_report_command_writes_report_html(linear_folder, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(linear_folder, copy)
    (copy / "report.html").unlink()
    assert main(["report", str(copy)]) == 0
    assert "wrote" in capsys.readouterr().out
    html = (copy / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and 'id="critical-speed"' in html


def test_report_command_out_option_writes_a_copy(linear_folder, tmp_path):
    before = (linear_folder / "report.html").stat().st_mtime_ns
    assert main(["report", str(linear_folder), "--out", str(tmp_path / "elsewhere")]) == 0
    assert (tmp_path / "elsewhere" / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert (linear_folder / "report.html").stat().st_mtime_ns == before


def test_report_command_quiet_drops_the_deprecation_note(linear_folder, tmp_path, capsys):
    assert main(["report", str(linear_folder), "--output", str(tmp_path / "r.html"), "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_report_command_output_file_still_works_with_a_note(linear_folder, tmp_path, capsys):
    target = tmp_path / "elsewhere" / "acceptance.html"
    assert main(["report", str(linear_folder), "--output", str(target)]) == 0
    assert target.read_text().startswith("<!DOCTYPE html>")
    captured = capsys.readouterr()
    assert "deprecated" in captured.err and "deprecated" not in captured.out


def test_report_command_accepts_the_results_json_path(linear_folder, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(linear_folder, copy)
    (copy / "report.html").unlink()
    assert main(["report", str(copy / "results.json")]) == 0
    assert 'id="provenance"' in (copy / "report.html").read_text()


def test_analyze_lists_the_report(linear_folder):
    results = json.loads((linear_folder / "results.json").read_text())
    assert results["files"]["html"] == ["report.html"]
    assert (linear_folder / "report.html").stat().st_size > 100_000  # five embedded PNG figures


def _break(folder, how):
    if how == "empty":
        for path in folder.iterdir():
            path.unlink()
    elif how == "bad json":
        (folder / "results.json").write_text("{not json")
    elif how == "foreign json":
        (folder / "results.json").write_text('{"some": "other tool"}')
    elif how == "no config":
        (folder / "config.toml").unlink()
    elif how == "bad config":
        (folder / "config.toml").write_text("[wheelset]\nmass = -1\n")


@pytest.mark.parametrize("how, message", [
    ("empty", "no results.json"), ("bad json", "not valid JSON"), ("foreign json", "no railstab_version"),
    ("no config", "no config.toml"), ("bad config", "wheelset"),
])
def test_not_a_results_folder_exits_2(linear_folder, tmp_path, capsys, how, message):
    copy = tmp_path / "broken"
    shutil.copytree(linear_folder, copy)
    _break(copy, how)
    assert main(["report", str(copy)]) == EXIT_INPUT_ERROR
    err = capsys.readouterr().err
    assert err.startswith("railstab: error:") and message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_missing_folder_exits_2(tmp_path, capsys):
    assert main(["report", str(tmp_path / "nowhere")]) == EXIT_INPUT_ERROR
    assert "RESULTS_DIR" in capsys.readouterr().err
