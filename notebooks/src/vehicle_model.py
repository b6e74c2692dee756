# %% [markdown]
# # The vehicle model and its provenance
#
# The paper's X-33 aerodynamic database is not public. {py:mod}`rlv_igc` ships a
# documented public surrogate (`rlv_igc/data/vehicle.toml`): Betts' Space
# Shuttle lift and drag (*Practical Methods for Optimal Control*, 2nd ed.,
# sect. 6.1), with its mass and reference area, the paper's inertia
# (Sect. 4), and a **surrogate** moment model whose signs follow the physics.
# Every number in the data file carries its source or the word *surrogate*
# with a reason; the table below is read from the file itself.
#
# The lift and drag coefficients, with $\hat\alpha$ in degrees, are
#
# $$C_L = a_0 + a_1\hat\alpha,\qquad C_D = b_0 + b_1\hat\alpha + b_2\hat\alpha^2 ,$$
#
# and the translational motion follows eqs. (1)–(6) over a spherical, rotating
# Earth (see the errata page for the corrected forms).

# %% tags=["hide-input"]
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import display
from myst_nb import glue
from rlv_igc.vehicle import (EXPECTED_UNITS, effector_sources, load_vehicle,
                             realistic_vehicle)
from rlv_igc.vehicle.wingedcone import SOURCE as WC_SOURCE, TRANSCRIPTIONS
from rlv_igc.figures import Table
from rlv_igc.figures import model as fm

vehicle = load_vehicle()


def show(key, fig):
    """Glue a figure for the captioned figure below (and do not display it here)."""
    glue(key, fig, display=False)
    plt.close(fig)

# %% tags=["nbval-check-output"]
FIELDS = {"mass": "mass.mass", "S": "geometry.S", "b": "geometry.b", "c": "geometry.c",
          "Ixx": "inertia.Ixx", "Iyy": "inertia.Iyy", "Izz": "inertia.Izz",
          "Ixz": "inertia.Ixz", "R_E": "earth.R_E", "mu": "earth.mu",
          "Omega": "earth.Omega"}
Table(["quantity", "value", "unit"],
      [[k, f"{getattr(vehicle, k):.6g}", EXPECTED_UNITS[f]] for k, f in FIELDS.items()])

# %% [markdown]
# ## Sources of every number

# %%
Table(["field", "source"], sorted(vehicle.sources.items()))

# %% [markdown]
# ## Aerodynamic coefficients
#
# Betts' polynomials depend on $\alpha$ only, so the curves of
# {numref}`fig-model-aero` hold at every Mach number; the maximum of $L/D$ is
# found on the polynomials themselves, not on the plotted 0.5° grid.

# %%
aero = fm.aero_data(vehicle)
show("aero", fm.draw_aero(aero))

# %% [markdown]
# ```{glue:figure} aero
# :name: fig-model-aero
#
# **Lift, drag and lift-to-drag ratio of the surrogate vehicle against the
# angle of attack.** $C_L$, $C_D$ and $L/D$ of Betts' Space Shuttle
# polynomials (`rlv_igc/data/vehicle.toml`) on a 0.5° grid of $\alpha$ (deg).
# *What differs from the paper:* the paper flies the X-33, whose
# aerodynamic database is not public; these are the shuttle's coefficients,
# which depend on $\alpha$ only (no Mach dependence).
# ```

# %% tags=["nbval-check-output"]
Table(["max L/D", "at alpha, deg", "Mach dependence"],
      [[f"{aero['max_L_over_D']:.4f}", f"{aero['alpha_max_LD_deg']:.1f}",
        aero["mach_dependent"]]])

# %% [markdown]
# ## Path-constraint limits
#
# Heat rate (Betts' formula and limit), dynamic pressure and normal load.
# Where no public source fixes a limit, the data file says *surrogate* and why.

# %% tags=["nbval-check-output"]
Table(["path quantity", "limit", "unit", "formula"],
      [[r["name"], f"{r['limit']:.1f}", r["unit"], f"`{r['formula']}`"]
       for r in fm.limits_data(vehicle)])

# %% [markdown]
# ## An open-loop glide from the paper's initial state
#
# Constant $\alpha$ = 30° and $\sigma$ = 60° from $h_0$ = 183.33 kft,
# $V_0$ = 17,147.04 ft/s, $\gamma_0$ = −0.30°. This is no guidance, only a
# check that the model flies through the corridor
# ({numref}`fig-model-glide`); the optimal trajectories are in the guidance
# chapter.

# %%
glide = fm.glide_data(vehicle)
show("glide", fm.draw_glide(glide))

# %% [markdown]
# ```{glue:figure} glide
# :name: fig-model-glide
#
# **An open-loop glide at constant $\alpha$ = 30° and $\sigma$ = 60° from the
# paper's initial state.** Top: altitude $h$ (kft), speed $V$ (ft/s) and
# flight-path angle $\gamma$ (deg) against time (s), integrated from eqs.
# (1)–(6). Bottom: heat rate (Btu/ft²/s), dynamic pressure (lbf/ft²) and
# normal load (g) along the glide, with the vehicle's limits dashed. The
# paper has no such figure: it is a check of the model, with no guidance.
# ```

# %% tags=["nbval-check-output"]
display(Table(["path quantity", "max along the glide", "limit"],
              [[name, f"{vals.max():.3f}", f"{lim:g}"]
               for name, (vals, lim) in glide["constraints"].items()]))
Table(["glide stopped by", "at t, s"], [[glide["stopped"], f"{glide['t'][-1]:.1f}"]])


# %% [markdown]
# ## The effectors of the realistic vehicle (beyond the paper)
#
# The vehicle above has ideal surfaces and a constant *surrogate*
# effectiveness matrix: in Sect. 4's flights no surface leaves ±2° of neutral
# (issue 19). {py:func}`rlv_igc.vehicle.realistic_vehicle` is the same
# vehicle (aerodynamics, mass, inertia, limits) with three sets of
# effector data:
#
# * the **moment tables** of NASA's winged cone in Mach and $\alpha$
#   (`rlv_igc/data/aero_deck_wingedcone.json`, built by
#   {py:mod}`rlv_igc.vehicle.wingedcone`), applied to this vehicle's
#   $S$, $b$, $c$ as non-dimensional coefficients;
# * second-order **hydraulic actuators** with position and rate limits
#   (`rlv_igc/data/actuators/hydraulic.toml`);
# * the Shuttle Orbiter's aft **reaction-control jets**
#   (`rlv_igc/data/rcs/orbiter_aft.toml`), with the pitch jets kept on to
#   Mach 1 (the schedule `"pitch_kept"`, a sensitivity: the paper's loop
#   does not fly the winged cone without jets, nor with the Orbiter's own
#   hand-overs; {doc}`../book/wingedcone_moments`).
#
# The table below is read from the data files' `source` fields through the
# loaders (nothing is retyped). [WC] stands for the deck's source,
# "{glue:text}`wc_source`", read from the two public transcriptions [A]
# {glue:text}`wc_a` and [B] {glue:text}`wc_b`. "Source, part surrogate" marks
# numbers of a source that are in part a *surrogate*'s: the winged cone has
# one elevon a side, one rudder and no body flap, so its derivatives are
# split over the eight surfaces of eq. (30); the jets' torques assume every
# jet of a direction fires at once. Every actuator number is a surrogate:
# we found no public RLV actuator data.

# %% tags=["remove-cell"]
glue("wc_source", WC_SOURCE, display=False)
glue("wc_a", TRANSCRIPTIONS["A"], display=False)
glue("wc_b", TRANSCRIPTIONS["B"], display=False)


def short(text):
    """A source with the deck's citation and its transcriptions as [WC], [A], [B]."""
    text = text.replace(WC_SOURCE, "[WC]")
    for key, value in TRANSCRIPTIONS.items():
        text = text.replace(f"[{key}] {value}", f"[{key}]")
    return text


# %% tags=["nbval-check-output"]
Table(["effector", "data", "file", "kind", "source"],
      [[r["effector"], f"`{r['data']}`", f"`{r['file']}`", r["kind"],
        short(r["source"])] for r in effector_sources()])

# %% [markdown]
# {numref}`fig-model-effectors` shows what these tables mean for the
# surfaces: the deflection of the six pitch surfaces that trims the pitching
# moment, and the moment the surfaces reach about each axis, against
# $\alpha$ over the deck's range (0–15°; the deck is held at its edge
# outside, and the entry flies $\alpha$ = 17–31°, so along a flight the
# tables give their 15° values).
# {py:func}`rlv_igc.vehicle.trim_and_authority` computes both.

# %%
realistic = realistic_vehicle()
authority = fm.effector_authority_data(realistic, reference=vehicle)
show("effectors", fm.draw_effector_authority(authority))

# %% tags=["remove-cell"]
k10 = int(np.argmin(np.abs(authority["mach"] - 10.0)))
wc, sg = authority["vehicle"], authority["reference"]
glue("trim_min", float(np.min(wc["delta_trim_deg"])), display=False)
glue("trim_max", float(np.max(wc["delta_trim_deg"])), display=False)
glue("trim_sg_max", float(np.max(np.abs(sg["delta_trim_deg"]))), display=False)
ratio = sg["reach_rad_s2"][k10] / wc["reach_rad_s2"][k10]
glue("reach_ratio_min", float(np.min(ratio)), display=False)
glue("reach_ratio_max", float(np.max(ratio)), display=False)
glue("auth_qbar", authority["qbar"], display=False)

# %% [markdown]
# ```{glue:figure} effectors
# :name: fig-model-effectors
#
# **Trim and authority of the realistic vehicle's surfaces (solid) against
# the surrogate's (dotted).** (a) The common deflection of the six pitch
# surfaces (elevons and body flaps, deg, positive trailing edge down) that
# zeroes the pitching moment, against $\alpha$ (deg), at four Mach numbers;
# black lines: the ±40° travel. The winged cone trims between
# {glue:text}`trim_min:.1f`° and {glue:text}`trim_max:.1f`° over the deck,
# the surrogate within ±{glue:text}`trim_sg_max:.1f`°. (b) The moment the
# eight surfaces reach about each axis on its weaker side (the others free,
# no trim held), as the angular acceleration about the nominal inertia, at
# Mach 10 and {glue:text}`auth_qbar:g` lbf/ft²; wide pale lines: the jets'
# torque limits. The surrogate reaches {glue:text}`reach_ratio_min:.0f` to
# {glue:text}`reach_ratio_max:.0f` times more. *What differs from the paper:*
# the paper's X-33 derivatives are not public; these are the winged cone's
# (NASA TM-102610), and the jets are beyond the paper.
# ```

# %% tags=["nbval-check-output"]
rows = []
for i, m in enumerate(authority["mach"]):
    r = wc["reach_rad_s2"][i]
    rows.append([f"{m:g}", f"{wc['delta_trim_deg'][i].min():.1f} .. "
                 f"{wc['delta_trim_deg'][i].max():.1f}", bool(wc["trimmable"][i].all()),
                 *(f"{r[:, ax].min():.2f} .. {r[:, ax].max():.2f}" for ax in range(3))])
display(Table(["Mach", "pitch trim over alpha 0-15 deg, deg", "trimmable everywhere",
               "roll reach, rad/s^2", "pitch reach, rad/s^2", "yaw reach, rad/s^2"],
              rows))
a = realistic.actuators
display(Table(["surface", "position limits, deg", "rate limit, deg/s",
               "natural frequency, rad/s", "damping"],
              [[name, f"{np.rad2deg(lo):g} .. {np.rad2deg(hi):g}", f"{np.rad2deg(r):g}",
                f"{w:g}", f"{z:g}"]
               for name, lo, hi, r, w, z in zip(realistic.surfaces, realistic.delta_min,
                                                realistic.delta_max, a.rate_limit,
                                                a.natural_frequency, a.damping)]))
jets = realistic.rcs
Table(["jets", "roll", "pitch", "yaw"],
      [["torque limit, ft*lbf", *(f"{v:,.0f}" for v in jets.torque_limit)],
       ["the same about the nominal I, rad/s^2",
        *(f"{v:.3f}" for v in wc["jets_rad_s2"])],
       ["flown while q-bar below, lbf/ft^2", *(f"{v:g}" for v in jets.qbar_handover)],
       ["flown while Mach above", *(f"{v:g}" for v in jets.mach_handover)]])
