"""Moment sweeps through the allocator (34): the experiments of the allocation chapter.

:func:`allocation_sweep_data` commands a moment along one body axis, from
zero to beyond what the surfaces can give, at one flight condition, and
allocates it with both solvers; optionally with a failed or stuck
surface. :data:`NAMED_SWEEPS` holds the three sweeps the notebook shows
and the tests check (:func:`named_sweep`);
:func:`rlv_igc.figures.allocation.draw_allocation_sweep` draws one.

Examples
--------
>>> from rlv_igc.vehicle import load_vehicle
>>> d = allocation_sweep_data(load_vehicle(), axis=1, n=5)
>>> [s for s in d["status"]]
['ATTAINED', 'ATTAINED', 'ATTAINED', 'SATURATED', 'SATURATED']
"""

import numpy as np

from rlv_igc.allocation.attainable import attainable_moment
from rlv_igc.allocation.jets import augment_with_jets, jet_rates
from rlv_igc.allocation.two_stage import (_fixed_surfaces, allocate_active_set, allocate_cvxpy,
                                          rate_limited_box)

__all__ = ["allocation_sweep_data", "NAMED_SWEEPS", "named_sweep", "rate_limited_sequence_data"]

_AXES = ("roll", "pitch", "yaw")


def allocation_sweep_data(vehicle, *, axis=1, qbar=100.0, alpha=np.deg2rad(30.0), V=12000.0,
                          n=41, overdrive=1.5, failed=None, stuck=None):
    """Allocate moments ``m = s e_axis`` for ``s`` from 0 to ``overdrive`` times the reach.

    Parameters
    ----------
    vehicle : Vehicle
    axis : {0, 1, 2}
        Body axis of the commanded moment (roll, pitch, yaw).
    qbar : float
        Dynamic pressure, lbf/ft^2.
    alpha : float
        Angle of attack, rad (sets the effectiveness of a table deck).
    V : float
        Speed, ft/s.
    n : int
        Number of moment samples.
    overdrive : float
        Largest command as a multiple of the reach along ``axis``
        (:func:`rlv_igc.allocation.attainable_moment`: the largest moment
        along ``axis`` that the surfaces produce with the other two
        components zero, cross-axis coupling included). The default 1.5
        with ``n = 41`` puts no sample exactly at the reach, a vertex of the
        attainable set where (34) is degenerate and the cvxpy reference is
        accurate only to ~1e-5 rad.
    failed, stuck
        Passed to the allocators (lost surfaces; index -> stuck angle, rad).

    Returns
    -------
    dict
        ``moment`` (n,) ft*lbf, ``delta_as`` and ``delta_cvx`` (n, 8) rad,
        ``residual`` (n,) ft*lbf, ``status`` (n,) names, ``reach`` ft*lbf
        (coupling included), ``reach_uncoupled`` ft*lbf (the sum over the
        surfaces of their best moment on ``axis`` alone, other axes ignored:
        an upper bound of ``reach``), ``max_difference`` rad, ``surfaces``,
        ``axis``.
    """
    _, B = vehicle.moments.allocation_terms(qbar, vehicle.S, alpha, 0.0, np.zeros(3), V)
    lo, hi = vehicle.delta_min, vehicle.delta_max
    e = np.zeros(3)
    e[axis] = 1.0
    # reach: the largest moment along the axis with the other two axes held at zero
    # (cross-axis coupling of B included), an LP
    reach = attainable_moment(B, lo, hi, e, failed=failed, stuck=stuck)
    reach_uncoupled = _uncoupled_reach(B[axis], lo, hi, failed, stuck)
    s = np.linspace(0.0, overdrive * reach, n)
    d_as, d_cv, res, status = [], [], [], []
    for si in s:
        ra = allocate_active_set(B, si * e, lo, hi, failed=failed, stuck=stuck)
        rc = allocate_cvxpy(B, si * e, lo, hi, failed=failed, stuck=stuck)
        d_as.append(ra.delta)
        d_cv.append(rc.delta)
        res.append(ra.residual)
        status.append(ra.status.name)
    d_as, d_cv = np.array(d_as), np.array(d_cv)
    return {"moment": s, "delta_as": d_as, "delta_cvx": d_cv, "residual": np.array(res),
            "status": status, "reach": reach, "reach_uncoupled": reach_uncoupled, "max_difference": float(np.max(np.abs(d_as - d_cv))),
            "surfaces": tuple(vehicle.surfaces), "axis": _AXES[axis]}


def _trimmed_reach(M0, B, lo, hi, axis):
    """The largest total moment ``t`` about ``axis`` with the other two zero:
    ``max t`` s.t. ``M0 + B delta = t e_axis``, ``lo <= delta <= hi`` (an LP, ft*lbf)."""
    from scipy.optimize import linprog

    k = B.shape[1]
    e = np.zeros(3)
    e[axis] = 1.0
    c = np.zeros(k + 1)
    c[-1] = -1.0
    r = linprog(c, A_eq=np.hstack([B, -e[:, None]]), b_eq=-M0,
                bounds=[*zip(lo, hi), (0.0, None)], method="highs")
    if not r.success:
        raise ValueError(f"no trimmed moment about axis {axis}: {r.message}")
    return float(r.x[-1])


def _uncoupled_reach(b_axis, lo, hi, failed, stuck):
    """Sum of each surface's best moment on one axis, the other axes ignored (ft*lbf)."""
    fixed, val = _fixed_surfaces(b_axis.size, failed, stuck)
    best = np.maximum(b_axis * lo, b_axis * hi)
    return float(best[~fixed].sum() + b_axis[fixed] @ val[fixed])


#: The sweeps of the allocation chapter: name -> keywords of :func:`allocation_sweep_data`
#: (the flight condition is the function's default: q = 100 psf, alpha = 30 deg, V = 12,000 ft/s).
NAMED_SWEEPS = {
    "pitch": {"axis": 1},
    "roll": {"axis": 0},
    "roll-REO-lost": {"axis": 0, "failed": (1,)},
    "yaw-LR-stuck-10deg": {"axis": 2, "stuck": {7: float(np.deg2rad(10.0))}},
}


def named_sweep(vehicle, name, **overrides):
    """:func:`allocation_sweep_data` of a named sweep (:data:`NAMED_SWEEPS`), e.g. ``n=5`` in a test."""
    if name not in NAMED_SWEEPS:
        raise KeyError(f"no named sweep {name!r}; known: {sorted(NAMED_SWEEPS)}")
    kw = dict(NAMED_SWEEPS[name])
    if "failed" in kw:
        kw["failed"] = list(kw["failed"])
    if "stuck" in kw:
        kw["stuck"] = dict(kw["stuck"])
    kw.update(overrides)
    return allocation_sweep_data(vehicle, **kw)


def rate_limited_sequence_data(vehicle, *, qbar=100.0, alpha=np.deg2rad(15.0), mach=10.0,
                               V=10000.0, dt=0.005, n=200, roll=1.5, pitch=60000.0,
                               jets=False):
    """Rate-limited allocation (issue 19 sect. 2) sample by sample, both solvers.

    From the pitch trim, the demand steps at the first sample to a roll
    moment ``roll`` times the trimmed roll reach (beyond it: the elevons run
    to their position limits) and a pitch moment ``pitch`` (within reach,
    but beyond what the rate-limited surfaces give in one sample) and holds.
    At each sample the allowed box is the position limits intersected with
    ``delta_prev +- rate dt`` (:func:`~rlv_igc.allocation.rate_limited_box`),
    ``delta_prev`` the active set's last deflections; the active set and the
    cvxpy reference solve the same box.

    Parameters
    ----------
    vehicle : Vehicle
        With ``actuators`` (their rate limits) and, for ``jets``, ``rcs``
        (:func:`rlv_igc.vehicle.realistic_vehicle`).
    qbar : float
        Dynamic pressure, lbf/ft^2.
    alpha : float
        Angle of attack, rad (the winged cone's deck holds at 15 deg, its edge).
    mach, V : float
        Mach number and air speed, ft/s.
    dt : float
        Sample period, s (Sect. 4's 5 ms).
    n : int
        Number of samples.
    roll : float
        Roll demand as a multiple of the trimmed roll reach (the largest roll
        moment with pitch trimmed and yaw zero, an LP).
    pitch : float
        Pitch demand, ft*lbf, about the trimmed state.
    jets : bool
        Add the jets' columns (:func:`~rlv_igc.allocation.augment_with_jets`;
        the axes available at ``qbar``, ``mach``).

    Returns
    -------
    dict
        ``t`` (n,) s; ``demand`` (3,) ft*lbf (the total moment demanded);
        ``delta_as``, ``delta_cvx`` (n, 8) rad; ``lower``, ``upper`` (n, 8) rad
        (the rate-limited box of each sample); ``u_as`` (n, j) throttles of
        the jets (j = 0 without); ``moment`` (n, 3) ft*lbf (the total moment
        the active set's solution gives, base moment included);
        ``delta_trim`` (8,) rad (the start); ``roll_reach`` ft*lbf;
        ``at_rate``, ``at_position`` (n,) number of free surfaces on a
        rate bound and on a position limit; ``max_difference`` rad (active
        set against cvxpy, over the samples cvxpy solved); ``cvx_refusals``
        (samples where cvxpy reported it could not reach working precision);
        ``surfaces``, ``dt``, ``rate_limit`` (8,) rad/s, ``jets`` and
        ``jet_axes`` (the axes whose jets fly).
    """
    M0, B = vehicle.moments.allocation_terms(qbar, vehicle.S, alpha, 0.0, np.zeros(3), V, mach)
    M0, B = np.asarray(M0, float).ravel(), np.asarray(B, float)
    lo, hi = np.asarray(vehicle.delta_min, float), np.asarray(vehicle.delta_max, float)
    rate = np.asarray(vehicle.actuators.rate_limit, float)
    k = B.shape[1]
    # start at the pitch trim: the six pitch surfaces together, rudders at 0
    d0 = np.zeros(k)
    d0[:6] = -M0[1] / B[1, :6].sum()
    roll_reach = _trimmed_reach(M0, B, lo, hi, axis=0)
    demand = np.array([roll * roll_reach, pitch, 0.0])          # total moment, ft*lbf
    m = demand - M0                                               # the surfaces' share, eq. (33)
    Bj, axes = np.zeros((3, 0)), ()
    if jets:
        Bj, lj, uj = vehicle.rcs.columns(qbar, mach)
        on = uj > 0.0                                  # the axes below their hand-over
        Bj, lj, uj, wj = Bj[:, on], lj[on], uj[on], vehicle.rcs.weight[on]
        axes = tuple(a for a, o in zip(_AXES, on) if o)
    prev = d0.copy()
    out = {key: [] for key in ("delta_as", "delta_cvx", "lower", "upper", "u_as", "moment",
                               "at_rate", "at_position")}
    worst, refusals = 0.0, 0
    for _ in range(int(n)):
        blo, bhi = rate_limited_box(lo, hi, prev, rate, dt)
        if Bj.shape[1]:
            A, L, U, W = augment_with_jets(B, blo, bhi, None, Bj, lj, uj, wj)
        else:
            A, L, U, W = B, blo, bhi, None
        ra = allocate_active_set(A, m, L, U, W)
        rc = allocate_cvxpy(A, m, L, U, W)
        if rc.success:
            worst = max(worst, float(np.max(np.abs(ra.delta[:k] - rc.delta[:k]))))
        elif "working precision" in rc.message:
            refusals += 1
        else:
            raise RuntimeError(f"cvxpy reference failed: {rc.message}")
        d = ra.delta[:k]
        tol = 1e-12
        on_box = (np.abs(d - blo) <= tol) | (np.abs(d - bhi) <= tol)
        on_pos = (np.abs(d - lo) <= tol) | (np.abs(d - hi) <= tol)
        out["delta_as"].append(d)
        out["delta_cvx"].append(rc.delta[:k] if rc.success else np.full(k, np.nan))
        out["lower"].append(blo)
        out["upper"].append(bhi)
        out["u_as"].append(ra.delta[k:])
        out["moment"].append(M0 + B @ d + Bj @ ra.delta[k:])
        out["at_rate"].append(int((on_box & ~on_pos).sum()))
        out["at_position"].append(int(on_pos.sum()))
        prev = d
    data = {key: np.array(v) for key, v in out.items()}
    data.update(t=dt * np.arange(int(n)), demand=demand, delta_trim=d0, roll_reach=roll_reach,
                max_difference=worst, cvx_refusals=refusals, surfaces=tuple(vehicle.surfaces),
                dt=float(dt), rate_limit=rate, jets=bool(jets), jet_axes=axes)
    return data
