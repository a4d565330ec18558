"""Benchmark: the nonlinear multibody simulation of the bogie vehicle and its ramp-down.

Prints one JSON document.  The model is the ``dtu-car`` preset (car body, two bogie
frames, four wheelsets, eight wheels on S1002/60E1 1:40 with tabulated contact
zones) hunting at 60 m/s.  Figures, each with its baseline measured in the same run:

- seconds simulated per second of wall time ("x real time", one core: the kernel is
  single-threaded) with Polach's law and with FASTSIM at the accurate time step
  (0.4 ms: within 1.5 um of a 0.1 ms run over 2 s), FASTSIM on the multibody's default
  grid (12 x 12) and on the creep API's 20 x 20; each the best of ``--repeat`` runs, with
  the slowest beside it (this machine is shared: the spread says how much it varied);
- the same model's right-hand side through ``scipy.integrate.solve_ivp`` (RK45,
  rtol 1e-6: the independent reference path), as a ratio to the compiled loop (whole
  runs, and per right-hand-side evaluation: RK45 takes fewer, larger steps), and the
  two motions' largest difference;
- a ramp-down of the bogie (``dtu-bogie``) over 20 speeds (80 -> 42 m/s, 3 s + 2 s
  each): its wall time (target < 2 min);
- the same car on the master-master link (``[multibody] contact = "master_master"``: the
  3D wheelset's profile-piece pairs on every axle, eight wheel-rail pairs of four pieces
  each) with Polach's law at the same step: its real-time factor (target >= 1 on one core),
  its ratio to the zones' run above (same run, same process), the contact evaluations per
  step (RK4: 4) and the largest lateral difference of the front wheelset between the two
  links (a figure, not a check: on S1002/60E1 1:40 the links differ at the tread's
  two-point contact, see tests/vehicle/test_multibody_master.py); the same run with the
  link's savings switched off (:func:`railstab.dynamics.master_links.set_savings`: the
  broad phase's finer angles, the contact log at recorded evaluations only, the stages'
  Newton starts, the kept warm point and the searches' reach), timed alternately with it
  (``--master-rounds``),
  as wall and process-CPU ratios, and the largest state difference of the two runs (the
  savings change no force beyond the solver's tolerance; the hunting run's sensitivity
  turns that into ~1e-5 m over 1 s); the same with the step-boundary branch rule besides
  (off by default: it moves the motion by as much as the time step's error).

Run: python benchmarks/bench_vehicle.py [--duration 2] [--ramp-speeds 20] [--repeat 3] [--master-duration 1]
[--master-rounds 3]
[--compare-src OTHER/src [--rounds 2]] (the same figures of another checkout, alternately).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import time

import numpy as np
from timing import best_of, compare_from_argv

from railstab.analysis.nonlinear_critical_speed import BifurcationSettings
from railstab.analysis.vehicle_nonlinear import vehicle_ramp_down
from railstab.dynamics.master_links import set_savings
from railstab.dynamics.multibody import (
    equilibrium,
    offset_state,
    simulate,
    state_derivative,
    vehicle_system,
)
from railstab.dynamics.multibody_params import MultibodyParams
from railstab.params import load_config

SPEED = 60.0


def _hunting_run(law: str, duration: float, repeat: int, **settings):
    """(system, state, params, [wall times of the runs], last run) of the dtu-car hunting."""
    config = load_config("dtu-car")
    params = MultibodyParams(creep_law=law, **settings)
    system = vehicle_system(config, params)
    state = offset_state(system, equilibrium(system, SPEED), 3e-3, [0])
    simulate(system, state, SPEED, 0.01, params.time_step)  # compile
    walls = []
    for _ in range(max(1, repeat)):
        wall, run = best_of(lambda: simulate(system, state, SPEED, duration, params.time_step, output_step=1e-3), 1)
        walls.append(wall)
    return system, state, params, walls, run


#: The link's savings switched off (:func:`railstab.dynamics.master_links.set_savings`): the link as it
#: was before them, bit for bit.
SAVINGS_OFF = dict(finer_angles=False, output_log=False, step_branches=False, stage_starts=False, same_point=False,
                   search_reach=False)


def _master_savings(duration: float, rounds: int) -> dict:
    """The master-master run with its savings (the default), without them, and with the step-boundary
    branch rule besides, alternately in one process: best wall and process-CPU seconds of each, and
    the largest difference of the states of the first two."""
    config = load_config("dtu-car")
    params = MultibodyParams(creep_law="polach", contact="master_master")
    system = vehicle_system(config, params)
    state = offset_state(system, equilibrium(system, SPEED), 3e-3, [0])
    simulate(system, state, SPEED, 0.01, params.time_step)  # compile
    settings = {"on": {}, "off": SAVINGS_OFF, "branches": dict(step_branches=True)}
    best = {name: [np.inf, np.inf] for name in settings}
    states = {}
    for _ in range(max(1, rounds)):
        for name, savings in settings.items():
            set_savings(system.model.master, **savings)
            wall, cpu = time.perf_counter(), time.process_time()
            run = simulate(system, state, SPEED, duration, params.time_step, output_step=1e-3)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            best[name] = [min(best[name][0], wall), min(best[name][1], cpu)]
            states[name] = run.states
    set_savings(system.model.master)
    return {"wall": best, "difference": float(np.nanmax(np.abs(states["on"] - states["off"])))}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.0, help="simulated time of each run [s]")
    parser.add_argument("--ivp-duration", type=float, default=0.2, help="simulated time through solve_ivp [s]")
    parser.add_argument("--ramp-speeds", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3, help="runs of each hunting measurement")
    parser.add_argument("--master-duration", type=float, default=1.0,
                        help="simulated time of the master-master run [s] (and of its zones baseline)")
    parser.add_argument("--master-rounds", type=int, default=3,
                        help="alternate rounds of the master-master run with and without its savings")
    args = parser.parse_args(argv)
    from scipy.integrate import solve_ivp

    load_before = os.getloadavg()
    system, state, params, polach_walls, polach = _hunting_run("polach", args.duration, args.repeat)
    _, _, fastsim_params, fastsim_walls, _ = _hunting_run("fastsim", args.duration, args.repeat)
    _, _, _, fastsim_fine_walls, _ = _hunting_run("fastsim", args.duration, args.repeat, creep_grid=(20, 20))
    polach_wall, fastsim_wall = min(polach_walls), min(fastsim_walls)
    compiled_short, short = best_of(lambda: simulate(system, state, SPEED, args.ivp_duration, params.time_step,
                                                     output_step=params.time_step), 2)
    ivp_wall, ivp = best_of(lambda: solve_ivp(lambda t, x: state_derivative(system, x, SPEED),
                                              (0.0, args.ivp_duration), state, rtol=1e-6, atol=1e-9,
                                              t_eval=short.time), 1)
    y = system.index("wheelset 1.y")
    difference = float(np.max(np.abs(ivp.y[y] - short.states[:, y])))
    speeds = 80.0 - 2.0 * np.arange(args.ramp_speeds)
    settings = BifurcationSettings(speed_min=float(speeds[-1]), speed_max=float(speeds[0]), speed_step=2.0,
                                   settle_time=3.0, measure_time=2.0)
    _, _, _, zones_walls, zones_run = _hunting_run("polach", args.master_duration, 1)
    _, _, _, master_walls, master_run = _hunting_run("polach", args.master_duration, 1, contact="master_master")
    zones_wall, master_wall = min(zones_walls), min(master_walls)
    savings = _master_savings(args.master_duration, args.master_rounds)
    (saved_wall, saved_cpu), (plain_wall, plain_cpu) = savings["wall"]["on"], savings["wall"]["off"]
    branch_wall, branch_cpu = savings["wall"]["branches"]
    front = "wheelset 1.y"
    ramp_wall, ramp = best_of(lambda: vehicle_ramp_down(load_config("dtu-bogie"), settings, params), 1)
    load_after = os.getloadavg()
    report = {
        "machine": f"{platform.machine()} {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
        "load_average_1_5_15_before": [round(v, 2) for v in load_before],
        "load_average_1_5_15_after": [round(v, 2) for v in load_after],
        "model": "dtu-car on S1002/60E1 1:40, tabulated contact zones, 60 m/s hunting",
        "states": int(system.free.sum() * 2 + len(system.maxwell_names)),
        "time_step_s": params.time_step,
        "polach_real_time_factor": args.duration / polach_wall,
        "polach_real_time_factor_slowest_run": args.duration / max(polach_walls),
        "fastsim_grid": list(fastsim_params.creep_grid),
        "fastsim_real_time_factor": args.duration / fastsim_wall,
        "fastsim_real_time_factor_slowest_run": args.duration / max(fastsim_walls),
        "fastsim_20x20_real_time_factor": args.duration / min(fastsim_fine_walls),
        "fastsim_20x20_real_time_factor_slowest_run": args.duration / max(fastsim_fine_walls),
        "polach_rhs_us": polach_wall / (4 * round(args.duration / params.time_step)) * 1e6,
        "target_polach_real_time_factor": 10.0,
        "target_fastsim_real_time_factor": 3.0,
        "polach_status": polach.status,
        "solve_ivp_rk45_s": ivp_wall,
        "compiled_same_span_s": compiled_short,
        "ratio_solve_ivp_to_compiled": ivp_wall / compiled_short,
        "solve_ivp_evaluations": int(ivp.nfev),
        "compiled_evaluations": int(4 * round(args.ivp_duration / params.time_step)),
        "ratio_per_evaluation": (ivp_wall / ivp.nfev) / (compiled_short / (4 * round(args.ivp_duration / params.time_step))),
        "target_ratio_solve_ivp_to_compiled": 100.0,
        "solve_ivp_max_difference_m": difference,
        "ramp_down_speeds": int(args.ramp_speeds),
        "ramp_down_bogie_s": ramp_wall,
        "target_ramp_down_s": 120.0,
        "ramp_down_nonlinear_critical_speed_m_s": ramp.nonlinear_critical_speed,
        "master_master_simulated_s": args.master_duration,
        "master_master_real_time_factor": args.master_duration / master_wall,
        "target_master_master_real_time_factor": 1.0,
        "master_master_status": master_run.status,
        "zones_same_span_real_time_factor": args.master_duration / zones_wall,
        "ratio_master_master_to_zones_wall": master_wall / zones_wall,
        "master_master_pairs": int(master_run.system.model.master.coords.shape[0]),
        "master_master_front_lateral_difference_m": float(np.max(np.abs(
            master_run.coordinate(front) - zones_run.coordinate(front)))),
        "master_master_rounds": int(args.master_rounds),
        "master_master_alternate_real_time_factor": args.master_duration / saved_wall,
        "master_master_without_savings_real_time_factor": args.master_duration / plain_wall,
        "ratio_savings_to_without_wall": saved_wall / plain_wall,
        "ratio_savings_to_without_cpu": saved_cpu / plain_cpu,
        "master_master_cpu_real_time_factor": args.master_duration / saved_cpu,
        "master_master_savings_state_difference": savings["difference"],
        "master_master_step_branches_real_time_factor": args.master_duration / branch_wall,
        "master_master_step_branches_cpu_real_time_factor": args.master_duration / branch_cpu,
        "ratio_step_branches_to_without_cpu": branch_cpu / plain_cpu,
    }
    print(json.dumps(report))
    return report


if __name__ == "__main__":
    if not compare_from_argv(__file__, sys.argv[1:]):
        main()
