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
from rlv_igc.vehicle import EXPECTED_UNITS, load_vehicle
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
