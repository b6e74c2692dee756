"""The Sect. 4 figure functions return the arrays of the named flights they draw.

``rlv_igc.figures.closed_loop`` only selects channels and converts units;
these tests check that what a figure returns is the flight's own data (shapes,
units), that the limits it draws are the summary's, that Table 1's rows are
the summaries and the paper's values come from ``rlv_igc.paper.REPORTED``,
and that every panel is labelled with units at >= 150 dpi.
"""

import numpy as np
import pytest

from rlv_igc.figures import closed_loop as fc
from rlv_igc.paper import DELTA_LIMIT, REPORTED

CASES = ("case1/+0.3", "case1/-0.3", "case2/+0.3", "case2/-0.3")
PAPER = ("case1/paper/+0.3", "case1/paper-uncompensated/+0.3")


def test_flights_argument_is_checked():
    with pytest.raises(ValueError, match="at least one History"):
        fc.fig2_attitude({})
    with pytest.raises(TypeError, match="History or a dict"):
        fc.fig2_attitude([1, 2])


@pytest.fixture(scope="module")
def flights():
    from rlv_igc.simulation.runs import named_flight

    return {n: named_flight(n) for n in CASES}


@pytest.fixture(scope="module")
def pair(flights):
    return {n: flights[n] for n in ("case1/+0.3", "case2/+0.3")}


def _close(d):
    import matplotlib.pyplot as plt

    fig = d.pop("figure")
    assert fig.dpi >= 150
    for ax in fig.axes:
        if ax.get_xlabel() or ax.get_ylabel():
            assert ax.get_title(loc="left"), "every panel carries its (a), (b), ... tag"
        if ax.get_ylabel():
            assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel(), f"no unit in {ax.get_ylabel()!r}"
    plt.close(fig)
    return fig


def _hlines(ax):
    return [ln.get_ydata()[0] for ln in ax.lines if len(set(np.atleast_1d(ln.get_ydata()))) == 1]


@pytest.mark.slow
def test_table1_rows_are_the_summaries_beside_the_paper(flights):
    rows = fc.table1(flights)
    ours = [r for r in rows if r["source"] == "ours"]
    assert [r["flight"] for r in ours] == list(CASES)
    for r in ours:
        s = flights[r["flight"]].meta["summary"]
        assert r["feedback_count"] == s["feedback_count"] == len(flights[r["flight"]].meta["updates"]["update_t"])
        assert r["h_ft"] == s["terminal_error"]["at_stop"]["h_ft"] <= 30.0          # eq. (35)
        assert r["V_ftps"] == s["terminal_error"]["at_stop"]["V_ftps"] <= 3.0
        assert r["gamma_deg"] == s["terminal_error"]["at_stop"]["gamma_deg"] <= 0.1
        assert r["mean_update_s"] == s["solve_time_s"]["mean"]
        assert r["stop"] == "taem_reached" and r["guidance_period_s"] == 1.0
        assert r["case"] == (2 if r["flight"].startswith("case2") else 1)
    p1, p2 = [r for r in rows if r["source"] == "paper"]
    assert (p1["feedback_count"], p1["mean_update_s"], p1["h_ft"], p1["V_ftps"], p1["gamma_deg"]) == (
        REPORTED["feedback_updates"], REPORTED["resolve_time_s"]["mean"], REPORTED["terminal_error"]["h_ft"],
        REPORTED["terminal_error"]["V_ft_s"], REPORTED["terminal_error"]["gamma_deg"])
    assert (p1["feedback_count"], p1["mean_update_s"]) == (1818, 0.5806)             # Table 1 as printed
    assert p2["max_update_s"] == REPORTED["retarget_max_resolve_s"] == 3.1316
    md = fc.table1_markdown(rows)
    assert md.count("\n") == len(rows) + 1 and "1,818" in md and "3.1316" in md


@pytest.mark.slow
def test_fig2_update_times_are_the_updates_of_each_flight(flights):
    d = fc.fig2_update_times(flights)
    fig = _close(d)
    for n, h in flights.items():
        u = h.meta["updates"]
        assert np.array_equal(d[n]["solve_time"], u["solve_time"])
        assert np.array_equal(d[n]["update_t"], u["update_t"])
        assert d[n]["update_number"][0] == 1 and d[n]["update_number"].size == u["update_t"].size
        assert d[n]["panel"] == ("b" if n.startswith("case2") else "a")
        assert d[n]["guidance_period"] == h.case.guidance_period
    tr = flights["case2/+0.3"].meta["summary"]["retarget_time_s"]
    k = d["case2/+0.3"]["retarget_update"]
    assert d["case2/+0.3"]["update_t"][k - 1] >= tr > d["case2/+0.3"]["update_t"][k - 2]
    assert d["paper"] == {"mean": 0.5806, "min": 0.4, "max": 1.85, "case2_max": 3.1316}
    a, b = fig.axes
    assert 0.5806 in _hlines(a) and 1.0 in _hlines(a) and 3.1316 in _hlines(b)
    assert a.get_legend() is not None and b.get_legend() is not None


@pytest.mark.slow
def test_fig2_attitude_and_trajectory_are_the_flights_in_deg_and_ft(pair):
    d = fc.fig2_attitude(pair)
    fig = _close(d)
    assert len(fig.axes) == 2
    for n, h in pair.items():
        assert np.allclose(d[n]["alpha"], np.rad2deg(h.alpha)) and np.allclose(d[n]["sigma_cmd"], np.rad2deg(h.sigma_cmd))
        assert d[n]["t"].shape == d[n]["alpha_cmd"].shape == h.t.shape
    d = fc.fig2_trajectory(pair)
    fig = _close(d)
    assert len(fig.axes) == 2 and fig.axes[0].name == "3d"
    for n, h in pair.items():
        assert np.array_equal(d[n]["h"], h.h)
        assert np.allclose(d[n]["lon"], np.rad2deg(h.lon)) and np.allclose(d[n]["lat"], np.rad2deg(h.lat))
        assert d[n]["taem"] == h.meta["summary"]["taem"]
    assert d["case2/+0.3"]["taem"]["V_ftps"] == 2000.0 and d["case1/+0.3"]["taem"]["V_ftps"] == 2500.0


@pytest.mark.slow
def test_fig3_errors_are_flown_minus_command_one_panel_each(flights):
    h = flights["case1/+0.3"]
    d = fc.fig3_tracking(h)
    fig = _close(d)
    assert len(fig.axes) == 6
    e = d["case1/+0.3"]
    assert e["attitude_error_deg"].shape == e["rate_error_degps"].shape == (h.t.size, 3)
    assert np.allclose(e["attitude_error_deg"][:, 2], np.rad2deg(h.sigma - h.sigma_cmd))
    assert np.allclose(e["rate_error_degps"][:, 0], np.rad2deg(h.p - h.p_cmd))
    late = h.t >= 20.0
    assert np.isclose(np.abs(e["attitude_error_deg"][late, 1]).max(), h.meta["summary"]["max_tracking_error_deg"]["beta"])


@pytest.mark.slow
def test_fig4_draws_the_summary_limits(pair):
    d = fc.fig4_path(pair)
    fig = _close(d)
    assert len(fig.axes) == 6
    for n, h in pair.items():
        s = h.meta["summary"]
        assert d[n]["limits"] == s["path_limits"]
        for key in ("heat_rate", "dynamic_pressure", "load_factor"):
            assert np.array_equal(d[n][key], getattr(h, key))
            assert d[n][key].max() == pytest.approx(s["path_max"][key])
            assert d[n]["planning_limits"][key] == pytest.approx(s["path_limits"][key] * (1 - h.case.path_margin))
        assert d[n]["M"].shape == (h.t.size, 3)
    lim = pair["case1/+0.3"].meta["summary"]["path_limits"]
    for ax, key in zip(fig.axes[:3], ("heat_rate", "dynamic_pressure", "load_factor")):
        assert lim[key] in _hlines(ax)


@pytest.mark.slow
def test_fig5_eight_panels_of_the_deflections(pair):
    d = fc.fig5_deflections(pair)
    fig = _close(d)
    assert len(fig.axes) == 8
    assert d["limit_deg"] == pytest.approx(np.rad2deg(DELTA_LIMIT)) == pytest.approx(40.0)
    for n, h in pair.items():
        assert d[n]["delta_deg"].shape == (h.t.size, 8)
        assert np.abs(d[n]["delta_deg"]).max() == pytest.approx(h.meta["summary"]["max_deflection_deg"])
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert all(any(fc.SURFACE_LABELS[s] in t for t in titles) for s in fc.SURFACE_NAMES)


@pytest.mark.slow
def test_paper_gains_fly_compensated_and_diverge_uncompensated():
    from rlv_igc.simulation.runs import named_flight

    paper = {n: named_flight(n) for n in PAPER}
    d = fc.paper_gains_flights(paper)
    _close(d)
    ok, bad = d[PAPER[0]], d[PAPER[1]]
    assert ok["stop_reason"] == "taem_reached" and bad["stop_reason"] == "path_violation"
    assert 30.0 < bad["flight_time_s"] < 45.0                                  # ~37 s
    assert bad["load_factor"].max() > 1.02 * bad["limit"]
    assert np.all(np.abs(ok["jump_sigma_deg"]) < 1e-9) and bad["jump_sigma_deg"].max() > 1.0   # rounding-level with compensation
    assert ok["t"].max() <= 60.0 and ok["switch_t"].size == ok["jump_alpha_deg"].size
