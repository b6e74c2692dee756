"""Figures of the theory chapter: Lemma 2 region, Lyapunov traces, settling times.

Each function computes its data with :mod:`rlv_igc.theory` and
:mod:`rlv_igc.theory.lyapunov`, returns it as a dict and, with ``draw=True``,
draws it (the dict then also holds ``"figure"``).
"""

import numpy as np

from rlv_igc.theory.experiments import (
    ADMISSIBLE_JERK_MAX, ADMISSIBLE_K4_FACTOR, LEMMA2_DEMO_DELTA, LEMMA2_DEMO_GAINS, REMARK3_GAINS,
    REMARK3_STEPS, REMARK3_T_FINAL, SETTLING_LOG10_RANGE, SETTLING_T_FINAL, THEOREM1_DEMO_GAINS,
    TRACES_LOG10_RANGE, TRACES_T_FINAL,
)

from rlv_igc.theory.lyapunov import (
    lemma2_time_bound,
    lemma2_Vdot_worst,
    remark3_step_jumps,
    sample_states,
    simulate_lemma2,
    simulate_theorem1,
    theorem1_time_bound,
    theorem1_Vdot,
)
from rlv_igc.control.observers import ObserverGains
from rlv_igc.vehicle.model import load_vehicle
from rlv_igc.theory.lemmas import lemma2_admissible_region, lemma2_gain_fixes, paper_observer_delta2
from rlv_igc.figures import styled

__all__ = [
    "fig_admissible_region",
    "fig_lyapunov_traces",
    "fig_settling_vs_bound",
    "fig_remark3",
]


def _gains(g):
    return (g.k1, g.k2, g.k3, g.k4) if isinstance(g, ObserverGains) else tuple(g)


@styled
def fig_admissible_region(gains=None, delta1_max=0.1, delta2_max=0.1, n=121,
                          jerk_max=ADMISSIBLE_JERK_MAX, draw=True):
    """Admissible (delta1, delta2) region of Lemma 2 for observer gains.

    Draws, side by side, the region for ``gains`` (default: the paper's,
    Sect. 4) and for the same gains with ``k4`` raised to
    ``1.1 x`` the smallest value that satisfies (15) at the paper's
    disturbance point. The paper's points are marked: ``(0, delta2)`` for the
    pure ``dD`` part and for the +30 % inertia error with the ASSUMED jerk
    envelope ``||I^-1 M_dot|| <= jerk_max``.

    Parameters
    ----------
    gains : ObserverGains or 4-tuple, optional
    delta1_max, delta2_max : float, optional
        Plot ranges.
    n : int, optional
        Grid size per axis.
    jerk_max : float, optional
        Assumed envelope of the commanded angular jerk, rad/s^3 (default 5 deg/s^3).
    draw : bool, optional

    Returns
    -------
    dict
        ``delta1``, ``delta2``, ``paper`` (region dict of
        :func:`rlv_igc.theory.lemma2_admissible_region`), ``repaired``
        (same for the repaired gains), ``gains``, ``gains_repaired``,
        ``points`` (named paper disturbance points).

    Examples
    --------
    >>> d = fig_admissible_region(n=5, draw=False)
    >>> bool(d["paper"]["satisfied"].any()), bool(d["repaired"]["satisfied"][0, 0])
    (False, True)
    """
    g = _gains(gains if gains is not None else ObserverGains())
    d1 = np.linspace(0.0, delta1_max, n)
    d2 = np.linspace(0.0, delta2_max, n)
    pure = paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
    inert = paper_observer_delta2(load_vehicle().inertia, 0.3, jerk_max)["delta2"]
    points = {"dD only": (0.0, pure), "dD + 30% inertia (assumed jerk)": (0.0, inert)}
    fix = lemma2_gain_fixes(*g, 0.0, pure)
    g_rep = (g[0], g[1], g[2], ADMISSIBLE_K4_FACTOR * fix["k4_min"])
    paper = lemma2_admissible_region(*g, d1, d2)
    rep = lemma2_admissible_region(*g_rep, d1, d2)
    out = {"delta1": d1, "delta2": d2, "paper": paper, "repaired": rep,
           "gains": g, "gains_repaired": g_rep, "points": points}
    if draw:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(8.5, 3.8), sharey=True)
        for ax, reg, gg, title in ((axes[0], paper, g, "paper's gains"),
                                   (axes[1], rep, g_rep, "k4 raised")):
            ax.contourf(d1, d2, reg["satisfied"].astype(float), levels=[-0.5, 0.5, 1.5],
                        colors=["#f4cccc", "#c9e7c9"])
            ax.contour(d1, d2, reg["margin_k4"], levels=[0.0], colors="k", linewidths=0.8)
            for (name, (x, y)), mk in zip(points.items(), ("o", "s")):
                ax.plot(x, y, mk, ms=7, label=name)
            ax.set_title(f"{title}: k = ({gg[0]:.3g}, {gg[1]:.3g}, {gg[2]:.3g}, {gg[3]:.3g})")
            ax.set_xlabel("delta1 (1/s)")
        axes[0].set_ylabel("delta2 (rad/s^3)")
        axes[0].legend(loc="upper right", fontsize=8)
        fig.suptitle("Lemma 2, eq. (15): admissible region (green), k4 margin = 0 (black)")
        fig.tight_layout()
        out["figure"] = fig
    return out


@styled
def fig_lyapunov_traces(rng, n_states=8, h=1e-3, draw=True):
    """V and V_dot along trajectories of (14) and (16).

    ``h`` is the implicit-Euler step, s.
    Lemma 2: gains ``(2, 2, 5, 30)`` with ``delta = (0.2, 0.5)`` (they
    satisfy (15)) under the pointwise worst disturbance; Theorem 1:
    ``k1 = k2 = 1``, ``p = 0.8``. Initial states from
    :func:`rlv_igc.theory.lyapunov.sample_states`.

    Returns
    -------
    dict
        ``lemma2`` and ``theorem1`` entries with ``t``, ``V``, ``Vdot``
        (shape (K+1, n)), ``t_settle``.

    Examples
    --------
    >>> d = fig_lyapunov_traces(np.random.default_rng(0), n_states=2, h=5e-3, draw=False)
    >>> bool(np.all(np.diff(d["theorem1"]["V"], axis=0) <= 0))
    True
    """
    x1, x2 = sample_states(rng, n_states, log10_range=TRACES_LOG10_RANGE)
    g, d = LEMMA2_DEMO_GAINS, LEMMA2_DEMO_DELTA
    r2 = simulate_lemma2(x1, x2, *g, *d, disturbance="worst_V", h=h, t_final=TRACES_T_FINAL[0])
    m = x1.shape[1]
    X1 = r2.x1.reshape(-1, m)
    X2 = r2.x2.reshape(-1, m)
    ok = np.linalg.norm(X1, axis=1) > 0
    vd2 = np.zeros(X1.shape[0])
    vd2[ok] = lemma2_Vdot_worst(X1[ok], X2[ok], *g, *d)[0]
    vd2 = vd2.reshape(r2.V.shape)
    k1, k2, p = THEOREM1_DEMO_GAINS
    r1 = simulate_theorem1(x1, x2, k1, k2, p, h=h, t_final=TRACES_T_FINAL[1])
    Y1 = r1.x1.reshape(-1, m)
    Y2 = r1.x2.reshape(-1, m)
    ok1 = np.linalg.norm(Y1, axis=1) > 0
    vd1 = np.zeros(Y1.shape[0])
    vd1[ok1] = theorem1_Vdot(Y1[ok1], Y2[ok1], k1, k2, p)
    vd1 = vd1.reshape(r1.V.shape)
    out = {"lemma2": {"t": r2.t, "V": r2.V, "Vdot": vd2, "t_settle": r2.t_settle, "gains": g,
                      "delta": d},
           "theorem1": {"t": r1.t, "V": r1.V, "Vdot": vd1, "t_settle": r1.t_settle,
                        "gains": (k1, k2, p)}}
    if draw:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(8.5, 5.6), sharex="col")
        for col, key, title in ((0, "lemma2", "Lemma 2, (14), worst disturbance"),
                                (1, "theorem1", "Theorem 1, (16), p = 0.8")):
            dd = out[key]
            axes[0, col].semilogy(dd["t"], np.maximum(dd["V"], 1e-30))
            axes[0, col].set_title(title)
            axes[0, col].set_ylabel("V")
            axes[1, col].semilogy(dd["t"], np.maximum(-dd["Vdot"], 1e-30))
            axes[1, col].set_ylabel("-V_dot")
            axes[1, col].set_xlabel("t (s)")
        fig.tight_layout()
        out["figure"] = fig
    return out


@styled
def fig_settling_vs_bound(rng, n_states=16, h=1e-3, draw=True):
    """Measured settling time against the Lemma 1 bound, both systems.

    Same systems and gains as :func:`fig_lyapunov_traces`; ``h`` is the step, s.

    Returns
    -------
    dict
        ``lemma2``: ``measured``, ``bound`` (Lemma 1, ``a = 1/2``),
        ``bound_sharp``; ``theorem1``: ``measured``, ``bound`` (proved c),
        ``bound_best`` (sharpest c of V).

    Examples
    --------
    >>> d = fig_settling_vs_bound(np.random.default_rng(0), n_states=2, h=5e-3, draw=False)
    >>> bool(np.all(d["theorem1"]["measured"] <= d["theorem1"]["bound_best"]))
    True
    """
    x1, x2 = sample_states(rng, n_states, log10_range=SETTLING_LOG10_RANGE)
    g, d = LEMMA2_DEMO_GAINS, LEMMA2_DEMO_DELTA
    r2 = simulate_lemma2(x1, x2, *g, *d, disturbance="worst_V", h=h, t_final=SETTLING_T_FINAL[0])
    T1, T2 = lemma2_time_bound(x1, x2, *g, *d)
    k1, k2, p = THEOREM1_DEMO_GAINS
    r1 = simulate_theorem1(x1, x2, k1, k2, p, h=h, t_final=SETTLING_T_FINAL[1])
    Tb = theorem1_time_bound(x1, x2, k1, k2, p)
    Tbb = theorem1_time_bound(x1, x2, k1, k2, p, best=True)
    out = {"lemma2": {"measured": r2.t_settle, "bound": T1, "bound_sharp": T2},
           "theorem1": {"measured": r1.t_settle, "bound": Tb, "bound_best": Tbb}}
    if draw:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(8.5, 3.8))
        ax = axes[0]
        ax.loglog(T1, r2.t_settle, "o", label="Lemma 1 (a = 1/2)")
        ax.loglog(T2, r2.t_settle, "^", label="with -gamma2 V")
        ax.set_title("Lemma 2, (14), worst disturbance")
        ax = axes[1]
        ax.loglog(Tb, r1.t_settle, "o", label="proved c")
        ax.loglog(Tbb, r1.t_settle, "^", label="sharpest c of V")
        ax.set_title("Theorem 1, (16), p = 0.8")
        from matplotlib.ticker import NullFormatter

        for ax in axes:
            ax.xaxis.set_minor_formatter(NullFormatter())
            ax.yaxis.set_minor_formatter(NullFormatter())
            lim = [min(ax.get_xlim()[0], ax.get_ylim()[0]), max(ax.get_xlim()[1], ax.get_ylim()[1])]
            ax.plot(lim, lim, "k--", lw=1.2, label="measured = bound")
            ax.set_xlabel("bound T (s)")
            ax.set_ylabel("measured settling time (s)")
            ax.legend(fontsize=8)
        fig.tight_layout()
        out["figure"] = fig
    return out


@styled
def fig_remark3(h_list=REMARK3_STEPS, draw=True):
    """Remark 3: the one-step jump of ``x2_dot`` versus step h, p = 1/2 and 0.8.

    Returns
    -------
    dict
        ``h``, ``jump_p05``, ``jump_p08``, ``slope_p05``, ``slope_p08``
        (log-log slopes; ~0 and ~2p - 1 = 0.6).

    Examples
    --------
    >>> d = fig_remark3(h_list=(1e-2, 1e-3), draw=False)
    >>> abs(d["slope_p05"]) < 0.05
    True
    """
    h = np.asarray(h_list, dtype=float)
    j05 = remark3_step_jumps(*REMARK3_GAINS, 0.5, h, t_final=REMARK3_T_FINAL)
    j08 = remark3_step_jumps(*REMARK3_GAINS, 0.8, h, t_final=REMARK3_T_FINAL)
    s05 = float(np.polyfit(np.log(h), np.log(j05), 1)[0])
    s08 = float(np.polyfit(np.log(h), np.log(j08), 1)[0])
    out = {"h": h, "jump_p05": j05, "jump_p08": j08, "slope_p05": s05, "slope_p08": s08}
    if draw:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 4))
        ax.loglog(h, j05, "o-", label=f"p = 1/2 (slope {round(s05, 2) + 0.0:.2f})")
        ax.loglog(h, j08, "s-", label=f"p = 0.8 (slope {s08:.2f})")
        ax.set_xlabel("step h (s)")
        ax.set_ylabel("max one-step change of x2_dot")
        ax.set_title("Remark 3: x2 is C^1 in time only for p > 1/2")
        ax.legend()
        fig.tight_layout()
        out["figure"] = fig
    return out
