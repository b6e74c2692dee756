"""Reaction-control jets as extra effectors up to a q̄ hand-over (issue 19 sect. 4).

Beyond the paper:

* the data file: every number with a source, the torques reproduced from the jets' thrust and
  arms the file states, the hand-overs of the Orbiter's entry autopilot;
* the hand-over logic at its boundaries and the named errors of bad input;
* the augmented allocation (34): the active set against cvxpy within 1e-6 on a sweep that reaches
  the jets' limits, the surfaces' position and rate limits and both sides of every hand-over;
  the weight that leaves an attainable moment to the surfaces;
* the truth: the jets' torque changes the body angular acceleration by ``I^-1 T u`` (eqs. (7)-(9));
  a loop whose jets are all handed over flies bit for bit as the loop without jets; the casadi
  plant's jet steps in lockstep with the numpy reference, the compiled kernel with jets with the
  Python loop;
* the default vehicle and the paper's loop are unchanged (no ``rcs``).
"""

import math
import warnings

import numpy as np
import pytest

from rlv_igc.allocation import (Status, allocate_active_set, allocate_cvxpy, augment_with_jets,
                                jet_rates, rate_limited_box)
from rlv_igc.control import make_controller
from rlv_igc.dynamics.six_dof import six_dof_rhs
from rlv_igc.errors import DataFileError, DimensionError, DomainError, NonFiniteError
from rlv_igc.paper import INITIAL_STATE
from rlv_igc.simulation import fastloop as fl
from rlv_igc.vehicle import (RCS_PATH, WINGED_CONE_VEHICLE_PATH, ReactionControl, load_actuators,
                             load_rcs, load_vehicle)
from tests.conftest import SEED

JETS, SOURCES = load_rcs()
V0 = load_vehicle()
VW = load_vehicle(WINGED_CONE_VEHICLE_PATH)
DT = 0.005
X0 = np.concatenate([INITIAL_STATE, [0.534, 0.0, 0.0, 0.0, 0.0, 0.0]])
LBF = 870.0                     # lbf per Orbiter primary jet, the file's [SCOM]
FT = 1.0 / 0.3048


# ---------------------------------------------------------------- data
def test_every_number_has_a_source():
    assert set(SOURCES) == {"rcs.torque_limit", "rcs.qbar_handover", "rcs.mach_handover",
                            "rcs.weight"}
    for name, src in SOURCES.items():
        assert "[SCOM]" in src or src.startswith("surrogate:"), (name, src)
    assert SOURCES["rcs.weight"].startswith("surrogate:")


def test_torques_follow_from_the_jets_the_file_states():
    """870 lbf per jet on the arms of [FG] about its c.g. (x 2.70 m): the file's arithmetic."""
    cant = math.sin(math.radians(67.15))                        # down-firing jets' vertical part
    arm_up = (np.mean([16.85, 17.15, 17.45]) - 2.70) * FT       # up/down-firing jets, ft
    arm_side = (np.mean([16.55, 16.85, 17.15, 17.45]) - 2.70) * FT
    roll = 3 * LBF * 3.2 * FT * (1.0 + cant)
    pitch = min(6 * LBF * arm_up, 6 * LBF * arm_up * cant)
    yaw = 4 * LBF * arm_side
    np.testing.assert_allclose(JETS.torque_limit, [roll, pitch, yaw], rtol=1e-4)


def test_orbiter_handovers():
    np.testing.assert_array_equal(JETS.qbar_handover[:2], [10.0, 40.0])    # psf
    assert JETS.mach_handover.tolist() == [0.0, 0.0, 1.0]
    assert JETS.qbar_handover[2] == V0.q_max             # yaw: no qbar hand-over in effect


@pytest.mark.parametrize("qbar, mach, expected", [
    (0.0, 20.0, [True, True, True]),
    (9.999, 20.0, [True, True, True]),
    (10.0, 20.0, [False, True, True]),        # the roll hand-over itself: off
    (39.999, 5.0, [False, True, True]),
    (40.0, 5.0, [False, False, True]),
    (158.0, 17.1, [False, False, True]),      # the paper's entry state
    (200.0, 1.0, [False, False, False]),      # Mach 1: the yaw jets handed over
])
def test_available(qbar, mach, expected):
    assert JETS.available(qbar, mach).tolist() == expected
    B, lo, hi = JETS.columns(qbar, mach)
    np.testing.assert_array_equal(B, np.diag(JETS.torque_limit))
    np.testing.assert_array_equal(hi, np.where(expected, 1.0, 0.0))
    np.testing.assert_array_equal(lo, -hi)


def test_bad_input_named_errors(tmp_path):
    with pytest.raises(DomainError, match="torque_limit"):
        ReactionControl([-1.0, 1.0, 1.0], [10.0, 40.0, 400.0], [0, 0, 1.0], [1.0, 1.0, 1.0])
    with pytest.raises(DimensionError):
        ReactionControl([1.0, 1.0], [10.0, 40.0, 400.0], [0, 0, 1.0], [1.0, 1.0, 1.0])
    with pytest.raises(NonFiniteError):
        JETS.available(float("nan"), 5.0)
    with pytest.raises(DimensionError, match=r"shape \(3,\)"):
        JETS.torque([1.0, 0.0])
    text = RCS_PATH.read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('model = "jets"', 'model = "thrusters"'))
    with pytest.raises(DataFileError, match="'none' or 'jets'"):
        load_rcs(bad)
    bad.write_text(text.replace('model = "jets"', 'model = "none"'))
    with pytest.raises(DataFileError, match="takes no numbers"):
        load_rcs(bad)
    i = text.index("[rcs.weight]")
    head, weight = text[:i], text[i:]
    bad.write_text(head + weight[:weight.index("source")] + 'source = "surrogate"\n')
    with pytest.raises(DataFileError, match="needs a citation or 'surrogate: <reason>'"):
        load_rcs(bad)
    bad.write_text(text.replace('[10.0, 40.0, 400.0]', '[478.8, 1915.2, 1e5]'))   # Pa as psf
    with pytest.raises(DataFileError, match="rcs.qbar_handover"):
        load_rcs(bad)
    with pytest.raises(Exception, match="rcs"):
        V0.replace(rcs="jets")


def test_default_vehicle_has_no_jets():
    assert V0.rcs is None and VW.rcs is None


def test_vehicle_file_section(tmp_path):
    """An [rcs] section inside a vehicle file loads like the section alone."""
    body = RCS_PATH.read_text()
    f = tmp_path / "v.toml"
    vfile = (WINGED_CONE_VEHICLE_PATH.read_text()
             .replace('table = "', f'table = "{WINGED_CONE_VEHICLE_PATH.parent}/'))
    f.write_text(vfile + "\n" + body)
    v = load_vehicle(f)
    np.testing.assert_array_equal(v.rcs.torque_limit, JETS.torque_limit)
    assert v.sources["rcs.weight"] == SOURCES["rcs.weight"]


# ---------------------------------------------------------------- allocation
def _jet_case(rng):
    """The winged cone's B at a random entry state, q̄ 2-120 psf (both sides of the roll and pitch
    hand-overs), the hydraulic rate box around random last deflections (some at +-40 deg), demands
    from inside the surfaces' box to beyond surfaces and jets together."""
    act, _ = load_actuators()
    h = rng.uniform(190000.0, 290000.0)
    V = rng.uniform(12000.0, 20000.0)
    x = np.array([h, 0.0, 0.0, V, 0.0, 0.0, np.deg2rad(rng.uniform(15.0, 31.0)),
                  0.0, 0.0, 0.0, 0.0, 0.0])
    plant = fl.NumpyPlant(VW)
    M0, B = plant.alloc_terms(x)
    qbar, mach = plant.air_data(x)
    lim = np.deg2rad(40.0)
    prev = rng.uniform(-lim, lim, 8)
    near = rng.uniform(size=8) < 0.2
    prev[near] = np.sign(prev[near]) * lim
    lo, hi = rate_limited_box(VW.delta_min, VW.delta_max, prev, act.rate_limit, DT)
    Bj, loj, hij = JETS.columns(qbar, mach)
    Ba, la, ha, W = augment_with_jets(B, lo, hi, None, Bj, loj, hij, JETS.weight)
    scale = rng.choice([0.3, 1.0, 3.0, 10.0])          # x (surface box reach + jets)
    reach = np.abs(B) @ (np.maximum(np.abs(lo), np.abs(hi))) + JETS.torque_limit
    m = scale * reach * rng.uniform(-1.0, 1.0, 3)
    return qbar, Ba, m, la, ha, W


def test_jet_allocation_agrees_with_cvxpy():
    """Active set and cvxpy on the augmented (34) within 1e-6 (rad for the surfaces, unit
    throttle for the jets) on 200 problems; the sweep reaches the jets' limits, the surfaces'
    rate bounds, and q̄ on both sides of the roll (10 psf) and pitch (40 psf) hand-overs."""
    rng = np.random.default_rng(SEED + 1919)
    at_jet_limit = at_rate = below = above = worst = 0.0
    for case in range(200):
        qbar, Ba, m, la, ha, W = _jet_case(rng)
        a = allocate_active_set(Ba, m, la, ha, W)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            c = allocate_cvxpy(Ba, m, la, ha, W)
        assert a.success and c.success, (case, a.message, c.message)
        assert a.status == c.status, (case, a.status, c.status)
        err = float(np.max(np.abs(a.delta - c.delta)))
        worst = max(worst, err)
        assert err <= 1e-6, (case, err)
        assert np.all(a.delta >= la - 1e-12) and np.all(a.delta <= ha + 1e-12)
        assert np.all(a.delta[8:][ha[8:] == 0.0] == 0.0)             # handed over: exactly 0
        at_jet_limit += bool(np.any(np.isclose(np.abs(a.delta[8:]), 1.0, rtol=0, atol=1e-12)))
        inner = (np.abs(a.delta[:8]) < np.deg2rad(40.0) - 1e-9)
        at_rate += bool(np.any(inner & (np.isclose(a.delta[:8], la[:8], rtol=0, atol=1e-12)
                                        | np.isclose(a.delta[:8], ha[:8], rtol=0, atol=1e-12))))
        below += qbar < 10.0
        above += qbar > 40.0
    assert at_jet_limit > 40 and at_rate > 100, (at_jet_limit, at_rate, worst)
    assert below > 20 and above > 20, (below, above)


def test_jets_take_what_the_surfaces_cannot():
    """Stage 1 first: with jets the residual is never larger; an attainable moment goes to the
    surfaces but for a small share (the weight); an unattainable one saturates the surfaces
    first."""
    plant = fl.NumpyPlant(VW)
    x = X0.copy()
    x[6] = np.deg2rad(30.0)
    M0, B = plant.alloc_terms(x)
    lo, hi = VW.delta_min, VW.delta_max
    Bj, loj, hij = JETS.columns(5.0, 17.0)                  # all three axes on
    Ba, la, ha, W = augment_with_jets(B, lo, hi, None, Bj, loj, hij, JETS.weight)
    small = 0.1 * (np.abs(B) @ hi)                          # well inside the surfaces' reach
    r = allocate_active_set(Ba, small, la, ha, W)
    assert r.status is Status.ATTAINED
    share = np.abs(Bj @ r.delta[8:]) / np.abs(small)
    assert np.all(share < 0.02), share
    big = 2.0 * (np.abs(B) @ hi)                            # beyond the surfaces alone
    alone = allocate_active_set(B, big, lo, hi)
    both = allocate_active_set(Ba, big, la, ha, W)
    assert alone.status is Status.SATURATED
    assert both.residual < alone.residual
    assert np.any(np.abs(both.delta[8:]) > 0.5)


def test_jet_rates():
    assert jet_rates([1.0, 2.0], 3).tolist() == [1.0, 2.0, math.inf, math.inf, math.inf]
    with pytest.raises(DimensionError):
        augment_with_jets(np.ones((3, 8)), np.zeros(7), np.ones(8), None, np.eye(3),
                          -np.ones(3), np.ones(3), np.ones(3))


# ---------------------------------------------------------------- truth
def test_jet_torque_enters_the_rotational_dynamics():
    """Eqs. (7)-(9): the jets' torque T u changes omega_dot by I^-1 T u and nothing else."""
    v = V0.replace(rcs=JETS)
    u = np.array([0.7, -0.4, 1.0])
    x = X0.copy()
    x[9:] = [0.01, -0.02, 0.005]
    base = six_dof_rhs(x, np.zeros(8), v)
    jets = six_dof_rhs(x, np.zeros(8), v, moment_extra=JETS.torque(u))
    np.testing.assert_array_equal(jets[:9], base[:9])
    np.testing.assert_allclose(jets[9:] - base[9:],
                               np.linalg.solve(v.inertia, JETS.torque_limit * u), rtol=1e-9)
    plant = fl.NumpyPlant(v)
    step0 = plant.rk4(x, np.zeros(8), 0.0)
    step1 = plant.rk4(x, np.zeros(8), 0.0, m_rcs=JETS.torque(u))
    dw = np.linalg.solve(v.inertia, JETS.torque(u)) * DT      # the first-order change of omega
    np.testing.assert_allclose(step1[9:] - step0[9:], dw, rtol=2e-2)


def _loop(vehicle, n=200, backend="casadi"):
    act, _ = load_actuators()
    v = vehicle.replace(actuators=act)
    k = fl.ClosedLoopKernel(v, make_controller(v.inertia, "tuned"), inertia_true=1.3 * v.inertia,
                            backend=backend, verbose=False)
    k.reset(X0)
    Tc = np.tile([0.534, 0.0, 0.0], (n, 1))
    Tc[:, 2] = np.deg2rad(5.0) * np.minimum(DT * np.arange(n), 1.0)   # a bank ramp: rate limits
    Tcd = np.zeros((n, 3))
    Tcd[:, 2] = np.where(DT * np.arange(n) < 1.0, np.deg2rad(5.0), 0.0)
    return k, k.run(Tc, Tcd)


def test_handed_over_jets_fly_as_no_jets():
    """Jets whose every axis is handed over (q̄ 158 psf > 1 psf; Mach > 1 kept off by a Mach
    hand-over above the flight's) leave the loop bit for bit as without jets."""
    off = ReactionControl(JETS.torque_limit, [1.0, 1.0, 1.0], [0.0, 0.0, 30.0], JETS.weight)
    _, a = _loop(VW)
    _, b = _loop(VW.replace(rcs=off))
    assert a.ok and b.ok
    for name, _w in fl.RECORD_FIELDS:
        if name == "alloc_iterations":
            continue
        np.testing.assert_array_equal(a.records[name], b.records[name], err_msg=name)
    assert np.all(b.records["M_rcs"] == 0.0)


def test_jets_fly_and_are_recorded():
    """With the Orbiter's jets the yaw jets (on at 158 psf) work in a bank ramp on the winged
    cone's rate-limited surfaces; the record's moment is the surfaces' plus the jets'."""
    k, r = _loop(VW.replace(rcs=JETS))
    assert r.ok
    rec = r.records
    assert np.all(rec["M_rcs"][:, :2] == 0.0)                   # roll, pitch handed over
    assert np.abs(rec["M_rcs"][:, 2]).max() > 0.0
    assert np.all(np.abs(rec["M_rcs"]) <= JETS.torque_limit * (1 + 1e-12))


def test_compiled_kernel_with_jets_matches_reference():
    """The compiled kernel with jets (its _allocate_with_jets and the generated rk4sj and air)
    against the Python reference: 120 samples of a bank ramp on the winged cone's rate-limited
    surfaces with the Orbiter's jets (yaw on at 158 psf) and with every axis on."""
    from rlv_igc.simulation import codegen
    from tests.tolerances import LOCKSTEP_REL

    if not codegen.compiler_available():
        pytest.skip("no C compiler")
    every = ReactionControl(JETS.torque_limit, [400.0] * 3, [1.0] * 3, JETS.weight)
    for jets in (JETS, every):
        v = VW.replace(rcs=jets)
        k_c, r_c = _loop(v, n=120, backend="compiled")
        k_r, r_r = _loop(v, n=120, backend="casadi")
        assert k_c.plant.compiled and r_c.ok and r_r.ok
        assert np.abs(r_r.records["M_rcs"]).max() > 0.0
        for name in ("x", "M_cmd", "M", "delta", "delta_cmd", "M_rcs"):
            a, b = r_c.records[name], r_r.records[name]
            scale = np.abs(b).max()
            assert np.abs(a - b).max() <= LOCKSTEP_REL * scale, (name, np.abs(a - b).max(), scale)


def test_truth_without_jets_refused():
    act, _ = load_actuators()
    v = VW.replace(actuators=act, rcs=JETS)
    with pytest.raises(DomainError, match="both have reaction-control jets"):
        fl.ClosedLoopKernel(v, make_controller(v.inertia, "tuned"), truth=VW, backend="numpy")


def test_vehicle_without_jets_generates_the_same_functions():
    """A nominal without jets generates the five functions of before (so the same C source and
    library as before the jets existed); one with jets adds rk4j, rk4sj and air after them."""
    from rlv_igc.simulation import codegen

    plain = codegen.plant_functions(V0)
    assert codegen._names(plain) == codegen.FUNCTIONS
    assert "rlv_fl_rk4j" not in codegen.generate_c(plain)
    jets = codegen.plant_functions(V0.replace(rcs=JETS))
    assert codegen._names(jets) == codegen.FUNCTIONS + codegen.JET_FUNCTIONS
    assert "rlv_fl_rk4j_flat" in codegen.generate_c(jets)


def test_jet_schedules_change_only_the_kept_axes_handovers():
    from rlv_igc.vehicle import JET_SCHEDULES, jet_schedule, realistic_vehicle

    orbiter = jet_schedule("orbiter")
    np.testing.assert_array_equal(orbiter.qbar_handover, JETS.qbar_handover)
    np.testing.assert_array_equal(orbiter.mach_handover, JETS.mach_handover)
    kept = {"mach1": {0, 1, 2}, "roll_kept": {0}, "pitch_kept": {1}}
    for name in JET_SCHEDULES[1:]:
        j = jet_schedule(name)
        np.testing.assert_array_equal(j.torque_limit, JETS.torque_limit)
        np.testing.assert_array_equal(j.weight, JETS.weight)
        for axis in range(3):
            on_at_200_mach2 = bool(j.available(200.0, 2.0)[axis])
            assert on_at_200_mach2 == (axis in kept[name] or axis == 2), (name, axis)
            assert not j.available(50.0, 0.99)[axis]      # 50 psf, below Mach 1: every axis off
    v = realistic_vehicle()
    assert v.actuators is not None and type(v.moments).__name__ == "TableMomentModel"
    np.testing.assert_array_equal(v.rcs.qbar_handover, jet_schedule("pitch_kept").qbar_handover)
    assert realistic_vehicle(None).rcs is None
