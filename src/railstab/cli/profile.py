"""``railstab profile show|contact-geometry|conicity``: profiles, contact geometry, EN 15302."""

from __future__ import annotations

import math

import numpy as np

from railstab.cli.common import (
    add_config_arguments, add_out_argument, check_out, config_from_args, option_number,
    option_type, printed_json, staged_out,
)
from railstab.errors import RailstabInputError
from railstab.io import write_csv_atomic, write_json_atomic

MM = 1e-3


def register(subparsers) -> None:
    profile = subparsers.add_parser("profile", help="wheel/rail profiles, contact geometry, equivalent conicity")
    sub = profile.add_subparsers(dest="profile_command", metavar="ACTION", required=True)
    show = sub.add_parser("show", help="profiles on track: plot, CSV export and a summary")
    _add_track_arguments(show, "profile show")
    show.set_defaults(func=run_show)

    geometry = sub.add_parser("contact-geometry", help="rigid contact geometry versus lateral displacement")
    _add_track_arguments(geometry, "profile contact-geometry")
    geometry.add_argument("--lateral-max", default="0.010", type=option_number("--lateral-max", 0.0, 0.05, "m",
                                                                               lower_open=True),
                          help="largest |y| [m] (default 0.010)")
    geometry.add_argument("--step", default="0.0001", type=option_number("--step", 1e-6, 0.05, "m"),
                          help="step of y [m] (default 0.0001)")
    geometry.add_argument("--yaw", default="0", type=option_number("--yaw", -0.1, 0.1, "rad", lower_open=True,
                                                                   upper_open=True),
                          help="yaw angle [rad] (default 0)")
    geometry.set_defaults(func=run_contact_geometry)

    conicity = sub.add_parser("conicity", help="EN 15302 equivalent conicity versus amplitude")
    _add_track_arguments(conicity, "profile conicity")
    conicity.add_argument("--amplitude-max", default="0.008",
                          type=option_number("--amplitude-max", 0.0, 0.02, "m", lower_open=True),
                          help="largest amplitude [m] (default 0.008)")
    conicity.add_argument("--amplitude-step", default="0.0005",
                          type=option_number("--amplitude-step", 1e-6, 0.02, "m"),
                          help="amplitude step [m] (default 0.0005)")
    conicity.add_argument("--method", choices=("integration", "harmonic", "both"), default="both",
                          help="EN 15302 Annex B integration, harmonic linearisation, or both (default)")
    conicity.add_argument("--critical-speed", action="store_true",
                          help="Carter critical speed of the config's wheelset with each gamma_e")
    conicity.set_defaults(func=run_conicity)


def _add_track_arguments(parser, command: str) -> None:
    add_config_arguments(parser)
    parser.add_argument("--wheel", help="wheel profile: S1002 or a CSV file (mm)")
    parser.add_argument("--rail", help="rail profile: 60E1 or a CSV file (mm)")
    parser.add_argument("--wheel-right", help="right wheel profile (default: the left one mirrored)")
    parser.add_argument("--rail-right", help="right rail profile (default: the left one mirrored)")
    parser.add_argument("--inclination", type=option_type(_parse_inclination, "--inclination"),
                        help="rail inclination, e.g. 1/40, 1/20 or 0.025")
    parser.add_argument("--gauge", type=option_number("--gauge", spec=lambda: _track_field("gauge")),
                        help="track gauge [m] (default 1.435)")
    parser.add_argument("--flange-back-spacing",
                        type=option_number("--flange-back-spacing", spec=lambda: _track_field("flange_back_spacing")),
                        help="flange back spacing [m] (default 1.360)")
    parser.add_argument("--nominal-radius", type=option_number("--nominal-radius",
                                                               spec=lambda: _track_field("nominal_radius")),
                        help="rolling radius at the taping line [m] (default: wheelset.rolling_radius)")
    parser.add_argument("--smoothing", type=option_number("--smoothing", spec=lambda: _track_field("smoothing")),
                        help="cut-off wavelength [m] for smoothing CSV profiles (default none)")
    add_out_argument(parser, command, default=False)
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def _track_field(name: str):
    """The field spec of a ``[profiles]`` key (imported when an option needs it: profiles load slowly)."""
    from railstab.profiles.settings import SMOOTHING
    from railstab.profiles.track import TRACK_FIELDS

    return SMOOTHING if name == "smoothing" else TRACK_FIELDS[name]


def _parse_inclination(text: str) -> float:
    """'1/40' or '0.025' -> the tangent, in the range of ``rail_inclination``."""
    numerator, slash, denominator = text.partition("/")
    spec = _track_field("rail_inclination")
    allowed = f"a ratio like 1/40 or a number like 0.025, {spec.allowed()}"
    try:
        value = float(numerator) / float(denominator) if slash else float(numerator)
    except (ValueError, ZeroDivisionError, OverflowError):
        raise RailstabInputError("--inclination", text, allowed) from None
    try:
        return spec.check(value)
    except RailstabInputError:
        raise RailstabInputError("--inclination", text, allowed) from None


def _track(args):
    from railstab.profiles import track_from_config

    config = config_from_args(args)
    check_out(args)
    overrides = {
        "wheel": args.wheel, "rail": args.rail, "wheel_right": args.wheel_right, "rail_right": args.rail_right,
        "rail_inclination": args.inclination, "gauge": args.gauge, "flange_back_spacing": args.flange_back_spacing,
        "nominal_radius": args.nominal_radius, "smoothing": args.smoothing,
    }
    return config, track_from_config(config, **overrides)


def run_show(args) -> int:
    from railstab.profiles import write_profile_csv
    from railstab.analysis.profile_study import track_summary

    _, track = _track(args)
    summary = track_summary(track)
    if args.out:
        from railstab.report.profile_plots import profiles_figure
        from railstab.report.plotting import save_figure

        with staged_out(args) as stage:
            for side, (wheel, rail) in track.sides().items():
                write_profile_csv(wheel, stage / f"wheel_{side}.csv")
                write_profile_csv(rail, stage / f"rail_{side}.csv")
            save_figure(profiles_figure(track), stage / "profiles.png")
            write_json_atomic(stage / "profiles.json", summary)
    lines = [f"railstab profile show: {track.wheel.name} on {track.rail.name}, "
             f"inclination {track.rail_inclination:.4g}, gauge {track.gauge:g} m, "
             f"flange back spacing {track.flange_back_spacing:g} m, r0 {track.nominal_radius:g} m"]
    for key, value in summary["centred"].items():
        lines.append(f"  centred: {key:28s} {value:.6g}")
    if not printed_json(args, summary):
        print("\n".join(lines))
    return 0


def _lateral_grid(args):
    lateral_max, step = args.lateral_max, args.step
    if step > lateral_max:
        raise RailstabInputError("--lateral-max", args.lateral_max, "a value in [step, 0.05] m")
    return lateral_max, step


def run_contact_geometry(args) -> int:
    from railstab.profiles import ContactTable
    from railstab.analysis.profile_study import geometry_summary

    _, track = _track(args)
    lateral_max, step = _lateral_grid(args)
    yaw = args.yaw
    table = ContactTable.build(track, lateral_max=lateral_max, step=step)
    geometry = table.geometry() if yaw == 0 else _yawed(track, table.lateral, yaw)
    summary = geometry_summary(geometry)
    if args.out:
        from railstab.report.profile_plots import contact_points_figure, delta_r_figure
        from railstab.report.plotting import save_figure

        with staged_out(args) as stage:
            write_csv_atomic(stage / "contact_geometry.csv", geometry.to_columns())
            save_figure(contact_points_figure(geometry), stage / "contact_points.png")
            save_figure(delta_r_figure(geometry), stage / "delta_r.png")
            write_json_atomic(stage / "contact_geometry.json", summary)
    lines = [f"railstab profile contact-geometry: {track.wheel.name} on {track.rail.name}, "
             f"|y| <= {lateral_max:g} m, step {step:g} m, yaw {yaw:g} rad"]
    for row in summary["samples"]:
        lines.append(f"  y {row['lateral'] * 1e3:+7.2f} mm: delta_r {row['delta_r'] * 1e3:+8.4f} mm, "
                     f"roll {row['roll']:+.3e} rad, contact angles {math.degrees(row['contact_angle_left']):5.2f}"
                     f" / {math.degrees(row['contact_angle_right']):5.2f} deg")
    for jump in summary["jumps"]:
        lines.append(f"  contact jump ({jump['side']}) at y = {jump['lateral'] * 1e3:+.3f} mm: wheel "
                     f"{jump['wheel_from'] * 1e3:+.2f} -> {jump['wheel_to'] * 1e3:+.2f} mm")
    if summary["flange_contact_lateral"] is not None:
        lines.append(f"  flange contact (angle > 45 deg) from |y| = {summary['flange_contact_lateral'] * 1e3:.2f} mm")
    if not printed_json(args, summary):
        print("\n".join(lines))
    return 0


def _yawed(track, lateral, yaw):
    from railstab.profiles import contact_geometry

    return contact_geometry(track, lateral, yaw)


def run_conicity(args) -> int:
    from railstab.profiles import ContactTable
    from railstab.analysis.profile_study import conicity_study

    config, track = _track(args)
    amplitude_max, amplitude_step = args.amplitude_max, args.amplitude_step
    if amplitude_step > amplitude_max:
        raise RailstabInputError("--amplitude-max", args.amplitude_max, "a value in [amplitude step, 0.02] m")
    amplitudes = np.arange(amplitude_step, amplitude_max + 0.5 * amplitude_step, amplitude_step)
    table = ContactTable.build(track, lateral_max=min(0.05, amplitude_max * 2 + 0.004), step=0.02 * MM)
    methods = ("integration", "harmonic") if args.method == "both" else (args.method,)
    study = conicity_study(table.geometry(), amplitudes, methods,
                           wheelset=config.wheelset if args.critical_speed else None)
    if args.out:
        from railstab.report.profile_plots import conicity_figure
        from railstab.report.plotting import save_figure

        with staged_out(args) as stage:
            write_csv_atomic(stage / "conicity.csv", study["columns"])
            save_figure(conicity_figure(study["curves"], study.get("speeds")), stage / "conicity.png")
            write_json_atomic(stage / "conicity.json", study["summary"])
    lines = [f"railstab profile conicity: {track.wheel.name} on {track.rail.name}, inclination "
             f"{track.rail_inclination:.4g}, gauge {track.gauge:g} m, flange back {track.flange_back_spacing:g} m"]
    for method, values in study["summary"]["conicity_at"].items():
        text = ", ".join(f"{a}: {v:.4f}" if v is not None else f"{a}: n/a" for a, v in values.items())
        lines.append(f"  {method:12s} {text}")
    if not printed_json(args, study["summary"]):
        print("\n".join(lines))
    return 0
