"""Options and helpers shared by the sub-commands (no physics here)."""

from __future__ import annotations

import argparse
import sys

from railstab.errors import RailstabInputError
from railstab.io import check_output_dir, dumps_json, staged_output_dir
from railstab.params import Config, load_config


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    """The positional CONFIG and the repeatable ``--set key=value``."""
    parser.add_argument(
        "config", nargs="?", default=None, metavar="CONFIG",
        help="TOML config file or preset name (default: the paper's Table 1 wheelset, 'table1')",
    )
    parser.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
        help="override a field, e.g. --set yaw_stiffness=3e6 or --set analysis.duration=8 "
        "(symbols such as k_psi are accepted); repeatable",
    )


#: Parent of the default output folders, one per command.
DEFAULT_OUT_ROOT = "railstab-out"
OUT_POLICY = ("A rerun of the same command replaces its previous results there as a whole; a folder holding "
              "other files, or the results of another command, is refused before any computation.")


def add_out_argument(parser: argparse.ArgumentParser, command: str, default: bool = True) -> None:
    """``--out``: the results folder of ``command`` (default ``./railstab-out/<command, hyphenated>``).

    ``command`` (the words after ``railstab``, e.g. ``"simulate nonlinear"``) is
    recorded in the folder, so that one command's results are never replaced by
    another's; see :func:`railstab.io.staged_output_dir`.  With ``default=False``
    nothing is written unless ``--out`` is given.
    """
    path = f"{DEFAULT_OUT_ROOT}/{command.replace(' ', '-')}" if default else None
    where = f"default ./{path}" if default else "default: none written"
    parser.add_argument("--out", default=path, metavar="DIR", help=f"results folder ({where}). {OUT_POLICY}")
    parser.set_defaults(out_command=command)


def check_out(args: argparse.Namespace) -> None:
    """Check ``--out`` before the computation (see :func:`railstab.io.check_output_dir`)."""
    if args.out is not None:
        check_output_dir(args.out, args.out_command)


def staged_out(args: argparse.Namespace):
    """The staging folder of ``--out`` (context manager, :func:`railstab.io.staged_output_dir`)."""
    return staged_output_dir(args.out, args.out_command)


def config_from_args(args: argparse.Namespace) -> Config:
    """Load CONFIG and apply the ``--set`` overrides."""
    return load_config(args.config).with_overrides(args.overrides)


def print_json(data) -> None:
    """Print ``data`` as JSON on stdout."""
    sys.stdout.write(dumps_json(data))


def parse_positive(text: str, option: str) -> float:
    """A finite number > 0 from an option value, or an input error naming the option."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise RailstabInputError(option, text, "a finite number > 0") from None
    if not (value > 0 and value < float("inf")):
        raise RailstabInputError(option, text, "a finite number > 0")
    return value
