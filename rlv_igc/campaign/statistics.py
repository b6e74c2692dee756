"""Statistics of a stored campaign: success rate with its interval, errors, margins, solve times, sensitivities.

Everything here reads store rows (:meth:`ResultStore.rows`, one flat
dict per run) and returns plain numbers and arrays; the figures of
:mod:`rlv_igc.figures.campaign` draw them, the campaign chapter prints
them. The committed campaigns of the book live in
``rlv_igc/data/campaigns/<name>/`` (:func:`committed_store`), each a
:class:`~rlv_igc.campaign.store.ResultStore` folder with its
``campaign.json`` (seed, case, dispersion, guidance) and
``provenance.json`` (package version, git commit, library versions).

Sensitivity: each run's draws are re-expressed as the unit numbers
``u in [-1, 1]`` they came from (:func:`unit_draws`: the same
``default_rng([seed, index])`` stream as :func:`rlv_igc.campaign.draw`,
so the widths do not enter), and the outcome (success 0/1, each terminal
error) is rank-correlated with each ``u`` (Spearman's rho; with a 0/1
outcome it is the rank point-biserial correlation).
"""

import json
import math
from pathlib import Path

import numpy as np

from rlv_igc.campaign.dispersion import _order
from rlv_igc.campaign.store import ResultStore
from rlv_igc.errors import check_real
from rlv_igc.vehicle.data_dir import DATA_DIR

__all__ = ["CAMPAIGNS_DIR", "committed_store", "load", "wilson_interval", "clopper_pearson_interval", "success",
           "stop_reasons", "column", "quantiles", "terminal_errors", "path_margins", "solve_times", "unit_draws",
           "sensitivity", "classify_failures", "failure_class", "failure_classes", "class_draw_means", "paired_outcomes",
           "paired_stop_reasons", "TERMINAL_KEYS", "mcnemar_exact", "density_masking", "path_ratios", "outcome_summary",
           "TAIL_TOLERANCES", "TAIL_LEVELS", "exceedance", "quantile_interval", "tail_values", "tail_table"]

#: Folder of the committed campaigns (``rlv_igc/data/campaigns``).
CAMPAIGNS_DIR = Path(DATA_DIR) / "campaigns"

#: The terminal-error columns, with units.
TERMINAL_KEYS = (("h_ft", "ft"), ("V_ftps", "ft/s"), ("gamma_deg", "deg"))


def committed_store(name):
    """Path of the committed campaign ``name`` (e.g. ``"case1-online-200"``).

    Raises
    ------
    FileNotFoundError
        No such committed campaign (the message lists the ones there are).
    """
    p = CAMPAIGNS_DIR / name
    if not (p / "campaign.json").exists():
        have = sorted(q.name for q in CAMPAIGNS_DIR.glob("*") if (q / "campaign.json").exists()) \
            if CAMPAIGNS_DIR.exists() else []
        raise FileNotFoundError(f"no committed campaign {name!r} in {CAMPAIGNS_DIR}; found {have}")
    return p


def load(path):
    """``(rows, settings, provenance)`` of a campaign folder (rows sorted by index)."""
    store = ResultStore(path) if Path(path, "runs").exists() else None
    if store is None:
        raise FileNotFoundError(f"{path} is not a campaign folder (no runs/)")
    prov = Path(path, "provenance.json")
    return store.rows(), store.settings(), (json.loads(prov.read_text()) if prov.exists() else None)


def wilson_interval(k, n, confidence=0.95):
    """Wilson score interval of a binomial proportion ``k / n``.

    Parameters
    ----------
    k, n : int
        Successes and trials (``0 <= k <= n``, ``n >= 1``).
    confidence : float, optional
        Two-sided level (0.95).

    Returns
    -------
    (lo, hi) : floats

    Examples
    --------
    >>> [round(x, 4) for x in wilson_interval(18, 20)]
    [0.699, 0.9721]
    >>> wilson_interval(3, 2)
    Traceback (most recent call last):
    ...
    ValueError: need integers 0 <= k <= n and n >= 1; found k=3, n=2
    """
    _check_counts(k, n)
    confidence = _check_confidence(confidence)
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = k / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k == n else min(1.0, centre + half))


def clopper_pearson_interval(k, n, confidence=0.95):
    """Clopper-Pearson (exact) interval of a binomial proportion.

    Examples
    --------
    >>> lo, hi = clopper_pearson_interval(200, 200)
    >>> lo == 0.025 ** (1 / 200), hi
    (True, 1.0)
    """
    _check_counts(k, n)
    confidence = _check_confidence(confidence)
    from scipy.stats import beta

    a = 1.0 - confidence
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    if k == n:
        lo = (a / 2) ** (1.0 / n)            # closed form at k = n
    if k == 0:
        hi = 1.0 - (a / 2) ** (1.0 / n)
    return lo, hi


def _check_confidence(confidence):
    """A two-sided level strictly between 0 and 1 (0 and 1 give degenerate intervals)."""
    return check_real("confidence", confidence, low=0.0, high=1.0, low_open=True, high_open=True)


def _check_counts(k, n):
    if (isinstance(k, bool) or isinstance(n, bool)
            or not (isinstance(k, (int, np.integer)) and isinstance(n, (int, np.integer))
                    and 0 <= k <= n and n >= 1)):
        raise ValueError(f"need integers 0 <= k <= n and n >= 1; found k={k!r}, n={n!r}")


def success(rows, confidence=0.95):
    """Runs meeting (35): ``{"n", "k", "rate", "wilson", "clopper_pearson"}``."""
    confidence = _check_confidence(confidence)
    n = len(rows)
    k = int(sum(bool(r.get("meets_taem_tolerance")) for r in rows))
    return {"n": n, "k": k, "rate": k / n if n else math.nan,
            "wilson": wilson_interval(k, n, confidence) if n else (math.nan, math.nan),
            "clopper_pearson": clopper_pearson_interval(k, n, confidence) if n else (math.nan, math.nan)}


def stop_reasons(rows):
    """``{stop_reason: count}``, most frequent first."""
    out = {}
    for r in rows:
        out[r.get("stop_reason")] = out.get(r.get("stop_reason"), 0) + 1
    return dict(sorted(out.items(), key=lambda kv: (-kv[1], str(kv[0]))))


def column(rows, key):
    """One column as a float array (None -> NaN)."""
    return np.array([np.nan if r.get(key) is None else float(r[key]) for r in rows], dtype=float)


def quantiles(a):
    """``{"median", "p95", "max"}`` of the finite entries (NaN if none)."""
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return {"median": math.nan, "p95": math.nan, "max": math.nan}
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "max": float(np.max(a))}


def terminal_errors(rows, where="at_stop", successes_only=True):
    """Terminal errors ``{"h_ft", "V_ftps", "gamma_deg"}`` (arrays), at the first sample in (35) or the h_f crossing.

    Parameters
    ----------
    where : {"at_stop", "at_h_f_crossing"}
    successes_only : bool
        Only the runs that met (35) (default).
    """
    if where not in ("at_stop", "at_h_f_crossing"):
        raise ValueError(f"where must be 'at_stop' or 'at_h_f_crossing'; found {where!r}")
    rs = [r for r in rows if r.get("meets_taem_tolerance")] if successes_only else rows
    return {k: column(rs, f"terminal_error.{where}.{k}") for k, _ in TERMINAL_KEYS}


def path_margins(rows):
    """Worst path-constraint margins ``1 - max / limit`` per quantity (negative: above the limit).

    Returns
    -------
    dict
        Per quantity (``heat_rate``, ``dynamic_pressure``, ``load_factor``):
        ``{"margins": array, "worst": float, "worst_index": int}``.
    """
    out = {}
    idx = [r["index"] for r in rows]
    for q in ("heat_rate", "dynamic_pressure", "load_factor"):
        m = 1.0 - column(rows, f"path_max.{q}") / column(rows, f"path_limits.{q}")
        ok = np.isfinite(m)
        j = int(np.nanargmin(m)) if ok.any() else None
        out[q] = {"margins": m, "worst": float(m[j]) if j is not None else math.nan,
                  "worst_index": idx[j] if j is not None else None}
    return out


def solve_times(rows):
    """Re-solve wall times: each run's median and maximum, and the worst maximum with its run.

    (Wall times of a loaded machine: the book reads them as an upper bound.)
    """
    med, mx = column(rows, "solve_time_s.median"), column(rows, "solve_time_s.max")
    j = int(np.nanargmax(mx)) if np.isfinite(mx).any() else None
    return {"median": med, "max": mx, "worst": float(mx[j]) if j is not None else math.nan,
            "worst_index": rows[j]["index"] if j is not None else None}


def unit_draws(rows, n_harmonics=3):
    """``(names, U)``: the unit numbers ``u in [-1, 1]`` behind each run's draws, U shape (n_runs, n_draws).

    ``u`` is the same ``default_rng([campaign_seed, index]).uniform(-1, 1)``
    stream :func:`rlv_igc.campaign.draw` maps to the draws; the draws with
    no spread in the campaign (zero width) are left out.
    """
    names = _order(n_harmonics)
    U = np.array([np.random.default_rng([int(r["campaign_seed"]), int(r["index"])]).uniform(-1.0, 1.0, len(names))
                  for r in rows]) if rows else np.zeros((0, len(names)))
    keep = [j for j, nm in enumerate(names)
            if len({r.get(f"draw.{nm}") for r in rows}) > 1]
    return [names[j] for j in keep], U[:, keep]


def _spearman(x, y):
    from scipy.stats import spearmanr

    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3 or np.ptp(x[ok]) == 0 or np.ptp(y[ok]) == 0:
        return math.nan
    return float(spearmanr(x[ok], y[ok]).statistic)


def sensitivity(rows, n_harmonics=3):
    """Rank correlation of the outcome with each draw, strongest first.

    Returns
    -------
    list of dict
        ``{"draw", "rho_success", "rho_path_violation", "rho_h_ft",
        "rho_V_ftps", "rho_gamma_deg"}`` (Spearman's rho of ``u`` with
        success 0/1, with a path-violation stop 0/1 and with each terminal
        error at stop), sorted by ``|rho_success|``.
    """
    names, U = unit_draws(rows, n_harmonics)
    ok = column(rows, "meets_taem_tolerance")
    pv = np.array([r.get("stop_reason") == "path_violation" for r in rows], dtype=float)
    errs = {k: column(rows, f"terminal_error.at_stop.{k}") for k, _ in TERMINAL_KEYS}
    out = []
    for j, nm in enumerate(names):
        d = {"draw": nm, "rho_success": _spearman(U[:, j], ok), "rho_path_violation": _spearman(U[:, j], pv)}
        d.update({f"rho_{k}": _spearman(U[:, j], e) for k, e in errs.items()})
        out.append(d)
    return sorted(out, key=lambda d: -abs(d["rho_success"]) if math.isfinite(d["rho_success"]) else 0.0)


def classify_failures(rows, top=3, n_harmonics=3):
    """Every run that missed (35): its stop reason and the draws that push it towards failure.

    The drivers of a failed run are the ``top`` draws with the largest
    ``rho * u`` (a draw whose high values go with this kind of failure,
    drawn high in this run, or the reverse), with ``u`` the unit draw and
    ``rho`` the rank correlation of the draw with a path-violation stop
    (for a path violation) or with failure (``-rho_success``, otherwise).

    Returns
    -------
    list of dict
        ``{"index", "stop_reason", "message", "flight_time_s", "above_limit"
        (path quantities whose maximum exceeded their limit),
        "missed_bounds" (the bounds of (35) exceeded at the h_f crossing,
        of ``"h", "V", "gamma"``), "failed_solves", "drivers": [(draw, u),
        ...]}``.
    """
    sens = {d["draw"]: d for d in sensitivity(rows, n_harmonics)}
    names, U = unit_draws(rows, n_harmonics)
    out = []
    for i, r in enumerate(rows):
        if r.get("meets_taem_tolerance"):
            continue
        # a path violation: the draws that go with path violations; otherwise the draws that go with failure
        if r.get("stop_reason") == "path_violation":
            rho = {nm: sens[nm]["rho_path_violation"] for nm in sens}
        else:
            rho = {nm: -sens[nm]["rho_success"] for nm in sens}
        score = [((rho.get(nm) or 0.0) * U[i, j] if math.isfinite(rho.get(nm) or 0.0) else 0.0, nm, float(U[i, j]))
                 for j, nm in enumerate(names)]
        score.sort(reverse=True)
        above = [q for q in ("heat_rate", "dynamic_pressure", "load_factor")
                 if r.get(f"path_max.{q}") is not None and r[f"path_max.{q}"] > r[f"path_limits.{q}"]]
        cross = [nm for nm, key, tol in (("h", "h_ft", 30.0), ("V", "V_ftps", 3.0), ("gamma", "gamma_deg", 0.1))
                 if r.get(f"terminal_error.at_h_f_crossing.{key}") is not None
                 and r[f"terminal_error.at_h_f_crossing.{key}"] > tol]
        out.append({"index": int(r["index"]), "stop_reason": r.get("stop_reason"), "message": r.get("message") or "",
                    "flight_time_s": r.get("flight_time_s"), "above_limit": above, "missed_bounds": cross,
                    "failed_solves": int(r.get("failed_solves") or 0),
                    "drivers": [(nm, u) for s, nm, u in score[:top] if s > 0]})
    return out


def failure_class(f, coarse=False):
    """The class of one failed run (an entry of :func:`classify_failures`).

    Fine: the stop reason refined by everything exceeded
    (``path_violation:heat_rate,load_factor``, ``taem_missed:V,gamma``),
    ``+solver`` when re-solves failed on the way. Coarse: the path quantity
    that matters most (load factor, else heat rate, else dynamic pressure)
    or the (35) bound missed (gamma, else V, else h).

    Examples
    --------
    >>> f = {"stop_reason": "taem_missed", "missed_bounds": ["V", "gamma"], "above_limit": [], "failed_solves": 2}
    >>> failure_class(f), failure_class(f, coarse=True)
    ('taem_missed:V,gamma+solver', 'taem_missed:gamma')
    """
    what = f["above_limit"] if f["stop_reason"] == "path_violation" else f.get("missed_bounds", [])
    if coarse:
        order = (("load_factor", "heat_rate", "dynamic_pressure") if f["stop_reason"] == "path_violation"
                 else ("gamma", "V", "h"))
        top = next((w for w in order if w in what), None)
        return f["stop_reason"] + (f":{top}" if top else "")
    return f["stop_reason"] + (":" + ",".join(what) if what else "") + \
        ("+solver" if f.get("failed_solves") and f["stop_reason"] != "solver_failures" else "")


def failure_classes(failures, coarse=False):
    """Count failed runs by :func:`failure_class`, most frequent first.

    Examples
    --------
    >>> failure_classes([{"stop_reason": "taem_missed", "missed_bounds": ["V"], "above_limit": [], "failed_solves": 2}])
    {'taem_missed:V+solver': 1}
    """
    out = {}
    for f in failures:
        key = failure_class(f, coarse)
        out[key] = out.get(key, 0) + 1
    return dict(sorted(out.items(), key=lambda kv: (-kv[1], kv[0])))


def class_draw_means(rows, draws=("CL_scale", "CD_scale", "density_bias", "moment_scale", "effectiveness_scale",
                                  "inertia_error", "disturbance_scale"), n_harmonics=3, coarse=True):
    """Mean unit draw ``u`` of each failure class (and of the runs that met (35)), per draw.

    A class whose mean ``u`` of a draw is far from 0 (the campaign's mean)
    is driven by that draw's high (``u > 0``) or low values.

    Returns
    -------
    dict
        ``{class: {"n": count, draw: mean u, ...}}``; the class of a run
        that met (35) is ``"taem_reached"``.
    """
    names, U = unit_draws(rows, n_harmonics)
    fails = {f["index"]: f for f in classify_failures(rows, n_harmonics=n_harmonics)}
    groups = {}
    for i, r in enumerate(rows):
        f = fails.get(r["index"])
        key = "taem_reached" if f is None else failure_class(f, coarse)
        groups.setdefault(key, []).append(i)
    out = {}
    for key, ii in sorted(groups.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        out[key] = {"n": len(ii)}
        out[key].update({d: float(np.mean(U[ii, names.index(d)])) for d in draws if d in names})
    return out


def paired_outcomes(rows_a, rows_b):
    """Over the indices both campaigns hold: ``{"n", "both", "only_a", "only_b", "neither"}`` of meeting (35)."""
    a = {r["index"]: bool(r.get("meets_taem_tolerance")) for r in rows_a}
    b = {r["index"]: bool(r.get("meets_taem_tolerance")) for r in rows_b}
    common = sorted(set(a) & set(b))
    return {"n": len(common), "both": sum(a[i] and b[i] for i in common),
            "only_a": sum(a[i] and not b[i] for i in common), "only_b": sum(b[i] and not a[i] for i in common),
            "neither": sum(not a[i] and not b[i] for i in common)}


def paired_stop_reasons(rows_a, rows_b):
    """How each run's stop reason moves from campaign ``a`` to campaign ``b`` flown on the same draws.

    Parameters
    ----------
    rows_a, rows_b : list of dict
        Store rows; only the indices both hold are compared, and each such
        pair must carry the same draws (same seed, index and dispersion:
        a change of the guidance or its planning margin only).

    Returns
    -------
    dict
        ``{(reason_a, reason_b): count}``, most frequent first, over the
        common indices.

    Raises
    ------
    ValueError
        A common index whose draws differ (the two campaigns are not paired).

    Examples
    --------
    >>> a = [{"index": 0, "stop_reason": "path_violation", "draw.CL_scale": 1.1},
    ...      {"index": 1, "stop_reason": "taem_missed", "draw.CL_scale": 0.9}]
    >>> b = [dict(a[0], stop_reason="taem_reached"), dict(a[1])]
    >>> paired_stop_reasons(a, b)
    {('path_violation', 'taem_reached'): 1, ('taem_missed', 'taem_missed'): 1}
    >>> paired_stop_reasons(a, [dict(a[0], **{"draw.CL_scale": 1.0})])
    Traceback (most recent call last):
    ...
    ValueError: run 0 has other draws in the two campaigns (draw.CL_scale: 1.1 against 1.0); they are not paired
    """
    a = {r["index"]: r for r in rows_a}
    b = {r["index"]: r for r in rows_b}
    out = {}
    for i in sorted(set(a) & set(b)):
        for k in sorted(set(a[i]) | set(b[i])):
            if k.startswith("draw.") and a[i].get(k) != b[i].get(k):
                raise ValueError(f"run {i} has other draws in the two campaigns ({k}: {a[i].get(k)} against "
                                 f"{b[i].get(k)}); they are not paired")
        key = (a[i].get("stop_reason"), b[i].get("stop_reason"))
        out[key] = out.get(key, 0) + 1
    return dict(sorted(out.items(), key=lambda kv: (-kv[1], str(kv[0]))))


def mcnemar_exact(only_a, only_b):
    """Two-sided exact McNemar p-value of two paired campaigns' discordant runs.

    Under the null hypothesis that both schemes succeed equally often, each
    of the ``only_a + only_b`` discordant runs (met (35) under one scheme
    only) falls on either side with probability 1/2; the p-value is twice
    the smaller binomial tail, at most 1.

    Parameters
    ----------
    only_a, only_b : int
        Runs that met (35) only in campaign ``a`` / only in ``b``
        (:func:`paired_outcomes`), >= 0.

    Returns
    -------
    float
        The p-value (1.0 when there is no discordant run).

    Examples
    --------
    >>> round(mcnemar_exact(0, 10), 6)
    0.001953
    >>> mcnemar_exact(3, 3)
    1.0
    >>> mcnemar_exact(600, 600)      # large campaigns: no overflow
    1.0
    """
    for name, v in (("only_a", only_a), ("only_b", only_b)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ValueError(f"{name} must be a count >= 0; found {v!r}")
    from scipy.stats import binomtest

    n, k = int(only_a) + int(only_b), min(int(only_a), int(only_b))
    if n == 0:
        return 1.0
    return float(binomtest(k, n, 0.5).pvalue)          # two-sided, p = 1/2


def density_masking(rows, reading="min"):
    """How far an on-board density reading falls below each run's true density.

    The flight software senses ``K_L = k_CL k_rho`` and ``K_D = k_CD k_rho``
    (``book/errata.md`` G5) and plans ``qbar`` and the heat rate with a
    density read from them. Its uniform-bias part under-reads the truth's
    density by the factor ``k_rho / k_rho_hat`` (the density waves aside):

    * ``reading="min"`` (default), ``k_rho_hat = min(K_L, K_D)`` (reading
      (d), the package's): ``1 / min(k_CL, k_CD)``, above 1 when either
      coefficient is drawn below nominal; the density allowance ``u``
      covers it up to ``1 / (1 - u)``;
    * ``reading="max"``, ``k_rho_hat = max(K_L, K_D)`` (reading (c) of G5,
      before issue 18's allowance): ``1 / max(k_CL, k_CD)``, above 1 only
      when both are.

    No sensor on board separates that density from the coefficients at
    hypersonic speed.

    Parameters
    ----------
    rows : list of dict
        Store rows with ``draw.CL_scale`` and ``draw.CD_scale``.
    reading : {"max", "min"}, optional

    Returns
    -------
    ndarray
        The under-read factor per row (NaN for a row without draws).

    Examples
    --------
    >>> rows = [{"draw.CL_scale": 0.95, "draw.CD_scale": 0.9}, {}]
    >>> density_masking(rows).round(4).tolist()
    [1.1111, nan]
    >>> density_masking(rows, reading="max").round(4).tolist()
    [1.0526, nan]
    >>> density_masking(rows, reading="mean")
    Traceback (most recent call last):
    ...
    ValueError: reading must be 'max' or 'min'; found 'mean'
    """
    if reading not in ("max", "min"):
        raise ValueError(f"reading must be 'max' or 'min'; found {reading!r}")
    cl, cd = column(rows, "draw.CL_scale"), column(rows, "draw.CD_scale")
    return 1.0 / (np.maximum(cl, cd) if reading == "max" else np.minimum(cl, cd))


def path_ratios(rows):
    """Each run's path maxima over their limits: ``{quantity: array}`` (1 = at the limit).

    The quantities of :func:`path_margins` (``heat_rate``, ``dynamic_pressure``,
    ``load_factor``); NaN for a run that recorded none.
    """
    return {q: column(rows, f"path_max.{q}") / column(rows, f"path_limits.{q}")
            for q in ("heat_rate", "dynamic_pressure", "load_factor")}


def outcome_summary(rows, confidence=0.95):
    """One campaign in one dict: what the robust-guidance chapter tabulates for each store.

    Returns
    -------
    dict
        ``n``, ``k`` (runs inside (35)), ``rate``, ``wilson`` (interval),
        ``stops`` (:func:`stop_reasons`), ``path_violations``, ``missed``
        (``taem_missed``), ``solver_failures`` (runs that stopped on them),
        ``worst_path_ratio`` (``{quantity: largest max / limit}``),
        ``above_1pct`` (runs with a path maximum above 1.01 times its
        limit), ``worst_resolve_s`` (the largest re-solve wall time of all
        runs, s; NaN for an off-line campaign), ``over_interval`` (re-solves
        longer than the update interval, all runs), ``fallbacks`` and
        ``timeouts`` (summed over the runs; 0 when not recorded).
    """
    s = success(rows, confidence)
    stops = stop_reasons(rows)
    ratios = path_ratios(rows)
    worst = {q: float(np.nanmax(a)) if np.isfinite(a).any() else math.nan for q, a in ratios.items()}
    above = np.zeros(len(rows), dtype=bool)
    for a in ratios.values():
        above |= np.nan_to_num(a, nan=0.0) > 1.01
    wr = column(rows, "resolve_budget.worst_resolve_s")
    total = {k: int(np.nansum(column(rows, f"resolve_budget.{k}")))
             for k in ("over_interval", "fallbacks", "timeouts")}
    return {"n": s["n"], "k": s["k"], "rate": s["rate"], "wilson": s["wilson"], "stops": stops,
            "path_violations": stops.get("path_violation", 0), "missed": stops.get("taem_missed", 0),
            "solver_failures": stops.get("solver_failures", 0), "worst_path_ratio": worst,
            "above_1pct": int(above.sum()),
            "worst_resolve_s": float(np.nanmax(wr)) if np.isfinite(wr).any() else math.nan, **total}


#: The stop test (35)'s tolerances on the errors at the ``h_f`` crossing (ft/s, deg);
#: the height error there is zero by construction (the crossing is where h = h_f).
TAIL_TOLERANCES = {"V_ftps": 3.0, "gamma_deg": 0.1}

#: The levels of the tail table: a path maximum over its limit, a terminal error over
#: its tolerance of (35).
TAIL_LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99, 1.0, 1.01)


def exceedance(a, threshold, confidence=0.95, missing="exceeds"):
    """How often a run's value lies above ``threshold``: ``k / n`` with its exact interval.

    Parameters
    ----------
    a : array_like
        One value per run (NaN where the run recorded none).
    threshold : float
        The level; a value strictly above it counts.
    confidence : float, optional
        Two-sided level of the Clopper-Pearson interval (0.95).
    missing : {"exceeds", "drop"}, optional
        A NaN counts as above every level (``"exceeds"``: the run has no
        value because it stopped before it could record one, the
        conservative reading) or is left out of ``n`` (``"drop"``).

    Returns
    -------
    dict
        ``n``, ``k``, ``p`` (``k / n``), ``interval`` (Clopper-Pearson
        ``(lo, hi)``), ``missing`` (the NaN count).

    Examples
    --------
    No run of 1,000 above the level still bounds the probability: the exact
    upper bound is ``1 - 0.025 ** (1 / 1000)``, 3.7/n (the "rule of three"
    of a one-sided 95 % bound is 3.0/n):

    >>> e = exceedance(np.zeros(1000), 0.5)
    >>> e["k"], e["n"], round(e["interval"][1] * 1000, 2)
    (0, 1000, 3.68)
    >>> exceedance([1.0, np.nan], 0.5)["k"], exceedance([1.0, np.nan], 0.5, missing="drop")["n"]
    (2, 1)
    >>> exceedance([1.0], 0.5, missing="skip")
    Traceback (most recent call last):
    ...
    ValueError: missing must be 'exceeds' or 'drop'; found 'skip'
    """
    if missing not in ("exceeds", "drop"):
        raise ValueError(f"missing must be 'exceeds' or 'drop'; found {missing!r}")
    threshold = check_real("threshold", threshold)
    a = np.asarray(a, dtype=float).ravel()
    nan = ~np.isfinite(a)
    if missing == "drop":
        n, k = int((~nan).sum()), int((a[~nan] > threshold).sum())
    else:
        n, k = a.size, int((a[~nan] > threshold).sum() + nan.sum())
    if n == 0:
        raise ValueError("need at least one run with a value; found none")
    return {"n": n, "k": k, "p": k / n, "interval": clopper_pearson_interval(k, n, confidence),
            "missing": int(nan.sum())}


def quantile_interval(a, q, confidence=0.95):
    """The ``q``-quantile of the runs' values with a distribution-free interval.

    The interval is between two order statistics ``x_(l) <= x_(u)`` (1-based),
    chosen from the binomial law of the count below the true quantile:
    ``P(x_(l) <= xi_q <= x_(u)) = F(u - 1) - F(l - 1) >= confidence`` with
    ``F`` the ``Binomial(n, q)`` distribution function, each tail at most
    ``(1 - confidence) / 2``. It assumes nothing about the distribution; where
    ``n`` is too small for a tail (e.g. the 99.9th percentile of 1,000 runs),
    that end is infinite, not a guess.

    Parameters
    ----------
    a : array_like
        One value per run; NaN entries are left out.
    q : float
        The quantile, ``0 < q < 1``.
    confidence : float, optional
        Two-sided level (0.95).

    Returns
    -------
    dict
        ``n``, ``estimate`` (the order statistic ``x_(ceil(n q))``,
        :func:`numpy.quantile` with ``method="inverted_cdf"``, which the
        interval always holds), ``lo``, ``hi`` (``-inf``
        / ``inf`` where unbounded), ``coverage`` (the interval's exact level).

    Examples
    --------
    >>> r = quantile_interval(np.arange(1.0, 101.0), 0.5)
    >>> r["lo"], r["hi"], round(r["coverage"], 4)
    (40.0, 61.0, 0.9648)
    >>> quantile_interval(np.arange(100.0), 0.99)["hi"]
    inf
    >>> quantile_interval([1.0, 2.0], 1.0)
    Traceback (most recent call last):
    ...
    rlv_igc.errors.DomainError: q must be in (0.0, 1.0); found 1.0
    """
    q = check_real("q", q, low=0.0, high=1.0, low_open=True, high_open=True)
    confidence = _check_confidence(confidence)
    from scipy.stats import binom

    x = np.sort(np.asarray(a, dtype=float).ravel())
    x = x[np.isfinite(x)]
    n = x.size
    if n == 0:
        raise ValueError("need at least one finite value; found none")
    tail = (1.0 - confidence) / 2.0
    # largest l with P(B <= l - 1) <= tail, smallest u with P(B <= u - 1) >= 1 - tail
    l = int(binom.ppf(tail, n, q))
    if l >= 1 and binom.cdf(l - 1, n, q) > tail:
        l -= 1
    u = int(binom.ppf(1.0 - tail, n, q)) + 1
    cov = float((binom.cdf(u - 1, n, q) if u <= n else 1.0) - (binom.cdf(l - 1, n, q) if l >= 1 else 0.0))
    return {"n": n, "estimate": float(np.quantile(x, q, method="inverted_cdf")),
            "lo": float(x[l - 1]) if l >= 1 else -math.inf,
            "hi": float(x[u - 1]) if u <= n else math.inf, "coverage": cov}


def tail_values(rows):
    """Each run's path maxima over their limits and errors at the ``h_f`` crossing over their tolerances.

    Returns
    -------
    dict
        ``{name: array}`` (1 = at the limit or the tolerance of (35)):
        ``heat_rate``, ``dynamic_pressure``, ``load_factor``
        (:func:`path_ratios`), and ``V_ftps``, ``gamma_deg`` (the error at the
        ``h_f`` crossing over :data:`TAIL_TOLERANCES`, NaN for a run that did
        not cross ``h_f``). All runs, whatever their outcome.
    """
    out = dict(path_ratios(rows))
    for key, tol in TAIL_TOLERANCES.items():
        out[key] = column(rows, f"terminal_error.at_h_f_crossing.{key}") / tol
    return out


def tail_table(rows, levels=TAIL_LEVELS, q=0.99, confidence=0.95):
    """The tail statistics of one campaign: per quantity of :func:`tail_values`, its tails.

    Returns
    -------
    list of dict
        One row per quantity: ``quantity``, ``n``, ``missing`` (runs with no
        value, counted above every level), ``median``, ``quantile``
        (:func:`quantile_interval` at ``q``), ``max``, and ``exceed``:
        ``{level: exceedance(...)}``.
    """
    out = []
    for name, a in tail_values(rows).items():
        finite = a[np.isfinite(a)]
        out.append({"quantity": name, "n": int(a.size), "missing": int(a.size - finite.size),
                    "median": float(np.median(finite)) if finite.size else math.nan,
                    "quantile": quantile_interval(finite, q, confidence) if finite.size else None,
                    "max": float(finite.max()) if finite.size else math.nan,
                    "exceed": {lv: exceedance(a, lv, confidence) for lv in levels}})
    return out
