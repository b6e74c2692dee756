# %% [markdown]
# # Monte Carlo campaigns: dispersions, the off-line-plan baseline, effector failures
#
# *Beyond the paper* (issue 11). The paper flies each of its Sect. 4 cases
# once, with two uncertainty classes: a ±30 % inertia error and the moment
# disturbance $\Delta D_i = A[1 + \sin(\pi t/T_1) + \sin(\pi t/T_2)]$. This
# chapter flies Case 1 many times with many more dispersions, all on the
# truth side: the guidance, the controller and the allocator keep the
# nominal vehicle. It asks three questions:
#
# 1. How often does the scheme as configured meet the stop test (35), and why
#    does it miss when it does?
# 2. What does the on-line feedback buy? We fly the same draws with a
#    baseline that never re-solves: it tracks the off-line Step-1 plan.
# 3. What happens when one of the eight surfaces sticks, or runs hard-over to
#    its ±40° limit (Case 3)?
#
# **Where the numbers come from.** The chapter reads only the campaign
# stores committed in `rlv_igc/data/campaigns/` (one Parquet row per run,
# with `campaign.json` for the settings and `provenance.json` for the
# package version and git commit). It flies nothing, so it renders in
# seconds. To fly the campaigns again (the first is the long one: about
# 14 core-seconds per run on average, see the last section):
#
# ```bash
# python -m rlv_igc campaign --runs 200 \
#     --out DIR/case1-online --workers 2 --seed 20261213
# python -m rlv_igc campaign --runs 200 --out DIR/case1-offline --workers 2 \
#     --seed 20261213 --baseline
# python -m rlv_igc campaign --runs 50 --dispersion paper \
#     --out DIR/case1-paper --workers 1
# python -m rlv_igc campaign --runs 50 --path-margin 0.06 \
#     --out DIR/case1-margin6 --workers 1
# python -m rlv_igc campaign --case 3 --runs 9 --dispersion none \
#     --out DIR/case3 --workers 2
# python -m rlv_igc campaign --case 3 --failures hardover --runs 17 --dispersion none \
#     --out DIR/case3-hardover --workers 1
# python -m rlv_igc campaign --case 3 --failures all --runs 25 --dispersion none \
#     --effectors realistic --path-protection off --density-uncertainty 0 \
#     --out DIR/case3-realistic --workers 2
# python -m rlv_igc campaign --case 3 --failures hardover --runs 17 --dispersion none \
#     --effectors realistic --path-protection off --density-uncertainty 0 \
#     --failure-time 174.5 --out DIR/case3-realistic-peakq --workers 2
# python -m rlv_igc campaign --case 3 --failures stuck --runs 9 --dispersion none \
#     --effectors realistic --path-protection off --density-uncertainty 0 \
#     --failure-time 174.5 --out DIR/case3-realistic-peakq-stuck --workers 2
# ```
#
# Rerunning a command on the same folder resumes it: only the missing
# indices fly. Pointing `--out` at a committed folder completes that store.
#
# **What is dispersed** (`rlv_igc.campaign.Dispersion`, uniform on centre
# ± half-width). Lift and drag are dispersed by ±10 %, the base moment
# coefficients and the control effectiveness by ±20 %. Density gets a
# ±15 % bias plus three altitude harmonics of ±3 % each. The inertia error
# is ±30 % and the disturbance amplitude a factor in [0, 2]. The
# disturbance **phases** $\varphi_1, \varphi_2$ (in $\sin(\pi t/T_1 +
# \varphi_1)$ and $\sin(\pi t/T_2 + \varphi_2)$, the same on the three axes)
# are drawn in $U(0, 2\pi)$; the paper's are 0. The entry state is dispersed
# by ±1000 ft, ±50 ft/s, ±0.02° and ±0.2°. The phase and entry-state widths
# are *surrogates*: the paper gives none. Run $i$ draws everything from
# `default_rng([20261213, i])` alone, so any run replays by itself.

# %% tags=["hide-input"]
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display
from myst_nb import glue

from rlv_igc.campaign import PEAK_QBAR_TIME, failure_verdict
from rlv_igc.campaign import statistics as st
from rlv_igc.figures import Table
from rlv_igc.figures import campaign as fcamp
from rlv_igc.paper import REPORTED

online, on_set, on_prov = st.load(st.committed_store("case1-online"))
offline, off_set, off_prov = st.load(st.committed_store("case1-offline"))
case3, c3_set, c3_prov = st.load(st.committed_store("case3"))
hardover, ho_set, ho_prov = st.load(st.committed_store("case3-hardover"))
real, real_set, real_prov = st.load(st.committed_store("case3-realistic"))
realq, realq_set, realq_prov = st.load(st.committed_store("case3-realistic-peakq"))
realqs, realqs_set, realqs_prov = st.load(
    st.committed_store("case3-realistic-peakq-stuck"))
paper_mc, pmc_set, pmc_prov = st.load(st.committed_store("case1-paper"))
margin, mg_set, mg_prov = st.load(st.committed_store("case1-margin6"))


def show(key, data):
    """Glue the figure of a figure function's result for the captioned figure
    below (and do not display it here)."""
    glue(key, data["figure"], display=False)
    plt.close(data["figure"])


#: the column titles of the three terminal errors, with their units
ERRORS = [f"|d{k.split('_')[0]}|, {unit}" for k, unit in st.TERMINAL_KEYS]
#: the stop reasons of a run, in the column order of the outcome tables
STOPS = ("taem_reached", "taem_missed", "path_violation", "solver_failures")


def percents(interval):
    """An interval of fractions as ``"lo-hi"`` in per cent."""
    return f"{100 * interval[0]:.1f}-{100 * interval[1]:.1f}"


def outcomes(stores):
    """One row per store (``{label: rows}``): the runs that meet (35), the
    success rate with its Wilson and Clopper-Pearson 95 % intervals, and the
    runs per stop reason."""
    stops = {label: st.stop_reasons(rows) for label, rows in stores.items()}
    seen = {reason for counts in stops.values() for reason in counts}
    cols = [s for s in STOPS if s in seen] + sorted(seen - set(STOPS), key=str)
    table = []
    for label, rows in stores.items():
        s = st.success(rows)
        table.append([label, s["n"], s["k"], f"{100 * s['rate']:.1f}",
                      percents(s["wilson"]), percents(s["clopper_pearson"]),
                      *(stops[label].get(c, 0) for c in cols)])
    return Table(["campaign", "runs", "meet (35)", "success, %", "Wilson 95 %, %",
                  "Clopper-Pearson 95 %, %", *(f"{c}, runs" for c in cols)], table)


# %% tags=["nbval-check-output"]
Table(["store", "campaign", "runs planned", "runs stored", "seed", "guidance",
       "other setting", "commit"],
      [[name, label, s.get("runs", "-"), len(rows), s.get("seed", "-"),
        s.get("guidance", "-"),
        ", ".join([f"{k} {s[k]}" for k in ("path_margin", "failures", "failure_time")
                   if k in s]
                  + ([f"effectors {s['effectors']['set']}"] if "effectors" in s
                     else []))
        or "-",
        (prov or {}).get("git_commit", "?")[:10]]
       for name, label, (rows, s, prov) in (
           ("case1-online", "on-line", (online, on_set, on_prov)),
           ("case1-offline", "baseline", (offline, off_set, off_prov)),
           ("case1-paper", "paper dispersion", (paper_mc, pmc_set, pmc_prov)),
           ("case1-margin6", "planning margin", (margin, mg_set, mg_prov)),
           ("case3", "Case 3", (case3, c3_set, c3_prov)),
           ("case3-hardover", "Case 3 hard-over", (hardover, ho_set, ho_prov)),
           ("case3-realistic", "Case 3, realistic", (real, real_set, real_prov)),
           ("case3-realistic-peakq", "Case 3, realistic, peak q-bar",
            (realq, realq_set, realq_prov)),
           ("case3-realistic-peakq-stuck", "Case 3, realistic, peak q-bar, stuck",
            (realqs, realqs_set, realqs_prov)))])

# %% [markdown]
# ## 1. How often (35) is met
#
# The success rate is the fraction of runs whose stop reason is
# `taem_reached`, that is, which reach a sample inside (35) before any other
# stop. Its 95 % interval is the Wilson score interval; the Clopper–Pearson
# (exact) interval is given beside it.

# %% tags=["nbval-check-output"]
outcomes({"on-line feedback": online, "off-line-plan baseline": offline})

# %% [markdown]
# ### The paper's uncertainty classes only
#
# The store `case1-paper` flies 50 runs of the same campaign with only the
# paper's two uncertainty classes dispersed (`--dispersion paper`,
# `Dispersion.paper()`): the inertia error in ±30 % and the disturbance
# amplitude, a factor in [0, 2]. The paper itself flies the inertia error at
# +30 % and −30 %, at amplitude 1. Everything else keeps its nominal value:
# lift, drag, density, moments, effectiveness, the entry state, and the
# disturbance phases (0). The terminal errors below are those at the first
# sample inside (35). Beside them is the paper's Table 1, a single flight
# (`rlv_igc.paper.REPORTED`), with the count of runs whose error is at or
# below it.

# %% tags=["nbval-check-output"]
ps = st.success(paper_mc)
outcomes({"paper dispersion": paper_mc})

# %% tags=["nbval-check-output"]
te = st.terminal_errors(paper_mc, where="at_stop")
tc = st.terminal_errors(paper_mc, where="at_h_f_crossing")
cols = []
for (k, unit), rk, dec in zip(
    st.TERMINAL_KEYS, ("h_ft", "V_ft_s", "gamma_deg"), (3, 4, 6)
):
    q, ref = st.quantiles(te[k]), REPORTED["terminal_error"][rk]
    cols.append([f"{np.min(te[k]):.{dec}f}", f"{q['median']:.{dec}f}",
                 f"{q['max']:.{dec}f}", ref,
                 f"{int(np.sum(te[k] <= ref))} of {te[k].size}",
                 f"{np.max(tc[k]):.1e}"])
what = ("min at the stop", "median at the stop", "max at the stop",
        "Table 1 (one flight)", "runs at or below Table 1", "max at the h_f crossing")
Table(["terminal error", *ERRORS], [[w, *c] for w, c in zip(what, zip(*cols))])

# %% tags=["nbval-check-output"]
Table(["flight time to (35), s", "re-solves per run",
       *(f"worst {q} margin, %" for q in st.path_margins(paper_mc))],
      [[", ".join(str(t) for t in sorted({round(r["flight_time_s"], 3)
                                          for r in paper_mc})),
        ", ".join(str(n) for n in sorted({r["feedback_count"] for r in paper_mc})),
        *(f"{100 * m['worst']:+.2f}" for m in st.path_margins(paper_mc).values())]])

# %% tags=["remove-input"]
glue("paper_k", ps["k"], display=False)
glue("paper_n", ps["n"], display=False)
glue("paper_wilson_lo", 100 * ps["wilson"][0], display=False)
glue("paper_wilson_hi", 100 * ps["wilson"][1], display=False)
for k, _ in st.TERMINAL_KEYS:
    glue(f"paper_spread_{k}", float(np.ptp(te[k])), display=False)
glue("paper_cross_V", float(np.max(tc["V_ftps"])), display=False)
glue("paper_cross_gamma", float(np.max(tc["gamma_deg"])), display=False)

# %% [markdown]
# **Result.** {glue:text}`paper_k` of {glue:text}`paper_n` runs meet (35),
# with a Wilson 95 % interval of {glue:text}`paper_wilson_lo:.1f`–{glue:text}`paper_wilson_hi:.1f` %:
# {glue:text}`paper_k` successes out of {glue:text}`paper_n` cannot tell a
# true rate of 100 % from one near {glue:text}`paper_wilson_lo:.0f` %.
# The two draws hardly reach the trajectory. Every run makes the same
# number of re-solves and reaches (35) at the same time, and over the 50
# runs the terminal errors spread by {glue:text}`paper_spread_h_ft:.4f` ft,
# {glue:text}`paper_spread_V_ftps:.1e` ft/s and
# {glue:text}`paper_spread_gamma_deg:.1e`°. The attitude loop absorbs the inertia error and the disturbance, as
# the class means of Section 1 suggested for the full campaign.
#
# Against Table 1: $|\Delta V|$ and $|\Delta\gamma|$ are smaller than the
# paper's in every run. $|\Delta h|$ is about 29 ft in every run, against
# the paper's 12.34 ft. That number is set by the stop test, not by the
# guidance. Near $h_f$ the vehicle descends about 1.1 ft per 5 ms sample
# ($V \sin|\gamma| \approx 2500 \sin 5° \approx 218$ ft/s). The run
# stops at the first sample inside the 30 ft bound, so $|\Delta h|$ lands
# between 29 and 30 ft whatever the trajectory. The paper does not say at
# which instant it reads its errors; its 12.34 ft cannot come from this
# stop rule. At the $h_f$ crossing itself, a fraction of a second after the
# stop, $|\Delta V|$ and $|\Delta\gamma|$ stay below
# {glue:text}`paper_cross_V:.0e` ft/s and {glue:text}`paper_cross_gamma:.0e`°
# in every run: with the nominal lift, drag and density, the truth flies the
# plan almost exactly.

# %% [markdown]
# ### Every failed on-line run, classified
#
# Each run that misses (35) is listed with its stop reason and with what
# was exceeded. For a `path_violation` that is the path quantities whose
# maximum went above its limit; for `taem_missed` (the vehicle fell through
# $h_f$ without a sample inside (35)) it is the bounds of (35) missed at
# the $h_f$ crossing. The list also gives the failed re-solves on the way
# and the three draws that push the run towards its failure. Those are the
# draws with the largest $\rho\,u$, where $u \in [-1, 1]$ is the run's unit
# draw. $\rho$ is the rank correlation over the whole campaign (Section 2)
# of that draw with a path-violation stop for a path violation, and with
# failure otherwise.

# %% tags=["nbval-check-output"]
fails = st.classify_failures(online)
display(Table(["failure class", "runs"],
              st.failure_classes(fails, coarse=True).items()))
Table(["failure class in detail", "runs"], st.failure_classes(fails).items())

# %% tags=["nbval-check-output"]
rows = []
for f in fails:
    what = (
        f["above_limit"] if f["stop_reason"] == "path_violation" else f["missed_bounds"]
    )
    rows.append([f["index"], f["stop_reason"], f"{f['flight_time_s']:.1f}",
                 ",".join(what) or "-", f["failed_solves"],
                 ", ".join(f"{n} u={u:+.2f}" for n, u in f["drivers"]) or "-"])
Table(["run", "stop reason", "t, s", "exceeded", "failed re-solves", "drivers"], rows)

# %% [markdown]
# Mean unit draw $u$ of the main dispersions in each failure class (a
# uniform draw has mean 0 and spread ±1; a class mean near +0.5 means that
# class is made of runs drawn high in that dispersion):

# %% tags=["nbval-check-output"]
rows = []
for label, runs in (("on-line", online), ("baseline", offline)):
    cm = st.class_draw_means(runs)
    cols = [k for k in next(iter(cm.values())) if k != "n"]
    rows += [[label, key, d["n"], *(f"{d[c]:+.2f}" for c in cols)]
             for key, d in cm.items()]
Table(["campaign", "class", "runs", *cols], rows)

# %% [markdown]
# **What the failures have in common.** The issue asks that 100 % of the
# runs meet (35), or that each failure be explained. With the full
# dispersions the scheme as configured misses (35) in almost every run;
# with the paper's own uncertainty classes only (`--dispersion paper`:
# inertia ±30 %, disturbance amplitude) it meets (35) in
# {glue:text}`paper_k` of {glue:text}`paper_n` runs (the store
# `case1-paper`, above). The inertia, moment, effectiveness and disturbance dispersions
# matter much less: their class means stay closer to 0, and the attitude
# loop and the allocator absorb them.
# What the scheme cannot absorb is a **translational model error**: lift,
# drag and density, which the guidance keeps at their nominal values.
# Every on-line failure falls into one of three classes:
#
# 1. **`path_violation` between 100 and 150 s, at the pull-out.** The
#    Step-1 plan and every re-solve use the *nominal* lift and density, and
#    they ride the path limits: the load factor sits at 2.45 g, 2.5 g less
#    the 2 % planning margin. The main driver is denser air. The density
#    bias alone has a rank correlation near 0.8 with a path-violation stop
#    (Section 2), and more lift adds to it. With it, the normal load passes
#    2.55 g, 2 % over the limit; with denser air and less drag, the heat rate
#    passes its limit instead. The re-solves start from the measured state but
#    predict with the nominal model, so they cannot see this coming. The
#    scheme as configured cannot absorb a +density or +CL dispersion of this
#    size while it plans this close to the limits. A larger planning margin
#    removes most of these violations, but those runs then miss (35) at
#    $h_f$ instead (the next subsection). An estimate of density and lift
#    inside the guidance model might address both; that is not tested here.
# 2. **`taem_missed`: the vehicle falls through $h_f$ with
#    $|\Delta\gamma| > 0.1°$ or $|\Delta V| > 3$ ft/s.** (35) is very tight
#    compared with the dispersions: 0.1° of flight-path angle and 3 ft/s out
#    of 2,500. The last re-solve happens 5 s before the plan's end
#    (`final_hold`, errata C4). From then on, the attitude loop tracks a
#    plan computed with the nominal aerodynamics, and a few per cent of lift
#    or drag error over those seconds moves γ by more than 0.1°. The V
#    misses come mostly with thinner air (class mean of `density_bias`
#    below 0) and often after failed re-solves (`+solver` in the detailed
#    classes).
# 3. **`solver_failures`.** Re-solves fail (IPOPT reports an infeasible
#    problem) late in the flight: the dispersed truth has drifted to a state
#    from which the nominal model cannot reach the TAEM box inside the path
#    limits.
#
# The off-line-plan baseline (Section 4) fails every run. Without feedback,
# every dispersion goes straight into the terminal state. Too much lift
# gives a γ miss at $h_f$ (class mean of `CL_scale` about +0.5). Too little
# lift makes the vehicle sink deeper before the pull-out, where the load
# factor exceeds its limit. Denser air exceeds the dynamic-pressure limit.

# %% [markdown]
# ### A larger planning margin, on the same draws
#
# Class 1 above blames the path violations on planning 2 % below the
# limits with the nominal lift and density. The store `case1-margin6` tests
# that. It flies the first 50 draws of `case1-online` again, with every
# setting the same except the guidance's planning margin: 6 % instead of
# 2 % (`--path-margin 0.06`; `CampaignSpec.path_margin`, which sets
# `Case.path_margin`). The Step-1 plan and every re-solve then plan the
# pull-out at 2.35 g instead of 2.45 g. The truth's limits and the stop
# test, 2 % above them, are unchanged. So the truth may now run 8.5 % above
# the plan (1.02/0.94) before it is stopped, against 4.1 % (1.02/0.98)
# before. Why 6 %: three times the default, it doubles that room and still
# stays well inside the dispersion widths (density ±15 %, lift ±10 %), so
# the paired runs show which violations a margin removes and what becomes
# of those runs. The table pairs each run with its 2 % twin. For each pair
# of stop reasons it gives the lift factor $(1 + \text{density bias}) \times
# C_L\text{ scale}$ of its runs, the draw that drives the violations.

# %% tags=["nbval-check-output"]
base = [r for r in online if r["index"] < mg_set["runs"]]
lift = {r["index"]: (1 + r["draw.density_bias"]) * r["draw.CL_scale"] for r in base}
outcomes({
    (f"{100 * on_set.get('path_margin', 0.02):.0f} % margin (case1-online, runs"
     f" 0-{len(base) - 1})"): base,
    f"{100 * mg_set['path_margin']:.0f} % margin (case1-margin6)": margin,
})

# %% tags=["nbval-check-output"]
b2, b6 = ({r["index"]: r["stop_reason"] for r in rows} for rows in (base, margin))
moved = st.paired_stop_reasons(base, margin)
rows = []
for (a, b), n in moved.items():
    f = [lift[i] for i in b6 if b2[i] == a and b6[i] == b]
    rows.append([a, b, n, f"{min(f):.3f}", f"{np.median(f):.3f}", f"{max(f):.3f}"])
Table(["stop reason with 2 %", "with 6 %", "runs",
       "(1 + density bias) x CL scale: min", "median", "max"], rows)

# %% tags=["nbval-check-output"]
over, rows = {}, []
for q in ("load_factor", "heat_rate", "dynamic_pressure"):
    m2, m6 = st.path_margins(base)[q]["margins"], st.path_margins(margin)[q]["margins"]
    over[q] = (int(np.sum(m2 < 0)), int(np.sum(m6 < 0)))
    rows.append([q, *over[q], *(f"{100 * np.median(m):+.2f}" for m in (m2, m6))])
Table(["path quantity", "runs above the limit with 2 %", "with 6 %",
       "median margin with 2 %, %", "with 6 %, %"], rows)

# %% tags=["nbval-check-output"]
f6 = {f["index"]: f for f in st.classify_failures(margin)}
now_missed = [i for i in b6 if b2[i] == "path_violation" and b6[i] == "taem_missed"]
display(Table(["former path violations now missing (35) at h_f, by class", "runs"],
              st.failure_classes([f6[i] for i in now_missed], coarse=True).items()))
Table(["still a path violation with 6 %: run", "t, s", "above the limit"],
      [[i, f"{f6[i]['flight_time_s']:.1f}", ",".join(f6[i]["above_limit"])]
       for i in b6 if b6[i] == "path_violation"])

# %% tags=["remove-input"]
pv = sum(n for (a, _), n in moved.items() if a == "path_violation")
glue("mg_base_k", st.success(base)["k"], display=False)
glue("mg_k", st.success(margin)["k"], display=False)
glue("mg_both_k", st.paired_outcomes(base, margin)["both"], display=False)
glue("mg_pv", pv, display=False)
for b in ("taem_missed", "solver_failures", "path_violation"):
    glue(f"mg_pv_to_{b}", moved.get(("path_violation", b), 0), display=False)
glue("mg_n_over_2", over["load_factor"][0], display=False)
glue("mg_n_over_6", over["load_factor"][1], display=False)

# %% [markdown]
# **Result: the larger margin removes most path violations, but no
# failure.** With 6 %, {glue:text}`mg_k` of 50 runs meet (35), against
# {glue:text}`mg_base_k` with 2 %, and {glue:text}`mg_both_k` runs succeed
# both ways. Of the {glue:text}`mg_pv` path violations at 2 %,
# {glue:text}`mg_pv_to_taem_missed` now fly on to $h_f$ and miss (35)
# there (`taem_missed`), {glue:text}`mg_pv_to_solver_failures` end in failed
# re-solves, and {glue:text}`mg_pv_to_path_violation` still stop at a path
# limit. The runs whose load factor went above 2.5 g drop from
# {glue:text}`mg_n_over_2` to {glue:text}`mg_n_over_6`, and the median
# load-factor margin grows by 3 of the 4 points the plan was lowered.
#
# So class 1's explanation holds: the violations come from planning close
# to the limits with the nominal lift and density, and the margin absorbs
# most of them. Its cure does not follow. The runs that now survive the
# pull-out were drawn with more lift or denser air (their lift factor is
# above 1 in every run), and they then miss (35) at $h_f$ on the γ bound,
# like the runs of class 2. The planning margin trades a path violation for
# a TAEM miss. Meeting (35) under these dispersions would need a guidance
# model that learns the lift and density in flight; this chapter does not
# test that. Of the path violations left, one is the pull-out's load
# factor. The others are the dynamic-pressure limit, met between 140 and
# 195 s: the plan held further below the load-factor and heat-rate limits
# leaves less margin in dynamic pressure, and the runs above that limit
# rise from 3 to 5.

# %% [markdown]
# ## 2. Sensitivity of the outcome to each draw
#
# The table gives Spearman's rank correlation $\rho$ of each unit draw with
# success (0/1), with a path-violation stop (0/1) and with each terminal
# error at the stop, sorted by the path-violation column. With so few
# successes, $\rho$(success) says little. With $n$ runs, $|\rho| \lesssim
# 2/\sqrt{n}$ is indistinguishable from zero. The scatter plots of
# {numref}`fig-campaign-draws` show the terminal speed error against each
# draw.

# %% tags=["nbval-check-output"]
Table(["draw", "rho(success)", "rho(path viol.)", "rho(|dh|)", "rho(|dV|)",
       "rho(|dgamma|)"],
      [[d["draw"], *(f"{d[k]:.2f}" for k in ("rho_success", "rho_path_violation",
                                            "rho_h_ft", "rho_V_ftps", "rho_gamma_deg"))]
       for d in sorted(st.sensitivity(online),
                       key=lambda d: -abs(d["rho_path_violation"]))])

# %%
show("draws", fcamp.draw_scatter_figure(online))

# %% [markdown]
# ```{glue:figure} draws
# :name: fig-campaign-draws
#
# **The terminal speed error of every on-line run against each of its
# dispersions.** One panel per dispersion, drawn as a unit value $u$ in
# $[-1, 1]$; the speed error $|V - V_f|$ (ft/s, log scale) at the stop of the
# runs that reached $h_f$: dots for those that met (35), crosses for those
# that missed it. The runs that stopped before $h_f$ (path violation, solver
# failures, time limit) are the grey ticks at the foot of each panel. The
# paper flies no dispersed campaign.
# ```

# %% [markdown]
# ## 3. Terminal errors, path margins, solve times
#
# These are the terminal errors of the runs that met (35), at their first
# sample inside it (by construction, within the 30 ft / 3 ft/s / 0.1°
# bounds) and at the downward crossing of $h_f$. The path margin is
# $1 - \max/\text{limit}$ over each run; a negative margin means the limit
# was exceeded. The stop test allows 2 % above a limit before it stops a run
# as `path_violation`.
#
# One stored row is off: run 108 first meets (35) a few samples *below*
# $h_f$, which the 30 ft bound allows. The code it was flown with cut the
# record at the $h_f$ crossing and reported the errors there, so its row
# shows $|\Delta V|$ = 3.18 ft/s. The fix reports that run's errors at the
# sample inside (35) (`tests/test_campaign.py`). The row is kept as flown,
# at the commit in `provenance.json`, and its outcome, `taem_reached`, is
# unchanged.

# %% tags=["nbval-check-output"]
rows = []
for where, at in (("at_stop", "at the stop"),
                  ("at_h_f_crossing", "at the h_f crossing")):
    q = {k: st.quantiles(a) for k, a in st.terminal_errors(online, where=where).items()}
    rows += [[f"{s} {at}", *(f"{q[k][s]:.3f}" for k, _ in st.TERMINAL_KEYS)]
             for s in ("median", "p95", "max")]
Table(["terminal error", *ERRORS], rows)

# %% tags=["nbval-check-output"]
Table(["path quantity", "worst margin, %", "run"],
      [[q, f"{100 * m['worst']:+.2f}", m["worst_index"]]
       for q, m in st.path_margins(online).items()])

# %% [markdown]
# The re-solve times ({numref}`fig-campaign-solve-times`) are wall times on a
# heavily shared 2-core machine (load 8–17 while the campaign flew). They are
# upper bounds on what the solver needs and are not checked.
# {numref}`fig-campaign-terminal-errors` shows the terminal errors at the $h_f$
# crossing.

# %%
s = st.solve_times(online)
show("solve_times", fcamp.solve_time_figure(online))
show("terminal_errors", fcamp.terminal_error_figure(online))
Table(["per-run median re-solve: median over runs, s", "worst single re-solve, s",
       "run"],
      [[f"{np.nanmedian(s['median']):.3f}", f"{s['worst']:.2f}", s["worst_index"]]])

# %% [markdown]
# ```{glue:figure} solve_times
# :name: fig-campaign-solve-times
#
# **Re-solve wall times of the on-line campaign.** Histograms (log scale, s)
# of each run's median and longest re-solve of the GPM, as measured on a
# loaded 2-core machine. The loop charges a fixed 1 s per update whatever
# the wall time; the paper instead uses each measured time as the next
# update interval (Remark 1).
# ```
#
# ```{glue:figure} terminal_errors
# :name: fig-campaign-terminal-errors
#
# **Terminal errors at the downward crossing of $h_f$ of the on-line runs
# that met (35).** Histograms of $|h - h_f|$ (ft), $|V - V_f|$ (ft/s) and
# $|\gamma - \gamma_f|$ (deg), with the bounds of (35) dashed. The paper
# reports the terminal errors of its two flights only (Table 1).
# ```

# %% [markdown]
# ## 4. What the on-line feedback buys
#
# The baseline (`--baseline`, `Case.guidance = "offline"`) flies the same
# draws, since the same seed and index give the same draws. It never
# re-solves. The attitude loop tracks the off-line Step-1 plan's $\alpha^*,
# \sigma^*, \dot\alpha^*, \dot\sigma^*$, interpolated in time, with the same
# SOSM controller and allocator. Past the plan's final time it holds the
# plan's final attitude with zero rates. The stop test (35) applies exactly
# as in the on-line runs: the first sample inside (35) stops the run; so do
# falling below $h_f - 31$ ft, a path excess above 2 %, or the 1500 s limit.

# %% tags=["nbval-check-output"]
p = st.paired_outcomes(online, offline)
display(Table(["runs flown both ways", "both meet (35)", "only on-line",
               "only baseline", "neither"],
              [[p[k] for k in ("n", "both", "only_a", "only_b", "neither")]]))
missed = [r for r in offline if r["stop_reason"] == "taem_missed"]
e = st.terminal_errors(missed, where="at_h_f_crossing", successes_only=False)
q = {k: st.quantiles(e[k]) for k in ("V_ftps", "gamma_deg")}
Table(["baseline stop reason", "runs",
       *(f"|d{k.split('_')[0]}| {s} at h_f, {unit}"
         for k, unit in st.TERMINAL_KEYS[1:] for s in ("median", "p95", "max"))],
      [[reason, n, *((f"{q[k][s]:.2f}" for k in q for s in ("median", "p95", "max"))
                     if reason == "taem_missed" else ["-"] * 6)]
       for reason, n in st.stop_reasons(offline).items()])

# %% [markdown]
# {numref}`fig-campaign-outcomes` counts the stop reasons of both campaigns.

# %%
show("outcomes", fcamp.outcome_figure({"on-line": online, "baseline": offline}))

# %% [markdown]
# ```{glue:figure} outcomes
# :name: fig-campaign-outcomes
#
# **How each run ended, with and without the on-line feedback.** The number
# of runs per stop reason for the on-line scheme and for the baseline that
# only tracks the off-line Step-1 plan, over the same draws. The paper has
# no such comparison.
# ```

# %% [markdown]
# ## 5. Case 3: one surface stuck at t = 100 s
#
# Case 1 is flown on-line on the nominal truth (the paper's +30 % inertia
# error and its disturbance, no other dispersion). At $t_\text{fail}$ = 100 s
# (*surrogate*) each of the eight surfaces in turn sticks at the deflection
# it had then. The truth holds it there, and the allocator is told: its
# problem (34) treats the surface as stuck and reallocates over the other
# seven. Run 0 is the reference without a failure.
#
# For each run the table gives: the stop reason; the drift of the stuck
# surface after $t_\text{fail}$ (zero means it is held); the fraction of samples
# after $t_\text{fail}$ with a free surface at its ±40° limit; the fraction with an
# undelivered moment ($|M - M_\text{cmd}|$ above 1 % of the demand); and the
# worst per-axis authority ratio. That ratio is $|M_\text{cmd} - M_0 - b_j
# \delta_j| / \sum_k |b_k|\,\delta_\text{max}$ over the free surfaces;
# above 1, that axis alone is unattainable.
#
# **Result.** Every surface failure is absorbed. With this *surrogate*
# moment model the surfaces work very little: at 100 s they sit within
# {glue:text}`c3_held_max:.2f`° of neutral, and the demanded moment needs at
# most {glue:text}`c3_authority_max:.1f` % of the seven remaining surfaces'
# authority on any axis. No free surface saturates, and the allocator
# delivers the demanded moment to rounding. The terminal errors equal the
# no-failure reference to {glue:text}`c3_dev_V:.0e` ft/s. A surface stuck
# near neutral is therefore no test of this vehicle. A hard-over failure,
# stuck at ±40°, is: Section 6.

# %% tags=["nbval-check-output"]
rows = []
for r in case3:
    ratio = max(
        (r.get(f"analysis.max_authority_ratio.{a}") or 0.0)
        for a in ("roll", "pitch", "yaw")
    )
    drift = r.get("analysis.held_drift_deg")
    rows.append([r["case"].split("/")[-1], r["stop_reason"], r["meets_taem_tolerance"],
                 f"{r.get('failure.held_deg') or 0.0:+.3f}",
                 f"{drift if drift is not None else 0.0:.1e}",
                 f"{100 * r['analysis.saturated_fraction']:.1f}",
                 f"{100 * r['analysis.shortfall_fraction']:.1f}",
                 f"{ratio:.3f} ({r['analysis.authority_axis']})"])
display(Table(["run", "stop reason", "(35)", "held at, deg", "drift, deg",
               "saturated, %", "short, %", "authority (axis)"], rows))
# the numbers the text above quotes
glue("c3_held_max", max(abs(r["failure.held_deg"]) for r in case3[1:]), display=False)
glue(
    "c3_authority_max",
    100
    * max(
        (r.get(f"analysis.max_authority_ratio.{a}") or 0.0)
        for r in case3[1:]
        for a in ("roll", "pitch", "yaw")
    ),
    display=False,
)
glue(
    "c3_dev_V",
    max(
        abs(
            r["terminal_error.at_stop.V_ftps"]
            - case3[0]["terminal_error.at_stop.V_ftps"]
        )
        for r in case3[1:]
    ),
    display=False,
)

# %% [markdown]
# ## 6. Case 3 hard-over: one surface driven to ±40° at t = 100 s
#
# The same flight as Section 5, but at $t_\text{fail}$ = 100 s the failed surface runs
# to a deflection limit (31) and stays there: to +40° in runs 1–8
# (`failure_mode="hardover+"`), to −40° in runs 9–16 (`"hardover-"`); run
# 0 is the reference. The surface reaches the limit within one 5 ms
# sample (*surrogate*: the paper gives no actuator rate or bandwidth, so a
# real hard-over would be slower and milder). As before, the truth holds
# the surface there and the allocator of (34) knows it, so the other seven
# must cancel the held surface's moment and still deliver the demand.
#
# Besides the columns of Section 5, the table gives two margins computed on
# the attainable set of the other seven, all three axes at once, so the
# cross-axis coupling of $B$ is included
# (`rlv_igc.allocation.attainable_moment`, a linear program). The first,
# **cancel**, is $t_\max$ of $-t\,b_j\delta_j$, the most the other
# seven can push against the held moment, as a multiple of it. Below 1,
# they cannot cancel it, and the vehicle is lost whatever the controller
# asks. The second, **reach**, is $t_\max$ of $t\,(M_\text{cmd} - M_0)$
# with the surface held. It is how far the demanded surface moment could
# grow before leaving the attainable set. The table shows its minimum over
# the flight after $t_\text{fail}$ (every 1 s); below 1, the demand is out of reach.
# **held** is the held surface's moment $|b_j\delta_j|$ per axis (roll,
# pitch, yaw), as a fraction of the other seven's summed capacity
# $\sum_k |b_k|\,\delta_\max$ on that axis.

# %% tags=["nbval-check-output"]
axes3 = ("roll", "pitch", "yaw")
rows = []
for r in hardover:
    held = "/".join(
        f"{r.get(f'analysis.at_failure.held_moment_ratio.{a}') or 0.0:.2f}"
        for a in axes3
    )
    cancel, reach = r.get("analysis.min_cancel_reach"), r["analysis.min_coupled_reach"]
    rows.append([r["case"].split("/", 1)[-1], r["stop_reason"],
                 r["meets_taem_tolerance"],
                 f"{r.get('failure.held_deg') or 0.0:+.1f}", held,
                 "-" if cancel is None else f"{cancel:.3f}", f"{reach:.2f}",
                 f"{100 * r['analysis.saturated_fraction']:.1f}",
                 r["analysis.saturated_surfaces"] or "-",
                 f"{100 * r['analysis.shortfall_fraction']:.1f}"])
Table(["run", "stop reason", "(35)", "held at, deg", "held moment roll/pitch/yaw",
       "cancel", "reach", "saturated, %", "saturated surfaces", "short, %"], rows)

# %% tags=["nbval-check-output"]
ref = hardover[0]
failed = hardover[1:]
rows = [["meet (35)", ref["meets_taem_tolerance"],
         f"{sum(bool(r['meets_taem_tolerance']) for r in failed)} of {len(failed)}"]]
for k, unit in st.TERMINAL_KEYS:
    key = f"terminal_error.at_stop.{k}"
    dev = max(abs(r[key] - ref[key]) for r in failed)
    rows.append([f"terminal {k.split('_')[0]} error, {unit}", f"{ref[key]:.4f}",
                 f"within {dev:.0e} of it"])
for a in ("alpha", "beta", "sigma"):
    key = f"max_tracking_error_deg.{a}"
    lo, hi = min(r[key] for r in failed), max(r[key] for r in failed)
    rows.append([f"max |{a} - {a}*| after 20 s, deg", f"{ref[key]:.4f}",
                 f"{lo:.4f}-{hi:.4f}"])
rel = max(
    abs(
        ref[f"terminal_error.at_stop.{k}"] / case3[0][f"terminal_error.at_stop.{k}"] - 1
    )
    for k, _ in st.TERMINAL_KEYS
)
rows.append(["terminal errors against Section 5's run 0 (another commit), relative",
             f"agree to {rel:.0e}", "-"])
Table(["quantity", "reference (run 0)", f"{len(failed)} hard-overs"], rows)

# %% tags=["nbval-check-output"]
# the numbers the text below quotes, from the store
def surface(r):
    return r["case"].split("/")[1]


cancel = {}
for r in failed:
    cancel[surface(r)] = min(
        cancel.get(surface(r), np.inf), r["analysis.min_cancel_reach"]
    )
rudders = [r for r in failed if surface(r) in ("RR", "LR")]
ho = {
    "cancel_inner": cancel["REI"],
    "cancel_outer": cancel["REO"],
    "cancel_flap": cancel["RF"],
    "cancel_rudder": cancel["RR"],
    "rudder_extra": 100 * (cancel["RR"] - 1.0),
    "rudder_yaw": 100
    * max(r["analysis.at_failure.held_moment_ratio.yaw"] for r in rudders),
    "rudder_sat_lo": 100 * min(r["analysis.saturated_fraction"] for r in rudders),
    "rudder_sat_hi": 100 * max(r["analysis.saturated_fraction"] for r in rudders),
    "reach_min": min(r["analysis.min_coupled_reach"] for r in failed),
    "trim_lo": min(r["analysis.at_failure.trim_reach"] for r in failed),
    "trim_hi": max(r["analysis.at_failure.trim_reach"] for r in failed),
    "track_rel": 100
    * max(
        abs(r[f"max_tracking_error_deg.{a}"] / ref[f"max_tracking_error_deg.{a}"] - 1)
        for r in failed
        for a in ("alpha", "beta", "sigma")
    ),
}
for k, _ in st.TERMINAL_KEYS:
    ho[f"dev_{k}"] = max(
        abs(r[f"terminal_error.at_stop.{k}"] - ref[f"terminal_error.at_stop.{k}"])
        for r in failed
    )
for a in ("alpha", "beta", "sigma"):
    ho[f"track_{a}"] = ref[f"max_tracking_error_deg.{a}"]
counts = sorted({int(r["feedback_count"]) for r in hardover})
ho["updates"] = (
    f"the same {counts[0]} re-solves"
    if len(counts) == 1
    else f"{counts[0]}-{counts[-1]} re-solves"
)
for k, v in ho.items():
    glue(f"ho_{k}", v, display=False)
UNITS = {"cancel": "x the held moment", "rudder_extra": "%",
         "rudder_yaw": "% of the others' yaw capacity",
         "rudder_sat": "% of the samples",
         "reach": "x the demand", "trim": "x the demand", "track_rel": "%",
         "dev_h": "ft", "dev_V": "ft/s", "dev_gamma": "deg", "track": "deg"}
Table(["quoted number", "value", "unit"],
      [[k, v if isinstance(v, str) else f"{v:.4g}",
        next((u for p, u in UNITS.items() if k.startswith(p)), "-")]
       for k, v in ho.items()])

# %%
show("hardover", fcamp.hardover_figure(hardover))

# %% [markdown]
# ```{glue:figure} hardover
# :name: fig-campaign-hardover
#
# **The allocation margins of the hard-over runs, per failed surface and
# sign** (log scale; a dashed line at 1). Left: the cancel margin, how many
# times over the other seven surfaces can cancel the held surface's moment.
# Right: the smallest reach of the demand after the failure, how far the
# demanded moment could grow before leaving the attainable set of the other
# seven. Below 1 the vehicle would be lost. The failures and the surface
# model are ours (*surrogate*); the paper flies no failure.
# ```

# %% [markdown]
# **Result: the vehicle survives all 16 hard-overs** ({numref}`fig-campaign-hardover`).
# Every run meets (35).
# Its terminal errors equal the reference's to within
# {glue:text}`ho_dev_V_ftps:.0e` ft/s, {glue:text}`ho_dev_h_ft:.0e` ft and
# {glue:text}`ho_dev_gamma_deg:.0e`°. The largest tracking errors after
# 20 s stay within {glue:text}`ho_track_rel:.1f` % of the reference's
# ({glue:text}`ho_track_alpha:.3f`° in $\alpha$,
# {glue:text}`ho_track_beta:.3f`° in $\beta$,
# {glue:text}`ho_track_sigma:.3f`° in $\sigma$; about 2 % is also how much
# they move between two commits that differ by rounding only), so the
# failure transient is no larger than the errors the loop has anyway. No
# moment goes undelivered in any run. Why:
#
# * **The other seven can always cancel the held moment.** The cancel
#   margin is {glue:text}`ho_cancel_inner:.2f` for an inner elevon,
#   {glue:text}`ho_cancel_outer:.2f` for an outer elevon and
#   {glue:text}`ho_cancel_flap:.2f` for a body flap. It is the same for both
#   signs, since the limits are symmetric. It is also the same at every
#   flight condition: in the *surrogate* moment model $B$ is constant, and
#   $\Lambda = \bar q S \operatorname{diag}(b, c, b)$ only rescales the
#   three axes, which leaves the linear program unchanged. So these margins
#   hold for a hard-over at any time, not only at 100 s.
# * **The rudders are the critical case.** A rudder at ±40° produces
#   {glue:text}`ho_rudder_yaw:.0f` % of the other seven's summed yaw
#   capacity, and with the coupling the others can push back only
#   {glue:text}`ho_cancel_rudder:.3f` times its moment (15/14). The two
#   rudders share one column of the surrogate $B$, so the other rudder at
#   the opposite limit cancels the moment exactly; the elevons add the last
#   {glue:text}`ho_rudder_extra:.0f` %. (The allocator, minimising
#   $\|\delta\|$, spreads the work rather than sending the other rudder to
#   its limit.) The other rudder runs into its limit for
#   {glue:text}`ho_rudder_sat_lo:.1f`–{glue:text}`ho_rudder_sat_hi:.1f` % of
#   the samples after $t_\text{fail}$. The other surfaces carry the rest,
#   and the demand still stays at least {glue:text}`ho_reach_min:.2f` times
#   inside the attainable set. If the failed rudder alone were
#   {glue:text}`ho_rudder_extra:.0f` % more effective than in the
#   surrogate, the others could no longer cancel its moment, and its
#   hard-over would be lost at once. The margin is a property of this
#   surrogate $B$, not of the X-33, whose surface data the paper does not
#   give.
# * **Trim needs almost nothing.** The base moment $M_0$ nearly trims the
#   vehicle by itself (Section 5: the surfaces sit within
#   {glue:text}`c3_held_max:.2f`° of neutral at 100 s). So once the held
#   moment is cancelled, the demand is small: its reach is
#   {glue:text}`ho_trim_lo:.0f`–{glue:text}`ho_trim_hi:.0f` at the failure
#   instant and at least {glue:text}`ho_reach_min:.2f` over the rest of the
#   flight. The guidance never notices. Each run makes
#   {glue:text}`ho_updates` and reaches $h_f$ at the same time.
#
# What this does not test: a real actuator (rate limit, lag, the hinge
# moment that drives a surface hard-over), a failure at another time (the
# cancel margins would be the same, the demand would not), and a hard-over
# combined with the dispersions of Section 1. The `"zero"`
# failure mode (back to 0 rad and held) exists in `Case` but is not flown
# in either table. Section 7 flies the stuck and hard-over failures on a
# vehicle with actuators and Mach- and $\alpha$-dependent moment tables.

# %% [markdown]
# ## 7. Case 3 on the realistic vehicle: actuators, moment tables, jets
#
# Sections 5 and 6 fly the paper's vehicle with the *surrogate* constant
# effectiveness matrix and ideal surfaces, where no surface leaves ±2° of
# neutral (issue 19). Here the same failures are flown on
# `rlv_igc.vehicle.realistic_vehicle()` (beyond the paper, chapter
# *Winged-cone moments*): the winged cone's control-moment tables in Mach
# and $\alpha$ (NASA TM-102610), second-order hydraulic actuators with
# rate limits of 20 deg/s (elevons, rudders) and 5 deg/s (body flaps),
# and the Shuttle Orbiter's aft reaction-control jets, with the pitch jets
# kept on to Mach 1 (`"pitch_kept"`, the schedule with which Cases 1 and 2
# meet (35) on this vehicle). The flight is Sect. 4's Case 1 with the
# options of its named flight (+30 % inertia error, no path protection,
# no density allowance). The store `case3-realistic` fails the surface at
# 100 s and flies the `"all"` table: run 0 is the reference, runs 1–8
# stick a surface, runs 9–16 drive it hard-over to +40°, runs 17–24 to
# −40°. Two more stores fail it at {glue:text}`rq_tpeak:.1f` s, where the
# reference flight's dynamic pressure peaks ({glue:text}`rq_qpeak:.0f`
# psf; `rlv_igc.campaign.PEAK_QBAR_TIME`): `case3-realistic-peakq` the
# hard-overs, `case3-realistic-peakq-stuck` the stuck surfaces.
#
# **The failure through an actuator.** The failed actuator is commanded to
# the held angle from the failure on. A hard-over therefore runs away to
# ±40° at the actuator's rate limit rather than within one sample, and a
# stuck surface is a servo's fail-hold: commanded to hold the position it
# had. The allocator of (34) is told the held angle at the failure
# instant, also while the surface is still running there. The evidence
# columns below come from `rlv_igc.campaign.failure_analysis`: the time the
# failed surface took to arrive (**runaway**), the longest time a *free*
# surface spent at its rate limit after the failure, the longest time a
# jet axis fired after it, the fraction of samples with a free surface at a
# position limit (**saturated**) or with the demanded moment undelivered by
# more than 1 % (**short**, and its worst axis), and the attainable-set
# margin of the demand at the failure instant with the jets included
# (**trim reach**: below 1 the demanded moment is out of reach of the other
# seven surfaces and the jets). The last column names the evidence for
# each miss (`rlv_igc.campaign.failure_verdict`).

# %% tags=["nbval-check-output"]
REAL = {"100 s": real, "peak q-bar": realq + [r for r in realqs
                                              if r.get("failure.surface") is not None]}


def run_label(r):
    """``surface mode`` of a Case-3 row (``reference`` for run 0)."""
    if r.get("failure.surface") is None:
        return "reference"
    return f"{r['case'].split('/')[1]} {r['failure.mode']}"


def real_outcomes(rows):
    """One row per run: the failure, (35), the stop and the terminal errors."""
    out = []
    for r in rows:
        tf = r.get("failure.time_s")
        out.append([r["index"], run_label(r), "-" if tf is None else f"{tf:.1f}",
                    r["meets_taem_tolerance"], r["stop_reason"],
                    "-" if tf is None else f"{r['flight_time_s'] - tf:.1f}",
                    *(f"{r[f'terminal_error.at_stop.{k}']:.3g}"
                      for k, _ in st.TERMINAL_KEYS)])
    return Table(["run", "failure", "t_fail, s", "(35)", "stop reason",
                  "flown after, s", *ERRORS], out)


def worst(values, skip=None):
    """The largest of a stored per-surface or per-axis list (``skip``: an index
    left out)."""
    if values is None:
        return float("nan")
    kept = [float(v) for i, v in enumerate(values) if i != skip]
    return max(kept, default=float("nan"))


def real_evidence(rows):
    """One row per failed run: the evidence of failure_analysis and the verdict."""
    out = []
    for r in rows:
        j = r.get("failure.surface")
        if j is None:                   # the reference
            continue
        run = r.get("analysis.runaway_s")
        reach = r.get("analysis.at_failure.trim_reach_jets")
        out.append([r["index"], run_label(r), "never" if run is None else f"{run:.2f}",
                    f"{worst(r.get('analysis.time_rate_limited_after_s'), j):.1f}",
                    f"{worst(r.get('analysis.jets_used_after_s')):.1f}",
                    f"{100 * r['analysis.saturated_fraction']:.0f}",
                    f"{100 * r['analysis.shortfall_fraction']:.0f}"
                    + (f" ({r['analysis.shortfall_axis']})"
                       if r["analysis.shortfall_axis"] else ""),
                    "-" if reach is None else f"{reach:.2f}",
                    failure_verdict(r)])
    return Table(["run", "failure", "runaway, s", "free rate-limited, s",
                  "jets after, s", "saturated, %", "short, %", "trim reach", "verdict"],
                 out)


ref_q = real[0]["path_max.dynamic_pressure"]
glue("rq_tpeak", PEAK_QBAR_TIME, display=False)
glue("rq_qpeak", ref_q, display=False)


def by_mode(rows, mode):
    """The stored runs of one failure mode."""
    return [r for r in rows if r.get("failure.mode") == mode]


# the numbers the text below quotes, from the stores
rq = {"stored": len(real), "stored_peak": len(realq)}
for tag, rows in (("", real), ("peak_", realq)):
    for mode, key in (("stuck", "stuck"), ("hardover+", "plus"),
                      ("hardover-", "minus")):
        runs = by_mode(rows, mode)
        rq[f"{tag}{key}_n"] = len(runs)
        rq[f"{tag}{key}_met"] = sum(bool(r["meets_taem_tolerance"]) for r in runs)
stuck = by_mode(real, "stuck")
rq["stuck_held_max"] = max(abs(r["failure.held_deg"]) for r in stuck)
rq["stuck_drift_max"] = max(r["analysis.held_drift_deg"] or 0.0 for r in stuck)
rq["sat_max"] = 100 * max(r["analysis.saturated_fraction"] for r in real[1:])
rq["jets_after_max"] = max(worst(r["analysis.jets_used_after_s"]) for r in real[1:])
rq["ref_V"] = real[0]["terminal_error.at_stop.V_ftps"]
rq["ref_h"] = real[0]["terminal_error.at_stop.h_ft"]
rq["stuck_sat_max"] = 100 * max(r["analysis.saturated_fraction"] for r in stuck)
rq["stuck_limited_min"] = min(worst(r["analysis.time_rate_limited_after_s"],
                                    r["failure.surface"]) for r in stuck)
# the elevons' and flaps' trim angles (surfaces 0-5)
trim = [abs(r["failure.held_deg"]) for r in stuck if r["failure.surface"] < 6]
rq["gap_minus"], rq["gap_plus"] = 40.0 - max(trim), 40.0 + min(trim)


def group_runs(rows, mode, group):
    """The stored runs of one failure mode on one surface group."""
    return [r for r in by_mode(rows, mode) if r["failure.surface"] in GROUPS[group]]


GROUPS = {"elevons": (0, 1, 2, 3), "body flaps": (4, 5), "rudders": (6, 7)}
for group, key in (("elevons", "elev"), ("body flaps", "flap"), ("rudders", "rud")):
    held = [abs(r["failure.held_deg"]) for r in group_runs(real, "stuck", group)]
    rq[f"{key}_stuck_lo"], rq[f"{key}_stuck_hi"] = min(held), max(held)
    for mode, sign in (("hardover+", "plus"), ("hardover-", "minus")):
        runs = group_runs(real, mode, group)

        def col(name):
            """A stored column over these runs (None as 0)."""
            return [r[name] or 0.0 for r in runs]

        k = f"{key}_{sign}"
        rq[f"{k}_met"] = sum(bool(r["meets_taem_tolerance"]) for r in runs)
        rq[f"{k}_flown"] = max(r["flight_time_s"] - r["failure.time_s"] for r in runs)
        rq[f"{k}_runaway"] = max(col("analysis.runaway_s"))
        rq[f"{k}_trim"] = min(col("analysis.at_failure.trim_reach_jets"))
        rq[f"{k}_reach"] = max(col("analysis.min_coupled_reach_jets"))
        rq[f"{k}_short"] = 100 * min(col("analysis.shortfall_fraction"))
        rq[f"{k}_sat"] = 100 * max(col("analysis.saturated_fraction"))
        rq[f"{k}_n"] = max(col("path_max.load_factor"))
        rq[f"{k}_ratio"] = max(max(col(f"analysis.max_authority_ratio.{a}"))
                               for a in ("roll", "pitch", "yaw"))
        rq[f"{k}_limited"] = min(worst(r["analysis.time_rate_limited_after_s"],
                                       r["failure.surface"]) for r in runs)
rq["n_limit"] = real[0]["path_limits.load_factor"]
for k, v in rq.items():
    glue(f"rq_{k}", v, display=False)
real_outcomes(real)

# %% tags=["nbval-check-output"]
real_evidence(real)

# %% tags=["nbval-check-output"]
def grouped(rows):
    """One row per surface group and failure mode: runs meeting (35), the time
    flown after the failure, the runaway and the attainable-set margins (jets
    included)."""
    out = []
    for mode in ("stuck", "hardover+", "hardover-"):
        for group, members in GROUPS.items():
            runs = [r for r in by_mode(rows, mode) if r["failure.surface"] in members]
            if not runs:
                continue
            flown = [r["flight_time_s"] - r["failure.time_s"] for r in runs]
            arrive = [r["analysis.runaway_s"] for r in runs
                      if r["analysis.runaway_s"] is not None]
            out.append([
                f"{runs[0]['failure.time_s']:.1f}", mode, group,
                f"{sum(bool(r['meets_taem_tolerance']) for r in runs)} of {len(runs)}",
                f"{min(flown):.1f}-{max(flown):.1f}",
                f"{min(arrive):.2f}-{max(arrive):.2f}" if arrive else "never",
                f"{min(r['analysis.at_failure.trim_reach_jets'] for r in runs):.2f}",
                f"{min(r['analysis.min_coupled_reach_jets'] for r in runs):.3f}",
                f"{min(r['analysis.min_cancel_reach_jets'] for r in runs):.2f}"])
    return Table(["t_fail, s", "mode", "surfaces", "meet (35)", "flown after, s",
                  "runaway, s", "trim reach at t_fail", "min reach after",
                  "min cancel"], out)


grouped(real)

# %% [markdown]
# The same tables for the failure at peak dynamic pressure
# ({glue:text}`rq_tpeak:.1f` s, `case3-realistic-peakq`). This store flies
# the hard-over table (run 0 the reference, runs 1–8 to +40°, runs 9–16
# to −40°); the stuck runs at peak dynamic pressure, a store of their own,
# follow below it.

# %% tags=["nbval-check-output"]
pk = {}
for group, key in (("elevons", "elev"), ("body flaps", "flap"), ("rudders", "rud")):
    for mode, sign in (("hardover+", "plus"), ("hardover-", "minus")):
        runs = group_runs(realq, mode, group)
        pk[f"{key}_{sign}_met"] = sum(bool(r["meets_taem_tolerance"]) for r in runs)
        pk[f"{key}_{sign}_runs"] = len(runs)
        pk[f"{key}_{sign}_runaway"] = max(r["analysis.runaway_s"] or 0.0 for r in runs)
        pk[f"{key}_{sign}_flown_lo"] = min(r["flight_time_s"] - r["failure.time_s"]
                                           for r in runs)
        pk[f"{key}_{sign}_flown_hi"] = max(r["flight_time_s"] - r["failure.time_s"]
                                           for r in runs)
        pk[f"{key}_{sign}_reach"] = max(r["analysis.min_coupled_reach_jets"] or 0.0
                                        for r in runs)
# the rudders' margins at the failure instant, at 100 s and at peak q-bar
for tag, rows in (("", real), ("pk_", realq)):
    rud = [r for mode in ("hardover+", "hardover-")
           for r in group_runs(rows, mode, "rudders")]
    pk[f"{tag}rud_cancel"] = min(r["analysis.at_failure.cancel_reach"] for r in rud)
    pk[f"{tag}rud_cancel_jets"] = min(r["analysis.at_failure.cancel_reach_jets"]
                                      for r in rud)
    pk[f"{tag}rud_yaw"] = 100 * max(r["analysis.at_failure.held_moment_ratio.yaw"]
                                    for r in rud)
    pk[f"{tag}rud_short"] = 100 * min(r["analysis.shortfall_fraction"] for r in rud)
pk["plus_met"] = sum(bool(r["meets_taem_tolerance"]) for r in realq
                     if r.get("failure.surface") is not None)
pk["hardovers"] = sum(r.get("failure.surface") is not None for r in realq)
pk["plus_met_100"] = rq["plus_met"] + rq["minus_met"]
for k, v in pk.items():
    glue(f"pk_{k}", v, display=False)
real_outcomes(realq)

# %% tags=["nbval-check-output"]
real_evidence(realq)

# %% tags=["nbval-check-output"]
grouped(realq)

# %% [markdown]
# The stuck table at peak dynamic pressure (`case3-realistic-peakq-stuck`:
# run 0 the same reference, runs 1–8 one surface stuck at
# {glue:text}`rq_tpeak:.1f` s):

# %% tags=["nbval-check-output"]
stuck_pk = by_mode(realqs, "stuck")
glue("pks_met", sum(bool(r["meets_taem_tolerance"]) for r in stuck_pk), display=False)
glue("pks_n", len(stuck_pk), display=False)
glue("pks_held_max", max(abs(r["failure.held_deg"]) for r in stuck_pk), display=False)
glue("pks_sat_max", 100 * max(r["analysis.saturated_fraction"] for r in stuck_pk),
     display=False)
real_outcomes(realqs)

# %% tags=["nbval-check-output"]
real_evidence(realqs)

# %%
show("real_failures", fcamp.failure_outcome_figure(REAL))

# %% [markdown]
# ```{glue:figure} real_failures
# :name: fig-campaign-realistic-failures
#
# **Case 3 on the realistic vehicle, every run.** One cell per failed
# surface (columns) and failure mode (rows: stuck, hard-over to +40°, to
# −40°), for the failure at 100 s and at the reference flight's peak
# dynamic pressure. Green: the run meets (35); red: it does not, with the
# seconds it flew after the failure. Winged-cone moment tables, hydraulic
# actuators and the Orbiter's aft jets (pitch jets kept to Mach 1); the
# failures are ours (*surrogate*), the paper flies none.
# ```

# %% [markdown]
# **Result at 100 s.** {numref}`fig-campaign-realistic-failures` and the
# tables above give every run. The reference meets (35)
# ({glue:text}`rq_ref_h:.1f` ft and {glue:text}`rq_ref_V:.2f` ft/s at the
# stop). On this vehicle the failures are a real test: the elevons and
# body flaps carry the pitch trim and sit at
# {glue:text}`rq_elev_stuck_lo:.1f`–{glue:text}`rq_elev_stuck_hi:.1f`°
# (elevons) and {glue:text}`rq_flap_stuck_hi:.1f`° (flaps) at the failure,
# against {glue:text}`c3_held_max:.2f`° at most on the surrogate vehicle
# (Section 5).
#
# * **Stuck: {glue:text}`rq_stuck_met` of {glue:text}`rq_stuck_n` meet
#   (35).** The fail-hold servo settles within
#   {glue:text}`rq_stuck_drift_max:.3f`° of the held angle. With an
#   elevon stuck at trim, free surfaces sit at a position limit in up to
#   {glue:text}`rq_stuck_sat_max:.0f` % of the samples after the failure,
#   and the pitch and yaw jets (kept on to Mach 1) fire for up to
#   {glue:text}`rq_jets_after_max:.0f` s of it. The allocator still
#   delivers the demand, and the terminal errors stay those of the
#   reference. A free surface also spends at least
#   {glue:text}`rq_stuck_limited_min:.0f` s at its rate limit in each of
#   these runs: rate limiting alone does not decide a run, which is why the
#   verdicts below list it beside the attainable-set and shortfall evidence.
# * **Hard-over to −40°: {glue:text}`rq_minus_met` of
#   {glue:text}`rq_minus_n` meet (35).** −40° lies in the trim direction,
#   about 21° past the elevons' and flaps' trim. The surface runs there in
#   {glue:text}`rq_elev_minus_runaway:.1f` s (elevons at 20 deg/s),
#   {glue:text}`rq_flap_minus_runaway:.1f` s (flaps at 5 deg/s) and
#   {glue:text}`rq_rud_minus_runaway:.1f` s (rudders). The demand stays
#   inside the attainable set of the other seven and the jets: at least
#   {glue:text}`rq_elev_minus_trim:.2f` times at the failure instant.
# * **Hard-over to +40°: {glue:text}`rq_plus_met` of
#   {glue:text}`rq_plus_n` meet (35); the rudders survive, the elevons and
#   flaps do not.** +40° lies at least {glue:text}`rq_gap_plus:.0f`°
#   against the trim.
#   - *Elevons: lost within {glue:text}`rq_elev_plus_flown:.1f` s.* At the
#     failure instant the demand is still attainable (reach at least
#     {glue:text}`rq_elev_plus_trim:.2f` with the jets), so the attainable
#     set alone does not predict the loss. The surface then runs away for
#     {glue:text}`rq_elev_plus_runaway:.1f` s. The allocator already counts
#     it at +40° while it is still moving, and every free surface spends at
#     least {glue:text}`rq_elev_plus_limited:.1f` s at its rate limit (all
#     the rest of the flight). The demanded moment then leaves the
#     attainable set (reach at most {glue:text}`rq_elev_plus_reach:.2f`,
#     jets included), and the per-axis demand reaches
#     {glue:text}`rq_elev_plus_ratio:.1f` times the yaw capacity. Yaw goes
#     undelivered in at least {glue:text}`rq_elev_plus_short:.0f` % of the
#     samples. The vehicle departs, and the load factor passes 1.02 times
#     its limit ({glue:text}`rq_elev_plus_n:.3f` g): a path violation.
#   - *Body flaps: they fly on for {glue:text}`rq_flap_plus_flown:.0f` s.*
#     The flap takes {glue:text}`rq_flap_plus_runaway:.1f` s to reach +40°.
#     The other surfaces hold the attitude, but they sit at a position
#     limit in {glue:text}`rq_flap_plus_sat:.0f` % of the samples, and later
#     in the flight the pitch demand leaves the attainable set (reach down
#     to {glue:text}`rq_flap_plus_reach:.3f`). The attitude profile the
#     guidance needs can no longer be flown. The re-solves end infeasible
#     (`solver_failures`) before $h_f$. This is reported as a miss, never
#     as a success.
#
# **Result at peak dynamic pressure** ({glue:text}`rq_tpeak:.1f` s):
# {glue:text}`pk_plus_met` of {glue:text}`pk_hardovers` hard-overs meet
# (35), against {glue:text}`pk_plus_met_100` of {glue:text}`pk_hardovers`
# at 100 s. The elevons and flaps behave as at 100 s: +40° is lost
# ({glue:text}`pk_elev_plus_met` of {glue:text}`pk_elev_plus_runs`
# elevons, {glue:text}`pk_flap_plus_met` of {glue:text}`pk_flap_plus_runs`
# flaps), −40° is not ({glue:text}`pk_elev_minus_met` of
# {glue:text}`pk_elev_minus_runs` and {glue:text}`pk_flap_minus_met` of
# {glue:text}`pk_flap_minus_runs`). Two elevon hard-overs fly on for
# {glue:text}`pk_elev_plus_flown_hi:.0f` s before the path violation,
# the other two are lost within {glue:text}`pk_elev_plus_flown_lo:.0f` s.
# The **rudders**, which survived both hard-overs at 100 s, are now lost
# both ways ({glue:text}`pk_rud_plus_met` and
# {glue:text}`pk_rud_minus_met` of {glue:text}`pk_rud_plus_runs` each,
# within {glue:text}`pk_rud_plus_flown_hi:.0f` s). The margin explains
# it. A rudder at ±40° holds {glue:text}`pk_rud_yaw:.0f` % of the other
# seven surfaces' summed yaw capacity at 100 s and
# {glue:text}`pk_pk_rud_yaw:.0f` % at peak dynamic pressure. The other
# seven alone can push back exactly {glue:text}`pk_rud_cancel:.2f` times
# the held moment (the other rudder at its opposite limit) and no more.
# With the jets, the margin shrinks from {glue:text}`pk_rud_cancel_jets:.2f`
# at 100 s to {glue:text}`pk_pk_rud_cancel_jets:.2f` at peak dynamic
# pressure: the jets' torque is fixed, while the surfaces' moments grow
# with $\bar q$. During the {glue:text}`pk_rud_plus_runaway:.1f` s
# runaway the yaw demand then goes
# undelivered in at least {glue:text}`pk_pk_rud_short:.0f` % of the
# samples, and the vehicle departs. **Stuck at peak dynamic pressure:**
# {glue:text}`pks_met` of {glue:text}`pks_n` meet (35), with the surfaces
# held at up to {glue:text}`pks_held_max:.1f`° and free surfaces at a
# position limit in up to {glue:text}`pks_sat_max:.0f` % of the samples.
#
# The fix is not in the allocator: with the failed surface at +40° the
# other seven and the jets cannot produce the moment. A real vehicle would
# need a hard-over that does not run away (an actuator that fails to its
# centre or holds, as the stuck runs show survivable), more pitch-axis jet
# authority, or a guidance that re-plans for the trim it has left.
# %% [markdown]
# ## 8. Scale
#
# We measured the cost per run as the worker processes' CPU time divided by
# the runs each flew. The machine had 2 cores shared by about seven
# sessions, at load 2–17 while the campaigns flew. The 200 **on-line**
# runs cost **13.8 core-seconds each on average**: the two workers flew 100
# runs each, in 1384 and 1367 CPU-seconds. The average is low because 43 %
# of the runs stop at a path violation near 110 s. A run flown all the way
# to $h_f$ costs 20–27 core-seconds, 80 % of it in the ~700 re-solves (a
# Case-3 flight: 27). A **baseline** run costs about **1.7 core-seconds**
# (133 CPU-seconds for the first 77 runs): no re-solve, only the 5 ms loop
# and the compile of the run's own truth model. The scheduler process of
# the embedded cluster added 166 CPU-seconds over the 200 on-line runs.
# Each Dask task flies one run and writes one row, and the workers share
# nothing, so the cost is linear in the number of runs. 10,000 on-line runs
# of this mix take about 40 core-hours (70 if every run flew to $h_f$),
# 40–65 minutes on 64 workers (`--scheduler tcp://HOST:8786`, workers
# started with `--nthreads 1`). 10,000 baseline runs take under 5
# core-hours. Last session measured 1 against 2 local workers: 8 runs took
# 170 s against 130 s, a 1.31× speed-up on 2 shared cores. The per-run wall
# times in the store (`task_time_s`) measure the load of the shared
# machine, not the method. The 200 on-line runs took 80 minutes of wall
# time here. The two 50-run stores of Section 1 were flown on one worker
# pinned to one core (load 1.2–2.3): `case1-paper`, where every run flies
# to (35), cost 12 core-seconds per run (11 min 20 s of wall time), and
# `case1-margin6` 15 (13 min 9 s), each including the one-off numba compile
# of a fresh checkout.
#
# **Measured again after issue 20** (`benchmarks/bench_campaign.py`: runs
# 0–3 of `case1-online` flown again, the checkout before issue 20 and
# today's interleaved run by run, on the idle 2-core AMD EPYC, 2026-12-24).
# An on-line run of these draws costs 11.8 core-seconds against 23.1 before
# (medians of 4; the same stops at the same times, the same re-solve
# counts), a baseline run 1.3 against 1.8. The gains: one compiled truth
# model per vehicle instead of one per run, the warm re-solves by an
# active-set Newton method with compiled derivatives (5.2 ms median against
# IPOPT's 22.0 ms), and the flight software between re-solves in compiled
# code. The default robust scheme of the robust-guidance chapter costs 10.8
# core-seconds per on-line run (all four of its runs 0–3 fly to $h_f$) and
# 3.4 per baseline run. So 10,000 on-line runs of the robust scheme take
# about 30 core-hours: some 56 minutes on 32 single-threaded workers, 28 on
# 64. The table and the profile of what is left are in
# `benchmarks/RESULTS_resolve_methods.md`.

# %%
tt = st.column(online, "task_time_s")
Table(["on-line per-run wall time on the loaded machine: median, s", "max, s"],
      [[f"{np.nanmedian(tt):.0f}", f"{np.nanmax(tt):.0f}"]])
