# %% [markdown]
# # Control allocation (34): attainable, saturated and failed surfaces
#
# The moment law is linear in the eight deflections,
# $\mathbf M = \Lambda\mathbf C_B + \Lambda\mathbf B\,\boldsymbol\delta$ (33),
# and (34) picks, among the deflections within ±40° that minimise the moment
# error $(\Lambda\mathbf B\boldsymbol\delta - \mathbf m)^T W_M(\Lambda\mathbf B\boldsymbol\delta - \mathbf m)$,
# $\mathbf m = \mathbf M - \Lambda\mathbf C_B$, the one of least effort
# $\boldsymbol\delta^T W_\delta\boldsymbol\delta$ ($W_\delta = I_8$, $W_M = I_3$, Sect. 4).
#
# Two solvers share one signature: `allocate_cvxpy`, the reference (stage 1,
# then stage 2 on the stage-1 optimum), and `allocate_active_set`, Härkegård's
# sequential least squares (CDC 2002), compiled with numba for the 5 ms loop.
# The 3×8 effectiveness matrix is our **surrogate** (the X-33 derivatives are
# not public): symmetric elevons and body flaps pitch, differential elevons
# roll, rudders yaw with some roll coupling.

# %% tags=["hide-input"]
import numpy as np
import matplotlib.pyplot as plt
from myst_nb import glue
from rlv_igc.vehicle import load_vehicle, realistic_vehicle
from rlv_igc.allocation.sweeps import named_sweep, rate_limited_sequence_data
from rlv_igc.figures import Table
from rlv_igc.figures import allocation as fa

vehicle = load_vehicle()


def show(key, fig):
    """Glue a figure for the captioned figure below (and do not display it here)."""
    glue(key, fig, display=False)
    plt.close(fig)

# %% tags=["nbval-check-output"]
# B: moment-coefficient derivatives, in 1e-4 per deg (deg: the unit of the plots below)
B = np.deg2rad(vehicle.moments.B) * 1e4
Table(["surface", "roll C_l, 1e-4/deg", "pitch C_m, 1e-4/deg", "yaw C_n, 1e-4/deg"],
      [[name, *(f"{B[k, j]:.3f}" for k in range(3))]
       for j, name in enumerate(vehicle.surfaces)])

# %% [markdown]
# ## A pitch-moment sweep
#
# From zero to 1.5 times the reach (dashed line), at $\bar q$ = 100 lbf/ft²,
# $\alpha$ = 30°. The **reach** along an axis is the largest moment on that
# axis that the surfaces can produce *with the other two components zero*:
# the linear program $\max t$ s.t. $\Lambda\mathbf B\boldsymbol\delta = t\,\mathbf e$,
# $\boldsymbol\delta$ within the limits ({py:func}`rlv_igc.allocation.attainable_moment`).
# It includes the cross-axis coupling of $\Lambda\mathbf B$: a surface that
# rolls and yaws at once counts only as far as the others can cancel its yaw.
# Below the reach the moment is met exactly with the least effort; above it
# the surfaces saturate and the residual grows ({numref}`fig-allocation-pitch`).

# %%
pitch = named_sweep(vehicle, "pitch")
show("pitch", fa.draw_allocation_sweep(pitch))

# %% [markdown]
# ```{glue:figure} pitch
# :name: fig-allocation-pitch
#
# **Allocation (34) of a growing pitch moment.** Left: the deflections of the
# eight surfaces (deg) chosen by the active-set solver (coloured lines) and by
# the cvxpy reference (dotted black) against the commanded pitch moment (10³
# ft·lbf), at $\bar q$ = 100 lbf/ft² and $\alpha$ = 30°. Right: the moment
# residual $\|\Lambda\mathbf B\boldsymbol\delta-\mathbf m\|$ (10³ ft·lbf). The
# dashed line is the reach. *What differs from the paper:* the paper shows no
# sweep; the effectiveness matrix is our surrogate, not the X-33's.
# ```

# %% tags=["nbval-check-output"]
statuses = sorted(set(pitch["status"]))
Table(["reach, ft*lbf", "pitch axis alone, ft*lbf",
       *(f"{s}, sweep points" for s in statuses),
       "active set vs cvxpy, max |difference| < 1e-6 rad"],
      [[f"{pitch['reach']:.4g}", f"{pitch['reach_uncoupled']:.4g}",
        *(pitch["status"].count(s) for s in statuses), pitch["max_difference"] < 1e-6]])

# %% [markdown]
# ## Roll with the right outboard elevon lost
#
# A lost surface is held at 0 and the others take its share, the
# reconfiguration the paper motivates (Sect. 1). The reach shrinks. Roll
# is where the coupling matters: the elevons that roll also yaw (and the
# rudders that yaw also roll), so the coupled reach lies well below the sum
# of what each surface gives on the roll axis alone, given beside it
# ({numref}`fig-allocation-roll-reo-lost`).

# %%
roll = named_sweep(vehicle, "roll")
roll_failed = named_sweep(vehicle, "roll-REO-lost")
show("roll_failed",
     fa.draw_allocation_sweep(roll_failed, title="Roll moment, REO lost"))

# %% [markdown]
# ```{glue:figure} roll_failed
# :name: fig-allocation-roll-reo-lost
#
# **Allocation (34) of a growing roll moment with the right outboard elevon
# (REO) lost**, held at 0°. Panels and lines as in
# {numref}`fig-allocation-pitch`; the other seven surfaces take the REO's
# share up to the reduced reach (dashed). The paper has no such figure.
# ```

# %% tags=["nbval-check-output"]
status = list(zip(roll_failed["status"], roll_failed["moment"]))
lost = [
    all(s == "ATTAINED" for s, m in status if m < 0.99 * roll_failed["reach"]),
    all(s == "SATURATED" for s, m in status if m > 1.01 * roll_failed["reach"]),
    bool(np.all(roll_failed["delta_as"][:, 1] == 0.0)),
]
Table(["surfaces", "roll reach, ft*lbf", "roll axis alone, ft*lbf",
       "below the reach all met", "above it all saturated", "REO stays at 0",
       "active set vs cvxpy < 1e-6 rad"],
      [[name, f"{d['reach']:.4g}", f"{d['reach_uncoupled']:.4g}", *checks,
        d["max_difference"] < 1e-6]
       for name, d, checks in (("all", roll, ["-"] * 3),
                               ("REO lost", roll_failed, lost))])

# %% [markdown]
# ## Yaw with the left rudder stuck at +10°
#
# A stuck surface's moment moves to the right-hand side; the others cancel it
# where they can ({numref}`fig-allocation-yaw-lr-stuck`). Cancelling the stuck
# rudder's roll costs the other surfaces much of their yaw authority: the
# coupled reach is about half the one-axis sum.

# %%
yaw_stuck = named_sweep(vehicle, "yaw-LR-stuck-10deg")
show("yaw_stuck",
     fa.draw_allocation_sweep(yaw_stuck, title="Yaw moment, LR stuck at +10 deg"))

# %% [markdown]
# ```{glue:figure} yaw_stuck
# :name: fig-allocation-yaw-lr-stuck
#
# **Allocation (34) of a growing yaw moment with the left rudder (LR) stuck at
# +10°.** Panels and lines as in {numref}`fig-allocation-pitch`; the stuck
# rudder's moment is moved to the right-hand side and the other surfaces
# cancel it where they can. The paper has no such figure.
# ```

# %% tags=["nbval-check-output"]
Table(["yaw reach, ft*lbf", "yaw axis alone, ft*lbf", "LR held at 10 deg",
       "active set vs cvxpy < 1e-6 rad"],
      [[f"{yaw_stuck['reach']:.4g}", f"{yaw_stuck['reach_uncoupled']:.4g}",
        bool(np.allclose(np.rad2deg(yaw_stuck["delta_as"][:, 7]), 10.0)),
        yaw_stuck["max_difference"] < 1e-6]])

# %% [markdown]
# The three sweeps side by side: the reach with the coupling, against the sum of
# what each surface gives on that axis alone.

# %% tags=["nbval-check-output"]
SWEEPS = {"pitch": pitch, "roll": roll, "roll, REO lost": roll_failed,
          "yaw, LR stuck at +10 deg": yaw_stuck}
Table(["sweep", "reach, ft*lbf", "one-axis sum, ft*lbf", "reach / sum"],
      [[name, f"{d['reach']:.4g}", f"{d['reach_uncoupled']:.4g}",
        f"{d['reach'] / d['reach_uncoupled']:.2f}"] for name, d in SWEEPS.items()])

# %% [markdown]
# ## Rate-limited allocation, and the jets as extra effectors (beyond the paper)
#
# With actuators in the loop ({doc}`vehicle_model`, *The effectors*) a
# surface moves at most its rate limit times the 5 ms sample. The allocator
# therefore solves (34) on the box of one sample, the limits (31)
# intersected with $\boldsymbol\delta_{\rm prev} \pm \dot\delta_{\max}\Delta t$
# ({py:func}`rlv_igc.allocation.rate_limited_box`; Härkegård 2003, ch. 5,
# QCAT's rate-limited `umin`/`umax`). The sequence below is on the realistic
# vehicle ({py:func}`rlv_igc.vehicle.realistic_vehicle`: the winged cone's
# tables at $\bar q$ = {glue:text}`rl_qbar:g` lbf/ft², Mach {glue:text}`rl_mach:g`,
# $\alpha$ = {glue:text}`rl_alpha:g`°, its deck's edge). It starts
# from the pitch trim, {glue:text}`rl_trim:.1f`° on the six pitch surfaces. At
# the first sample the demand steps to {glue:text}`rl_roll_x:g` times the
# trimmed roll reach ({glue:text}`rl_reach:,.0f` ft·lbf, pitch held at its trim)
# and to a pitch moment of {glue:text}`rl_pitch:,.0f` ft·lbf, and holds.
# Sample by sample the elevons and rudders run at their 20°/s and the flaps
# at their 5°/s bound, until the elevons meet the −40° position limit.
# With the jets ({py:func}`rlv_igc.allocation.augment_with_jets`; at this
# $\bar q$ the roll jets are handed over, the pitch and yaw jets fly) the
# pitch demand is met from the first sample and the yaw the elevons couple
# in is cancelled. The roll, which only the surfaces give here, grows at the
# elevons' rate limit in both, and faster with the jets, because the rudders
# then roll instead of cancelling the elevons' yaw
# ({numref}`fig-allocation-rate-limited`).

# %%
realistic = realistic_vehicle()
seq = rate_limited_sequence_data(realistic)
seq_jets = rate_limited_sequence_data(realistic, jets=True)
show("rate_limited", fa.draw_rate_limited_sequence(seq, seq_jets))

# %% tags=["remove-cell"]
for key, value in {"rl_qbar": 100.0, "rl_mach": 10.0, "rl_alpha": 15.0,
                   "rl_trim": float(np.rad2deg(seq["delta_trim"][0])),
                   "rl_roll_x": 1.5, "rl_reach": seq["roll_reach"],
                   "rl_pitch": float(seq["demand"][1]),
                   "rl_n": int(seq["t"].size), "rl_dt_ms": 1e3 * seq["dt"],
                   "rl_box_fast": float(np.rad2deg(seq["rate_limit"][0] * seq["dt"])),
                   "rl_box_flap": float(np.rad2deg(seq["rate_limit"][4] * seq["dt"])),
                   }.items():
    glue(key, value, display=False)

# %% [markdown]
# ```{glue:figure} rate_limited
# :name: fig-allocation-rate-limited
#
# **Rate-limited allocation (34), {glue:text}`rl_n:d` samples of
# {glue:text}`rl_dt_ms:g` ms on the realistic vehicle.** (a) The deflections
# of the active set (coloured) and of the cvxpy reference (dotted black),
# surfaces alone, and the −40° limit. Each sample's box is
# $\boldsymbol\delta_{\rm prev} \pm \dot\delta_{\max}\Delta t$
# ({glue:text}`rl_box_fast:g`° for the elevons and rudders,
# {glue:text}`rl_box_flap:g`° for the flaps) within ±40°: the straight
# segments are surfaces at their rate bound, the flat ones at a position
# limit or at rest. (b) The total
# moment about each axis (base moment included) against the demand (dashed):
# the surfaces alone (thin) and with the jets (wide pale). (c) The jets'
# throttles. *What differs from the paper:* the paper's surfaces are ideal
# and its vehicle has no jets; this figure is beyond the paper.
# ```

# %% tags=["nbval-check-output"]
Table(["effectors", "samples", "with a surface at its rate bound",
       "with a surface at its position limit", "active set vs cvxpy < 1e-6 rad",
       "cvxpy refusals", "roll at the end, ft*lbf", "pitch at the end, ft*lbf",
       "|yaw| at the end, ft*lbf"],
      [[name, d["t"].size, int((d["at_rate"] > 0).sum()),
        int((d["at_position"] > 0).sum()), d["max_difference"] < 1e-6,
        d["cvx_refusals"], f"{d['moment'][-1, 0]:,.0f}", f"{d['moment'][-1, 1]:,.0f}",
        f"{abs(d['moment'][-1, 2]):,.0f}"]
       for name, d in (("surfaces", seq), ("surfaces and jets", seq_jets))])
