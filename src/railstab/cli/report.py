"""``railstab report RESULTS_DIR``: rebuild ``report.html`` from a saved results folder."""

from __future__ import annotations


def register(subparsers) -> None:
    report = subparsers.add_parser(
        "report", help="rebuild the self-contained report.html of a results folder (results.json, config.toml, "
        "CSV, figures)")
    report.add_argument("results_dir", metavar="RESULTS_DIR", help="a folder written by `railstab analyze`")
    report.add_argument("--output", default=None, metavar="FILE",
                        help="where to write the report (default RESULTS_DIR/report.html)")
    report.set_defaults(func=run_report)


def run_report(args) -> int:
    from railstab.report.html import write_report

    path = write_report(args.results_dir, args.output)
    print(f"railstab report: wrote {path}")
    return 0
