"""``railstab creep-curve``: force–creepage curves of the creep laws (PNG + CSV)."""

from __future__ import annotations

import math

from railstab.cli.common import parse_positive, shown_folder
from railstab.creep import LAWS, creep_curves, creep_law, hertz_contact, law_name
from railstab.creep.curves import DIRECTIONS
from railstab.errors import RailstabInputError
from railstab.io import staged_output_dir, write_bytes_atomic, write_json_atomic, write_text_atomic
from railstab.params import WheelsetParams


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "creep-curve", help="force-creepage curves of the creep laws side by side -> curves.csv, curves.png",
        description="Hertz contact of a wheel (rolling radius, transverse profile radius) on a rail "
        "(head radius); Kalker's coefficients from his Table E.3 unless --f11/--f22 are given.")
    parser.add_argument("--law", action="append", default=None, metavar="LAW",
                        help=f"creep law, repeatable: {', '.join(LAWS)} (default: all)")
    parser.add_argument("--normal-load", default=str(WheelsetParams().normal_load),
                        help="wheel load N [N] (default: Table 1 N0 = 45371.25 N)")
    parser.add_argument("--friction", default="0.3", help="coefficient of friction mu [-] (default 0.3)")
    parser.add_argument("--direction", choices=DIRECTIONS, default="longitudinal",
                        help="creepage varied (default longitudinal)")
    parser.add_argument("--max-creepage", default="0.01", help="largest creepage [-] ([1/m] for spin)")
    parser.add_argument("--points", default="201", help="number of creepage values (default 201)")
    parser.add_argument("--wheel-radius", default="0.45", help="wheel rolling radius [m] (default 0.45)")
    parser.add_argument("--wheel-profile-radius", default="inf",
                        help="wheel transverse profile radius [m], > 0 convex, < 0 concave, inf conical (default)")
    parser.add_argument("--rail-radius", default="0.3", help="rail head transverse radius [m] (default 0.3)")
    parser.add_argument("--young-modulus", default="2.1e11", help="E [Pa] (default 2.1e11)")
    parser.add_argument("--poisson-ratio", default="0.3", help="nu [-] (default 0.3)")
    for name, unit in (("f11", "N"), ("f22", "N"), ("f23", "N m"), ("f33", "N m^2")):
        parser.add_argument(f"--{name}", default=None, help=f"user creep coefficient {name} [{unit}] "
                            "(the Carter setting; --f11 and --f22 together replace Kalker's table)")
    parser.add_argument("--out", default="railstab-creep", help="output folder (default ./railstab-creep)")
    parser.set_defaults(func=run_creep_curve)


def _number(text, option):
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise RailstabInputError(option, text, "a finite number") from None
    if not math.isfinite(value):
        raise RailstabInputError(option, text, "a finite number")
    return value


def _curvature(text, option):
    """1/radius [1/m] from a radius option ('inf' for a straight profile)."""
    try:
        radius = float(text)
    except (TypeError, ValueError):
        raise RailstabInputError(option, text, "a radius [m] != 0, or inf") from None
    if radius == 0.0 or math.isnan(radius):
        raise RailstabInputError(option, text, "a radius [m] != 0, or inf")
    return 0.0 if math.isinf(radius) else 1.0 / radius


def _count(text, option):
    try:
        value = int(text)
    except (TypeError, ValueError):
        raise RailstabInputError(option, text, "an integer >= 2") from None
    return value


def run_creep_curve(args) -> int:
    names = [law_name(n) for n in (args.law or list(LAWS))]
    load = parse_positive(args.normal_load, "--normal-load")
    contact = hertz_contact(
        load, (1.0 / parse_positive(args.wheel_radius, "--wheel-radius"),
               _curvature(args.wheel_profile_radius, "--wheel-profile-radius")),
        (0.0, _curvature(args.rail_radius, "--rail-radius")),
        young_modulus=_number(args.young_modulus, "--young-modulus"),
        poisson_ratio=_number(args.poisson_ratio, "--poisson-ratio"))
    user = {k: getattr(args, k) for k in ("f11", "f22", "f23", "f33") if getattr(args, k) is not None}
    common = dict(normal_force=load, friction=_number(args.friction, "--friction"),
                  poisson_ratio=_number(args.poisson_ratio, "--poisson-ratio"))
    if user:
        source = dict(semi_axis_a=contact.semi_axis_a, semi_axis_b=contact.semi_axis_b,
                      **{k: _number(v, f"--{k}") for k, v in user.items()})
    else:
        source = dict(contact=contact)
    laws = {name: creep_law(name, **common, **source) for name in names}
    curves = creep_curves(laws, args.direction, _number(args.max_creepage, "--max-creepage"),
                          _count(args.points, "--points"))
    from railstab.report.creep_plots import creep_curves_png

    summary = {"direction": args.direction, "normal_load_N": load, "saturation_force_N": curves.saturation_force,
               "contact": {"semi_axis_a_m": contact.semi_axis_a, "semi_axis_b_m": contact.semi_axis_b,
                           "penetration_m": contact.penetration, "max_pressure_Pa": contact.max_pressure},
               "laws": {n: {"f11_N": law.f11, "f22_N": law.f22, "f23_Nm": law.f23, "f33_Nm2": law.f33}
                        for n, law in laws.items()}}
    with staged_output_dir(args.out) as stage:
        write_text_atomic(stage / "curves.csv", curves.to_csv_text())
        write_bytes_atomic(stage / "curves.png", creep_curves_png(curves))
        write_json_atomic(stage / "summary.json", summary)
    print(f"wrote {shown_folder(args.out)}curves.csv, curves.png, summary.json ({len(laws)} laws, {args.direction})")
    return 0
