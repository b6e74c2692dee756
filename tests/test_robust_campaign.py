"""Issue 18's campaigns: the committed robust-guidance stores, their pairing, and the must-shows.

The stores are listed once, in :data:`rlv_igc.campaign.robust.ROBUST_CAMPAIGNS`;
``notebooks/robust_campaign.ipynb`` shows the same rows. The replay and the
corner flights fly (marked slow); everything else reads the stores.
"""

import math

import numpy as np
import pytest

from rlv_igc.campaign import CampaignSpec, draw, robust, run_one
from rlv_igc.campaign import statistics as st
from tests.tolerances import assert_row_replays


class _Stores(dict):
    """The committed stores, each loaded once, when first asked for."""

    def __missing__(self, name):
        self[name] = st.load(st.committed_store(name))
        return self[name]


@pytest.fixture(scope="module")
def stores():
    return _Stores()


@pytest.fixture(scope="module")
def baseline():
    return st.load(st.committed_store(robust.BASELINE_STORE))[0]


@pytest.mark.parametrize("name", sorted(robust.ROBUST_CAMPAIGNS))
def test_each_store_is_complete_flies_its_settings_and_the_campaign_draws(stores, name):
    rows, settings, prov = stores[name]
    spec = CampaignSpec.from_settings(settings)
    for key, want in robust.ROBUST_CAMPAIGNS[name]["settings"].items():
        assert getattr(spec, key) == want, (name, key, getattr(spec, key), want)
    assert spec.seed == 20261213 and spec.guidance == "online"
    assert [r["index"] for r in rows] == list(range(spec.runs))           # complete, no duplicate
    for r in rows[:: max(1, len(rows) // 10)]:                         # the draws of its own seed
        d = draw(spec.dispersion, spec.seed, r["index"])
        assert all(r[f"draw.{k}"] == v for k, v in d.items()), (name, r["index"])
    assert prov is not None and prov["git_commit"] and not prov["dirty"]
    assert all(r["error"] is None for r in rows), [r["index"] for r in rows if r["error"]]


@pytest.mark.parametrize("name", [n for n in sorted(robust.ROBUST_CAMPAIGNS)
                                  if robust.ROBUST_CAMPAIGNS[n]["settings"]["case"] == 1
                                  and "paper" not in n])
def test_the_case1_stores_pair_with_case1_online_draw_for_draw(stores, baseline, name):
    counts = st.paired_stop_reasons(stores[name][0], baseline)     # raises on other draws
    assert sum(counts.values()) == len(stores[name][0])


def test_the_default_scheme_meets_35_in_at_least_95_percent_of_the_dispersed_draws(stores):
    """Issue 18's must-show: >= 95 % of the 200 case1-online draws and of the dispersed Case 2 runs."""
    for name, n in (("case1-robust", 200), ("case2-robust", 100)):
        s = st.success(stores[name][0])
        assert s["n"] == n and s["rate"] >= 0.95, (name, s["k"], s["n"])
    assert st.success(stores["case1-paper-robust"][0])["k"] == 50          # stays 50/50


def test_no_default_flight_stops_on_or_ends_above_1_01_of_a_path_limit(stores):
    for name in ("case1-robust", "case2-robust", "case1-paper-robust"):
        rows = stores[name][0]
        s = st.outcome_summary(rows)
        assert s["path_violations"] == 0, name
        for q, worst in s["worst_path_ratio"].items():
            assert worst <= 1.01, (name, q, worst)


def test_every_default_flight_reports_its_worst_resolve_and_its_fallbacks(stores):
    for name in ("case1-robust", "case2-robust"):
        rows = stores[name][0]
        for r in rows:
            assert math.isfinite(r["resolve_budget.worst_resolve_s"])
            assert r["resolve_budget.fallbacks"] >= 0 and r["resolve_budget.resolves"] > 0
            # the fixed clock: no budget (wall times are reported, never checked: they are timings)
            assert r["resolve_budget.budget_s"] is None and r["resolve_budget.interval_s"] == 1.0


def test_the_estimates_of_the_dispersed_flights_are_the_truths_multipliers(stores):
    """Without navigation error, a flight's final K_L, K_D are its truth's CL and CD factors times
    its density factor at the final altitude (bias and waves), to the IMU's 100 ppm and noise."""
    from rlv_igc.campaign.dispersion import Dispersion

    from rlv_igc.paper import TAEM_ORIGINAL

    rows = stores["case1-robust"][0]
    lam = Dispersion().density_wavelengths
    errs = {"lift": [], "drag": []}
    for r in rows:
        if not r["meets_taem_tolerance"]:
            continue
        h = TAEM_ORIGINAL["h"]                        # the TAEM altitude h_f, within 30 ft
        rho = 1.0 + r["draw.density_bias"] + sum(
            r[f"draw.density_a{i}"] * np.sin(2 * np.pi * h / lam[i] + r[f"draw.density_phi{i}"])
            for i in range(3))
        for part, coef in (("lift", "CL"), ("drag", "CD")):
            errs[part].append(abs(r[f"aero_scale_estimate.{part}_scale"]
                                  / (r[f"draw.{coef}_scale"] * rho) - 1.0))
    # 30 ft of altitude moves the 20 kft harmonic by 0.03 * 2 pi * 30 / 20000 = 3e-4; the
    # filter's lag (tau = 0.5 s) on the waves at the final sink rate is of order 1e-3
    for part, e in errs.items():
        assert len(e) > 100 and max(e) < 5e-3, (part, max(e))


def test_statistics_of_the_chapter():
    rows = [{"index": 0, "meets_taem_tolerance": True, "stop_reason": "taem_reached",
             "path_max.heat_rate": 69.0, "path_limits.heat_rate": 70.0,
             "path_max.dynamic_pressure": 410.0, "path_limits.dynamic_pressure": 400.0,
             "path_max.load_factor": 2.5, "path_limits.load_factor": 2.5,
             "resolve_budget.worst_resolve_s": 0.3, "resolve_budget.over_interval": 0,
             "resolve_budget.fallbacks": 2, "resolve_budget.timeouts": 0,
             "draw.CL_scale": 0.95, "draw.CD_scale": 0.92},
            {"index": 1, "meets_taem_tolerance": False, "stop_reason": "taem_missed"}]
    s = st.outcome_summary(rows)
    assert (s["n"], s["k"], s["missed"], s["above_1pct"], s["fallbacks"]) == (2, 1, 1, 1, 2)
    assert s["worst_path_ratio"]["dynamic_pressure"] == pytest.approx(1.025)
    assert s["worst_resolve_s"] == 0.3
    np.testing.assert_allclose(st.density_masking(rows), [1 / 0.92, np.nan])       # min reading
    np.testing.assert_allclose(st.density_masking(rows, reading="max"), [1 / 0.95, np.nan])
    # a 1,000-run paired campaign: no overflow, and the exact tail agrees with McNemar's
    # chi-square test with continuity correction, erfc(z / sqrt 2), z = (|b - c| - 1) / sqrt(b + c)
    assert st.mcnemar_exact(600, 600) == 1.0
    z = (abs(460 - 540) - 1) / math.sqrt(1000)
    assert st.mcnemar_exact(460, 540) == pytest.approx(math.erfc(z / math.sqrt(2)), rel=0.02)
    # McNemar: 10 discordant pairs all one way; symmetric; bad counts refused
    assert st.mcnemar_exact(0, 10) == pytest.approx(2 / 1024)
    assert st.mcnemar_exact(7, 2) == st.mcnemar_exact(2, 7) == pytest.approx(2 * 46 / 512)
    with pytest.raises(ValueError, match="count"):
        st.mcnemar_exact(-1, 3)


def test_each_ablation_costs_what_the_chapter_says(stores):
    """The ablations on the first 50 draws, paired with the default scheme's runs."""
    base = [r for r in stores["case1-robust"][0] if r["index"] < 50]
    assert st.outcome_summary(base)["k"] == 50
    for name in robust.ABLATIONS:                   # no ablation saves a run the default loses
        assert st.paired_outcomes(base, stores[name][0])["only_b"] == 0, name
    # the estimates: without them most flights miss (35) at h_f or end on failed re-solves
    no_e = st.outcome_summary(stores["case1-robust-no-estimator"][0])
    assert no_e["k"] <= 25 and no_e["missed"] + no_e["solver_failures"] == 50 - no_e["k"]
    # the density allowance: u = 0 stops on the heat rate, where min(K_L, K_D) under-reads the
    # truth's density by more than 4 % (errata G5)
    no_u = stores["case1-robust-density0"][0]
    p = st.paired_outcomes(base, no_u)
    assert p["only_a"] >= 8 and st.mcnemar_exact(p["only_a"], p["only_b"]) < 0.01
    fails = st.classify_failures(no_u)
    assert all(f["stop_reason"] == "path_violation" and "heat_rate" in f["above_limit"]
               for f in fails)
    under = dict(zip([r["index"] for r in no_u], st.density_masking(no_u)))
    assert min(under[f["index"]] for f in fails) > 1.04
    # the limiter: without it, stops on the load factor only
    no_p = st.classify_failures(stores["case1-robust-no-protection"][0])
    assert no_p and all(f["above_limit"] == ["load_factor"] for f in no_p)
    # the terminal feedback: without it every run still meets (35), with larger crossing errors
    hold = stores["case1-robust-hold"][0]
    assert st.outcome_summary(hold)["k"] == 50
    V_fb = st.terminal_errors(base, "at_h_f_crossing")["V_ftps"]
    V_hold = st.terminal_errors(hold, "at_h_f_crossing")["V_ftps"]
    assert np.nanmedian(V_hold) > 1.5 * np.nanmedian(V_fb)
    assert np.nanmax(V_hold) > 3.0 * np.nanmax(V_fb)


def test_the_figures_draw_the_statistics(stores):
    import matplotlib

    matplotlib.use("Agg")
    from rlv_igc.figures import robust as frob

    rows = stores["case1-robust"][0]
    before = st.load(st.committed_store(robust.BASELINE_STORE))[0]
    out = frob.path_ratio_figure({"default": rows, "before": before})
    for lab, runs in (("default", rows), ("before", before)):
        for q, a in st.path_ratios(runs).items():
            drawn = out["counts"][lab][q]
            assert drawn.sum() == np.isfinite(a).sum(), (lab, q)       # one count per run
            assert drawn[0] == np.sum(a[np.isfinite(a)] <= out["bins"][1]), (lab, q)
    # case1-online has dynamic-pressure maxima below the axis: they sit in its first bin
    assert out["counts"]["before"]["dynamic_pressure"][0] > 0
    rt = frob.resolve_time_figure(rows)
    np.testing.assert_array_equal(rt["worst"], st.column(rows, "resolve_budget.worst_resolve_s"))
    with pytest.raises(ValueError, match="interval"):
        frob.resolve_time_figure(rows, interval=0.0)


@pytest.mark.slow
@pytest.mark.parametrize("name, index", [("case1-robust", 0), ("case2-robust", 1)])
def test_a_committed_robust_row_replays(stores, name, index):
    rows, settings, _ = stores[name]
    assert_row_replays(rows[index], run_one(CampaignSpec.from_settings(settings), index))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["corner1", "corner2"])
def test_the_corner_flights_meet_35_and_their_estimates_are_within_3_percent(name):
    """Issue 18's must-show: both corners meet (35); over the second half the estimates are
    within 3 % of the truth's K_L, K_D (measured: a few 1e-4)."""
    from rlv_igc.campaign import corners

    h = corners.corner_flight(name)
    s = h.meta["summary"]
    assert s["meets_taem_tolerance"], (s["stop_reason"], s["terminal_error"])
    eL, eD = corners.estimate_errors(h, corners.expected_multipliers(name))
    assert eL < 0.03 and eD < 0.03, (eL, eD)
    assert eL < 3e-3 and eD < 3e-3, (eL, eD)                     # and far inside it
    for q, lim in s["path_limits"].items():
        assert s["path_max"][q] <= 1.01 * lim, (q, s["path_max"][q], lim)


def test_the_density_allowance_is_the_campaigns_coefficient_half_width():
    # DENSITY_UNCERTAINTY (a surrogate) is defined as the campaign's CL and CD half-width
    from rlv_igc.campaign.dispersion import Dispersion
    from rlv_igc.simulation import DENSITY_UNCERTAINTY

    assert DENSITY_UNCERTAINTY == Dispersion().CL == Dispersion().CD
