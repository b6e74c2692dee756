"""Figures of the off-line reentry trajectory (Sect. 3.1, Step 1).

:func:`trajectory_data` turns a GPM solution into plain arrays on a dense
grid (degrees for angles; path constraints from
:mod:`rlv_igc.vehicle.constraints`); :func:`draw_trajectory` draws them (matplotlib
imported lazily) and returns the figure; :func:`write_trajectory` writes
``trajectory.npz``, ``summary.json`` and the plots to a directory (the
``python -m rlv_igc trajectory`` subcommand).

Examples
--------
>>> SUMMARY_KEYS[:3]
('tf', 'cost', 'status')
"""

import json
from pathlib import Path

import numpy as np

from rlv_igc.vehicle.constraints import path_constraints
from rlv_igc.dynamics import GUIDANCE_CONTROL_NAMES, GUIDANCE_STATE_NAMES
from rlv_igc.guidance.io import save_solution
from rlv_igc.guidance.offline import dense_trajectory
from rlv_igc.outputs import write_json
from rlv_igc.figures import styled

__all__ = ["SUMMARY_KEYS", "TRAJECTORY_UNITS", "trajectory_data", "summary_data", "draw_trajectory", "write_trajectory"]

#: Keys of ``summary.json`` always present.
SUMMARY_KEYS = ("tf", "cost", "status", "success", "iterations", "solve_time_s", "mesh_history",
                "final_latitude_deg", "taem", "cost_name")

_DEG = ("lon", "lat", "gamma", "chi", "alpha", "sigma")


def trajectory_data(solution, vehicle, dt=1.0):
    """Dense-grid arrays of a reentry solution for plotting and saving.

    Parameters
    ----------
    solution : gpm.Solution
        Of :func:`rlv_igc.guidance.reentry_ocp`.
    vehicle : Vehicle
    dt : float, optional
        Grid spacing, s (at most; default 1 s).

    Returns
    -------
    dict
        ``t`` (n,), ``x`` (n, 8), ``u`` (n, 2) in internal units, plus
        ``deg`` (dict of state name -> degrees), ``path`` (name ->
        (values, limit)) and ``nodes_t`` (collocation times).
    """
    t, x, u = dense_trajectory(solution, dt)
    deg = {n: np.rad2deg(x[:, i]) for i, n in enumerate(GUIDANCE_STATE_NAMES) if n in _DEG}
    pc = path_constraints(x[:, 0], x[:, 3], x[:, 6], vehicle)
    return {"t": t, "x": x, "u": u, "deg": deg, "u_deg_s": np.rad2deg(u),
            "path": {k: (np.asarray(v, dtype=float), float(lim)) for k, (v, lim) in pc.items()},
            "nodes_t": solution.t[solution.is_lg]}


def summary_data(solution, taem_name, cost_name):
    """The ``summary.json`` record of a solve (plain numbers, degrees).

    Examples
    --------
    >>> class S:  # a stand-in with the attributes read
    ...     tf, cost, status, success, xf = 700.0, 0.19, "Solve_Succeeded", True, np.zeros(8)
    ...     stats = {"total_iterations": 40, "solve_time_s": 1.5}
    ...     mesh_history = [{"segments": 10, "iterations": 20}]
    >>> d = summary_data(S(), "original", "min_final_latitude")
    >>> d["iterations"], d["status"], d["final_latitude_deg"]
    (40, 'Solve_Succeeded', 0.0)
    """
    st = solution.stats
    return {
        "tf": float(solution.tf), "cost": float(solution.cost), "status": str(solution.status),
        "success": bool(solution.success),
        "iterations": int(st.get("total_iterations", st.get("iterations", -1))),
        "solve_time_s": float(st.get("solve_time_s", st.get("wall_time", float("nan")))),
        "mesh_history": [{k: (v if not isinstance(v, np.generic) else v.item()) for k, v in h.items()}
                         for h in solution.mesh_history],
        "final_latitude_deg": float(np.rad2deg(solution.xf[2])),
        "taem": taem_name, "cost_name": cost_name,
    }


@styled
def draw_trajectory(data, title=""):
    """Plot states, controls and path constraints; returns the figure."""
    import matplotlib.pyplot as plt

    t, x, d = data["t"], data["x"], data["deg"]
    fig, ax = plt.subplots(3, 3, figsize=(8.5, 8))
    ax = ax.ravel()
    ax[0].plot(t, x[:, 0] / 1e3)
    ax[0].set_ylabel("h, kft")
    ax[1].plot(t, x[:, 3])
    ax[1].set_ylabel("V, ft/s")
    ax[2].plot(d["lon"], d["lat"])
    ax[2].set_xlabel("longitude, deg")
    ax[2].set_ylabel("latitude, deg")
    ax[3].plot(t, d["gamma"])
    ax[3].set_ylabel("gamma, deg")
    ax[4].plot(t, d["alpha"], label="alpha")
    ax[4].plot(t, d["sigma"], label="sigma")
    ax[4].set_ylabel("attitude, deg")
    ax[4].legend()
    ax[5].plot(t, data["u_deg_s"][:, 0], label="alpha_dot")
    ax[5].plot(t, data["u_deg_s"][:, 1], label="sigma_dot")
    ax[5].set_ylabel("virtual control, deg/s")
    ax[5].legend()
    units = {"heat_rate": "Btu/ft^2/s", "dynamic_pressure": "lbf/ft^2", "normal_load": "g"}
    for a, (k, (val, lim)) in zip(ax[6:], data["path"].items()):
        a.plot(t, val)
        a.axhline(lim, color="r", ls="--", label="limit")
        a.set_ylabel(f"{k}, {units[k]}")
        a.legend()
    for a in ax:
        a.grid(True, alpha=0.3)
    for a in ax[3:]:
        a.set_xlabel("t, s") if a is not ax[2] else None
    fig.suptitle(title)
    fig.tight_layout()
    return fig


#: Units of ``trajectory.npz`` (its ``units`` entry, JSON).
TRAJECTORY_UNITS = {"t": "s", "x": dict(zip(GUIDANCE_STATE_NAMES, ("ft", "rad", "rad", "ft/s", "rad", "rad", "rad",
                                                                "rad"))),
                    "u": dict(zip(GUIDANCE_CONTROL_NAMES, ("rad/s", "rad/s")))}


@styled
def write_trajectory(out_dir, solution, vehicle, taem_name, cost_name, dt=1.0, extra=None, fmt="png"):
    """Write ``trajectory.npz``, ``solution.npz``, ``summary.json`` and ``trajectory.FMT``.

    ``trajectory.npz`` holds ``t`` (n,), ``x`` (n, 8), ``u`` (n, 2) on a
    ``dt`` grid, the state and control names and ``units`` (JSON,
    :data:`TRAJECTORY_UNITS`); ``solution.npz`` the whole GPM solution
    (:func:`rlv_igc.guidance.save_solution`, loads back bit for bit);
    ``summary.json`` is strict JSON. ``extra`` (a dict) is merged into the
    summary (e.g. the feasibility check of
    :func:`rlv_igc.guidance.feasibility.check_feasibility`). ``fmt`` is the
    plot's format: png (150 dpi), svg or pdf.

    Returns
    -------
    dict
        Name -> path written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = trajectory_data(solution, vehicle, dt)
    paths = {"trajectory": out / "trajectory.npz", "solution": out / "solution.npz", "summary": out / "summary.json",
             "plot": out / f"trajectory.{fmt}"}
    np.savez(paths["trajectory"], t=data["t"], x=data["x"], u=data["u"],
             state_names=np.array(GUIDANCE_STATE_NAMES), control_names=np.array(GUIDANCE_CONTROL_NAMES),
             units=np.array(json.dumps(TRAJECTORY_UNITS)))
    save_solution(paths["solution"], solution, vehicle)
    summary = {**summary_data(solution, taem_name, cost_name), **(extra or {})}
    write_json(paths["summary"], summary)
    import matplotlib.pyplot as plt
    fig = draw_trajectory(data, f"Step-1 reentry trajectory, TAEM {taem_name}, cost {cost_name}"
                          f" ({solution.status})")
    fig.savefig(paths["plot"], dpi=150)
    plt.close(fig)
    return paths
