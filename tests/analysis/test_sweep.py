"""Parameter sweeps in one process: results, batching, resume, outputs, bad input."""

import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, stats

from railstab.analysis.sweep import default_batch_size, plan_sweep, run_sweep
from railstab.analysis.sweep.evaluators import evaluate_rows, get_evaluator
from railstab.analysis.sweep.store import MANIFEST, load_sweep
from railstab.errors import RailstabInputError
from railstab.linear import critical_speed, critical_speed_batch
from railstab.params import WheelsetParams, load_config

GRID = ["yaw_stiffness=0.5e6:5e6:7", "conicity=0.05:0.4:6"]


def test_the_paper_table1_point_of_a_grid():
    # Table 1 wheelset: 74.2595 m/s (closed form; the paper's 0.01 m/s sweep gives 74.26),
    # DESIGN.md §4.1.  The grid below passes through k_psi = 2.5e6, lambda0 = 0.1174.
    result = run_sweep(params=["yaw_stiffness=1.5e6:3.5e6:5", "conicity=0.1174,0.2"])
    row = result.frame.query("yaw_stiffness == 2.5e6 and conicity == 0.1174")
    assert row.critical_speed_m_s.item() == pytest.approx(74.2595, abs=5e-5)


def test_vectorised_sweep_matches_brent_per_design():
    """Closed-form batch vs eigenvalue scan + Brent, design by design (a second method)."""
    wide = load_config().with_overrides(["analysis.speed_max=400"])  # V_c up to ~250 m/s here
    closed = run_sweep(wide, params=GRID).frame
    brent = run_sweep(wide, params=GRID, analysis="critical-speed-brent", scheduler="serial").frame
    assert list(closed.design) == list(range(42))
    assert closed.critical_speed_m_s.notna().all()
    # Brent's xtol is 1e-12 m/s; the scan's eigenvalues carry ~1e-13 relative error.
    np.testing.assert_allclose(brent.critical_speed_m_s, closed.critical_speed_m_s, rtol=1e-9)
    assert set(brent.status) == {"completed"}
    for i in (0, 17, 41):
        row = closed.iloc[i]
        design = WheelsetParams().replace(yaw_stiffness=row.yaw_stiffness, conicity=row.conicity)
        assert row.critical_speed_m_s == pytest.approx(critical_speed(design).speed, rel=1e-12)


def test_designs_without_critical_speed_are_nan_not_errors():
    # k_y = k_psi = 0: unstable at every speed (DESIGN.md §4.1).
    frame = run_sweep(params=["yaw_stiffness=0,2.5e6", "lateral_stiffness=0"]).frame
    assert np.isnan(frame.critical_speed_m_s[0]) and frame.critical_speed_m_s[1] > 0
    brent = run_sweep(params=["yaw_stiffness=0,2.5e6", "lateral_stiffness=0"], analysis="critical-speed-brent",
                      scheduler="serial").frame
    # the status names why: no destabilising crossing in the scanned range (NoCriticalSpeed)
    assert np.isnan(brent.critical_speed_m_s[0]) and brent.status[0].startswith("NoCriticalSpeed")
    assert "found none in" in brent.status[0]
    assert brent.status[1] == "completed"


def test_results_stream_to_parts_and_resume_after_interruption(tmp_path):
    out = tmp_path / "results.parquet"
    reference = run_sweep(params=GRID, batch_size=5).frame
    seen = []

    def stop_after_three(batch, done, total):
        seen.append(batch)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(params=GRID, out=out, batch_size=5, callback=stop_after_three)
    assert sorted(p.name for p in out.glob("part-*")) == [f"part-00000{b}.parquet" for b in range(3)]
    resumed = run_sweep(params=GRID, out=out, batch_size=5)
    assert resumed.stats.batches_resumed == 3 and resumed.stats.batches_computed == 6
    pd.testing.assert_frame_equal(resumed.frame, reference)
    pd.testing.assert_frame_equal(pd.read_parquet(out).sort_values("design", ignore_index=True), reference)
    again = run_sweep(params=GRID, out=out)  # the batch size of the sweep found is kept
    assert again.plan.batch_size == 5 and again.stats.batches_computed == 0


def test_a_different_sweep_in_the_same_folder_is_an_error(tmp_path):
    out = tmp_path / "r"
    run_sweep(params=GRID, out=out)
    with pytest.raises(RailstabInputError, match="another sweep.*--overwrite"):
        run_sweep(params=["yaw_stiffness=0.5e6:5e6:8", "conicity=0.05:0.4:6"], out=out)
    with pytest.raises(RailstabInputError, match="another sweep"):
        run_sweep(params=GRID, out=out, batch_size=7)
    replaced = run_sweep(params=["conicity=0.1,0.2"], out=out, overwrite=True)
    assert len(load_sweep(out)) == 2 and replaced.stats.batches_computed == 1
    assert json.loads((out / MANIFEST).read_text())["designs"] == 2
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(RailstabInputError, match="holds no sweep"):
        run_sweep(params=GRID, out=foreign)
    with pytest.raises(RailstabInputError, match="holding only sweep files"):
        run_sweep(params=GRID, out=foreign, overwrite=True)
    assert (foreign / "notes.txt").read_text() == "mine"


def test_config_changes_change_the_definition(tmp_path):
    base = plan_sweep(params=GRID)
    assert base.definition_sha256() == plan_sweep(params=GRID).definition_sha256()
    stiffer = load_config().with_overrides(["lateral_stiffness=3e5"])
    assert plan_sweep(stiffer, params=GRID).definition_sha256() != base.definition_sha256()
    assert plan_sweep(params=GRID, analysis="critical-speed-brent").definition_sha256() != base.definition_sha256()


def test_csv_parts_read_back_equal(tmp_path):
    parquet = run_sweep(params=GRID, out=tmp_path / "p", batch_size=10).frame
    csv = run_sweep(params=GRID, out=tmp_path / "c", format="csv", batch_size=10).frame
    assert (tmp_path / "c" / "part-000004.csv").exists()
    pd.testing.assert_frame_equal(csv, parquet)


def test_monte_carlo_sweep_and_its_statistics(tmp_path):
    params = ["conicity=truncnorm(0.15,0.02,0.08,0.25)", "yaw_stiffness=lognormal(2.5e6,0.1)"]
    result = run_sweep(params=params, samples=3000, sampling="lhs", seed=5, out=tmp_path / "mc")
    frame = result.frame
    assert len(frame) == 3000 and frame.critical_speed_m_s.notna().all()
    same = run_sweep(params=params, samples=3000, sampling="lhs", seed=5).frame
    pd.testing.assert_frame_equal(same, frame)


@pytest.mark.parametrize("sampling", ["monte-carlo", "lhs"])
def test_monte_carlo_mean_matches_quadrature(sampling):
    """E[V_c] over a truncated-normal conicity: sample mean vs adaptive quadrature (a second method)."""
    mean, std, low, high = 0.15, 0.03, 0.08, 0.25
    density = stats.truncnorm((low - mean) / std, (high - mean) / std, loc=mean, scale=std).pdf

    def speed(conicity):
        return critical_speed_batch({"conicity": np.atleast_1d(conicity)})[0]

    expected, _ = integrate.quad(lambda c: speed(c) * density(c), low, high, epsabs=1e-10)
    n = 4000
    frame = run_sweep(params=[f"conicity=truncnorm({mean},{std},{low},{high})"], samples=n, sampling=sampling,
                      seed=8).frame
    standard_error = frame.critical_speed_m_s.std() / np.sqrt(n)
    # 5 standard errors: a false alarm with probability 6e-7 (LHS is closer still)
    assert abs(frame.critical_speed_m_s.mean() - expected) < 5 * standard_error


def test_batch_size_depends_on_the_definition_only():
    closed, brent = get_evaluator("critical-speed"), get_evaluator("critical-speed-brent")
    assert default_batch_size(closed, {}, 10**7) == 2**18
    assert default_batch_size(closed, {}, 100) == 100
    # 5e-5 s per scan point: 20000 points ~ 1 s per design -> 2 designs (~2 s) per batch.
    assert default_batch_size(brent, {"analysis": {"scan_points": 20000}}, 1000) == 2
    assert default_batch_size(brent, {"analysis": {"scan_points": 300}}, 64) == 2  # >= 32 batches


def test_per_design_outputs_are_columns_with_status():
    def evaluate(config, design):
        if design["conicity"] > 0.3:
            raise RailstabInputError("conicity", design["conicity"], "<= 0.3 for this model")
        return {"amplitude_m": 2 * design["conicity"], "regime": "tread"}

    out = evaluate_rows(evaluate, {}, {"conicity": np.array([0.1, 0.4])})
    assert out["amplitude_m"][0] == 0.2 and np.isnan(out["amplitude_m"][1])
    assert list(out["regime"]) == ["tread", ""]
    assert out["status"][0] == "completed" and "<= 0.3" in out["status"][1]


def test_own_evaluate_function_by_import_path():
    frame = run_sweep(params=["conicity=0.1,0.2"], analysis="railstab.analysis.sweep.evaluators:critical_speed_brent",
                      scheduler="serial").frame
    s = load_config().analysis  # the scan of the config's [analysis] table
    expected = [critical_speed(WheelsetParams().replace(conicity=c), method="brent", speed_min=s.speed_min,
                               speed_max=s.speed_max, points=s.scan_points).speed for c in (0.1, 0.2)]
    np.testing.assert_array_equal(frame.critical_speed_m_s, expected)


def test_bad_input_is_named():
    with pytest.raises(RailstabInputError, match="--analysis.*critical-speed"):
        run_sweep(params=GRID, analysis="critical-sped")
    with pytest.raises(RailstabInputError, match="not installed"):
        run_sweep(params=GRID, analysis="railstab.nowhere:evaluate")
    with pytest.raises(RailstabInputError, match="--scheduler"):
        run_sweep(params=GRID, scheduler="cluster-7")
    with pytest.raises(RailstabInputError, match=r"\[wheelset\] field"):
        run_sweep(params=["nonlinear.speed=50,60"])
    with pytest.raises(RailstabInputError, match="--batch-size"):
        run_sweep(params=GRID, batch_size=0)
    with pytest.raises(RailstabInputError, match="--format"):
        run_sweep(params=GRID, format="xlsx")
    with pytest.raises(RailstabInputError, match="analysis.scan_pionts"):
        run_sweep(params=["analysis.scan_pionts=100,200"], analysis="critical-speed-brent", scheduler="serial")


def test_the_vectorised_sweep_needs_no_dask(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert run_sweep(params=GRID).frame.critical_speed_m_s.notna().all()
    with pytest.raises(RailstabInputError, match=r"railstab\[sweep\]"):
        run_sweep(params=GRID, analysis="critical-speed-brent", scheduler="local")


@settings(max_examples=15, deadline=None)
@given(st.integers(1, 12), st.integers(0, 41), st.sampled_from(["parquet", "csv"]))
def test_any_interruption_resumes_to_the_same_result(batch_size, stop_after_designs, fmt):
    reference = run_sweep(params=GRID).frame
    batches = -(-42 // batch_size)
    stop_after = min(stop_after_designs // batch_size, batches - 1)

    def interrupt(batch, done, total):
        if done > stop_after:
            raise KeyboardInterrupt

    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "r"
        with pytest.raises(KeyboardInterrupt):
            run_sweep(params=GRID, out=out, batch_size=batch_size, format=fmt, callback=interrupt)
        resumed = run_sweep(params=GRID, out=out, batch_size=batch_size, format=fmt)
        assert resumed.stats.batches_resumed == stop_after + 1
        pd.testing.assert_frame_equal(resumed.frame, reference)
