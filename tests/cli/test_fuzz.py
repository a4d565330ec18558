"""Property-based fuzzing of the command line, in-process.

Whatever a user types or a file holds, ``railstab`` must answer with exit status 0
(it ran) or 2 (one line naming the bad input): never a traceback, never a hang,
never a write outside ``--out``, never a half-written ``--out`` and never a read of
a file outside the results folder it was pointed at.  Each case runs in a fresh
sandbox folder; everything in the sandbox is fingerprinted before and after.

Generated inputs: ``--set`` assignments, whole config files (mutated presets,
nested tables, huge and non-finite numbers), numeric option values, wheel
profile CSV files, sweep specifications, output paths and damaged results
folders.  The commands chosen are the quick ones, so that a case that runs is
short; the numbers are drawn either out of range or small enough to finish in
well under the per-case limit.  In CI the hypothesis profile ``ci`` (see
``tests/conftest.py``) draws the same examples every run.
"""

from __future__ import annotations

import base64
import contextlib
import io
import json
import os
import signal
import tempfile
import traceback
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from railstab.cli import main

#: Wall-clock limit of one case [s]: a case that runs longer is reported as a hang.
CASE_LIMIT_S = 30.0

FUZZ = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                database=None)


class Hang(Exception):
    """Raised by the alarm when one case exceeds :data:`CASE_LIMIT_S`."""


def _alarm(signum, frame):
    raise Hang(f"case ran longer than {CASE_LIMIT_S:g} s")


def fingerprint(root: Path) -> dict:
    """{relative path: (kind, size, mtime_ns)} of everything under ``root``."""
    prints = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            info = path.lstat()
            kind = "dir" if path.is_dir() and not path.is_symlink() else "file"
            prints[str(path.relative_to(root))] = (kind, 0 if kind == "dir" else info.st_size,
                                                   0 if kind == "dir" else info.st_mtime_ns)
    return prints


def _inside(relative: str, folder: str) -> bool:
    return relative == folder or relative.startswith(folder + os.sep)


class Sandbox:
    """A fresh folder tree for one case: ``root/work`` is the current folder.

    The working folder lies three levels below the root so that a path that
    climbs out of ``--out`` (``../../x``) still lands inside the sandbox, where
    the fingerprint sees it.
    """

    def __init__(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="railstab-fuzz-")
        self.root = Path(self._tmp.name)
        self.work = self.root / "a" / "b" / "work"
        self.work.mkdir(parents=True)
        # A file outside every results folder: no command may copy it anywhere.
        self.secret = self.root / "a" / "secret.png"
        self.secret.write_bytes(b"\x89PNG\r\n\x1a\nSECRET-" + os.urandom(16).hex().encode())

    def close(self):
        self._tmp.cleanup()

    def run(self, argv: list[str], out: str | None = None) -> tuple[int, str, str]:
        """Run ``railstab argv`` here and check the invariants; returns (status, stdout, stderr).

        ``out`` is the ``--out`` of the command relative to the working folder (None
        when the command writes nothing).  Writes are allowed only inside it.
        """
        before = fingerprint(self.root)
        out_rel = None
        if out is not None and "\0" not in out:
            resolved = Path(os.path.normpath(self.work / out))
            with contextlib.suppress(ValueError):
                out_rel = str(resolved.relative_to(self.root))
        stdout, stderr = io.StringIO(), io.StringIO()
        previous_cwd = os.getcwd()
        previous_handler = signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, CASE_LIMIT_S)
        try:
            os.chdir(self.work)
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                try:
                    status = main(argv)
                except SystemExit as exc:  # argparse's own errors
                    status = exc.code if isinstance(exc.code, int) else 2
        except Hang:
            pytest.fail(f"hang: railstab {argv!r}")
        except BaseException:
            pytest.fail(f"exception escaped railstab {argv!r}:\n{traceback.format_exc()}\n"
                        f"stderr: {stderr.getvalue()}")
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous_handler)
            os.chdir(previous_cwd)
        err = stderr.getvalue()
        event(f"exit {status}")  # --hypothesis-show-statistics: how many cases ran, how many were refused
        assert status in (0, 2), f"exit {status} for railstab {argv!r}:\n{err}"
        assert "Traceback" not in err, f"traceback for railstab {argv!r}:\n{err}"
        if status == 2:
            assert err.strip(), f"exit 2 without a message for railstab {argv!r}"
        after = fingerprint(self.root)
        changed = {k for k in before.keys() | after.keys() if before.get(k) != after.get(k)}
        # The current folder's own mtime changes when an --out is made in it.
        changed -= {str(self.work.relative_to(self.root)), str(self.work.parent.relative_to(self.root))}
        # Every file in the sandbox before the case is the user's (fresh sandbox): none may go.
        lost = sorted(k for k, v in before.items() if v[0] == "file" and after.get(k) != v)
        assert not lost, f"railstab {argv!r} changed or removed the user's files {lost}"
        # The folders that lead to --out may be made, as folders and nothing else.
        ancestors = {str(a) for a in Path(out_rel).parents} if out_rel is not None else set()
        changed -= {k for k in ancestors if after.get(k, ("dir",))[0] == "dir"}
        outside = sorted(k for k in changed if out_rel is None or not _inside(k, out_rel))
        assert not outside, f"railstab {argv!r} wrote outside --out {out!r}: {outside}"
        if status != 0:
            inside = sorted(k for k in changed if out_rel is not None and _inside(k, out_rel))
            assert not inside, f"railstab {argv!r} failed (exit {status}) but changed {inside}"
        elif out_rel is not None:
            self._check_complete(self.root / out_rel, argv)
        return status, stdout.getvalue(), err

    def _check_complete(self, folder: Path, argv):
        """A results folder that a successful command wrote is whole."""
        results = folder / "results.json"
        if not results.is_file():
            return
        data = json.loads(results.read_text())
        for kind, names in (data.get("files") or {}).items():
            for name in names:
                assert (folder / name).is_file(), f"railstab {argv!r}: results.json lists missing {name}"
        leftovers = [p.name for p in folder.parent.iterdir() if "staging" in p.name]
        assert not leftovers, f"railstab {argv!r} left staging folders {leftovers}"


# ---------------------------------------------------------------- strategies

#: Field names a user might write (real ones, symbols, table-qualified, typos).
FIELD_NAMES = [
    "mass", "yaw_stiffness", "k_psi", "lateral_stiffness", "conicity", "rolling_radius",
    "f11", "f22", "f23", "normal_load", "analysis.speed_min", "analysis.speed_max",
    "analysis.duration", "analysis.response_speeds", "analysis.scan_points",
    "analysis.sweep_step", "nonlinear.time_step", "nonlinear.duration", "nonlinear.speed",
    "nonlinear.model", "nonlinear.normal_penaltty", "profiles.wheel", "bifurcation.speed_min",
    "yaw_stifness", "wheelset.mass", "", ".", "a.b.c.d", "mass.", "analysis.",
]

#: Numbers at and beyond the edges of every plausible range.
EDGE_NUMBERS = [
    "0", "-0", "-1", "1e-320", "1e-300", "1e-30", "1e308", "1e309", "-1e308", "nan", "inf",
    "-inf", "NaN", "1" * 400, "-" + "9" * 400, "0x10", "1_000", "1e", "", " ", "true", "[]",
    "{}", '"x"', "1,2", "--1",
]

edge_number = st.sampled_from(EDGE_NUMBERS)
plain_number = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6
                         ).map(lambda v: f"{v:.6g}")
number_text = st.one_of(edge_number, plain_number, st.text(max_size=12))


def _nested(depth: int, inner: str = "1") -> str:
    return "[" * depth + inner + "]" * depth


toml_value = st.one_of(
    number_text,
    st.integers(min_value=1, max_value=1200).map(_nested),
    st.integers(min_value=1, max_value=1200).map(lambda d: "{a = " * d + "1" + "}" * d),
    st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=20).map(json.dumps),
)

set_assignment = st.one_of(
    st.tuples(st.sampled_from(FIELD_NAMES), toml_value).map(lambda kv: f"{kv[0]}={kv[1]}"),
    st.text(max_size=30),
)


@st.composite
def config_text(draw) -> str:
    """A TOML config: a preset base with mutated, added and deeply nested entries."""
    lines = []
    if draw(st.booleans()):
        lines.append(f'base = "{draw(st.sampled_from(["table1", "ws02", "nope", "../x", ""]))}"')
    for table in draw(st.lists(st.sampled_from(["wheelset", "analysis", "nonlinear", "profiles",
                                                "bifurcation", "creep", "sweep", "junk"]),
                               max_size=3, unique=True)):
        lines.append(f"[{table}]")
        for _ in range(draw(st.integers(0, 3))):
            key = draw(st.sampled_from(FIELD_NAMES)).rpartition(".")[2] or "x"
            lines.append(f"{key} = {draw(toml_value)}")
    if draw(st.integers(0, 9)) == 0:
        lines.append("[" + ".".join(["t"] * draw(st.integers(2, 1200))) + "]")
    if draw(st.integers(0, 9)) == 0:
        lines.append(draw(st.text(max_size=40)))
    return "\n".join(lines) + "\n"


profile_row = st.tuples(number_text, number_text).map(lambda r: f"{r[0]},{r[1]}")


def _in_range(low: float, high: float):
    """Text of a number in a plausible range, or (about one time in five) any number text."""
    valid = st.floats(low, high).map(lambda v: f"{v:.6g}")
    return st.integers(0, 9).flatmap(lambda k: valid if k < 8 else number_text)


#: The shipped S1002 profile: the start of real profile files that are then damaged.
S1002_LINES = (Path(__file__).parents[2] / "src" / "railstab" / "data" / "profiles" / "s1002.csv"
               ).read_text().splitlines()


@st.composite
def damaged_real_profile(draw) -> str:
    """The S1002 CSV with a few rows dropped, duplicated, reversed or overwritten."""
    lines = list(S1002_LINES)
    for _ in range(draw(st.integers(0, 3))):
        k = draw(st.integers(4, len(lines) - 1))
        action = draw(st.sampled_from(["drop", "duplicate", "swap", "overwrite"]))
        if action == "drop":
            del lines[k]
        elif action == "duplicate":
            lines.insert(k, lines[k])
        elif action == "swap" and k + 1 < len(lines):
            lines[k], lines[k + 1] = lines[k + 1], lines[k]
        else:
            lines[k] = draw(profile_row)
    return "\n".join(lines) + "\n"


profile_csv = st.one_of(
    damaged_real_profile(),
    st.lists(profile_row, max_size=12).map("\n".join),
    st.lists(st.tuples(st.floats(-70, 70), st.floats(-30, 5)), min_size=0, max_size=8).map(
        lambda rows: "y_mm,z_mm\n" + "\n".join(f"{a:.4f},{b:.4f}" for a, b in rows)),
    st.binary(max_size=64).map(lambda b: b.decode("latin-1")),
)

sweep_spec = st.one_of(
    st.tuples(st.sampled_from(["yaw_stiffness", "conicity", "f11", "nope", "nonlinear.speed", ""]),
              st.sampled_from(["1e6:5e6:3", "0:1:3", "0.1,0.2", "1:2:0", "1:2:1e10", "1:2:-3",
                               "normal(1,2)", "truncnorm(0.15,0.02,0.3,0.1)", "a:b:c", "1:2:3:log",
                               "0:1:3:log", "", ":", "nan:1:3", "uniform(1)"])
              ).map(lambda kv: f"{kv[0]}={kv[1]}"),
    st.text(max_size=20),
)

#: Output paths relative to the working folder: ordinary, nested, escaping, odd.
out_path = st.one_of(
    st.sampled_from(["out", "out/deeper", "../out", "../../../escape", "x" * 300, "/dev/null",
                     "/proc/self/x", "out\0nul", "existing-file", "existing-file/below", ".", "",
                     "results//"]),
    st.text(alphabet="abcXYZ._-/ ", min_size=1, max_size=12),
)


# ---------------------------------------------------------------- properties


@FUZZ
@given(assignments=st.lists(set_assignment, min_size=1, max_size=3))
def test_set_overrides(assignments):
    box = Sandbox()
    try:
        argv = ["critical-speed", "--json"]
        for text in assignments:
            argv += ["--set", text]
        box.run(argv)
    finally:
        box.close()


@FUZZ
@given(text=config_text(), command=st.sampled_from([["config", "check"], ["critical-speed"],
                                                    ["eigen", "--speed", "30"], ["config", "show"]]))
def test_config_files(text, command):
    box = Sandbox()
    try:
        (box.work / "c.toml").write_text(text)
        box.run(command + ["c.toml"])
    finally:
        box.close()


@FUZZ
@given(speed=_in_range(1.0, 100.0), duration=_in_range(0.05, 2.0), dt=_in_range(1e-3, 1e-2),
       y0=_in_range(-0.02, 0.02), out=out_path)
def test_simulate_linear_options(speed, duration, dt, y0, out):
    box = Sandbox()
    try:
        (box.work / "existing-file").write_text("a user's own file\n")
        box.run(["simulate", "linear", "--speed", speed, "--duration", duration, "--output-step", dt,
                 "--y0", y0, "--out", out], out=out)
    finally:
        box.close()


@FUZZ
@given(options=st.lists(st.tuples(st.sampled_from(["--normal-load", "--friction", "--max-creepage",
                                                   "--points", "--wheel-radius", "--rail-radius",
                                                   "--poisson-ratio", "--young-modulus", "--f11"]),
                                  number_text), max_size=3),
       law=st.sampled_from(["linear", "polach", "fastsim", "shen_hedrick_elkins", "nope"]))
def test_creep_curve_options(options, law):
    box = Sandbox()
    try:
        argv = ["creep-curve", "--law", law, "--points", "5", "--out", "curves"]
        for option, value in options:
            argv += [option, value]
        box.run(argv, out="curves")
    finally:
        box.close()


@FUZZ
@given(csv=profile_csv)
def test_profile_files(csv):
    box = Sandbox()
    try:
        (box.work / "wheel.csv").write_text(csv)
        box.run(["profile", "show", "--wheel", "wheel.csv", "--out", "prof"], out="prof")
    finally:
        box.close()


@FUZZ
@given(params=st.lists(sweep_spec, min_size=1, max_size=2),
       analysis=st.sampled_from(["critical-speed", "critical-speed-brent", ":", "os:system", "nope"]),
       samples=st.sampled_from([None, "3", "0", "-1", "1e10", "x"]))
def test_sweep_specs(params, analysis, samples):
    box = Sandbox()
    try:
        argv = ["sweep", "--analysis", analysis, "--out", "sweep", "--quiet"]
        for spec in params:
            argv += ["--param", spec]
        if samples is not None:
            argv += ["--samples", samples]
        box.run(argv, out="sweep")
    finally:
        box.close()


@st.composite
def damaged_results(draw) -> dict:
    """A results.json that names files inside, beside and far outside its folder."""
    target = draw(st.sampled_from(["../secret.png", "../../secret.png", "SECRET_ABS", "/etc/passwd",
                                   "response.png", "", "..", "a/../../secret.png"]))
    figure = draw(st.fixed_dictionaries({}, optional={
        "file": st.just(target), "csv": st.sampled_from([target, "data.csv", "../data.csv"]),
        "x": st.sampled_from(["t", 1, None]), "y": st.sampled_from([["y"], "y", 3, None]),
        "caption": st.text(max_size=10)}))
    junk = st.recursive(st.none() | st.booleans() | st.floats() | st.text(max_size=5),
                        lambda inner: st.lists(inner, max_size=3)
                        | st.dictionaries(st.text(max_size=5), inner, max_size=3), max_leaves=10)
    results = {"linear": {"figures": draw(st.sampled_from([[figure], figure, "x", None]))},
               "nonlinear": {"runs": [{"label": "WS02", "response": figure}]},
               "files": draw(st.sampled_from([{"png": [target]}, [], None]))}
    for key in draw(st.lists(st.sampled_from(["linear", "nonlinear", "bifurcation", "config",
                                              "created_utc", "files"]), max_size=2, unique=True)):
        results[key] = draw(junk)
    return results


@FUZZ
@given(results=damaged_results(), nesting=st.sampled_from([0, 0, 0, 5000]))
def test_report_on_damaged_results(results, nesting):
    box = Sandbox()
    try:
        folder = box.work / "res"
        folder.mkdir()
        text = json.dumps(results).replace('"SECRET_ABS"', json.dumps(str(box.secret)))
        if nesting:
            text = "[" * nesting + "]" * nesting
        (folder / "results.json").write_text(text)
        (folder / "config.toml").write_text('base = "table1"\n')
        (folder / "data.csv").write_text("t,y\n0,1\n1,2\n")
        status, _, _ = box.run(["report", "res"], out="res")
        secret = base64.b64encode(box.secret.read_bytes()).decode()
        for html in folder.glob("*.html"):
            page = html.read_text(errors="replace")
            assert secret not in page and "SECRET-" not in page, "report embedded a file outside its folder"
    finally:
        box.close()
