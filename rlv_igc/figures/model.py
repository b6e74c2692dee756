"""Figures of the vehicle model: aero curves, path limits, an open-loop glide.

Each ``*_data`` function returns plain arrays computed by the package's
physics functions; each ``draw_*`` function draws that data with
matplotlib (imported lazily) and returns the figure. :func:`write_model`
writes everything to a directory (``python -m rlv_igc model --out DIR``).

Examples
--------
>>> from rlv_igc.vehicle import load_vehicle
>>> d = aero_data(load_vehicle(), alpha_deg=[0.0, 20.0, 40.0])
>>> [round(float(x), 3) for x in d["L_over_D"]]
[-2.636, 1.853, 1.165]
"""

from pathlib import Path

import numpy as np

from rlv_igc.outputs import write_json

from rlv_igc.vehicle.constraints import path_constraints
from rlv_igc.dynamics.translational import open_loop_glide
from rlv_igc.figures import _legend_below, styled

__all__ = ["aero_data", "limits_data", "glide_data", "draw_aero", "draw_glide", "write_model",
           "effector_authority_data", "draw_effector_authority"]

_LIMIT_INFO = {
    "heat_rate": ("Qdot = (c0 + c1 a + c2 a^2 + c3 a^3) {k} sqrt(rho) (V/{V_ref})^{n}", "Btu/ft^2/s",
                  "limits.heat_rate_max"),
    "dynamic_pressure": ("qbar = rho V^2 / 2", "lbf/ft^2", "limits.q_max"),
    "normal_load": ("n = (L cos(alpha) + D sin(alpha)) / (m g0)", "g", "limits.n_max"),
}


def aero_data(vehicle, alpha_deg=None, mach=10.0):
    """CL, CD and L/D against alpha (deg) at one Mach number, and the max-L/D point.

    Returns
    -------
    dict
        ``alpha_deg``, ``CL``, ``CD``, ``L_over_D`` (arrays), ``mach``;
        ``mach_dependent`` (False when the deck gives the same CL and CD at
        Mach 2 and 25, as Betts' polynomials do); ``alpha_max_LD_deg`` and
        ``max_L_over_D``, the maximum of L/D over 0-45 deg found by a bounded
        scalar search on the deck (not on the plotted grid).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> d = aero_data(load_vehicle())
    >>> round(d["alpha_max_LD_deg"], 2), round(d["max_L_over_D"], 4), d["mach_dependent"]
    (17.39, 1.8921, False)
    """
    from scipy.optimize import minimize_scalar

    a = np.linspace(0.0, 45.0, 91) if alpha_deg is None else np.asarray(alpha_deg, dtype=float)
    ar = np.deg2rad(a)
    CL = np.asarray(vehicle.aero.CL(ar, mach), dtype=float) * np.ones_like(a)
    CD = np.asarray(vehicle.aero.CD(ar, mach), dtype=float) * np.ones_like(a)

    def neg_ld(alpha_d):
        r = np.deg2rad(alpha_d)
        return -float(vehicle.aero.CL(r, mach)) / float(vehicle.aero.CD(r, mach))

    best = minimize_scalar(neg_ld, bounds=(0.0, 45.0), method="bounded", options={"xatol": 1e-8})
    probe = np.deg2rad(np.array([0.0, 20.0, 40.0]))
    mach_dependent = not all(
        np.allclose(np.asarray(f(probe, 2.0), dtype=float), np.asarray(f(probe, 25.0), dtype=float),
                    rtol=1e-12, atol=0.0)
        for f in (vehicle.aero.CL, vehicle.aero.CD))
    return {"alpha_deg": a, "CL": CL, "CD": CD, "L_over_D": CL / CD, "mach": float(mach),
            "mach_dependent": bool(mach_dependent), "alpha_max_LD_deg": float(best.x),
            "max_L_over_D": float(-best.fun)}


def _short(v):
    """``1e4`` for a power of ten >= 1000, else ``%g`` (display only)."""
    e = int(round(np.log10(v))) if v > 0 else 0
    return f"1e{e}" if e >= 3 and float(v) == 10.0**e else f"{v:g}"


def limits_data(vehicle):
    """The three path constraints: formula, limit, unit and source.

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> [r["limit"] for r in limits_data(load_vehicle())]
    [70.0, 400.0, 2.5]
    """
    limits = {"heat_rate": vehicle.heat_rate_max, "dynamic_pressure": vehicle.q_max, "normal_load": vehicle.n_max}
    hm = vehicle.heating
    rows = []
    for name, (formula, unit, key) in _LIMIT_INFO.items():
        formula = formula.format(k=f"{hm.k:g}", V_ref=_short(hm.V_ref), n=f"{hm.exponent:g}")
        rows.append({"name": name, "formula": formula, "limit": float(limits[name]), "unit": unit,
                     "source": vehicle.sources.get(key, "")})
    return rows


def glide_data(vehicle, alpha_deg=30.0, sigma_deg=60.0, t_final=2000.0, n_out=201):
    """An open-loop glide from the paper's initial state with its path constraints.

    Returns
    -------
    dict
        The result of :func:`rlv_igc.dynamics.open_loop_glide` plus
        ``constraints``: name -> (values (n,), limit).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> g = glide_data(load_vehicle(), t_final=10.0, n_out=3)
    >>> round(float(g["constraints"]["dynamic_pressure"][0][0]), 1)
    157.8
    """
    g = open_loop_glide(vehicle, alpha=np.deg2rad(alpha_deg), sigma=np.deg2rad(sigma_deg),
                        t_final=t_final, n_out=n_out)
    pc = path_constraints(g["x"][0], g["x"][3], g["alpha"], vehicle)
    g["constraints"] = {k: (np.asarray(v, dtype=float), float(lim)) for k, (v, lim) in pc.items()}
    return g


@styled
def draw_aero(data):
    """Plot CL, CD and L/D against alpha; returns the figure."""
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(8.5, 3.2), constrained_layout=True)
    for ax, key, label in zip(axs, ("CL", "CD", "L_over_D"), ("$C_L$", "$C_D$", "$L/D$")):
        ax.plot(data["alpha_deg"], data[key])
        ax.set_xlabel(r"$\alpha$ (deg)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    # a deck without Mach dependence is not labelled with a Mach number
    where = f"Mach {data['mach']:g}" if data.get("mach_dependent", True) else "no Mach dependence"
    fig.suptitle(f"Aerodynamic coefficients ({where})")
    return fig


@styled
def draw_glide(g):
    """Plot the glide's altitude, speed, flight-path angle and path constraints."""
    import matplotlib.pyplot as plt

    t, x = g["t"], g["x"]
    fig, axs = plt.subplots(2, 3, figsize=(8.5, 5.4), constrained_layout=True)
    axs[0, 0].plot(t, x[0] / 1e3)
    axs[0, 0].set_ylabel("h (kft)")
    axs[0, 1].plot(t, x[3])
    axs[0, 1].set_ylabel("V (ft/s)")
    axs[0, 2].plot(t, np.rad2deg(x[4]))
    axs[0, 2].set_ylabel(r"$\gamma$ (deg)")
    units = {"heat_rate": "Btu/ft$^2$/s", "dynamic_pressure": "lbf/ft$^2$", "normal_load": "g"}
    for ax, (name, (vals, lim)) in zip(axs[1], g["constraints"].items()):
        ax.plot(t, vals)
        ax.axhline(lim, color="r", ls="--", label="limit")
        ax.set_ylabel(f"{name.replace('_', ' ')} ({units[name]})")
        ax.legend()
    for ax in axs.flat:
        ax.set_xlabel("t (s)")
        ax.grid(True, alpha=0.3)
    fig.suptitle(rf"Open-loop glide, $\alpha$ = {np.rad2deg(g['alpha']):.0f} deg, "
                 rf"$\sigma$ = {np.rad2deg(g['sigma']):.0f} deg (stopped: {g['stopped']})")
    return fig


def effector_authority_data(vehicle, reference=None, mach=(6.0, 10.0, 15.0, 20.0), qbar=150.0,
                            alpha_deg=None):
    """Pitch trim and moment reach of a vehicle's surfaces over alpha, and its jets' authority.

    :func:`rlv_igc.vehicle.trim_and_authority` on a grid of alpha at each
    Mach number (zero sideslip and rates), the reach as the angular
    acceleration it gives about the nominal inertia.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (e.g. :func:`rlv_igc.vehicle.realistic_vehicle`).
    reference : Vehicle, optional
        A second vehicle for comparison (e.g. the default surrogate), at the
        same points.
    mach : sequence of float
        Mach numbers.
    qbar : float
        Dynamic pressure of the reach, lbf/ft^2 (the trim does not depend on it).
    alpha_deg : array_like, optional
        Angles of attack, deg (default 0 to 15 by 0.5: the winged cone's deck).

    Returns
    -------
    dict
        ``alpha_deg`` (n,), ``mach`` (m,), ``qbar``; per vehicle key
        ("vehicle", "reference"): ``delta_trim_deg`` (m, n), ``trimmable``
        (m, n), ``reach_rad_s2`` (m, n, 3) (the smaller of the two sides of
        each axis, about the nominal inertia), ``jets_rad_s2`` (3,) or None
        (the jets' torque limits about the nominal inertia);
        ``limits_deg`` (the pitch surfaces' travel).
    """
    from rlv_igc.vehicle import trim_and_authority

    a = np.arange(0.0, 15.0 + 1e-9, 0.5) if alpha_deg is None else np.asarray(alpha_deg, float)
    out = {"alpha_deg": a, "mach": np.asarray(mach, float), "qbar": float(qbar),
           "limits_deg": (float(np.rad2deg(np.max(vehicle.delta_min[:6]))),
                          float(np.rad2deg(np.min(vehicle.delta_max[:6]))))}
    for key, v in (("vehicle", vehicle), ("reference", reference)):
        if v is None:
            continue
        inertia = np.array([v.Ixx, v.Iyy, v.Izz])
        trim, ok, reach = [], [], []
        for m in out["mach"]:
            au = trim_and_authority(v, np.deg2rad(a), np.full(a.size, m), np.full(a.size, qbar),
                                    trimmed=False)
            trim.append(au.delta_trim_deg)
            ok.append(au.trimmable)
            side = np.minimum(au.reach_max - au.M_base, au.M_base - au.reach_min)
            reach.append(side / inertia)
        jets = None if v.rcs is None else np.asarray(v.rcs.torque_limit, float) / inertia
        out[key] = {"delta_trim_deg": np.array(trim), "trimmable": np.array(ok),
                    "reach_rad_s2": np.array(reach), "jets_rad_s2": jets}
    return out


@styled
def draw_effector_authority(data):
    """Trim deflection against alpha per Mach (left) and the reach about each axis (right)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(8.5, 4.6), layout="constrained")
    v, r = data["vehicle"], data.get("reference")
    a = data["alpha_deg"]
    for i, m in enumerate(data["mach"]):
        c = plt.cm.viridis(i / max(1, len(data["mach"]) - 1))
        ax[0].plot(a, v["delta_trim_deg"][i], color=c, lw=1.3, label=f"Mach {m:g}")
        if r is not None:
            ax[0].plot(a, r["delta_trim_deg"][i], color=c, lw=0.8, ls=":")
    for lim in data["limits_deg"]:
        ax[0].axhline(lim, color="k", lw=0.9)
    ax[0].set_xlabel(r"angle of attack $\alpha$ (deg)")
    ax[0].set_ylabel("pitch-trim deflection (deg)")
    ax[0].set_title("(a) trim of the six pitch surfaces", loc="left", fontsize=9)
    k = int(np.argmin(np.abs(data["mach"] - 10.0)))
    colors = ("#2166ac", "#b2182b", "#1b7837")
    for i, (lab, c) in enumerate(zip(("roll", "pitch", "yaw"), colors)):
        ax[1].semilogy(a, v["reach_rad_s2"][k, :, i], color=c, lw=1.3, label=f"{lab}, surfaces")
        if r is not None:
            ax[1].semilogy(a, r["reach_rad_s2"][k, :, i], color=c, lw=0.8, ls=":")
        if v["jets_rad_s2"] is not None:
            ax[1].axhline(v["jets_rad_s2"][i], color=c, lw=2.4, alpha=0.35, label=f"{lab}, jets")
    if r is not None:
        for a_ in ax:
            a_.plot([], [], color="0.4", lw=0.8, ls=":", label="surrogate (dotted)")
    ax[1].set_ylim(0.05, 200.0)
    ax[1].set_xlabel(r"angle of attack $\alpha$ (deg)")
    ax[1].set_ylabel(r"reach (rad/s$^2$, nominal $I$)")
    ax[1].set_title(f"(b) reach at Mach {data['mach'][k]:g}, {data['qbar']:g} lbf/ft$^2$",
                    loc="left", fontsize=9)
    _legend_below(fig, ax, ncol=4)
    for x in ax:
        x.grid(True, alpha=0.3)
    return fig


@styled
def write_model(out_dir, vehicle, alpha_deg=30.0, sigma_deg=60.0, t_final=2000.0, fmt="png"):
    """Write the model figures and tables to ``out_dir``.

    Files: ``aero.FMT``, ``glide.FMT`` (``fmt`` png at 150 dpi, svg or
    pdf), ``path_limits.json`` (strict JSON), ``path_limits.md``,
    ``glide.csv`` (units in its column names).

    Returns
    -------
    dict of name -> Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    fig = draw_aero(aero_data(vehicle))
    paths["aero"] = out / f"aero.{fmt}"
    fig.savefig(paths["aero"], dpi=150)
    plt.close(fig)

    g = glide_data(vehicle, alpha_deg, sigma_deg, t_final)
    fig = draw_glide(g)
    paths["glide"] = out / f"glide.{fmt}"
    fig.savefig(paths["glide"], dpi=150)
    plt.close(fig)

    cols = [g["t"], g["x"][0], np.rad2deg(g["x"][1]), np.rad2deg(g["x"][2]), g["x"][3],
            np.rad2deg(g["x"][4]), np.rad2deg(g["x"][5])] + [v for v, _ in g["constraints"].values()]
    paths["glide_csv"] = out / "glide.csv"
    np.savetxt(paths["glide_csv"], np.column_stack(cols), delimiter=",", fmt="%.8g",
               header="t_s,h_ft,lon_deg,lat_deg,V_ftps,gamma_deg,chi_deg,heat_rate_btu_ft2_s,qbar_psf,n_g",
               comments="")

    rows = limits_data(vehicle)
    for r in rows:
        r["max_on_glide"] = float(np.max(g["constraints"][r["name"]][0]))
    paths["limits_json"] = out / "path_limits.json"
    write_json(paths["limits_json"], rows, indent=1)
    lines = ["| constraint | formula | limit | unit | max on glide | source |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['name']} | `{r['formula']}` | {r['limit']:g} | {r['unit']} | {r['max_on_glide']:.4g} | "
              f"{r['source']} |" for r in rows]
    paths["limits_md"] = out / "path_limits.md"
    paths["limits_md"].write_text("\n".join(lines) + "\n")
    return paths
