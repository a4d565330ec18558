"""Untrusted input at the edge: every bad number, size, structure and input file is one
line on stderr naming the input, exit 2, and no work starts."""

import math
import os

import numpy as np
import pytest

import scipy.stats.qmc

import railstab.analysis.calibration
import railstab.analysis.linear_study
import railstab.analysis.nonlinear_critical_speed
import railstab.analysis.profile_study
import railstab.analysis.sweep.designs
import railstab.cli.linear
import railstab.creep.hertz
import railstab.dynamics.simulation
from railstab.analysis.config_tables import CONFIG_TABLES
from railstab.analysis.nonlinear_critical_speed import SETTINGS_FIELDS
from railstab.cli import main
from railstab.dynamics.carter_nonlinear import FLANGE_FIELDS
from railstab.dynamics.params import NONLINEAR_FIELDS
from railstab.errors import RailstabInputError
from railstab.params import ANALYSIS_FIELDS, WHEELSET_FIELDS
from railstab.params.config import OTHER_TABLES
from railstab.params.limits import MAX_DEPTH, check_memory, check_structure, read_input_bytes
from railstab.profiles import ContactTable
from railstab.profiles.elastic import ELASTIC_FIELDS
from railstab.profiles.settings import SMOOTHING
from railstab.profiles.track import TRACK_FIELDS

DEEP = 1000
HUGE_INTEGER = "1" * 400


def _started(*args, **kwargs):
    raise AssertionError("the computation started before the input was checked")


@pytest.fixture
def no_work(monkeypatch):
    """Every computation a command could start raises: a rejection must come first.

    Commands import their physics when they run, so the functions are replaced in
    the modules that define them.
    """
    for module, name in [
        (railstab.cli.linear, "linear_response"), (railstab.cli.linear, "eigen_analysis"),
        (railstab.cli.linear, "critical_speed"), (railstab.analysis.linear_study, "run_linear_study"),
        (railstab.dynamics.simulation, "simulate"), (railstab.creep.hertz, "hertz_contact"),
        (railstab.analysis.calibration, "calibrate_tangential_penalty"),
        (railstab.analysis.nonlinear_critical_speed, "bifurcation_diagram"),
        (railstab.analysis.profile_study, "track_summary"),
        (railstab.analysis.sweep.designs.DesignSpace, "rows"), (scipy.stats.qmc, "LatinHypercube"),
    ]:
        monkeypatch.setattr(module, name, _started)
    monkeypatch.setattr(ContactTable, "build", classmethod(_started))
    linspace = np.linspace

    def small_linspace(start, stop, num=50, **kwargs):
        return _started() if num > 10**7 else linspace(start, stop, num, **kwargs)

    monkeypatch.setattr(railstab.analysis.sweep.designs.np, "linspace", small_linspace)


def _refused(capsys, argv, named):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("railstab: error: ") and named in err, err
    return err


def _file(tmp_path, text, name="c.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


# -- 14.1: structure and numbers --------------------------------------------------------


@pytest.mark.parametrize("text", [
    "[analysis]\nresponse_speeds = " + "[" * DEEP + "]" * DEEP + "\n",
    'base = "table1"\n[nonlinear]\nx = ' + "{a = " * DEEP + "1" + "}" * DEEP + "\n",
    'base = "table1"\n[nonlinear.' + ".".join(["a"] * DEEP) + "]\n",
    'base = "table1"\n[nonlinear.' + ".".join(["a"] * (MAX_DEPTH + 1)) + "]\n",
])
def test_deeply_nested_config_files(tmp_path, capsys, no_work, text):
    err = _refused(capsys, ["config", "check", _file(tmp_path, text)], "config")
    assert "deep" in err


@pytest.mark.parametrize("depth", [DEEP, MAX_DEPTH + 1])
def test_deeply_nested_set_value(capsys, no_work, depth):
    value = "[" * depth + "]" * depth
    err = _refused(capsys, ["critical-speed", "--set", f"analysis.response_speeds={value}"],
                   "--set analysis.response_speeds")
    assert f"{MAX_DEPTH} deep" in err


def test_huge_arrays_are_refused(capsys, no_work):
    _refused(capsys, ["config", "check", "--set", "analysis.response_speeds=[" + "30," * 200_000 + "]"],
             "--set analysis.response_speeds")
    _refused(capsys, ["critical-speed", "--set", "analysis.response_speeds=[" + "30," * 101 + "]"],
             "analysis.response_speeds")


@pytest.mark.parametrize("argv_of, named", [
    (lambda tmp: ["critical-speed", "--set", f"mass={HUGE_INTEGER}"], "wheelset.mass"),
    (lambda tmp: ["critical-speed", _file(tmp, f'base = "table1"\n[wheelset]\nmass = {HUGE_INTEGER}\n')],
     "wheelset.mass"),
    (lambda tmp: ["critical-speed", _file(tmp, f'base = "table1"\n[wheelset]\nmass = {"1" * 5000}\n')], "config"),
    (lambda tmp: ["simulate", "nonlinear", _file(tmp, 'base = "ws02"\n[nonlinear]\ntime_step = 1e-320\n')],
     "nonlinear.time_step"),
    (lambda tmp: ["simulate", "nonlinear", "ws02", "--dt", "1e-300"], "--dt"),
    (lambda tmp: ["simulate", "nonlinear", "ws02", "--dt", "1e-30"], "--dt"),
    (lambda tmp: ["simulate", "nonlinear", "ws02", "--dt", "1e-7", "--duration", "1e4"], "time steps"),
    (lambda tmp: ["simulate", "linear", "--speed", "30", "--duration", "1e308"], "--duration"),
    (lambda tmp: ["simulate", "linear", "--speed", "30", "--output-step", "1e-300"], "--output-step"),
    (lambda tmp: ["simulate", "linear", "--speed", "30", "--dt", "1e-300"], "--output-step"),
    (lambda tmp: ["simulate", "linear", "--speed", "30", "--duration", "1e4", "--output-step", "1e-6"],
     "output samples"),
    (lambda tmp: ["creep-curve", "--wheel-radius", "1e308"], "--wheel-radius"),
    (lambda tmp: ["creep-curve", "--rail-radius", "1e-300"], "--rail-radius"),
    (lambda tmp: ["creep-curve", "--points", "1e12"], "--points"),
    (lambda tmp: ["calibrate", "--filter-window", "1e308"], "--filter-window"),
    (lambda tmp: ["calibrate", "--window", "x", "y"], "--window"),
    (lambda tmp: ["calibrate", "--window", "2", "1"], "--window"),
    (lambda tmp: ["calibrate", "--scan-points", "1e9"], "--scan-points"),
    (lambda tmp: ["simulate", "nonlinear", "ws02", "--critical-speed", "70", "1e308"], "--critical-speed"),
    (lambda tmp: ["eigen", "--speed", "1e308"], "--speed"),
    (lambda tmp: ["profile", "show", "--inclination", "1/0"], "--inclination"),
    (lambda tmp: ["profile", "show", "--gauge", "1e308"], "--gauge"),
    (lambda tmp: ["sweep", "--param", "k_psi=1:2:3", "--connect-timeout", "1e308"], "--connect-timeout"),
    (lambda tmp: ["sweep", "--param", "k_psi=1:2:3", "--workers", "1e308"], "--workers"),
])
def test_numbers_out_of_range(tmp_path, capsys, no_work, argv_of, named):
    err = _refused(capsys, argv_of(tmp_path), named)
    assert "is not valid: expected" in err


def test_option_errors_read_like_input_errors(capsys, no_work):
    err = _refused(capsys, ["simulate", "nonlinear", "ws02", "--dt", "1e-300"], "--dt")
    assert err.startswith("railstab: error: --dt = '1e-300' is not valid: expected a finite number >= 1e-07")


@pytest.mark.parametrize("argv, suggestion", [
    (["analyse"], "did you mean 'analyze'?"),
    (["critical-speed", "--method", "bernt"], "did you mean 'brent'?"),
    (["config", "chek"], "did you mean 'check'?"),
])
def test_mistyped_command_or_choice(capsys, no_work, argv, suggestion):
    _refused(capsys, argv, suggestion)


def test_help_and_version_still_exit_0(capsys):
    assert main(["--version"]) == 0 and main(["eigen", "--help"]) == 0
    capsys.readouterr()


# -- 14.2: sizes that exhaust memory -----------------------------------------------------


@pytest.mark.parametrize("argv, named, figure", [
    (["sweep", "--param", "k_psi=1e6:2e6:1000000000"], "--param yaw_stiffness", "7.45 GiB"),
    (["sweep", "--param", "k_psi=1e6:2e6:100000", "--param", "f11=1e6:2e6:100000"], "--param", "224 GiB"),
    (["sweep", "--param", "conicity=uniform(0.1,0.2)", "--samples", "1e10", "--sampling", "lhs"],
     "--samples", "1e+10 samples x 24 B = 224 GiB"),
    (["bifurcation", "--speeds", "40:90:step=1e-9"], "--speeds", "0.001 <= STEP"),
    (["profile", "contact-geometry", "--step", "1e-12"], "--step", ">= 1e-06"),
])
def test_sizes_are_refused_with_the_figure(tmp_path, capsys, no_work, argv, named, figure):
    err = _refused(capsys, argv + ["--out", tmp_path / "out"], named)
    assert figure in err
    assert not (tmp_path / "out").exists()


def test_grid_axes_share_one_budget(monkeypatch):
    monkeypatch.setattr(railstab.analysis.sweep.designs, "MEMORY_BUDGET", 8000)  # bytes: 1000 grid values
    railstab.analysis.sweep.designs.design_space(["f11=1e6:2e6:600"])
    with pytest.raises(RailstabInputError, match="--param f22 = '1e6:2e6:600' .* at most 3.12 KiB"):
        railstab.analysis.sweep.designs.design_space(["f11=1e6:2e6:600", "f22=1e6:2e6:600"])


def test_the_size_budget_states_need_and_limit():
    with pytest.raises(RailstabInputError, match=r"at most 2 GiB of memory: 1e\+09 designs x 64 B = 59.6 GiB"):
        check_memory("--param", "x", 1e9, 64, "designs")
    with pytest.raises(RailstabInputError, match="more than any memory"):
        check_memory("--param", "x", 10**400, 8, "designs")  # beyond any float
    assert check_memory("--param", "x", 1000, 64, "designs") == 1000


def test_library_size_checks_below_the_command_line():
    from railstab.analysis.nonlinear_critical_speed import BifurcationSettings
    from railstab.profiles.track import WheelsetTrack
    from railstab.profiles.standard import rail_60e1_profile, s1002_profile

    with pytest.raises(RailstabInputError, match="bifurcation.speed_step"):
        BifurcationSettings(speed_step=1e-9)
    track = WheelsetTrack(wheel=s1002_profile(), rail=rail_60e1_profile())
    with pytest.raises(RailstabInputError, match="table rows"):
        ContactTable.build(track, lateral_max=0.01, step=1e-12)


# -- 14.7: input files ----------------------------------------------------------------


@pytest.mark.parametrize("argv, named", [
    (["config", "check", "/dev/zero"], "config"),
    (["profile", "show", "--wheel", "/dev/zero"], "profile file"),
    (["sweep", "--designs", "/dev/zero"], "--designs"),
])
def test_devices_are_not_read(capsys, no_work, argv, named):
    err = _refused(capsys, argv, named)
    assert "a regular file" in err


def test_fifo_and_folder_and_oversized_files(tmp_path, capsys, no_work):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)  # opening it for reading would wait for a writer forever
    assert "a regular file" in _refused(capsys, ["config", "check", fifo], "config")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    assert "a regular file" in _refused(capsys, ["config", "check", folder], "config")
    big = tmp_path / "big.csv"
    with big.open("wb") as handle:
        handle.truncate(11 * 2**20)  # sparse: no disk used
    assert "at most 10 MiB" in _refused(capsys, ["profile", "show", "--wheel", big], "profile file")


def test_input_reader_returns_small_regular_files(tmp_path):
    path = tmp_path / "ok.csv"
    path.write_bytes(b"1,2\n")
    assert read_input_bytes(path, "f") == b"1,2\n"
    with pytest.raises(RailstabInputError, match="f = .* a file of at most 3 B"):
        read_input_bytes(path, "f", limit=3)


# -- 13.7 / 12.2: every table checked by config check, as the commands check it ------------


@pytest.mark.parametrize("text, named", [
    ('base = "ws02"\n[nonlinear]\nnormal_penaltty = 1e8\n', "did you mean 'normal_penalty'?"),
    ('base = "table1"\n[profiles]\nwheel = "S1003"\n', "profiles.wheel = 'S1003'"),
    ('base = "table1"\n[bifurcation]\nspeed_mni = 50\n', "did you mean 'speed_min'?"),
    ('base = "table1"\n[bifurcation]\ncontact_geometry = "soft"\n', "bifurcation.contact_geometry"),
    ('base = "table1"\n[creep]\nfricton = 0.3\n', "did you mean 'friction'?"),
    ('base = "table1"\n[sweep]\nx = 1\n', "table sweep"),
])
def test_config_check_rejects_what_the_commands_reject(tmp_path, capsys, no_work, text, named):
    path = _file(tmp_path, text)
    _refused(capsys, ["config", "check", path], named)
    _refused(capsys, ["critical-speed", path], named)  # loading checks every table, before any work


def test_every_config_table_has_its_validator():
    assert set(CONFIG_TABLES) == set(OTHER_TABLES)


def test_presets_pass_every_validator(capsys):
    from railstab.params import list_presets

    for name in list_presets():
        assert main(["config", "check", name]) == 0
    capsys.readouterr()


def test_every_field_has_finite_plausible_bounds():
    tables = [WHEELSET_FIELDS, ANALYSIS_FIELDS, NONLINEAR_FIELDS, SETTINGS_FIELDS, FLANGE_FIELDS, TRACK_FIELDS,
              ELASTIC_FIELDS, {"smoothing": SMOOTHING}]
    unbounded = [spec.name for table in tables for spec in table.values()
                 if not (math.isfinite(spec.lower) and math.isfinite(spec.upper))]
    assert unbounded == []


def test_structure_check_counts_depth_without_recursion():
    deep = []
    node = deep
    for _ in range(100_000):
        node.append([])
        node = node[0]
    with pytest.raises(RailstabInputError, match=f"nested at most {MAX_DEPTH} deep"):
        check_structure({"t": deep}, "config")
    check_structure({"wheelset": {"mass": 1.0}, "analysis": {"response_speeds": [30.0]}}, "config")
