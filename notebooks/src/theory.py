# %% [markdown]
# # Theory: Lemma 1, Lemma 2 and Theorem 1, executed
#
# This chapter turns the stability statements of Sect. 3.2 and the Appendix into
# executable checks ({py:mod}`rlv_igc.theory`, {py:mod}`rlv_igc.theory.lyapunov`) and asks whether the
# paper's gains (Sect. 4) are justified by the paper's own lemmas.
#
# * **Lemma 1** (paper ref. [47]): $\dot V + cV^a \le 0$, $c>0$, $a\in(0,1)$ ⇒ settling time
#   $T(x_0) \le V(x_0)^{1-a}/(c(1-a))$.
# * **Lemma 2** (paper ref. [41], R. Nagesh & C. Edwards, *A multivariable super-twisting sliding
#   mode approach*, Automatica 50 (2014) 984–988): system (14)
#   $\dot x_1 = -k_1\frac{x_1}{\|x_1\|^{1/2}} - k_2x_1 + x_2 + \Delta_1,\qquad
#     \dot x_2 = -k_3\frac{x_1}{\|x_1\|} - k_4x_1 + \Delta_2$,
#   $\|\Delta_1\|\le\delta_1\|x_1\|$, $\|\Delta_2\|\le\delta_2$, converges in finite time under (15).
# * **Theorem 1**: system (16), $\dot x_1 = -k_1\|x_1\|^{p-1}x_1 + x_2$,
#   $\dot x_2 = -k_2p\|x_1\|^{2(p-1)}x_1$ with $\tfrac12<p<1$, has the Lyapunov function (39)
#   in the coordinates (36), $z_1=\|x_1\|^{p-1}x_1$, $z_2=x_2$.
#
# The printed formulas of (15) and of (41)–(48) are damaged by OCR. Every reconstruction
# is listed in `book/errata.md`, section *Lemma 2 and Theorem 1*; the essentials are
# repeated below. Cells tagged `nbval-check-output` show rounded, deterministic numbers
# that the test suite compares.

# %% tags=["hide-input"]
import math
import numpy as np
import matplotlib
import matplotlib.pyplot as plt
from IPython.display import display
from myst_nb import glue

from rlv_igc.vehicle import load_vehicle
from rlv_igc import theory
from rlv_igc.theory import lyapunov
from rlv_igc.theory.experiments import LEMMA2_DEMO_DELTA, LEMMA2_DEMO_GAINS
from rlv_igc.figures import Table
from rlv_igc.figures import theory as figs
from rlv_igc.control import ObserverGains
from rlv_igc.control import ControllerGains

SEED = 20261213          # the project's recorded seed (tests/conftest.py)
obs = ObserverGains()    # Sect. 4: k1..k4 = 0.15, 0.2, 0.35, 0.01
ctl = ControllerGains()  # Sect. 4: K1o, K2o, K1i, K2i, p = 0.04, 0.01, 0.2, 0.01, 0.8
K_OBS = (obs.k1, obs.k2, obs.k3, obs.k4)


def show(key, data):
    """Glue the figure of a figure function's result for the captioned figure
    below (and do not display it here)."""
    glue(key, data["figure"], display=False)
    plt.close(data["figure"])

# %% [markdown]
# ## Lemma 1
#
# For the extremal equation $\dot V=-cV^a$ the bound is attained:
# $V^{1-a}(t)=V_0^{1-a}-c(1-a)t$.

# %% tags=["nbval-check-output"]
Table(["V0", "c, V^(1-a)/s", "a", "Lemma 1 bound T, s"],
      [[4.0, 1.0, 0.5, theory.lemma1_time_bound(4.0, 1.0, 0.5)],
       [3.0, 0.7, 0.6, round(theory.lemma1_time_bound(3.0, 0.7, 0.6), 6)]])

# %% [markdown]
# ## Lemma 2: the reconstructed conditions (15)
#
# Printed (after repair): $k_1>\sqrt{2\delta_2}$, $k_2>2\delta_1$,
# $k_3>\max(k_3^\Omega,k_3^\Psi)$, $k_4>\max(k_4^\Omega,k_4^\Psi)$ with
#
# * $k_3^\Omega = 3\delta_2 + 2\delta_2^2/k_1^2$ (as printed)
# * $k_3^\Psi = \dfrac{9(k_1\delta_1)^2}{16k_2(k_2-2\delta_1)} + \dfrac{k_1^2\delta_1-4k_1^2k_2+2k_2\delta_2}{2(k_2-2\delta_1)}$ (as printed)
# * $k_4^\Omega = \dfrac{(1.5k_1^2k_2+3k_2\delta_2)^2}{k_1^2k_3-2\delta_2^2-3k_1^2\delta_2} + 2k_2^2 + 1.5k_2\delta_1$ (OCR printed the fraction twice)
# * $k_4^\Psi = \dfrac{\alpha_1}{\alpha_2(k_2-2\delta_1)} + \dfrac{k_2\delta_1(8k_2+\delta_1)}{4(k_2-2\delta_1)}$ (printed "$k_2\delta(\dots)$")
# * $\alpha_1 = 9(k_1\delta_1)^2(k_2+0.5\delta_1)^2/16$ (printed /4 and /16k₂² in two fragments)
# * $\alpha_2 = k_2(k_3+2k_1^2-\delta_2) - (2k_3+0.5k_1^2)\delta_1 - 9(k_1\delta_1)^2/(16k_2)$
#
# **How the damaged terms were settled.** The text of [41] was not available to us, so each
# bound was re-derived from the Moreno–Osorio Lyapunov function (Moreno & Osorio, CDC 2008;
# IEEE TAC 2012) extended to vectors,
# $V=\xi^T(P\otimes I_m)\xi$, $\xi=[x_1/\|x_1\|^{1/2};\,x_1;\,x_2]$,
# $P=\tfrac12\begin{bmatrix}4k_3+k_1^2&k_1k_2&-k_1\\k_1k_2&2k_4+k_2^2&-k_2\\-k_1&-k_2&2\end{bmatrix}$.
# For every admissible disturbance
# $\dot V\le-\|x_1\|^{-1/2}\zeta^T\Omega\zeta-\zeta^T\Psi\zeta$, $\zeta=[\|x_1\|^{1/2},\|x_1\|,\|x_2\|]$,
# and each printed bound is one positive-definiteness boundary of $\Omega$ or $\Psi$
# (checked symbolically with sympy in `tests/test_theory.py`). The condition
# $k_1>\sqrt{2\delta_2}$ is printed but not needed by this derivation; `check_lemma2`
# reports the printed verdict (`satisfied`) and the derived one (`certificate`).

# %% tags=["nbval-check-output"]
d2_pure = theory.paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
r = theory.check_lemma2(*K_OBS, 0.0, d2_pure)
r0 = theory.check_lemma2(*K_OBS)
display(Table(["paper observer gains: delta1, 1/s", "delta2, rad/s^3",
               *(f"{k} condition" for k in r.conditions), "(15) satisfied",
               "certificate"],
              [[0, f"{d2:.3e}" if d2 else 0, *c.conditions.values(), c.satisfied,
                c.certificate] for d2, c in ((d2_pure, r), (0, r0))]))
Table(["bound of (15)", f"delta2 = {d2_pure:.3e} rad/s^3", "delta = 0",
       "printed gain (Sect. 4)"],
      [[k, round(v, 5), round(r0.bounds[k], 5),
        f"{k[:2]} = {getattr(obs, k[:2])}" if k[0] == "k" else "-"]
       for k, v in r.bounds.items()])

# %% [markdown]
# The paper's observer gains fail the $k_4$ condition **even without disturbance**: at $\delta=0$
# (15) reduces to Moreno–Osorio's $4k_3k_4>(8k_3+9k_1^2)k_2^2$, here $0.014<0.120$.
#
# A gain set that does satisfy (15) with disturbances, and its decay constants
# ($\dot V\le-\gamma_1V^{1/2}-\gamma_2V$):

# %% tags=["nbval-check-output"]
G, D = LEMMA2_DEMO_GAINS, LEMMA2_DEMO_DELTA
rg = theory.check_lemma2(*G, *D)
g1, g2 = theory.lemma2_decay(*G, *D)
Table(["gains k1..k4", "delta1, 1/s", "delta2, rad/s^3", "(15) satisfied",
       "certificate", "gamma1, V^(1/2)/s", "gamma2, 1/s"],
      [[", ".join(str(k) for k in G), *D, rg.satisfied, rg.certificate,
        round(g1, 5), round(g2, 5)]])

# %% [markdown]
# ### Sampled verification of Lemma 2
#
# $10^5$ states with $\|x_1\|,\|x_2\|$ log-uniform in $[10^{-8},10^4]$ and random directions in
# $\mathbb R^3$ (a quarter with $x_2\parallel x_1$, where the Cauchy–Schwarz steps are tight).
# $\dot V$ is affine in $(\Delta_1,\Delta_2)$, so its maximum over all admissible disturbances is
# exact: $\dot V(0)+\delta_1\|x_1\|\|\nabla_{x_1}V\|+\delta_2\|\nabla_{x_2}V\|$.
# The last line breaks the $k_3$ condition ($k_3<\delta_2$): counter-examples appear.

# %% tags=["nbval-check-output"]
rng = np.random.default_rng(SEED)
rows = []
for g, d in [(G, D), (K_OBS, (0.0, d2_pure)), ((1.0, 1.0, 0.2, 4.0), (0.0, 1.0))]:
    s = lyapunov.verify_lemma2_samples(rng, *g, *d, n=100_000)
    rows.append([", ".join(str(k) for k in g), *(float("%.3g" % v) for v in d),
                 s["V_positive"], s["worst_below_bound"], s["n_worst_positive"] > 0,
                 s["max_worst_over_sqrtV"] < 0])
Table(["gains k1..k4", "delta1, 1/s", "delta2, rad/s^3", "V > 0",
       "worst Vdot <= bound", "some worst Vdot > 0", "max worst Vdot/sqrt(V) < 0"],
      rows)

# %% [markdown]
# For the paper's gains the Moreno–Osorio $V$ still decreases on every sample: (15) is
# *sufficient, not necessary*. This is numerical evidence, not a proof; the paper gives none.
#
# ## Theorem 1: P, Q and the decay constant
#
# In the coordinates (36), $V=(k_2+\tfrac12k_1^2)\|z_1\|^2+\|z_2\|^2-k_1z_1^Tz_2$, so
# $P=\begin{bmatrix}k_2+k_1^2/2&-k_1/2\\-k_1/2&1\end{bmatrix}$. Exactly (derived, sympy-checked),
# $\dot V=\|z_1\|^{\frac{p-1}{p}}\big[-k_1p(k_2+k_1^2)\|z_1\|^2+2k_1^2p\|z_1\|s-k_1\|z_2\|^2+k_1(1-p)s^2\big]$,
# $s=n^Tz_2$, hence (42) $\dot V\le-p\|z_1\|^{\frac{p-1}{p}}\tilde z^TQ\tilde z$ with
# $Q=\begin{bmatrix}k_1(k_2+k_1^2)&-k_1^2\\-k_1^2&k_1\end{bmatrix}$ (the printed Q has a stray column separator),
# tight for $x_2\parallel x_1$. With $\|z_1\|\le\|Z\|$ and $\|Z\|^2\ge V/\lambda_{\max}(P)$:
#
# $$\dot V\le-cV^{\frac{3p-1}{2p}},\qquad c=\frac{p\,\lambda_{\min}(Q)}{\lambda_{\max}(P)^{(3p-1)/(2p)}} .$$
#
# (47) with $\theta_{1,2}=0$ is valid but smaller; the printed (48) has lost its minus sign and the
# factor $p$ and has $\lambda_{\min}(P)\lambda_{\min}(P)$; read literally it is not a valid constant.

# %% tags=["nbval-check-output"]
rows = []
for name, k1, k2, p in [
    ("outer", ctl.K1o, ctl.K2o, ctl.p),
    ("inner", ctl.K1i, ctl.K2i, ctl.p),
    ("k1=0.01, k2=1, p=0.55", 0.01, 1.0, 0.55),
]:
    t = theory.check_theorem1(k1, k2, p)
    cb = theory.theorem1_best_c(k1, k2, p)
    rows.append([name, t.P_pd, t.Q_pd, round(t.a, 4),
                 " ".join(f"{v:.6g}" for v in np.round(t.eig_P, 6)),
                 " ".join(f"{v:.8g}" for v in np.round(t.eig_Q, 8)),
                 *(f"{c:.4e}" for c in (t.c, t.c_eq47, t.c_eq48_printed, cb))])
Table(["gains", "P > 0", "Q > 0", "a", "eig P", "eig Q", "c", "c (47)",
       "c (48) printed", "best c of V"], rows)

# %% tags=["nbval-check-output"]
rng = np.random.default_rng(SEED)
k1, k2, p = 0.01, 1.0, 0.55
t = theory.check_theorem1(k1, k2, p)
ok = lyapunov.verify_theorem1_samples(rng, k1, k2, p, n=100_000)
bad = lyapunov.verify_theorem1_samples(rng, k1, k2, p, n=100_000, c=t.c_eq48_printed)
Table(["constant c tested", "V > 0", "Vdot <= (42)", "tightness of (42)",
       "violations of Vdot <= -c V^a", "counter-examples found"],
      [[name, d["V_positive"], d["below_eq42"], round(d["tightness_eq42"], 6),
        d["n_violations"], d["n_violations"] > 0]
       for name, d in (("proved c", ok), ("printed (48)", bad))])

# %% [markdown]
# ## Applied to Sect. 4: the admissible region of the observer gains
#
# The observer error (27) is (14) with $\Delta_1=0$ ($\delta_1=0$) and $\Delta_2=-\dot{\Delta F_2}$.
# With $\Delta D_i=[1+\sin(\pi t/125)+\sin(\pi t/250)]\cdot10^2$ ft·lbf, $\max|\dot{\Delta D_i}|=1.2\pi$
# ft·lbf/s at $t=0$, so $\delta_2=\|I^{-1}[1,1,1]^T\|\,1.2\pi$. For $I_{true}=1.3I$ the gyroscopic terms
# cancel and $\Delta F_2=I^{-1}[\Delta D/1.3-(0.3/1.3)M]$: the inertia part needs a bound on
# $\|I^{-1}\dot M\|$ that the paper does not give; we state **assumed** envelopes of 1°/s³ and 5°/s³.

# %% tags=["nbval-check-output"]
rows = []
for f, J, label in [
    (0.0, 0.0, "dD only"),
    (0.3, math.radians(1.0), "+30% I, J = 1 deg/s^3 (assumed)"),
    (0.3, math.radians(5.0), "+30% I, J = 5 deg/s^3 (assumed)"),
]:
    d2 = theory.paper_observer_delta2(load_vehicle().inertia, f, J)["delta2"]
    r = theory.check_lemma2(*K_OBS, 0.0, d2)
    fx = theory.lemma2_gain_fixes(*K_OBS, 0.0, d2)
    sc = (
        None
        if fx["scale_interval"] is None
        else tuple(round(v, 4) for v in fx["scale_interval"])
    )
    rows.append([label, f"{d2:.3e}", r.satisfied,
                 ", ".join(k for k, v in r.conditions.items() if not v),
                 f"{fx['k4_min']:.4f}", sc,
                 tuple(round(v, 4) for v in fx["suggested"])])
Table(["disturbance", "delta2", "(15) satisfied", "failing", "k4 min",
       "scale interval", "suggested gains"], rows)

# %% [markdown]
# The region of $(\delta_1, \delta_2)$ where the observer gains satisfy (15) is
# drawn in {numref}`fig-theory-admissible`.

# %%
region = figs.fig_admissible_region(delta1_max=0.1, delta2_max=0.06, n=81)
show("admissible", region)

# %% [markdown]
# ```{glue:figure} admissible
# :name: fig-theory-admissible
#
# **Where the observer gains satisfy Lemma 2's conditions (15).** Over the
# disturbance bounds $\delta_1$ (1/s) and $\delta_2$ (rad/s³), green where
# all of (15) hold and red where one fails; the black curve is where the
# $k_4$ condition holds with equality. Left: the paper's gains $k_1..k_4$
# (Sect. 4); right: the same with $k_4$ raised to 1.1 times the smallest value
# that satisfies (15) at the $\Delta D$-only point. The markers are the
# $\delta_2$ of the paper's $\Delta D$ alone and with the +30 % inertia error
# under an assumed jerk envelope of 5°/s³ (see the table above). The paper draws no such region; (15) is
# our reconstruction of the printed conditions (errata).
# ```

# %% tags=["nbval-check-output"]
Table(["observer gains", "k4", "admissible anywhere", "admissible at the dD point"],
      [["paper", obs.k4, bool(region["paper"]["satisfied"].any()),
        bool(region["paper"]["satisfied"][0, 0])],
       ["repaired", "%.4f" % region["gains_repaired"][3],
        bool(region["repaired"]["satisfied"].any()),
        bool(region["repaired"]["satisfied"][0, 0])]])

# %% [markdown]
# Although uncertified, the paper's observer gains do make the error system (27) converge in
# simulation (pointwise worst disturbance with the pure-ΔD δ₂; implicit Euler, see below):

# %% tags=["nbval-check-output"]
x1, x2 = lyapunov.sample_states(np.random.default_rng(SEED), 6, log10_range=(-3, -1))
sim = lyapunov.simulate_lemma2(
    x1, x2, *K_OBS, 0.0, d2_pure, disturbance="worst_V", h=1e-2, t_final=80.0
)
Table(["all settled", "settling times, s", "Lemma 1 bound available"],
      [[bool(np.all(np.isfinite(sim.t_settle))),
        ", ".join(f"{t:.1f}" for t in sim.t_settle),
        bool(np.all(np.isfinite(
            lyapunov.lemma2_time_bound(x1, x2, *K_OBS, 0.0, d2_pure)[0])))]])

# %% [markdown]
# ## Simulations: finite time, V and V̇ along trajectories, measured time vs bound
#
# Both systems are non-Lipschitz at $x_1=0$ ((14) is even discontinuous there). We integrate with
# the implicit (backward) Euler scheme, solved in closed form: the implicit equation for $x_1^+$ is
# radial, $x_1^+=r\,b/\|b\|$ with a scalar $r$ (a quadratic in $r^{1/2}$ for (14), a monotone
# log-convex equation solved by Newton in $\log r$ for (16)). At $x_1^+=0$ the unit vector
# $x_1/\|x_1\|$ takes the value in the unit ball that makes the step consistent (Filippov), so the
# discrete state reaches the origin without chattering. Disturbances are explicit (start of step).
# The settling time is read at $V\le10^{-12}V_0$ ((14)) and $V\le10^{-14}V_0$ ((16)).
# Lemma 2 runs use gains (2, 2, 5, 30), $\delta=(0.2,0.5)$ and the pointwise worst disturbance.
#
# The traces of $V$ and $\dot V$ are in {numref}`fig-theory-traces`.

# %%
traces = figs.fig_lyapunov_traces(np.random.default_rng(SEED), n_states=8)
show("traces", traces)

# %% [markdown]
# ```{glue:figure} traces
# :name: fig-theory-traces
#
# **The Lyapunov functions along simulated trajectories, from eight random
# initial states.** Top: $V$; bottom: $-\dot V$ (both log scale) against
# time (s). Left: Lemma 2's system (14) with the gains (2, 2, 5, 30) under
# the pointwise worst disturbance $\delta$ = (0.2, 0.5); right: Theorem 1's
# system (16) with $k_1 = k_2 = 1$, $p$ = 0.8; both by implicit Euler. $V$ falls to zero in finite time. The
# paper has no such figure.
# ```

# %% tags=["nbval-check-output"]
lem2, thm1 = traces["lemma2"], traces["theorem1"]
Table(["system", "V non-increasing", "all settled"],
      [["Lemma 2",
        bool(np.all(np.diff(lem2["V"], axis=0) <= 1e-12 * lem2["V"][:-1] + 1e-30)),
        bool(np.all(np.isfinite(lem2["t_settle"])))],
       ["Theorem 1", bool(np.all(np.diff(thm1["V"], axis=0) <= 0)),
        bool(np.all(np.isfinite(thm1["t_settle"])))]])

# %% [markdown]
# {numref}`fig-theory-settling` sets the measured settling times against the
# bounds.

# %%
st = figs.fig_settling_vs_bound(np.random.default_rng(SEED), n_states=16)
show("settling", st)

# %% [markdown]
# ```{glue:figure} settling
# :name: fig-theory-settling
#
# **Measured settling times against the bounds of Lemma 1, from sixteen random
# initial states** (log–log, s). Left: system (14) against Lemma 1's bound
# with $a$ = 1/2 (circles) and the sharper bound that keeps the
# $-\gamma_2V$ term (triangles). Right: system (16) with $p$ = 0.8 against the
# bound with the proved constant $c$ (circles) and with the sharpest constant
# of the same $V$ (triangles). Points below the dashed diagonal keep to their
# bound. The paper has no such figure.
# ```

# %% tags=["nbval-check-output"]
l2, t1 = st["lemma2"], st["theorem1"]
Table(["system", "bound", "all measured below the bound", "max measured / bound"],
      [[system, name, bool(np.all(d["measured"] <= d[key])),
        fmt % np.max(d["measured"] / d[key])]
       for system, d, fmt, bounds in (
           ("Lemma 2", l2, "%.1e", (("Lemma 1", "bound"), ("sharp", "bound_sharp"))),
           ("Theorem 1", t1, "%.2f", (("proved c", "bound"), ("best c", "bound_best"))))
       for name, key in bounds])

# %% [markdown]
# ## Remark 3: smoothness is lost at p = 1/2
#
# Measurable statement: $\dot x_2=-k_2p\|x_1\|^{2(p-1)}x_1$ has norm $k_2p\|x_1\|^{2p-1}$. For $p>\tfrac12$
# it is Hölder-continuous (exponent $2p-1$): along a trajectory crossing $x_1=0$ the largest one-step
# change of $\dot x_2$ shrinks like $h^{2p-1}$, so $x_2$ (the integral part of the control) is $C^1$ in
# time. At $p=\tfrac12$, $\dot x_2=-\tfrac{k_2}{2}x_1/\|x_1\|$ jumps by $k_2$ at every crossing, whatever $h$.
# (For every $p<1$ the term $\|x_1\|^{p-1}x_1$ itself has an unbounded Jacobian at 0, so "smooth" in
# Remark 3 means a continuous $\dot x_2$.)
#
# The jumps are measured in {numref}`fig-theory-remark3`.

# %%
rm = figs.fig_remark3()
show("remark3", rm)

# %% [markdown]
# ```{glue:figure} remark3
# :name: fig-theory-remark3
#
# **Remark 3: the largest one-step change of $\dot x_2$ along a trajectory
# that crosses $x_1 = 0$, against the integration step $h$ (s), log–log.**
# For $p$ = 1/2 (circles) the change does not shrink with $h$ (slope near 0):
# $\dot x_2$ jumps. For $p$ = 0.8 (squares) it shrinks like $h^{2p-1}$. The
# slopes are in the legend. The paper states Remark 3 without a figure.
# ```

# %% tags=["nbval-check-output"]
Table(["p", "slope of the largest change against h", "2p-1",
       "jump of x2_dot across 0 at eps=1e-9"],
      [["1/2", "%.2f" % abs(rm["slope_p05"]), 0,
        "%.3f" % lyapunov.remark3_jump(1.0, 0.5, 1e-9)],
       ["0.8", "%.1f" % rm["slope_p08"], 0.6,
        "%.1e" % lyapunov.remark3_jump(1.0, 0.8, 1e-9)]])

# %% [markdown]
# ## The controller gains and Theorem 1
#
# Theorem 1 only needs $k_1,k_2>0$ and $\tfrac12<p<1$, which the paper's gains satisfy. What it says
# about convergence *time* (Lemma 1, $a=(3p-1)/(2p)=0.875$), for attitude errors of 1° and 5°
# (outer loop, $x_2(0)=0$) and rate errors of 1°/s and 5°/s (inner loop), against the simulated (16):

# %% tags=["nbval-check-output"]
rows = []
for name, k1, k2, unit in [
    ("outer", ctl.K1o, ctl.K2o, "deg"),
    ("inner", ctl.K1i, ctl.K2i, "deg/s"),
]:
    for deg in (1.0, 5.0):
        x0 = [[math.radians(deg), 0.0, 0.0]]
        T = lyapunov.theorem1_time_bound(x0, [[0.0, 0.0, 0.0]], k1, k2, ctl.p)[0]
        Tb = lyapunov.theorem1_time_bound(
            x0, [[0.0, 0.0, 0.0]], k1, k2, ctl.p, best=True
        )[0]
        sim = lyapunov.simulate_theorem1(
            x0, [[0.0, 0.0, 0.0]], k1, k2, ctl.p, h=0.01, t_final=300.0
        )
        rows.append([name, f"{deg:.0f} {unit}", f"{T:.0f}", f"{Tb:.0f}",
                     f"{sim.t_settle[0]:.1f}"])
Table(["loop", "initial error", "bound with the proved c, s",
       "bound with the best c, s", "simulated settling, s"], rows)

# %% [markdown]
# ## Verdict
#
# * **Observer gains** $k=(0.15,0.2,0.35,0.01)$: **not justified by Lemma 2.** The $k_4$ condition
#   fails for every $(\delta_1,\delta_2)$, including $\delta=0$ ($k_4>0.0858$ needed); with an
#   inertia-error envelope of 5°/s³ the condition $k_1>\sqrt{2\delta_2}$ fails as well. The same
#   Lyapunov function nevertheless decreases on all sampled states for the pure-$\Delta D$ $\delta_2$,
#   and the simulated observer error converges: (15) is sufficient, not necessary.
#   Justified alternatives: $k_4\ge0.0858$ (e.g. 0.094) with $k_1..k_3$ kept; or $k_2\le0.068$; a uniform
#   scaling of all four gains works only for $s\in(0.030,0.124)$ and only for the pure-$\Delta D$ case.
# * **Controller gains** $(0.04,0.01,0.2,0.01,p=0.8)$: **justified by Theorem 1** (finite time), but the
#   Lemma 1 bound with the proved constant (6–9·10³ s for 1–5°) exceeds the whole entry, and even the
#   sharpest constant of the same $V$ gives 130–180 s; the simulated outer loop needs ≈ 90–130 s to
#   settle (under-damped, $K_1^2<4K_2$). Finite-time, but slow for attitude tracking.
