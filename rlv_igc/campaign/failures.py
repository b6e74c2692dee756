"""Case 3 (beyond the paper): one effector fails at a stated time; the allocator is told and reallocates.

Run ``i`` of a Case-3 table is Sect. 4's Case 1 (nominal truth, the
paper's +30 % inertia error, its disturbance) flown on-line. Two tables
(:data:`CASE3_TABLES`):

* ``"stuck"`` (9 runs): ``i = 0`` no failure (the reference); ``i = 1..8``
  surface ``i - 1`` of eq. (30) (``REI, REO, LEI, LEO, RF, LF, RR, LR``)
  *stuck* at the deflection it had at ``t_f`` = 100 s (*surrogate*: the
  paper has no failure case; 100 s is mid-way through the
  high-dynamic-pressure part of the flight, where the surfaces work the
  hardest);
* ``"hardover"`` (17 runs): ``i = 0`` the same reference; ``i = 1..8``
  surface ``i - 1`` *hard-over* to its upper limit, +40 deg
  (``"hardover+"``); ``i = 9..16`` surface ``i - 9`` to its lower limit,
  -40 deg (``"hardover-"``), at the same ``t_f``. The surface reaches the
  limit within the sample (*surrogate*: the paper gives no actuator rate
  or bandwidth).

* ``"all"`` (25 runs, beyond the first two): ``i = 0`` the reference; ``i =
  1..8`` stuck, ``i = 9..16`` hard-over +40 deg, ``i = 17..24`` hard-over
  -40 deg: both tables with one reference flight (the realistic vehicle's
  store ``case3-realistic`` at 100 s, :data:`EFFECTOR_SETS`).

On the realistic vehicle (:func:`rlv_igc.vehicle.realistic_vehicle`,
issue 19: actuators, winged-cone moment tables, jets) the failed surface's
*actuator* gets the held angle as its command
(:func:`rlv_igc.simulation.case.failure_angle`): a hard-over runs away to
the limit at the rate limit (2 s for an elevon or rudder from 0 deg to 40
deg at 20 deg/s, 8 s for a flap at 5 deg/s), and a stuck surface is a
servo's fail-hold. The failure can come at 100 s or at
:data:`PEAK_QBAR_TIME`, the peak dynamic pressure of the reference flight on
that vehicle.

The failure model is the simplest honest one: from ``t_f`` on, the truth
holds the surface at that angle and the allocator of eq. (34) knows it (a
*stuck* surface of :func:`rlv_igc.allocation.allocate_active_set`), so the
other seven carry the demanded moment minus the stuck surface's
contribution. A floating surface (zero hinge moment) would need the
surfaces' hinge-moment model, which the paper does not give.

:func:`failure_analysis` explains each outcome from the recorded
history: the held surface's drift after ``t_f`` (zero: it is held), the
fraction of samples after ``t_f`` with a free surface at a limit, the
moment the allocator could not deliver (``M`` against ``M_cmd`` per
axis), the worst per-axis authority ratio ``|M_cmd - M0 - b_j
delta_j| / sum_k |b_k| delta_max`` over the free surfaces (above 1: that
axis alone is unattainable; a necessary condition only), and the coupled
test: whether the demanded moment, and the zero surface moment (the held
surface's moment cancelled), lie in the attainable set of the other seven
with the held surface fixed (:func:`rlv_igc.allocation.attainable_moment`).
With jets on the vehicle the same tests are repeated with the jets'
columns in the attainable set (their throttle box at each sample's q-bar
and Mach: zero after a hand-over); the surfaces-only numbers are kept, as
on the surrogate vehicle. :func:`failure_verdict` names the reasons a run
missed (35).
"""

import math

import numpy as np

from rlv_igc.allocation import attainable_moment
from rlv_igc.errors import DomainError, InfeasibleError
from rlv_igc.simulation import flight_case
from rlv_igc.vehicle.moments import SURFACES

__all__ = ["FAILURE_TIME", "PEAK_QBAR_TIME", "CASE3_TABLES", "CASE3_RUNS", "EFFECTOR_SETS",
           "effector_set_settings", "case3_runs", "failure_run", "failure_case", "failure_analysis",
           "failure_verdict"]

#: Time of the failure, s (*surrogate*: mid-way through the high-qbar part of Case 1).
FAILURE_TIME = 100.0

#: The second failure time of the realistic vehicle's tables, s (*surrogate*: the paper has no
#: failure case): the time of the peak dynamic pressure, 392.06 psf, of the reference flight
#: ``case3/none`` on :func:`rlv_igc.vehicle.realistic_vehicle` with Sect. 4's options (no
#: path protection, no density allowance; run 0 of the ``case3-realistic`` store), on its
#: 0.1 s records (tests/test_case3_realistic.py flies it again: the peak is flat to 1e-6
#: over about a second, so the record holding the maximum moves with rounding; the stores
#: ``case3-realistic-peakq`` and ``case3-realistic-peakq-stuck`` fail there). With the
#: campaign defaults (limiter on, 10 % density allowance) the same flight peaks at
#: 352.86 psf at 153.4 s.
PEAK_QBAR_TIME = 174.5

#: The Case-3 tables: their failure modes (:data:`rlv_igc.simulation.FAILURE_MODES`), each flown on every surface.
CASE3_TABLES = {"stuck": ("stuck",), "hardover": ("hardover+", "hardover-"),
                "all": ("stuck", "hardover+", "hardover-")}

#: The effector sets a campaign can fly besides the vehicle file's (``CampaignSpec(effectors=)``):
#: ``"realistic"``, :func:`rlv_igc.vehicle.realistic_vehicle` (issue 19, beyond the paper).
EFFECTOR_SETS = ("realistic",)


def effector_set_settings(effectors, jets="pitch_kept"):
    """The ``effectors`` block of a store's ``campaign.json``: the set, its jets and the files it reads.

    Parameters
    ----------
    effectors : {"realistic"}
        :data:`EFFECTOR_SETS`.
    jets : str, optional
        The jets' schedule (:data:`rlv_igc.vehicle.JET_SCHEDULES`).

    Returns
    -------
    dict
        ``set``, ``jets``, ``builder`` (the function that builds the vehicle)
        and the data files (relative to ``rlv_igc/data``): ``vehicle_file``
        (the winged cone's moment tables), ``actuators_file``, ``rcs_file``.

    Raises
    ------
    DomainError
        An unknown set or schedule.

    Examples
    --------
    >>> b = effector_set_settings("realistic")
    >>> b["set"], b["jets"], b["actuators_file"]
    ('realistic', 'pitch_kept', 'actuators/hydraulic.toml')
    >>> effector_set_settings("ideal")
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: effectors must be one of ('realistic',); found 'ideal'
    """
    from rlv_igc.vehicle import JET_SCHEDULES
    from rlv_igc.vehicle.model import ACTUATORS_PATH, DATA_DIR, RCS_PATH
    from rlv_igc.vehicle.wingedcone import WINGED_CONE_VEHICLE_PATH

    if not (isinstance(effectors, str) and effectors in EFFECTOR_SETS):
        raise DomainError(f"effectors must be one of {EFFECTOR_SETS}; found {effectors!r}")
    if not (isinstance(jets, str) and jets in JET_SCHEDULES):
        raise DomainError(f"jets must be one of {JET_SCHEDULES}; found {jets!r}")

    def rel(path):
        return path.relative_to(DATA_DIR).as_posix()

    return {"set": effectors, "jets": jets, "builder": "rlv_igc.vehicle.realistic_vehicle",
            "vehicle_file": rel(WINGED_CONE_VEHICLE_PATH), "actuators_file": rel(ACTUATORS_PATH),
            "rcs_file": rel(RCS_PATH)}

#: Runs of the ``"stuck"`` Case-3 table: the reference and one per surface.
CASE3_RUNS = 1 + len(SURFACES)


def _table_modes(table):
    if not (isinstance(table, str) and table in CASE3_TABLES):
        raise DomainError(f"Case-3 table must be one of {tuple(CASE3_TABLES)}; found {table!r}")
    return CASE3_TABLES[table]


def case3_runs(table="stuck"):
    """Number of runs of a Case-3 table: the reference, then each mode of the table on each surface.

    Examples
    --------
    >>> case3_runs("stuck"), case3_runs("hardover"), case3_runs("all")
    (9, 17, 25)
    >>> case3_runs("float")
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: Case-3 table must be one of ('stuck', 'hardover', 'all'); found 'float'
    """
    return 1 + len(_table_modes(table)) * len(SURFACES)


def failure_run(index, table="stuck"):
    """``(surface, mode)`` of run ``index`` of a Case-3 table (``(None, None)`` for run 0, the reference).

    Examples
    --------
    >>> failure_run(0, "hardover"), failure_run(3, "hardover"), failure_run(11, "hardover")
    ((None, None), (2, 'hardover+'), (2, 'hardover-'))
    >>> failure_run(17, "hardover")
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: Case-3 run index of the 'hardover' table must be an int in 0..16 (0: no failure, then each mode on surfaces 0..7); found 17
    """
    modes = _table_modes(table)
    n = case3_runs(table)
    if isinstance(index, bool) or not (isinstance(index, (int, np.integer)) and 0 <= index < n):
        raise DomainError(f"Case-3 run index of the {table!r} table must be an int in 0..{n - 1} "
                          f"(0: no failure, then each mode on surfaces 0..7); found {index!r}")
    if index == 0:
        return None, None
    m, j = divmod(int(index) - 1, len(SURFACES))
    return j, modes[m]


def failure_case(nominal, index, *, failure_time=FAILURE_TIME, t_final=1500.0, preset=None, record_every=20,
                 table="stuck", **kw):
    """The Case of run ``index`` of a Case-3 table (0: no failure; then each mode of ``table`` on each surface).

    Parameters
    ----------
    nominal : Vehicle
        Nominal and truth vehicle (no dispersion).
    index : int
        0 .. ``case3_runs(table) - 1`` (:func:`failure_run`).
    failure_time : float, optional
        s (default :data:`FAILURE_TIME`).
    t_final, preset, record_every, **kw
        As :func:`rlv_igc.simulation.flight_case` (record every 0.1 s by
        default: the analysis reads the deflections and moments).
    table : {"stuck", "hardover", "all"}, optional
        :data:`CASE3_TABLES` (default ``"stuck"``, 9 runs; ``"hardover"``:
        17 runs, +40 deg on runs 1..8, -40 deg on runs 9..16; ``"all"``: 25
        runs, stuck on 1..8, then +40 deg, then -40 deg).

    Returns
    -------
    Case
        Named ``case3/none``, ``case3/<surface>`` (stuck table) or
        ``case3/<surface>/<mode>`` (e.g. ``case3/LEI/hardover-``).

    Examples
    --------
    >>> from rlv_igc.vehicle import load_vehicle
    >>> c = failure_case(load_vehicle(), 3)
    >>> c.failed_surface, c.failure_mode, c.failure_time, c.name
    (2, 'stuck', 100.0, 'case3/LEI')
    >>> c = failure_case(load_vehicle(), 12, table="hardover")
    >>> c.failed_surface, c.failure_mode, c.name
    (3, 'hardover-', 'case3/LEO/hardover-')
    >>> failure_case(load_vehicle(), 9)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: Case-3 run index of the 'stuck' table must be an int in 0..8 (0: no failure, then each mode on surfaces 0..7); found 9
    """
    j, mode = failure_run(index, table)
    extra = {} if preset is None else {"preset": preset}
    if j is None:
        return flight_case(1, vehicle=nominal, t_final=t_final, record_every=record_every, name="case3/none",
                           **extra, **kw)
    name = f"case3/{SURFACES[j]}" if mode == "stuck" else f"case3/{SURFACES[j]}/{mode}"
    return flight_case(1, vehicle=nominal, t_final=t_final, record_every=record_every, name=name,
                       failed_surface=j, failure_time=float(failure_time), failure_mode=mode, **extra, **kw)


def failure_analysis(history, *, tol_deg=1e-6):
    """Why a Case-3 run reached (35) or did not: saturation, undelivered moment, authority.

    Parameters
    ----------
    history : History
        Of :func:`rlv_igc.simulation.closed_loop.fly` on a :func:`failure_case`.
    tol_deg : float, optional
        A surface within this of a limit counts as saturated, deg.

    Returns
    -------
    dict
        ``held_drift_deg`` (max change of the failed surface after ``t_f``;
        None without failure), ``saturated_fraction`` (samples after ``t_f``
        with a free surface at a limit), ``saturated_surfaces`` (those that
        hit a limit, by name), ``shortfall_fraction`` (samples after ``t_f``
        with ``|M - M_cmd| > 1 %`` of the demand's size on some axis),
        ``shortfall_axis`` (the axis, ``"roll"``, ``"pitch"``, ``"yaw"``,
        with the largest RMS ``M - M_cmd``, or None), ``max_shortfall_ftlbf``
        per axis, ``max_authority_ratio`` per axis and
        ``authority_axis`` (the axis of the largest ratio); and the coupled
        tests on the attainable sets (:func:`rlv_igc.allocation.attainable_moment`:
        all three axes at once, cross-axis coupling included), at every 10th
        recorded sample after ``t_f``: ``min_cancel_reach`` (smallest
        ``t_max`` of ``-t b_j delta_j`` over the other seven alone: at 1 or
        above they can cancel the held surface's moment; None without
        failure), ``uncancellable_fraction`` (samples where they cannot),
        ``min_coupled_reach`` (smallest ``t_max`` of ``t (M_cmd - M0)`` with
        the held surface fixed at its angle: below 1 the demanded surface
        moment is out of reach; 0 where no ``t >= 0`` is attainable) and
        ``unattainable_fraction`` (samples where it is out of reach); and at
        the failure itself (``at_failure``: the state and demand of the last
        recorded sample before ``t_f``, the surface at its held angle; None
        without failure): ``held_moment_ratio`` per axis (``|b_j delta_j|``
        over the free surfaces' ``sum_k |b_k| delta_max``),
        ``cancel_reach`` and ``trim_reach`` (``t_max`` as above, 0 where no
        ``t >= 0`` is attainable; a zero moment to reach gives None).

        On a vehicle with actuators (issue 19) the held angle is the failed
        actuator's command (the summary's ``failure.held_deg``: a hard-over
        surface is still running to it for ``runaway_s``), and
        ``held_drift_deg``, ``runaway_s``, ``time_rate_limited_after_s``
        (8 surfaces, s) and ``peak_rate_after_deg_s`` come from the full-rate
        records (the summary's ``failure`` block). With jets: ``jets_used_after_s``,
        ``jets_at_limit_after_s``, ``jets_peak_after_ftlbf`` (roll, pitch, yaw),
        and the coupled tests again with the jets in the attainable set
        (their throttle box at each sample's q-bar and Mach):
        ``min_cancel_reach_jets``, ``uncancellable_fraction_jets``,
        ``min_coupled_reach_jets``, ``unattainable_fraction_jets`` and, in
        ``at_failure``, ``cancel_reach_jets`` and ``trim_reach_jets``. The
        surfaces-only keys keep their meaning (the jets are not in them).
    """
    case = history.case
    t = np.asarray(history.t)
    ch = history.channels
    delta = np.asarray(ch["delta"])
    M, Mc = np.asarray(ch["M"]), np.asarray(ch["M_cmd"])
    t_f = case.failure_time if case.failed_surface is not None else 0.0
    after = t >= t_f
    v = case.vehicle
    lo, hi = np.asarray(v.delta_min, dtype=float), np.asarray(v.delta_max, dtype=float)
    j = case.failed_surface
    block = history.meta["summary"].get("failure") or {}
    actuated = case.plant_vehicle.actuators is not None
    # with actuators the allocator holds the commanded angle; the surface may still run there
    held_cmd = (math.radians(block["held_deg"]) if actuated and block.get("held_deg") is not None
                else None)
    jets = v.rcs
    free = np.ones(delta.shape[1], dtype=bool)
    if j is not None:
        free[j] = False
    tol = math.radians(tol_deg)
    sat = (delta <= lo + tol) | (delta >= hi - tol)
    out = {"held_drift_deg": None}
    if j is not None and after.any():
        held = delta[after, j]
        out["held_drift_deg"] = float(np.rad2deg(np.max(np.abs(held - held[0]))))
        if actuated:            # from where the surface arrived at its held angle (full rate)
            out["held_drift_deg"] = block.get("held_drift_deg")
    for key in ("runaway_s", "time_rate_limited_after_s", "peak_rate_after_deg_s",
                "jets_used_after_s", "jets_at_limit_after_s", "jets_peak_after_ftlbf"):
        if key in block:
            out[key] = block[key]
    n_after = int(after.sum())
    satf = sat[after][:, free] if n_after else np.zeros((0, int(free.sum())), dtype=bool)
    out["saturated_fraction"] = float(np.mean(satf.any(axis=1))) if n_after else 0.0
    names = [s for s, f in zip(SURFACES, free) if f]
    out["saturated_surfaces"] = ",".join(n for n, c in zip(names, satf.any(axis=0)) if c) if n_after else ""
    axes = ("roll", "pitch", "yaw")
    err = (M - Mc)[after]
    size = np.maximum(np.linalg.norm(Mc[after], axis=1), 1.0)[:, None]
    short = np.abs(err) > 0.01 * size
    out["shortfall_fraction"] = float(np.mean(short.any(axis=1))) if n_after else 0.0
    rms = np.sqrt(np.mean(err**2, axis=0)) if n_after else np.zeros(3)
    out["shortfall_axis"] = axes[int(np.argmax(rms))] if out["shortfall_fraction"] > 0.0 else None
    out["max_shortfall_ftlbf"] = {a: (float(np.max(np.abs(err[:, i]))) if n_after else 0.0) for i, a in enumerate(axes)}
    # per-axis authority of the free surfaces at each recorded state (nominal model, eq. (33))
    x = np.column_stack([ch[k] for k in ("h", "lon", "lat", "V", "gamma", "chi", "alpha", "beta", "sigma",
                                         "p", "q", "r")])
    idx = np.flatnonzero(after)[::10]              # every 10th recorded sample is plenty for a maximum
    ratio = np.zeros(3)
    atm, mm = v.atmosphere, v.moments
    dmax = np.maximum(np.abs(lo), np.abs(hi))

    def terms(k):
        h, V = float(x[k, 0]), float(x[k, 3])
        qbar = 0.5 * float(atm.density(h)) * V**2
        mach = atm.mach(h, V)
        M0, B = mm.allocation_terms(qbar, v.S, float(x[k, 6]), float(x[k, 7]), x[k, 9:12], V, mach)
        jc = None if jets is None else jets.columns(qbar, float(mach))  # (B_j, lo_j, hi_j)
        return np.asarray(M0, dtype=float).ravel(), np.asarray(B, dtype=float), jc

    def reach(B, demand, box=(lo, hi), **fixed):
        """``t_max`` of ``t * demand`` (0 when no ``t >= 0`` is attainable; None for a zero demand)."""
        if not np.any(demand):
            return None
        try:
            return attainable_moment(B, box[0], box[1], demand, **fixed)
        except InfeasibleError:
            return 0.0

    def reaches(k, held, with_jets=False):
        """(cancel reach, demand reach) at recorded sample ``k`` with surface ``j`` held at ``held``."""
        M0, B, jc = terms(k)
        need = Mc[k] - M0                               # eq. (33): B delta = M_cmd - M0
        Ba, box = B, (lo, hi)
        if with_jets:                                   # the jets' columns beside the surfaces'
            Ba = np.hstack([B, np.asarray(jc[0], dtype=float)])
            box = (np.r_[lo, jc[1]], np.r_[hi, jc[2]])
        if j is None:
            return None, reach(Ba, need, box), B, need
        cancel = reach(Ba, -B[:, j] * held, box, failed=[j])   # the others against the held moment
        return (cancel, reach(Ba, need, box, stuck={j: float(held)}), B,
                need - B[:, j] * held)

    def held_at(k):
        if j is None:
            return 0.0
        return held_cmd if held_cmd is not None else delta[k, j]

    cancel_r, demand_r, cancel_rj, demand_rj = [], [], [], []
    for k in idx:
        c, d, B, need = reaches(k, held_at(k))
        cancel_r.append(c)
        demand_r.append(d)
        if jets is not None:
            cj, dj, _, _ = reaches(k, held_at(k), with_jets=True)
            cancel_rj.append(cj)
            demand_rj.append(dj)
        cap = np.abs(B[:, free]) @ dmax[free]
        ratio = np.maximum(ratio, np.abs(need) / np.maximum(cap, 1e-30))
    out["max_authority_ratio"] = {a: float(ratio[i]) for i, a in enumerate(axes)}
    out["authority_axis"] = axes[int(np.argmax(ratio))]
    n = max(len(idx), 1)
    cr = [c for c in cancel_r if c is not None]          # None: nothing to cancel (held at 0) or no failure
    dr = [d for d in demand_r if d is not None]          # None: a zero demand
    out["min_cancel_reach"] = float(min(cr)) if cr else None
    out["uncancellable_fraction"] = float(sum(c < 1.0 - 1e-9 for c in cr) / n)
    out["min_coupled_reach"] = float(min(dr)) if dr else None
    out["unattainable_fraction"] = float(sum(d < 1.0 - 1e-9 for d in dr) / n)
    if jets is not None:
        crj = [c for c in cancel_rj if c is not None]
        drj = [d for d in demand_rj if d is not None]
        out["min_cancel_reach_jets"] = float(min(crj)) if crj else None
        out["uncancellable_fraction_jets"] = float(sum(c < 1.0 - 1e-9 for c in crj) / n)
        out["min_coupled_reach_jets"] = float(min(drj)) if drj else None
        out["unattainable_fraction_jets"] = float(sum(d < 1.0 - 1e-9 for d in drj) / n)
    out["at_failure"] = None
    before = np.flatnonzero(t < t_f)
    if j is not None and after.any() and before.size:
        k = int(before[-1])
        held = held_cmd if held_cmd is not None else float(delta[np.flatnonzero(after)[0], j])
        c, d, B, _ = reaches(k, held)
        cap = np.abs(B[:, free]) @ dmax[free]
        out["at_failure"] = {"t_s": float(t[k]), "held_deg": float(np.rad2deg(held)),
                             "held_moment_ratio": {a: float(abs(B[i, j] * held) / max(cap[i], 1e-30))
                                                   for i, a in enumerate(axes)},
                             "cancel_reach": c, "trim_reach": d}
        if jets is not None:
            cj, dj, _, _ = reaches(k, held, with_jets=True)
            out["at_failure"].update(cancel_reach_jets=cj, trim_reach_jets=dj)
    return out


#: The reasons :func:`failure_verdict` names, in its order.
VERDICT_REASONS = ("unattainable", "saturation", "rate limiting", "undelivered moment",
                   "path limit", "guidance")


def failure_verdict(row):
    """Whether a stored Case-3 row met (35) and, if not, the evidence why (a short phrase).

    Parameters
    ----------
    row : dict
        A store row of a Case-3 campaign (the flattened summary and
        ``analysis.*`` of :func:`failure_analysis`).

    Returns
    -------
    str
        ``"met"``, or the stop reason followed by the reasons found, in the
        order of :data:`VERDICT_REASONS`: ``unattainable`` (the demanded
        moment out of the attainable set, jets included where flown, on
        some sample after the failure), ``saturation`` (free surfaces at a
        limit after the failure, and which), ``rate limiting`` (a free
        surface at its rate limit after the failure for more than 1 s),
        ``undelivered moment`` (more than 1 % off on an axis, and which),
        ``path limit`` (the stop was a path violation).

    Examples
    --------
    >>> failure_verdict({"meets_taem_tolerance": True})
    'met'
    >>> failure_verdict({"meets_taem_tolerance": False, "stop_reason": "non_finite_state",
    ...                  "analysis.saturated_fraction": 0.4, "analysis.saturated_surfaces": "RF,LF",
    ...                  "analysis.shortfall_fraction": 0.2, "analysis.shortfall_axis": "pitch"})
    'non_finite_state: saturation (RF,LF, 40 % of samples); undelivered pitch moment (20 %)'
    """
    if row.get("meets_taem_tolerance"):
        return "met"
    why = []
    un = row.get("analysis.unattainable_fraction_jets", row.get("analysis.unattainable_fraction"))
    if un:
        why.append(f"unattainable ({100 * un:.0f} % of tested samples)")
    sat = row.get("analysis.saturated_fraction") or 0.0
    if sat > 0.0:
        why.append(f"saturation ({row.get('analysis.saturated_surfaces')}, {100 * sat:.0f} % of "
                   f"samples)")
    lim = row.get("analysis.time_rate_limited_after_s")
    j = row.get("failure.surface")
    if lim is not None:
        slow = [f"{SURFACES[k]} {v:.1f} s" for k, v in enumerate(lim) if k != j and v > 1.0]
        if slow:
            why.append("rate limiting (" + ", ".join(slow) + ")")
    short = row.get("analysis.shortfall_fraction") or 0.0
    if short > 0.0:
        why.append(f"undelivered {row.get('analysis.shortfall_axis')} moment ({100 * short:.0f} %)")
    if row.get("stop_reason") == "path_violation":
        why.append("path limit")
    stop = row.get("stop_reason", "error")
    return f"{stop}: " + ("; ".join(why) if why else "no effector evidence (guidance)")
