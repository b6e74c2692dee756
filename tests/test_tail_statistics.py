"""Issue 20 §4: the tail statistics of the 1,000-run store, and the store itself.

The estimators are checked against textbook values and against their own
promise (the coverage of a distribution-free quantile interval, seeded); the
store is checked against its settings and against ``case1-robust``, whose
200 draws are its first 200.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hst

from rlv_igc.campaign import CampaignSpec, draw, robust
from rlv_igc.campaign import statistics as st
from rlv_igc.errors import DomainError

SEED = 20261213

values = hst.lists(hst.floats(-1e3, 1e3, allow_nan=False), min_size=1, max_size=60)


def test_the_median_interval_of_100_values_is_the_textbook_one():
    # n = 100: x_(40) .. x_(61), exact level 0.9648 (Conover, Practical Nonparametric Statistics)
    r = st.quantile_interval(np.arange(1.0, 101.0), 0.5)
    assert (r["lo"], r["hi"]) == (40.0, 61.0) and abs(r["coverage"] - 0.9648) < 1e-4


def test_no_exceedance_in_n_runs_bounds_the_probability_by_the_exact_upper_limit():
    for n in (50, 200, 1000):
        e = st.exceedance(np.zeros(n), 0.0)
        assert e["k"] == 0 and e["interval"][0] == 0.0
        assert abs(e["interval"][1] - (1 - 0.025 ** (1 / n))) < 1e-12
        assert 3.0 / n < e["interval"][1] < 3.7 / n            # between the rules of three


def test_the_quantile_interval_covers_the_true_quantile_as_often_as_it_says():
    """Seeded: 2,000 samples of 300 exponentials; the 0.95 quantile is ln 20."""
    rng = np.random.default_rng([SEED, 20])
    xi = math.log(20.0)
    hits, cov = 0, None
    for _ in range(2000):
        r = st.quantile_interval(rng.exponential(size=300), 0.95)
        hits += r["lo"] <= xi <= r["hi"]
        cov = r["coverage"]
    # the exact level is the same for every sample (it depends on n and q only)
    assert cov >= 0.95
    sd = math.sqrt(cov * (1 - cov) / 2000)
    assert abs(hits / 2000 - cov) < 4 * sd, (hits, cov)


@settings(max_examples=60, deadline=None)
@given(values, hst.floats(0.01, 0.99))
def test_a_quantile_interval_brackets_its_estimate_and_reads_order_statistics(a, q):
    r = st.quantile_interval(a, q)
    assert r["lo"] <= r["estimate"] <= r["hi"]
    assert 0.95 <= r["coverage"] <= 1.0
    for end in (r["lo"], r["hi"]):
        assert math.isinf(end) or end in a


@settings(max_examples=60, deadline=None)
@given(values, hst.floats(-1e3, 1e3), hst.floats(0.0, 10.0))
def test_exceedance_never_rises_with_the_level_and_its_interval_holds_the_estimate(a, x, dx):
    a0 = list(a)
    e1, e2 = st.exceedance(a, x), st.exceedance(a, x + dx)
    assert e2["k"] <= e1["k"] and e1["k"] == sum(v > x for v in a)
    for e in (e1, e2):
        assert e["interval"][0] <= e["p"] <= e["interval"][1]
    assert a == a0                                         # the input is left as it was


def test_a_run_without_a_value_counts_above_every_level_unless_dropped():
    a = [0.1, np.nan, 0.2]
    assert st.exceedance(a, 10.0)["k"] == 1 and st.exceedance(a, 10.0)["missing"] == 1
    assert st.exceedance(a, 10.0, missing="drop") | {"interval": None} == {
        "n": 2, "k": 0, "p": 0.0, "interval": None, "missing": 1}


def test_bad_tail_inputs_get_named_errors():
    with pytest.raises(ValueError, match="at least one run"):
        st.exceedance([np.nan], 0.0, missing="drop")
    with pytest.raises(ValueError, match="missing must be"):
        st.exceedance([1.0], 0.0, missing="ignore")
    with pytest.raises(DomainError, match="q must be in"):
        st.quantile_interval([1.0], 0.0)
    with pytest.raises(ValueError, match="at least one finite"):
        st.quantile_interval([np.nan], 0.5)
    with pytest.raises(DomainError, match="confidence"):
        st.quantile_interval([1.0], 0.5, confidence=1.0)


def _row(i, heat, v_err, crossed=True):
    r = {"index": i, "path_max.heat_rate": heat, "path_limits.heat_rate": 70.0,
         "path_max.dynamic_pressure": 300.0, "path_limits.dynamic_pressure": 400.0,
         "path_max.load_factor": 2.0, "path_limits.load_factor": 2.5}
    if crossed:
        r |= {"terminal_error.at_h_f_crossing.V_ftps": v_err,
              "terminal_error.at_h_f_crossing.gamma_deg": 0.01}
    return r


def test_the_tail_table_reads_limits_and_tolerances_of_35():
    rows = [_row(0, 70.7, 1.5), _row(1, 35.0, 0.3), _row(2, 63.0, None, crossed=False)]
    tab = {r["quantity"]: r for r in st.tail_table(rows, levels=(0.05, 1.0, 1.01))}
    assert set(tab) == {"heat_rate", "dynamic_pressure", "load_factor", "V_ftps", "gamma_deg"}
    assert tab["heat_rate"]["max"] == pytest.approx(1.01)
    assert tab["heat_rate"]["exceed"][1.0]["k"] == 1                    # 70.7 > 70
    assert tab["V_ftps"]["missing"] == 1 and tab["V_ftps"]["median"] == pytest.approx(0.3)
    # the run that never crossed h_f counts above every level, even 1.01 of the tolerance
    assert tab["V_ftps"]["exceed"][1.01]["k"] == 1 and tab["V_ftps"]["exceed"][0.05]["k"] == 3


def test_the_tail_figure_draws_the_exceedance_of_its_rows():
    import matplotlib

    matplotlib.use("Agg")
    from rlv_igc.figures import robust as frob

    rows = [_row(i, 60.0 + 0.1 * i, 0.03 * i) for i in range(100)]
    out = frob.tail_figure(rows, n_levels=50)
    vals = st.tail_values(rows)
    for q, lv in out["levels"].items():
        want = [np.mean(vals[q] > x) for x in lv]
        assert np.array_equal(out["p"][q], want), q
        assert np.all(out["lo"][q] <= out["p"][q]) and np.all(out["p"][q] <= out["hi"][q])
    matplotlib.pyplot.close(out["figure"])
    with pytest.raises(ValueError, match="n_levels"):
        frob.tail_figure(rows, n_levels=1)


@pytest.fixture(scope="module")
def tail_store():
    return st.load(st.committed_store(robust.TAIL_STORE))


def test_the_1000_run_store_flies_case1_robusts_scheme_on_its_draws(tail_store):
    rows, settings_, prov = tail_store
    spec = CampaignSpec.from_settings(settings_)
    want = {**robust.ROBUST_CAMPAIGNS["case1-robust"]["settings"], "runs": 1000}
    for key, value in want.items():
        assert getattr(spec, key) == value, (key, getattr(spec, key), value)
    assert spec.seed == SEED and spec.guidance == "online"
    idx = [r["index"] for r in rows]
    assert idx == sorted(set(idx)) and set(idx) <= set(range(1000))        # no duplicate
    assert len(rows) >= 200
    for r in rows[:: max(1, len(rows) // 20)]:
        d = draw(spec.dispersion, spec.seed, r["index"])
        assert all(r[f"draw.{k}"] == v for k, v in d.items()), r["index"]
    assert prov is not None and prov["git_commit"] and not prov["dirty"]
    assert all(r["error"] is None for r in rows)


def test_the_1000_run_store_agrees_with_case1_robust_on_the_shared_draws(tail_store):
    """The same draws flown at two commits whose flights differ at rounding level only: the
    same outcome, and the errors at h_f agree at the resolution the replay tests use."""
    rows = tail_store[0]
    ref = {r["index"]: r for r in st.load(st.committed_store("case1-robust"))[0]}
    shared = [r for r in rows if r["index"] in ref]
    counts = st.paired_stop_reasons(shared, [ref[r["index"]] for r in shared])   # same draws
    assert sum(counts.values()) == len(shared) >= 100
    for r in shared:
        o = ref[r["index"]]
        assert r["stop_reason"] == o["stop_reason"], r["index"]
        for key, tol in (("V_ftps", 0.3), ("gamma_deg", 0.01)):
            k = f"terminal_error.at_h_f_crossing.{key}"
            assert abs(r[k] - o[k]) <= tol, (r["index"], key, r[k], o[k])
