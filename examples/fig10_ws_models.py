"""Regenerate the paper's Figure 10: y(t) of WS01, WS02, WS03 at 15 m/s with Carter's response.

The nonlinear 3D wheelset with master-master contact and a Coulomb-penalty
tangential law, eps_T = 1e7 / 1e8 / 1e9 N/m (Table 2), against Carter's linear
response of the same wheelset without suspension.  Writes the time series (CSV,
Parquet), lateral_response.png and prints the growth rate and period of each.
For the time-step-converged version: railstab simulate nonlinear --model WS01 WS02 WS03 --convergence

Run: python examples/fig10_ws_models.py [OUT_DIR]
"""

import sys

from railstab.analysis.studies import run_ws_models
from railstab.report.nonlinear_outputs import write_ws_runs

out = sys.argv[1] if len(sys.argv) > 1 else "figure10"
runs = run_ws_models(models=("WS01", "WS02", "WS03"))
write_ws_runs(runs, out)
for model, result in runs.results.items():
    metrics = result.metrics()
    print(f"{model}: eps_T = {result.nonlinear.tangential_penalty:.3g} N/m, growth {metrics.growth_rate:+.4f} 1/s, "
          f"period {metrics.period:.4f} s, status {result.status.value}")
print(f"wrote {out}/lateral_response.png")
