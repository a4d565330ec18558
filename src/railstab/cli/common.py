"""Options and helpers shared by the sub-commands (no physics here)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from railstab.errors import RailstabInputError
from railstab.io import dumps_json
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


def config_from_args(args: argparse.Namespace) -> Config:
    """Load CONFIG and apply the ``--set`` overrides."""
    return load_config(args.config).with_overrides(args.overrides)


def shown_folder(path) -> str:
    """A folder as printed, with one trailing slash whether given as ``out`` or ``out/``."""
    return os.path.join(os.fspath(Path(path)), "")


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
