"""The tolerance rule of ``tests/tolerances.py`` passes rounding and fails a physically different answer."""

import copy

import numpy as np
import pytest

from rlv_igc.campaign import statistics as st
from rlv_igc.paper import STOP_TOLERANCE
from rlv_igc.campaign.robust import ROBUST_CAMPAIGNS
from tests.tolerances import (_TIMING, EXACT, LOCKSTEP_REL, RESOLUTION, approx, assert_close,
                              assert_row_replays, store_column_kind, within)

STORES = ("case1-online", "case1-offline", "case1-paper", "case1-margin6", "case3", "case3-hardover",
          "case3-realistic", "case3-realistic-peakq", *ROBUST_CAMPAIGNS)


def test_a_rounding_level_miss_passes_and_a_physical_one_fails():
    # issue 21: the same zero miss on an AMD EPYC and on the Intel Xeon that stored it
    assert within("terminal_V_ftps", 5.185888767300639e-07, 4.892444849247113e-08)
    assert not within("terminal_V_ftps", 0.01, 0.0)                  # 0.01 ft/s is an answer
    assert within("terminal_h_ft", 29.05514, 29.05301)                 # at the stop sample, EPYC vs Xeon
    assert not within("terminal_h_ft", 29.053 + 0.05, 29.053)
    assert not within("terminal_gamma_deg", 1e-4, 0.0)
    assert within("dynamic_pressure_psf", 392.04534 + 0.00448, 392.04534)   # the Step-1 plan's iterate
    assert not within("dynamic_pressure_psf", 392.0 + 0.5, 392.0)
    assert 2.5 + 1e-4 == approx("load_factor_g", 2.5) and 2.5 + 1e-3 != approx("load_factor_g", 2.5)


def test_counts_reasons_and_draws_compare_exactly():
    assert within(EXACT, 706, 706) and not within(EXACT, 707, 706)
    assert not within(EXACT, "taem_missed", "taem_reached")
    assert store_column_kind("draw.CL_scale") == EXACT
    with pytest.raises(AssertionError, match="compared exactly"):
        assert_close(EXACT, 705, 706, "feedback_count")


def test_near_zero_values_have_floors_and_nonfinite_values_must_match():
    assert within("shortfall_ftlbf", 3.7e-9, 1.2e-9) and not within("shortfall_ftlbf", 1.0, 0.0)
    assert within("command_jump_deg", 2.5e-14, 6.4e-15) and not within("command_jump_deg", 0.1, 0.0)
    assert within("heat_rate", np.array([np.nan, np.inf, 1.0]), np.array([np.nan, np.inf, 1.0]))
    assert not within("heat_rate", np.array([np.nan, 1.0]), np.array([1.0, 1.0]))
    assert not within("heat_rate", np.ones(3), np.ones(4))


def test_lockstep_tolerance_is_relative_to_the_channel_scale():
    # issue 21: M_cmd compiled against Python, 7.2e-8 ft*lbf on a scale of 13,446 ft*lbf
    scale = 13446.220594521928
    assert 7.221115083666518e-08 <= LOCKSTEP_REL * scale
    assert 1e-6 * scale > LOCKSTEP_REL * scale                          # a wrong coefficient fails
    assert within("moment_ftlbf", scale + 7.2e-8, scale) and not within("moment_ftlbf", 1.001 * scale, scale)


def test_every_resolution_is_far_below_what_it_decides():
    """Each terminal resolution is < 1e-3 of the (35) tolerance it is compared with."""
    assert RESOLUTION["terminal_h_ft"].abs < 1e-3 * STOP_TOLERANCE["h"]
    assert RESOLUTION["terminal_V_ftps"].abs < 1e-3 * STOP_TOLERANCE["V"]
    assert np.deg2rad(RESOLUTION["terminal_gamma_deg"].abs) < 1e-3 * STOP_TOLERANCE["gamma"]
    for name, limit in (("heat_rate", 70.0), ("dynamic_pressure_psf", 400.0), ("load_factor_g", 2.5)):
        assert RESOLUTION[name].abs < 1e-3 * limit, name
    assert all(r.why and r.unit for r in RESOLUTION.values())


@pytest.mark.parametrize("name", STORES)
def test_every_column_of_the_committed_stores_has_a_meaning(name):
    rows, _, _ = st.load(st.committed_store(name))
    for k in {k for r in rows for k, v in r.items() if isinstance(v, float)} - set(_TIMING):
        if not k.startswith("solve_time_s"):
            assert store_column_kind(k) in RESOLUTION or store_column_kind(k) == EXACT, k
    with pytest.raises(KeyError, match="no tolerance by meaning"):
        store_column_kind("some_new_column")


def test_the_flight_counts_replay_at_one_period_and_fail_beyond():
    rows, _, _ = st.load(st.committed_store("case1-robust"))
    stored = rows[0]
    moved = dict(stored, **{"protection.updates": stored["protection.updates"] + 1,
                            "aero_scale_estimate.sensed_samples_lift":
                                stored["aero_scale_estimate.sensed_samples_lift"] - 1,
                            "protection.active_updates": stored["protection.active_updates"] + 5,
                            "protection.first_active_t_s": stored["protection.first_active_t_s"] + 0.1})
    assert_row_replays(stored, moved)                 # one sample, one period: the same flight
    for key, step in (("protection.updates", 2), ("aero_scale_estimate.sensed_samples_drag", 3),
                      ("protection.active_updates", 0.1 * stored["protection.active_updates"]),
                      ("protection.first_active_t_s", 0.2), ("feedback_count", 1)):
        v = stored[key] + (int(step) if isinstance(stored[key], int) else step)
        with pytest.raises(AssertionError, match=key.replace(".", r"\.")):
            assert_row_replays(stored, dict(stored, **{key: v}))


def test_a_row_replays_from_itself_at_rounding_and_fails_a_different_flight():
    rows, _, _ = st.load(st.committed_store("case3-hardover"))
    stored = rows[16]
    noisy = copy.deepcopy(stored)
    noisy["terminal_error.at_h_f_crossing.V_ftps"] = 5.185888767300639e-07       # issue 21's replay
    noisy["wall_time_s"] += 3.0
    assert_row_replays(stored, noisy)
    for key, value in (("terminal_error.at_stop.V_ftps", stored["terminal_error.at_stop.V_ftps"] + 0.01),
                       ("stop_reason", "taem_missed"), ("feedback_count", stored["feedback_count"] + 1),
                       ("path_max.load_factor", stored["path_max.load_factor"] + 0.01)):
        with pytest.raises(AssertionError, match=key.replace(".", r"\.")):
            assert_row_replays(stored, dict(stored, **{key: value}))
    with pytest.raises(AssertionError):
        assert_row_replays(stored, rows[15])                            # another hard-over: another flight
