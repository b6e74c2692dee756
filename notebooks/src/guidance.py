# %% [markdown]
# # The off-line reentry trajectory (Step 1 of Sect. 3.1)
#
# The paper's trajectory problem on the project's own Gauss pseudospectral solver
# ({py:mod}`rlv_igc.gpm`), built from the vehicle by {py:func}`rlv_igc.guidance.reentry_ocp`:
#
# * augmented state $x = [h, \lambda, \phi_{lat}, V, \gamma, \chi, \alpha, \sigma]$, virtual
#   control $u = [\dot\alpha, \dot\sigma]$ (bounded), eqs. (1)–(6) plus $\dot\alpha = u_1$, $\dot\sigma = u_2$;
# * path constraints: heat rate, dynamic pressure, normal load with the vehicle's limits;
# * initial state of Sect. 4 (with the initial attitude of errata G2), TAEM interfaces of
#   Sect. 4: original (80,000 ft, 2,500 ft/s, −5°) and retarget (80,000 ft, 2,000 ft/s, −6°);
# * cost: the paper's "minimizing final latitude", $J = \mathrm{lat}(t_f) + w_u \int (u/u_{max})^2 dt$
#   with $w_u = 10^{-3}$ (errata G1; `cost=` selects the alternatives).
#
# The solver validates against Betts' published shuttle optimum in `tests/test_betts.py`.

# %% tags=["hide-input"]
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import display
from myst_nb import glue
from rlv_igc.vehicle import load_vehicle
from rlv_igc import guidance as G
from rlv_igc.guidance import check_feasibility
from rlv_igc.figures import Table
from rlv_igc.figures import guidance as fg

vehicle = load_vehicle()
solutions = {name: G.solve_offline(vehicle, name) for name in ("original", "retarget")}


def show(key, fig):
    """Glue a figure for the captioned figure below (and do not display it here)."""
    glue(key, fig, display=False)
    plt.close(fig)

# %% [markdown]
# ## Convergence and the optimum

# %% tags=["nbval-check-output"]
x0 = G.augmented_initial_state(vehicle=vehicle)
display(Table(["initial attitude: alpha0, deg", "sigma0, deg"],
              [[f"{np.rad2deg(x0[6]):.1f}", f"{np.rad2deg(x0[7]):.1f}"]]))
Table(["TAEM interface", "status", "t_f, s", "final latitude, deg",
       "final longitude, deg", "mesh converged"],
      [[name, sol.status, f"{sol.tf:.1f}", f"{np.rad2deg(sol.xf[2]):.2f}",
        f"{np.rad2deg(sol.xf[1]):.2f}", sol.mesh_converged]
       for name, sol in solutions.items()])

# %% [markdown]
# ## Dynamic feasibility (item 4)
#
# Eqs. (1)–(6) re-integrated by `scipy.integrate.solve_ivp` (DOP853, rtol 1e-10) under the
# interpolated optimal $\alpha(t)$, $\sigma(t)$; the miss at $t_f$ against eq. (35)
# (30 ft, 3 ft/s, 0.1°) and the largest path-constraint values on a 0.5 s grid. The path
# constraints are imposed at the collocation points; between them the hp refinement
# splits every segment whose interpolated constraint exceeds its limit by more than
# `G.PATH_TOL` = 0.1 % (`gpm.path_violations`; without it the normal load bulged to
# 2.516 g between two active nodes 10 s apart).

# %% tags=["nbval-check-output"]
reports = {
    name: check_feasibility(sol, vehicle, G.taem_interface(name))
    for name, sol in solutions.items()
}
display(Table(
    ["TAEM interface", "miss h < 1 ft", "miss V < 0.1 ft/s", "miss gamma < 0.001 deg",
     "inside eq. (35)"],
    [[name, r.miss_tf["h"] < 1.0, r.miss_tf["V"] < 0.1,
      np.rad2deg(r.miss_tf["gamma"]) < 1e-3, r.within_tolerance]
     for name, r in reports.items()]))
Table(["TAEM interface", "path quantity", "max / limit", "limit",
       "within 1 + PATH_TOL"],
      [[name, k, f"{val / lim:.2f}", f"{lim:g}", val <= (1 + G.PATH_TOL) * lim]
       for name, r in reports.items() for k, (val, lim, t) in r.path_max.items()])

# %% [markdown]
# ## The two trajectories
#
# {numref}`fig-guidance-original` and {numref}`fig-guidance-retarget` show the
# optimal trajectories to the two interfaces.

# %%
for name, sol in solutions.items():
    show(name, fg.draw_trajectory(fg.trajectory_data(sol, vehicle), f"TAEM {name}"))

# %% [markdown]
# ```{glue:figure} original
# :name: fig-guidance-original
#
# **The off-line optimal trajectory to the original TAEM interface** (80,000 ft,
# 2,500 ft/s, −5°), on a 1 s grid interpolated from the GPM solution. Top row:
# altitude $h$ (kft), speed $V$ (ft/s) and the ground track (longitude and
# latitude, deg). Middle row: flight-path angle $\gamma$, the attitude
# $\alpha$, $\sigma$ (deg) and the virtual controls $\dot\alpha$,
# $\dot\sigma$ (deg/s). Bottom row: heat rate (Btu/ft²/s), dynamic pressure
# (lbf/ft²) and normal load (g), with the limits dashed. *What differs from
# the paper:* the vehicle is Betts' shuttle, not the X-33, so the flight time
# and the attitude profile are those of our vehicle; the cost adds the
# control-effort term $w_u$ (errata G1).
# ```
#
# ```{glue:figure} retarget
# :name: fig-guidance-retarget
#
# **The off-line optimal trajectory to the retargeted TAEM interface** (80,000
# ft, 2,000 ft/s, −6°), in the panels of {numref}`fig-guidance-original`.
# *What differs from the paper:* as in {numref}`fig-guidance-original`.
# ```
#
# The retargeted interface (lower terminal speed) takes longer
# ({numref}`fig-guidance-retarget` against {numref}`fig-guidance-original`), as
# Sect. 4, Case 2 states (errata G4). The heat-rate and dynamic-pressure limits
# are active early; the vehicle banks right to turn from its north-east heading
# toward the equator.
