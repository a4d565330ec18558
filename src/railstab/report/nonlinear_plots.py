"""Figures of the nonlinear wheelset: lateral response against Carter's (Figures 10, 11).

matplotlib with the Agg backend (no display needed); PNG files.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from railstab.io import write_bytes_atomic  # noqa: E402


def _save(fig, path) -> None:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=150)
    plt.close(fig)
    write_bytes_atomic(path, buffer.getvalue())


def plot_lateral_responses(path, curves, title: str, linear=None, linear_label: str = "Carter (linear)") -> None:
    """y(t) of several runs (and Carter's linear response) in one PNG.

    Parameters
    ----------
    path : path-like
        PNG file to write.
    curves : list of (label, time [s], y [m], status str)
    title : str
    linear : (time [s], y [m]) or None
        Carter's linear response of the same wheelset.
    linear_label : str
        Its legend entry, saying which wheelset it is (:func:`railstab.analysis.studies.carter_label`).
    """
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    if linear is not None:
        ax.plot(linear[0], 1e3 * linear[1], color="black", lw=1.2, ls="--", label=linear_label)
    for label, time, lateral, status in curves:
        suffix = "" if status == "completed" else f" [{status}]"
        ax.plot(time, 1e3 * lateral, lw=1.0, label=f"{label}{suffix}")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("lateral displacement y [mm]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    entries = len(curves) + (linear is not None)
    fig.legend(loc="outside lower center", fontsize=8, frameon=False,  # below the axes: never over y(t)
               ncol=2 if entries > 3 else 1)
    _save(fig, path)


def plot_misfit_curve(path, penalties, misfits, best=None, paper=None,
                      parameter: str = "tangential_penalty") -> None:
    """Misfit of y(t) against Carter's as a function of the calibrated parameter (log axis)."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.loglog(penalties, 1e3 * misfits, "o-", ms=3, label="RMS misfit")
    if best is not None:
        ax.axvline(best, color="tab:red", lw=1, label=f"calibrated {best:.3g}")
    if paper is not None:
        ax.axvline(paper, color="gray", ls=":", lw=1, label=f"paper WS04 {paper:.3g} N/m")
    units = {"tangential_penalty": "epsilon_T [N/m]", "tangential_damping": "c_T [N s/m]",
             "normal_penalty": "epsilon_N [N/m]", "friction_coefficient": "mu [-]"}
    ax.set_xlabel(units.get(parameter, parameter))
    ax.set_ylabel("RMS of y_nonlinear - y_Carter [mm]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)


def plot_growth_rates(path, speeds, curves, title: str) -> None:
    """Hunting-mode real part against speed for several models, with the zero line.

    Parameters
    ----------
    path : path-like
        PNG file to write.
    speeds : ndarray
        V [m/s].
    curves : list of (label, real parts [1/s], critical speed [m/s] or NaN)
    title : str
    """
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.axhline(0.0, color="grey", lw=0.8)
    for label, sigma, critical in curves:
        line, = ax.plot(speeds, sigma, lw=1.4, label=f"{label}: V_c = {critical:.2f} m/s")
        ax.axvline(critical, color=line.get_color(), lw=0.8, ls=":")
    ax.set_xlabel("speed V [m/s]")
    ax.set_ylabel("hunting-mode real part [1/s]")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, path)
