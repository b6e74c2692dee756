"""Path protection between re-solves and terminal feedback to the h_f crossing (issue 18 §4, §5).

Fast tests check the two laws of :mod:`rlv_igc.guidance.protection` and
:mod:`rlv_igc.guidance.terminal` as pure functions: the limiter bites only
near a limit, its cut undoes the predicted excess through the model's own
sensitivity, its commands stay continuous; the terminal predictor agrees
with an independent integration, and the corrector, closed around a truth
whose lift and drag are 3 % off its model, meets (35) where holding the plan
misses.
The slow tests fly the 6-DOF loop with a scheduled jump of the truth.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rlv_igc.dynamics.translational import translational_rhs
from rlv_igc.errors import InputTypeError, DimensionError, DomainError, NonFiniteError
from rlv_igc.guidance.protection import (PathProtection, ProtectionState, apply_cuts, cut_commands,
                                         path_limits, protection_step, sensed_path)
from rlv_igc.guidance.terminal import (TerminalFeedback, correction_at, predict_crossing,
                                       terminal_correction)
from rlv_igc.paper import STOP_TOLERANCE
from rlv_igc.simulation import Case
from rlv_igc.vehicle import ScaledAero, load_vehicle
from rlv_igc.vehicle.constraints import lift_drag, normal_load

_D = math.pi / 180.0
X_PEAK = np.array([159000.0, 0.0, 0.0, 11900.0, -1.5 * _D, 0.0])   # Case 1's load peak (~110 s)
ALPHA_PEAK = 23.5 * _D


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _steps(vehicle, ys, settings=PathProtection()):
    """The limiter's cuts over a sequence of sensed [Qdot, qbar, n]."""
    s, out = ProtectionState(), []
    lim = path_limits(vehicle)
    for y in ys:
        s = protection_step(s, y, X_PEAK, ALPHA_PEAK, vehicle, lim, settings)
        out.append((s.cut_alpha, s.cut_sigma))
    return np.array(out)


def test_the_limiter_does_nothing_below_its_onset(vehicle):
    lim = path_limits(vehicle)
    # rising to 98.5 % of every limit over 40 s: with the 2 s lead, 98.9 % predicted, below 0.99
    ramp = np.linspace(0.90, 0.985, 400)[:, None] * lim[None, :]
    cuts = _steps(vehicle, ramp)
    assert np.all(cuts == 0.0)


def test_the_limiter_bites_near_a_limit_within_its_rates(vehicle):
    lim = path_limits(vehicle)
    P = PathProtection()
    ys = np.tile([0.5 * lim[0], 0.5 * lim[1], 1.02 * lim[2]], (100, 1))     # 2 % over the n limit
    cuts = _steps(vehicle, ys)
    d = np.diff(np.vstack([[0.0, 0.0], cuts]), axis=0)
    assert np.all(d[:, 0] <= P.alpha_attack * P.period * (1 + 1e-12))
    assert np.all(d[:, 1] <= P.sigma_attack * P.period * (1 + 1e-12))
    # the alpha cut settles where the model's load falls by the excess (1.02 -> onset 0.99)
    ca = cuts[-1, 0]
    ratio = float(normal_load(X_PEAK[0], X_PEAK[3], ALPHA_PEAK - ca, vehicle)
                  / normal_load(X_PEAK[0], X_PEAK[3], ALPHA_PEAK, vehicle))
    assert ratio == pytest.approx(math.exp(-(1.02 - P.onset)), abs=2e-3)   # ln n falls by it
    assert cuts[-1, 1] == pytest.approx(P.k_sigma * (1.02 - P.onset), rel=1e-9)
    # back below the limit: the cuts relax at the release rates, down to zero
    rel = _steps(vehicle, np.vstack([ys, np.tile(0.8 * lim, (400, 1))]))[100:]
    dr = np.diff(np.vstack([cuts[-1], rel]), axis=0)
    assert np.all(dr[:, 0] >= -P.alpha_release * P.period * (1 + 1e-12))
    assert rel[-1, 0] == 0.0 and rel[-1, 1] == 0.0


def test_the_limiter_leads_a_rising_load(vehicle):
    lim = path_limits(vehicle)
    # n rising at 0.02 g/s from 96 % of the limit: the 2 s lead makes it bite before 99 %
    n = 0.96 * lim[2] + 0.02 * 0.1 * np.arange(30)
    ys = np.column_stack([0.5 * lim[0] * np.ones(30), 0.5 * lim[1] * np.ones(30), n])
    cuts = _steps(vehicle, ys)
    first = int(np.argmax(cuts[:, 0] > 0.0))
    assert cuts[:, 0].max() > 0.0 and n[first] < PathProtection().onset * lim[2]


def test_the_commands_stay_continuous_through_a_cut(vehicle):
    # a plan's smooth alpha, sigma over 20 s; the sensed load sweeps through the limit and back
    dt, P = 0.005, PathProtection()
    t = np.arange(0.0, 20.0, dt)
    Tc = np.column_stack([ALPHA_PEAK - 0.002 * t, 0 * t, 60 * _D + 0.01 * t])
    Tcd = np.column_stack([-0.002 + 0 * t, 0 * t, 0.01 + 0 * t])
    lim = path_limits(vehicle)
    steps = int(round(P.period / dt))
    s, cuts = ProtectionState(), np.zeros((t.size, 2))
    for i in range(0, t.size, steps):
        n = lim[2] * (0.97 + 0.05 * math.exp(-((t[i] - 8.0) / 3.0) ** 2))
        y = [0.5 * lim[0], 0.5 * lim[1], n]
        old, s = s, protection_step(s, y, X_PEAK, ALPHA_PEAK, vehicle, lim, P)
        j = np.arange(1, steps + 1)[:, None]
        c0, c1 = np.array([old.cut_alpha, old.cut_sigma]), np.array([s.cut_alpha, s.cut_sigma])
        cuts[i:i + steps] = c0 + (c1 - c0) * j / steps         # ramped over the period
    rates = np.gradient(cuts, dt, axis=0)
    A, Ad = cut_commands(Tc, Tcd, cuts, rates, vehicle.alpha_min)
    assert cuts[:, 0].max() > 0.1 * _D                                     # it did bite
    jump = np.max(np.abs(np.diff(A, axis=0)), axis=0)
    assert jump[0] <= (0.002 + P.alpha_attack) * dt * 1.01
    assert jump[2] <= (0.01 + P.sigma_attack) * dt * 1.01
    free = cuts.sum(axis=1) == 0.0
    np.testing.assert_allclose(A[free], Tc[free])                          # untouched elsewhere


def test_sensed_path_reads_excess_load_as_density(vehicle):
    x, a = X_PEAK, ALPHA_PEAK
    n = float(normal_load(x[0], x[3], a, vehicle))
    y1, y0 = sensed_path(1.2 * n, x, a, vehicle), sensed_path(n, x, a, vehicle)
    assert y1[1] / y0[1] == pytest.approx(1.2, rel=1e-12)
    assert y1[0] / y0[0] == pytest.approx(math.sqrt(1.2), rel=1e-12)
    # a load below the model's is not read as thinner air
    assert np.array_equal(sensed_path(0.8 * n, x, a, vehicle)[:2], y0[:2])


def test_apply_cuts_keeps_the_sign_and_alpha_min():
    a, s = apply_cuts(np.array([0.4, 0.4]), np.array([0.3, -0.3]), 0.1, 0.1, alpha_min=0.35)
    np.testing.assert_allclose(a, [0.35, 0.35])
    np.testing.assert_allclose(s, [0.2, -0.2])


def test_bad_inputs_are_named(vehicle):
    with pytest.raises(DomainError, match="onset"):
        PathProtection(onset=0.0)
    with pytest.raises(DomainError, match="period"):
        PathProtection(period=0.0)
    with pytest.raises(DimensionError, match="shape"):
        protection_step(ProtectionState(), [1.0, 2.0], X_PEAK, 0.3, vehicle, path_limits(vehicle))
    with pytest.raises(NonFiniteError):
        sensed_path(float("nan"), X_PEAK, 0.3, vehicle)
    with pytest.raises(DomainError, match="aero_scale"):
        terminal_correction(X_END, 0.0, [0.0, 1.0], [0.3] * 2, [0.1] * 2, TAEM, vehicle, aero_scale=0.0)
    with pytest.raises(DomainError, match="max_step"):
        TerminalFeedback(max_step=(0.1, -1.0))
    with pytest.raises(DomainError, match="terminal"):
        Case(vehicle, None, t_final=1.0, plant="six_dof", terminal="open")
    with pytest.raises(DomainError, match="truth_change"):
        Case(vehicle, None, t_final=1.0, plant="six_dof", truth_change=(-1.0, vehicle))
    with pytest.raises(InputTypeError, match="path_protection"):     # a wrong type, not a range
        Case(vehicle, None, t_final=1.0, plant="six_dof", path_protection="yes")


# ----------------------------------------------------------------------------- terminal feedback
TAEM = np.array([80000.0, 2500.0, -5.0 * _D])
X_END = np.array([82500.0, 0.0, 0.0, 2640.0, -4.6 * _D, 0.0])     # ~10 s before h_f
ALPHA_END, SIGMA_END = 0.29, 0.1


def test_predict_crossing_agrees_with_an_independent_integration(vehicle):
    tc, xc = predict_crossing(X_END, 0.0, [0.0, 60.0], [ALPHA_END] * 2, [SIGMA_END] * 2,
                              [(0.0, 0.0), (0.01, -0.001)], vehicle, TAEM[0])
    for j, (a, b) in enumerate([(0.0, 0.0), (0.01, -0.001)]):
        ev = lambda t, x: x[0] - TAEM[0]
        ev.terminal = True
        def rhs(t, x, a=a, b=b):
            return translational_rhs(x, ALPHA_END + a + b * t, SIGMA_END, vehicle)

        r = solve_ivp(rhs, (0.0, 60.0), X_END, events=ev, rtol=1e-10, atol=1e-8)
        assert tc[j] == pytest.approx(r.t_events[0][0], abs=2e-3)               # s
        assert xc[3, j] == pytest.approx(r.y_events[0][0][3], abs=0.01)         # ft/s
        assert xc[4, j] == pytest.approx(r.y_events[0][0][4], abs=1e-4 * _D)    # rad


def _fly_to_h_f(truth, vehicle, plan, feedback, period=0.2, aero_scale=1.0, x0=X_END):
    """Fly eqs. (1)-(6) of ``truth`` (midpoint, 10 ms) on the plan's alpha(t), corrected or not."""
    pt, pa = plan
    ps = np.full_like(pt, SIGMA_END)
    x, t, c, h = np.array(x0, dtype=float), 0.0, None, 0.01
    st = TerminalFeedback(period=period)
    while True:
        if feedback:
            c = terminal_correction(x, t, pt, pa, ps, TAEM, vehicle, previous=c, settings=st,
                                    aero_scale=aero_scale)
        for _ in range(int(round(period / h))):
            tm = t + h / 2
            a = np.interp(tm, pt, pa) + (0.0 if c is None else float(correction_at(c, tm)))
            xm = x + h / 2 * translational_rhs(x, a, SIGMA_END, truth)
            xn = x + h * translational_rhs(xm, a, SIGMA_END, truth)
            if xn[0] <= TAEM[0]:
                w = (x[0] - TAEM[0]) / (x[0] - xn[0])
                return x + w * (xn - x)
            x, t = xn, t + h


def test_terminal_feedback_meets_35_where_holding_the_plan_misses(vehicle):
    # a plan that brings the *model* to the interface: the corrector's own fixed point from X_END
    c = None
    for _ in range(10):
        c = terminal_correction(X_END, 0.0, [0.0, 60.0], [ALPHA_END] * 2, [SIGMA_END] * 2, TAEM,
                                vehicle, previous=c)
    assert abs(c.predicted[1]) < 0.1 and abs(c.predicted[2]) < 0.005 * _D    # < 0.05 of (35)
    pt = np.linspace(0.0, 60.0, 601)
    plan = (pt, ALPHA_END + correction_at(c, pt))
    model = _fly_to_h_f(vehicle, vehicle, plan, feedback=False)
    assert abs(model[3] - TAEM[1]) < 0.3 and abs(model[4] - TAEM[2]) < 0.01 * _D   # plan is right
    truth = vehicle.replace(aero=ScaledAero(vehicle.aero, 1.03, 1.03))   # lift, drag 3 % above
    hold = _fly_to_h_f(truth, vehicle, plan, feedback=False)
    fb = _fly_to_h_f(truth, vehicle, plan, feedback=True)
    miss_hold = (abs(hold[3] - TAEM[1]), np.rad2deg(abs(hold[4] - TAEM[2])))
    miss_fb = (abs(fb[3] - TAEM[1]), np.rad2deg(abs(fb[4] - TAEM[2])))
    assert miss_hold[0] > STOP_TOLERANCE["V"]                  # holding the plan misses (35) in V
    assert miss_fb[0] <= STOP_TOLERANCE["V"] / 3, (miss_hold, miss_fb)
    assert miss_fb[1] <= np.rad2deg(STOP_TOLERANCE["gamma"]) / 3, (miss_hold, miss_fb)
    # a 10 % weaker truth: the model's corrections alone fall short; scaled by the truth's K they meet it
    weak = vehicle.replace(aero=ScaledAero(vehicle.aero, 0.90, 0.90))
    raw = _fly_to_h_f(weak, vehicle, plan, feedback=True)
    known = _fly_to_h_f(weak, vehicle, plan, feedback=True, aero_scale=0.90)
    err = [(abs(x[3] - TAEM[1]) / STOP_TOLERANCE["V"], abs(x[4] - TAEM[2]) / STOP_TOLERANCE["gamma"])
           for x in (raw, known)]
    assert max(err[1]) < 0.5 and max(err[1]) < max(err[0]), err


def test_terminal_feedback_with_the_estimated_lift_and_drag_meets_35_where_one_load_ratio_misses(
        vehicle):
    # issue 18's corner 2: K_L = 0.765, K_D = 0.935, and a last plan that is right for them (as
    # the re-plans with the estimates make it). One load ratio n_truth / n_model reads ~0.79 and
    # leaves the predictor's drag 15 % low: it corrects a right plan into a miss. The estimator's
    # pair (K_L, K_D) is the truth's: the corrector leaves the plan alone.
    K = (0.765, 0.935)
    truth = vehicle.replace(aero=ScaledAero(vehicle.aero, *K))
    x0 = np.array([82500.0, 0.0, 0.0, 2680.0, -4.3 * _D, 0.0])     # ~11 s before h_f
    c = None
    for _ in range(10):
        c = terminal_correction(x0, 0.0, [0.0, 60.0], [0.33] * 2, [SIGMA_END] * 2, TAEM, vehicle,
                                previous=c, aero_scale=K)
    pt = np.linspace(0.0, 60.0, 601)
    plan = (pt, 0.33 + correction_at(c, pt))
    hold = _fly_to_h_f(truth, vehicle, plan, feedback=False, x0=x0)
    assert abs(hold[3] - TAEM[1]) < 0.3 and abs(hold[4] - TAEM[2]) < 0.01 * _D   # plan is right
    a0 = float(plan[1][0])
    K1 = float(normal_load(x0[0], x0[3], a0, truth) / normal_load(x0[0], x0[3], a0, vehicle))
    assert 0.78 < K1 < 0.80
    one = _fly_to_h_f(truth, vehicle, plan, feedback=True, aero_scale=K1, x0=x0)
    pair = _fly_to_h_f(truth, vehicle, plan, feedback=True, aero_scale=K, x0=x0)
    err = [max(abs(x[3] - TAEM[1]) / STOP_TOLERANCE["V"],
               abs(x[4] - TAEM[2]) / STOP_TOLERANCE["gamma"]) for x in (one, pair)]
    assert err[0] > 1.0 and err[1] < 0.2, err          # in units of the (35) tolerances
    with pytest.raises(DomainError, match="pair"):
        terminal_correction(X_END, 0.0, [0.0, 1.0], [0.3] * 2, [0.1] * 2, TAEM, vehicle,
                            aero_scale=(0.9, -1.0))


# ----------------------------------------------------------------------------- 6-DOF flights (slow)
@pytest.fixture(scope="module")
def lift_jump(vehicle):
    """Case 1's truth with 8 % more lift from t = 90.5 s on (between the re-solves at 90, 91 s)."""
    return (90.5, vehicle.replace(aero=ScaledAero(vehicle.aero, 1.08, 1.0)))


def _flight(vehicle, **kw):
    from rlv_igc.simulation import flight_case
    from rlv_igc.simulation.closed_loop import fly

    return fly(flight_case(1, vehicle=vehicle, record_every=20, **kw))


def _within_limits(h):
    s = h.meta["summary"]
    assert h.stop_reason == "time_limit", h.message                        # flew through the peak
    for name, lim in s["path_limits"].items():
        assert s["path_max"][name] <= 1.01 * lim, (name, s["path_max"][name], lim)
    return s


@pytest.mark.slow
@pytest.mark.parametrize("u", [0.0, 0.1])
def test_a_truth_jump_between_re_solves_stays_within_1_percent_with_protection(vehicle, lift_jump, u):
    # the limiter alone: the re-plans keep the nominal model (estimator off), so without
    # protection they drive n past its limit (2.55 g), with it n stays within 1 %
    bare = _flight(vehicle, t_final=150.0, truth_change=lift_jump, path_protection=False,
                   density_uncertainty=u, estimator=False)
    assert bare.stop_reason == "path_violation"
    assert bare.meta["summary"]["path_max"]["load_factor"] > 1.01 * vehicle.n_max
    prot = _flight(vehicle, t_final=150.0, truth_change=lift_jump, path_protection=True,
                   density_uncertainty=u, estimator=False)
    s = _within_limits(prot)
    assert s["protection"]["first_active_t_s"] > lift_jump[0]
    assert s["protection"]["max_cut_alpha_deg"] > 0.0
    # the commands it flew stay continuous: no step above the rate bounds over 20 samples
    da = np.abs(np.diff(prot.alpha_cmd))
    assert np.max(da) < (2 * 2.0 + 1.0) * _D * 0.005 * 20


@pytest.mark.slow
def test_the_default_scheme_senses_a_truth_jump_and_holds_the_limits(vehicle, lift_jump):
    # the default scheme (estimator, limiter): the IMU senses the new truth's forces, the
    # estimate of K_L moves to the jump's 1.08 and the limiter bites from the next period.
    # Until this test, a scheduled truth change reached the plant but not the IMU (the
    # estimator and the limiter sensed the old truth: the limiter never acted, n hit 2.55 g)
    h = _flight(vehicle, t_final=150.0, truth_change=lift_jump)
    s = _within_limits(h)
    period = PathProtection().period                  # the limiter acts from the next period
    assert lift_jump[0] < s["protection"]["first_active_t_s"] <= lift_jump[0] + period + 1e-9
    K_L = h.lift_scale_est[(h.t > 120.0) & (h.t < 150.0)]
    assert np.all(np.abs(K_L - 1.08) < 0.03 * 1.08), (K_L.min(), K_L.max())
    K_D = h.drag_scale_est[(h.t > 120.0) & (h.t < 150.0)]
    assert np.all(np.abs(K_D - 1.0) < 0.03), (K_D.min(), K_D.max())


@pytest.mark.slow
def test_terminal_feedback_meets_35_after_a_truth_change_in_the_last_10_s(vehicle):
    # 5 % more lift and drag from 4.9 s before the h_f crossing (nominal crossing at ~725.9 s),
    # inside the last 5 s, after the last re-solve: no re-plan sees it (the estimator does; a
    # change 3 s earlier is absorbed by the last re-plans, and holding their plan meets (35)).
    # Flown: hold 5.5 ft/s, 0.170 deg at the crossing; feedback 0.009 ft/s, 0.002 deg
    late = (721.0, vehicle.replace(aero=ScaledAero(vehicle.aero, 1.05, 1.05)))
    hold = _flight(vehicle, truth_change=late, terminal="hold")
    fb = _flight(vehicle, truth_change=late, terminal="feedback")
    assert hold.stop_reason == "taem_missed", hold.meta["summary"]["terminal_error"]
    assert fb.stop_reason == "taem_reached", fb.meta["summary"]["terminal_error"]
    assert fb.meta["summary"]["terminal"]["updates"] > 10


def test_a_scheduled_truth_change_takes_effect_at_its_sample(vehicle):
    from rlv_igc.simulation import flight_case
    from rlv_igc.simulation.closed_loop import fly

    lifted = vehicle.replace(aero=ScaledAero(vehicle.aero, 1.10, 1.0))
    h0 = fly(flight_case(1, vehicle=vehicle, t_final=2.0))
    h1 = fly(flight_case(1, vehicle=vehicle, t_final=2.0, truth_change=(1.0, lifted)))
    k = int(np.searchsorted(h0.t, 1.0))                      # the sample at t = 1 s
    np.testing.assert_array_equal(h1.load_factor[:k], h0.load_factor[:k])   # the same flight before
    # at the change, only the lift moves: n = (L cos a + D sin a) / (m g0) with L 10 % up
    L, D = lift_drag(h1.h[k], h1.V[k], h1.alpha[k], vehicle)
    a = h1.alpha[k]
    expect = float((1.10 * L * np.cos(a) + D * np.sin(a)) / (vehicle.mass * vehicle.g0))
    assert h1.load_factor[k] == pytest.approx(expect, rel=2e-3)            # beta, rates: a few 1e-4
    assert h1.load_factor[k] / h0.load_factor[k] > 1.05
