"""``railstab creep-curve``: force–creepage curves of the creep laws (PNG + CSV)."""

from __future__ import annotations

from railstab.cli.common import (
    add_out_argument, check_out, option_number, option_radius, printed_json, shown_folder,
    staged_out,
)
from railstab.creep.curves import DIRECTIONS, creep_curves
from railstab.creep.names import LAW_NAMES, law_name
from railstab.io import write_bytes_atomic, write_json_atomic, write_text_atomic
from railstab.params import WHEELSET_FIELDS, WheelsetParams


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "creep-curve", help="force-creepage curves of the creep laws side by side -> curves.csv, curves.png",
        description="Hertz contact of a wheel (rolling radius, transverse profile radius) on a rail "
        "(head radius); Kalker's coefficients from his Table E.3 unless --f11/--f22 are given.")
    parser.add_argument("--law", action="append", default=None, metavar="LAW",
                        help=f"creep law, repeatable: {', '.join(LAW_NAMES)} (default: all)")
    parser.add_argument("--normal-load", default=str(WheelsetParams().normal_load),
                        type=option_number("--normal-load", 1.0, 1e7, "N"),
                        help="wheel load N [N], >= 1 N (Hertz's patch of a vanishing load has no size; default: Table 1 N0 = 45371.25 N)")
    parser.add_argument("--friction", default="0.3", type=option_number("--friction", 0.0, 2.0, "-", lower_open=True),
                        help="coefficient of friction mu [-] (default 0.3)")
    parser.add_argument("--direction", choices=DIRECTIONS, default="longitudinal",
                        help="creepage varied (default longitudinal)")
    parser.add_argument("--max-creepage", default="0.01",
                        type=option_number("--max-creepage", 0.0, 10.0, lower_open=True),
                        help="largest creepage [-] ([1/m] for spin)")
    parser.add_argument("--points", default="201", type=option_number("--points", 2, 100_000, integer=True),
                        help="number of creepage values (default 201)")
    parser.add_argument("--wheel-radius", default="0.45",
                        type=option_number("--wheel-radius", spec=WHEELSET_FIELDS["rolling_radius"]),
                        help="wheel rolling radius [m] (default 0.45)")
    parser.add_argument("--wheel-profile-radius", default="inf", type=option_radius("--wheel-profile-radius"),
                        help="wheel transverse profile radius [m], > 0 convex, < 0 concave, inf conical (default)")
    parser.add_argument("--rail-radius", default="0.3", type=option_radius("--rail-radius"),
                        help="rail head transverse radius [m] (default 0.3)")
    parser.add_argument("--young-modulus", default="2.1e11", type=option_number("--young-modulus", 1e6, 1e13, "Pa"),
                        help="E [Pa] (default 2.1e11)")
    parser.add_argument("--poisson-ratio", default="0.3", type=option_number("--poisson-ratio", 0.0, 0.5, "-",
                                                                             upper_open=True),
                        help="nu [-] (default 0.3)")
    for name, unit in (("f11", "N"), ("f22", "N"), ("f23", "N m"), ("f33", "N m^2")):
        parser.add_argument(f"--{name}", default=None, type=option_number(f"--{name}", spec=WHEELSET_FIELDS[name]),
                            help=f"user creep coefficient {name} [{unit}] "
                            "(the Carter setting; --f11 and --f22 together replace Kalker's table)")
    add_out_argument(parser, "creep-curve")
    parser.add_argument("--json", action="store_true", help="print the summary (as in summary.json) as JSON")
    parser.set_defaults(func=run_creep_curve)


def run_creep_curve(args) -> int:
    from railstab.creep import creep_law, hertz_contact

    names = [law_name(n) for n in (args.law or LAW_NAMES)]
    load = args.normal_load
    contact = hertz_contact(load, (1.0 / args.wheel_radius, args.wheel_profile_radius), (0.0, args.rail_radius),
                            young_modulus=args.young_modulus, poisson_ratio=args.poisson_ratio)
    user = {k: getattr(args, k) for k in ("f11", "f22", "f23", "f33") if getattr(args, k) is not None}
    common = dict(normal_force=load, friction=args.friction, poisson_ratio=args.poisson_ratio)
    if user:
        source = dict(semi_axis_a=contact.semi_axis_a, semi_axis_b=contact.semi_axis_b,
                      **user)
    else:
        source = dict(contact=contact)
    laws = {name: creep_law(name, **common, **source) for name in names}
    check_out(args)
    curves = creep_curves(laws, args.direction, args.max_creepage, args.points)
    from railstab.report.creep_plots import creep_curves_png

    summary = {"direction": args.direction, "normal_load_N": load, "saturation_force_N": curves.saturation_force,
               "contact": {"semi_axis_a_m": contact.semi_axis_a, "semi_axis_b_m": contact.semi_axis_b,
                           "penetration_m": contact.penetration, "max_pressure_Pa": contact.max_pressure},
               "laws": {n: {"f11_N": law.f11, "f22_N": law.f22, "f23_Nm": law.f23, "f33_Nm2": law.f33}
                        for n, law in laws.items()}}
    with staged_out(args) as stage:
        write_text_atomic(stage / "curves.csv", curves.to_csv_text())
        write_bytes_atomic(stage / "curves.png", creep_curves_png(curves))
        write_json_atomic(stage / "summary.json", summary)
    if not printed_json(args, summary):
        print(f"wrote {shown_folder(args.out)}curves.csv, curves.png, summary.json ({len(laws)} laws, "
              f"{args.direction})")
    return 0
