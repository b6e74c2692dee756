"""Pitch trim and moment authority of the eight surfaces along a flight (issue 19 sect. 3-4).

For samples of a flight (alpha, Mach, dynamic pressure; sideslip and rates
optional) and a vehicle's moment model (29)-(33), :func:`trim_and_authority`
gives

* the pitch-trim deflection: the one deflection ``d`` of the six pitch
  surfaces (REI, REO, LEI, LEO, RF, LF; rudders at 0) that zeroes the
  pitching moment, ``Cm_B + d sum_j B_mj = 0`` (deg, positive trailing edge
  down), and whether it lies within the travel;
* the reach about each axis: the largest and smallest total moment
  ``Lambda (C_B + B delta)`` over the box ``delta_min <= delta <= delta_max``,
  ``sum_j max(B_ij dmin_j, B_ij dmax_j)`` (ft*lbf), each axis on its own;
* the trimmed reach of roll and yaw: the same with the pitching moment held
  at zero (a linear programme per sample and sign, scipy's HiGHS); NaN where
  the box cannot trim pitch;
* with the moments an attitude controller demanded (``M_cmd`` of a
  closed-loop :class:`~rlv_igc.simulation.History`), the fraction of the
  surfaces' reach their share ``M_cmd - Lambda C_B`` uses, on its side.

All of it is the linear model the allocator works with; no actuator dynamics.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from rlv_igc.errors import DimensionError

__all__ = ["Authority", "trim_and_authority", "history_authority", "realised_moments"]

_PITCH_SURFACES = slice(0, 6)      # REI, REO, LEI, LEO, RF, LF


@dataclass(frozen=True)
class Authority:
    """What :func:`trim_and_authority` returns; arrays over the N samples.

    Attributes
    ----------
    delta_trim_deg : ndarray, shape (N,)
        Common deflection of the six pitch surfaces that trims pitch, deg (positive trailing
        edge down; NaN where their pitch effectiveness is zero).
    trimmable : ndarray of bool, shape (N,)
        ``delta_trim`` within the pitch surfaces' travel.
    M_base : ndarray, shape (N, 3)
        ``Lambda C_B`` (eq. 33), the moment with the surfaces at 0, ft*lbf.
    reach_max, reach_min : ndarray, shape (N, 3)
        Largest and smallest total moment about x, y, z over the deflection box, ft*lbf.
    trimmed_max, trimmed_min : ndarray, shape (N, 3)
        Same with the pitching moment held at zero (pitch column 0; NaN where no deflection in
        the box trims pitch, which can differ from ``trimmable``'s one common deflection).
    demand_use : ndarray, shape (N, 3) or None
        The surfaces' share of the demand, ``M_cmd - M_base``, over what they reach on
        that side (``reach_max - M_base`` or ``reach_min - M_base``): above 1, out of
        reach. None without a demand.
    """

    delta_trim_deg: np.ndarray
    trimmable: np.ndarray
    M_base: np.ndarray
    reach_max: np.ndarray
    reach_min: np.ndarray
    trimmed_max: np.ndarray
    trimmed_min: np.ndarray
    demand_use: object = None


def trim_and_authority(vehicle, alpha, mach, qbar, *, beta=None, omega=None, V=None, demand=None,
                       trimmed=True):
    """Pitch-trim deflection and moment reach of the surfaces along samples of a flight.

    Parameters
    ----------
    vehicle : Vehicle
        Its moment model (linear or tables), ``S``, ``delta_min``, ``delta_max`` are used.
    alpha, mach, qbar : array_like, shape (N,)
        Angle of attack (rad), Mach number, dynamic pressure (lbf/ft^2).
    beta : array_like, shape (N,), optional
        Sideslip, rad (default 0).
    omega : array_like, shape (N, 3), optional
        Body rates [p, q, r], rad/s (default 0: no damping moments).
    V : array_like, shape (N,), optional
        Air speed, ft/s (> 0): required with ``omega`` (the damping terms); unused without.
    demand : array_like, shape (N, 3), optional
        Moments demanded by the attitude controller, ft*lbf.
    trimmed : bool, optional
        Compute the trimmed reach (two linear programmes per axis and
        sample; default True). False leaves ``trimmed_max`` and
        ``trimmed_min`` NaN.

    Returns
    -------
    Authority

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> a = trim_and_authority(load_vehicle(), [np.deg2rad(30.0)], [10.0], [200.0])
    >>> round(float(a.delta_trim_deg[0]), 2)     # Cm_B = 0.04 - 0.1 (0.524) = -0.0124; sum B_m = -0.44 / rad
    -1.61
    """
    alpha = np.atleast_1d(np.asarray(alpha, dtype=float)).ravel()
    n = alpha.size

    def samples(name, v, shape):
        a = np.asarray(v, dtype=float)
        try:
            return np.broadcast_to(a, shape)
        except ValueError:
            raise DimensionError(f"{name} must have shape {shape} (one per alpha sample) or broadcast to "
                                 f"it; found {a.shape}") from None

    if omega is not None and V is None:
        raise ValueError("V (ft/s) is required with omega: the damping terms scale the rates by b/(2V), c/(2V)")
    mach, qbar = samples("mach", mach, (n,)), samples("qbar", qbar, (n,))
    beta = np.zeros(n) if beta is None else samples("beta", beta, (n,))
    omega = np.zeros((n, 3)) if omega is None else samples("omega", omega, (n, 3))
    V = np.full(n, 1e4) if V is None else samples("V", V, (n,))     # 1e4: unused without omega
    dmin, dmax = np.asarray(vehicle.delta_min, float), np.asarray(vehicle.delta_max, float)
    mm = vehicle.moments
    out = {k: np.full((n, 3), np.nan) for k in ("M_base", "reach_max", "reach_min", "trimmed_max", "trimmed_min")}
    d_trim = np.full(n, np.nan)
    trim_ok = np.zeros(n, dtype=bool)
    bounds = list(zip(dmin, dmax))
    for k in range(n):
        M0, LB = mm.allocation_terms(qbar[k], vehicle.S, alpha[k], beta[k], omega[k], V[k], mach[k])  # eq. (33)
        M0, LB = np.asarray(M0, float).ravel(), np.asarray(LB, float)
        out["M_base"][k] = M0
        hi, lo = np.maximum(LB * dmin, LB * dmax).sum(axis=1), np.minimum(LB * dmin, LB * dmax).sum(axis=1)
        out["reach_max"][k], out["reach_min"][k] = M0 + hi, M0 + lo
        bm = LB[1, _PITCH_SURFACES].sum()
        if bm != 0.0:
            d_trim[k] = -M0[1] / bm                            # M0_y + d sum_j (Lambda B)_yj = 0
            trim_ok[k] = dmin[_PITCH_SURFACES].max() <= d_trim[k] <= dmax[_PITCH_SURFACES].min()
        if not trimmed or not (out["reach_min"][k, 1] <= 0.0 <= out["reach_max"][k, 1]):
            continue                                           # the box cannot trim pitch
        for ax in (0, 2):
            for sign, key in ((1.0, "trimmed_max"), (-1.0, "trimmed_min")):
                r = linprog(-sign * LB[ax], A_eq=LB[1:2], b_eq=[-M0[1]], bounds=bounds, method="highs")
                if r.success:
                    out[key][k, ax] = M0[ax] + LB[ax] @ r.x
        out["trimmed_max"][k, 1] = out["trimmed_min"][k, 1] = 0.0
    use = None
    if demand is not None:
        # the surfaces' share (M_cmd - Lambda C_B) over what they reach on that side
        share = np.asarray(demand, dtype=float).reshape(n, 3) - out["M_base"]
        side = np.where(share >= 0.0, out["reach_max"], out["reach_min"]) - out["M_base"]
        with np.errstate(divide="ignore", invalid="ignore"):
            use = np.where(side != 0.0, share / side, np.where(share == 0.0, 0.0, np.inf))
    return Authority(np.rad2deg(d_trim), trim_ok, out["M_base"], out["reach_max"], out["reach_min"],
                     out["trimmed_max"], out["trimmed_min"], use)


def history_authority(history, vehicle, every=1):
    """:func:`trim_and_authority` along a closed-loop flight (a :class:`~rlv_igc.simulation.History`).

    Reads the channels ``h``, ``V`` (ft, ft/s; Mach from ``vehicle.atmosphere``), ``alpha``,
    ``beta`` (rad), ``p``, ``q``, ``r`` (rad/s), ``dynamic_pressure`` (lbf/ft^2) and ``M_cmd``
    (ft*lbf, the attitude controller's demand) of every ``every``-th sample.

    Returns
    -------
    t : ndarray
        The samples' times, s.
    authority : Authority
    """
    c = history.channels
    k = slice(None, None, int(every))
    mach = vehicle.atmosphere.mach(np.asarray(c["h"])[k], np.asarray(c["V"])[k])
    omega = np.column_stack([np.asarray(c[n])[k] for n in ("p", "q", "r")])
    return np.asarray(history.t)[k], trim_and_authority(
        vehicle, np.asarray(c["alpha"])[k], mach, np.asarray(c["dynamic_pressure"])[k],
        beta=np.asarray(c["beta"])[k], omega=omega, V=np.asarray(c["V"])[k], demand=np.asarray(c["M_cmd"])[k])


def realised_moments(history, vehicle, every=1, window=None):
    """The control moment the surfaces as flown and the jets give, along a closed-loop flight.

    ``Lambda C_B + (Lambda B) delta + M_rcs`` (eq. 33 with the surface
    positions ``delta`` of the truth, not the allocated ``delta_cmd``, plus
    the jets' torque): what the effectors realise, against ``M`` (the
    allocator's ``Lambda C_B + (Lambda B) delta_cmd`` plus the jets', what
    ideal surfaces would give) and ``M_cmd`` (the attitude law's demand).
    Reads the channels ``h``, ``V``, ``alpha``, ``beta``, ``p``, ``q``, ``r``,
    ``dynamic_pressure``, ``delta`` and, if recorded, ``M_rcs``.

    Parameters
    ----------
    history : History
        A closed-loop flight (:func:`rlv_igc.simulation.closed_loop.fly`).
    vehicle : Vehicle
        The flown vehicle (its moment model, ``S`` and atmosphere).
    every : int, optional
        Use every ``every``-th recorded sample.
    window : (float, float), optional
        Only the samples with ``window[0] <= t <= window[1]``, s.

    Returns
    -------
    t : ndarray, shape (N,)
        The samples' times, s.
    M : ndarray, shape (N, 3)
        The realised moment about x, y, z, ft*lbf.
    """
    c = history.channels
    k = np.arange(0, np.asarray(history.t).size, int(every))
    if window is not None:
        tt = np.asarray(history.t)[k]
        k = k[(tt >= window[0]) & (tt <= window[1])]
    t = np.asarray(history.t)[k]
    h, V = np.asarray(c["h"])[k], np.asarray(c["V"])[k]
    mach = vehicle.atmosphere.mach(h, V)
    alpha, beta = np.asarray(c["alpha"])[k], np.asarray(c["beta"])[k]
    qbar = np.asarray(c["dynamic_pressure"])[k]
    omega = np.column_stack([np.asarray(c[n])[k] for n in ("p", "q", "r")])
    delta = np.asarray(c["delta"])[k]
    M = np.zeros((t.size, 3)) if "M_rcs" not in c else np.array(np.asarray(c["M_rcs"])[k])
    mm = vehicle.moments
    table = getattr(mm, "table", None)
    if table is None:                         # the linear model: one sample at a time
        for i in range(t.size):
            M0, LB = mm.allocation_terms(qbar[i], vehicle.S, alpha[i], beta[i], omega[i], V[i],
                                         mach[i])                               # eq. (33)
            M[i] += np.asarray(M0, float).ravel() + np.asarray(LB, float) @ delta[i]
        return t, M
    # the tables, evaluated on all samples at once: C_B + B(alpha, Mach) delta, eq. (30)
    C = np.asarray(mm.base_coefficients(alpha, beta, omega.T, V, mach), float).T
    for row, axis in enumerate(("Cl", "Cm", "Cn")):
        for j, name in enumerate(vehicle.surfaces):
            C[:, row] += table.coefficient(f"{axis}_{name}", alpha, mach) * delta[:, j]
    M += qbar[:, None] * vehicle.S * np.array([mm.b, mm.c, mm.b]) * C           # eq. (29)
    return t, M
