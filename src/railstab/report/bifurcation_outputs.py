"""Write a bifurcation analysis into a results folder (the ``bifurcation`` section)."""

from __future__ import annotations

from pathlib import Path

from railstab.analysis.nonlinear_critical_speed import SETTINGS_FIELDS
from railstab.errors import RunStatus
from railstab.io import write_csv_atomic
from railstab.report.bifurcation_plots import bifurcation_figure
from railstab.report.html_parts import unit_key
from railstab.report.plotting import save_figure

METHOD_TEXT = (
    "Nonlinear critical speed of Carter's wheelset with flange contact (dead-band spring), a steeper "
    "rolling-radius difference at the flange root and saturating creep (railstab.dynamics.carter_nonlinear). "
    "The Hopf point of the rest state comes from the eigenvalues of the numerically linearised model; the "
    "branch of hunting cycles is followed from it by single shooting (fixed-step RK4 flow, phase condition "
    "y'(0) = 0) and pseudo-arclength continuation in the speed (falling back to steps in the amplitude, V "
    "unknown, where the arclength corrector fails, e.g. at a steep flange onset of real profiles), with "
    "stability from the Floquet multipliers and each fold refined as the extremum of V(amplitude). A branch "
    "that stops early gives only an upper bound of the nonlinear critical speed (flagged in the summary); "
    "then a second branch is followed from the ramp-down's last hunting cycle, and its fold, when inside the "
    "ramp-down's bracket, is the nonlinear critical speed. The ramp-down (lowering the speed step by step "
    "from large-amplitude hunting) is the independent check: the hunting vanishes at the fold."
)
REFERENCES = [
    "Knudsen, C., Feldberg, R., True, H. (1992). Bifurcations and chaos in a model of a rolling railway "
    "wheelset. Phil. Trans. R. Soc. Lond. A 338, 455–469.",
    "True, H. (1999). On the theory of nonlinear dynamics and its applications in vehicle systems dynamics. "
    "Vehicle System Dynamics 31, 393–421.",
    "Seydel, R. (2010). Practical Bifurcation and Stability Analysis, 3rd ed. Springer.",
    "Polach, O., Kaiser, I. (2012). Comparison of methods analyzing bifurcation and hunting of complex rail "
    "vehicle models. J. Comput. Nonlinear Dynam. 7, 041005.",
]


def write_bifurcation_section(result, folder: Path, figures: bool = True) -> tuple[dict, dict]:
    """CSV tables and the diagram of a :class:`BifurcationResult`; returns (files, section)."""
    files = {"csv": ["bifurcation_branch.csv"], "png": []}
    write_csv_atomic(folder / "bifurcation_branch.csv", result.branch_columns())
    if result.ramp is not None:
        write_csv_atomic(folder / "ramp_down.csv", result.ramp_columns())
        files["csv"].append("ramp_down.csv")
    if result.ramp_branch is not None:
        write_csv_atomic(folder / "bifurcation_ramp_branch.csv", result.branch_columns(result.ramp_branch))
        files["csv"].append("bifurcation_ramp_branch.csv")
    figure = {"csv": "bifurcation_branch.csv", "x": "speed_m_s", "y": ["amplitude_m"], "style": "points",
              "caption": "Hunting amplitude against speed: stable (solid) and unstable (dashed) cycles from "
                         "the continuation, the ramp-down (dots), the Hopf point and the folds."}
    if figures:
        save_figure(bifurcation_figure(result), folder / "bifurcation.png")
        files["png"].append("bifurcation.png")
        figure["file"] = "bifurcation.png"
    status = RunStatus.COMPLETED if result.branch.orbits else RunStatus.SOLVER_FAILURE
    section = {"status": status.value, "method": METHOD_TEXT, "references": REFERENCES,
               "summary": summary_of(result), "figures": [figure]}
    return files, section


def summary_of(result) -> dict:
    """``result.to_dict()`` as results.json keeps it: settings keyed with their units (the report
    labels units from the key suffixes), no note when there is nothing to note."""
    summary = result.to_dict()
    summary["settings"] = {unit_key(name, SETTINGS_FIELDS[name].unit if name in SETTINGS_FIELDS else ""): value
                           for name, value in summary["settings"].items()}
    if not summary["nonlinear_critical_speed_note"]:
        del summary["nonlinear_critical_speed_note"]
    return summary
