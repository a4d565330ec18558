"""Write a linear study: ``results.json``, CSV tables, PNG figures and ``report.html``.

Layout of the output folder::

    results.json                 every number (SI units; km/h where named); schema in
                                 :mod:`railstab.report.html`
    config.toml                  the exact inputs
    eigen_loci.csv               eigenvalues of A(V) over the speed scan
    response_V<speed>.csv        y, psi, y', psi' against t, one per response speed
    root_locus.png, stability.png, response_V<speed>.png
    report.html                  the self-contained report of all of the above
"""

from __future__ import annotations

from pathlib import Path

from railstab.io import write_csv_atomic
from railstab.report.linear_plots import response_figure, root_locus_figure, stability_figure
from railstab.report.plotting import save_figure
from railstab.report.results_folder import write_results_folder


def response_stem(speed: float) -> str:
    """File stem of a response at speed V (``response_V74.26``)."""
    return f"response_V{speed:g}"


def linear_figure_specs(study, figures: bool = True) -> list[dict]:
    """The FIGURE entries of ``results.json["linear"]["figures"]`` (see :mod:`railstab.report.html`).

    Without ``figures`` the entries keep their CSV columns (the report draws them) but no file;
    the root locus, which has no CSV form, is left out.
    """
    settings = study.config.analysis
    specs = [
        {"section": "loci", "file": "root_locus.png",
         "caption": f"Root locus: eigenvalues λ of A(V) for V = {settings.speed_min:g} to {settings.speed_max:g} "
                    f"m/s ({settings.scan_points} speeds), coloured by speed. The hunting pair crosses the "
                    "imaginary axis at the critical speed."},
        {"section": "loci", "file": "stability.png", "csv": "eigen_loci.csv", "x": "speed_m_s",
         "y": ["max_real_part_1_s"],
         "caption": "Largest real part of the eigenvalues of A(V) (top) and damping ratio ζ = −Re λ/|λ| of "
                    "the least-damped oscillatory mode (bottom) against speed; dashed: the critical speed."},
    ]
    for response, classification in zip(study.responses, study.classifications):
        stem = response_stem(response.speed)
        specs.append({"section": "responses", "file": f"{stem}.png", "csv": f"{stem}.csv", "x": "time_s",
                      "y": ["y_m"],
                      "caption": f"Lateral displacement y(t) at V = {response.speed:g} m/s from "
                                 f"y0 = {settings.initial_lateral_offset:g} m ({classification})."})
    if not figures:
        specs = [{k: v for k, v in spec.items() if k != "file"} for spec in specs if "csv" in spec]
    return specs


def linear_section(study, figures: bool = True) -> dict:
    """The ``linear`` entry of ``results.json``: the study's numbers and its FIGUREs."""
    linear = study.summary()
    for row, response in zip(linear["responses"], study.responses):
        row["csv"] = f"{response_stem(response.speed)}.csv"
    linear["figures"] = linear_figure_specs(study, figures)
    return linear


def write_linear_section(study, folder: Path, figures: bool = True) -> tuple[dict, dict]:
    """Write the linear study's CSV tables and figures; returns (files by kind, section)."""
    files = {"csv": ["eigen_loci.csv"], "png": []}
    write_csv_atomic(folder / "eigen_loci.csv", study.loci.columns())
    for response in study.responses:
        stem = response_stem(response.speed)
        write_csv_atomic(folder / f"{stem}.csv", response.columns())
        files["csv"].append(f"{stem}.csv")
    if figures:
        vc = study.critical_speed
        save_figure(root_locus_figure(study.loci, vc), folder / "root_locus.png")
        save_figure(stability_figure(study.loci, vc), folder / "stability.png")
        files["png"] += ["root_locus.png", "stability.png"]
        for response, classification in zip(study.responses, study.classifications):
            stem = response_stem(response.speed)
            save_figure(response_figure(response, classification), folder / f"{stem}.png")
            files["png"].append(f"{stem}.png")
    return files, linear_section(study, figures)


def write_linear_study(study, out_dir, figures: bool = True) -> dict:
    """Write a linear study into ``out_dir`` atomically (nothing half-written on error)."""
    return write_results_folder(out_dir, study.config,
                                {"linear": lambda folder: write_linear_section(study, folder, figures)})
