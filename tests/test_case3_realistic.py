"""Case 3 on the realistic vehicle (issue 19 section 5): the settings, the hard-over through an
actuator, the committed stores and the physics of their rows.

The realistic vehicle (:func:`rlv_igc.vehicle.realistic_vehicle`: winged-cone moment tables,
hydraulic actuators, the Orbiter's aft jets with the pitch jets kept to Mach 1) flies the
``"all"`` table (run 0 the reference; runs 1-8 stuck, 9-16 hard-over to +40 deg, 17-24 to
-40 deg) with the failure at 100 s (``case3-realistic``) and at the reference flight's
peak-q-bar time :data:`rlv_igc.campaign.PEAK_QBAR_TIME` (``case3-realistic-peakq``).
"""

import json

import numpy as np
import pytest

from rlv_igc.campaign import (FAILURE_TIME, PEAK_QBAR_TIME, CampaignSpec, Dispersion,
                              case3_runs, effector_set_settings, failure_analysis, failure_case,
                              failure_run, failure_verdict)
from rlv_igc.campaign import statistics as st
from rlv_igc.errors import DataFileError, DomainError
from rlv_igc.simulation.closed_loop import fly
from rlv_igc.vehicle import realistic_vehicle
from rlv_igc.vehicle.moments import SURFACES

#: The committed stores: their failure time (s), table and runs. At peak q-bar the hard-over
#: and the stuck tables are two stores (flown one after the other, each with its reference).
STORES = {"case3-realistic": (FAILURE_TIME, "all", 25),
          "case3-realistic-peakq": (PEAK_QBAR_TIME, "hardover", 17),
          "case3-realistic-peakq-stuck": (PEAK_QBAR_TIME, "stuck", 9)}

#: The Sect. 4 options the realistic vehicle's Case 1 is flown with (NAMED_FLIGHTS["case1/+0.3"]).
SECT4 = dict(path_protection=False, density_uncertainty=0.0)


@pytest.fixture(scope="module")
def vehicle():
    return realistic_vehicle()


# --- the settings ------------------------------------------------------------------------

def test_all_table_is_stuck_then_both_hardovers():
    assert case3_runs("all") == 25
    runs = [failure_run(i, "all") for i in range(1, 25)]
    assert runs == ([(j, "stuck") for j in range(8)] + [(j, "hardover+") for j in range(8)]
                    + [(j, "hardover-") for j in range(8)])
    with pytest.raises(DomainError, match=r"in 0..24 .*; found 25"):
        failure_run(25, "all")


def test_spec_records_the_effectors_and_the_failure_time():
    none = Dispersion.none()
    spec = CampaignSpec(25, case=3, dispersion=none, failures="all", effectors="realistic",
                        failure_time=PEAK_QBAR_TIME)
    s = spec.settings()
    assert s["effectors"] == effector_set_settings("realistic", "pitch_kept")
    assert s["effectors"]["vehicle_file"] == "vehicle_wingedcone.toml"
    assert s["failure_time"] == PEAK_QBAR_TIME and CampaignSpec.from_settings(s) == spec
    # the default: neither recorded (the stores flown before keep their settings)
    old = CampaignSpec(17, case=3, dispersion=none, failures="hardover").settings()
    assert "effectors" not in old and "failure_time" not in old
    assert "failure_time" in CampaignSpec(9, case=3, dispersion=none, failure_time=50.0).settings()


@pytest.mark.parametrize("kw, message", [
    (dict(effectors="ideal"), r"effectors must be None or one of \('realistic',\); found 'ideal'"),
    (dict(effectors="realistic", case=1, dispersion=Dispersion()),
     r"effectors='realistic' is flown in Case 3 only"),
    (dict(effectors="realistic", vehicle="x.toml"), r"vehicle must be None, found 'x.toml'"),
    (dict(effectors="realistic", jets="always"), r"jets must be one of \('orbiter', "),
    (dict(jets="mach1"), r"jets='mach1' is a schedule of effectors='realistic'"),
    (dict(failure_time=-1.0), r"failure_time \(s\) must be in \[0.0, inf\); found -1.0"),
    (dict(failure_time=1500.0), r"failure_time must lie before t_final \(1500.0 s\); found 1500.0"),
    (dict(failure_time="100"), r"failure_time"),
    (dict(case=1, failure_time=50.0, dispersion=Dispersion()),
     r"failure_time is a Case-3 setting; found case=1"),
])
def test_bad_settings_are_named_errors(kw, message):
    args = {"case": 3, "dispersion": Dispersion.none(), **kw}
    with pytest.raises((DomainError, TypeError), match=message):
        CampaignSpec(9, **args)


def test_a_damaged_effectors_block_is_a_data_file_error():
    s = CampaignSpec(25, case=3, dispersion=Dispersion.none(), failures="all",
                     effectors="realistic").settings()
    for bad in ("realistic", {"set": "realistic"}, {"set": "ideal", "jets": "pitch_kept"}):
        with pytest.raises(DataFileError):
            CampaignSpec.from_settings({**s, "effectors": bad})


def test_cli_refuses_a_bad_effector_set(capsys):
    from rlv_igc.cli import main

    assert main(["campaign", "--case", "3", "--runs", "2", "--dispersion", "none", "--out",
                 "/nonexistent/never", "--effectors", "ideal"]) == 2
    assert "effectors must be None or one of ('realistic',); found 'ideal'" in capsys.readouterr().err


# --- the hard-over through an actuator ----------------------------------------------------

T_FAIL = 1.0    # s: early, so that a short flight sees the runaway


@pytest.mark.slow
def test_hardover_runs_away_at_the_rate_limit_on_both_paths(vehicle):
    """REI to -40 deg at 1 s: the allocator holds -40 deg at once, the actuator runs there no faster
    than its 20 deg/s limit, in the compiled loop and the Python reference alike (about 5 min of
    the reference's 5 ms loop in Python)."""
    index = 17 + 0
    c = failure_case(vehicle, index, failure_time=T_FAIL, t_final=T_FAIL + 2.0, record_every=1,
                     table="all", **SECT4)
    j, mode = failure_run(index, "all")
    assert (j, mode) == (0, "hardover-")
    fast, ref = fly(c), fly(c, kernel_backend="numpy")
    R, dt, held = np.deg2rad(20.0), c.dt, np.deg2rad(-40.0)
    assert vehicle.actuators.rate_limit[j] == pytest.approx(R)
    for h in (fast, ref):
        f = h.meta["summary"]["failure"]
        assert f["held_deg"] == pytest.approx(-40.0) and f["happened"]
        after = h.t >= T_FAIL
        d, dc = h.channels["delta"][:, j], h.channels["delta_cmd"][:, j]
        assert np.all(dc[after] == held)                      # the allocator holds the limit at once
        d0, t0 = d[np.argmax(after)], h.t[np.argmax(after)]
        assert np.all(np.abs(np.diff(d[after])) <= R * dt * (1 + 1e-9))   # never faster than 20 deg/s
        assert np.all(np.abs(d[after] - d0) <= R * (h.t[after] - t0) * (1 + 1e-9) + 1e-12)
        assert f["time_rate_limited_after_s"][j] > 0.0
        assert max(f["peak_rate_after_deg_s"]) <= 20.0 * (1 + 1e-9)
        if f["runaway_s"] is not None:                       # arrived: no sooner than at the limit
            assert f["runaway_s"] >= abs(held - d0) / R - dt
            assert f["held_drift_deg"] <= 0.05
        else:                                                # still running: at the rate limit
            assert abs(d[-1] - d0) >= R * (h.t[-1] - t0) - np.deg2rad(3.0)   # less a reversal
    for name in ("delta", "delta_cmd", "M", "M_cmd", "alpha", "beta", "sigma", "p", "q", "r"):
        a, b = np.asarray(fast.channels[name]), np.asarray(ref.channels[name])
        assert np.abs(a - b).max() <= 1e-5 * max(np.abs(b).max(), 1e-30), name
    ff, fr = fast.meta["summary"]["failure"], ref.meta["summary"]["failure"]
    assert (ff["runaway_s"] is None) == (fr["runaway_s"] is None)
    if ff["runaway_s"] is not None:
        assert ff["runaway_s"] == pytest.approx(fr["runaway_s"], abs=dt)    # within one sample


# --- the committed stores ---------------------------------------------------------------------

def _store(name):
    try:
        return st.load(st.committed_store(name))
    except FileNotFoundError as e:       # pragma: no cover - the stores are committed
        pytest.fail(str(e))


@pytest.mark.parametrize("name", sorted(STORES))
def test_committed_store_matches_its_settings(name):
    rows, settings, prov = _store(name)
    t_fail, table, runs = STORES[name]
    spec = CampaignSpec.from_settings(settings)
    assert spec.case == 3 and spec.failures == table and spec.effectors == "realistic"
    assert spec.failure_time == t_fail and spec.jets == "pitch_kept"
    assert settings["effectors"] == effector_set_settings("realistic", "pitch_kept")
    assert settings["failure_time"] == t_fail
    assert spec.path_protection is False and spec.density_uncertainty == 0.0      # Sect. 4's
    assert spec.runs == runs == case3_runs(table)
    assert [r["index"] for r in rows] == list(range(runs))
    assert prov["git_commit"] and prov["dirty"] is False
    assert rows[0].get("failure.surface") is None and rows[0]["case"] == "case3/none"
    for r in rows[1:]:
        j, mode = failure_run(r["index"], table)
        assert r["failure.surface"] == j and r["failure.mode"] == mode
        assert r["failure.time_s"] == t_fail and r["failure.happened"]
        assert r["error"] is None
        assert r["case"] == (f"case3/{SURFACES[j]}" if mode == "stuck"
                             else f"case3/{SURFACES[j]}/{mode}")


@pytest.mark.parametrize("name", sorted(STORES))
def test_stored_rows_obey_the_actuators(name):
    """Hard-over rows held at +-40 deg, stuck rows where the surface was; no rate over its limit."""
    rows, settings, _ = _store(name)
    rate = np.asarray(rows[0]["actuator.rate_limit_deg_s"], dtype=float)
    for r in rows:
        assert np.all(np.asarray(r["actuator.peak_rate_deg_s"]) <= rate * (1 + 1e-9))
    for r in rows[1:]:
        j, mode = r["failure.surface"], r["failure.mode"]
        af = r["analysis.at_failure.held_deg"]
        if mode == "stuck":
            assert abs(r["failure.held_deg"]) < 40.0 and af == r["failure.held_deg"]
            # the fail-hold servo: at its angle within a sample or two, then it stays
            if r["analysis.runaway_s"] is not None:
                assert r["analysis.runaway_s"] <= 0.5
                assert r["analysis.held_drift_deg"] <= 0.05
        else:
            sign = 1.0 if mode == "hardover+" else -1.0
            assert r["failure.held_deg"] == sign * 40.0 == af
            if r["analysis.runaway_s"] is not None:       # arrived: at the rate limit on the way
                assert r["analysis.runaway_s"] >= 1.0        # >= 20 deg at 20 deg/s (or 5 deg/s)
                assert r["analysis.held_drift_deg"] <= 0.05
                assert r["max_deflection_deg"] == pytest.approx(40.0, abs=1e-6)
                assert r["analysis.time_rate_limited_after_s"][j] > 0.0
        assert len(r["analysis.jets_used_after_s"]) == 3
        assert r["meets_taem_tolerance"] == (failure_verdict(r) == "met")


def test_the_references_of_the_stores_are_one_flight():
    """Run 0 (no failure) of every store is the same flight: the failure time does not enter it."""
    a = _store("case3-realistic")[0][0]
    assert a["meets_taem_tolerance"] and FAILURE_TIME < PEAK_QBAR_TIME < a["flight_time_s"]
    for name in sorted(STORES):
        b = _store(name)[0][0]
        assert b["index"] == 0 and b["meets_taem_tolerance"]
        for key in ("path_max.dynamic_pressure", "terminal_error.at_stop.h_ft",
                    "terminal_error.at_stop.V_ftps", "flight_time_s", "feedback_count"):
            assert b[key] == a[key], (name, key)       # same commit, same machine: bit for bit


@pytest.mark.slow
def test_peak_qbar_time_from_the_reference_flight(vehicle):
    """:data:`PEAK_QBAR_TIME` is where the reference flight's q-bar peaks (0.1 s records).

    The peak is flat: q-bar stays within 1e-6 of its maximum for about a
    second, so which 0.1 s record holds the maximum moves with rounding (the
    Newton re-solve's last digits moved it from 174.5 to 174.2 s). Checked at
    the quantity's resolution instead: q-bar at PEAK_QBAR_TIME within 1e-5 of
    the flight's peak (0.004 psf), and the peak within 1 s of it."""
    h = fly(failure_case(vehicle, 0, table="all", **SECT4))
    q = np.asarray(h.channels["dynamic_pressure"])
    t = np.asarray(h.t)
    at = q[int(np.argmin(np.abs(t - PEAK_QBAR_TIME)))]
    assert at == pytest.approx(float(q.max()), rel=1e-5)
    assert abs(t[int(np.argmax(q))] - PEAK_QBAR_TIME) <= 1.0
    rows, _, _ = _store("case3-realistic")
    assert float(q.max()) == pytest.approx(rows[0]["path_max.dynamic_pressure"], abs=0.05)
    a = failure_analysis(h)
    assert a["held_drift_deg"] is None and "min_coupled_reach_jets" in a


@pytest.mark.slow
def test_a_committed_realistic_row_replays_from_its_settings():
    """Run 9 of case3-realistic (REI to +40 deg at 100 s, lost within 5 s) flown again."""
    from rlv_igc.campaign import run_one
    from tests.tolerances import assert_row_replays

    rows, settings, _ = _store("case3-realistic")
    stored = rows[9]
    assert stored["case"] == "case3/REI/hardover+"
    assert_row_replays(stored, run_one(CampaignSpec.from_settings(settings), 9))
