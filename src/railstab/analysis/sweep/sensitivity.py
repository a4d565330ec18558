"""Statistics of Monte Carlo sweeps: summary of an output and input sensitivities.

Two global sensitivity measures of an output Y to random inputs X_i (Saltelli
et al. 2008, §1.2):

- the standardised regression coefficient SRC_i = b_i sigma_i / sigma_Y of the
  least-squares fit Y ~ b_0 + sum b_i X_i; for a linear model with independent
  inputs SRC_i^2 is the share of Var(Y) due to X_i and sum SRC_i^2 = R^2 = 1;
- Spearman's rank correlation rho_i of X_i and Y, which also captures monotonic
  non-linear dependence.

Designs without a value of Y (NaN: no critical speed) are left out and counted.

References
----------
A. Saltelli et al., *Global Sensitivity Analysis: The Primer*, Wiley, 2008.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from railstab.errors import RailstabInputError


@dataclass(frozen=True)
class Sensitivity:
    """Sensitivities of one output to each input."""

    output: str
    inputs: tuple
    src: np.ndarray  # standardised regression coefficients [-]
    spearman: np.ndarray  # rank correlations [-]
    r_squared: float  # of the linear fit [-]
    used: int  # designs with a finite output
    left_out: int  # designs without (NaN)

    def to_dict(self) -> dict:
        return {"output": self.output, "r_squared": self.r_squared, "designs_used": self.used,
                "designs_without_output": self.left_out,
                "inputs": {name: {"src": float(s), "spearman": float(r)}
                           for name, s, r in zip(self.inputs, self.src, self.spearman)}}


def output_summary(values) -> dict:
    """Count, NaN count, mean, std, min, percentiles 5/50/95 and max of an output."""
    values = np.asarray(values, dtype=float)
    finite = values[np.isfinite(values)]
    out = {"count": int(values.size), "without_value": int(values.size - finite.size)}
    if finite.size:
        p5, p50, p95 = np.percentile(finite, [5, 50, 95])
        out.update(mean=float(finite.mean()), std=float(finite.std(ddof=1)) if finite.size > 1 else 0.0,
                   min=float(finite.min()), p5=float(p5), p50=float(p50), p95=float(p95),
                   max=float(finite.max()))
    return out


#: The most frequent statuses a summary lists.
TOP_STATUSES = 5


def status_counts(statuses) -> dict:
    """{status: number of designs}, the :data:`TOP_STATUSES` most frequent, most frequent first."""
    names, counts = np.unique(np.asarray(statuses, dtype=str), return_counts=True)
    order = np.argsort(-counts, kind="stable")[:TOP_STATUSES]
    return {str(names[k]): int(counts[k]) for k in order}


def sensitivities(frame, inputs, output: str) -> Sensitivity:
    """SRC and Spearman coefficients of ``output`` to each column of ``inputs``.

    Raises
    ------
    RailstabInputError
        Fewer finite designs than inputs + 2, or an input that does not vary.
    """
    inputs = list(inputs)
    x = np.column_stack([np.asarray(frame[name], dtype=float) for name in inputs])
    y = np.asarray(frame[output], dtype=float)
    keep = np.isfinite(y)
    x, y = x[keep], y[keep]
    if y.size < len(inputs) + 2:
        raise RailstabInputError(output, f"{y.size} finite values", f"at least {len(inputs) + 2} designs "
                                 "with a value for a sensitivity analysis")
    spread = x.std(axis=0)
    if np.any(spread == 0) or y.std() == 0:
        name = inputs[int(np.argmin(spread))] if np.any(spread == 0) else output
        raise RailstabInputError(name, "constant", "a varying input and output for sensitivities")
    z = (x - x.mean(axis=0)) / spread
    zy = (y - y.mean()) / y.std()
    design = np.column_stack([np.ones(y.size), z])
    coefficients, *_ = np.linalg.lstsq(design, zy, rcond=None)
    fitted = design @ coefficients
    r_squared = 1.0 - float(np.sum((zy - fitted) ** 2) / np.sum(zy**2))
    rho = np.array([stats.spearmanr(x[:, j], y).statistic for j in range(len(inputs))])
    return Sensitivity(output, tuple(inputs), coefficients[1:], rho, r_squared, int(y.size),
                       int(keep.size - y.size))
