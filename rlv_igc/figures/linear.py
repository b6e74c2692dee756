"""Figures of the linear-analysis chapter (:mod:`rlv_igc.simulation.linear_study`).

Each function takes the :class:`~rlv_igc.simulation.linear_study.LinearStudy`,
returns the arrays it plots (degrees and seconds at this display edge) and,
with ``draw=True``, draws them. The only computation is the frequency
response of the loops the study designed (:func:`loop_bode`).
"""

import numpy as np

from rlv_igc.simulation.linear_study import CONTROLLERS, MARGIN_POINT
from rlv_igc.theory.linear import TRIM_LABELS, loop_at_input
from rlv_igc.figures import styled

__all__ = ["AXES_TEX", "CONTROLLER_LABELS", "loop_bode", "margin_bars", "step_overlay"]

#: Axis names as math text.
AXES_TEX = (r"$\alpha$", r"$\beta$", r"$\sigma$")
_MOMENTS_TEX = (r"$M_l$", r"$M_m$", r"$M_n$")
#: Legend labels of the controllers.
CONTROLLER_LABELS = {"lqr": "LQR (no integral)", "lqi": "LQI", "tuned": "SOSM, tuned gains",
                     "paper": "SOSM, paper's gains"}
# Okabe-Ito colours, as the style file's cycle (rlv_igc.mplstyle)
_COLORS = {"lqr": "#0072B2", "lqi": "#009E73", "tuned": "#D55E00", "paper": "#CC79A7"}
_POINT_TEX = {"high_qbar": r"high $\bar q$", "mid_qbar": r"middle $\bar q$", "low_qbar": r"low $\bar q$"}


@styled
def loop_bode(study, ctrl="lqi", axis=1, omega=None, draw=True):
    """Bode plot of the loop broken at moment input ``axis`` at each trim point.

    Returns
    -------
    dict
        ``omega`` (rad/s), ``mag_db`` and ``phase_deg`` dicts by trim label,
        ``margins`` (the study's :func:`~rlv_igc.theory.linear.loop_margins`
        of that axis), ``fig``.
    """
    import control

    omega = np.logspace(-2, 2, 400) if omega is None else np.asarray(omega, dtype=float)
    mag, phase, margins = {}, {}, {}
    for label in TRIM_LABELS:
        resp = control.frequency_response(loop_at_input(study.designs[label, ctrl], axis), omega)
        h = np.asarray(resp.complex).ravel()
        mag[label] = 20.0 * np.log10(np.abs(h))
        ph = np.degrees(np.unwrap(np.angle(h)))
        phase[label] = ph - 360.0 * np.ceil(ph[0] / 360.0)      # low-frequency phase in (-360, 0]
        margins[label] = study.linear_margins[label, ctrl][axis]
    data = {"omega": omega, "mag_db": mag, "phase_deg": phase, "margins": margins, "fig": None}
    if draw:
        import matplotlib.pyplot as plt
        fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
        for label, ls in zip(TRIM_LABELS, ("-", "--", ":")):
            a1.semilogx(omega, mag[label], ls, label=_POINT_TEX[label])
            a2.semilogx(omega, phase[label], ls, label=_POINT_TEX[label])
        m = margins[MARGIN_POINT]
        a1.axhline(0.0, color="k", lw=0.5)
        a2.axhline(-180.0, color="k", lw=0.5)
        a2.plot([m["wcp"]], [m["pm_deg"] - 180.0], "ko", ms=4,
                label=rf"PM = {m['pm_deg']:.1f}$^\circ$ at {m['wcp']:.2f} rad/s")
        a1.set_ylabel(r"$|L(j\omega)|$ (dB)")
        a2.set_ylabel(r"$\angle L(j\omega)$ (deg)")
        a2.set_xlabel(r"$\omega$ (rad/s)")
        a1.set_title(f"{CONTROLLER_LABELS[ctrl]}: loop broken at {_MOMENTS_TEX[axis]}, other axes closed")
        a1.legend(fontsize=8)
        a2.legend(fontsize=8)
        fig.tight_layout()
        data["fig"] = fig
    return data


@styled
def margin_bars(study, draw=True):
    """Delay margins: linear (``PM/w_cp``, LQR/LQI, per point) and sampled (every controller).

    Returns
    -------
    dict
        ``linear_delay_s`` {(label, ctrl): (3,) per axis}, ``linear_pm_deg``
        likewise, ``sampled_delay_s`` {ctrl: float} and
        ``sampled_gain`` {ctrl: (low, high)} at :data:`MARGIN_POINT`, ``fig``.
    """
    lin_delay = {(lb, c): np.array([m["delay_margin_s"] for m in study.linear_margins[lb, c]])
                 for lb in TRIM_LABELS for c in ("lqr", "lqi")}
    lin_pm = {(lb, c): np.array([m["pm_deg"] for m in study.linear_margins[lb, c]])
              for lb in TRIM_LABELS for c in ("lqr", "lqi")}
    s_delay = {c: float(study.sampled[c]["delay_s"]) for c in CONTROLLERS}
    s_gain = {c: (float(study.sampled[c]["gain_low"]), float(study.sampled[c]["gain_high"])) for c in CONTROLLERS}
    data = {"linear_delay_s": lin_delay, "linear_pm_deg": lin_pm, "sampled_delay_s": s_delay,
            "sampled_gain": s_gain, "fig": None}
    if draw:
        import matplotlib.pyplot as plt
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.5, 3.6))
        width = 0.12
        x = np.arange(3)
        k = 0
        for c in ("lqr", "lqi"):
            for lb in TRIM_LABELS:
                a1.bar(x + (k - 2.5) * width, lin_pm[lb, c], width, color=_COLORS[c],
                       alpha=0.4 + 0.2 * TRIM_LABELS.index(lb), label=f"{CONTROLLER_LABELS[c]}, {_POINT_TEX[lb]}")
                k += 1
        a1.set_xticks(x, _MOMENTS_TEX)
        a1.set_ylim(0.0, 110.0)
        a1.set_ylabel("phase margin (deg)")
        a1.set_title("linear loops, one input broken at a time")
        a1.legend(fontsize=8, ncol=2)
        names = list(CONTROLLERS)
        lin_mid = [np.min(lin_delay[MARGIN_POINT, c]) if c in ("lqr", "lqi") else np.nan for c in names]
        xs = np.arange(len(names))
        a2.bar(xs - 0.2, lin_mid, 0.4, color="0.6", label=r"linear: $\min_j PM_j/\omega_{cp,j}$")
        a2.bar(xs + 0.2, [s_delay[c] for c in names], 0.4, color=[_COLORS[c] for c in names],
               label="sampled nonlinear loop: largest latency that still settles")
        for x_, c in zip(xs, names):
            if not np.isfinite(s_delay[c]):
                a2.text(x_ + 0.2, 0.01, "does not settle\neven without delay", ha="center", fontsize=8,
                        rotation=90, va="bottom")
        a2.set_xticks(xs, [CONTROLLER_LABELS[c] for c in names], rotation=15, fontsize=8)
        a2.set_ylabel("delay margin (s)")
        a2.set_title(f"delay margins at {_POINT_TEX[MARGIN_POINT]}")
        a2.legend(fontsize=8)
        fig.tight_layout()
        data["fig"] = fig
    return data


@styled
def step_overlay(study, label=MARGIN_POINT, draw=True):
    """The 1 deg step of every controller at one trim point, per axis, with moments.

    Returns
    -------
    dict
        ``t`` {ctrl: (N,)} (s since the step; negative during the hold),
        ``response`` {ctrl: (N, 3)} (``Theta`` minus the command before the
        step, fraction of the step), ``linear`` {"lqr"|"lqi": (n, 3)} (the
        linear closed loop from the step on, same normalisation), ``M``
        {ctrl: (N, 3)} ft*lbf, ``fig``.
    """
    resp, M, linear, t = {}, {}, {}, {}
    for c in CONTROLLERS:
        rec = study.runs[label, c]
        step = rec.Theta_cmd[-1] - rec.Theta_cmd[0]
        resp[c] = (rec.Theta - rec.Theta_cmd[0]) / step
        M[c] = rec.M
        t[c] = rec.t - rec.meta["t_step"]
        if (label, c) in study.linear_steps:
            linear[c] = study.linear_steps[label, c]["dTheta"] / step
    data = {"t": t, "response": resp, "linear": linear, "M": M, "fig": None}
    if draw:
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, 3, sharex=True, figsize=(8.5, 5.2))
        for j in range(3):
            ax = axes[0, j]
            for c in CONTROLLERS:
                ax.plot(t[c], resp[c][:, j], color=_COLORS[c], lw=1.2,
                        label=CONTROLLER_LABELS[c] + " (simulated)")
            for c, y in linear.items():
                ax.plot(study.linear_steps[label, c]["t"], y[:, j], "k--" if c == "lqi" else "k:", lw=1.2,
                        label=CONTROLLER_LABELS[c] + " (linear model)")
            ax.axhline(1.0, color="0.5", lw=0.5)
            ax.set_ylabel(rf"$\Delta${AXES_TEX[j]} / step")
            ax.set_title(AXES_TEX[j])
            axm = axes[1, j]
            for c in CONTROLLERS:
                axm.plot(t[c], M[c][:, j] / 1e3, color=_COLORS[c], lw=1.2)
            axm.set_ylabel(rf"{_MOMENTS_TEX[j]} ($10^3$ ft$\cdot$lbf)")
            axm.set_xlabel(r"$t - t_{step}$ (s)")
        axes[0, 0].legend(fontsize=8)
        fig.suptitle(f"1$^\\circ$ step on $\\alpha, \\beta, \\sigma$ at {_POINT_TEX[label]}")
        fig.tight_layout()
        data["fig"] = fig
    return data
