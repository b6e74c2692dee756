"""Issue 19 sect. 6: the named flights on the realistic vehicle and what the chapters show of them.

Fast: the named flights' set-up (the realistic vehicle in the truth and the
flight software, the existing named flights unchanged), the data-source
table read from the files, the realised moment against the moment model
sample by sample, the rate-limited allocation sequence against cvxpy.
Slow (``@pytest.mark.slow``, full 6-DOF flights of ~1 min each on one
core): the named realistic flights meet (35), fly no surface rate above
its limit, deflect the pitch surfaces far beyond the +-2 deg of the
surrogate's flights, and the figure functions return the flights' own
arrays.
"""

import numpy as np
import pytest

from rlv_igc.paper import STOP_TOLERANCE
from rlv_igc.simulation.actuation import RATE_LIMITED_RTOL
from rlv_igc.simulation.runs import NAMED_FLIGHTS, named_flight, named_flight_case
from rlv_igc.vehicle import (DATA_DIR, JET_SCHEDULES, effector_sources, jet_schedule, load_actuators,
                             load_rcs, load_vehicle, realised_moments, realistic_vehicle)

REALISTIC = ("case1/+0.3/realistic", "case2/+0.3/realistic")
SHORT = ("case1/+0.3/realistic/60s", "case1/+0.3/realistic-no-jets/60s")
DEG = np.pi / 180.0


# --- fast ---------------------------------------------------------------------------------------

def test_realistic_named_flights_fly_the_realistic_vehicle_in_truth_and_software():
    for name in REALISTIC + SHORT:
        c = named_flight_case(name)
        assert c.truth_vehicle is c.vehicle
        assert c.vehicle.actuators is not None
        assert c.vehicle.moments.table is not None
        assert c.name == name
    jets = named_flight_case("case1/+0.3/realistic").vehicle.rcs
    ref = jet_schedule("pitch_kept")
    assert np.array_equal(jets.qbar_handover, ref.qbar_handover)
    assert np.array_equal(jets.mach_handover, ref.mach_handover)
    assert named_flight_case("case1/+0.3/realistic-no-jets/60s").vehicle.rcs is None
    assert named_flight_case("case1/+0.3/realistic/60s").t_final == 60.0


def test_existing_named_flights_keep_the_default_vehicle():
    """The realistic entries add flights; the paper's named flights are set up as before."""
    default = load_vehicle()
    for name, kw in NAMED_FLIGHTS.items():
        if "realistic" in kw:
            continue
        c = named_flight_case(name)
        assert c.truth_vehicle is None
        assert c.vehicle.actuators is None and c.vehicle.rcs is None
        assert np.array_equal(np.asarray(c.vehicle.moments.B), np.asarray(default.moments.B))


def test_effector_sources_are_the_files_own():
    rows = effector_sources()
    _, act = load_actuators()
    _, rcs = load_rcs()
    v = realistic_vehicle()
    for r in rows:
        assert r["source"].strip() and r["kind"] in ("source", "source, part surrogate", "surrogate")
        assert (DATA_DIR.parent.parent / r["file"]).is_file(), r["file"]
        if r["kind"] == "surrogate":
            assert r["source"].lower().startswith("surrogate")
    by = {(r["effector"], r["data"]): r["source"] for r in rows}
    for k, src in act.items():
        assert by[("actuators", k.split(".", 1)[1])] == src
    for k, src in rcs.items():
        assert by[("jets", k.split(".", 1)[1])] == src
    # every moment table of the deck (forces aside) is in exactly one row, with its own source
    table = v.moments.table
    listed = [n for r in rows if r["effector"] == "moments" and r["file"].endswith(".json")
              for n in r["data"].split(", ")]
    assert sorted(listed) == sorted(n for n in table.names if n not in ("CL", "CD"))
    for r in rows:
        if r["file"].endswith(".json"):
            for n in r["data"].split(", "):
                assert table.table_sources[n] == r["source"]
    for name in JET_SCHEDULES:
        assert effector_sources(name)[-1]["data"] == f"schedule {name!r}"


def test_realised_moments_are_the_moment_model_at_the_flown_deflections():
    """The vectorised realised moment equals eq. (33) evaluated sample by sample (ft*lbf)."""
    from rlv_igc.simulation.history import History

    v = realistic_vehicle()
    rng = np.random.default_rng(19)
    n = 25
    ch = {"h": rng.uniform(8e4, 2e5, n), "V": rng.uniform(2.5e3, 1.7e4, n),
          "alpha": rng.uniform(0.0, 0.6, n), "beta": rng.uniform(-0.02, 0.02, n),
          "p": rng.uniform(-0.05, 0.05, n), "q": rng.uniform(-0.05, 0.05, n),
          "r": rng.uniform(-0.05, 0.05, n), "dynamic_pressure": rng.uniform(5.0, 300.0, n),
          "delta": rng.uniform(-0.7, 0.7, (n, 8)), "M_rcs": rng.uniform(-1e4, 1e4, (n, 3))}
    h = History(t=0.005 * np.arange(n), channels=ch)
    t, M = realised_moments(h, v)
    mach = v.atmosphere.mach(ch["h"], ch["V"])
    for i in range(n):
        M0, LB = v.moments.allocation_terms(ch["dynamic_pressure"][i], v.S, ch["alpha"][i],
                                            ch["beta"][i], np.array([ch["p"][i], ch["q"][i],
                                                                     ch["r"][i]]),
                                            ch["V"][i], mach[i])
        ref = np.ravel(M0) + LB @ ch["delta"][i] + ch["M_rcs"][i]
        assert np.allclose(M[i], ref, rtol=1e-12, atol=1e-6)             # 1e-6 ft*lbf
    tw, Mw = realised_moments(h, v, window=(0.02, 0.05))
    assert np.allclose(tw, t[(t >= 0.02) & (t <= 0.05)])
    # the linear (default) model takes the sample-by-sample path: the same formula
    d = load_vehicle()
    _, Ml = realised_moments(h, d, every=5)
    M0, LB = d.moments.allocation_terms(ch["dynamic_pressure"][5], d.S, ch["alpha"][5], ch["beta"][5],
                                        np.array([ch["p"][5], ch["q"][5], ch["r"][5]]), ch["V"][5])
    assert np.allclose(Ml[1], np.ravel(M0) + LB @ ch["delta"][5] + ch["M_rcs"][5], atol=1e-6)


@pytest.fixture(scope="module")
def sequences():
    from rlv_igc.allocation.sweeps import rate_limited_sequence_data

    v = realistic_vehicle()
    return rate_limited_sequence_data(v), rate_limited_sequence_data(v, jets=True)


def test_rate_limited_sequence_reaches_rate_and_position_limits_and_agrees_with_cvxpy(sequences):
    """Issue 19 sect. 2, the chapter's sweep: both solvers within 1e-6 rad on every sample; the
    box is the limits within rate dt of the last deflections, and both bind."""
    for d in sequences:
        assert d["max_difference"] <= 1e-6
        assert d["cvx_refusals"] == 0
        assert (d["at_rate"] > 0).sum() > 100 and (d["at_position"] > 0).sum() > 10
        step = np.abs(np.diff(np.vstack([d["delta_trim"], d["delta_as"]]), axis=0))
        assert np.all(step <= d["rate_limit"] * d["dt"] * (1 + 1e-12))
        assert np.all(np.abs(d["delta_as"]) <= 40 * DEG * (1 + 1e-12))
        assert np.all(d["delta_as"] >= d["lower"] - 1e-12)
        assert np.all(d["delta_as"] <= d["upper"] + 1e-12)
    bare, jets = sequences
    assert bare["jet_axes"] == () and jets["jet_axes"] == ("pitch", "yaw")     # roll off at 100 psf
    # the jets meet the pitch demand from the first sample and cancel the yaw; the surfaces alone
    # cannot (their rate box)
    assert np.allclose(jets["moment"][:, 1], jets["demand"][1], rtol=1e-6)
    assert np.abs(jets["moment"][:, 2]).max() < 1.0                              # ft*lbf
    assert np.abs(bare["moment"][:, 1] - bare["demand"][1]).min() > 0.5 * bare["demand"][1]
    # the roll, which the surfaces alone give at this q-bar, is the same with and without jets
    assert np.allclose(jets["delta_as"][:, :4] - jets["delta_as"][:, :4].mean(axis=1, keepdims=True),
                       bare["delta_as"][:, :4] - bare["delta_as"][:, :4].mean(axis=1, keepdims=True),
                       atol=1e-6)


def test_rate_limited_sequence_figure(sequences):
    import matplotlib.pyplot as plt

    from rlv_igc.figures.allocation import draw_rate_limited_sequence

    fig = draw_rate_limited_sequence(*sequences)
    assert fig.get_size_inches()[0] <= 8.5
    assert all(a.get_xlabel() and a.get_ylabel() for a in fig.axes)
    plt.close(fig)


def test_effector_authority_data_is_trim_and_authority():
    from rlv_igc.figures import model as fm
    from rlv_igc.vehicle import trim_and_authority

    v = realistic_vehicle()
    d = fm.effector_authority_data(v, reference=load_vehicle(), mach=(10.0,), alpha_deg=[5.0, 15.0])
    a = trim_and_authority(v, np.deg2rad([5.0, 15.0]), [10.0, 10.0], [150.0, 150.0], trimmed=False)
    assert np.allclose(d["vehicle"]["delta_trim_deg"][0], a.delta_trim_deg)
    inertia = np.array([v.Ixx, v.Iyy, v.Izz])
    side = np.minimum(a.reach_max - a.M_base, a.M_base - a.reach_min)
    assert np.allclose(d["vehicle"]["reach_rad_s2"][0], side / inertia)
    assert np.allclose(d["vehicle"]["jets_rad_s2"], v.rcs.torque_limit / inertia)
    assert d["reference"]["jets_rad_s2"] is None
    # the winged cone trims its pitch surfaces far from neutral at alpha 15 deg, Mach 10
    assert d["vehicle"]["delta_trim_deg"][0, 1] < -20.0


# --- slow: the named flights --------------------------------------------------------------------

@pytest.fixture(scope="module")
def realistic():
    return {n: named_flight(n) for n in REALISTIC}


@pytest.mark.slow
@pytest.mark.parametrize("name", REALISTIC)
def test_realistic_flight_meets_35_within_its_rate_limits(realistic, name):
    h = realistic[name]
    s = h.meta["summary"]
    assert s["stop_reason"] == "taem_reached" and s["meets_taem_tolerance"]
    e = s["terminal_error"]["at_stop"]
    assert e["h_ft"] <= STOP_TOLERANCE["h"] and e["V_ftps"] <= STOP_TOLERANCE["V"]
    assert e["gamma_deg"] <= np.rad2deg(STOP_TOLERANCE["gamma"])
    R = h.case.plant_vehicle.actuators.rate_limit
    rate = np.asarray(h.channels["delta_rate"])
    assert np.all(rate <= R * (1 + RATE_LIMITED_RTOL))              # the summary's own tolerance
    assert np.all(np.asarray(s["actuator"]["peak_rate_deg_s"])
                  <= np.rad2deg(R) * (1 + RATE_LIMITED_RTOL))
    # the time rate-limited is the samples at the limit times dt
    at = (rate >= (1 - RATE_LIMITED_RTOL) * R).sum(axis=0) * h.case.dt
    assert np.allclose(s["actuator"]["time_rate_limited_s"], at, atol=1e-9)
    assert np.all(np.abs(h.delta) <= 40 * DEG * (1 + 1e-9))
    # issue 19's complaint: the surrogate's surfaces stay within +-2 deg; here the six pitch surfaces
    # carry 15 deg or more of trim throughout, and reach the 40 deg stops
    assert np.abs(h.delta[:, :6]).min() > 15 * DEG
    assert s["max_deflection_deg"] > 39.0
    assert s["rcs"]["torque_limit_ftlbf"] == list(h.case.vehicle.rcs.torque_limit)
    assert np.all(np.abs(h.M_rcs) <= h.case.vehicle.rcs.torque_limit * (1 + 1e-12))


@pytest.mark.slow
def test_realistic_figure_functions_return_the_flights_arrays(realistic):
    import matplotlib.pyplot as plt

    from rlv_igc.figures import closed_loop as fc

    d4 = fc.fig4d_effector_moments(realistic, every=50)
    d5 = fc.fig5_actuated(realistic)
    dr = fc.surface_rates(realistic)
    for n, h in realistic.items():
        v = h.case.plant_vehicle
        assert np.array_equal(d4[n]["M_cmd"], h.M_cmd) and np.array_equal(d4[n]["M"], h.M)
        assert np.array_equal(d4[n]["M_rcs"], h.M_rcs)
        t, M = realised_moments(h, v, every=50)
        assert np.array_equal(d4[n]["t_realised"], t) and np.allclose(d4[n]["M_realised"], M)
        i = 1000
        c = h.channels
        M0, LB = v.moments.allocation_terms(
            c["dynamic_pressure"][50 * i], v.S, c["alpha"][50 * i], c["beta"][50 * i],
            np.array([c["p"][50 * i], c["q"][50 * i], c["r"][50 * i]]), c["V"][50 * i],
            v.atmosphere.mach(c["h"][50 * i], c["V"][50 * i]))
        ref = np.ravel(M0) + LB @ c["delta"][50 * i] + c["M_rcs"][50 * i]
        assert np.allclose(d4[n]["M_realised"][i], ref, rtol=1e-12, atol=1e-6)
        assert np.allclose(d5[n]["delta_deg"], np.rad2deg(h.delta))
        assert np.allclose(d5[n]["delta_cmd_deg"], np.rad2deg(h.delta_cmd))
        assert np.allclose(dr[n]["rate_deg_s"], np.rad2deg(h.delta_rate))
        assert dr[n]["rate_limit_deg_s"] == h.meta["summary"]["actuator"]["rate_limit_deg_s"]
        rows = fc.actuator_rows(h)
        a = h.meta["summary"]["actuator"]
        assert [float(r[2]) for r in rows] == [round(x, 2) for x in a["peak_rate_deg_s"]]
        assert [r[0] for r in fc.jet_rows(h)] == ["roll", "pitch", "yaw"]
    assert d5["limit_deg"] == [(-40.0, 40.0)] * 8
    for d in (d4, d5, dr):
        assert d["figure"].get_size_inches()[0] <= 8.5
        plt.close(d["figure"])


@pytest.mark.slow
def test_the_loop_departs_without_jets_and_tracks_with_them():
    """The attitude chapter's two short flights (first 60 s of Case 1, 1.3 I)."""
    with_jets, bare = (named_flight(n) for n in SHORT)
    sj, sb = with_jets.meta["summary"], bare.meta["summary"]
    assert sj["stop_reason"] == "time_limit"
    assert sb["stop_reason"] != "time_limit" and sb["flight_time_s"] < 20.0
    late = with_jets.t >= 20.0
    assert np.rad2deg(np.abs(with_jets.alpha - with_jets.alpha_cmd)[late].max()) < 0.1
    assert max(sb["actuator"]["time_rate_limited_s"][:4]) > 1.0      # the elevons at their limit
