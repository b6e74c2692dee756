# %% [markdown]
# # Attitude control: what the disturbance observer buys
#
# The double-loop smooth second-order sliding-mode controller of Theorem 2
# (outer law (23) with observer (22), inner law (25) with observer (24)),
# sampled at the paper's 5 ms, on the control-oriented model (17)–(18)
# **alone** — no guidance, no control allocation; the moments act directly.
#
# Every run uses Sect. 4's disturbance
# $\Delta D_i = [1 + \sin(\pi t/125) + \sin(\pi t/250)]\times 10^2$ ft·lbf and
# an inertia error (plant $1.3\,I$ or $0.7\,I$, controller nominal $I$).
# Set-ups live in {py:mod}`rlv_igc.simulation.runs`; derivations, sign checks
# and the notes on the printed gains are in the errata
# (*Attitude controller (22)–(28)*).

# %% tags=["hide-input"]
import numpy as np
import matplotlib.pyplot as plt
from myst_nb import glue
from rlv_igc.simulation import named_flight, named_run
from rlv_igc.figures import Table
from rlv_igc.metrics import settling_time, steady_residual
from rlv_igc.paper import INERTIA_UNCERTAINTY as DI  # Sect. 4: 30 %
from rlv_igc.figures.closed_loop import actuated_attitude
from rlv_igc.figures.control import (
    attitude_tracking,
    error_norm_comparison,
    observer_estimates,
)

DEG = np.pi / 180
# Below ~1e-4 deg a residual is the SOSM's chattering, whose digits differ from one CPU
# to the next (rounding, amplified by the fractional powers): printed as "< 1e-04".
RESIDUAL_RESOLUTION_DEG = 1e-4


def residual_text(res_deg, width):
    """A residual in deg at its resolution: two significant digits, or ``< 1e-04``
    below it."""
    s = (
        f"{res_deg:.1e}"
        if res_deg >= RESIDUAL_RESOLUTION_DEG
        else f"< {RESIDUAL_RESOLUTION_DEG:.0e}"
    )
    return f"{s:>{width}s}"


def show(key, data):
    """Glue the figure of a figure function's result for the captioned figure
    below (and do not display it here)."""
    fig = data["fig"]
    glue(key, fig, display=False)
    plt.close(fig)

# %% [markdown]
# ## 1. A 5° step in α, β and σ: the paper's gains and a tuned set
#
# Paper (Sect. 4): $K_1^o=0.04, K_2^o=0.01, K_1^i=0.2, K_2^i=0.01, p=0.8$,
# $k_1=0.15, k_2=0.2, k_3=0.35, k_4=0.01$. The tuned set picks $K_1$ from the
# finite-time bound of $\dot x=-K_1|x|^p$, $T=|x_0|^{1-p}/(K_1(1-p))$
# (≈5 s outer from 5°, ≈1 s inner), $K_2=K_1^2/4$, and sizes the observers'
# $k_3$ to the disturbance rates (see `rlv_igc/control.py`).

# %% tags=["nbval-check-output"]
runs = {
    "paper, 1.3 I": named_run("attitude/paper-step-1.3I"),
    "tuned, 1.3 I": named_run("attitude/tuned-step-1.3I"),
    "tuned, 0.7 I": named_run("attitude/tuned-step-0.7I"),
}
rows = []
for name, h in runs.items():
    t1 = settling_time(h.t, h.sigma_o, 1.0 * DEG)
    t01 = settling_time(h.t, h.sigma_o, 0.1 * DEG)
    res = steady_residual(h.t, h.sigma_o, h.t[-1] - 5.0) / DEG
    rows.append([name, f"{t1:.1f}", f"{t01:.1f}", residual_text(res, 0)])
Table(["case", "settling within 1 deg, s", "settling within 0.1 deg, s",
       "residual over the last 5 s, deg"], rows)

# %%
show("step_norms", error_norm_comparison(runs))

# %% [markdown]
# ```{glue:figure} step_norms
# :name: fig-attitude-step-norms
#
# **The attitude error after a 5° step in $\alpha$, $\beta$ and $\sigma$.**
# The norm $\|\Theta-\Theta^*\|$ (deg, log scale) against time (s) for the
# paper's gains with the plant's inertia $1.3\,I$ and the tuned set with
# $1.3\,I$ and $0.7\,I$, all under $\Delta D$, on the control-oriented model
# (17)–(18) sampled at 5 ms. The paper shows no step response; its
# Fig. 3 shows the tracking errors of the whole closed loop
# ({doc}`results`).
# ```

# %% [markdown]
# With the paper's gains the loop converges, but slowly and with
# under-damped swings: the error norm (8.66° at the step) takes ≈45 s to stay
# inside 1° and ≈85 s to stay inside 0.1°. The tuned set settles in ≈8 s.
# The printed gains are unit-less; for a reentry of about twelve minutes
# (the flights of {doc}`results`) with slowly changing guidance commands they
# may still be adequate, but they don't track a step within the 20–60 s
# windows a test would use ({numref}`fig-attitude-step-norms`).
# {numref}`fig-attitude-step-tuned` shows the tuned run axis by axis.

# %%
show("step_tuned", attitude_tracking(runs["tuned, 1.3 I"]))

# %% [markdown]
# ```{glue:figure} step_tuned
# :name: fig-attitude-step-tuned
#
# **The tuned controller's 5° step with the plant's inertia $1.3\,I$, axis by
# axis.** Top: the attitude errors $\Theta-\Theta^*$ of $\alpha$, $\beta$,
# $\sigma$ (deg); middle: the body-rate errors $\omega-\omega^*$ of $p$, $q$,
# $r$ (deg/s); bottom: the commanded moments $M_l$, $M_m$, $M_n$ (ft·lbf),
# against time (s). The moments act directly on the model (17)–(18), with no
# allocation. Compare the paper's Fig. 3, which shows the errors along the
# whole reentry.
# ```

# %% [markdown]
# ## 2. What the observers buy
#
# Hold the attitude under $\Delta D$, $1.3\,I$ and a kinematic disturbance
# $\Delta F_1$ in (17) — a *surrogate* the size of the translational terms
# that (17) neglects (~$10^{-3}$ rad/s, 20 s period; the paper gives none).
# Baseline: the same loop with $\hat{\Delta F}_1=\hat{\Delta F}_2=0$ (the SOSM
# integrators $x_2$ still act).

# %% tags=["nbval-check-output"]
cmp = {}
for preset in ("paper", "tuned"):
    for obs in (True, False):
        label = f"{preset}, {'with' if obs else 'without'} observers"
        cmp[label] = named_run(
            f"attitude/{preset}-hold-dF1" + ("" if obs else "-no-observers")
        )
cmp["lemma2 observer gains"] = named_run("attitude/lemma2-hold-dF1")
Table(["case", "max |Theta - Theta*| over t >= 15 s, deg"],
      [[label, residual_text(steady_residual(h.t, h.sigma_o, 15.0) / DEG, 0)]
       for label, h in cmp.items()])

# %%
show("hold_norms", error_norm_comparison(cmp))

# %% [markdown]
# ```{glue:figure} hold_norms
# :name: fig-attitude-hold-norms
#
# **The attitude error while holding the attitude, with and without the
# disturbance observers.** $\|\Theta-\Theta^*\|$ (deg, log scale) against
# time (s) under $\Delta D$, $1.3\,I$ and the surrogate kinematic disturbance
# $\Delta F_1$, for the paper's and the tuned gains with the observers (22),
# (24) and without them ($\hat{\Delta F}_1=\hat{\Delta F}_2=0$), and for the
# tuned controller with observer gains that satisfy Lemma 2. *What differs
# from the paper:* $\Delta F_1$ is ours (the paper gives none); the paper
# shows no comparison without observers.
# ```

# %% [markdown]
# ("lemma2 observer gains": the tuned controller with observer gains that
# satisfy Lemma 2's conditions (15) for the stated disturbance-rate bounds;
# the tuned observer gains do not.)
#
# The observers cut the steady residual ({numref}`fig-attitude-hold-norms`)
# by two orders of magnitude or
# more (the tuned set's falls below the 1e-4 deg printed resolution) — the
# time-varying $\Delta F_1$ is estimated and cancelled, while the
# integrators alone lag behind it. Under $\Delta D$ and the inertia error
# only (section 1), the baseline with integrators already stays below
# 1e-4 deg: the paper's $\Delta D$ changes so slowly that integral action
# rejects it; there the observer buys little.
#
# Below: the estimates against the truth (1 s moving averages; the truth
# $\Delta F_2$ is computed from the truth model: the inertia error plus $\Delta D$),
# in {numref}`fig-attitude-observer-estimates`.

# %%
show("estimates", observer_estimates(cmp["tuned, with observers"]))

# %% [markdown]
# ```{glue:figure} estimates
# :name: fig-attitude-observer-estimates
#
# **The observers' estimates against the truth in the hold of
# {numref}`fig-attitude-hold-norms` (tuned gains, with observers).** Top: the
# three components of $\Delta F_1$ (rad/s); bottom: those of $\Delta F_2$
# (rad/s²), against time (s). Solid, wide: the truth; dashed: the estimate
# of observer (22) and (24). All are 1 s moving averages (200 samples),
# because the truth $\Delta F_2$ carries the 5 ms ripple of the inertia error.
# The paper shows no estimates.
# ```

# %% tags=["nbval-check-output"]
d = observer_estimates(cmp["tuned, with observers"], draw=False)
late = d["t"] >= 15.0
rows = []
for k in ("dF1", "dF2"):
    err = np.linalg.norm(d[f"{k}_hat"] - d[f"{k}_true"], axis=1)[late]
    ref = np.linalg.norm(d[f"{k}_true"], axis=1)[late].mean()
    rows.append([k, f"{err.max() / ref:.3f}"])
Table(["disturbance", "max relative estimation error over t >= 15 s"], rows)

# %% [markdown]
# With the paper's observer gains at 5 ms the estimates limit-cycle
# (±61 % for a constant disturbance, see the errata): $k_1=0.15$ is far below
# Levant's $1.5\sqrt{k_3}$, and the sampled super-twisting term moves $z_2$
# by $k_3\,dt = 1.75\times10^{-3}$ per sample.


# %% [markdown]
# ## 3. The loop with actuators in it (beyond the paper)
#
# Sections 1 and 2 let the moments act directly. On a real vehicle the
# moment comes from surfaces driven by actuators of finite bandwidth and
# rate, and the law's demand reaches the vehicle late. Here the same
# controller flies the first 60 s of Sect. 4's Case 1 ($1.3\,I$, the
# integrated loop of {doc}`results`) on the realistic vehicle of
# {doc}`vehicle_model`: the winged cone's moment tables, second-order
# hydraulic actuators (20.2 rad/s, damping 0.7; 20°/s, flaps 5°/s) and the
# rate-limited allocation of {doc}`allocation`. The named flight
# `case1/+0.3/realistic/60s` has the Orbiter's aft jets as extra effectors
# (pitch jets kept on to Mach 1); `case1/+0.3/realistic-no-jets/60s` has
# the surfaces alone ({numref}`fig-attitude-actuated`).

# %%
ACTUATED = {"with jets": "case1/+0.3/realistic/60s",
            "surfaces alone": "case1/+0.3/realistic-no-jets/60s"}
actuated = {label: named_flight(name) for label, name in ACTUATED.items()}
show("actuated", {"fig": actuated_attitude(actuated)["figure"]})

# %% tags=["remove-cell"]
jets_s = actuated["with jets"].meta["summary"]
bare = actuated["surfaces alone"]
bare_s = bare.meta["summary"]
late = actuated["with jets"].t >= 20.0
hj = actuated["with jets"]
glue("act_stop", bare_s["flight_time_s"], display=False)
glue("act_reason", bare_s["stop_reason"].replace("_", " "), display=False)
glue("act_alpha_drop", float(np.rad2deg(bare.alpha[0] - bare.alpha.min())),
     display=False)
glue("act_err_alpha", float(np.rad2deg(np.abs(hj.alpha - hj.alpha_cmd)[late].max())),
     display=False)
glue("act_err_sigma", float(np.rad2deg(np.abs(hj.sigma - hj.sigma_cmd)[late].max())),
     display=False)
glue("act_bare_elevon", max(bare_s["actuator"]["time_rate_limited_s"][:4]),
     display=False)
glue("act_bare_flap", bare_s["actuator"]["time_rate_limited_s"][4], display=False)
glue("act_bare_M", float(np.abs(bare.M_cmd).max()), display=False)
glue("act_jets_M", float(np.abs(hj.M_cmd).max()), display=False)

# %% [markdown]
# ```{glue:figure} actuated
# :name: fig-attitude-actuated
#
# **The attitude loop with actuators in it: the first 60 s of Case 1,
# $1.3\,I$, on the realistic vehicle, with the jets (blue) and with the
# surfaces alone (orange).** (a) Angle of attack and (b) bank angle, the
# guidance command (wide pale) against the flown; (c) sideslip; (d) the
# pitch moment, the law's demand (wide pale) against what the allocation
# (34) gives, on a symmetric log scale (linear within ±10⁴ ft·lbf); (e) the right inboard elevon, allocated (wide pale) against
# flown; (f) the jets' pitch (solid) and roll (dashed) torque. Dotted
# vertical line: where the flight without jets stops. With the surfaces
# alone the elevons sit at their rate limit for
# {glue:text}`act_bare_elevon:.1f` s and the flaps for
# {glue:text}`act_bare_flap:.1f` s. The allocated moment lags the demand,
# which grows to {glue:text}`act_bare_M:,.0f` ft·lbf
# ({glue:text}`act_jets_M:,.0f` with the jets). $\alpha$ falls by
# {glue:text}`act_alpha_drop:.1f`°, and the flight stops at
# {glue:text}`act_stop:.1f` s ({glue:text}`act_reason`). With the jets the
# loop tracks: after 20 s the errors stay below
# {glue:text}`act_err_alpha:.3f`° in $\alpha$ and
# {glue:text}`act_err_sigma:.3f`° in $\sigma$. *What differs from the
# paper:* its surfaces are ideal and its vehicle has no jets; this figure
# is beyond the paper.
# ```

# %% tags=["nbval-check-output"]
Table(["flight", "stop", "at t, s"],
      [[name, s["stop_reason"], f"{s['flight_time_s']:.1f}"]
       for name, s in ((n, h.meta["summary"]) for n, h in actuated.items())])

# %%
# the times at the rate limits (not checked by nbval: in the actuators'
# limit cycle they move by tenths of a second with the last digits of the
# re-solves, e.g. 2.7 -> 3.1 s for the elevons from the IPOPT to the
# Newton re-solve; tests/test_realistic_flights.py checks that without the
# jets the elevons reach their limit for over 1 s)
Table(["flight", "elevons at their rate limit, s", "flaps at their rate limit, s"],
      [[name, f"{max(s['actuator']['time_rate_limited_s'][:4]):.1f}",
        f"{s['actuator']['time_rate_limited_s'][4]:.1f}"]
       for name, s in ((n, h.meta["summary"]) for n, h in actuated.items())])

# %% [markdown]
# What fails without the jets is the moment *rate* the rate-limited
# surfaces can give at the winged cone's effectiveness, not the moment they
# can reach ({doc}`../book/wingedcone_moments`). With the jets the loop
# flies the whole entry and meets (35), but the moment demand then
# oscillates at about 1.5 Hz with the flaps on their rate limit, a limit
# cycle through the actuators ({doc}`results`,
# {numref}`fig-sect4-4d-realistic`).
