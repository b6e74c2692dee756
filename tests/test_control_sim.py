"""Closed loop on the control-oriented model (17)-(18) alone (no guidance, no allocation).

Set-up (all runs): nominal inertia I of Sect. 4 in the controller; the
plant has 1.3 I or 0.7 I (Sect. 4's dI = 30% I, both signs) and the
paper's dD_i = [1 + sin(pi t/125) + sin(pi t/250)] 1e2 ft*lbf; 5 ms
sampling, RK4 between samples with M held. Start at Theta0 = [40, 0, 0]
deg, omega0 = 0.

Commands: a simultaneous 5 deg step in alpha, beta and sigma; a 1 deg/s
ramp in alpha, beta and sigma for 10 s, then hold. Numbers measured on
this code (seeded, deterministic) are quoted beside each assertion.
"""

import functools

import numpy as np
import pytest

from rlv_igc.simulation import NAMED_RUNS, command, kinematic_disturbance, named_case, named_run
from rlv_igc.metrics import settling_time, steady_residual
from rlv_igc.control import TUNED_OUTER_OBSERVER_GAINS
from rlv_igc.control import DisturbanceObserver, ObserverGains
from rlv_igc.paper import INERTIA_UNCERTAINTY

DI = INERTIA_UNCERTAINTY   # Sect. 4: dI = 30 % I, run with both signs

DEG = np.pi / 180.0


def _moving_average(x, n=200):
    c = np.cumsum(x, axis=0)
    return (c[n:] - c[:-n]) / n


@functools.lru_cache(maxsize=None)
def _run(name):
    """The named runs of the attitude chapter (the notebook shows the same ones); each runs once."""
    return named_run(f"attitude/{name}")


@pytest.mark.parametrize("frac", [DI, -DI])
def test_tuned_step_converges_and_observer_tracks_dF2(frac):
    h = _run("tuned-step-1.3I" if frac > 0 else "tuned-step-0.7I")
    so = h.sigma_o
    ts01 = settling_time(h.t, so, 0.1 * DEG)        # measured 8.1 s
    ts001 = settling_time(h.t, so, 0.01 * DEG)      # measured 10.3 s
    res = steady_residual(h.t, so, 20.0)            # measured 1.1e-9 rad
    assert 6.0 < ts01 < 10.0 and ts001 < 12.0
    assert res < 1e-8
    # inner observer vs the truth dF2 (inertia error + dD) from the truth model;
    # 1 s moving averages (the truth itself carries the 5 ms moment ripple)
    err = np.linalg.norm(_moving_average(h.dF2_hat - h.dF2_true), axis=1)
    ref = np.linalg.norm(_moving_average(h.dF2_true), axis=1)
    late = h.t[200:] >= 20.0
    assert np.max(err[late] / ref[late]) < 0.1      # measured ~4 %
    assert np.all(np.isfinite(h.M))


@pytest.mark.parametrize("frac", [DI, -DI])
def test_tuned_ramp_tracks(frac):
    h = _run("tuned-ramp-1.3I" if frac > 0 else "tuned-ramp-0.7I")
    n = np.linalg.norm(h.sigma_o, axis=1)
    during = (h.t > 3.0) & (h.t < 10.0)
    assert n[during].max() < 1e-3 * DEG              # ramp tracked (Theta*_dot feed-forward)
    assert n.max() < 0.3 * DEG                       # start-up transient, measured 0.20 deg
    assert settling_time(h.t, h.sigma_o, 0.01 * DEG) < 13.0   # after the ramp stops, 12.2 s
    assert steady_residual(h.t, h.sigma_o, 18.0) < 1e-7


def test_observer_buys_rejection_of_kinematic_disturbance():
    """Regulation under dD, +30 % inertia and the surrogate dF1: the observers
    cut the residual by > 100x (measured 8.7e-8 vs 1.4e-4 rad, tuned gains)."""
    full = _run("tuned-hold-dF1")
    base = _run("tuned-hold-dF1-no-observers")
    r_full = steady_residual(full.t, full.sigma_o, 20.0)
    r_base = steady_residual(base.t, base.sigma_o, 20.0)
    assert r_full < 3e-7 and r_base > 100 * r_full
    # outer observer estimate converges to the true dF1 (measured 0.2 % at the end)
    err = np.linalg.norm(_moving_average(full.dF1_hat - full.dF1_true), axis=1)
    scale = np.linalg.norm(full.dF1_true, axis=1).mean()
    assert np.max(err[full.t[200:] >= 20.0]) < 0.02 * scale


def test_integrators_and_observers_vs_proportional_dynamic_inversion():
    """Baseline: the same loop without observers and without the SOSM integrators
    (a nonlinear-P dynamic inversion) keeps a residual under dD + inertia error
    (measured 2.7e-6 rad); the full scheme's is > 100x smaller."""
    full = _run("tuned-step-1.3I")
    base = _run("tuned-step-1.3I-dynamic-inversion")
    r_full = steady_residual(full.t, full.sigma_o, 20.0)
    r_base = steady_residual(base.t, base.sigma_o, 20.0)
    assert r_base > 1e-6 and r_base > 100 * r_full


def test_paper_gains_are_slow_but_converge():
    """Sect. 4 gains: the 5 deg step (norm 8.66 deg) enters 1 deg at ~45 s and
    0.1 deg at ~85 s -- it does NOT settle within 60 s (see book/errata.md)."""
    h = _run("paper-step-1.3I")
    so = h.sigma_o
    ts1 = settling_time(h.t, so, 1.0 * DEG)
    ts01 = settling_time(h.t, so, 0.1 * DEG)
    assert 30.0 < ts1 < 60.0
    assert 60.0 < ts01 < 100.0
    assert steady_residual(h.t, so, 95.0) < 0.1 * DEG
    assert np.all(np.isfinite(h.M))


@pytest.mark.parametrize("gains, lo, hi", [
    (ObserverGains(), 0.4, 0.8),                    # paper: +-61 % limit cycle at 5 ms (measured)
    (TUNED_OUTER_OBSERVER_GAINS, 0.0, 1e-3),        # tuned: < 0.1 %
])
def test_observer_limit_cycle_at_5ms(gains, lo, hi):
    """Constant dF = [0.01, -0.02, 0]: spread of z2 over the last 10 s, relative."""
    obs = DisturbanceObserver(gains, dt=0.005)
    dF = np.array([0.01, -0.02, 0.0])
    sigma = np.zeros(3)
    obs.reset(sigma)
    z2 = []
    for _ in range(8000):
        obs.update(sigma, np.zeros(3))
        sigma = sigma + 0.005 * dF
        z2.append(obs.estimate.copy())
    z2 = np.array(z2[-2000:])
    spread = np.max(np.abs(z2 - dF), axis=0)[:2] / np.abs(dF[:2])
    assert lo <= spread.max() < hi


def test_scenario_commands():
    th, thd = command("ramp")(5.0)
    np.testing.assert_allclose(np.degrees(th), [45.0, 5.0, 5.0])
    np.testing.assert_allclose(np.degrees(thd), [1.0, 1.0, 1.0])
    assert np.array_equal(command("ramp")(12.0)[1], np.zeros(3))
    np.testing.assert_allclose(np.degrees(command("hold")(3.0)[0]), [40.0, 0.0, 0.0])
    np.testing.assert_allclose(kinematic_disturbance(5.0, None, None), [2e-3, -1e-3, 1e-3])
    with pytest.raises(ValueError, match="kind must be 'step', 'ramp' or 'hold'"):
        command("impulse")


def test_lemma2_observer_gains_also_converge():
    """Observer gains certified by Lemma 2 (preset "lemma2"): the step settles like
    the tuned set (measured 8.1 s to 0.1 deg) and the hold residual under dF1 stays
    far below the no-observer baseline (measured 3.9e-7 vs 1.4e-4 rad over
    t >= 20 s of the 30 s named run, which the notebook shows)."""
    h = _run("lemma2-step-1.3I")
    assert settling_time(h.t, h.sigma_o, 0.1 * DEG) < 10.0
    assert steady_residual(h.t, h.sigma_o, 20.0) < 1e-6
    full = _run("lemma2-hold-dF1")
    base = _run("tuned-hold-dF1-no-observers")
    assert steady_residual(full.t, full.sigma_o, 20.0) * 100 < steady_residual(base.t, base.sigma_o, 20.0)


def test_named_runs_are_values_of_the_engine():
    """Every named run is a Case (picklable value) whose controller inertia is its vehicle's."""
    import pickle
    for name in NAMED_RUNS:
        case = named_case(name)
        assert case.name == name and case.plant == "control_oriented"
        again = pickle.loads(pickle.dumps(case))
        assert again.preset == case.preset and np.array_equal(again.truth_inertia, case.truth_inertia)
    with pytest.raises(KeyError, match="no named run 'attitude/nope'"):
        named_case("attitude/nope")


def test_controller_inertia_comes_from_the_case_vehicle():
    """A user's vehicle reaches the control branch: doubling the nominal inertia doubles M."""
    from rlv_igc.simulation import make_case_controller
    base = named_case("attitude/tuned-step-1.3I")
    v2 = base.vehicle.replace(inertia=2.0 * base.vehicle.inertia)
    c1, c2 = make_case_controller(base), make_case_controller(base.replace(vehicle=v2))
    args = (0.0, np.radians([41.0, 0.5, 0.2]), np.array([0.01, -0.02, 0.005]), np.radians([40.0, 0, 0]), np.zeros(3))
    np.testing.assert_allclose(c2.step(*args), 2.0 * c1.step(*args), rtol=1e-12)
