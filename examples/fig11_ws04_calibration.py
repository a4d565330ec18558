"""Regenerate the paper's Figure 11: calibrate eps_T so that WS04 matches Carter at 15 m/s.

Least squares on y(t) over the run; prints the misfit curve and the calibrated
value beside the paper's 3.6e7 N/m (the converged model finds the optimum at the
upper bound: no eps_T reproduces Carter's growing response, see the README).

Run: python examples/fig11_ws04_calibration.py
"""

from railstab.analysis.calibration import calibrate_tangential_penalty
from railstab.analysis.studies import ws_model

wheelset, nonlinear = ws_model("WS04")
result = calibrate_tangential_penalty(wheelset, nonlinear, scan_points=8)
for point in result.curve:
    print(f"eps_T = {point['penalty']:.3g} N/m: RMS misfit {point['misfit'] * 1e3:.2f} mm")
print(f"calibrated eps_T = {result.penalty:.3g} N/m (paper: {result.paper_value:.3g}); misfit "
      f"{result.misfit * 1e3:.2f} mm of a {result.target_rms * 1e3:.2f} mm target RMS"
      f"{' (at the search bound)' if result.at_bound else ''}")
