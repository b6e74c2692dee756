"""Figures of the robust-guidance chapter (beyond the paper, issue 18).

Each function draws what :mod:`rlv_igc.campaign.statistics` computes from
store rows, or what a flight's :class:`~rlv_igc.simulation.History`
recorded; none computes physics. Each returns a dict with the arrays it
draws and, under ``"figure"``, the matplotlib figure.
"""

import numpy as np

from rlv_igc.campaign import statistics as st
from rlv_igc.errors import check_real
from rlv_igc.figures import styled

__all__ = ["estimator_trace_figure", "path_ratio_figure", "resolve_time_figure", "tail_figure",
           "DPI"]

DPI = 150

_QUANTITIES = (("heat_rate", "heat rate"), ("dynamic_pressure", "dynamic pressure"),
               ("load_factor", "load factor"))


def _plt():
    import matplotlib.pyplot as plt

    return plt


@styled
def estimator_trace_figure(flights):
    """The on-board estimates of ``K_L, K_D`` against the truth's, one panel per flight.

    Parameters
    ----------
    flights : dict
        ``{label: (history, (K_L, K_D))}``: a flight and its truth's
        multipliers (:func:`rlv_igc.campaign.corners.expected_multipliers`).

    Returns
    -------
    dict
        ``t`` and ``estimates`` (``(n, 2)``) per label, ``expected``, ``figure``.
    """
    plt = _plt()
    fig, axs = plt.subplots(1, len(flights), figsize=(min(8.5, 4.5 * len(flights)), 3.0), dpi=DPI,
                            squeeze=False)
    out = {"t": {}, "estimates": {}, "expected": {}}
    for ax, (label, (h, expected)) in zip(axs[0], flights.items()):
        t = np.asarray(h.t, dtype=float)
        est = np.column_stack([h.channels["lift_scale_est"], h.channels["drag_scale_est"]])
        out["t"][label], out["estimates"][label], out["expected"][label] = t, est, tuple(expected)
        for j, (name, colour) in enumerate((("$\\hat K_L$", "C0"), ("$\\hat K_D$", "C1"))):
            ax.plot(t, est[:, j], color=colour, lw=1.2, label=name)
            ax.axhline(expected[j], color=colour, ls="--", lw=0.8)
            ax.axhspan(0.97 * expected[j], 1.03 * expected[j], color=colour, alpha=0.08)
        ax.axvline(0.5 * (t[0] + t[-1]), color="0.5", lw=0.6, ls=":")
        ax.set_xlabel("time (s)")
        ax.set_title(label, fontsize=9)
    axs[0][0].set_ylabel("multiplier (1)")
    axs[0][0].legend(fontsize=8)
    fig.tight_layout()
    out["figure"] = fig
    return out


@styled
def path_ratio_figure(campaigns):
    """Each run's path maxima over their limits, per campaign and quantity, with 1 and 1.01 marked.

    Parameters
    ----------
    campaigns : dict
        ``{label: rows}``.

    Returns
    -------
    dict
        ``ratios`` (``{label: {quantity: array}}``, :func:`~rlv_igc.campaign.statistics.path_ratios`),
        ``counts`` (``{label: {quantity: array}}``, the runs drawn per bin),
        ``bins`` and ``figure``. Every finite ratio is counted: those outside
        the axis [0.85, 1.03] in its end bins.
    """
    plt = _plt()
    fig, axs = plt.subplots(1, 3, figsize=(8.5, 2.8), dpi=DPI, sharey=True)
    bins = np.linspace(0.85, 1.03, 37)
    counts = {lab: {} for lab in campaigns}
    ratios = {lab: st.path_ratios(rows) for lab, rows in campaigns.items()}
    for ax, (q, name) in zip(axs, _QUANTITIES):
        for i, (lab, r) in enumerate(ratios.items()):
            a = np.clip(r[q][np.isfinite(r[q])], bins[0], bins[-1])    # one count per run
            counts[lab][q] = ax.hist(a, bins=bins, histtype="step", lw=1.2, color=f"C{i}",
                                     label=lab)[0]
        ax.axvline(1.0, color="k", lw=0.8)
        ax.axvline(1.01, color="k", lw=0.8, ls="--")
        ax.set_xlabel(f"{name}: maximum / limit")
    axs[0].set_ylabel("runs")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    return {"ratios": ratios, "counts": counts, "bins": bins, "figure": fig}


@styled
def resolve_time_figure(rows, interval=1.0):
    """Per-run median and worst re-solve wall time against the update interval.

    Parameters
    ----------
    rows : list of dict
        One campaign's rows.
    interval : float, optional
        The update interval (the budget a re-solve must fit), s (> 0).

    Returns
    -------
    dict
        ``median`` and ``worst`` (arrays, s), ``interval``, ``figure``. Every
        finite time is counted: those outside the axis [1 ms, 10 s] in its
        end bins.
    """
    interval = check_real("interval", interval, low=0.0, low_open=True)
    plt = _plt()
    med = st.column(rows, "solve_time_s.median")
    worst = st.column(rows, "resolve_budget.worst_resolve_s")
    fig, ax = plt.subplots(figsize=(6, 2.8), dpi=DPI)
    bins = np.logspace(-3, 1, 41)
    for a, lab in ((med, "median per run"), (worst, "worst per run")):
        ax.hist(np.clip(a[np.isfinite(a)], bins[0], bins[-1]), bins=bins, histtype="step", lw=1.2,
                label=lab)
    ax.axvline(interval, color="k", ls="--", lw=0.8, label=f"update interval {interval:g} s")
    ax.set_xscale("log")
    ax.set_xlabel("re-solve wall time (s)")
    ax.set_ylabel("runs")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return {"median": med, "worst": worst, "interval": float(interval), "figure": fig}


_TAIL_LABELS = {"heat_rate": "heat rate: maximum / limit",
                "dynamic_pressure": "dynamic pressure: maximum / limit",
                "load_factor": "load factor: maximum / limit",
                "V_ftps": "V error at $h_f$ / 3 ft/s", "gamma_deg": "γ error at $h_f$ / 0.1°"}


@styled
def tail_figure(rows, confidence=0.95, n_levels=200):
    """Exceedance curves of the tail quantities with their exact pointwise intervals.

    One panel per quantity of :func:`~rlv_igc.campaign.statistics.tail_values`:
    the fraction of runs whose value lies above each level (log scale), with
    the pointwise Clopper-Pearson band. Where no run lies above a level the
    curve stops and the band's upper edge (about 3.7/n) is what the runs
    still allow; the level 1 (the limit or the tolerance of (35)) is marked.

    Parameters
    ----------
    rows : list of dict
        One campaign's rows.
    confidence : float, optional
        Two-sided level of the bands (0.95).
    n_levels : int, optional
        Levels per panel (>= 2).

    Returns
    -------
    dict
        ``levels``, ``p``, ``lo``, ``hi`` (``{quantity: array}``), ``n`` and
        ``figure``.
    """
    if not isinstance(n_levels, (int, np.integer)) or isinstance(n_levels, bool) or n_levels < 2:
        raise ValueError(f"n_levels must be an integer >= 2; found {n_levels!r}")
    plt = _plt()
    values = st.tail_values(rows)
    fig, grid = plt.subplots(2, 3, figsize=(8.5, 5.2), dpi=DPI, sharey=True)
    grid[1][2].set_axis_off()
    axs = [*grid[0], grid[1][0], grid[1][1]]
    out = {"levels": {}, "p": {}, "lo": {}, "hi": {}, "n": len(rows)}
    for ax, (q, a) in zip(axs, values.items()):
        top = max(1.05, float(np.nanmax(a)) * 1.05) if np.isfinite(a).any() else 1.05
        terminal = q in st.TAIL_TOLERANCES             # errors over tolerance: log axis
        lv = np.geomspace(1e-3, top, n_levels) if terminal else np.linspace(0.8, top, n_levels)
        ex = [st.exceedance(a, x, confidence) for x in lv]
        p = np.array([e["p"] for e in ex])
        lo = np.array([e["interval"][0] for e in ex])
        hi = np.array([e["interval"][1] for e in ex])
        out["levels"][q], out["p"][q], out["lo"][q], out["hi"][q] = lv, p, lo, hi
        ax.fill_between(lv, np.maximum(lo, 1e-5), hi, step="post", color="C0", alpha=0.2, lw=0,
                        label=f"{100 * confidence:g} % interval")
        ax.step(lv, np.where(p > 0, p, np.nan), where="post", color="C0", label="fraction above")
        ax.axvline(1.0, color="k", lw=0.8)
        ax.set_yscale("log")
        if terminal:
            ax.set_xscale("log")
        ax.set_xlabel(_TAIL_LABELS.get(q, q))
    for row in grid:
        row[0].set_ylabel("fraction of runs above")
    axs[0].set_ylim(1e-4, 1.5)
    axs[0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    out["figure"] = fig
    return out
