# %% [markdown]
# # Simulation results (Sect. 4): Case 1 and Case 2 in the integrated closed loop
#
# The paper's Sect. 4 flies the integrated guidance and control loop twice:
# **Case 1** to the original TAEM interface ($h_f$ = 80,000 ft,
# $V_f$ = 2,500 ft/s, $\gamma_f$ = −5°) and **Case 2**, where the interface
# changes at $t_r = 100(1+\varepsilon)$ s to $V_f$ = 2,000 ft/s,
# $\gamma_f$ = −6°. Both fly with the moment disturbance $\Delta D$ and a
# ±30 % inertia error, and stop at the first sample inside (35). This chapter
# shows our counterpart of each panel of Figs. 2–5 and of Table 1, in the
# paper's layout and units.
#
# **What is flown.** Each named flight of {py:mod}`rlv_igc.simulation.runs`
# (`NAMED_FLIGHTS`) starts with the off-line plan (Step 1). From $t_1$ = 15 s
# the GPM is re-solved every $\Delta T$ = 1 s on a *fixed* clock, so every run
# is deterministic. The attitude loop runs at 5 ms with the `tuned` preset,
# the allocation (34) runs at every sample, and the 6-DOF truth carries
# $\Delta D$ and $(1 \pm 0.3)\,I$. Case 2's $t_r$ = {glue:text}`t_r:.2f` s comes from the
# project seed. The notebook only calls `named_flight` and the figure
# functions of {py:mod}`rlv_igc.figures.closed_loop`; every number below comes from
# those flights.
#
# **Why our numbers differ from the paper's, in general.**
# 1. *Vehicle.* Ours is Betts' shuttle (aerodynamics, mass, heat-rate model)
#    with a **surrogate** moment and surface model. The paper's X-33
#    derivatives are not public (see {doc}`vehicle_model`). Flight times,
#    attitude profiles and deflections are therefore those of our vehicle.
# 2. *Clock.* The paper measures each update's computation time
#    $\Delta T_i$ and uses it as the next update interval (Remark 1). We
#    charge a fixed 1 s per update and record the solver's wall time beside
#    it, so the figures and the checked numbers do not depend on the machine.
# 3. *Latency compensation* (errata C1): each re-solve starts from the state
#    predicted at its activation time, so the command no longer jumps at a
#    plan switch. The last section shows what the paper's own gains do with
#    and without it ({doc}`../book/paper_gains`).
# 4. *Stop test* (errata C5): like the paper, we stop at the first 5 ms
#    sample inside (35). Our $|\Delta h|$ at that sample is therefore close
#    to the 30 ft bound. We also report the errors at the downward crossing
#    of $h_f$.
#
# Errata C1–C5 ({doc}`../book/errata`, *Closed loop*) give the details.
#
# **Numbers in the text.** Every number of a flight quoted in the text and
# the captions below is inserted from the flights when the book is built
# (`glue`), so it cannot drift from the figures.
#
# ## The paper's Fig. 1: the integrated guidance and control architecture
#
# {numref}`fig-sect4-1` draws the architecture from the package's source.

# %% tags=["hide-input"]
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import Markdown, display
from myst_nb import glue

from rlv_igc.figures import Table
from rlv_igc.figures import closed_loop as fc
from rlv_igc.figures.architecture import fig1_architecture
from rlv_igc.paper import (
    CONTROLLER_GAINS,
    GUIDANCE_FIRST_UPDATE,
    INITIAL_STATE,
    OBSERVER_GAINS,
    REPORTED,
    STOP_TOLERANCE,
)
from rlv_igc.metrics import oscillation
from rlv_igc.simulation.runs import named_flight


def show(key, data):
    """Glue the figure of a figure function's result for the captions below
    (and do not display it here)."""
    glue(key, data["figure"], display=False)
    plt.close(data["figure"])


def num(key, value):
    """Glue a number for the text and captions ({glue:text}`key:format`)."""
    glue(
        key,
        float(value) if isinstance(value, (float, np.floating)) else int(value),
        display=False,
    )


arch = fig1_architecture()
num("fig1_blocks", len(arch["blocks"]))
num("fig1_modules", len(arch["software_nodes"]))
num("fig1_imports", len(arch["software_edges"]))
show("fig1", arch)

# %% [markdown]
# ```{glue:figure} fig1
# :name: fig-sect4-1
#
# **Paper's Fig. 1: the integrated guidance and control architecture, drawn
# from the package's own source.** (a) The signal flow: the off-line Step 1
# plan, the on-line feedback guidance (GPM re-solves, retargeting), the
# commands $\alpha^*, \sigma^*, \dot\alpha^*, \dot\sigma^*$ to the outer
# (attitude) loop, $\omega^*$ to the inner (rate) loop, the moment $M$ to the
# allocation (34), the deflections $\delta$ of the eight surfaces to the
# 6-DOF vehicle over a rotating Earth, and the measured state back. Each of
# the {glue:text}`fig1_blocks` blocks names the module and the function or
# class that implements it; each arrow's colour names the loop module that
# wires it (the 5 ms loop `simulation.fastloop`, the guidance loop
# `simulation.closed_loop`), found as the module that imports both ends.
# (b) The software layer: the {glue:text}`fig1_modules` modules of (a) by
# their layer rank, with all {glue:text}`fig1_imports` direct imports between
# them, read from the source by {py:func}`rlv_igc.layers.import_graph`
# ({py:mod}`rlv_igc.figures.architecture`; a renamed module breaks this figure, and
# `tests/test_figure_architecture.py` checks every block and arrow). *What
# differs from the paper's drawing:* the paper draws three parts (real-time
# optimal trajectory, controller with disturbance observer, allocator)
# around the 6-DOF model (1)–(12); ours adds the software that implements
# them. The two loops of Sect. 3.3 are one class here (`AttitudeController`
# runs (22)–(25) in one 5 ms step), the Step-1 plan also warm-starts the
# re-solves, and each re-solve starts from the state predicted at its
# activation time (errata C1), not from the state measured at $t_i$.
# ```

# %%
CASES = ("case1/+0.3", "case1/-0.3", "case2/+0.3", "case2/-0.3")
flights = {name: named_flight(name) for name in CASES}
pair = {
    name: flights[name] for name in ("case1/+0.3", "case2/+0.3")
}  # Case 1 and Case 2 overlaid


# %% tags=["nbval-check-output"]
Table(["flight", "stop", "flight time, s", "updates", "failed solves",
       "max command jump, deg"],
      [[name, s["stop_reason"], f"{s['flight_time_s']:.1f}", s["feedback_count"],
        s["failed_solves"], f"{max(s['max_command_jump_deg'].values()):.3f}"]
       for name, s in ((n, h.meta["summary"]) for n, h in flights.items())])

# %% [markdown]
# ## The paper's Table 1: feedback count, update time and terminal errors
#
# Rows "ours" are the four flights; the last two rows are the paper's values
# (Table 1 and the text of Sect. 4, from {py:data}`rlv_igc.paper.REPORTED`). The
# update times of our rows are the solver's wall times on this machine.
# They are not used by the loop, which charges the fixed 1 s clock for every
# update, and they differ from run to run.

# %%
rows = fc.table1(flights)
Markdown(fc.table1_markdown(rows))

# %% tags=["nbval-check-output"]
display(Table(["flight", "updates", "|dh| at the stop, ft", "|dV| at the stop, ft/s",
               "|dgamma| at the stop, deg", "|dV| at h_f < 0.01 ft/s",
               "|dgamma| at h_f < 0.001 deg"],
              [[r["flight"], r["feedback_count"], f"{r['h_ft']:.0f}",
                f"{r['V_ftps']:.1f}", f"{r['gamma_deg']:.3f}",
                r["V_ftps_at_hf"] < 0.01, r["gamma_deg_at_hf"] < 0.001]
               for r in rows if r["source"] == "ours"]))
PAPER_KEYS = {"feedback_count": "updates", "mean_update_s": "mean update, s",
              "max_update_s": "max update, s", "h_ft": "|dh|, ft",
              "V_ftps": "|dV|, ft/s", "gamma_deg": "|dgamma|, deg"}
Table(["flight (as reported)", *PAPER_KEYS.values()],
      [[r["flight"], *("-" if r[k] is None else r[k] for k in PAPER_KEYS)]
       for r in rows if r["source"] != "ours"])

# %% tags=["remove-cell"]
s1, s2 = flights["case1/+0.3"].meta["summary"], flights["case2/+0.3"].meta["summary"]
case1 = flights["case1/+0.3"].case
ours = [r for r in rows if r["source"] == "ours"]
num("n_case1", s1["feedback_count"])
num("n_case2", s2["feedback_count"])
num("tf_case1", s1["flight_time_s"])
num("tf_case2", s2["flight_time_s"])
num("t1", GUIDANCE_FIRST_UPDATE)
num("final_hold", case1.final_hold)
num("clock", case1.guidance_period)
num("n_paper", REPORTED["feedback_updates"])
num("dt_paper", REPORTED["resolve_time_s"]["mean"])
num(
    "tf_paper_implied",
    GUIDANCE_FIRST_UPDATE
    + REPORTED["feedback_updates"] * REPORTED["resolve_time_s"]["mean"],
)
num("dh_stop_min", min(r["h_ft"] for r in ours))
num("dh_bound", STOP_TOLERANCE["h"])
descent = [
    -h.V[-1] * np.sin(h.gamma[-1]) for h in flights.values()
]  # ft/s at the stop sample
num("descent_min", min(descent))
num("descent_max", max(descent))
num("descent_per_sample", max(descent) * case1.dt)
num("dV_stop_min", min(r["V_ftps"] for r in ours))
num("dV_stop_max", max(r["V_ftps"] for r in ours))
num("dgamma_stop_max", max(r["gamma_deg"] for r in ours))
num("V_paper", REPORTED["terminal_error"]["V_ft_s"])
num("gamma_paper", REPORTED["terminal_error"]["gamma_deg"])

# %% [markdown]
# All four flights end inside (35). **Feedback count:**
# {glue:text}`n_case1:,d` updates in Case 1 and {glue:text}`n_case2:,d` in
# Case 2, against the paper's {glue:text}`n_paper:,d`. The count is the
# flight time after $t_1$ = {glue:text}`t1:g` s divided by the clock
# ({glue:text}`clock:g` s per update), less the final
# {glue:text}`final_hold:g` s, where no re-solve is started (errata C4). Our
# shuttle reaches the interface in {glue:text}`tf_case1:.1f` s (Case 1) and
# {glue:text}`tf_case2:.1f` s (Case 2). The paper's count with a mean
# $\Delta T_i$ of {glue:text}`dt_paper:g` s implies a flight of about
# {glue:text}`tf_paper_implied:,.0f` s. **Terminal errors:** $|\Delta h|$ ≥
# {glue:text}`dh_stop_min:.1f` ft is a property of the stop test (errata
# C5): the vehicle descends at {glue:text}`descent_min:.0f`–{glue:text}`descent_max:.0f`
# ft/s near $h_f$, at most {glue:text}`descent_per_sample:.2f` ft per 5 ms
# sample, so the first sample inside (35) lies within about that of the
# {glue:text}`dh_bound:g` ft bound. $|\Delta V|$ ({glue:text}`dV_stop_min:.1f`–{glue:text}`dV_stop_max:.1f`
# ft/s) and $|\Delta\gamma|$ (≤ {glue:text}`dgamma_stop_max:.3f`°) are within
# the paper's {glue:text}`V_paper:g` ft/s and {glue:text}`gamma_paper:g`°. At
# the $h_f$ crossing both are at the level of the integration error.
#
# ## The paper's Fig. 2: update times, attitude commands and the trajectory
#
# {numref}`fig-sect4-2ab` shows the update times, {numref}`fig-sect4-2cd` the
# attitude commands and {numref}`fig-sect4-2e` the trajectory.

# %%
show("fig2ab", fc.fig2_update_times(flights))
show("fig2cd", fc.fig2_attitude(pair))
show("fig2e", fc.fig2_trajectory(pair))

# %% tags=["remove-cell"]
p = REPORTED
num("paper_min", p["resolve_time_s"]["min"])
num("paper_max", p["resolve_time_s"]["max"])
num("paper_mean", p["resolve_time_s"]["mean"])
num("paper_case2_max", p["retarget_max_resolve_s"])
num("t_r", s2["retarget_time_s"])
e1 = s1["max_tracking_error_deg"]
num("err_alpha", e1["alpha"])
num("err_sigma", e1["sigma"])
num("lon0", np.rad2deg(INITIAL_STATE[1]))
num("lat0", np.rad2deg(INITIAL_STATE[2]))
num("h0_kft", INITIAL_STATE[0] / 1e3)
h1, h2 = flights["case1/+0.3"], flights["case2/+0.3"]
num("tf_longer", s2["flight_time_s"] - s1["flight_time_s"])
num("lat_south", np.rad2deg(h1.lat[-1] - h2.lat[-1]))

# %% [markdown]
# ```{glue:figure} fig2ab
# :name: fig-sect4-2ab
#
# **Paper's Fig. 2 (a), (b): update time per feedback update**, (a) Case 1,
# (b) Case 2, both inertia signs. Dots: the wall time of each of our
# re-solves on the machine that built this page (mostly tens of
# milliseconds; they vary from run to run and with the machine's load).
# Solid line: the fixed {glue:text}`clock:g` s clock that the loop charges
# per update. Grey band and dashed line: the paper's measured range
# {glue:text}`paper_min:g`–{glue:text}`paper_max:g` s and mean
# {glue:text}`paper_mean:g` s (Case 1) and its Case 2 maximum of
# {glue:text}`paper_case2_max:g` s. The dotted line in (b) marks the update
# at which the new interface arrives ($t_r$ = {glue:text}`t_r:.2f` s). *What differs:* the paper uses its measured times as
# the update intervals (Remark 1); our fixed clock makes the flights
# deterministic, and our warm-started (8, 5) mesh solves within the 1 s it
# is given. Our solve at the retarget update stays far below the paper's
# {glue:text}`paper_case2_max:g` s.
# ```
#
# ```{glue:figure} fig2cd
# :name: fig-sect4-2cd
#
# **Paper's Fig. 2 (c), (d): angle of attack and bank angle, command
# against actual**, Case 1 (blue) and Case 2 (red, dashed), $1.3I$. Wide pale
# lines: the guidance commands $\alpha^*$, $\sigma^*$; thin lines: the flown
# attitude. Both cases fly the same plan until $t_r$ (dotted line); Case 2
# then bleeds the extra energy its slower interface requires with a higher
# $\alpha$ toward the end of the flight. The flown and commanded curves cannot be
# told apart at this scale: after 20 s the largest errors are
# {glue:text}`err_alpha:.3f`° in $\alpha$ and {glue:text}`err_sigma:.3f`° in
# $\sigma$ (Fig. 3). *What differs:* the profiles are
# those of Betts' shuttle under our path limits, not the paper's X-33; the
# commands have no jumps at the plan switches because of latency
# compensation (errata C1).
# ```
#
# ```{glue:figure} fig2e
# :name: fig-sect4-2e
#
# **Paper's Fig. 2 (e): the reentry trajectory**, in 3-D (left) and its
# ground track (right), Case 1 and Case 2 overlaid, from the entry state of
# Sect. 4 (longitude {glue:text}`lon0:.2f`°, latitude {glue:text}`lat0:.2f`°,
# {glue:text}`h0_kft:.2f` kft; black dot) to the TAEM interface (squares).
# The retargeted Case 2 flies {glue:text}`tf_longer:.1f` s longer and ends
# {glue:text}`lat_south:.2f`° further south. *What differs:* the
# cross-range and down-range are those of our vehicle; the paper's
# trajectory is flown by a different airframe.
# ```
#
# ## The paper's Fig. 3: tracking errors
#
# {numref}`fig-sect4-3` shows the tracking errors of Case 1.

# %%
f3 = fc.fig3_tracking({"case1/+0.3": flights["case1/+0.3"]})
show("fig3", f3)

# %% tags=["remove-cell"]
T_SPLIT = 180.0   # s: the end of the hard bank modulation, read off the figure
d3 = f3["case1/+0.3"]
early = d3["t"] <= T_SPLIT
num("t_split", T_SPLIT)
num("err_att_early", np.max(np.abs(d3["attitude_error_deg"][early])))
num("err_roll_early", np.max(np.abs(d3["rate_error_degps"][early, 0])))
num("err_att_late", np.max(np.abs(d3["attitude_error_deg"][~early])))

# %% tags=["nbval-check-output"]
# two decimals: the third moves between CPUs (2e-4 deg) and with the on-board
# estimates
Table(["flight", "max |alpha error| after 20 s, deg", "beta, deg", "sigma, deg"],
      [[name, *(f"{e[k]:.2f}" for k in ("alpha", "beta", "sigma"))]
       for name, e in ((n, h.meta["summary"]["max_tracking_error_deg"])
                       for n, h in flights.items())])

# %% [markdown]
# ```{glue:figure} fig3
# :name: fig-sect4-3
#
# **Paper's Fig. 3: attitude tracking errors (a)–(c) and body-rate tracking
# errors (d)–(f)**, Case 1, $1.3I$ (one flight, so that no curve hides
# another; Case 2 is identical until $t_r$, and the maxima of all four
# flights are in the table above). The errors are largest during the first
# {glue:text}`t_split:g` s, while the bank angle is modulated hard to hold
# the heat-rate and dynamic-pressure limits: up to
# {glue:text}`err_att_early:.3f`° in attitude and
# {glue:text}`err_roll_early:.2f`°/s in roll rate. After
# {glue:text}`t_split:g` s they stay below {glue:text}`err_att_late:.1e`°. *What differs:* our errors are
# smaller than the paper's because the `tuned` preset is used (the paper's
# gains leave larger errors and, without latency compensation, diverge;
# last section) and because the allocator's moment model is the truth's
# (our surrogate), up to the inertia error and $\Delta D$.
# ```
#
# ## The paper's Fig. 4: path constraints and control moments
#
# {numref}`fig-sect4-4` shows the path constraints and the moments.

# %%
f4 = fc.fig4_path(pair)
show("fig4", f4)

# %% tags=["remove-cell"]
m1, lim1 = s1["path_max"], s1["path_limits"]
num("q_dot_max", m1["heat_rate"])
num("qbar_max", m1["dynamic_pressure"])
num("n_max", m1["load_factor"])
num("q_dot_lim", lim1["heat_rate"])
num("qbar_lim", lim1["dynamic_pressure"])
num("n_lim", lim1["load_factor"])
num("margin_pct", 100 * case1.path_margin)
num(
    "M_peak",
    max(
        np.max(np.abs(d["M"])) for d in f4.values() if isinstance(d, dict) and "M" in d
    ),
)

# %% tags=["nbval-check-output"]
rows = []
for name, h in flights.items():
    s = h.meta["summary"]
    m, lim = s["path_max"], s["path_limits"]
    rows.append([name, f"{m['heat_rate']:.1f}", f"{lim['heat_rate']:g}",
                 f"{m['dynamic_pressure']:.1f}", f"{lim['dynamic_pressure']:g}",
                 f"{m['load_factor']:.2f}", f"{lim['load_factor']:g}"])
Table(["flight", "max heat rate, Btu/ft^2/s", "limit, Btu/ft^2/s", "max q, lbf/ft^2",
       "limit, lbf/ft^2", "max n, g", "limit, g"], rows)

# %% [markdown]
# ```{glue:figure} fig4
# :name: fig-sect4-4
#
# **Paper's Fig. 4: (a) heat rate, (b) dynamic pressure, (c) load factor,
# each with its limit (solid black), and (d) the control moments**
# $M_x, M_y, M_z$ achieved by the allocation, Case 1 (blue) and Case 2 (red,
# dashed), $1.3I$. The dotted line is the limit lowered by
# {glue:text}`margin_pct:g` % that the on-line guidance plans against
# (errata C3). The flown maxima are {glue:text}`q_dot_max:.2f` Btu/ft²/s,
# {glue:text}`qbar_max:.2f` lbf/ft² and {glue:text}`n_max:.3f` g, against
# {glue:text}`q_dot_lim:g`, {glue:text}`qbar_lim:g` and {glue:text}`n_lim:g`.
# The two cases coincide until $t_r$; Case 2's path is the same up to
# that point, so its maxima are the same. *What differs:* without the
# planning margin the mesh, which enforces the limits only at its nodes,
# let the load factor exceed its limit between nodes (errata C3). The
# paper does not report a margin. The moments are those of our surrogate
# model: they peak at {glue:text}`M_peak:,.0f` ft·lbf during the bank
# modulation and are nearly zero afterwards.
# ```
#
# ## The paper's Fig. 5: control-surface deflections
#
# {numref}`fig-sect4-5` shows the deflections of the eight surfaces.

# %%
show("fig5", fc.fig5_deflections(pair))

# %% tags=["nbval-check-output"]
Table(["flight", "max |delta|, deg", "limit, deg"],
      [[name, f"{h.meta['summary']['max_deflection_deg']:.2f}",
        f"{fc.fig5_deflections(h, draw=False)['limit_deg']:g}"]
       for name, h in flights.items()])

# %% tags=["remove-cell"]
num("delta_max", max(h.meta["summary"]["max_deflection_deg"] for h in flights.values()))
num("delta_lim", fc.fig5_deflections(h1, draw=False)["limit_deg"])

# %% [markdown]
# ```{glue:figure} fig5
# :name: fig-sect4-5
#
# **Paper's Fig. 5: the eight control-surface deflections**, right surfaces
# left, left surfaces right: inboard and outboard elevons, body flaps,
# rudders. Case 1 (blue) and Case 2 (red, dashed), $1.3I$. All stay within
# ±{glue:text}`delta_max:.2f`°, far inside the ±{glue:text}`delta_lim:g`°
# limits of (31); the elevons and body flaps carry the
# pitch trim (they move together), the rudders move only while the bank
# angle is modulated. *What differs:* the effectiveness matrix is our
# surrogate (the X-33 derivatives are not public), so the size of the
# deflections and the split between the surfaces are ours. The pattern of
# symmetric pitch surfaces and differential roll and yaw surfaces follows
# from the allocation (34) with $W_\delta = I_8$.
# ```
#
# ## The paper's own gains
#
# The flights above use the `tuned` preset. The paper's own gains
# (Sect. 4: $K_1^o$ = {glue:text}`K1o:g`, $K_2^o$ = {glue:text}`K2o:g`,
# $K_1^i$ = {glue:text}`K1i:g`, $K_2^i$ = {glue:text}`K2i:g`, $p$ = {glue:text}`p_gain:g`,
# observers {glue:text}`k1:g`, {glue:text}`k2:g`, {glue:text}`k3:g`, {glue:text}`k4:g`) **fly Case 1 to the interface
# once the re-solves are latency-compensated**. With the printed scheme
# (each plan starts from the attitude measured at $t_i$ and takes over at
# $t_i + \Delta T$) they **diverge**. Each plan switch then makes the
# command jump by about the tracking error. The paper's lightly damped outer
# observer ($\zeta \approx 0.125$) overshoots each jump, and the next plan
# jumps back further, an oscillation at half the guidance rate that
# doubles every second. In our run it ends with the load factor above its
# limit at {glue:text}`tf_uncomp:.1f` s ({numref}`fig-sect4-paper-gains`).
# {doc}`../book/paper_gains` has the mechanism, the
# evidence and the one-number fix (outer observer $k_1$ = 0.9).

# %%
paper = {
    name: named_flight(name)
    for name in ("case1/paper/+0.3", "case1/paper-uncompensated/+0.3")
}
show("fig_paper_gains", fc.paper_gains_flights(paper))

# %% tags=["remove-cell"]
sc, su = (
    paper["case1/paper/+0.3"].meta["summary"],
    paper["case1/paper-uncompensated/+0.3"].meta["summary"],
)
num("tf_comp", sc["flight_time_s"])
num("tf_uncomp", su["flight_time_s"])
num("jump_sigma", su["max_command_jump_deg"]["sigma"])
num("jump_alpha", su["max_command_jump_deg"]["alpha"])
num("n_lim_paper", su["path_limits"]["load_factor"])
num("path_tol_pct", 100 * paper["case1/paper-uncompensated/+0.3"].case.path_tolerance)
for k, v in {**CONTROLLER_GAINS, **OBSERVER_GAINS}.items():
    num("p_gain" if k == "p" else k, v)
num(
    "first_switch",
    GUIDANCE_FIRST_UPDATE
    + paper["case1/paper-uncompensated/+0.3"].case.guidance_period,
)

# %% tags=["nbval-check-output"]
rows = []
for name, h in paper.items():
    s = h.meta["summary"]
    e = s["max_tracking_error_deg"]
    jump = s["max_command_jump_deg"]
    rows.append([name, s["stop_reason"], f"{s['flight_time_s']:.1f}",
                 f"{s['feedback_count']} ({s['failed_solves']} failed)",
                 s["path_max"]["load_factor"] > 1.02 * s["path_limits"]["load_factor"],
                 f"{jump['alpha']:.1f} / {jump['sigma']:.1f}",
                 " / ".join(f"{e[k]:.2g}" for k in ("alpha", "beta", "sigma"))])
Table(["flight", "stop", "at t, s", "updates", "load factor > 1.02 x limit",
       "max command jump alpha / sigma, deg",
       "max |error| after 20 s alpha / beta / sigma, deg"], rows)

# %% [markdown]
# ```{glue:figure} fig_paper_gains
# :name: fig-sect4-paper-gains
#
# **The paper's gains, Case 1, $1.3I$, the first 60 s**, with latency
# compensation (blue, flies to the interface at {glue:text}`tf_comp:.1f` s)
# and with the printed scheme (orange, stops at {glue:text}`tf_uncomp:.1f` s).
# (a) Bank angle, command (wide pale) and flown. (b) The command jumps at
# each plan switch: zero with compensation; without it they alternate and
# grow to {glue:text}`jump_sigma:.1f`° in $\sigma^*$ and
# {glue:text}`jump_alpha:.1f`° in $\alpha^*$. (c) The load factor: the
# uncompensated flight ends when it exceeds its {glue:text}`n_lim_paper:g` g
# limit by more than the {glue:text}`path_tol_pct:g` % tolerance. (d) The
# sideslip angle oscillates with growing amplitude once the switches start
# at $t_1 + \Delta T$ = {glue:text}`first_switch:g` s. The paper does not show this
# case: its loop flies with its gains. What we cannot tell is whether its
# measured $\Delta T_i$, its vehicle or a treatment of (13) that the text
# does not spell out (errata C2) damps the switch transients there.
# ```

# %% [markdown]
# ## Beyond the paper: Figs. 4(d) and 5 on the realistic vehicle
#
# In the flights above no surface leaves ±{glue:text}`delta_max:.1f`° of
# neutral and the surfaces are ideal (issue 19). The named flights
# `case1/+0.3/realistic` and `case2/+0.3/realistic` fly the same Case 1 and
# Case 2 ($1.3I$, the same options) on the realistic vehicle of
# {doc}`vehicle_model` (*The effectors*), in the truth and in the flight
# software: the winged cone's moment tables (NASA TM-102610), second-order
# hydraulic actuators with rate limits of 20°/s (elevons, rudders) and 5°/s
# (body flaps), and the Orbiter's aft reaction-control jets with the pitch
# jets kept on to Mach 1 (a sensitivity, not the Orbiter's schedule:
# {doc}`../book/wingedcone_moments`). The allocation (34) runs on the
# rate-limited box of each sample, with the jets as three more effectors
# ({doc}`allocation`). **This section is beyond the paper**; nothing above
# it changes.

# %%
REALISTIC = ("case1/+0.3/realistic", "case2/+0.3/realistic")
real = {name: named_flight(name) for name in REALISTIC}
r1 = real["case1/+0.3/realistic"]
f4r = fc.fig4d_effector_moments(real)
show("fig4d_realistic", f4r)
show("fig5_realistic", fc.fig5_actuated(real))
show("rates_realistic", fc.surface_rates({"case1/+0.3/realistic": r1}))

# %% tags=["remove-cell"]
sr1, sr2 = (real[n].meta["summary"] for n in REALISTIC)
act1 = sr1["actuator"]
WINDOW = f4r["window"]
freq, m_std = oscillation(r1.t, r1.M_cmd[:, 1], WINDOW)
num("rl_tf1", sr1["flight_time_s"])
num("rl_tf2", sr2["flight_time_s"])
num("rl_dh1", sr1["terminal_error"]["at_stop"]["h_ft"])
num("rl_dV1", sr1["terminal_error"]["at_stop"]["V_ftps"])
num("rl_dg1", sr1["terminal_error"]["at_stop"]["gamma_deg"])
num("rl_dh2", sr2["terminal_error"]["at_stop"]["h_ft"])
num("rl_dV2", sr2["terminal_error"]["at_stop"]["V_ftps"])
num("rl_dg2", sr2["terminal_error"]["at_stop"]["gamma_deg"])
num("rl_delta_max", sr1["max_deflection_deg"])
num("rl_rudder_max", np.rad2deg(np.abs(r1.delta[:, 6:]).max()))
num("rl_trim_end", np.rad2deg(r1.delta[-1, 4]))
num("rl_trim_start", np.rad2deg(r1.delta[0, 4]))
num("rl_rate_elevon", max(act1["peak_rate_deg_s"][:4]))
num("rl_rate_flap", max(act1["peak_rate_deg_s"][4:6]))
num("rl_flap_limited", act1["time_rate_limited_s"][4])
num("rl_flap_limited_pct", 100 * act1["time_rate_limited_s"][4] / sr1["flight_time_s"])
num("rl_flap_limited2", sr2["actuator"]["time_rate_limited_s"][4])
num("rl_elevon_limited", max(act1["time_rate_limited_s"][:4]))
num("rl_rudder_limited", act1["time_rate_limited_s"][6])
num("rl_lag", max(act1["max_position_error_deg"]))
pitch_surfaces = np.rad2deg(np.abs(r1.delta[:, :6]))
num("rl_trim_lo", pitch_surfaces.min())
num("rl_trim_hi", pitch_surfaces.max())
rate1 = np.asarray(r1.channels["delta_rate"])
limit1 = np.deg2rad(act1["rate_limit_deg_s"])
at_limit = rate1 >= (1 - 1e-9) * limit1        # the summary's test (RATE_LIMITED_RTOL)
num("rl_fast_last", max(r1.t[at_limit[:, j]].max() for j in (0, 1, 2, 3, 6, 7)))
num("rl_t_stops", r1.t[np.argmax(pitch_surfaces.max(axis=1) >= 40.0 - 1e-3)])
num("rl_freq", freq)
num("rl_mstd", m_std)
num("rl_w0", WINDOW[0])
num("rl_w1", WINDOW[1])
num("rl_err_alpha", sr1["max_tracking_error_deg"]["alpha"])
num("rl_err_sigma", sr1["max_tracking_error_deg"]["sigma"])
num("rl_jet_yaw_peak", sr1["rcs"]["peak_torque_ftlbf"][2])
num("rl_jet_pitch_peak", sr1["rcs"]["peak_torque_ftlbf"][1])
num("rl_jet_yaw_limit", sr1["rcs"]["torque_limit_ftlbf"][2])
num("rl_jet_pitch_limit", sr1["rcs"]["torque_limit_ftlbf"][1])
num("rl_M_peak_paper", max(np.max(np.abs(d["M"])) for d in f4.values()
                           if isinstance(d, dict) and "M" in d))
num("rl_M_peak", max(np.max(np.abs(real[n].M_cmd)) for n in REALISTIC))

# %% tags=["nbval-check-output"]
# meets (35) and the flight time at 0.1 s; the errors at the stop, see the text
Table(["flight", "stop", "flight time, s", "(35) met", "max |delta|, deg",
       "largest surface rate / its limit"],
      [[name, s["stop_reason"], f"{s['flight_time_s']:.1f}", s["meets_taem_tolerance"],
        f"{s['max_deflection_deg']:.0f}",
        f"{max(np.divide(a['peak_rate_deg_s'], a['rate_limit_deg_s'])):.2f}"]
       for name, s, a in ((n, h.meta["summary"], h.meta["summary"]["actuator"])
                          for n, h in real.items())])

# %% [markdown]
# Both flights meet (35): Case 1 at {glue:text}`rl_tf1:.1f` s
# ($|\Delta h|$ = {glue:text}`rl_dh1:.1f` ft, $|\Delta V|$ =
# {glue:text}`rl_dV1:.2f` ft/s, $|\Delta\gamma|$ = {glue:text}`rl_dg1:.4f`°)
# and Case 2 at {glue:text}`rl_tf2:.1f` s ({glue:text}`rl_dh2:.1f` ft,
# {glue:text}`rl_dV2:.2f` ft/s, {glue:text}`rl_dg2:.4f`°). The attitude
# errors after 20 s stay below {glue:text}`rl_err_alpha:.3f`° in $\alpha$ and
# {glue:text}`rl_err_sigma:.3f`° in $\sigma$. {numref}`fig-sect4-4d-realistic`
# shows the moments, {numref}`fig-sect4-5-realistic` the deflections and
# {numref}`fig-sect4-rates-realistic` the rates.
#
# ```{glue:figure} fig4d_realistic
# :name: fig-sect4-4d-realistic
#
# **Fig. 4(d) on the realistic vehicle (beyond the paper): the control
# moments**, Case 1 (blue) and Case 2 (red, dashed), $1.3I$. (d1)–(d3)
# The moment the attitude law demands, $M^*$ (wide pale), and the moment
# the effectors realise (thin: the winged cone's tables at the surfaces'
# flown positions plus the jets' torque, every 0.1 s). (d4)–(d6) Case 1 over
# {glue:text}`rl_w0:g`–{glue:text}`rl_w1:g` s at every 5 ms sample: the
# demand, the moment of the allocated deflections (34) (dotted) and the
# realised one. (d7)–(d9) The jets' torque. *What differs from the paper:*
# the moments do not settle near zero after the bank modulation as in the
# paper's figure and in {numref}`fig-sect4-4`. The demand oscillates at
# {glue:text}`rl_freq:.1f` Hz for the whole flight, with a standard
# deviation of {glue:text}`rl_mstd:,.0f` ft·lbf in pitch, and the realised
# moment follows it a fraction of a cycle late (d4–d6). This is a limit cycle
# of the rate loop through the actuators' lag and the flaps' rate limit
# (the flaps sit at their 5°/s limit for {glue:text}`rl_flap_limited_pct:.0f` %
# of Case 1). The attitude stays within hundredths of a degree of its
# command. The largest demand is {glue:text}`rl_M_peak:,.0f` ft·lbf,
# against {glue:text}`rl_M_peak_paper:,.0f` ft·lbf in {numref}`fig-sect4-4`.
# The roll jets never fly: the entry starts above their 10 lbf/ft²
# hand-over. The yaw jets work during the bank modulation (up to
# {glue:text}`rl_jet_yaw_peak:,.0f` of {glue:text}`rl_jet_yaw_limit:,.0f`
# ft·lbf) and the pitch jets up to {glue:text}`rl_jet_pitch_peak:,.0f` of
# {glue:text}`rl_jet_pitch_limit:,.0f` ft·lbf, during the bank modulation and
# again from {glue:text}`rl_t_stops:.0f` s, when the pitch surfaces reach their
# −40° limit.
# ```
#
# ```{glue:figure} fig5_realistic
# :name: fig-sect4-5-realistic
#
# **Fig. 5 on the realistic vehicle (beyond the paper): the eight
# deflections**, allocated by (34) (wide pale) and flown by the actuators
# (thin), Case 1 (blue) and Case 2 (red, dashed), $1.3I$; black lines: the
# ±40° limits of (31). *What differs from the paper and from
# {numref}`fig-sect4-5`:* the elevons and body flaps carry the winged cone's
# pitch trim, from {glue:text}`rl_trim_start:.1f`° (trailing edge up) at the
# entry to {glue:text}`rl_trim_end:.1f`° at the end, where they reach the
# −40° limit ({glue:text}`rl_delta_max:.1f`° at most). The deck is held at its
# 15° edge in $\alpha$, so these are its edge values, not data at the flown
# $\alpha$ ({doc}`vehicle_model`). The rudders stay within
# ±{glue:text}`rl_rudder_max:.1f`°. The flown positions lag the allocated
# ones by at most {glue:text}`rl_lag:.2f`°, too little to see at this scale.
# ```
#
# ```{glue:figure} rates_realistic
# :name: fig-sect4-rates-realistic
#
# **The surface rates of Case 1 on the realistic vehicle (beyond the paper)**:
# the largest |rate| of each surface over each 5 ms sample, against its rate
# limit (black line). The {glue:text}`rl_freq:.1f` Hz oscillation of
# {numref}`fig-sect4-4d-realistic` fills the band under each curve's upper
# edge. Elevons and rudders reach their 20°/s limit during the bank
# modulation only, the last time at {glue:text}`rl_fast_last:.0f` s (the
# elevons for {glue:text}`rl_elevon_limited:.1f` s in all,
# the rudders {glue:text}`rl_rudder_limited:.1f` s). The body flaps run at
# their 5°/s for {glue:text}`rl_flap_limited:.0f` s of the flight (Case 2:
# {glue:text}`rl_flap_limited2:.0f` s). No rate exceeds its limit: the
# largest are {glue:text}`rl_rate_elevon:.2f`°/s (elevons) and
# {glue:text}`rl_rate_flap:.2f`°/s (flaps). The paper's surfaces are ideal,
# and it shows no rates.
# ```
#
# Per surface, Case 1 (the summary's `actuator` block): the time at the rate
# limit, and the time the allocator's rate-limited box was binding.

# %%
display(Table(["surface", "rate limit, deg/s", "largest rate, deg/s",
               "at the rate limit, s", "allocation at its rate box, s",
               "max |delta|, deg", "max |delta - delta_cmd|, deg"],
              fc.actuator_rows(r1)))
# the jets (the summary's rcs block): hand-over "q-bar psf / Mach"
Table(["jets", "torque limit, ft*lbf", "flown below q-bar / above Mach",
       "largest torque, ft*lbf", "used, s", "at the limit, s", "last used, s",
       "impulse, ft*lbf*s"], fc.jet_rows(r1))

# %% [markdown]
# **What differs from the paper's figures, and why.** The paper's
# deflections stay within a few degrees and its moments settle after the
# bank modulation; ours did too on the surrogate vehicle
# ({numref}`fig-sect4-5`). On the realistic vehicle the pitch surfaces carry
# {glue:text}`rl_trim_lo:.0f`–{glue:text}`rl_trim_hi:.0f`° of trim, and its
# surfaces are 5 to 15 times less effective than the surrogate's
# ({doc}`vehicle_model`, {doc}`../book/wingedcone_moments`). The rate limits and
# the actuators' lag make the attitude loop's moment demand oscillate at
# {glue:text}`rl_freq:.1f` Hz with the flaps on their rate limit.
# The loop still tracks its attitude commands and meets (35). A limit cycle
# of this kind is what rate saturation is known to cause. Removing it would
# take an inner loop designed with the actuators in it (a lower inner-loop
# bandwidth, or a command filter on $\omega^*$), which the paper's loop does
# not have and this page does not attempt. Without the jets the same loop
# departs in the first seconds ({doc}`attitude_control`).
