"""Figures of a run and its analysis: the report's signals.png, speed.png, dispersion.png.

Each ``plot_*`` draws into ``ax`` (a new figure when None) and returns the
Axes; nothing is written or shown. :func:`save` writes a figure and closes
it. matplotlib is imported on use; the callers that write files
(:func:`granwave.report.write_report`, the command line) select the Agg
backend before drawing.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Tuple

import numpy as np

from .run import RunData, has_static_stress, signal_layers, wave_stress, wave_stress_name

if TYPE_CHECKING:  # pragma: no cover
    from .report import RunAnalysis

__all__ = ["axes", "plot_signals", "plot_speed", "plot_dispersion", "save"]


def axes(ax, figsize: Tuple[float, float]):
    """ax, or the Axes of a new figure of that size."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=figsize)[1]


def plot_signals(run: RunData, ax=None):
    """Stress of the polarisation against t (ms) at z/l0 = 10, 80, 150 (figure 2).

    Scaled by its static value sigma0 when every shown layer has one (normal
    stress of a P wave), else minus its value at t = 0 (Pa). Returns the Axes.
    """
    ax = axes(ax, (6, 4))
    l0 = run.params.l0
    raw = wave_stress(run)
    sigma0 = raw[0]
    scaled = all(has_static_stress(run, j) for j in signal_layers(run))
    for j in signal_layers(run):
        y = raw[:, j] / sigma0[j] if scaled else raw[:, j] - sigma0[j]
        ax.plot(run.t * 1e3, y, label=f"z = {(run.z[j] - run.z[0]) / l0:.0f} l0")
    ax.set_xlabel("t (ms)")
    comp = wave_stress_name(run)[1:]
    ax.set_ylabel(f"sigma_{comp} / sigma0_{comp}" if scaled else f"sigma_{comp} - sigma_{comp}(t=0) (Pa)")
    ax.legend()
    return ax


def plot_speed(run: RunData, res: "RunAnalysis", ax=None):
    """V(z) of the first peak (figure 4) with the linear fit V1, the long-wave
    lattice speed and, for a band-limited pulse, the group velocity at its
    dominant frequency. Needs ``res.profile`` and ``res.linear``; returns the Axes."""
    ax = axes(ax, (6, 4))
    th = res.theory
    res.profile.plot(ax=ax, l0=run.params.l0)
    ax.axhline(res.linear.velocity, ls="--", color="k", label=f"linear fit {res.linear.velocity:.4g} m/s")
    ax.axhline(th.v_long, ls="-", color="tab:green", label=f"long-wave theory {th.v_long:.4g} m/s")
    if res.pulse is not None:
        ax.axhline(res.pulse.v_group, ls=":", color="tab:purple",
                   label=f"group velocity at omega = {res.pulse.omega:.4g} 1/s: {res.pulse.v_group:.4g} m/s")
    ax.legend()
    return ax


def plot_dispersion(run: RunData, res: "RunAnalysis", ax=None):
    """The (k, omega) map of the 2D FFT (figures 5, 7) with the lattice branches,
    the ridge over the sine fit's band and the fit, and for a run on a packing the
    point where its coherent ridge ends (``res.cutoff``, unless it reaches the map's
    edge). Needs ``res.spectrum``; returns the Axes."""
    ax = axes(ax, (6, 4.5))
    th = res.theory
    l0 = run.params.l0
    # theory branches drawn at +-k: a branch with d omega/dk < 0 (the rotational one) carries
    # energy towards +z at k < 0 (section 3.5, figure 7)
    kk = np.concatenate([-th.k_axis[::-1], th.k_axis])
    curves = [(kk, np.concatenate([th.lattice_branches[::-1, i], th.lattice_branches[:, i]]), lab)
              for i, lab in enumerate(th.branch_labels)]
    top = 1.3 * float(np.max(th.lattice_branches)) if th.lattice_branches.size else float("inf")
    k = res.spectrum.k
    shown = k > 0
    if res.fit is not None:
        shown &= (k >= res.fit.k.min()) & (k <= res.fit.k.max())
    res.spectrum.plot(ax=ax, theory=curves, ridge_omega=np.where(shown, res.ridge, np.nan), fit=res.fit,
                      omega_range=(0, min(top, float(res.spectrum.omega[-1]))))
    cut = res.cutoff
    if cut is not None and not cut.reaches_edge:    # a packing's coherent ridge ends inside the map
        ax.axvline(cut.k_cut, ls=":", lw=0.8, color="tab:cyan")
        ax.plot([cut.k_cut], [cut.omega_cut], "v", ms=7, mfc="none", color="tab:cyan",
                label=f"coherent ridge ends: k = {cut.k_cut * l0 / np.pi:.3f} pi/l0")
        ax.legend(loc="upper left", fontsize=7)
    ax.set_xlim(-np.pi / l0, np.pi / l0)
    return ax


def save(fig_or_ax, path: str, dpi: int = 120) -> str:
    """Write the figure of ``fig_or_ax`` (a Figure or an Axes) to ``path``
    (tight bounding box) and close it; returns path."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    fig = fig_or_ax if isinstance(fig_or_ax, Figure) else fig_or_ax.figure
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path
