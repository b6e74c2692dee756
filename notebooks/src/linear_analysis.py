# %% [markdown]
# # Linear analysis: an LQR baseline beside the sliding-mode loop
#
# The paper designs its attitude loop with smooth second-order sliding modes
# (SOSM, laws (23) and (25), observers (22) and (24)) and gives no classical
# margins. This chapter asks what a textbook linear design would do on the same
# plant and what the sliding-mode design buys and costs against it, with numbers
# from the package: {py:mod}`rlv_igc.theory.linear` (linearisation, baselines, margins,
# step metrics) and the named experiment `linear/case1-trim` of
# {py:mod}`rlv_igc.simulation.linear_study` (the simulated runs). Nothing here is the
# paper's; the comparison is ours.
#
# **Plant and input.** The control-oriented model (17)–(18),
# $\dot\Theta = R(\alpha,\beta)\,\omega$, $I\dot\omega = -\Omega(\omega) I\omega + M$,
# state $x = [\alpha, \beta, \sigma, p, q, r]$, input the control moment
# $M = [M_l, M_m, M_n]$ (ft·lbf). We linearise with $M$ as the input, not the eight
# surface deflections, because $M$ is the interface of the paper's design: law (25)
# outputs $M$ and the allocator (34) turns it into deflections with the base and
# damping moments $\Lambda C_B$ of the nominal model cancelled (Sect. 3.4), so the
# plant the attitude controller sees is (17)–(18) with $M$ as input. The Jacobians
# are casadi's, checked against central differences in `tests/test_linear.py`.
#
# **Trim points.** The off-line Case 1 plan (Step 1 of Sect. 3.1, original TAEM
# interface), sampled every second: the sample of highest dynamic pressure, the
# one closest to the middle of its range and the lowest. Each is linearised at
# the frozen attitude $\Theta = [\alpha^*, 0, \sigma^*]$, $\omega = 0$, $M = 0$,
# an equilibrium of (17)–(18).
#
# **Baselines**, designed at each point with `control.lqr` on the moment input:
# an LQR on $[\Theta-\Theta^*, \omega]$ and an LQI that adds the integral
# $\xi$, $\dot\xi = \Theta - \Theta^*$. Bryson's-rule weights
# ({py:data}`rlv_igc.theory.linear.LQR_SCALES`): 1° of attitude, 2°/s of rate, 1°·s of
# integral, 4°/s² of angular acceleration per axis ($R = \mathrm{diag}(1/M_{max}^2)$,
# $M_{max} = I_{ii}\cdot 4°/\mathrm{s}^2$), a hand choice (*surrogate*) that
# makes the baselines about as fast as the `tuned` SOSM preset.
#
# **The SOSM loop** is the package's controller with the `tuned` preset and the
# paper's own gains (`paper`). Every loop (baselines sampled at 5 ms as well) flies
# the nonlinear control-oriented plant (RK4, zero-order hold, 5 ms) from the trim
# attitude, frozen flight condition, under a 1° step on $\alpha$, $\beta$ and
# $\sigma$ at once that comes after a 1 s hold at trim (so that the observers and
# integrators are running when it comes, as at a plan switch in flight), for 6 s
# after the step; the *same* function (`step_metrics`, i.e.
# `control.step_info` on the $(T, y)$ data, measured against the command) gives
# rise time (10–90 %), settling time (2 %) and overshoot for the linear responses
# and for the simulated ones.

# %% tags=["hide-input"]
import math

import numpy as np
import matplotlib.pyplot as plt
from myst_nb import glue

from rlv_igc.figures import Table
from rlv_igc.simulation import linear_study as ls
from rlv_igc.theory import linear as lin
from rlv_igc.figures import linear as figs

study = ls.linear_study()          # the named experiment linear/case1-trim
AX = ("alpha", "beta", "sigma")
NAMES = {"lqr": "LQR", "lqi": "LQI", "tuned": "SOSM tuned", "paper": "SOSM paper"}


def f2(x, nd=2):
    """Rounded number for the checked tables ('inf', 'nan' spelled out)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{nd}f}"


def show(key, data):
    """Glue the figure of a figure function's result for the captioned figure
    below (and do not display it here)."""
    glue(key, data["fig"], display=False)
    plt.close(data["fig"])


# %% [markdown]
# ## The trim points
#
# Time along the plan, altitude, speed, dynamic pressure, the planned attitude,
# the plan's own body rates $R^{-1}[\dot\alpha^*, 0, \dot\sigma^*]$ (what "frozen"
# neglects), and the moment authority of the eight surfaces per axis,
# $\sum_j |\Lambda B|_{ij}\,\delta_{max}$ (eq. (33)), the one place where the
# dynamic pressure enters the attitude loop.

# %% tags=["nbval-check-output"]
rows = []
for label in lin.TRIM_LABELS:
    p = study.points[label]
    rows.append([label, f"{p.t:.0f}", f"{p.h:.0f}", f"{p.V:.0f}", f"{p.qbar:.1f}",
                 f"{math.degrees(p.alpha):.2f}", f"{math.degrees(p.sigma):.2f}",
                 " ".join(f"{x:+.2f}" for x in np.degrees(p.omega_plan)),
                 " ".join(f"{x:.2f}" for x in p.authority / 1e6)])
Table(["point", "t, s", "h, ft", "V, ft/s", "qbar, psf", "alpha, deg", "sigma, deg",
       "plan rates p q r, deg/s", "authority l m n, 1e6 ft*lbf"], rows)

# %% [markdown]
# ## The linear plant does not depend on the flight condition
#
# At $\omega = 0$ the Jacobian is a double integrator through the kinematics:
# $A = \begin{bmatrix}0 & R(\alpha^*, 0)\\ 0 & 0\end{bmatrix}$, $B = \begin{bmatrix}0\\ I^{-1}\end{bmatrix}$.
# All six poles are at the origin at every point, and the only change between the
# points is $R(\alpha^*, 0)$, an orthogonal matrix: the LQR designed at each point
# sees the same double integrator in rotated rate coordinates (not exactly the same
# problem, since the moment weights differ per axis), and its margins below agree
# at the three points to the printed digit. The dynamic
# pressure matters to this loop only through the authority above (and through the
# allocation and the neglected translational terms, which the linear model does not
# see). That is the design's point: the moment interface removes $\bar q$ from the
# attitude problem.

# %% tags=["nbval-check-output"]
rows = []
for label in lin.TRIM_LABELS:
    P = study.plants[label]
    A = np.asarray(P.A)
    poles = np.round(np.abs(P.poles()), 6).tolist()
    rows.append([label, ", ".join(str(x) for x in poles),
                 ", ".join(str(x) for x in np.round(A[1, 3:], 3).tolist())])
Table(["point", "pole magnitudes, rad/s", "R block row 2 (A[1, 3:])"], rows)

# %% [markdown]
# ## Classical margins of the baselines
#
# The loop is broken at one moment input with the other two closed
# (`control.stability_margins`); the delay margin is $PM/\omega_{cp}$; the
# balanced disk margin (`control.disk_margins`, one loop at a time: the MIMO
# version needs slycot) is the more conservative joint gain/phase figure.
# The LQR's guarantee for a diagonal $R$ holds: phase margin $\ge 60°$, an
# infinite upper gain margin and a lower one of at most $-6$ dB ("-inf": the loop
# stays stable for any gain reduction down to zero).

# %% tags=["nbval-check-output"]
rows = []
for label in lin.TRIM_LABELS:
    for c in ("lqr", "lqi"):
        for j, (m, d) in enumerate(
            zip(study.linear_margins[label, c], study.disk[label, c])
        ):
            rows.append([label, c, AX[j], f2(m["gm_low_db"], 1), f2(m["gm_high_db"], 1),
                         f"{m['pm_deg']:.1f}", f"{m['wcp']:.2f}",
                         f"{m['delay_margin_s']:.3f}", f"{d['dgm_db']:.1f}",
                         f"{d['dpm_deg']:.1f}"])
Table(["point", "ctrl", "axis", "GM low, dB", "GM high, dB", "PM, deg", "wcp, rad/s",
       "delay, s", "disk GM, dB", "disk PM, deg"], rows)

# %% [markdown]
# The pitch loops of the LQI and the LQR at the three points are drawn in
# {numref}`fig-linear-bode-lqi` and {numref}`fig-linear-bode-lqr`.

# %%
show("bode_lqi", figs.loop_bode(study, "lqi", axis=1))
show("bode_lqr", figs.loop_bode(study, "lqr", axis=1))

# %% [markdown]
# ```{glue:figure} bode_lqi
# :name: fig-linear-bode-lqi
#
# **Bode plot of the LQI loop broken at the pitch moment $M_m$, the roll and
# yaw loops closed.** Gain $|L(j\omega)|$ (dB) and phase (deg) against
# $\omega$ (rad/s) at the three trim points (solid, dashed, dotted); the dot
# marks the phase margin and the crossover at the middle point. The curves
# coincide: the linear plant is the same double integrator at every point.
# The paper has no linear baseline; this chapter adds it.
# ```
#
# ```{glue:figure} bode_lqr
# :name: fig-linear-bode-lqr
#
# **Bode plot of the LQR loop broken at the pitch moment $M_m$**, as in
# {numref}`fig-linear-bode-lqi`. The paper has no linear baseline.
# ```

# %% [markdown]
# ## Step responses: linear model, sampled baselines and the SOSM loop
#
# The 1° step on all three axes at the middle point (the other points give the
# same curves). Dashed and dotted black: the linear closed loops of the LQI and the
# LQR; coloured: the simulated sampled loops on the nonlinear plant
# ({numref}`fig-linear-steps`).

# %%
show("steps", figs.step_overlay(study, "mid_qbar"))

# %% [markdown]
# ```{glue:figure} steps
# :name: fig-linear-steps
#
# **A 1° step on $\alpha$, $\beta$ and $\sigma$ at once, at the middle trim
# point.** Top: each axis' response as a fraction of the step, against the
# time since the step (s; negative during the 1 s hold at trim), for the LQR,
# the LQI, the tuned SOSM and the SOSM with the paper's gains, simulated on
# the nonlinear plant at 5 ms (coloured), and the linear closed loops of the
# LQI (dashed black) and the LQR (dotted black). Bottom: the moments $M_l$,
# $M_m$, $M_n$ of the simulated loops ($10^3$ ft·lbf). The paper has no step
# response and no linear baseline.
# ```

# %% [markdown]
# Step metrics of every loop at every point (rise and settling time in s, overshoot
# in %, per axis $\alpha$/$\beta$/$\sigma$), the peak moment ($10^3$ ft·lbf, largest
# axis) and the control activity (total variation of $M$ per second, summed over
# the axes, $10^3$ ft·lbf/s). "lin" rows are the linear closed loops on the same time grid.

# %% tags=["nbval-check-output"]
def metric_cells(ms):
    """'rise / settling / overshoot' of each axis, one cell per axis."""
    return [
        f"{f2(m['rise_s'])} / {f2(m['settling_s'])} / {f2(m['overshoot_pct'], 1)}"
        for m in ms
    ]


STEP_HEADER = [f"{a}: rise s / settle s / OS %" for a in AX]
rows = []
for label in lin.TRIM_LABELS:
    for c in ("lqr", "lqi"):
        rows.append([label, c + " lin",
                     *metric_cells(study.linear_steps[label, c]["metrics"]), "", ""])
    for c in ls.CONTROLLERS:
        r = study.run_metrics[label, c]
        rows.append([label, NAMES[c], *metric_cells(r["metrics"]),
                     f"{r['peak_M'].max() / 1e3:.1f}",
                     f"{r['activity'].sum() / 1e3:.1f}"])
Table(["point", "loop", *STEP_HEADER, "peak M, 1e3 ft*lbf", "activity, 1e3 ft*lbf/s"],
      rows)

# %% [markdown]
# The largest peak moment of any loop as a fraction of the surfaces' authority
# (per axis, at each point): the steps stay far from saturation.

# %% tags=["nbval-check-output"]
rows = []
for label in lin.TRIM_LABELS:
    use = np.max(
        [study.run_metrics[label, c]["peak_M"] for c in ls.CONTROLLERS], axis=0
    )
    share = 100.0 * use / study.points[label].authority
    rows.append([label, *(f"{v:.1f}" for v in share)])
Table(["point", "roll: peak M / authority, %", "pitch, %", "yaw, %"], rows)

# %% [markdown]
# ## The apples-to-apples margins: latency and gain on the simulated loops
#
# A sliding-mode loop has no loop transfer function, so `stability_margins`
# cannot be asked. We ask every loop the same question on the simulated nonlinear
# plant at the middle point: how many whole samples of extra latency on $M$, and
# which factors on $M$ (an allocation or effectiveness error), still let the 1° step
# settle, i.e. every axis within 10 % of the step over the last second of the 6 s run
# (`settled`, bisection in `sampled_margins`; factors searched in [1/16, 16] to
# 10 %). This is a *performance* margin (settle within 6 s), smaller than the pure
# stability margin: the linear LQR tolerates any gain reduction, but below a
# factor of about 0.2 it no longer settles in 6 s. Beside it, the linear
# baselines' own $PM/\omega_{cp}$.

# %% tags=["nbval-check-output"]
rows = []
for c in ls.CONTROLLERS:
    s = study.sampled[c]
    lin_dm = "-"
    if c in ("lqr", "lqi"):
        margins = study.linear_margins[ls.MARGIN_POINT, c]
        lin_dm = f"{min(m['delay_margin_s'] for m in margins):.3f}"
    n = "nan" if not s["nominal_settled"] else str(s["delay_samples"])
    rows.append([NAMES[c], s["nominal_settled"], n, f2(s["delay_s"], 3), lin_dm,
                 f2(s["gain_low"]), f2(s["gain_high"])])
Table(["loop", "settles", "latency, samples", "latency, s", "linear PM/wcp, s",
       "gain low", "gain high"], rows)

# %% [markdown]
# {numref}`fig-linear-margins` draws the phase and delay margins.

# %%
show("margins", figs.margin_bars(study))

# %% [markdown]
# ```{glue:figure} margins
# :name: fig-linear-margins
#
# **Phase and delay margins.** Left: the phase margin (deg) of the linear LQR
# and LQI loops broken at each moment input $M_l$, $M_m$, $M_n$ in turn, at
# the three trim points (lighter to darker bars). Right, at the middle point:
# the linear delay margin $\min_j PM_j/\omega_{cp,j}$ (s, grey) and the
# largest extra latency on $M$ with which the simulated nonlinear loop still
# settles the 1° step (coloured), for every controller; the SOSM with the
# paper's gains does not settle even without delay. The paper gives no
# margins.
# ```

# %% [markdown]
# ## Robustness: inertia error and disturbance
#
# The same step at the middle point with the plant's inertia $(1\pm0.3)I$ (Sect. 4)
# and the paper's $\Delta D$, and with the exact inertia and $100\,\Delta D$
# (*surrogate*: the paper's 100–300 ft·lbf is below $10^{-4}$ rad/s² on this vehicle
# and leaves every loop's error invisible). Step metrics per axis as above and the
# RMS attitude error over the last second (deg, largest axis).

# %% tags=["nbval-check-output"]
rows = []
for c in ls.CONTROLLERS:
    for f, k in ls.ROBUSTNESS_CASES:
        rec, r = study.robust[c, f, k]
        rows.append([NAMES[c], f"{f:+.1f}", f"{k:.0f}", *metric_cells(r["metrics"]),
                     f"{r['late_rms_deg'].max():.5f}"])
Table(["loop", "I error", "x dD", *STEP_HEADER, "late RMS, deg"], rows)

# %% [markdown]
# ## What the sliding-mode design buys, and what it costs
#
# From the tables above (middle point; the other two give the same numbers, because
# the moment interface leaves only $R(\alpha^*)$ in the linear plant, and the 1° steps
# use at most 6 % of the surfaces' authority even at the lowest $\bar q$, so
# saturation plays no part here).
#
# **What it buys.**
#
# * *Disturbance rejection without an integrator's overshoot.* The LQI needs its
#   integral to reject a constant moment, and on this type-2 plant (a double
#   integrator through $R$) that integral forces the step to overshoot: at steady
#   state $\xi$ must return to its trim value, so $\int(\Theta-\Theta^*)\,dt$ over
#   the transient must vanish (28 % overshoot, linear and simulated alike). The
#   LQR without integral does not overshoot (under 1 %) but leaves a steady error
#   under a constant moment: 0.48° with $100\,\Delta D$. The tuned SOSM, whose
#   observers (22)/(24) estimate and cancel the lumped disturbance, keeps a 13–14 %
#   overshoot and a residual of 0.0002° with $100\,\Delta D$.
# * *Insensitivity to the inertia error.* With the plant's inertia 30 % off, the
#   tuned SOSM still settles in 4.1 s (4.09–4.15 s against 4.11 s nominal) with a
#   15–21 % overshoot; the LQI's overshoot moves from 28 % to 23–34 % and its
#   settling time from 4.5 s to 3.9–4.8 s; the LQR's settling time from 2.2 s to
#   2.6–3.4 s. The SOSM law inverts the nominal dynamics (25) and its inner observer
#   absorbs the mismatch of eq. (21).
# * *A faster rise for the same peak moment.* Rise time 0.59 s against the LQI's
#   0.68 s at the same peak moment (118 × 10³ ft·lbf), and settling 4.1 s against
#   4.5 s.
#
# It does *not* buy a faster settling than a plain LQR here: the LQR without
# integral settles in 2.2 s with no overshoot and the smallest control activity.
# The finite-time convergence of Theorem 1 is a property of the continuous-time
# error dynamics (checked in {doc}`theory`); in the sampled loop the error ends on
# a floor of about 0.0002°, the same with either inertia error and with
# $100\,\Delta D$ (so not a disturbance effect), of the order of the LQI's
# 0.0001–0.0002° with the paper's $\Delta D$.
#
# **What it costs.**
#
# * *Latency tolerance.* The tuned SOSM loop still settles the step with 25 samples
#   (0.125 s) of extra delay on $M$; the LQR with 62 (0.31 s) and the LQI with 48
#   (0.24 s), close to their linear $PM/\omega_{cp}$ of 0.35 s and 0.27 s (the
#   zero-order hold takes half a sample, and "settles within 6 s" is a little
#   stricter than "stable"). Half the baselines' latency margin, at a similar
#   speed. Likely causes (not isolated here): the fractional power
#   $\|\sigma\|^{p-1}\sigma$ has an unbounded small-signal gain, and the tuned inner
#   loop runs at about 12 rad/s (describing function, {doc}`../book/paper_gains`),
#   three times the baselines' crossover of 3.6–4.4 rad/s.
# * *Control activity.* Total variation of $M$: 95 × 10³ ft·lbf/s for the tuned
#   SOSM against 60 × 10³ for the LQI and 32 × 10³ for the LQR (1.6× and 3×), the
#   price of the observers' sampled super-twisting terms.
# * *No classical margins.* A sliding-mode loop has no loop transfer function: every
#   margin in this chapter had to be measured by simulation, one bisection at a time,
#   for one step size and one flight condition; the LQR gets them from one formula
#   with the guarantees of LQR theory (PM ≥ 60°, an infinite upper gain margin).
#   Against a gain reduction on $M$ the tuned SOSM settles down to a factor 0.35,
#   between the LQR's 0.25 and the LQI's 0.42; all three tolerate 16× (the end of
#   the search).
# * *The paper's gains.* With Sect. 4's gains the SOSM loop rises in 0.35 s, then
#   overshoots the 1° step by 314–329 % and does not settle within 6 s, with 8.7×
#   the LQI's control activity; the same under the inertia error and the
#   disturbance. This is the finding of {doc}`../book/paper_gains`: the paper's
#   outer observer (22), with a describing-function damping of 0.125, rings on every
#   command jump; the step here comes after a 1 s hold, with the observers running,
#   as a plan switch does in flight. So the paper's design has no margin at all in
#   the sense of this chapter; its `tuned` replacement has the margins above.
#
# In short: against a linear baseline on the same moment interface, the SOSM design
# trades about half of the latency margin and 1.6–3× the control activity for a step
# response that does not change with a 30 % inertia error or a large constant
# disturbance and needs no integrator. On this vehicle the paper's 100–300 ft·lbf
# disturbance is too small to tell the loops apart; the LQI with its guaranteed
# margins would fly the paper's test as well as the tuned SOSM, and better than the
# paper's own gains.
