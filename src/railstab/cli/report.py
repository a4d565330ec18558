"""``railstab report RESULTS_DIR``: rebuild ``report.html`` from a saved results folder."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from railstab.io import output_file


def register(subparsers) -> None:
    report = subparsers.add_parser(
        "report", help="rebuild the self-contained report.html of a results folder (results.json, config.toml, "
        "CSV, figures)")
    report.add_argument("results_dir", metavar="RESULTS_DIR", help="a folder written by `railstab analyze`")
    report.add_argument("--out", default=None, metavar="DIR",
                        help="write DIR/report.html, a copy (default RESULTS_DIR/report.html, replaced in place: "
                             "the one file of a results folder that is updated, not the whole folder)")
    # The former spelling, a file name, kept for one release.
    report.add_argument("--output", default=None, metavar="FILE", help=argparse.SUPPRESS)
    report.set_defaults(func=run_report)


def run_report(args) -> int:
    from railstab.report.html import REPORT_NAME, folder_path, write_report  # matplotlib: only here

    if args.output and not args.quiet:
        print("railstab report: --output FILE is deprecated; use --out DIR (writes DIR/report.html)",
              file=sys.stderr)
        option, path = "--output", Path(args.output)
    elif args.out:
        option, path = "--out", Path(args.out) / REPORT_NAME
    else:
        option, path = "RESULTS_DIR", folder_path(args.results_dir) / REPORT_NAME
    with output_file(path, option):
        written = write_report(args.results_dir, path)
    print(f"railstab report: wrote {written}")
    return 0
