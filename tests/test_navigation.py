"""Flight software that sees measurements (issue 18): IMU, navigated state, the K_L/K_D estimator.

The estimator tests feed it the specific force a truth vehicle with known
multipliers produces (:func:`rlv_igc.dynamics.specific_force.aerodynamic_specific_force`)
through the IMU model, and check the filter law (first-order convergence
with time constant tau), its noise reduction against the closed form
``sqrt((1 - beta) / (1 + beta))``, and the hold below the sensing
threshold. The last test flies the closed loop with a truth vehicle that
raises as soon as any flight-software module (guidance, gpm, control,
allocation, navigation) touches it.
"""

import dataclasses
import math
import sys

import numpy as np
import pytest

from rlv_igc.campaign import corner_draws, truth_vehicle
from rlv_igc.dynamics.specific_force import aerodynamic_specific_force, lift_drag_from_specific_force
from rlv_igc.errors import DimensionError, DomainError
from rlv_igc.navigation import NAVIGATION_ERROR, NAVIGATION_GRADE, AeroScaleEstimator, Imu, ImuGrade, Navigator
from rlv_igc.simulation import flight_case
from rlv_igc.simulation.closed_loop import HISTORY_UNITS, fly
from rlv_igc.vehicle import Vehicle, load_vehicle
from rlv_igc.vehicle.constraints import normal_load

SEED = 20261213
DT = 0.005


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle()


def _states(n, h=150000.0, V=15000.0, alpha=0.70, beta=0.0, rng=None):
    """n samples around one flight condition (small attitude motion when rng is given)."""
    x = np.tile([h, 0.1, 0.2, V, -0.01, 0.5, alpha, beta, 0.3, 0.0, 0.0, 0.0], (n, 1))
    if rng is not None:
        x[:, 6] += np.deg2rad(0.5) * np.sin(np.linspace(0.0, 20.0, n))
        x[:, 7] += np.deg2rad(0.2) * np.cos(np.linspace(0.0, 13.0, n))
    return x


def _corner(vehicle, **scales):
    return truth_vehicle(vehicle, corner_draws(**scales))


# ------------------------------------------------------------------ specific force
def test_specific_force_is_the_load_factor_and_inverts_at_any_sideslip(vehicle):
    x = _states(50, rng=True)
    f = aerodynamic_specific_force(x, vehicle)
    x0 = x.copy()
    x0[:, 7] = 0.0
    n = normal_load(x0[:, 0], x0[:, 3], x0[:, 6], vehicle)
    # beta = 0: -f_z is the body-normal load factor (constraints.normal_load) times g0
    np.testing.assert_allclose(-aerodynamic_specific_force(x0, vehicle)[:, 2] / vehicle.g0, n, rtol=1e-12)
    assert np.all(np.abs(f[:, 1]) > 0.0)                  # sideslip puts drag on the body y axis
    aL, aD = lift_drag_from_specific_force(f, x[:, 6], x[:, 7])
    from rlv_igc.vehicle.constraints import lift_drag
    L, D = lift_drag(x[:, 0], x[:, 3], x[:, 6], vehicle)
    np.testing.assert_allclose(aL, L / vehicle.mass, rtol=1e-12)
    np.testing.assert_allclose(aD, D / vehicle.mass, rtol=1e-12)
    with pytest.raises(DimensionError):
        aerodynamic_specific_force(x[:, :6], vehicle)


# ------------------------------------------------------------------ IMU
def test_imu_bias_and_noise_have_the_grade_statistics():
    grade = ImuGrade(accel_bias=0.05, accel_scale=0.0, accel_vrw=0.002, gyro_bias=1e-4, gyro_scale=0.0,
                     gyro_arw=1e-5)
    biases, stds = [], []
    for seed in range(200):
        imu = Imu(grade, DT, seed)
        f, w = imu.measure(np.zeros((400, 3)), np.zeros((400, 3)))
        biases.append(imu.accel_bias)
        stds.append(np.std(f - imu.accel_bias, axis=0))
        np.testing.assert_allclose(np.mean(w, axis=0), imu.gyro_bias, atol=6 * 1e-5 / math.sqrt(DT) / 20)
    # per-flight bias ~ N(0, 0.05^2): its spread over 200 flights within 15 %
    assert np.std(biases) == pytest.approx(0.05, rel=0.15)
    # per-sample white noise N / sqrt(dt)
    assert np.mean(stds) == pytest.approx(0.002 / math.sqrt(DT), rel=0.02)


def test_imu_is_seeded_and_navigation_grade_is_the_datasheets():
    a = Imu(NAVIGATION_GRADE, DT, SEED).measure(np.ones((5, 3)), np.zeros((5, 3)))
    b = Imu(NAVIGATION_GRADE, DT, SEED).measure(np.ones((5, 3)), np.zeros((5, 3)))
    c = Imu(NAVIGATION_GRADE, DT, SEED + 1).measure(np.ones((5, 3)), np.zeros((5, 3)))
    assert np.array_equal(a[0], b[0]) and not np.array_equal(a[0], c[0])
    g = NAVIGATION_GRADE
    assert g.accel_bias / 32.174 == pytest.approx(25e-6)                      # 25 micro-g
    assert np.rad2deg(g.gyro_bias) * 3600.0 == pytest.approx(0.0035)          # deg/h
    assert np.rad2deg(g.gyro_arw) * 60.0 == pytest.approx(0.002)              # deg/sqrt(h)
    with pytest.raises(DomainError):
        ImuGrade(-1.0, 0, 0, 0, 0, 0)


# ------------------------------------------------------------------ navigated state
def test_navigated_state_is_truth_when_off_and_gauss_markov_when_on():
    x = _states(10)
    off = Navigator(NAVIGATION_ERROR, DT, SEED, enabled=False)
    assert np.array_equal(off.navigated(x), x) and np.array_equal(off.current(x[0]), x[0])
    on = Navigator(NAVIGATION_ERROR.__class__(NAVIGATION_ERROR.sigma, tau=0.5), DT, SEED)
    e = on.navigated(np.zeros((40000, 12)))
    sig = np.asarray(NAVIGATION_ERROR.sigma)
    np.testing.assert_allclose(np.std(e, axis=0), sig, rtol=0.15)            # stationary sigma
    # lag-1 correlation exp(-dt/tau) (first-order Gauss-Markov)
    r1 = np.mean([np.corrcoef(e[:-1, i], e[1:, i])[0, 1] for i in range(12)])
    assert r1 == pytest.approx(math.exp(-DT / 0.5), abs=2e-3)
    # the current sample is the next to be flown: its error is the next one drawn, and asking
    # for it does not advance the error
    nxt = on.current(np.zeros(12))
    assert np.array_equal(nxt, on.ahead(1)[0]) and np.array_equal(on.current(np.zeros(12)), nxt)
    assert np.array_equal(on.navigated(np.zeros((1, 12)))[0], nxt)
    again = Navigator(NAVIGATION_ERROR.__class__(NAVIGATION_ERROR.sigma, tau=0.5), DT, SEED)
    assert np.array_equal(again.navigated(np.zeros((40000, 12))), e)          # seeded
    # drawn ahead in other chunks, the same stream (to rounding: lfilter's state carries over)
    chunked = Navigator(NAVIGATION_ERROR.__class__(NAVIGATION_ERROR.sigma, tau=0.5), DT, SEED)
    parts = [chunked.ahead(n) if n % 2 else None for n in (7, 300, 1693)]
    got = np.concatenate([chunked.navigated(np.zeros((n, 12))) for n in (7, 300, 1693)])
    np.testing.assert_allclose(got, e[:2000], rtol=0, atol=1e-12 * sig.max())
    assert np.array_equal(parts[0], got[:7])


# ------------------------------------------------------------------ estimator
def test_estimator_converges_on_a_known_bias_with_time_constant_tau(vehicle):
    truth = _corner(vehicle, CL=1.10, CD=0.92, density=1.15)
    KL, KD = 1.10 * 1.15, 0.92 * 1.15          # what the truth applies: CL and CD times the density
    x = _states(int(5.0 / DT), rng=True)
    f, _ = Imu(NAVIGATION_GRADE, DT, SEED).measure(aerodynamic_specific_force(x, truth), x[:, 9:12])
    est = AeroScaleEstimator(vehicle, DT, tau=0.5)
    K = est.update(x, f)
    # first-order law: the error after t = tau is exp(-1) of the initial one (to the sampling)
    k_tau = int(0.5 / DT) - 1
    assert (K[k_tau, 0] - KL) / (1.0 - KL) == pytest.approx(math.exp(-1.0), abs=0.01)
    assert (K[k_tau, 1] - KD) / (1.0 - KD) == pytest.approx(math.exp(-1.0), abs=0.01)
    # after 10 tau: within 0.1 % (the IMU's 100 ppm scale factor and 25 micro-g bias are below)
    np.testing.assert_allclose(K[-1], [KL, KD], rtol=1e-3)
    assert est.sensed.tolist() == [x.shape[0]] * 2


def test_estimator_rejects_noise_as_the_first_order_filter_predicts(vehicle):
    noisy = ImuGrade(0.0, 0.0, accel_vrw=0.02, gyro_bias=0.0, gyro_scale=0.0, gyro_arw=0.0, name="noisy")
    x = _states(int(40.0 / DT))
    f, _ = Imu(noisy, DT, SEED).measure(aerodynamic_specific_force(x, vehicle), x[:, 9:12])
    est = AeroScaleEstimator(vehicle, DT, tau=0.5)
    raw = est.ratios(x, f)
    K = est.update(x, f)
    steady = slice(int(5.0 / DT), None)
    beta = math.exp(-DT / 0.5)
    predicted = np.std(raw[steady], axis=0) * math.sqrt((1.0 - beta) / (1.0 + beta))
    np.testing.assert_allclose(np.std(K[steady], axis=0), predicted, rtol=0.2)
    assert np.all(np.std(K[steady], axis=0) < 0.1 * np.std(raw[steady], axis=0))
    np.testing.assert_allclose(np.mean(K[steady], axis=0), 1.0, atol=3 * predicted.max())


def test_estimator_holds_below_the_sensing_threshold(vehicle):
    truth = _corner(vehicle, CL=1.2, CD=0.8)
    est = AeroScaleEstimator(vehicle, DT)
    # 400 kft: the modelled lift and drag accelerations are far below 0.05 g
    high = _states(400, h=400000.0, V=20000.0)
    f_high, _ = Imu(NAVIGATION_GRADE, DT, SEED).measure(aerodynamic_specific_force(high, truth), high[:, 9:12])
    assert np.all(np.isnan(est.ratios(high, f_high)))
    K = est.update(high, f_high)
    assert np.all(K == 1.0) and est.sensed.tolist() == [0, 0]
    # sensed, then held at its value while the pressure is too low again
    low = _states(1000)
    K1 = est.update(low, aerodynamic_specific_force(low, truth))[-1]
    np.testing.assert_allclose(K1, [1.2, 0.8], rtol=1e-3)
    K2 = est.update(high, f_high)
    assert np.all(K2 == K1)
    with pytest.raises(DimensionError):
        est.update(low[:, :6], aerodynamic_specific_force(low, truth))
    assert np.all(est.estimate == K1)                                        # a failed call changes nothing
    with pytest.raises(DomainError):
        AeroScaleEstimator(vehicle, DT, tau=0.0)


# ------------------------------------------------------------------ no truth in the flight software
_FSW = ("rlv_igc.guidance", "rlv_igc.gpm", "rlv_igc.control", "rlv_igc.allocation", "rlv_igc.navigation")


def _flight_software_caller():
    f = sys._getframe(2)
    while f is not None:
        mod = f.f_globals.get("__name__", "")
        if mod.startswith(_FSW):
            return mod
        f = f.f_back
    return None


class TruthTouched(AssertionError):
    pass


class _TripwireVehicle(Vehicle):
    """The truth vehicle of a flight: raises when a flight-software module reads any of it."""

    def __getattribute__(self, name):
        if not name.startswith("__"):
            mod = _flight_software_caller()
            if mod is not None:
                raise TruthTouched(f"flight software {mod} read truth_vehicle.{name}")
        return object.__getattribute__(self, name)


def _tripwire(v):
    return _TripwireVehicle(**{f.name: getattr(v, f.name) for f in dataclasses.fields(Vehicle)})


def test_flight_software_never_touches_the_truth_vehicle(vehicle):
    truth = _tripwire(_corner(vehicle, CL=1.05, density=1.05))
    # the tripwire works: a flight-software object built on it raises
    with pytest.raises(TruthTouched, match="rlv_igc.navigation"):
        AeroScaleEstimator(truth, DT)
    h = fly(flight_case(1, vehicle=vehicle, truth_vehicle=truth, t_final=17.0))
    s = h.meta["summary"]
    assert h.stop_reason == "time_limit", h.message
    assert s["feedback_count"] == 2 and s["failed_solves"] == 0
    # the estimates, formed from the IMU only, see the truth's multipliers: K_L = 1.05 * 1.05, K_D = 1.05
    est = s["aero_scale_estimate"]
    assert est["lift_scale"] == pytest.approx(1.05 * 1.05, rel=2e-3)
    assert est["drag_scale"] == pytest.approx(1.05, rel=2e-3)
    assert h.lift_scale_est.shape == h.t.shape and HISTORY_UNITS["lift_scale_est"] == "1"
    assert np.all(np.isfinite(h.lift_scale_est)) and np.all(np.isfinite(h.drag_scale_est))


def test_case_validates_the_new_switches(vehicle):
    from rlv_igc.errors import InputTypeError
    with pytest.raises(InputTypeError, match="estimator must be True or False"):
        flight_case(1, vehicle=vehicle, estimator="on")
    with pytest.raises(InputTypeError, match="navigation_error"):
        flight_case(1, vehicle=vehicle, navigation_error=1)
    c = flight_case(1, vehicle=vehicle)
    assert c.estimator is True and c.navigation_error is False


def test_campaign_spec_carries_the_estimator_switch():
    from rlv_igc.campaign import CampaignSpec, campaign_case

    off = CampaignSpec(2, estimator=False)
    # written when on (the default); a store without the key was flown before the estimator existed
    assert "estimator" not in off.settings() and CampaignSpec(2).settings()["estimator"] is True
    assert CampaignSpec.from_settings(off.settings()) == off
    assert CampaignSpec.from_settings(CampaignSpec(2).settings()) == CampaignSpec(2)
    assert campaign_case(off, 1).estimator is False and campaign_case(CampaignSpec(2), 1).estimator is True
    with pytest.raises(DomainError, match="estimator must be True or False"):
        CampaignSpec(2, estimator="off")
    nav = CampaignSpec(2, navigation_error=True)
    assert nav.settings()["navigation_error"] is True and CampaignSpec.from_settings(nav.settings()) == nav
    assert campaign_case(nav, 1).navigation_error is True


def test_sensed_load_factor_is_the_truths_to_the_imu_grade(vehicle):
    from rlv_igc.simulation.sensing import Sensing

    truth = _corner(vehicle, CL=1.1, density=1.15)
    case = flight_case(1, vehicle=vehicle, truth_vehicle=truth)
    s = Sensing(case, 100)
    x = _states(100, rng=True)
    x[:, 7] = 0.0
    s.sense(x, 0)
    n_truth = normal_load(x[:, 0], x[:, 3], x[:, 6], truth)
    # to the IMU's own errors: 5 sigma of its scale factor, and of its bias plus per-sample noise
    g = NAVIGATION_GRADE
    atol = 5 * (g.accel_bias + g.accel_vrw / math.sqrt(DT)) / vehicle.g0
    np.testing.assert_allclose(s.load_factor_sensed, n_truth, rtol=5 * g.accel_scale, atol=atol)
    assert not np.allclose(s.load_factor_sensed, normal_load(x[:, 0], x[:, 3], x[:, 6], vehicle), atol=1e-2)


@pytest.mark.slow
@pytest.mark.parametrize("scales, expected", [(dict(CL=1.10, density=1.15), (1.265, 1.15)),
                                              (dict(CL=0.90, CD=1.10, density=0.85), (0.765, 0.935))],
                         ids=["CL1.10-rho1.15", "CL0.90-CD1.10-rho0.85"])
def test_corner_flights_estimate_the_truths_multipliers(vehicle, scales, expected):
    """Issue 18's corners, Case 1: over the second half of the flight the estimates stay within 3 % of
    K_L = s_CL (1 + b), K_D = s_CD (1 + b) (measured: within 0.03 %), and the flight meets (35)
    (corner 2 needs the estimates in the latency and terminal predictors too)."""
    assert expected == pytest.approx((scales.get("CL", 1.0) * scales["density"],
                                      scales.get("CD", 1.0) * scales["density"]), rel=1e-12)
    h = fly(flight_case(1, vehicle=vehicle, truth_vehicle=_corner(vehicle, **scales), record_every=20))
    assert h.meta["summary"]["aero_scale_estimate"]["used_by_guidance"]
    half = h.t >= 0.5 * h.t[-1]
    assert h.t[-1] > 300.0, h.meta["summary"]["stop_reason"]
    np.testing.assert_allclose(h.lift_scale_est[half], expected[0], rtol=0.03)
    np.testing.assert_allclose(h.drag_scale_est[half], expected[1], rtol=0.03)
    assert h.meta["summary"]["meets_taem_tolerance"], h.meta["summary"]["terminal_error"]


@pytest.mark.slow
def test_the_nominal_case_1_estimates_sit_at_one(vehicle):
    from rlv_igc.simulation import named_flight

    h = named_flight("case1/+0.3")
    assert h.meta["summary"]["meets_taem_tolerance"]
    late = h.t >= 20.0
    # no dispersion: 1 to the IMU's scale factor (100 ppm) and noise; measured within 3e-4
    np.testing.assert_allclose(h.lift_scale_est[late], 1.0, atol=1e-3)
    np.testing.assert_allclose(h.drag_scale_est[late], 1.0, atol=1e-3)


def test_a_truth_jump_reaches_the_estimates(vehicle):
    from rlv_igc.simulation.sensing import Sensing

    s = Sensing(flight_case(1, vehicle=vehicle), 4000)
    x = _states(2000)
    s.sense(x, 0)
    s.set_truth(_corner(vehicle, CD=1.2))
    s.sense(x, 2000)
    np.testing.assert_allclose(s.estimates[1999], 1.0, atol=1e-3)
    np.testing.assert_allclose(s.estimates[-1], [1.0, 1.2], rtol=1e-3)


def test_the_lazy_estimator_equals_one_call_per_period(vehicle):
    # Sensing measures every 0.1 s period and filters when an estimate is read: the same
    # numbers, bit for bit, as filtering each period as it is sensed (the recursion is the same)
    from rlv_igc.simulation.sensing import Sensing

    case = flight_case(1, vehicle=vehicle, navigation_error=True, truth_vehicle=_corner(vehicle, CL=0.9, CD=1.1))
    x = _states(400, rng=True)
    lazy, eager = Sensing(case, 400), Sensing(case, 400)
    for k in range(0, 400, 20):
        lazy.sense(x[k:k + 20], k)
        eager.sense(x[k:k + 20], k)
        eager.flush()
        if k == 200:                  # a re-plan reads the estimates midway
            assert lazy._pending
            np.testing.assert_array_equal(lazy.estimates[:220], eager.estimates[:220])
            assert not lazy._pending
    assert lazy._pending
    np.testing.assert_array_equal(lazy.estimates, eager.estimates)
    np.testing.assert_array_equal(lazy.sensed, eager.sensed)
    np.testing.assert_array_equal(lazy.estimator.estimate, eager.estimator.estimate)
    np.testing.assert_array_equal(lazy.load_factor_sensed, eager.load_factor_sensed)
    assert lazy.estimator.estimate[1] > 1.05          # the truth's drag was sensed


def test_the_lazy_estimator_filters_only_consecutive_samples(vehicle):
    # a gap in the sample indices: what was measured before it is filtered first, then the rest
    from rlv_igc.simulation.sensing import Sensing

    s = Sensing(flight_case(1, vehicle=vehicle), 100)
    x = _states(40)
    s.sense(x[:20], 0)
    s.sense(x[20:], 50)
    assert len(s._pending) == 1 and s._pending[0][0] == 50
    est = s.estimates
    assert np.all(np.isfinite(est[:20])) and np.all(np.isnan(est[20:50])) and np.all(np.isfinite(est[50:70]))


def test_the_attitude_loop_flies_the_navigated_attitude(vehicle):
    # the off-line plan and no limiter: only the 5 ms loop acts on what it sees, so two flights,
    # navigation error on and off, differ by what the controller was shown: alpha_on - alpha_off
    # follows -e_alpha, the navigated alpha's error (the same seeded stream, regenerated here)
    alpha = {}
    for nav in (False, True):
        c = flight_case(1, vehicle=vehicle, t_final=10.0, guidance="offline", path_protection=False,
                        navigation_error=nav, record_every=1)
        alpha[nav] = fly(c).alpha
    e = Navigator(NAVIGATION_ERROR, c.dt, c.seed).ahead(alpha[True].size)[:, 6]
    d = alpha[True] - alpha[False]
    late = slice(1000, None)                          # 5-10 s, after the first transient
    res = math.radians(1e-3)                          # the tracking resolution, 1/30 of 0.03 deg
    assert abs(np.mean(e[late])) > 5 * res            # this seed's error is large enough to show
    assert abs(np.mean(d[late]) + np.mean(e[late])) < res          # flown: 1.4e-5 deg
    # sample by sample the SOSM loop lags the slowly varying error: flown 0.002 deg of 0.0105
    assert np.max(np.abs(d[late] + e[late])) < 0.4 * np.max(np.abs(e[late]))
