"""``railstab presets`` and ``railstab config show|check``."""

from __future__ import annotations

import shutil
import sys
import textwrap

from railstab.cli.common import add_config_arguments, config_from_args
from railstab.params import list_presets, preset_summary


def register(subparsers) -> None:
    presets = subparsers.add_parser("presets", help="list the presets shipped with railstab")
    presets.set_defaults(func=run_presets)

    config = subparsers.add_parser("config", help="print or check a configuration")
    config_sub = config.add_subparsers(dest="config_command", metavar="ACTION", required=True)
    show = config_sub.add_parser("show", help="print an editable TOML config (a preset or a file)")
    add_config_arguments(show)
    show.set_defaults(func=run_show)
    check = config_sub.add_parser("check", help="validate a config file and report problems")
    add_config_arguments(check)
    check.set_defaults(func=run_check)


def run_presets(args) -> int:
    width = max(60, shutil.get_terminal_size((100, 20)).columns)
    for name in list_presets():
        print(textwrap.fill(preset_summary(name), width=width, initial_indent=f"{name:24s} ",
                            subsequent_indent=" " * 25, break_on_hyphens=False))
    return 0


def run_show(args) -> int:
    sys.stdout.write(config_from_args(args).to_toml())
    return 0


def run_check(args) -> int:
    config = config_from_args(args)
    print(f"{config.source}: valid (sha256 {config.sha256()[:12]})")
    return 0
