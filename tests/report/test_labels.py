"""What the outputs call things: response classes, units of settings, costs of the methods."""

from __future__ import annotations

import json
import re
from types import SimpleNamespace

import pytest

from railstab.analysis.linear_study import NEUTRAL_AMPLITUDE_CHANGE, response_classification
from railstab.linear import eigen_analysis
from railstab.params import WheelsetParams
from railstab.report.bifurcation_outputs import summary_of
from railstab.report.html import render_report
from railstab.report.html_parts import quantity_table, unit_html, unit_key


def test_the_paper_responses_are_stable_critical_unstable(linear_folder):
    rows = json.loads((linear_folder / "results.json").read_text())["linear"]["responses"]
    assert [(r["speed_m_s"], r["classification"]) for r in rows] == [
        (30.0, "stable"), (74.26, "critical"), (75.0, "unstable")]
    assert 0 < rows[1]["max_real_part_1_s"] < 2e-4  # just above the critical speed 74.2595 m/s


def test_the_critical_rule_is_the_amplitude_change_over_the_response():
    eig = eigen_analysis(WheelsetParams(), 74.26)
    sigma = eig.max_real_part
    assert response_classification(eig, NEUTRAL_AMPLITUDE_CHANGE / sigma * 0.99) == "critical"
    assert response_classification(eig, NEUTRAL_AMPLITUDE_CHANGE / sigma * 1.01) == "unstable"
    assert response_classification(eigen_analysis(WheelsetParams(), 75.0), 5.0) == "unstable"


def test_the_critical_response_is_titled_critical(linear_folder):
    results = json.loads((linear_folder / "results.json").read_text())
    captions = [f["caption"] for f in results["linear"]["figures"] if f["section"] == "responses"]
    assert "(critical)" in captions[1] and "(unstable)" in captions[2]
    assert any("called critical" in note for note in results["linear"]["notes"])


def test_the_closed_form_cost_is_shown_as_an_explicit_formula(linear_folder):
    linear = json.loads((linear_folder / "results.json").read_text())["linear"]
    assert "eigenvalue_evaluations" not in linear["critical_speed"]
    costs = linear["eigenvalue_problems_by_method"]
    assert costs["closed-form"] == 0 and costs["brent"] > 100 and costs["sweep"] > 7000
    html = render_report(linear_folder)
    assert "Eigenvalue evaluations" not in html
    assert re.search(r'data-key="linear.eigenvalue_problems_by_method.closed-form"[^>]*>0</span> '
                     r'\(explicit formula\)', html)


def test_unit_key_inverts_split_unit():
    assert unit_key("speed_min", "m/s") == "speed_min_m_s"
    assert unit_key("settle_time", "s") == "settle_time_s"
    assert unit_key("max_orbits", "-") == "max_orbits"


def test_bifurcation_settings_carry_their_units():
    settings = {"speed_min": 40.0, "speed_max": 90.0, "speed_step": 1.0, "settle_time": 3.0, "measure_time": 2.0,
                "hunting_threshold": 5e-4, "max_amplitude": 0.015, "max_orbits": 120}
    result = SimpleNamespace(to_dict=lambda: {"nonlinear_critical_speed_m_s": 57.95,
                                              "nonlinear_critical_speed_note": "", "settings": dict(settings)})
    summary = summary_of(result)
    assert "nonlinear_critical_speed_note" not in summary
    assert set(summary["settings"]) == {"speed_min_m_s", "speed_max_m_s", "speed_step_m_s", "settle_time_s",
                                        "measure_time_s", "hunting_threshold_m", "max_amplitude_m", "max_orbits"}
    rows = dict(re.findall(r"<tr><td>([^<]*)</td><td>.*?</td><td>(.*?)</td></tr>",
                           quantity_table(summary, "bifurcation.summary")))
    assert rows["Settings · speed min"] == unit_html("m/s")
    assert rows["Settings · settle time"] == unit_html("s")
    assert rows["Settings · max amplitude"] == unit_html("m")


@pytest.mark.parametrize("note", ["", "the branch stopped at a contact jump"])
def test_a_note_is_kept_only_when_there_is_one(note):
    result = SimpleNamespace(to_dict=lambda: {"nonlinear_critical_speed_note": note, "settings": {}})
    assert ("nonlinear_critical_speed_note" in summary_of(result)) == bool(note)
