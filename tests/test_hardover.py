"""Case 3 with hard-over surface failures: the mode, both 5 ms loop paths, the table, the coupled analysis.

A hard-over failure drives one surface to its deflection limit (31),
+-40 deg (``rlv_igc.paper.DELTA_LIMIT``), at ``failure_time`` and holds it
there; the truth and the allocator both hold it (the kernel's
``set_fixed_surfaces``). The committed 17-run store is checked in
``tests/test_campaign_statistics.py``.
"""

import numpy as np
import pytest

from rlv_igc.allocation import attainable_moment
from rlv_igc.campaign import CampaignSpec, Dispersion, case3_runs, failure_analysis, failure_case, failure_run
from rlv_igc.errors import DomainError
from rlv_igc.paper import DELTA_LIMIT
from rlv_igc.simulation import FAILURE_MODES, flight_case
from rlv_igc.simulation.closed_loop import fly
from rlv_igc.vehicle import load_vehicle
from rlv_igc.vehicle.moments import SURFACES
from tests.tolerances import LOCKSTEP_REL

T_FAIL = 1.0        # s: an early failure, before the first re-solve (15 s), so that a short flight sees it


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


# --- the mode and the table --------------------------------------------------------------

def test_failure_mode_is_validated_with_a_named_error(vehicle):
    assert FAILURE_MODES == ("stuck", "zero", "hardover+", "hardover-")
    for bad in ("hardover", "hardover+40", None, 1):
        with pytest.raises(DomainError, match=r"failure_mode must be one of \('stuck', 'zero', 'hardover\+', "
                                              r"'hardover-'\); found " + repr(bad).replace("+", r"\+")):
            flight_case(1, vehicle=vehicle, failed_surface=2, failure_mode=bad)
    c = flight_case(1, vehicle=vehicle, failed_surface=2, failure_mode="hardover-")
    assert c.failure_mode == "hardover-" and c.failure_time == 100.0


def test_hardover_table_covers_each_surface_at_both_limits(vehicle):
    assert case3_runs("hardover") == 17 and case3_runs("stuck") == 9
    runs = [failure_run(i, "hardover") for i in range(1, 17)]
    assert runs == [(j, "hardover+") for j in range(8)] + [(j, "hardover-") for j in range(8)]
    assert len(set(runs)) == 16
    c0 = failure_case(vehicle, 0, table="hardover")
    assert c0.failed_surface is None and repr(c0) == repr(failure_case(vehicle, 0))   # the same reference flight
    c = failure_case(vehicle, 9 + 7, table="hardover")
    assert (c.failed_surface, c.failure_mode, c.name) == (7, "hardover-", f"case3/{SURFACES[7]}/hardover-")
    with pytest.raises(DomainError, match=r"Case-3 table must be one of \('stuck', 'hardover', 'all'\); found 'float'"):
        failure_case(vehicle, 1, table="float")
    with pytest.raises(DomainError, match=r"in 0..16 .*; found 17"):
        failure_case(vehicle, 17, table="hardover")


def test_campaign_spec_takes_the_hardover_table():
    none = Dispersion.none()
    spec = CampaignSpec(17, case=3, dispersion=none, failures="hardover")
    assert spec.settings()["failures"] == "hardover"
    assert "failures" not in CampaignSpec(9, case=3, dispersion=none).settings()   # the stores before the field
    with pytest.raises(ValueError, match=r"Case 3 \('hardover' table\) has 17 runs"):
        CampaignSpec(18, case=3, dispersion=none, failures="hardover")
    with pytest.raises(DomainError, match=r"failures must be one of \('stuck', 'hardover', 'all'\); found 'hard'"):
        CampaignSpec(17, case=3, dispersion=none, failures="hard")
    with pytest.raises(DomainError, match=r"failures='hardover' is a Case-3 table; found case=1"):
        CampaignSpec(17, failures="hardover")


# --- the two 5 ms loop paths -----------------------------------------------------------------

@pytest.mark.parametrize("index", [1 + 4, 9 + 0])          # RF to +40 deg, REI to -40 deg
def test_hardover_reaches_compiled_and_reference_paths_identically(vehicle, index):
    """The held surface is exactly at the limit after ``t_f`` on both paths, and the paths agree.

    Both paths take the held angle from the same ``set_fixed_surfaces``
    call. The compiled loop (numba controller twin + allocator, generated-C
    truth) and the Python reference (AttitudeController,
    allocate_active_set, RK4 on six_dof_rhs) agree to rounding up to 50 ms
    after the failure: ``LOCKSTEP_REL`` (1e-9) of each channel's size, by
    ``tests/tolerances.py`` (C and numpy order their operations
    differently, and an AMD EPYC rounds M_cmd 5e-12 of its scale away from
    an Intel Xeon). The nonsmooth SOSM then amplifies rounding to ~5e-7
    over 2 s, as it does without a failure, so the whole flight is
    compared to 1e-5.
    """
    # the Sect. 4 scheme (no limiter, no density allowance): the surfaces sit within 2 deg of
    # neutral before the failure, which the checks below take as given
    c = failure_case(vehicle, index, failure_time=T_FAIL, t_final=T_FAIL + 2.0, record_every=1, table="hardover",
                     path_protection=False, density_uncertainty=0.0)
    j, mode = failure_run(index, "hardover")
    limit = DELTA_LIMIT if mode == "hardover+" else -DELTA_LIMIT
    assert vehicle.delta_max[j] == DELTA_LIMIT and vehicle.delta_min[j] == -DELTA_LIMIT
    fast, ref = fly(c), fly(c, kernel_backend="numpy")
    assert fast.meta["summary"]["failure"] == ref.meta["summary"]["failure"] == {
        "surface": j, "mode": mode, "time_s": T_FAIL, "happened": True, "held_deg": float(np.rad2deg(limit))}
    np.testing.assert_array_equal(fast.t, ref.t)
    after = fast.t >= T_FAIL
    k_f = int(np.argmax(after))
    assert fast.t[k_f] == pytest.approx(T_FAIL) and after.sum() == 400
    for h in (fast, ref):
        d = h.channels["delta"]
        assert np.all(d[after, j] == limit)                          # exactly the limit from t_f on
        assert np.all(np.abs(d[~after, j]) < np.deg2rad(2.0))          # near neutral before
        assert np.all(np.abs(d) <= DELTA_LIMIT)
    early = fast.t < T_FAIL + 0.05
    for name, a in fast.channels.items():
        a, b = np.asarray(a, dtype=float), np.asarray(ref.channels[name], dtype=float)
        scale = max(np.abs(b).max(), 1e-30)
        assert np.abs(a[early] - b[early]).max() <= LOCKSTEP_REL * scale, name
        assert np.abs(a - b).max() <= 1e-5 * scale, name
    # the other seven take over: the demanded moment is still delivered (a short transient may saturate)
    M, Mc = fast.channels["M"][after], fast.channels["M_cmd"][after]
    assert np.median(np.abs(M - Mc).max(axis=1) / np.abs(Mc).max()) < 1e-6


# --- the coupled analysis ---------------------------------------------------------------

def test_failure_analysis_coupled_reach_agrees_with_the_attainable_set(vehicle):
    """``at_failure`` is the LP of :func:`attainable_moment` at the last sample before ``t_f``, and the
    reach it reports is consistent with what the allocator then delivered."""
    c = failure_case(vehicle, 1 + 4, failure_time=T_FAIL, t_final=T_FAIL + 1.0, record_every=1, table="hardover")
    h = fly(c)
    a = failure_analysis(h)
    af = a["at_failure"]
    assert a["held_drift_deg"] == 0.0 and af["held_deg"] == pytest.approx(40.0)
    k = int(np.flatnonzero(h.t < T_FAIL)[-1])
    assert af["t_s"] == pytest.approx(h.t[k])
    x = {n: float(h.channels[n][k]) for n in ("h", "V", "alpha", "beta")}
    atm = vehicle.atmosphere
    qbar = 0.5 * float(atm.density(x["h"])) * x["V"] ** 2
    om = np.array([h.channels[n][k] for n in ("p", "q", "r")], dtype=float)
    M0, B = vehicle.moments.allocation_terms(qbar, vehicle.S, x["alpha"], x["beta"], om, x["V"],
                                             atm.mach(x["h"], x["V"]))
    M0, B = np.asarray(M0, dtype=float).ravel(), np.asarray(B, dtype=float)
    lo, hi = np.asarray(vehicle.delta_min, dtype=float), np.asarray(vehicle.delta_max, dtype=float)
    held = np.deg2rad(af["held_deg"])
    assert af["cancel_reach"] == pytest.approx(attainable_moment(B, lo, hi, -B[:, 4] * held, failed=[4]), rel=1e-9)
    need = h.channels["M_cmd"][k] - M0
    assert af["trim_reach"] == pytest.approx(attainable_moment(B, lo, hi, need, stuck={4: held}), rel=1e-9)
    # reach >= 1 everywhere after t_f <=> the allocator met the demand (the coupled test is sufficient)
    assert a["min_cancel_reach"] >= 1.0 and a["uncancellable_fraction"] == 0.0
    if a["unattainable_fraction"] == 0.0:
        assert a["shortfall_fraction"] == 0.0
    assert set(a["max_authority_ratio"]) == {"roll", "pitch", "yaw"}
