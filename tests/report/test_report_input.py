"""``railstab report DIR`` treats the folder as untrusted input: it reads only regular files
inside it, and a damaged results.json gives one line and exit 2."""

from __future__ import annotations

import json
import os
import shutil
import signal
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from railstab.cli import EXIT_INPUT_ERROR, main
from railstab.report import html as html_module
from railstab.report import results_schema


@pytest.fixture
def folder(linear_folder, tmp_path):
    """A writable copy of a real results folder."""
    copy = tmp_path / "results"
    shutil.copytree(linear_folder, copy)
    return copy


def _results(folder):
    return json.loads((folder / "results.json").read_text())


def _write(folder, results):
    (folder / "results.json").write_text(json.dumps(results))


@pytest.fixture
def secret(tmp_path):
    """A file outside the results folder whose content must never reach the report."""
    path = tmp_path / "secret.csv"
    path.write_text("time_s,y_m\n0,1\n1,2\n2,3\n# TOP-SECRET-CONTENT\n")
    return path


def _point_first_figure_at(folder, name, key="file"):
    results = _results(folder)
    results["linear"]["figures"][0][key] = name
    _write(folder, results)


@pytest.mark.parametrize("name", ["/etc/passwd", "../secret.csv", "sub/../../secret.csv", "a\\..\\b.png"])
@pytest.mark.parametrize("key", ["file", "csv"])
def test_names_outside_the_folder_are_refused(folder, secret, name, key, one_line_error):
    _point_first_figure_at(folder, name, key)
    (folder / "report.html").unlink()
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error(f"linear.figures.0.{key}", "inside the results folder")
    assert not (folder / "report.html").exists()


def test_a_link_that_leads_outside_is_refused(folder, secret, one_line_error):
    (folder / "looks_inside.csv").symlink_to(secret)
    _point_first_figure_at(folder, "looks_inside.csv", "csv")
    results = _results(folder)
    del results["linear"]["figures"][0]["file"]  # make the report draw from the CSV
    _write(folder, results)
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error("link that leads outside")


def test_links_out_of_the_folder_are_not_embedded_in_the_file_list(folder, secret):
    (folder / "stray.csv").symlink_to(secret)
    (folder / "inner.csv").symlink_to(folder / "eigen_loci.csv")
    assert main(["report", str(folder)]) == 0
    html = (folder / "report.html").read_text()
    embedded = html_module.data_uri(secret.read_bytes(), "text/csv")
    assert embedded not in html and "stray.csv" not in html
    assert "inner.csv" in html  # a link to a file of the folder itself is fine


def test_results_json_and_config_toml_must_be_inside(folder, secret, one_line_error):
    shutil.copy(folder / "config.toml", secret.with_name("config.toml"))
    (folder / "config.toml").unlink()
    (folder / "config.toml").symlink_to(secret.with_name("config.toml"))
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error("config.toml", "link that leads outside")


def test_a_fifo_is_not_read(folder, one_line_error):
    os.mkfifo(folder / "figure.png")
    _point_first_figure_at(folder, "figure.png")

    def hung(signum, frame):
        raise AssertionError("railstab report blocked reading a FIFO")

    previous = signal.signal(signal.SIGALRM, hung)
    signal.alarm(30)
    try:
        assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    one_line_error("a regular file")


def test_a_huge_results_json_is_refused(folder, monkeypatch, one_line_error):
    monkeypatch.setattr(html_module, "RESULTS_JSON_LIMIT", 1000)
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error("at most 1,000 bytes")


@pytest.mark.parametrize("depth", [results_schema.MAX_DEPTH + 1, 50_000])
def test_deep_nesting_is_refused(folder, depth, one_line_error):
    text = (folder / "results.json").read_text()
    nested = "[" * depth + "]" * depth
    (folder / "results.json").write_text(text.replace('"linear": {', f'"deep": {nested}, "linear": {{', 1))
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error("results.json")


def _set(results, path, value):
    target = results
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


@pytest.mark.parametrize("path, value, words", [
    (("linear",), [], "results.json linear"),
    (("linear", "figures"), "root_locus.png", "linear.figures"),
    (("linear", "figures", 0), 7, "linear.figures.0"),
    (("linear", "figures", 0, "caption"), ["a"], "linear.figures.0.caption"),
    (("linear", "figures", 1, "y"), [1, 2], "linear.figures.1.y"),
    (("linear", "critical_speed"), "fast", "linear.critical_speed"),
    (("linear", "critical_speed", "critical_speed_m_s"), "74", "critical_speed_m_s"),
    (("linear", "critical_speed", "crossings"), [None], "crossings.0"),
    (("linear", "notes"), 5, "linear.notes"),
    (("linear", "responses"), {"speed_m_s": 1}, "linear.responses"),
    (("config_sha256",), 12, "config_sha256"),
    (("nonlinear",), {"runs": [None]}, "nonlinear.runs.0"),
    (("nonlinear",), {"runs": [{"response": "x.png"}]}, "nonlinear.runs.0.response"),
    (("bifurcation",), {"references": "Knudsen"}, "bifurcation.references"),
])
def test_wrong_types_give_one_line(folder, path, value, words, one_line_error):
    results = _results(folder)
    _set(results, path, value)
    _write(folder, results)
    assert main(["report", str(folder)]) == EXIT_INPUT_ERROR
    one_line_error(words)


def test_missing_keys_and_odd_values_are_shown_as_they_are(folder):
    results = _results(folder)
    results["linear"]["critical_speed"] = {}
    results["linear"]["responses"][0]["max_real_part_1_s"] = {"re": "x", "im": "y"}
    results["linear"]["figures"][0] = {}
    results["bifurcation"] = {"summary": {"speed_m_s": "fast", "note": None}}
    _write(folder, results)
    assert main(["report", str(folder)]) == 0


def test_the_model_field_tables_are_imported_normally(monkeypatch):
    # A missing module of railstab itself is a broken installation: say so, do not show bare rows.
    monkeypatch.setitem(sys.modules, "railstab.dynamics.params", None)
    with pytest.raises(ImportError):
        html_module.table_fields("nonlinear")


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=12)
_PLACES = [("linear",), ("linear", "critical_speed"), ("linear", "figures"), ("linear", "figures", 0),
           ("linear", "figures", 0, "summary"), ("linear", "responses"), ("linear", "responses", 0),
           ("linear", "critical_speed", "crossings"), ("linear", "notes"), ("nonlinear",), ("bifurcation",),
           ("config_sha256",), ("created_utc",), ("files",)]


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(place=st.sampled_from(_PLACES), value=_JSON)
def test_any_damage_gives_exit_0_or_2(folder, linear_folder, capsys, place, value):
    results = _results(linear_folder)
    _set(results, place, value)
    _write(folder, results)
    status = main(["report", str(folder)])
    err = capsys.readouterr().err
    assert status in (0, EXIT_INPUT_ERROR) and "Traceback" not in err
