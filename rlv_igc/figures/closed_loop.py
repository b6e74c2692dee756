"""Figures of the integrated closed loop (Sect. 4, Figs. 2-5) and Table 1, from flown histories.

Each function takes :class:`~rlv_igc.simulation.History` objects of
:func:`rlv_igc.simulation.closed_loop.fly` (the named flights of
:data:`rlv_igc.simulation.NAMED_FLIGHTS`) as a ``{label: History}``
dictionary, returns the arrays it draws (converted to the paper's display
units: ft, ft/s, deg, deg/s, Btu/ft^2/s, lbf/ft^2, g, ft lbf) and, with
``draw=True``, the matplotlib figure under the key ``"figure"``. The
figures only convert units and select channels; they never compute
physics. The limits they draw come from each flight's
``meta["summary"]``, the paper's values from :data:`rlv_igc.paper.REPORTED`.

Layout follows the paper's panels: Fig. 2 (a)/(b) update time per update
for Case 1/Case 2, (c)/(d) angle of attack and bank angle, command against
actual, (e) the trajectory in 3-D and its ground track; Fig. 3 the
attitude and rate tracking errors, one panel per component; Fig. 4 (a)-(c)
heat rate, dynamic pressure and load factor with their limits and (d) the
control moments; Fig. 5 the eight surface deflections, one panel each.
"""

import numpy as np

from rlv_igc.paper import DELTA_LIMIT, REPORTED
from rlv_igc.figures import _legend_below, styled

__all__ = ["table1", "table1_markdown", "fig2_update_times", "fig2_attitude", "fig2_trajectory",
           "fig3_tracking", "fig4_path", "fig5_deflections", "paper_gains_flights", "flight_label",
           "fig4d_effector_moments", "fig5_actuated", "surface_rates", "actuator_rows", "jet_rows",
           "actuated_attitude",
           "SURFACE_NAMES", "SURFACE_LABELS", "DPI"]

#: The eight surfaces in the order of ``History.delta`` (the vehicle's order).
SURFACE_NAMES = ("REI", "REO", "LEI", "LEO", "RF", "LF", "RR", "LR")
#: Their names in words (X-33 layout: elevons inboard and outboard, body flaps, rudders).
SURFACE_LABELS = {"REI": "right inboard elevon", "REO": "right outboard elevon",
                  "LEI": "left inboard elevon", "LEO": "left outboard elevon",
                  "RF": "right body flap", "LF": "left body flap",
                  "RR": "right rudder", "LR": "left rudder"}
#: Resolution of every figure, dots per inch.
DPI = 150

_PATH = (("heat_rate", r"heat rate $\dot Q$ (Btu/ft$^2$/s)", "(a) heat rate"),
         ("dynamic_pressure", r"dynamic pressure $\bar q$ (lbf/ft$^2$)", "(b) dynamic pressure"),
         ("load_factor", r"load factor $n$ (g)", "(c) load factor"))
_ATT = (("angle of attack", r"\alpha"), ("sideslip", r"\beta"), ("bank angle", r"\sigma"))
_RATE = (("roll rate", "p"), ("pitch rate", "q"), ("yaw rate", "r"))


def _as_flights(flights):
    """Accept one History or a ``{label: History}`` dict; return the dict."""
    if isinstance(flights, dict):
        if not flights:
            raise ValueError("flights must hold at least one History; found an empty dict")
        return flights
    if hasattr(flights, "meta"):
        return {flights.meta["summary"]["case"]: flights}
    raise TypeError(f"flights must be a History or a dict of str -> History; found {type(flights).__name__}")


def flight_label(h):
    """A reader's label of a flown History, e.g. ``"Case 1, $1.3I$"`` (from its summary)."""
    s = h.meta["summary"]
    case = "Case 2" if s.get("retarget_time_s") is not None else "Case 1"
    parts = [case, f"${1.0 + s['inertia_error']:.1f}I$"]
    if s.get("preset") not in (None, "tuned"):
        parts.append(f"{s['preset']} gains")
    if not s.get("latency_compensation", True):
        parts.append("uncompensated")
    if s.get("actuator", {}).get("model", "ideal") != "ideal":    # issue 19, beyond the paper
        parts.append("realistic vehicle" if "rcs" in s else "realistic vehicle, no jets")
    return ", ".join(parts)


def _styles(flights):
    """Colour and line style per flight: Case 1 solid blue, Case 2 dashed red; -0.3 I lighter."""
    out = {}
    for n, h in flights.items():
        s = h.meta["summary"]
        case2 = s.get("retarget_time_s") is not None
        light = s["inertia_error"] < 0
        color = ("#f4a582" if light else "#b2182b") if case2 else ("#92c5de" if light else "#2166ac")
        if not s.get("latency_compensation", True):
            color = "#e08214"
        out[n] = {"color": color, "ls": "--" if case2 else "-"}
    return out


def _fig(nrows, ncols, size, **kw):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=size, dpi=DPI, constrained_layout=True, squeeze=False, **kw)
    return fig, axes


def _panel(ax, tag, xlabel=None, ylabel=None):
    ax.set_title(tag, loc="left", fontsize=9)
    if xlabel:
        ax.set_xlabel(xlabel)
    if ylabel:
        ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _mark_retarget(ax, flights):
    for h in flights.values():
        tr = h.meta["summary"].get("retarget_time_s")
        if tr is not None:
            ax.axvline(tr, color="0.4", ls=":", lw=0.8)
            return tr
    return None


def table1(flights):
    """Table 1 beside the paper's: feedback count, update times and terminal errors, per flight.

    Parameters
    ----------
    flights : dict of str -> History

    Returns
    -------
    list of dict
        One row per flight (``"source": "ours"``) with the stop reason, the
        flight time (s), the feedback count, the mean and maximum solve
        time of an update (s, wall time: not deterministic), the guidance
        period of the fixed clock (s), the errors of (35) at the stop (the
        first sample inside (35): ``h_ft``, ``V_ftps``, ``gamma_deg``) and at
        the downward crossing of h_f (``*_at_hf``); then the paper's rows
        (``"source": "paper"``) for Case 1 (Table 1: 1,818 updates, mean
        0.5806 s, 0.4-1.85 s; 12.3438 ft, 2.9226 ft/s, 0.0985 deg) and
        Case 2 (maximum update 3.1316 s), ``None`` where the paper gives no
        value. Every paper value is read from :data:`rlv_igc.paper.REPORTED`.
    """
    flights = _as_flights(flights)
    rows = []
    for name, h in flights.items():
        s = h.meta["summary"]
        te = s["terminal_error"]
        cr = te.get("at_h_f_crossing") or {}
        rows.append({"flight": name, "label": flight_label(h), "source": "ours",
                     "case": 2 if s.get("retarget_time_s") is not None else 1,
                     "stop": s["stop_reason"], "flight_time_s": s["flight_time_s"],
                     "feedback_count": s["feedback_count"],
                     "mean_update_s": s["solve_time_s"]["mean"], "max_update_s": s["solve_time_s"]["max"],
                     "min_update_s": float(np.min(h.meta["updates"]["solve_time"])),
                     "guidance_period_s": float(h.case.guidance_period) if h.case is not None else None,
                     "h_ft": te["at_stop"]["h_ft"], "V_ftps": te["at_stop"]["V_ftps"],
                     "gamma_deg": te["at_stop"]["gamma_deg"], "h_ft_at_hf": cr.get("h_ft"),
                     "V_ftps_at_hf": cr.get("V_ftps"), "gamma_deg_at_hf": cr.get("gamma_deg")})
    p = REPORTED
    none = dict.fromkeys(("flight_time_s", "guidance_period_s", "h_ft_at_hf", "V_ftps_at_hf", "gamma_deg_at_hf"))
    rows.append({**none, "flight": "paper (Case 1)", "label": "paper, Case 1", "source": "paper", "case": 1,
                 "stop": "(35)", "feedback_count": p["feedback_updates"],
                 "mean_update_s": p["resolve_time_s"]["mean"], "max_update_s": p["resolve_time_s"]["max"],
                 "min_update_s": p["resolve_time_s"]["min"],
                 "h_ft": p["terminal_error"]["h_ft"], "V_ftps": p["terminal_error"]["V_ft_s"],
                 "gamma_deg": p["terminal_error"]["gamma_deg"]})
    rows.append({**none, "flight": "paper (Case 2)", "label": "paper, Case 2", "source": "paper", "case": 2,
                 "stop": "(35)", "feedback_count": None, "mean_update_s": None,
                 "max_update_s": p["retarget_max_resolve_s"], "min_update_s": None,
                 "h_ft": None, "V_ftps": None, "gamma_deg": None})
    return rows


def table1_markdown(rows):
    """The rows of :func:`table1` as a Markdown table (``–`` where there is no value)."""
    def f(v, fmt):
        return "–" if v is None else format(v, fmt)

    head = ["flight", "feedback count", "flight time (s)", "mean update (s)", "max update (s)",
            r"$\lvert\Delta h\rvert$ (ft)", r"$\lvert\Delta V\rvert$ (ft/s)", r"$\lvert\Delta\gamma\rvert$ (deg)",
            r"$\lvert\Delta V\rvert$ at $h_f$ (ft/s)", r"$\lvert\Delta\gamma\rvert$ at $h_f$ (deg)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        lines.append("| " + " | ".join([
            r["label"], f(r["feedback_count"], ",d"), f(r["flight_time_s"], ".1f"), f(r["mean_update_s"], ".4f"),
            f(r["max_update_s"], ".4f"), f(r["h_ft"], ".4f"), f(r["V_ftps"], ".4f"), f(r["gamma_deg"], ".4f"),
            f(r["V_ftps_at_hf"], ".1e"), f(r["gamma_deg_at_hf"], ".1e")]) + " |")
    return "\n".join(lines)


@styled
def fig2_update_times(flights, draw=True):
    """Fig. 2 (a)/(b): the solve time of each feedback update, Case 1 and Case 2 on separate panels.

    Parameters
    ----------
    flights : dict of str -> History
        Case 1 flights go to panel (a), Case 2 flights (summary
        ``retarget_time_s`` set) to panel (b).
    draw : bool, optional

    Returns
    -------
    dict
        Per flight: ``update_number`` (1, 2, ...), ``update_t`` (s),
        ``solve_time`` (s, wall time of each re-solve), ``panel`` ("a" or
        "b"), ``guidance_period`` (s, the fixed clock's Delta T: the time
        the loop charges for every update) and ``retarget_update`` (the
        first update at or after t_r, Case 2); ``"paper"``: the paper's
        mean, minimum and maximum (Case 1) and Case 2 maximum update time
        (s); ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {}
    for n, h in flights.items():
        u = h.meta["updates"]
        tr = h.meta["summary"].get("retarget_time_s")
        ut = np.asarray(u["update_t"], dtype=float)
        data[n] = {"update_number": np.arange(1, ut.size + 1), "update_t": ut,
                   "solve_time": np.asarray(u["solve_time"], dtype=float), "panel": "b" if tr is not None else "a",
                   "guidance_period": float(h.case.guidance_period),
                   "retarget_update": (int(np.searchsorted(ut, tr)) + 1) if tr is not None else None}
    p = REPORTED
    data["paper"] = {"mean": p["resolve_time_s"]["mean"], "min": p["resolve_time_s"]["min"],
                     "max": p["resolve_time_s"]["max"], "case2_max": p["retarget_max_resolve_s"]}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(1, 2, (8, 4.2), sharey=True)
        pa = data["paper"]
        for k, (panel, title) in enumerate((("a", "(a) Case 1"), ("b", "(b) Case 2"))):
            a = ax[0, k]
            for n, h in flights.items():
                d = data[n]
                if d["panel"] != panel:
                    continue
                a.plot(d["update_number"], d["solve_time"], ".", ms=2.5, color=st[n]["color"],
                       label=f"ours, {flight_label(h)}: solve time")
                if d["retarget_update"] is not None:
                    a.axvline(d["retarget_update"], color="0.4", ls=":", lw=0.8)
            periods = {d["guidance_period"] for d in data.values() if isinstance(d, dict) and d.get("panel") == panel}
            for T in sorted(periods):
                a.axhline(T, color="k", lw=1.0, label=f"ours: fixed clock $\\Delta T$ = {T:g} s")
            if panel == "a":
                a.axhspan(pa["min"], pa["max"], color="0.85", zorder=0,
                          label=f"paper: range {pa['min']:g}–{pa['max']:g} s")
                a.axhline(pa["mean"], color="0.3", ls="--", lw=1.0, label=f"paper: mean {pa['mean']:g} s")
            else:
                a.axhline(pa["case2_max"], color="0.3", ls="--", lw=1.0,
                          label=f"paper: maximum {pa['case2_max']:g} s")
            a.set_yscale("log")
            _panel(a, title, "feedback update number", "update time (s)" if k == 0 else None)
            a.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
        data["figure"] = fig
    return data


@styled
def fig2_attitude(flights, draw=True):
    """Fig. 2 (c)/(d): angle of attack and bank angle, command against actual (deg).

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``alpha``, ``alpha_cmd``, ``sigma``,
        ``sigma_cmd`` (deg); ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {n: {"t": h.t, "alpha": np.rad2deg(h.alpha), "alpha_cmd": np.rad2deg(h.alpha_cmd),
                "sigma": np.rad2deg(h.sigma), "sigma_cmd": np.rad2deg(h.sigma_cmd)} for n, h in flights.items()}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(2, 1, (8, 6.0), sharex=True)
        for k, (key, sym, tag) in enumerate((("alpha", r"\alpha", "(c) angle of attack"),
                                              ("sigma", r"\sigma", "(d) bank angle"))):
            a = ax[k, 0]
            for n, h in flights.items():
                d, s, lab = data[n], st[n], flight_label(h)
                a.plot(d["t"], d[f"{key}_cmd"], color=s["color"], lw=3.2, alpha=0.35, solid_capstyle="butt",
                       label=f"{lab}: command ${sym}^*$")
                a.plot(d["t"], d[key], color=s["color"], ls=s["ls"], lw=1.2, label=f"{lab}: flown ${sym}$")
            tr = _mark_retarget(a, flights)
            if tr is not None and k == 0:
                a.annotate(r"$t_r$", (tr, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -12),
                           textcoords="offset points", fontsize=8, color="0.3")
            _panel(a, tag, "time $t$ (s)" if k == 1 else None, f"${sym}$ (deg)")
            a.legend(fontsize=8, ncol=2)
        data["figure"] = fig
    return data


@styled
def fig2_trajectory(flights, draw=True):
    """Fig. 2 (e): the reentry trajectory in 3-D (longitude, latitude, altitude) and its ground track.

    Returns
    -------
    dict
        Per flight: ``lon``, ``lat`` (deg), ``h`` (ft), ``V`` (ft/s) and
        ``taem`` (the interface of the summary: h ft, V ft/s, gamma deg);
        ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {n: {"h": h.h, "V": h.V, "lon": np.rad2deg(h.lon), "lat": np.rad2deg(h.lat),
                "taem": dict(h.meta["summary"]["taem"])} for n, h in flights.items()}
    if draw:
        import matplotlib.pyplot as plt

        st = _styles(flights)
        fig = plt.figure(figsize=(8.5, 4.4), dpi=DPI, constrained_layout=True)
        gs = fig.add_gridspec(1, 2, width_ratios=[1.15, 1.0])
        a3 = fig.add_subplot(gs[0, 0], projection="3d")
        ag = fig.add_subplot(gs[0, 1])
        for n, h in flights.items():
            d, s, lab = data[n], st[n], flight_label(h)
            tf = d["taem"]
            end = f"{lab} (TAEM: $V_f$ = {tf['V_ftps']:,.0f} ft/s, $\\gamma_f$ = {tf['gamma_deg']:.0f}°)"
            a3.plot(d["lon"], d["lat"], d["h"] / 1e3, color=s["color"], ls=s["ls"], lw=1.3, label=end)
            ag.plot(d["lon"], d["lat"], color=s["color"], ls=s["ls"], lw=1.3, label=lab)
            a3.scatter(d["lon"][-1], d["lat"][-1], d["h"][-1] / 1e3, color=s["color"], marker="s", s=14)
            ag.plot(d["lon"][-1], d["lat"][-1], "s", color=s["color"], ms=4)
        d0 = next(iter(data.values()))
        a3.scatter(d0["lon"][0], d0["lat"][0], d0["h"][0] / 1e3, color="k", marker="o", s=14)
        ag.plot(d0["lon"][0], d0["lat"][0], "ko", ms=4, label="entry ($t$ = 0)")
        a3.set_xlabel("longitude (deg)")
        a3.set_ylabel("latitude (deg)")
        a3.set_zlabel("altitude $h$ ($10^3$ ft)")
        a3.set_box_aspect(None, zoom=0.85)
        from matplotlib.ticker import MaxNLocator

        a3.xaxis.set_major_locator(MaxNLocator(5))
        a3.yaxis.set_major_locator(MaxNLocator(4))
        a3.set_title("(e) trajectory in 3-D", loc="left", fontsize=9)
        a3.legend(fontsize=8, loc="upper left")
        a3.view_init(elev=22, azim=-125)
        _panel(ag, "(e) ground track (squares: TAEM interface)", "longitude (deg)", "latitude (deg)")
        ag.legend(fontsize=8)
        data["figure"] = fig
    return data


@styled
def fig3_tracking(flights, draw=True):
    """Fig. 3: attitude errors (deg) and body-rate errors (deg/s), one panel per component.

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``attitude_error_deg`` (n, 3) = (alpha, beta,
        sigma) - command, ``rate_error_degps`` (n, 3) = (p, q, r) - command;
        ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {}
    for n, h in flights.items():
        data[n] = {"t": h.t,
                   "attitude_error_deg": np.rad2deg(np.column_stack([h.alpha - h.alpha_cmd, h.beta - h.beta_cmd,
                                                                     h.sigma - h.sigma_cmd])),
                   "rate_error_degps": np.rad2deg(np.column_stack([h.p - h.p_cmd, h.q - h.q_cmd, h.r - h.r_cmd]))}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(2, 3, (8.5, 5.2), sharex=True)
        for row, (key, comps, unit) in enumerate((("attitude_error_deg", _ATT, "deg"),
                                                   ("rate_error_degps", _RATE, "deg/s"))):
            for i, (word, sym) in enumerate(comps):
                a = ax[row, i]
                for j, (n, h) in enumerate(flights.items()):
                    s = st[n]
                    a.plot(data[n]["t"], data[n][key][:, i], color=s["color"], lw=1.3 if j == 0 else 1.2,
                           ls=s["ls"], label=flight_label(h))
                _mark_retarget(a, flights)
                tag = "(" + "abcdef"[3 * row + i] + ")"
                _panel(a, f"{tag} {word} error", "time $t$ (s)" if row == 1 else None,
                       f"${sym} - {sym}^*$ ({unit})")
                if len(flights) > 1:
                    a.legend(fontsize=8)
        data["figure"] = fig
    return data


@styled
def fig4_path(flights, draw=True):
    """Fig. 4: (a) heat rate, (b) dynamic pressure, (c) load factor with their limits; (d) the control moments.

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``heat_rate`` (Btu/ft^2/s),
        ``dynamic_pressure`` (lbf/ft^2), ``load_factor`` (g), ``M`` and
        ``M_cmd`` (n, 3) (ft lbf, achieved by the allocation and commanded
        by the attitude law), ``limits`` (the summary's ``path_limits``) and
        ``planning_limits`` (the limits lowered by the case's
        ``path_margin``, what the guidance plans against); ``"figure"`` if
        drawn.
    """
    flights = _as_flights(flights)
    data = {}
    for n, h in flights.items():
        lim = dict(h.meta["summary"]["path_limits"])
        margin = float(h.case.path_margin) if h.case is not None else 0.0
        data[n] = {"t": h.t, "heat_rate": h.heat_rate, "dynamic_pressure": h.dynamic_pressure,
                   "load_factor": h.load_factor, "limits": lim,
                   "planning_limits": {k: v * (1.0 - margin) for k, v in lim.items()}, "M": h.M, "M_cmd": h.M_cmd}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(2, 3, (8.5, 5.8), sharex=True)
        first = next(iter(flights))
        for i, (key, lab, tag) in enumerate(_PATH):
            a = ax[0, i]
            for n, h in flights.items():
                a.plot(data[n]["t"], data[n][key], color=st[n]["color"], ls=st[n]["ls"], lw=1.2,
                       label=flight_label(h))
            a.axhline(data[first]["limits"][key], color="k", lw=1.0, label="limit (Sect. 4)")
            if data[first]["planning_limits"][key] != data[first]["limits"][key]:
                a.axhline(data[first]["planning_limits"][key], color="0.4", ls=":", lw=1.0,
                          label="guidance's planning limit")
            _panel(a, tag, None, lab)
            a.set_ylim(0.0, 1.3 * data[first]["limits"][key])
            if i == 0:
                a.legend(fontsize=8, loc="center right")
        for i, lab in enumerate(("$M_x$ (roll)", "$M_y$ (pitch)", "$M_z$ (yaw)")):
            a = ax[1, i]
            for n, h in flights.items():
                a.plot(data[n]["t"], data[n]["M"][:, i] / 1e3, color=st[n]["color"], ls=st[n]["ls"], lw=1.2,
                       label=flight_label(h))
            _mark_retarget(a, flights)
            _panel(a, f"(d) control moment {lab}", "time $t$ (s)", r"moment ($10^3$ ft$\cdot$lbf)")
            a.legend(fontsize=8)
        data["figure"] = fig
    return data


@styled
def fig5_deflections(flights, draw=True):
    """Fig. 5: the eight control-surface deflections (deg), one panel each (right and left side by side).

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``delta_deg`` (n, 8) in the order of
        :data:`SURFACE_NAMES`; ``"limit_deg"`` (the +-40 deg of eq. (31));
        ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {n: {"t": h.t, "delta_deg": np.rad2deg(h.delta)} for n, h in flights.items()}
    data["limit_deg"] = float(np.rad2deg(DELTA_LIMIT))
    if draw:
        st = _styles(flights)
        fig, ax = _fig(4, 2, (8, 7.5), sharex=True, sharey="row")
        order = (("REI", "LEI"), ("REO", "LEO"), ("RF", "LF"), ("RR", "LR"))
        for row, pair in enumerate(order):
            for col, name in enumerate(pair):
                a = ax[row, col]
                j = SURFACE_NAMES.index(name)
                for n, h in flights.items():
                    a.plot(data[n]["t"], data[n]["delta_deg"][:, j], color=st[n]["color"], ls=st[n]["ls"],
                           lw=0.8, label=flight_label(h))
                _mark_retarget(a, flights)
                _panel(a, f"({'abcdefgh'[2 * row + col]}) {SURFACE_LABELS[name]}",
                       "time $t$ (s)" if row == 3 else None, f"$\\delta_{{\\mathrm{{{name}}}}}$ (deg)")
                if row == 0 and col == 0:
                    a.legend(fontsize=8)
        data["figure"] = fig
    return data


@styled
def paper_gains_flights(flights, t_max=60.0, draw=True):
    """The paper's gains with and without latency compensation: the first ``t_max`` seconds.

    Panels: (a) bank angle, command against actual; (b) the command jumps
    at the plan switches, ``|Delta alpha*|`` and ``|Delta sigma*|`` (deg); (c) the
    load factor with its limit; (d) the sideslip angle.

    Returns
    -------
    dict
        Per flight (within ``t <= t_max``): ``t``, ``sigma``, ``sigma_cmd``,
        ``beta`` (deg), ``load_factor`` (g), ``limit`` (the summary's load
        factor limit), ``switch_t`` (s, when a new plan takes over),
        ``jump_alpha_deg``, ``jump_sigma_deg`` (deg, the command jump there), ``stop_reason`` and ``flight_time_s``;
        ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {}
    for n, h in flights.items():
        k = h.t <= t_max
        u = h.meta["updates"]
        ja, js = np.asarray(u["command_jump_alpha"]), np.asarray(u["command_jump_sigma"])
        # a jump is recorded when a successful plan takes over, one guidance period after its update
        ok = np.asarray(u["solve_status"]) == 1
        t_sw = (np.asarray(u["update_t"], dtype=float)[ok] + float(h.case.guidance_period))[:ja.size]
        ku = t_sw <= t_max
        s = h.meta["summary"]
        data[n] = {"t": h.t[k], "sigma": np.rad2deg(h.sigma[k]), "sigma_cmd": np.rad2deg(h.sigma_cmd[k]),
                   "beta": np.rad2deg(h.beta[k]), "load_factor": h.load_factor[k],
                   "limit": s["path_limits"]["load_factor"], "switch_t": t_sw[ku],
                   "jump_alpha_deg": np.rad2deg(np.abs(ja[ku])), "jump_sigma_deg": np.rad2deg(np.abs(js[ku])),
                   "stop_reason": s["stop_reason"], "flight_time_s": s["flight_time_s"]}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(2, 2, (8.5, 6.2), sharex=True)
        for n, h in flights.items():
            d, c, lab = data[n], st[n]["color"], flight_label(h)
            ax[0, 0].plot(d["t"], d["sigma_cmd"], color=c, lw=3.2, alpha=0.35, label=f"{lab}: $\\sigma^*$")
            ax[0, 0].plot(d["t"], d["sigma"], color=c, lw=1.2, label=f"{lab}: $\\sigma$")
            ax[0, 1].plot(d["switch_t"], d["jump_sigma_deg"], "o-", color=c, ms=3, lw=1.2,
                          label=f"{lab}: $|\\Delta\\sigma^*|$")
            ax[0, 1].plot(d["switch_t"], d["jump_alpha_deg"], "s--", color=c, ms=3, lw=1.2, mfc="none",
                          label=f"{lab}: $|\\Delta\\alpha^*|$")
            ax[1, 0].plot(d["t"], d["load_factor"], color=c, lw=1.2, label=lab)
            ax[1, 1].plot(d["t"], d["beta"], color=c, lw=1.2, label=lab)
            if d["stop_reason"] != "taem_reached" and d["t"].size:
                for a in ax.flat:
                    a.axvline(d["t"][-1], color=c, ls=":", lw=0.8)
        first = next(iter(data.values()))
        ax[1, 0].axhline(first["limit"], color="k", lw=1.0, label="limit (Sect. 4)")
        _panel(ax[0, 0], "(a) bank angle, command and flown", None, r"$\sigma$ (deg)")
        _panel(ax[0, 1], "(b) command jump at each plan switch", None, "jump (deg)")
        _panel(ax[1, 0], "(c) load factor", "time $t$ (s)", "load factor $n$ (g)")
        _panel(ax[1, 1], "(d) sideslip angle", "time $t$ (s)", r"$\beta$ (deg)")
        for a in ax.flat:
            a.legend(fontsize=8, loc="upper left")
        data["figure"] = fig
    return data


# ---------------------------------------------------------------------------
# Beyond the paper (issue 19): Figs. 4(d) and 5 on the realistic vehicle
# ---------------------------------------------------------------------------

_AXES3 = ("$M_x$ (roll)", "$M_y$ (pitch)", "$M_z$ (yaw)")
_ORDER = (("REI", "LEI"), ("REO", "LEO"), ("RF", "LF"), ("RR", "LR"))


def _jets(h):
    """The jets' torque of a flight, ft*lbf (zeros without jets)."""
    c = h.channels
    return np.asarray(c["M_rcs"]) if "M_rcs" in c else np.zeros((h.t.size, 3))


@styled
def fig4d_effector_moments(flights, every=20, window=(300.0, 304.0), draw=True):
    """Fig. 4(d) with effectors that lag: demanded, allocated and realised moments, and the jets'.

    Parameters
    ----------
    flights : History or dict of str to History
        Flights on a vehicle with actuators (the named ``.../realistic`` ones).
    every : int, optional
        The realised moment of the whole flight is evaluated at every
        ``every``-th sample (:func:`rlv_igc.vehicle.realised_moments`; 20:
        every 0.1 s); in ``window`` at every sample.
    window : (float, float), optional
        A few seconds drawn at every sample (middle row), s.

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``M_cmd`` (the attitude law's demand), ``M``
        (the allocator's, eq. (34), with the jets'), ``M_rcs`` (the jets'
        torque), all (n, 3) ft lbf; ``t_realised`` (s) and ``M_realised``
        (m, 3) ft lbf (the surfaces as flown plus the jets, every
        ``every``-th sample); ``t_window`` and ``M_realised_window`` (every
        sample within ``window``); ``"window"``; ``"figure"`` if drawn.
    """
    from rlv_igc.vehicle import realised_moments

    flights = _as_flights(flights)
    data = {"window": tuple(float(w) for w in window)}
    for n, h in flights.items():
        tr, Mr = realised_moments(h, h.case.plant_vehicle, every=every)
        tw, Mw = realised_moments(h, h.case.plant_vehicle, every=1, window=window)
        data[n] = {"t": h.t, "M_cmd": h.M_cmd, "M": h.M, "M_rcs": _jets(h),
                   "t_realised": tr, "M_realised": Mr, "t_window": tw, "M_realised_window": Mw}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(3, 3, (8.5, 7.4))
        first = next(iter(flights))
        for n, h in flights.items():
            d, c, lab, ls = data[n], st[n]["color"], flight_label(h), st[n]["ls"]
            k = (d["t"] >= window[0]) & (d["t"] <= window[1])
            for i in range(3):
                ax[0, i].plot(d["t"], d["M_cmd"][:, i] / 1e3, color=c, lw=2.6, alpha=0.35,
                              label=f"{lab}: demanded $M^*$")
                ax[0, i].plot(d["t_realised"], d["M_realised"][:, i] / 1e3, color=c, lw=0.6,
                              ls=ls, label=f"{lab}: realised")
                ax[2, i].plot(d["t"], d["M_rcs"][:, i] / 1e3, color=c, lw=0.9, ls=ls,
                              label=f"{lab}: jets")
                if n != first:
                    continue                                      # the window: one flight
                ax[1, i].plot(d["t"][k], d["M_cmd"][k, i] / 1e3, color=c, lw=2.6, alpha=0.35,
                              label="demanded $M^*$")
                ax[1, i].plot(d["t"][k], d["M"][k, i] / 1e3, color="k", lw=0.8, ls=":",
                              label="allocated (34)")
                ax[1, i].plot(d["t_window"], d["M_realised_window"][:, i] / 1e3, color=c,
                              lw=1.0, label="realised")
        for i, lab in enumerate(_AXES3):
            _mark_retarget(ax[0, i], flights)
            _panel(ax[0, i], f"(d{i + 1}) {lab}", "time $t$ (s)", r"$10^3$ ft$\cdot$lbf")
            _panel(ax[1, i], f"(d{i + 4}) {lab}, {window[0]:g}-{window[1]:g} s",
                   "time $t$ (s)", r"$10^3$ ft$\cdot$lbf")
            _panel(ax[2, i], f"(d{i + 7}) jets' torque, {lab.split()[0]}", "time $t$ (s)",
                   r"$10^3$ ft$\cdot$lbf")
        _legend_below(fig, ax[:, 0], ncol=2)
        data["figure"] = fig
    return data


@styled
def fig5_actuated(flights, draw=True):
    """Fig. 5 with actuators: the eight deflections, allocated (commanded) and flown, with the limits.

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``delta_cmd_deg`` and ``delta_deg`` (n, 8)
        in the order of :data:`SURFACE_NAMES`; ``"limit_deg"`` (8 pairs,
        the summary's position limits); ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {n: {"t": h.t, "delta_cmd_deg": np.rad2deg(h.delta_cmd), "delta_deg": np.rad2deg(h.delta)}
            for n, h in flights.items()}
    first = next(iter(flights.values()))
    data["limit_deg"] = [tuple(p) for p in first.meta["summary"]["actuator"]["position_limit_deg"]]
    if draw:
        st = _styles(flights)
        fig, ax = _fig(4, 2, (8, 7.5), sharex=True, sharey="row")
        for row, pair in enumerate(_ORDER):
            for col, name in enumerate(pair):
                a, j = ax[row, col], SURFACE_NAMES.index(name)
                for n, h in flights.items():
                    d, c, lab = data[n], st[n]["color"], flight_label(h)
                    a.plot(d["t"], d["delta_cmd_deg"][:, j], color=c, lw=2.6, alpha=0.35,
                           label=f"{lab}: allocated")
                    a.plot(d["t"], d["delta_deg"][:, j], color=c, lw=0.8, ls=st[n]["ls"],
                           label=f"{lab}: flown")
                for lim in data["limit_deg"][j]:
                    a.axhline(lim, color="k", lw=0.9, label="limit (31)" if lim > 0 else None)
                _mark_retarget(a, flights)
                _panel(a, f"({'abcdefgh'[2 * row + col]}) {SURFACE_LABELS[name]}",
                       "time $t$ (s)" if row == 3 else None, f"$\\delta_{{\\mathrm{{{name}}}}}$ (deg)")
                a.set_ylim(1.1 * data["limit_deg"][j][0], 1.1 * data["limit_deg"][j][1])
        _legend_below(fig, ax[3, 0], ncol=3)
        data["figure"] = fig
    return data


@styled
def surface_rates(flights, draw=True):
    """The rates the eight surfaces flew against their rate limits (issue 19).

    Returns
    -------
    dict
        Per flight: ``t`` (s), ``rate_deg_s`` (n, 8) (the largest ``|rate|`` of
        each surface over each sample, the channel ``delta_rate``), and
        ``rate_limit_deg_s`` (8, the summary's); ``"figure"`` if drawn.
    """
    flights = _as_flights(flights)
    data = {n: {"t": h.t, "rate_deg_s": np.rad2deg(np.asarray(h.channels["delta_rate"])),
                "rate_limit_deg_s": list(h.meta["summary"]["actuator"]["rate_limit_deg_s"])}
            for n, h in flights.items()}
    if draw:
        st = _styles(flights)
        fig, ax = _fig(4, 2, (8, 7.0), sharex=True, sharey="row")
        for row, pair in enumerate(_ORDER):
            for col, name in enumerate(pair):
                a, j = ax[row, col], SURFACE_NAMES.index(name)
                for n, h in flights.items():
                    d = data[n]
                    a.plot(d["t"], d["rate_deg_s"][:, j], color=st[n]["color"], lw=0.7,
                           ls=st[n]["ls"], label=flight_label(h))
                lim = next(iter(data.values()))["rate_limit_deg_s"][j]
                a.axhline(lim, color="k", lw=0.9, label="rate limit")
                a.set_ylim(0.0, 1.15 * lim)
                _mark_retarget(a, flights)
                _panel(a, f"({'abcdefgh'[2 * row + col]}) {SURFACE_LABELS[name]}",
                       "time $t$ (s)" if row == 3 else None, "|rate| (deg/s)")
        ax[0, 0].legend(fontsize=7, loc="upper right")
        data["figure"] = fig
    return data


def actuator_rows(h):
    """One row per surface of a flight's ``actuator`` summary block (a Table's rows).

    Returns
    -------
    list of list
        Surface, rate limit (deg/s), largest rate flown (deg/s), time at the
        rate limit (s), time the allocation sat at its rate box (s), largest
        ``|delta|`` (deg) and largest ``|delta - delta_cmd|`` (deg); numbers
        formatted at the resolution the tests check.
    """
    a = h.meta["summary"]["actuator"]
    big = np.rad2deg(np.abs(np.asarray(h.delta)).max(axis=0))
    return [[name, f"{a['rate_limit_deg_s'][j]:g}", f"{a['peak_rate_deg_s'][j]:.2f}",
             f"{a['time_rate_limited_s'][j]:.1f}", f"{a['time_allocation_rate_limited_s'][j]:.1f}",
             f"{big[j]:.1f}", f"{a['max_position_error_deg'][j]:.2f}"]
            for j, name in enumerate(SURFACE_NAMES)]


def jet_rows(h):
    """One row per body axis of a flight's ``rcs`` summary block (a Table's rows).

    Returns
    -------
    list of list
        Axis, torque limit (ft lbf), hand-over (q-bar psf, Mach), largest
        torque (ft lbf), time used (s), time at the torque limit (s), last
        use (s), impulse (ft lbf s).
    """
    j = h.meta["summary"]["rcs"]
    last = [("-" if v is None else f"{v:.1f}") for v in j["last_used_s"]]
    return [[ax, f"{j['torque_limit_ftlbf'][i]:,.0f}",
             f"{j['qbar_handover_psf'][i]:g} / {j['mach_handover'][i]:g}",
             f"{j['peak_torque_ftlbf'][i]:,.0f}", f"{j['time_used_s'][i]:.1f}",
             f"{j['time_at_limit_s'][i]:.1f}", last[i], f"{j['impulse_ftlbfs'][i]:,.0f}"]
            for i, ax in enumerate(("roll", "pitch", "yaw"))]


@styled
def actuated_attitude(flights, t_max=60.0, surface="REI", draw=True):
    """The attitude loop with actuators in it: the first ``t_max`` seconds of realistic flights.

    Panels: (a) angle of attack and (b) bank angle, command (wide pale)
    against flown; (c) sideslip; (d) pitch moment, demanded (wide pale)
    against the allocator's, on a symmetric log scale; (e) one surface,
    allocated (wide pale) against flown; (f) the jets' pitch and roll
    torque. The flights are labelled by their keys.

    Returns
    -------
    dict
        Per flight (within ``t <= t_max``): ``t`` (s), ``alpha``,
        ``alpha_cmd``, ``sigma``, ``sigma_cmd``, ``beta`` (deg), ``M_cmd``,
        ``M``, ``M_rcs`` (n, 3) ft lbf, ``delta_cmd``, ``delta`` (deg, of
        ``surface``), ``stop_reason``, ``flight_time_s``; ``"figure"`` if
        drawn.
    """
    flights = _as_flights(flights)
    j = SURFACE_NAMES.index(surface)
    data = {}
    for n, h in flights.items():
        k = h.t <= t_max
        s = h.meta["summary"]
        data[n] = {"t": h.t[k], **{v: np.rad2deg(getattr(h, v)[k]) for v in
                                   ("alpha", "alpha_cmd", "sigma", "sigma_cmd", "beta")},
                   "M_cmd": h.M_cmd[k], "M": h.M[k], "M_rcs": _jets(h)[k],
                   "delta_cmd": np.rad2deg(h.delta_cmd[k, j]), "delta": np.rad2deg(h.delta[k, j]),
                   "stop_reason": s["stop_reason"], "flight_time_s": s["flight_time_s"]}
    if draw:
        fig, ax = _fig(2, 3, (8.5, 5.4), sharex=True)
        colors = ("#2166ac", "#e08214", "#1b7837", "#762a83")
        for (n, h), c in zip(flights.items(), colors):
            d = data[n]
            for a, v in ((ax[0, 0], "alpha"), (ax[0, 1], "sigma")):
                a.plot(d["t"], d[f"{v}_cmd"], color=c, lw=3.0, alpha=0.35)
                a.plot(d["t"], d[v], color=c, lw=1.0, label=n)
            ax[0, 2].plot(d["t"], d["beta"], color=c, lw=1.0)
            ax[1, 0].plot(d["t"], d["M_cmd"][:, 1], color=c, lw=3.0, alpha=0.35)
            ax[1, 0].plot(d["t"], d["M"][:, 1], color=c, lw=1.0)
            ax[1, 1].plot(d["t"], d["delta_cmd"], color=c, lw=3.0, alpha=0.35)
            ax[1, 1].plot(d["t"], d["delta"], color=c, lw=1.0)
            ax[1, 2].plot(d["t"], d["M_rcs"][:, 1] / 1e3, color=c, lw=1.0, label=f"{n}: pitch")
            ax[1, 2].plot(d["t"], d["M_rcs"][:, 0] / 1e3, color=c, lw=1.0, ls="--",
                          label=f"{n}: roll")
            if d["stop_reason"] != "time_limit" and d["t"].size:
                for a in ax.flat:
                    a.axvline(d["t"][-1], color=c, ls=":", lw=0.8)
        ax[1, 0].set_yscale("symlog", linthresh=1e4)          # the departing flight's 1e6
        _panel(ax[0, 0], "(a) angle of attack", None, r"$\alpha$ (deg)")
        _panel(ax[0, 1], "(b) bank angle", None, r"$\sigma$ (deg)")
        _panel(ax[0, 2], "(c) sideslip", None, r"$\beta$ (deg)")
        _panel(ax[1, 0], "(d) pitch moment", "time $t$ (s)", r"$M_y$ (ft$\cdot$lbf)")
        _panel(ax[1, 1], f"(e) {SURFACE_LABELS[surface]}", "time $t$ (s)",
               f"$\\delta_{{\\mathrm{{{surface}}}}}$ (deg)")
        _panel(ax[1, 2], "(f) jets' torque", "time $t$ (s)", r"torque ($10^3$ ft$\cdot$lbf)")
        ax[0, 0].legend(fontsize=7)
        ax[1, 2].legend(fontsize=7)
        data["figure"] = fig
    return data
