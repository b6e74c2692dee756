"""Figures of the Monte Carlo chapter (beyond the paper), from stored campaign rows.

Each function takes store rows (:func:`rlv_igc.campaign.statistics.load`)
and draws what :mod:`rlv_igc.campaign.statistics` computes; none computes
physics. Each returns a dict with the arrays it draws and, under
``"figure"``, the matplotlib figure.
"""

import numpy as np

from rlv_igc.campaign import statistics as st
from rlv_igc.figures import styled

__all__ = ["outcome_figure", "terminal_error_figure", "draw_scatter_figure", "solve_time_figure", "hardover_figure",
           "failure_outcome_figure", "DPI", "OUTCOME_LABELS"]

DPI = 150


def _plt():
    import matplotlib.pyplot as plt

    return plt


@styled
def outcome_figure(campaigns):
    """Stop reasons of each campaign, as counts (``{label: rows}``)."""
    plt = _plt()
    reasons = sorted({r.get("stop_reason") for rows in campaigns.values() for r in rows}, key=str)
    counts = {lab: [st.stop_reasons(rows).get(s, 0) for s in reasons] for lab, rows in campaigns.items()}
    fig, ax = plt.subplots(figsize=(7, 3), dpi=DPI)
    w = 0.8 / max(1, len(campaigns))
    for i, (lab, c) in enumerate(counts.items()):
        ax.bar(np.arange(len(reasons)) + i * w, c, width=w, label=lab)
    ax.set_xticks(np.arange(len(reasons)) + 0.4 - w / 2, [str(s) for s in reasons], rotation=15)
    ax.set_ylabel("runs")
    ax.set_title("How each run ended: stop reasons")
    ax.legend()
    fig.tight_layout()
    return {"reasons": reasons, "counts": counts, "figure": fig}


@styled
def terminal_error_figure(rows, where="at_h_f_crossing"):
    """Histograms of the terminal errors of the runs that met (35), with the tolerances of (35)."""
    plt = _plt()
    errs = st.terminal_errors(rows, where=where)
    tol = {"h_ft": 30.0, "V_ftps": 3.0, "gamma_deg": 0.1}
    fig, axs = plt.subplots(1, 3, figsize=(8.5, 2.6), dpi=DPI)
    for ax, (k, unit) in zip(axs, st.TERMINAL_KEYS):
        a = errs[k][np.isfinite(errs[k])]
        ax.hist(a, bins=20, color="C0")
        ax.axvline(tol[k], color="k", ls="--", lw=1, label="(35)")
        ax.set_xlabel(f"|{k.split('_')[0]} - {k.split('_')[0]}_f| ({unit})")
    axs[0].set_ylabel("runs")
    axs[0].legend()
    place = {"at_stop": "at the stop", "at_h_f_crossing": "at the h_f crossing"}.get(where, where)
    fig.suptitle(f"Terminal errors {place} of the {errs['h_ft'].size} runs that met (35)")
    fig.tight_layout()
    return {"errors": errs, "figure": fig}


#: Words (with units) for the terminal-error outcomes a figure can draw.
OUTCOME_LABELS = {
    f"terminal_error.{where}.{key}": f"{what} {sym} {place} ({unit})"
    for where, place in (("at_stop", "at the stop"), ("at_h_f_crossing", "at h_f"))
    for (key, unit), what, sym in zip(st.TERMINAL_KEYS, ("altitude error", "speed error",
                                                       "flight-path-angle error"),
                                      ("|h - h_f|", "|V - V_f|", "|gamma - gamma_f|"))
}


@styled
def draw_scatter_figure(rows, draws=None, outcome="terminal_error.at_stop.V_ftps"):
    """Outcome against each unit draw ``u``, for the runs that reached h_f; the others apart.

    The runs that reached h_f (a finite ``terminal_error.at_h_f_crossing``)
    are drawn on the log axis: those that met (35) in blue, those that
    missed it in red. The runs that stopped before h_f (a path violation,
    solver failures, the time limit), whose errors are some 10^4 ft/s and
    would squeeze the others into a decade, are drawn apart: a grey tick
    at the foot of each panel, at their draw.
    """
    plt = _plt()
    names, U = st.unit_draws(rows)
    if draws is not None:
        keep = [names.index(d) for d in draws]
        names, U = [names[j] for j in keep], U[:, keep]
    y = st.column(rows, outcome)
    ok = st.column(rows, "meets_taem_tolerance") > 0.5
    reached = np.isfinite(st.column(rows, "terminal_error.at_h_f_crossing.V_ftps")) | ok
    n = len(names)
    cols = 4
    nr = max(1, -(-n // cols))
    fig, axs = plt.subplots(nr, cols, figsize=(8.5, 2.1 * nr + 0.4), dpi=DPI, sharey=True,
                            squeeze=False)
    for j, ax in enumerate(axs.flat):
        if j >= n:
            ax.axis("off")
            continue
        ax.scatter(U[ok, j], y[ok], s=6, c="C0", label="met (35)")
        miss = reached & ~ok
        ax.scatter(U[miss, j], y[miss], s=8, c="C3", marker="x", label="reached h_f, missed (35)")
        early = ~reached
        ax.plot(U[early, j], np.full(int(early.sum()), 0.03), "|", color="0.5", ms=6,
                transform=ax.get_xaxis_transform(), label="stopped before h_f")
        ax.set_xlabel(names[j], fontsize=8)
        ax.set_yscale("log")
        ax.tick_params(labelsize=8)
    label = OUTCOME_LABELS.get(outcome, outcome)
    for ax in axs[:, 0]:
        ax.set_ylabel(label, fontsize=8)
    handles, labels = axs[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper right", fontsize=8, ncol=3, frameon=False)
    fig.suptitle(f"{label[0].upper() + label[1:]} against each dispersion, drawn as u in "
                 f"[-1, 1] ({int(reached.sum())} runs reached h_f, {int((~reached).sum())} "
                 "stopped before it)", fontsize=9, x=0.01, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return {"names": names, "U": U, "y": y, "ok": ok, "reached": reached, "figure": fig}


@styled
def solve_time_figure(rows):
    """Each run's median and maximum re-solve wall time."""
    plt = _plt()
    s = st.solve_times(rows)
    fig, ax = plt.subplots(figsize=(6, 2.6), dpi=DPI)
    for k, c in (("median", "C0"), ("max", "C1")):
        a = s[k][np.isfinite(s[k])]
        if a.size:
            ax.hist(a, bins=np.logspace(np.log10(max(a.min(), 1e-3)), np.log10(a.max() * 1.01 + 1e-9), 25),
                    color=c, alpha=0.7, label=f"per-run {k}")
    ax.set_xscale("log")
    ax.set_xlabel("re-solve wall time (s, a loaded 2-core machine)")
    ax.set_ylabel("runs")
    ax.legend()
    fig.tight_layout()
    return {**s, "figure": fig}


@styled
def hardover_figure(rows):
    """Margins of the Case-3 hard-over runs per failed surface and sign (rows of the ``case3-hardover`` store).

    Left: ``analysis.min_cancel_reach``, how many times over the other seven
    can cancel the held surface's moment (below 1: they cannot, the
    vehicle is lost whatever the demand). Right:
    ``analysis.min_coupled_reach``, how far the demanded surface moment
    could grow, after the failure, before leaving the attainable set of
    the other seven (below 1: out of reach). Both from
    :func:`rlv_igc.campaign.failure_analysis`; a log scale, a line at 1.
    """
    from rlv_igc.vehicle.moments import SURFACES

    plt = _plt()
    failed = [r for r in rows if r.get("failure.surface") is not None]
    data = {}
    for key in ("analysis.min_cancel_reach", "analysis.min_coupled_reach"):
        data[key] = {m: np.full(len(SURFACES), np.nan) for m in ("hardover+", "hardover-")}
        for r in failed:
            v = r.get(key)
            data[key][r["failure.mode"]][int(r["failure.surface"])] = np.nan if v is None else float(v)
    fig, axs = plt.subplots(1, 2, figsize=(8.5, 2.8), dpi=DPI)
    x = np.arange(len(SURFACES))
    for ax, (key, title) in zip(axs, (("analysis.min_cancel_reach", "others can cancel the held moment x times"),
                                      ("analysis.min_coupled_reach", "demand reach after the failure (min)"))):
        for i, (m, lab) in enumerate((("hardover+", "+40 deg"), ("hardover-", "-40 deg"))):
            ax.bar(x + (i - 0.5) * 0.4, data[key][m], width=0.4, label=lab)
        ax.axhline(1.0, color="k", lw=1, ls="--")
        ax.set_yscale("log")
        ax.set_ylim(bottom=0.5)
        ax.set_xticks(x, SURFACES)
        ax.set_title(title, fontsize=9)
    axs[0].set_ylabel("reach t_max")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    return {"surfaces": list(SURFACES), "cancel_reach": data["analysis.min_cancel_reach"],
            "coupled_reach": data["analysis.min_coupled_reach"], "figure": fig}


#: The failure modes of the ``"all"`` Case-3 table, in row order, and their labels.
_MODES = (("stuck", "stuck"), ("hardover+", "+40 deg"), ("hardover-", "-40 deg"))


@styled
def failure_outcome_figure(stores):
    """Every Case-3 run of one or more ``"all"``-table stores: met (35) or not, and how long it flew on.

    Parameters
    ----------
    stores : dict
        ``{label: rows}`` (e.g. the failure at 100 s and at peak q-bar); the
        rows of :func:`rlv_igc.campaign.statistics.load`.

    Returns
    -------
    dict
        ``surfaces``, ``rows`` (one label per mode a store flies), ``met`` (bool,
        shape (rows, 8)), ``flown_s`` (the flight time after the failure, s,
        NaN where no such run is stored) and ``figure``: one cell per run,
        green where (35) is met, red where not, with the seconds flown after
        the failure written in the red cells.
    """
    from rlv_igc.vehicle.moments import SURFACES

    plt = _plt()
    labels, met, flown = [], [], []
    for name, rows in stores.items():
        for mode, lab in _MODES:
            m, f = np.zeros(len(SURFACES), dtype=bool), np.full(len(SURFACES), np.nan)
            runs = [r for r in rows if r.get("failure.mode") == mode]
            if not runs:                # a mode the store does not fly: no row
                continue
            for r in runs:
                j = int(r["failure.surface"])
                m[j] = bool(r["meets_taem_tolerance"])
                f[j] = float(r["flight_time_s"]) - float(r["failure.time_s"])
            labels.append(f"{name}: {lab}")
            met.append(m)
            flown.append(f)
    met, flown = np.array(met), np.array(flown)
    fig, ax = plt.subplots(figsize=(7.5, 0.45 * len(labels) + 1.0), dpi=DPI)
    colour = np.where(np.isnan(flown), 0.5, np.where(met, 1.0, 0.0))
    ax.imshow(colour, cmap="RdYlGn", vmin=0.0, vmax=1.0, aspect="auto")
    for i in range(len(labels)):
        for j in range(len(SURFACES)):
            if np.isfinite(flown[i, j]):
                ax.text(j, i, "met" if met[i, j] else f"{flown[i, j]:.0f} s", ha="center",
                        va="center", fontsize=7)
    ax.set_xticks(np.arange(len(SURFACES)), SURFACES)
    ax.set_yticks(np.arange(len(labels)), labels, fontsize=8)
    ax.set_title("Case 3 on the realistic vehicle: (35) met, or seconds flown after the failure",
                 fontsize=9)
    fig.tight_layout()
    return {"surfaces": list(SURFACES), "rows": labels, "met": met, "flown_s": flown, "figure": fig}
