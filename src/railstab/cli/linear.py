"""``railstab analyze``, ``critical-speed``, ``eigen`` and ``simulate linear``."""

from __future__ import annotations

import importlib
import math
import sys

from railstab.analysis.linear_study import response_classification, run_linear_study
from railstab.cli.common import (
    SPEED_OPTION, add_config_arguments, add_out_argument, check_out, config_from_args, option_number, print_json,
    shown_folder, staged_out,
)
from railstab.io import write_csv_atomic, write_json_atomic
from railstab.linear import METHODS, MODELS, critical_speed, eigen_analysis, linear_response
from railstab.linear.response import RESPONSE_METHODS
from railstab.params import ANALYSIS_FIELDS
from railstab.params.limits import MAX_OUTPUT_SAMPLES, check_time_steps

#: Modules that add sub-commands under ``railstab simulate`` via ``register_simulate``.
SIMULATE_MODULES = ["railstab.cli.nonlinear"]


def register(subparsers) -> None:
    analyze = subparsers.add_parser(
        "analyze", help="the main job: critical speed, eigen loci and time responses -> results.json, CSV, PNG")
    add_config_arguments(analyze)
    add_out_argument(analyze, "analyze")
    analyze.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    analyze.add_argument("--skip-nonlinear", action="store_true",
                         help="linear analysis only: skip the nonlinear critical speed (bifurcation) "
                              "and the paper's nonlinear models WS01-WS04")
    analyze.add_argument("--skip-ws", action="store_true",
                         help="skip the nonlinear 3D models WS01-WS04 (about 10 s, plus ~50 s of "
                              "compilation on the first run)")
    analyze.add_argument("--quiet", action="store_true", help="no progress bars")
    analyze.set_defaults(func=run_analyze)

    crit = subparsers.add_parser("critical-speed", help="critical speed by Lyapunov's first method")
    add_config_arguments(crit)
    crit.add_argument("--method", choices=METHODS, default="closed-form",
                      help="closed-form (Routh-Hurwitz), brent (scan + Brent) or sweep (the paper's 0.01 m/s steps)")
    crit.add_argument("--model", choices=MODELS, default="full", help="Carter's eqs. (14)-(15), (16)-(17) or (18)-(19)")
    crit.add_argument("--json", action="store_true", help="print JSON")
    crit.set_defaults(func=run_critical_speed)

    eigen = subparsers.add_parser("eigen", help="eigenvalues, modes and stability at one speed")
    add_config_arguments(eigen)
    eigen.add_argument("--speed", required=True, type=SPEED_OPTION, help="forward speed V [m/s], > 0")
    eigen.add_argument("--model", choices=MODELS, default="full")
    eigen.add_argument("--json", action="store_true", help="print JSON")
    eigen.set_defaults(func=run_eigen)

    simulate = subparsers.add_parser("simulate", help="time simulation (linear; nonlinear where available)")
    simulate_sub = simulate.add_subparsers(dest="simulate_model", metavar="MODEL", required=True)
    linear = simulate_sub.add_parser("linear", help="time response of Carter's linear wheelset")
    add_config_arguments(linear)
    linear.add_argument("--speed", required=True, type=SPEED_OPTION, help="forward speed V [m/s], > 0")
    linear.add_argument("--y0", default="0.01", help="initial lateral displacement [m] (default 0.01)",
                        type=option_number("--y0", spec=ANALYSIS_FIELDS["initial_lateral_offset"]))
    linear.add_argument("--duration", default="5", help="duration [s] (default 5)",
                        type=option_number("--duration", spec=ANALYSIS_FIELDS["duration"]))
    linear.add_argument("--dt", default="0.001", help="output time step [s] (default 0.001)",
                        type=option_number("--dt", spec=ANALYSIS_FIELDS["output_step"]))
    linear.add_argument("--method", choices=RESPONSE_METHODS, default="exact")
    add_out_argument(linear, "simulate linear")
    linear.set_defaults(func=run_simulate_linear)
    for module_name in SIMULATE_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            continue
        module.register_simulate(simulate_sub)


def _fmt_speed(speed: float) -> str:
    return f"{speed:.4f} m/s ({speed * 3.6:.2f} km/h)"


def _nonlinear_critical_speed(config, progress: bool):
    """The bifurcation analysis of ``analyze``: (result, None) or (None, why it did not run)."""
    from railstab.analysis.bifurcation import NoHopfPoint
    from railstab.analysis.nonlinear_critical_speed import bifurcation_diagram, bifurcation_inputs

    model, settings = bifurcation_inputs(config)  # a bad [bifurcation] table is an input error
    try:
        return bifurcation_diagram(model, settings, progress=progress), None
    except NoHopfPoint as exc:
        return None, exc.allowed


def run_analyze(args) -> int:
    config = config_from_args(args)
    check_out(args)
    study = run_linear_study(config)
    figures = not args.no_figures
    from railstab.report.linear_outputs import write_linear_section
    from railstab.report.results_folder import write_results_folder

    sections = {"linear": lambda folder: write_linear_section(study, folder, figures)}
    bifurcation, skipped = None, "skipped (--skip-nonlinear)"
    if not args.skip_nonlinear:
        bifurcation, skipped = _nonlinear_critical_speed(config, not args.quiet and sys.stderr.isatty())
    if bifurcation is not None:
        from railstab.report.bifurcation_outputs import write_bifurcation_section

        sections["bifurcation"] = lambda folder: write_bifurcation_section(bifurcation, folder, figures)
    ws_runs = None
    if not (args.skip_nonlinear or args.skip_ws):
        from railstab.dynamics.studies import run_ws_models
        from railstab.report.nonlinear_outputs import write_nonlinear_section

        ws_runs = run_ws_models(config, progress=not args.quiet and sys.stderr.isatty())
        sections["nonlinear"] = lambda folder: write_nonlinear_section(ws_runs, folder, figures)
    files = write_results_folder(args.out, config, sections, args.out_command)
    print(f"railstab analyze: {config.wheelset.name} ({config.source})")
    if study.critical:
        best = study.critical["closed-form"]
        print(f"  critical speed       {_fmt_speed(best.speed)}  [closed form]")
        for method, result in study.critical.items():
            if method != "closed-form":
                print(f"    by {method:<16s} {_fmt_speed(result.speed)}  ({result.evaluations} eigen evaluations)")
        print(f"  hunting frequency    {best.frequency:.4f} Hz, wavelength {best.wavelength:.3f} m "
              f"(Klingel {best.klingel_wavelength:.3f} m)")
        for note in study.notes:
            if note.startswith(("brent:", "sweep:")):
                print(f"    note: {note}")
    else:
        print(f"  no critical speed: {study.no_critical_speed}")
    for row in study.summary()["responses"]:
        growth = row["measured_growth_rate_1_s"]
        growth_text = f", envelope growth {growth:+.4g} 1/s" if growth is not None else ""
        print(f"  V = {row['speed_m_s']:g} m/s: {row['classification']}, max Re λ = "
              f"{row['max_real_part_1_s']:+.4g} 1/s{growth_text}")
    if bifurcation is not None:
        vnl = bifurcation.nonlinear_critical_speed
        bound = "≤ " if bifurcation.critical_speed_is_upper_bound else ""
        print(f"  nonlinear critical speed {bound}{_fmt_speed(vnl)}  [flanged wheelset, "
              f"{bifurcation.model.creep_law_name} creep; ramp-down: {bifurcation.ramp.describe()}]")
        if bifurcation.critical_speed_note:
            print(f"    {bifurcation.critical_speed_note}")
    else:
        print(f"  nonlinear critical speed: not computed: {skipped}")
    if ws_runs is not None:
        for model, result in ws_runs.results.items():
            m = result.metrics()
            print(f"  {model} (eps_T = {result.nonlinear.tangential_penalty:.3g} N/m): {result.status.value}, "
                  f"growth {m.growth_rate:+.4f} 1/s, period {m.period:.4f} s "
                  f"(dt = {result.nonlinear.time_step:g} s)")
    count = sum(len(v) for v in files.values())
    print(f"  wrote {count} files to {args.out}/ (results.json, CSV, PNG, report.html)")
    return 0


def run_critical_speed(args) -> int:
    config = config_from_args(args)
    s = config.analysis
    result = critical_speed(config.wheelset, method=args.method, model=args.model, speed_min=s.speed_min,
                            speed_max=s.speed_max, points=max(s.scan_points, 50), increment=s.sweep_step)
    if args.json:
        print_json(result.to_dict())
        return 0
    print(f"critical speed  {_fmt_speed(result.speed)}  [{result.method}, model {args.model}]")
    print(f"hunting         {result.frequency:.4f} Hz, wavelength {result.wavelength:.3f} m "
          f"(Klingel {result.klingel_wavelength:.3f} m)")
    others = [c for c in result.crossings if not math.isclose(c.speed, result.speed)]
    for crossing in others:
        print(f"also            {crossing.direction} crossing at {_fmt_speed(crossing.speed)}")
    return 0


def run_eigen(args) -> int:
    config = config_from_args(args)
    result = eigen_analysis(config.wheelset, args.speed, model=args.model)
    if args.json:
        print_json(result.to_dict())
        return 0
    print(f"V = {result.speed:g} m/s: {result.classification} (max Re λ = {result.max_real_part:+.6g} 1/s)")
    print(f"{'eigenvalue [1/s]':>32s} {'f [Hz]':>9s} {'zeta':>9s}  mode (y : psi)")
    for mode in result.modes:
        lam = mode.eigenvalue
        shape = " : ".join(f"{abs(v):.3g}∠{math.degrees(math.atan2(v.imag, v.real)):.0f}°" for v in mode.shape)
        print(f"{lam.real:+14.6g} {lam.imag:+14.6g}i {mode.frequency_hz:9.4f} {mode.damping_ratio:9.4f}  {shape}")
    return 0


def run_simulate_linear(args) -> int:
    config = config_from_args(args)
    speed, duration, step, y0 = args.speed, args.duration, args.dt, args.y0
    check_time_steps("--dt", step, duration, step, what="output samples", limit=MAX_OUTPUT_SAMPLES)
    check_out(args)
    response = linear_response(config.wheelset, speed, x0=[y0, 0, 0, 0], duration=duration, step=step,
                               method=args.method)
    eig = eigen_analysis(config.wheelset, speed)
    classification = response_classification(eig, duration)
    from railstab.report.linear_outputs import response_stem
    from railstab.report.linear_plots import response_figure
    from railstab.report.plotting import save_figure

    stem = response_stem(speed)
    with staged_out(args) as stage:
        write_csv_atomic(stage / f"{stem}.csv", response.columns())
        save_figure(response_figure(response, classification), stage / f"{stem}.png")
        write_json_atomic(stage / f"{stem}.json", {
            "speed_m_s": speed, "method": args.method, "classification": classification,
            "max_real_part_1_s": eig.max_real_part, "y0_m": y0, "duration_s": duration,
            "final_lateral_m": float(response.lateral[-1]),
        })
    print(f"V = {speed:g} m/s ({classification}): y({duration:g} s) = {response.lateral[-1] * 1e3:+.4f} mm; "
          f"wrote {shown_folder(args.out)}{stem}.csv, .png, .json")
    return 0
