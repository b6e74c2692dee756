"""What a flight's surfaces did: the ``actuator`` block of ``summary.json`` (beyond the paper).

:func:`actuator_summary` reads the record rows of a flight (the allocated
deflections ``delta_cmd``, the surface positions ``delta`` and the
per-sample peak rates ``delta_rate`` of
:data:`rlv_igc.simulation.fastloop.RECORD_FIELDS`) and the flown
vehicle's actuators (:mod:`rlv_igc.vehicle.actuators`).

Examples
--------
>>> import numpy as np
>>> from rlv_igc.vehicle import load_vehicle
>>> d = np.zeros((3, 8)); d[1, 0] = np.deg2rad(0.1)
>>> rate = np.vstack([np.zeros(8), np.abs(np.diff(d, axis=0)) / 0.005])   # as the loop records it
>>> s = actuator_summary(load_vehicle(), d, d, rate, 0.005)
>>> s["model"], round(s["peak_rate_deg_s"][0], 6), s["rate_limit_deg_s"][0]
('ideal', 20.0, None)
"""

import numpy as np

__all__ = ["actuator_summary", "rcs_summary", "RATE_LIMITED_RTOL", "JET_USED_RTOL", "JET_LIMIT_RTOL"]

#: A sample counts as rate-limited when its peak rate is within this fraction of the limit.
RATE_LIMITED_RTOL = 1e-9
#: A jet axis is in use above this fraction of its torque limit (the allocator's round-off below).
JET_USED_RTOL = 1e-6
#: ... and at its limit from this fraction of it on.
JET_LIMIT_RTOL = 1e-9


def _deg(a):
    return [float(v) for v in np.rad2deg(np.asarray(a, dtype=float))]


def actuator_summary(vehicle, delta_cmd, delta, delta_rate, dt):
    """The ``actuator`` block of a flight's summary: per-surface lists.

    Parameters
    ----------
    vehicle : Vehicle
        The flown (truth) vehicle: its ``actuators`` (None: ideal) and stops.
    delta_cmd, delta : ndarray, shape (n, 8)
        Allocated deflections and surface positions at every sample, rad.
    delta_rate : ndarray, shape (n, 8)
        Largest |rate| of each surface over each sample, rad/s (ideal
        surfaces: the jump of the allocated deflection from the last sample
        over ``dt``).
    dt : float
        Sample period, s.

    Returns
    -------
    dict
        ``model`` (``"ideal"`` or ``"second_order"``);
        ``natural_frequency_rad_s``, ``damping``, ``rate_limit_deg_s`` (8
        each; None for ideal surfaces); ``position_limit_deg`` (8 pairs
        ``[min, max]``); ``peak_rate_deg_s`` (8: the largest rate flown;
        for ideal surfaces the largest jump between samples over ``dt``,
        the rate an ideal surface is asked for); ``time_rate_limited_s`` (8: samples whose peak rate
        reached the limit times ``dt``; None for ideal surfaces);
        ``time_allocation_rate_limited_s`` (8: samples whose allocated
        deflection moved by the whole ``rate dt`` of its box times ``dt``;
        None for ideal surfaces);
        ``max_position_error_deg`` (8: largest ``|delta - delta_cmd|``).
    """
    act = vehicle.actuators
    d_cmd = np.asarray(delta_cmd, dtype=float).reshape(-1, 8)
    d = np.asarray(delta, dtype=float).reshape(-1, 8)
    rates = np.asarray(delta_rate, dtype=float).reshape(-1, 8)
    n = d_cmd.shape[0]
    out = {"model": "ideal" if act is None else "second_order",
           "position_limit_deg": [[lo, hi] for lo, hi in zip(_deg(vehicle.delta_min),
                                                             _deg(vehicle.delta_max))]}
    none = [None] * 8
    peak = rates.max(axis=0) if n else np.zeros(8)
    if act is None:
        out.update(natural_frequency_rad_s=none, damping=none, rate_limit_deg_s=none,
                   peak_rate_deg_s=_deg(peak), time_rate_limited_s=none,
                   time_allocation_rate_limited_s=none)
    else:
        R = np.asarray(act.rate_limit, dtype=float)
        limited = (rates >= (1.0 - RATE_LIMITED_RTOL) * R).sum(axis=0) if n else np.zeros(8)
        steps = np.abs(np.diff(d_cmd, axis=0))
        boxed = (steps >= (1.0 - RATE_LIMITED_RTOL) * R * dt).sum(axis=0) if n > 1 else np.zeros(8)
        out.update(natural_frequency_rad_s=[float(v) for v in act.natural_frequency],
                   damping=[float(v) for v in act.damping], rate_limit_deg_s=_deg(R),
                   peak_rate_deg_s=_deg(peak), time_rate_limited_s=[float(c * dt) for c in limited],
                   time_allocation_rate_limited_s=[float(c * dt) for c in boxed])
    out["max_position_error_deg"] = _deg(np.abs(d - d_cmd).max(axis=0)) if n else [0.0] * 8
    return out


def rcs_summary(vehicle, t, x, M_rcs, dt):
    """The ``rcs`` block of a flight's summary: what the jets did (beyond the paper).

    Parameters
    ----------
    vehicle : Vehicle
        The nominal vehicle (its ``rcs``, whose hand-overs the allocator
        applies at its own q̄ and Mach).
    t : ndarray, shape (n,)
        Sample times, s.
    x : ndarray, shape (n, 12)
        Truth state at every sample (the hand-over times use its q̄ and Mach).
    M_rcs : ndarray, shape (n, 3)
        The jets' torque held over each sample, ft*lbf.
    dt : float
        Sample period, s.

    Returns
    -------
    dict
        Per axis (roll, pitch, yaw), lists of 3: ``torque_limit_ftlbf``,
        ``qbar_handover_psf``, ``mach_handover``, ``weight``;
        ``peak_torque_ftlbf`` (largest ``|M_rcs|``), ``time_used_s``
        (samples with ``|M_rcs| > 1e-6 T`` times ``dt``), ``first_used_s``,
        ``last_used_s`` (None if never), ``time_at_limit_s`` (samples at
        ``|M_rcs| >= (1 - 1e-9) T``), ``handover_s`` (the first sample from
        which the axis' jets are no longer available; 0 when they never
        were, None when they stay available), ``impulse_ftlbfs`` (the sum of
        ``|M_rcs| dt``).

    Examples
    --------
    >>> import numpy as np
    >>> from rlv_igc.vehicle import load_rcs, load_vehicle
    >>> v = load_vehicle().replace(rcs=load_rcs()[0])
    >>> x = np.tile(np.r_[260000.0, 0, 0, 20000.0, 0, 0, 0.7, 0, 0, 0, 0, 0], (3, 1))
    >>> x[1:, 0] = 240000.0, 200000.0                       # qbar 8.6, 19.9, 107 psf
    >>> m = np.array([[1e4, 0, 0], [0, 0, 0], [0, 0, 0]])
    >>> s = rcs_summary(v, np.array([0.0, 0.005, 0.01]), x, m, 0.005)
    >>> s["peak_torque_ftlbf"], s["time_used_s"][0], s["handover_s"]
    ([10000.0, 0.0, 0.0], 0.005, [0.005, 0.01, None])
    """
    jets = vehicle.rcs
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float).reshape(-1, 12)
    m = np.abs(np.asarray(M_rcs, dtype=float).reshape(-1, 3))
    T = np.asarray(jets.torque_limit, dtype=float)
    atm = vehicle.atmosphere
    qbar = 0.5 * atm.density(x[:, 0]) * x[:, 3] ** 2
    mach = atm.mach(x[:, 0], x[:, 3])
    on = np.array([jets.available(q, M) for q, M in zip(qbar, mach)]).reshape(-1, 3)
    used = m > JET_USED_RTOL * T
    out = {"torque_limit_ftlbf": T.tolist(), "qbar_handover_psf": jets.qbar_handover.tolist(),
           "mach_handover": jets.mach_handover.tolist(), "weight": jets.weight.tolist(),
           "peak_torque_ftlbf": [float(v) for v in (m.max(axis=0) if m.size else np.zeros(3))],
           "time_used_s": [float(c * dt) for c in used.sum(axis=0)],
           "time_at_limit_s": [float(c * dt) for c in (m >= (1 - JET_LIMIT_RTOL) * T).sum(axis=0)],
           "impulse_ftlbfs": [float(v) for v in m.sum(axis=0) * dt]}
    first, last, hand = [], [], []
    for i in range(3):
        k = np.flatnonzero(used[:, i])
        first.append(float(t[k[0]]) if k.size else None)
        last.append(float(t[k[-1]]) if k.size else None)
        k_on = np.flatnonzero(on[:, i])         # off for good after the last sample it is on
        hand.append(None if on.shape[0] and on[-1, i] else
                    (float(t[k_on[-1] + 1]) if k_on.size else 0.0))
    out.update(first_used_s=first, last_used_s=last, handover_s=hand)
    return out
