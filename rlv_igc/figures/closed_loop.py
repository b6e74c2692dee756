"""Figures of the integrated closed loop (Sect. 4, Figs. 2-5) and Table 1, from flown histories.

Each function takes :class:`~rlv_igc.simulation.History` objects of
:func:`rlv_igc.simulation.closed_loop.fly` (e.g. the named flights of
:data:`rlv_igc.simulation.NAMED_FLIGHTS`), returns the arrays it draws
and, with ``draw=True``, the matplotlib figure. Units on the axes are the
paper's: ft, ft/s, deg.
"""

import numpy as np

from rlv_igc.paper import REPORTED

__all__ = ["table1", "fig2_update_times", "fig2_attitude", "fig2_trajectory", "fig3_tracking",
           "fig4_path", "fig5_deflections", "SURFACE_NAMES"]

SURFACE_NAMES = ("REI", "REO", "LEI", "LEO", "RF", "LF", "RR", "LR")


def table1(flights):
    """Table 1 beside the paper's: feedback count, mean update time, terminal errors, per flight.

    Parameters
    ----------
    flights : dict of str -> History

    Returns
    -------
    list of dict
        One row per flight plus a ``paper`` row (Case 1, Table 1 and the Sect. 4 text).
    """
    rows = []
    for name, h in flights.items():
        s = h.meta["summary"]
        te = s["terminal_error"]
        cr = te.get("at_h_f_crossing") or {}
        rows.append({"flight": name, "stop": s["stop_reason"], "feedback_count": s["feedback_count"],
                     "mean_update_s": s["solve_time_s"]["mean"], "max_update_s": s["solve_time_s"]["max"],
                     "h_ft": te["at_stop"]["h_ft"], "V_ftps": te["at_stop"]["V_ftps"],
                     "gamma_deg": te["at_stop"]["gamma_deg"], "V_ftps_at_hf": cr.get("V_ftps"),
                     "gamma_deg_at_hf": cr.get("gamma_deg")})
    p = REPORTED
    rows.append({"flight": "paper (Case 1)", "stop": "(35)", "feedback_count": p["feedback_updates"],
                 "mean_update_s": p["resolve_time_s"]["mean"], "max_update_s": p["resolve_time_s"]["max"],
                 "h_ft": p["terminal_error"]["h_ft"], "V_ftps": p["terminal_error"]["V_ft_s"],
                 "gamma_deg": p["terminal_error"]["gamma_deg"], "V_ftps_at_hf": None, "gamma_deg_at_hf": None})
    return rows


def _fig(nrows, ncols, size):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=size, constrained_layout=True, squeeze=False)
    return fig, axes


def fig2_update_times(flights, draw=True):
    """Fig. 2(a)/(b): the wall time of each feedback update against time, per flight."""
    data = {n: (h.meta["updates"]["update_t"], h.meta["updates"]["solve_time"]) for n, h in flights.items()}
    if draw:
        fig, ax = _fig(1, 1, (7, 3.2))
        for n, (t, w) in data.items():
            ax[0, 0].plot(t, w, ".", ms=2, label=n)
        ax[0, 0].set_xlabel("$t$ (s)")
        ax[0, 0].set_ylabel("update time (s)")
        ax[0, 0].legend(fontsize=8)
        ax[0, 0].grid(alpha=0.3)
        data["figure"] = fig
    return data


def fig2_attitude(flights, draw=True):
    """Fig. 2(c)/(d): angle of attack and bank angle, command against actual (deg)."""
    data = {n: {"t": h.t, "alpha": np.rad2deg(h.alpha), "alpha_cmd": np.rad2deg(h.alpha_cmd),
                "sigma": np.rad2deg(h.sigma), "sigma_cmd": np.rad2deg(h.sigma_cmd)} for n, h in flights.items()}
    if draw:
        fig, ax = _fig(1, 2, (11, 3.4))
        for n, d in data.items():
            ax[0, 0].plot(d["t"], d["alpha"], label=f"{n}: $\\alpha$")
            ax[0, 0].plot(d["t"], d["alpha_cmd"], "--", lw=0.8, label=f"{n}: $\\alpha^*$")
            ax[0, 1].plot(d["t"], d["sigma"], label=f"{n}: $\\sigma$")
            ax[0, 1].plot(d["t"], d["sigma_cmd"], "--", lw=0.8, label=f"{n}: $\\sigma^*$")
        for a, lab in zip(ax[0], ("$\\alpha$ (deg)", "$\\sigma$ (deg)")):
            a.set_xlabel("$t$ (s)")
            a.set_ylabel(lab)
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
        data["figure"] = fig
    return data


def fig2_trajectory(flights, draw=True):
    """Fig. 2(e): altitude against speed and the ground track (deg)."""
    data = {n: {"h": h.h, "V": h.V, "lon": np.rad2deg(h.lon), "lat": np.rad2deg(h.lat)} for n, h in flights.items()}
    if draw:
        fig, ax = _fig(1, 2, (11, 3.6))
        for n, d in data.items():
            ax[0, 0].plot(d["V"], d["h"] / 1e3, label=n)
            ax[0, 1].plot(d["lon"], d["lat"], label=n)
        ax[0, 0].set_xlabel("$V$ (ft/s)")
        ax[0, 0].set_ylabel("$h$ (kft)")
        ax[0, 1].set_xlabel("longitude (deg)")
        ax[0, 1].set_ylabel("latitude (deg)")
        for a in ax[0]:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        data["figure"] = fig
    return data


def fig3_tracking(h, draw=True):
    """Fig. 3: attitude errors (deg) and rate errors (deg/s) of one flight."""
    data = {"t": h.t,
            "attitude_error_deg": np.rad2deg(np.column_stack([h.alpha - h.alpha_cmd, h.beta - h.beta_cmd,
                                                              h.sigma - h.sigma_cmd])),
            "rate_error_degps": np.rad2deg(np.column_stack([h.p - h.p_cmd, h.q - h.q_cmd, h.r - h.r_cmd]))}
    if draw:
        fig, ax = _fig(1, 2, (11, 3.4))
        for i, lab in enumerate(("\\alpha", "\\beta", "\\sigma")):
            ax[0, 0].plot(data["t"], data["attitude_error_deg"][:, i], label=f"${lab} - {lab}^*$")
        for i, lab in enumerate(("p", "q", "r")):
            ax[0, 1].plot(data["t"], data["rate_error_degps"][:, i], label=f"${lab} - {lab}^*$")
        ax[0, 0].set_ylabel("attitude error (deg)")
        ax[0, 1].set_ylabel("rate error (deg/s)")
        for a in ax[0]:
            a.set_xlabel("$t$ (s)")
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        data["figure"] = fig
    return data


def fig4_path(h, draw=True):
    """Fig. 4: heat rate, dynamic pressure, load factor with their limits; the control moments."""
    s = h.meta["summary"]
    data = {"t": h.t, "heat_rate": h.heat_rate, "dynamic_pressure": h.dynamic_pressure,
            "load_factor": h.load_factor, "limits": s["path_limits"], "M": h.M, "M_cmd": h.M_cmd}
    if draw:
        fig, ax = _fig(1, 4, (15, 3.2))
        for a, key, lab in zip(ax[0][:3], ("heat_rate", "dynamic_pressure", "load_factor"),
                               ("heat rate (Btu/ft$^2$/s)", "$\\bar q$ (lbf/ft$^2$)", "load factor $n$ (g)")):
            a.plot(data["t"], data[key], label="flown")
            a.axhline(data["limits"][key], color="r", ls="--", lw=0.8, label="limit")
            a.set_ylabel(lab)
        for i, lab in enumerate(("$M_x$", "$M_y$", "$M_z$")):
            ax[0, 3].plot(data["t"], data["M"][:, i] / 1e3, label=lab)
        ax[0, 3].set_ylabel("moment (kft lbf)")
        for a in ax[0]:
            a.set_xlabel("$t$ (s)")
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        data["figure"] = fig
    return data


def fig5_deflections(h, draw=True):
    """Fig. 5: the eight surface deflections (deg) of one flight."""
    data = {"t": h.t, "delta_deg": np.rad2deg(h.delta)}
    if draw:
        fig, ax = _fig(1, 1, (8, 3.4))
        for j, n in enumerate(SURFACE_NAMES):
            ax[0, 0].plot(data["t"], data["delta_deg"][:, j], lw=0.8, label=n)
        ax[0, 0].set_xlabel("$t$ (s)")
        ax[0, 0].set_ylabel("deflection (deg)")
        ax[0, 0].legend(ncol=4, fontsize=8)
        ax[0, 0].grid(alpha=0.3)
        data["figure"] = fig
    return data
