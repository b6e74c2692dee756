# %% [markdown]
# # Robust guidance under dispersions: the campaigns
#
# *Beyond the paper* (issue 18). The on-line guidance of Sect. 3.1 re-plans
# every second from the measured state, but the paper re-plans with the
# nominal vehicle and atmosphere. The campaign chapter showed what that
# costs: on the 200 fully dispersed draws of `case1-online`, only 8 flights
# met the stop test (35). This chapter flies **the same 200 draws** with the
# package's default scheme, which adds four parts to the paper's guidance:
#
# 1. **on-board estimates** of the lift and drag multipliers $K_L, K_D$
#    from the accelerometers, passed to every re-plan as NLP parameters
#    (`rlv_igc.navigation`, {doc}`../book/robust_guidance`);
# 2. a **density allowance**: the dynamic pressure and the heat rate depend
#    on the density alone, which the sensed $K_L, K_D$ do not separate from
#    the coefficients, so the re-plans plan them against the highest density
#    the sensing allows (`Case.density_uncertainty`, errata G5);
# 3. the **sensed-load limiter** between re-solves
#    (`rlv_igc.guidance.protection`);
# 4. **terminal feedback** down to the $h_f$ crossing instead of the
#    open-loop last 5 s (`rlv_igc.guidance.terminal`).
#
# Four ablation stores fly the first 50 draws with one part switched off:
# the estimates, the density allowance, the limiter or the terminal
# feedback; one flies the first 50 with the navigation error on.
# Every Case 1 store with full dispersions pairs run by run with
# `case1-online` (same seed, same indices, same draws; the truth is
# dispersed, the flight software is not); the paper's uncertainty classes
# and Case 2 are flown with the same seed.
# The chapter reads only the committed stores and flies two corner flights.

# %% tags=["remove-input"]
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display
from myst_nb import glue

from rlv_igc.campaign import corners
from rlv_igc.campaign import robust
from rlv_igc.campaign import statistics as st
from rlv_igc.figures import Table
from rlv_igc.figures import robust as frob

STORES = {name: st.load(st.committed_store(name)) for name in robust.ROBUST_CAMPAIGNS}
BASE, BASE_SETTINGS, _ = st.load(st.committed_store(robust.BASELINE_STORE))


def show(rows, index):
    """A list of dicts as a Markdown table, first column ``index``."""
    if not rows:
        return display(Markdown("*(none)*"))
    cols = [index] + [c for c in rows[0] if c != index]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(str(r[c]) for c in cols) + " |" for r in rows]
    display(Markdown("\n".join(lines)))


def pct(x):
    return f"{100 * x:.1f} %"


def interval(s):
    lo, hi = s["wilson"]
    return f"{100 * lo:.1f}–{100 * hi:.1f} %"


# %% [markdown]
# ## 1. The stores and how to fly them again
#
# Every store below was flown by the command shown, with the campaign seed
# 20261213 of `case1-online`; its `provenance.json` holds the package
# version, the git commit and the machine.

# %%
rows = []
for name, meta in robust.ROBUST_CAMPAIGNS.items():
    runs, settings, prov = STORES[name]
    rows.append({"store": name, "what it flies": meta["label"], "runs": len(runs),
                 "command": robust.command_line(name),
                 "commit": (prov or {}).get("git_commit", "?")[:10]})
show(rows, "store")

# %% [markdown]
# ## 2. How often (35) is met
#
# The success rate is the fraction of runs that reach a sample inside (35)
# before any other stop; its 95 % interval is Wilson's. A path maximum is a
# run's largest heat rate, dynamic pressure or load factor over its limit
# (the truth stops a run at 1.02); the issue asks that none exceeds 1.01.
# The worst re-solve is the longest single re-solve of all runs (wall time
# on a loaded 2-core machine: an upper bound); "over 1 s" counts re-solves
# longer than the 1 s update interval.

# %%
table = []
for name in ["case1-online-ref", *robust.ROBUST_CAMPAIGNS]:
    runs = BASE if name == "case1-online-ref" else STORES[name][0]
    label = ("before issue 18 (case1-online)" if name == "case1-online-ref"
             else robust.ROBUST_CAMPAIGNS[name]["label"])
    s = st.outcome_summary(runs)
    table.append({
        "store": label, "runs": s["n"], "inside (35)": f"{s['k']} ({pct(s['rate'])})",
        "Wilson 95 %": interval(s), "path stops": s["path_violations"],
        "missed at h_f": s["missed"], "solver stops": s["solver_failures"],
        "worst path max / limit": f"{max(s['worst_path_ratio'].values()):.3f}",
        "runs above 1.01": s["above_1pct"],
        "worst re-solve (s)": f"{s['worst_resolve_s']:.2f}",
        "over 1 s": s["over_interval"], "fallbacks": s["fallbacks"]})
show(table, "store")

# %% tags=["remove-cell"]
main = st.outcome_summary(STORES["case1-robust"][0])
case2 = st.outcome_summary(STORES["case2-robust"][0])
paper = st.outcome_summary(STORES["case1-paper-robust"][0])
glue("main_rate", pct(main["rate"]), display=False)
glue("main_k", f"{main['k']}/{main['n']}", display=False)
glue("main_ci", interval(main), display=False)
glue("case2_rate", pct(case2["rate"]), display=False)
glue("case2_k", f"{case2['k']}/{case2['n']}", display=False)
glue("paper_k", f"{paper['k']}/{paper['n']}", display=False)

# %% [markdown]
# The default scheme meets (35) in {glue:text}`main_k` of the fully
# dispersed draws ({glue:text}`main_rate`, Wilson 95 %:
# {glue:text}`main_ci`), against 8/200 before. Case 2, which retargets the
# TAEM interface in flight, meets it in {glue:text}`case2_k`
# ({glue:text}`case2_rate`), and the paper's own uncertainty classes in
# {glue:text}`paper_k`.
#
# ## 3. The same draws, paired
#
# Because the stores fly the same draws, each run of one scheme has a twin
# in the other. The table counts the pairs by outcome; the exact McNemar
# test asks whether the discordant pairs could split that unevenly by
# chance.

# %%
pairs = []
robust_rows = STORES["case1-robust"][0]
for name, part in robust.ABLATIONS.items():
    pairs.append((f"default vs {part} off", robust_rows, STORES[name][0]))
pairs.insert(0, ("default vs before issue 18", robust_rows, BASE))
pairs.append(("default vs default with navigation error", robust_rows,
              STORES["case1-robust-nav"][0]))
tab = []
for label, a, b in pairs:
    st.paired_stop_reasons(a, b)                  # raises unless the draws are the same
    p = st.paired_outcomes(a, b)
    tab.append({"pair": label, "pairs": p["n"], "both meet (35)": p["both"],
                "only the default": p["only_a"], "only the other": p["only_b"],
                "neither": p["neither"],
                "McNemar p": f"{st.mcnemar_exact(p['only_a'], p['only_b']):.2g}"})
show(tab, "pair")

# %% [markdown]
# ## 4. What each part buys
#
# The ablations fly the first 50 draws with one part off. The rows below
# give, for each, the outcome, the worst path maxima and the worst errors
# at the $h_f$ crossing of the runs inside (35); the paired table above
# says whether the difference is more than chance. A part whose removal
# costs nothing on these 50 draws may still matter on draws that are rarer
# than 1 in 50.

# %%
N_ABL = min(len(STORES[n][0]) for n in robust.ABLATIONS)
first50 = [r for r in robust_rows if r["index"] < N_ABL]
KEYS = ("k", "n", "path_violations", "missed")
s0 = st.outcome_summary(first50)
abl = [{"scheme": f"default (runs 0-{N_ABL - 1})", **{k: s0[k] for k in KEYS}}]
for name, part in robust.ABLATIONS.items():
    s = st.outcome_summary(STORES[name][0])
    abl.append({"scheme": f"without the {part}",
                **{k: s[k] for k in KEYS}})
for row, name in zip(abl, ["case1-robust", *robust.ABLATIONS]):
    runs = first50 if name == "case1-robust" else STORES[name][0]
    ratios = st.path_ratios(runs)
    for q in ratios:
        row[f"max {q} / limit"] = f"{np.nanmax(ratios[q]):.3f}"
    te = st.terminal_errors(runs, "at_h_f_crossing")       # the runs inside (35)
    row["worst V error at h_f (ft/s)"] = f"{np.nanmax(te['V_ftps']):.3f}"
    row["worst gamma error at h_f (deg)"] = f"{np.nanmax(te['gamma_deg']):.4f}"
names = {"k": "inside (35)", "n": "runs", "path_violations": "path stops",
         "missed": "missed at h_f"}
show([{names.get(k, k): v for k, v in row.items()} for row in abl], "scheme")

# %% [markdown]
# Each part buys something on these draws:
#
# * **the estimates**: without them the re-plans use the nominal model, and
#   most flights fail, missing the flight-path angle at $h_f$ or ending on
#   failed re-solves (the paper's scheme under dispersions, as in the
#   campaign chapter). No flight stops on a path limit, but with the
#   stale nominal model the limiter lets the load factor of
#   {glue:text}`no_est_above` runs past 1.01 × its limit (at most
#   {glue:text}`no_est_worst_n` ×);
# * **the density allowance**: without it ($u = 0$) the flights whose
#   smaller coefficient multiplier is drawn low stop on the heat rate. The
#   re-plan reads the density as $\min(K_L, K_D)$, which under-reads the
#   truth's by $1/\min(k_{C_L}, k_{C_D})$ (errata G5); the table below lists
#   the runs that stop, with that factor;
# * **the limiter**: without it, a few flights stop on the load factor
#   (1.02 × its limit): the plan rides the limit and the truth's density
#   waves and the stale plan between re-solves push it over;
# * **the terminal feedback**: without it every flight still meets (35)
#   on these draws, but its errors at the $h_f$ crossing grow several-fold.

# %% tags=["remove-cell"]
no_e = st.outcome_summary(STORES["case1-robust-no-estimator"][0])
glue("no_est_above", str(no_e["above_1pct"]), display=False)
glue("no_est_worst_n", f"{no_e['worst_path_ratio']['load_factor']:.3f}", display=False)
s_u = st.outcome_summary(STORES["case1-robust-density0"][0])
glue("no_u_stops", f"{s_u['path_violations']} of the first {s_u['n']}", display=False)

# %%
no_u = STORES["case1-robust-density0"][0]
under_min = dict(zip([r["index"] for r in no_u], st.density_masking(no_u)))
d0 = {r["index"]: r for r in no_u}
show([{"run": f["index"], "class": st.failure_class(f),
       "CL x": f"{d0[f['index']]['draw.CL_scale']:.3f}",
       "CD x": f"{d0[f['index']]['draw.CD_scale']:.3f}",
       "density bias": f"{d0[f['index']]['draw.density_bias']:+.3f}",
       "density under-read 1/min": f"{under_min[f['index']]:.3f}"}
      for f in st.classify_failures(no_u)], "run")

# %% [markdown]
# ### With the navigation error on
#
# The stores above fly with the navigated state equal to the truth. The
# store `case1-robust-nav` flies the first 50 draws again with the seeded
# navigation error of `rlv_igc.navigation.Navigator` (*surrogate* sizes of
# a GPS-aided navigation-grade INS: altitude 20 ft, speed 0.3 ft/s, flight
# path and heading 0.01°, attitude 0.02°, rates 1e-4 rad/s, 100 s
# correlation time), seen by all of the flight software, down to the 5 ms
# attitude controller and the allocator. The truth's stop test (35) and
# its path limits are judged on the truth state.

# %%
nav_rows = STORES["case1-robust-nav"][0]
nav = []
for label, runs in (("default, no navigation error", first50),
                    ("default, navigation error on", nav_rows)):
    s = st.outcome_summary(runs)
    te = st.terminal_errors(runs, "at_h_f_crossing")
    nav.append({"scheme": label, "inside (35)": f"{s['k']}/{s['n']}",
                "worst path max / limit": f"{max(s['worst_path_ratio'].values()):.3f}",
                "median V error at h_f (ft/s)": f"{np.nanmedian(te['V_ftps']):.3f}",
                "worst V error at h_f (ft/s)": f"{np.nanmax(te['V_ftps']):.3f}",
                "worst gamma error at h_f (deg)": f"{np.nanmax(te['gamma_deg']):.4f}"})
show(nav, "scheme")

# %% tags=["remove-cell"]
s_nav, s_def = st.outcome_summary(nav_rows), st.outcome_summary(first50)
te_nav = st.terminal_errors(nav_rows, "at_h_f_crossing")
te_def = st.terminal_errors(first50, "at_h_f_crossing")
missed = [r for r in nav_rows if not r["meets_taem_tolerance"]]
glue("nav_k", f"{s_nav['k']} of the {s_nav['n']}", display=False)
glue("nav_ci", interval(s_nav), display=False)
glue("nav_above", str(s_nav["above_1pct"]), display=False)
glue("nav_worst_n", f"{s_nav['worst_path_ratio']['load_factor']:.3f}", display=False)
growth = np.nanmedian(te_nav["V_ftps"]) / np.nanmedian(te_def["V_ftps"])
glue("nav_v_growth", f"{growth:.0f}", display=False)
glue("nav_missed", ", ".join(str(r["index"]) for r in missed) or "none", display=False)


def _span(key, fmt):
    v = [r[f"terminal_error.at_h_f_crossing.{key}"] for r in missed]
    return "–".join(format(x, fmt) for x in (min(v), max(v))) if v else "-"


glue("nav_missed_V", _span("V_ftps", ".1f"), display=False)
glue("nav_missed_gamma", _span("gamma_deg", ".2f"), display=False)
da = [r["terminal.max_delta_alpha_deg"] for r in missed]
glue("nav_missed_dalpha", f"{max(da):.1f}" if da else "-", display=False)

# %% [markdown]
# With the navigation error on, {glue:text}`nav_k` flights meet (35)
# (Wilson 95 %: {glue:text}`nav_ci`); none stops on a path limit,
# the load-factor maximum exceeds 1.01 × the limit in {glue:text}`nav_above`
# run(s) (at
# most {glue:text}`nav_worst_n` ×), and the median V error at the $h_f$
# crossing grows {glue:text}`nav_v_growth`-fold. The runs that miss
# ({glue:text}`nav_missed`) cross $h_f$ {glue:text}`nav_missed_V` ft/s and
# {glue:text}`nav_missed_gamma`° from the TAEM point, with terminal
# corrections of up to {glue:text}`nav_missed_dalpha`° in α. Why a
# navigation error of this size costs so much at the crossing is not yet
# understood (open): the terminal law predicts the crossing from the
# navigated state and has no model of its error.

# %% [markdown]
# ## 5. Path maxima
#
# {numref}`fig-robust-path` shows every run's largest heat rate, dynamic
# pressure and load factor over its limit. The density allowance keeps the
# dynamic pressure and the heat rate away from their limits (the plan
# treats an unexplained lift or drag excess as density); the load factor,
# which the accelerometers sense directly, is held by the limiter at its
# limit.

# %% tags=["remove-cell"]
fig = frob.path_ratio_figure({
    "default": robust_rows, "before issue 18": BASE,
    "without the limiter": STORES["case1-robust-no-protection"][0]})
glue("fig_robust_path", fig["figure"], display=False)
plt.close(fig["figure"])

# %% [markdown]
# ```{glue:figure} fig_robust_path
# :name: fig-robust-path
#
# Path maxima over their limits, one count per run, for the default scheme
# (200 runs), the scheme before issue 18 (200 runs, `case1-online`) and the
# ablation without the sensed-load limiter (50 runs). Solid line: the
# limit; dashed: 1.01 times it. Runs that stopped on a path limit sit at
# 1.02; runs whose maximum lies below 0.85 are counted in the first bin
# (the tall steps at the left edge). Not in the paper, which flies no
# dispersion.
# ```
#
# ## 6. The flights that miss
#
# Every run of the default scheme that did not meet (35), with its stop
# reason, what it exceeded, and the draws that matter for it. The column
# "density under-read" is $1/\min(k_{C_L}, k_{C_D})$: the factor by which
# the re-plan's density reading $\min(K_L, K_D)$ of the sensed multipliers
# under-reads the truth's density (errata G5), which the density allowance
# covers up to $1/(1-u)$.

# %%
fails = st.classify_failures(robust_rows)
under = dict(zip([r["index"] for r in robust_rows], st.density_masking(robust_rows)))
draws = {r["index"]: r for r in robust_rows}
show([{
        "run": f["index"], "class": st.failure_class(f),
        "flight time (s)": f["flight_time_s"],
        "CL x": f"{draws[f['index']]['draw.CL_scale']:.3f}",
        "CD x": f"{draws[f['index']]['draw.CD_scale']:.3f}",
        "density bias": f"{draws[f['index']]['draw.density_bias']:+.3f}",
        "density under-read": f"{under[f['index']]:.3f}",
        "message": (f["message"] or "")[:70]} for f in fails], "run")

# %% tags=["nbval-check-output"]
st.failure_classes(fails, coarse=True)

# %% [markdown]
# ## 7. The estimator in two corner flights
#
# Two flights against fixed corners of the truth (no density waves, nominal
# moments): C_L × 1.10 with density × 1.15 ($K_L = 1.265$, $K_D = 1.15$), and
# C_L × 0.90, C_D × 1.10, density × 0.85 ($K_L = 0.765$, $K_D = 0.935$),
# Case 1 at +30 % inertia with the default scheme
# (`rlv_igc.campaign.corners.corner_flight`). The shaded bands are ±3 % of
# the truth's multipliers; the dotted line marks the start of the second
# half of the flight, over which the issue asks the estimates to stay in
# the band ({numref}`fig-robust-estimates`).

# %%
def _corner_label(name):
    return ", ".join(f"{k} x {v:g}" for k, v in corners.CORNER_FLIGHTS[name].items())


flights = {f"{name}: {_corner_label(name)}":
           (corners.corner_flight(name), corners.expected_multipliers(name))
           for name in corners.CORNER_FLIGHTS}
traces = frob.estimator_trace_figure(flights)
glue("fig_robust_estimates", traces["figure"], display=False)
plt.close(traces["figure"])

# %%
ct = []
for name in corners.CORNER_FLIGHTS:
    h = corners.corner_flight(name)
    s = h.meta["summary"]
    eL, eD = corners.estimate_errors(h, corners.expected_multipliers(name))
    cr = s["terminal_error"]["at_h_f_crossing"]
    ct.append({"corner": name, "meets (35)": s["meets_taem_tolerance"],
               "worst K_L error, 2nd half": "< 0.1 %" if eL < 1e-3 else pct(eL),
               "worst K_D error, 2nd half": "< 0.1 %" if eD < 1e-3 else pct(eD),
               "V error at h_f (ft/s)": ("< 0.01" if cr["V_ftps"] < 0.01
                                         else f"{cr['V_ftps']:.2f}"),
               "gamma error at h_f (deg)": ("< 0.001" if cr["gamma_deg"] < 1e-3
                                            else f"{cr['gamma_deg']:.3f}")})
show(ct, "corner")

# %% [markdown]
# ```{glue:figure} fig_robust_estimates
# :name: fig-robust-estimates
#
# On-board estimates $\hat K_L$ (blue) and $\hat K_D$ (orange) in the two
# corner flights, against the truth's multipliers (dashed) with ±3 % bands.
# Not in the paper, whose guidance has no estimator.
# ```
#
# ## 8. Re-solve times against the update interval
#
# {numref}`fig-robust-resolve` shows, for every run of the default scheme,
# its median and its worst re-solve. On the fixed clock a re-solve has no
# wall-time budget (the simulation waits for it); the count "over 1 s" of
# the table in Section 2 says how many would not have fitted the update
# interval on this machine, and the fallbacks (a failed re-solve: the
# current plan flies on) are counted per run.

# %% tags=["remove-cell"]
rt = frob.resolve_time_figure(robust_rows, interval=1.0)
glue("fig_robust_resolve", rt["figure"], display=False)
plt.close(rt["figure"])

# %% [markdown]
# ```{glue:figure} fig_robust_resolve
# :name: fig-robust-resolve
#
# Median and worst re-solve wall time of each of the 200 runs of the
# default scheme (log scale), against the 1 s update interval (dashed).
# Measured on a 2-core machine that flew two runs at a time; the paper's
# mean re-solve is 0.58 s on its own machine.
# ```
#
# ## 9. Tails from the 1,000-run store
#
# Two hundred runs say how often (35) is met; they say little about the
# rare flight. The store `case1-robust-1000` flies the default scheme
# again on the same dispersions and seed, runs 0 to 999, so its first 200
# runs are the draws of `case1-robust` (issue 20). It is built in parts (a
# campaign resumes, flying only the indices the store lacks); the table
# says how many runs it holds now. For each tail quantity, a run's path
# maximum over its limit or its error at the $h_f$ crossing over the
# tolerance of (35), the table gives the 99th percentile with a
# distribution-free 95 % interval between two order statistics
# (`statistics.quantile_interval`; "∞" where the runs are too few to bound
# it) and the fraction of runs above each level with its exact
# (Clopper–Pearson) interval (`statistics.exceedance`). A run that never
# crosses $h_f$ counts above every level of the terminal errors.

# %% tags=["remove-cell"]
TAIL_ROWS, TAIL_SETTINGS, TAIL_PROV = st.load(st.committed_store(robust.TAIL_STORE))
TAIL_N = len(TAIL_ROWS)
TAILS = st.tail_table(TAIL_ROWS)
LABELS = {"heat_rate": "heat rate / limit",
          "dynamic_pressure": "dynamic pressure / limit",
          "load_factor": "load factor / limit", "V_ftps": "V error at h_f / 3 ft/s",
          "gamma_deg": "gamma error at h_f / 0.1 deg"}


def _p(e):
    lo, hi = e["interval"]
    if e["k"] == 0:
        return f"0/{e['n']} (< {100 * hi:.2f} %)"
    return f"{e['k']}/{e['n']} ({100 * lo:.1f}–{100 * hi:.1f} %)"


def _q(r):
    qi = r["quantile"]
    hi = "∞" if np.isinf(qi["hi"]) else f"{qi['hi']:.4f}"
    return f"{qi['estimate']:.4f} ({qi['lo']:.4f}–{hi})"


# %% tags=["nbval-check-output"]
s_t = st.success(TAIL_ROWS)
display(Markdown(
    f"**{robust.TAIL_STORE}**: {TAIL_N} of {TAIL_SETTINGS['runs']} runs flown "
    f"(commit {(TAIL_PROV or {}).get('git_commit', '?')[:10]}); inside (35): "
    f"{s_t['k']}/{s_t['n']}, Wilson 95 % {interval(s_t)}, Clopper–Pearson "
    f"{100 * s_t['clopper_pearson'][0]:.1f}–{100 * s_t['clopper_pearson'][1]:.1f} %; "
    f"stops: {st.stop_reasons(TAIL_ROWS)}"))
LEVELS = (0.95, 1.0, 1.01)
no_value = [f"{LABELS[r['quantity']]} {r['missing']}" for r in TAILS
            if r["quantity"] in st.TAIL_TOLERANCES]
display(Markdown("Runs without a value (no $h_f$ crossing), counted above every "
                 "level: " + ", ".join(no_value)))
Table(["quantity", "median", "99th pct. (95 % CI)", "largest",
       *(f"above {lv:g} (95 % CI)" for lv in LEVELS)],
      [[LABELS[r["quantity"]], f"{r['median']:.4f}", _q(r), f"{r['max']:.4f}",
        *(_p(r["exceed"][lv]) for lv in LEVELS)] for r in TAILS])

# %% tags=["remove-cell"]
tails = {r["quantity"]: r for r in TAILS}
glue("tail_n", str(TAIL_N), display=False)
glue("tail_k", f"{s_t['k']}/{s_t['n']}", display=False)
glue("tail_ci", interval(s_t), display=False)
none = [LABELS[q].split(" /")[0] for q, r in tails.items()
        if r["exceed"][1.01]["k"] == 0]
glue("tail_none_101", ", ".join(none) or "none of the quantities", display=False)
bound = st.exceedance(np.zeros(TAIL_N), 0.0)["interval"][1]      # k = 0 of n
glue("tail_bound_101", f"{100 * bound:.2f} %", display=False)
glue("tail_n_above_1", str(tails["load_factor"]["exceed"][1.0]["k"]), display=False)
glue("tail_p_above_1", _p(tails["load_factor"]["exceed"][1.0]), display=False)
glue("tail_n_worst", f"{tails['load_factor']['max']:.4f}", display=False)
glue("tail_q_worst", f"{tails['heat_rate']['max']:.4f}", display=False)
glue("tail_q_above_1", _p(tails["heat_rate"]["exceed"][1.0]), display=False)
glue("tail_n_above_101", _p(tails["load_factor"]["exceed"][1.01]), display=False)
glue("tail_v_worst", f"{3.0 * tails['V_ftps']['max']:.3f}", display=False)
glue("tail_g_worst", f"{0.1 * tails['gamma_deg']['max']:.4f}", display=False)
tf = frob.tail_figure(TAIL_ROWS)
glue("fig_robust_tails", tf["figure"], display=False)
plt.close(tf["figure"])

# %% [markdown]
# Of the {glue:text}`tail_n` runs flown, {glue:text}`tail_k` meet (35)
# (Wilson 95 %: {glue:text}`tail_ci`). No run lies above 1.01 of its
# limit or tolerance in: {glue:text}`tail_none_101`. For each of these, with
# none in {glue:text}`tail_n` runs, the probability of such a flight is below
# {glue:text}`tail_bound_101` at 95 % confidence (the exact bound
# $1 - 0.025^{1/n}$, about $3.7/n$), and no smaller probability can be
# claimed from this store. The load factor, which the limiter holds at its
# limit, is the one quantity that ends above 1 in a sizeable fraction of
# the runs ({glue:text}`tail_p_above_1`), at most
# {glue:text}`tail_n_worst` × its limit (above 1.01:
# {glue:text}`tail_n_above_101`); the heat rate reaches at most
# {glue:text}`tail_q_worst` × its limit (above it:
# {glue:text}`tail_q_above_1`). These are the rare flights two hundred
# runs did not show: the limiter and the allowance hold the limits to
# about 1 %, not exactly. The errors at the $h_f$ crossing
# stay far inside (35): at most {glue:text}`tail_v_worst` ft/s and
# {glue:text}`tail_g_worst`°. {numref}`fig-robust-tails` draws the whole
# exceedance curves.
#
# ```{glue:figure} fig_robust_tails
# :name: fig-robust-tails
#
# Fraction of the runs of `case1-robust-1000` whose path maximum over its
# limit (top) or whose error at the $h_f$ crossing over its tolerance of
# (35) (bottom, log axis) lies above each level, with the pointwise exact
# 95 % interval (shaded). Where no run lies above a level the curve stops;
# the band's upper edge there is what the runs still allow. Solid vertical
# line: the limit or the tolerance. Not in the paper, which flies no
# dispersion.
# ```
#
# ## 10. Where this leaves the scheme
#
# * The on-board estimates converge to the truth's multipliers within a
#   fraction of a percent (Section 7), but estimation alone does not hold
#   the path limits: the dynamic pressure and the heat rate are
#   density-driven, and the density is not observable from the sensed
#   accelerations (errata G5). The allowance closes that case (Section 4:
#   without it, {glue:text}`no_u_stops` flights stop on the heat rate)
#   at a cost: every flight plans q̄ 10 % and the heat rate 5 % further from
#   their limits.
# * The sensed-load limiter and the terminal feedback act on what the
#   re-plans cannot: the stale plan between re-solves, the density waves,
#   and the last seconds before $h_f$.
# * The flight software sees the navigated state throughout, down to the
#   attitude controller and the allocator of the 5 ms loop. With the
#   seeded navigation error on, 48 of the first 50 draws meet (35)
#   (Section 4); the two misses at $h_f$ are open.
# * Not yet: the re-solves have no wall-time budget on the fixed clock.
