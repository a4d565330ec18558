"""``railstab report RESULTS_DIR``: rebuild ``report.html`` from a saved results folder."""

from __future__ import annotations

from railstab.io import output_file


def register(subparsers) -> None:
    report = subparsers.add_parser(
        "report", help="rebuild the self-contained report.html of a results folder (results.json, config.toml, "
        "CSV, figures)")
    report.add_argument("results_dir", metavar="RESULTS_DIR", help="a folder written by `railstab analyze`")
    report.add_argument("--output", default=None, metavar="FILE",
                        help="where to write the report (default RESULTS_DIR/report.html, replaced in place: "
                             "the one file of a results folder that is updated, not the whole folder)")
    report.set_defaults(func=run_report)


def run_report(args) -> int:
    from railstab.report.html import REPORT_NAME, folder_path, write_report  # matplotlib: only here

    option, path = ("--output", args.output) if args.output else ("RESULTS_DIR", folder_path(args.results_dir)
                                                                  / REPORT_NAME)
    with output_file(path, option):
        written = write_report(args.results_dir, args.output)
    print(f"railstab report: wrote {written}")
    return 0
