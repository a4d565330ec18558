"""Elastic vs rigid contact geometry of S1002 on 60E1 1:40, and the bifurcation diagram of the
flanged wheelset on the elastic Delta r(y).

Run: python examples/elastic_contact_bifurcation.py [OUT_DIR]

Writes ``delta_r_rigid_vs_elastic.png`` and ``bifurcation_elastic.png`` and prints the
Hopf speed, the folds and the ramp-down speed.  About 30 s.
"""

import sys
from pathlib import Path


from railstab.analysis.nonlinear_critical_speed import BifurcationSettings, bifurcation_diagram
from railstab.params import load_config
from railstab.profiles import ContactTable, WheelsetTrack, rail_60e1_profile, s1002_profile
from railstab.dynamics.profiled import elastic_flanged_wheelset
from railstab.profiles.elastic import elastic_contact_table
from railstab.report.bifurcation_plots import bifurcation_figure
from railstab.report.plotting import new_figure, save_figure

MM = 1e-3
out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
wheelset = load_config("table1").wheelset
track = WheelsetTrack(s1002_profile(), rail_60e1_profile(), nominal_radius=wheelset.rolling_radius,
                      rail_inclination=1 / 40)
rigid = ContactTable.build(track, lateral_max=12 * MM, step=0.05 * MM).geometry()
elastic = elastic_contact_table(track, wheelset.normal_load)

fig, (dr_ax, load_ax) = new_figure(7.0, 6.4, nrows=2, sharex=True)
y = rigid.lateral / MM
dr_ax.plot(y, rigid.delta_r / MM, ".", ms=2.5, color="C1", label="rigid (one point per wheel)")
dr_ax.plot(y, elastic.delta_r / MM, "-", color="C0", lw=1.4,
           label=f"elastic, Q = {wheelset.normal_load / 1e3:.1f} kN")
dr_ax.set_ylabel("Δr = r_L - r_R [mm]")
dr_ax.set_title("S1002 / 60E1 1:40, gauge 1435, flange back 1360")
points = elastic.points["left"]
for k in range(points["normal_force"].shape[1]):
    load_ax.plot(y, points["normal_force"][:, k] / 1e3, ".", ms=1.5, color=f"C{k}",
                 label=f"left wheel, patch {k + 1} (by load)")
load_ax.set_xlabel("wheelset lateral displacement y [mm]")
load_ax.set_ylabel("normal force [kN]")
for ax in (dr_ax, load_ax):
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
print("wrote", save_figure(fig, out / "delta_r_rigid_vs_elastic.png")[0])

model = elastic_flanged_wheelset(wheelset, track, geometry=elastic)
result = bifurcation_diagram(model, BifurcationSettings(speed_min=5.0, speed_max=100.0, speed_step=1.0,
                                                        max_amplitude=0.03, max_orbits=300))
print(f"Hopf {result.hopf.parameter:.3f} m/s; folds "
      + ", ".join(f"{v:.2f} m/s at {a / MM:.2f} mm" for v, a in result.folds)
      + f"; continuation: {result.branch.status} at {result.branch.amplitudes[-1] / MM:.2f} mm, "
      f"{result.branch.parameters[-1]:.2f} m/s; ramp-down: hunting vanishes at "
      f"{result.ramp.vanishing_parameter:.1f} m/s")
print("wrote", save_figure(bifurcation_figure(result), out / "bifurcation_elastic.png")[0])
