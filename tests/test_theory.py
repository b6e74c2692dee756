"""Lemma 1, Lemma 2 bounds (15) and Theorem 1 (P, Q, c): closed forms and samples.

Seeded with tests/conftest.py SEED through the ``rng`` fixture.
"""

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from rlv_igc.vehicle import load_vehicle
from rlv_igc.dynamics import lumped_disturbance, paper_disturbance
from rlv_igc.vehicle import perturbed_inertia
from rlv_igc.control import ControllerGains
from rlv_igc.errors import NonFiniteError
from rlv_igc.theory import (
    lemma2_V,
    lemma2_Vdot,
    lemma2_Vdot_bound,
    lemma2_Vdot_worst,
    lemma2_sampled_margin,
    sample_states,
    theorem1_time_bound,
    theorem1_V,
    theorem1_Vdot,
    theorem1_Vdot_bound,
)
from rlv_igc.control import ObserverGains
from tests.conftest import SEED
from rlv_igc.theory import (
    check_lemma2,
    check_theorem1,
    lemma1_time_bound,
    lemma2_admissible_region,
    lemma2_decay,
    lemma2_gain_fixes,
    lemma2_matrices,
    paper_dD_rate_max,
    paper_observer_delta2,
    theorem1_best_c,
    theorem1_exponent,
    theorem1_matrices,
)

PAPER_OBS = ObserverGains()                      # Sect. 4: 0.15, 0.2, 0.35, 0.01
PAPER_OBS_K = (PAPER_OBS.k1, PAPER_OBS.k2, PAPER_OBS.k3, PAPER_OBS.k4)
# gain sets that satisfy (15) for the given deltas (checked in a test)
GOOD = [((1.0, 1.0, 2.0, 4.0), (0.0, 0.0)),
        ((2.0, 2.0, 5.0, 30.0), (0.2, 0.5)),
        ((0.15, 0.2, 0.35, 0.1), (0.0, 1e-5))]


# ---------------------------------------------------------------- Lemma 1
def test_lemma1_bound_is_exact_for_the_extremal_ode():
    # V' = -c V^a has V^(1-a)(t) = V0^(1-a) - c (1-a) t: it reaches 0 at the bound
    V0, c, a = 3.0, 0.7, 0.6
    T = lemma1_time_bound(V0, c, a)
    sol = solve_ivp(lambda t, v: [-c * max(v[0], 0.0) ** a], (0, 2 * T), [V0],
                    rtol=1e-10, atol=1e-14, dense_output=True)
    assert sol.sol(0.999 * T)[0] > 0.0
    assert sol.sol(1.001 * T)[0] < 1e-8
    assert T == pytest.approx(V0 ** (1 - a) / (c * (1 - a)))


@pytest.mark.parametrize("args, match", [((1.0, 0.0, 0.5), "c must be > 0"),
                                         ((1.0, 1.0, 1.0), "a must satisfy"),
                                         ((-1.0, 1.0, 0.5), "V0 must be >= 0"),
                                         ((math.nan, 1.0, 0.5), "V0 must be finite")])
def test_lemma1_rejects_bad_inputs(args, match):
    with pytest.raises(ValueError, match=match):
        lemma1_time_bound(*args)


# ---------------------------------------------------------------- Lemma 2: inputs
@pytest.mark.parametrize("bad", [0.0, -0.1, math.nan, math.inf])
@pytest.mark.parametrize("pos", range(4))
def test_check_lemma2_rejects_nonpositive_or_nonfinite_gains(bad, pos):
    k = list(PAPER_OBS_K)
    k[pos] = bad
    with pytest.raises(ValueError, match=f"k{pos + 1} must be"):
        check_lemma2(*k, 0.0, 0.0)


@pytest.mark.parametrize("name, kw", [("delta1", {"delta1": -1e-3}), ("delta2", {"delta2": -1.0}),
                                      ("delta2", {"delta2": math.inf})])
def test_check_lemma2_rejects_bad_deltas(name, kw):
    with pytest.raises(ValueError, match=name):
        check_lemma2(*PAPER_OBS_K, **kw)
    with pytest.raises(NonFiniteError):
        check_lemma2(*PAPER_OBS_K, delta1=math.nan)


def test_zero_delta_is_the_no_disturbance_case():
    r = check_lemma2(1.0, 1.0, 2.0, 4.0, 0.0, 0.0)
    assert r.bounds["k1_min"] == 0.0 and r.bounds["k3_Omega"] == 0.0 and r.satisfied


# ---------------------------------------------------------------- Lemma 2: closed forms
def test_zero_delta_bounds_reduce_to_moreno_osorio():
    # delta = 0: (15) is 4 k3 k4 > (8 k3 + 9 k1^2) k2^2 (Moreno-Osorio 2008, Q1 > 0)
    k1, k2, k3, _ = PAPER_OBS_K
    r = check_lemma2(*PAPER_OBS_K)
    assert r.bounds["k4_Omega"] == pytest.approx((8 * k3 + 9 * k1**2) * k2**2 / (4 * k3))
    assert r.bounds["k3_Psi"] == pytest.approx(-2 * k1**2)
    assert r.bounds["k4_Psi"] == 0.0


def test_paper_observer_gains_fail_only_the_k4_condition():
    r = check_lemma2(*PAPER_OBS_K, 0.0, paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"])
    assert r.conditions == {"k1": True, "k2": True, "k3": True, "k4": False}
    assert not r.satisfied and not r.certificate
    assert r.bounds["k4_Omega"] == pytest.approx(0.0858, abs=1e-4)


def test_good_gain_sets_satisfy_and_are_certified():
    for g, d in GOOD:
        r = check_lemma2(*g, *d)
        assert r.satisfied and r.certificate, (g, d, r.conditions)


def _sym_matrices():
    k1, k2, k3, k4, d1, d2 = sp.symbols("k1 k2 k3 k4 delta1 delta2", positive=True)
    Om = sp.Matrix([[k1 * k3 + k1**3 / 2 - k1 * d2, 0, -k1**2 / 2 - d2],
                    [0, k1 * k4 + sp.Rational(5, 2) * k1 * k2**2 - sp.Rational(3, 2) * k1 * k2 * d1,
                     -sp.Rational(3, 2) * k1 * k2],
                    [-k1**2 / 2 - d2, -sp.Rational(3, 2) * k1 * k2, k1 / 2]])
    Ps = sp.Matrix([[k2 * k3 + 2 * k1**2 * k2 - k2 * d2 - (2 * k3 + k1**2 / 2) * d1, 0,
                     -sp.Rational(3, 4) * k1 * d1],
                    [0, k2 * k4 + k2**3 - (2 * k4 + k2**2) * d1, -k2**2 - k2 * d1 / 2],
                    [-sp.Rational(3, 4) * k1 * d1, -k2**2 - k2 * d1 / 2, k2]])
    return (k1, k2, k3, k4, d1, d2), Om, Ps


def test_symbolic_reconstruction_of_every_printed_bound():
    """Each reconstructed bound of (15) is the PD boundary of Omega or Psi."""
    (k1, k2, k3, k4, d1, d2), Om, Ps = _sym_matrices()
    # matrices agree with the package at a random point
    vals = {k1: 0.7, k2: 1.3, k3: 2.1, k4: 3.3, d1: 0.11, d2: 0.29}
    _, Omn, Psn = lemma2_matrices(0.7, 1.3, 2.1, 3.3, 0.11, 0.29)
    assert np.allclose(np.array(Om.subs(vals), dtype=float), Omn)
    assert np.allclose(np.array(Ps.subs(vals), dtype=float), Psn)
    # k3_Omega: 2x2 minor (1,3) of Omega
    m13 = Om[0, 0] * Om[2, 2] - Om[0, 2] ** 2
    k3_om = sp.solve(sp.Eq(m13, 0), k3)[0]
    assert sp.simplify(k3_om - (3 * d2 + 2 * d2**2 / k1**2)) == 0
    # k4_Omega: det Omega = 0
    k4_om = sp.solve(sp.Eq(Om.det(), 0), k4)[0]
    printed = ((sp.Rational(3, 2) * k1**2 * k2 + 3 * k2 * d2) ** 2
               / (k1**2 * k3 - 2 * d2**2 - 3 * k1**2 * d2) + 2 * k2**2 + sp.Rational(3, 2) * k2 * d1)
    assert sp.simplify(k4_om - printed) == 0
    # k3_Psi: minor (1,3) of Psi, i.e. alpha2 = 0
    p13 = Ps[0, 0] * Ps[2, 2] - Ps[0, 2] ** 2
    k3_ps = sp.solve(sp.Eq(p13, 0), k3)[0]
    printed = (9 * (k1 * d1) ** 2 / (16 * k2 * (k2 - 2 * d1))
               + (k1**2 * d1 - 4 * k1**2 * k2 + 2 * k2 * d2) / (2 * (k2 - 2 * d1)))
    assert sp.simplify(k3_ps - printed) == 0
    alpha2 = (k2 * (k3 + 2 * k1**2 - d2) - (2 * k3 + k1**2 / 2) * d1
              - 9 * (k1 * d1) ** 2 / (16 * k2))
    assert sp.simplify(p13 / k2 - alpha2) == 0
    # k4_Psi: det Psi = 0
    k4_ps = sp.solve(sp.Eq(Ps.det(), 0), k4)[0]
    alpha1 = 9 * (k1 * d1) ** 2 * (k2 + d1 / 2) ** 2 / 16
    printed = alpha1 / (alpha2 * (k2 - 2 * d1)) + k2 * d1 * (8 * k2 + d1) / (4 * (k2 - 2 * d1))
    assert sp.simplify(k4_ps - printed) == 0


def test_symbolic_scalar_identity_behind_omega_and_psi():
    """delta = 0, m = 1: V_dot = -|x1|^(-1/2) z^T Q1 z - z^T Q2 z exactly (Moreno-Osorio)."""
    r, x2, k1, k2, k3, k4 = sp.symbols("r x2 k1 k2 k3 k4", positive=True)
    w = k1 * sp.sqrt(r) + k2 * r - x2
    V = 2 * k3 * r + k4 * r**2 + x2**2 / 2 + w**2 / 2
    Vd = sp.diff(V, r) * (-k1 * sp.sqrt(r) - k2 * r + x2) + sp.diff(V, x2) * (-k3 - k4 * r)
    (_, _, K3, K4, D1, D2), Om, Ps = _sym_matrices()
    sub = {K3: k3, K4: k4, D1: 0, D2: 0, sp.Symbol("k1", positive=True): k1,
           sp.Symbol("k2", positive=True): k2}
    Q1 = Om.subs(sub)
    Q2 = Ps.subs(sub)
    z = sp.Matrix([sp.sqrt(r), r, x2])
    assert sp.expand(Vd + (z.T * Q1 * z)[0] / sp.sqrt(r) + (z.T * Q2 * z)[0]) == 0


@settings(deadline=None, max_examples=150)
@given(k1=st.floats(0.05, 5), k2=st.floats(0.05, 5), k3=st.floats(0.01, 20),
       k4=st.floats(0.01, 200), d1=st.floats(0.0, 1.0), d2=st.floats(0.0, 5.0))
def test_conditions_k3_k4_iff_omega_psi_positive_definite(k1, k2, k3, k4, d1, d2):
    assume(k2 > 2 * d1 * (1 + 1e-6))             # the k2 condition makes Psi's bounds defined
    r = check_lemma2(k1, k2, k3, k4, d1, d2)
    # numerically borderline draws (margin ~ rounding) are filtered, not silently passed
    assume(min(abs(r.margins["k3"]), abs(r.margins["k4"])) >= 1e-6 * (1 + k3 + k4))
    assert (r.conditions["k3"] and r.conditions["k4"]) == r.certificate


# ---------------------------------------------------------------- Lemma 2: sampled
@settings(deadline=None, max_examples=40)
@given(k1=st.floats(0.05, 5), k2=st.floats(0.05, 5), k3=st.floats(0.01, 20),
       k4=st.floats(0.01, 200), d1=st.floats(0.0, 1.0), d2=st.floats(0.0, 5.0),
       seed=st.integers(0, 2**16))
def test_omega_psi_bound_holds_for_any_gains(k1, k2, k3, k4, d1, d2, seed):
    """The bound V_dot <= -r^(-1/2) z'Om z - z'Ps z holds whatever the gains (it is an identity
    plus Cauchy-Schwarz); only its sign depends on (15)."""
    x1, x2 = sample_states(np.random.default_rng(SEED + seed), 2000)
    w, _, _ = lemma2_Vdot_worst(x1, x2, k1, k2, k3, k4, d1, d2)
    b = lemma2_Vdot_bound(x1, x2, k1, k2, k3, k4, d1, d2)
    scale = np.abs(b) + np.abs(lemma2_Vdot(x1, x2, k1, k2, k3, k4))
    assert np.all(w <= b + 1e-9 * scale)


@pytest.mark.parametrize("g, d", GOOD)
def test_worst_vdot_below_bound_and_negative(rng, g, d):
    x1, x2 = sample_states(rng, 100_000)
    w, D1, D2 = lemma2_Vdot_worst(x1, x2, *g, *d)
    b = lemma2_Vdot_bound(x1, x2, *g, *d)
    assert np.all(w <= b + 1e-9 * np.abs(b))
    assert np.all(b < 0) and np.all(w < 0)
    assert np.all(lemma2_V(x1, x2, *g) > 0)
    # the maximising disturbances are admissible
    assert np.all(np.linalg.norm(D1, axis=1) <= d[0] * np.linalg.norm(x1, axis=1) * (1 + 1e-12))
    assert np.all(np.linalg.norm(D2, axis=1) <= d[1] * (1 + 1e-12))
    # random admissible disturbances never beat the worst case
    u = rng.standard_normal(x1.shape)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    D2r = d[1] * rng.random((x1.shape[0], 1)) * u
    assert np.all(lemma2_Vdot(x1, x2, *g, 0.0, D2r) <= w + 1e-9 * np.abs(w))


def test_broken_k3_is_rejected_and_a_counterexample_is_sampled(rng):
    g, d = (1.0, 1.0, 0.2, 4.0), (0.0, 1.0)        # k3 < delta2
    r = check_lemma2(*g, *d)
    assert not r.conditions["k3"] and not r.satisfied
    margin, n_pos = lemma2_sampled_margin(rng, *g, *d, n=50_000)
    assert n_pos > 0 and margin > 0


def test_bound_without_disturbance_terms_is_violated(rng):
    # dropping the delta terms of Omega/Psi gives a wrong bound: samples beat it
    g, d = (2.0, 2.0, 5.0, 30.0), (0.2, 0.5)
    x1, x2 = sample_states(rng, 50_000)
    w, _, _ = lemma2_Vdot_worst(x1, x2, *g, *d)
    wrong = lemma2_Vdot_bound(x1, x2, *g, 0.0, 0.0)
    assert np.any(w > wrong + 1e-9 * np.abs(wrong))


def test_paper_observer_gains_decrease_on_samples_although_uncertified(rng):
    # (15) fails at k4, yet this V still decreases on every sample: (15) is sufficient only
    d2 = paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
    margin, n_pos = lemma2_sampled_margin(rng, *PAPER_OBS_K, 0.0, d2, n=50_000)
    assert n_pos == 0 and margin < 0
    # ... but a delta2 of 0.3 rad/s^3 (k3 < 3 delta2) does produce counter-examples
    margin, n_pos = lemma2_sampled_margin(rng, *PAPER_OBS_K, 0.0, 0.3, n=50_000)
    assert n_pos > 0


def test_lemma2_decay_constants():
    g1, g2 = lemma2_decay(2.0, 2.0, 5.0, 30.0, 0.2, 0.5)
    P, Om, Ps = lemma2_matrices(2.0, 2.0, 5.0, 30.0, 0.2, 0.5)
    assert g1 == pytest.approx(np.linalg.eigvalsh(Om).min() / math.sqrt(np.linalg.eigvalsh(P).max()))
    assert g2 == pytest.approx(np.linalg.eigvalsh(Ps).min() / np.linalg.eigvalsh(P).max())
    assert all(math.isnan(v) for v in lemma2_decay(*PAPER_OBS_K)[:1])


# ---------------------------------------------------------------- Theorem 1
def test_theorem1_matrices_and_positive_definiteness():
    k1, k2 = 0.7, 1.9
    P, Q = theorem1_matrices(k1, k2)
    assert np.allclose(P, [[k2 + k1**2 / 2, -k1 / 2], [-k1 / 2, 1.0]])
    assert np.allclose(Q, [[k1 * (k2 + k1**2), -k1**2], [-k1**2, k1]])
    assert np.linalg.det(Q) == pytest.approx(k1**2 * k2)
    assert np.linalg.det(P) == pytest.approx(k2 + k1**2 / 4)
    r = check_theorem1(k1, k2, 0.8)
    assert r.P_pd and r.Q_pd and r.satisfied
    assert np.allclose(r.eig_Q, np.linalg.eigvalsh(Q))
    assert r.a == pytest.approx(theorem1_exponent(0.8)) == pytest.approx(1.4 / 1.6)


@pytest.mark.parametrize("args, match", [((0.0, 1.0, 0.8), "k1 must be > 0"),
                                         ((1.0, -1.0, 0.8), "k2 must be > 0"),
                                         ((1.0, 1.0, 0.5), "0.5 < p < 1"),
                                         ((1.0, 1.0, 1.0), "0.5 < p < 1"),
                                         ((1.0, math.nan, 0.8), "k2 must be finite")])
def test_check_theorem1_rejects_bad_inputs(args, match):
    with pytest.raises(ValueError, match=match):
        check_theorem1(*args)


def test_symbolic_theorem1_vdot_identity_eq41():
    """V_dot of (39) along (16) equals ||z1||^((p-1)/p)[...] of (41), exactly (m = 2)."""
    r, a, b, k1, k2 = sp.symbols("r a b k1 k2", positive=True)
    p = sp.Rational(4, 5)
    x = sp.Matrix([r, 0])            # x1 on an axis (rotation invariance)
    y = sp.Matrix([a, b])            # x2 arbitrary (b signless is fine: enters squared)
    X1, X2 = sp.symbols("X1 X2", real=True)
    xv = sp.Matrix([X1, X2])
    nrm = sp.sqrt(X1**2 + X2**2)
    z1 = nrm ** (p - 1) * xv
    V = (k2 + k1**2 / 2) * (z1.T * z1)[0] + (y.T * y)[0] - k1 * (z1.T * y)[0]
    f1 = -k1 * nrm ** (p - 1) * xv + y
    g1 = sp.Matrix([sp.diff(V, X1), sp.diff(V, X2)])
    Y1, Y2 = sp.symbols("Y1 Y2", real=True)
    Vy = V.subs({a: Y1, b: Y2})
    g2 = sp.Matrix([sp.diff(Vy, Y1), sp.diff(Vy, Y2)]).subs({Y1: a, Y2: b})
    f2 = -k2 * p * nrm ** (2 * (p - 1)) * xv
    Vd = ((g1.T * f1)[0] + (g2.T * f2)[0]).subs({X1: r, X2: 0})
    rho, s, n2 = r**p, a, sp.sqrt(a**2 + b**2)
    eq41 = rho ** ((p - 1) / p) * (-k1 * p * (k2 + k1**2) * rho**2 + 2 * k1**2 * p * rho * s
                                   - k1 * n2**2 + k1 * (1 - p) * s**2)
    assert sp.simplify(sp.powsimp(sp.expand(Vd - eq41), force=True)) == 0


@pytest.mark.parametrize("k1, k2, p", [(0.2, 0.01, 0.8), (0.04, 0.01, 0.8), (1.0, 1.0, 0.6),
                                       (3.0, 20.0, 0.9), (0.01, 1.0, 0.55)])
def test_theorem1_sampled_inequalities(rng, k1, k2, p):
    x1, x2 = sample_states(rng, 100_000)
    r = check_theorem1(k1, k2, p)
    V = theorem1_V(x1, x2, k1, k2, p)
    vd = theorem1_Vdot(x1, x2, k1, k2, p)
    bd = theorem1_Vdot_bound(x1, x2, k1, k2, p)
    assert np.all(V > 0)
    assert np.all(vd <= bd + 1e-9 * np.abs(bd))                 # (42)
    assert np.max(bd / vd) == pytest.approx(1.0, abs=1e-6)      # (42) is tight (x2 || x1)
    ratio = -vd / V**r.a
    assert np.all(ratio >= r.c * (1 - 1e-9))                    # V_dot <= -c V^a
    assert r.c_eq47 <= r.c                                      # (47) valid but looser
    c_best = theorem1_best_c(k1, k2, p)
    assert r.c <= c_best * (1 + 1e-9)
    assert ratio.min() == pytest.approx(c_best, rel=2e-3)       # sampling finds the best c


@settings(deadline=None, max_examples=40)
@given(k1=st.floats(0.01, 10), k2=st.floats(0.001, 100), p=st.floats(0.51, 0.99),
       seed=st.integers(0, 2**16))
def test_theorem1_inequalities_for_any_gains(k1, k2, p, seed):
    x1, x2 = sample_states(np.random.default_rng(SEED + seed), 2000)
    r = check_theorem1(k1, k2, p)
    assert r.P_pd and r.Q_pd
    V = theorem1_V(x1, x2, k1, k2, p)
    vd = theorem1_Vdot(x1, x2, k1, k2, p)
    bd = theorem1_Vdot_bound(x1, x2, k1, k2, p)
    assert np.all(vd <= bd + 1e-9 * np.abs(bd))
    assert np.all(vd <= -r.c * V**r.a * (1 - 1e-9))


def test_printed_eq48_constant_is_not_valid_in_general(rng):
    # (48) read as c = lambda_min(Q)/(lambda_min(P) lambda_min(P))^((p-1)/(2p)) (no p,
    # lambda_min twice): a sampled counter-example to V_dot <= -c V^a exists here
    k1, k2, p = 0.01, 1.0, 0.55
    r = check_theorem1(k1, k2, p)
    assert r.c_eq48_printed > theorem1_best_c(k1, k2, p)
    x1, x2 = sample_states(rng, 100_000)
    V = theorem1_V(x1, x2, k1, k2, p)
    vd = theorem1_Vdot(x1, x2, k1, k2, p)
    assert np.any(vd > -r.c_eq48_printed * V**r.a)
    assert not np.any(vd > -r.c * V**r.a)


def test_wrong_q_without_p_factor_gives_counterexample(rng):
    # claiming V_dot <= -||z1||^((p-1)/p) zt^T Q zt (p dropped) is false: samples beat it
    k1, k2, p = 1.0, 1.0, 0.7
    x1, x2 = sample_states(rng, 20_000)
    _, Q = theorem1_matrices(k1, k2)
    vd = theorem1_Vdot(x1, x2, k1, k2, p)
    wrong = theorem1_Vdot_bound(x1, x2, k1, k2, p, Q=Q / p)
    assert np.any(vd > wrong)


def test_paper_controller_gains_satisfy_theorem1_but_bounds_are_long():
    g = ControllerGains()
    for k1, k2 in ((g.K1o, g.K2o), (g.K1i, g.K2i)):
        r = check_theorem1(k1, k2, g.p)
        assert r.satisfied
    # 1 deg attitude error, outer loop: Lemma 1 bound is ~6.3e3 s with the proved c
    T = theorem1_time_bound([math.radians(1.0), 0, 0], [0, 0, 0], g.K1o, g.K2o, g.p)
    assert 6.0e3 < T[0] < 6.6e3
    T5 = theorem1_time_bound([math.radians(5.0), 0, 0], [0, 0, 0], g.K1o, g.K2o, g.p)
    # homogeneity: T scales like ||x1||^(1 - p)
    assert T5[0] / T[0] == pytest.approx(5.0 ** (1 - g.p), rel=1e-12)


# ---------------------------------------------------------------- applied to Sect. 4
def test_paper_disturbance_rate_max_matches_dense_sampling():
    t = np.linspace(0.0, 500.0, 500_001)
    dD = np.array([paper_disturbance(ti)[0] for ti in t[::50]])
    rate = np.gradient(dD, t[::50])
    assert np.max(np.abs(rate)) == pytest.approx(paper_dD_rate_max(), rel=1e-4)
    assert paper_dD_rate_max() == pytest.approx(1.2 * math.pi)


def test_delta2_of_inertia_error_matches_lumped_disturbance(rng):
    # dF2 = I^-1 [dD/(1+f) - f/(1+f) M]: the gyroscopic terms cancel for I_t = (1+f) I
    I = load_vehicle().inertia
    for f in (0.3, -0.3):
        It = perturbed_inertia(I, f)
        for _ in range(5):
            w = 0.1 * rng.standard_normal(3)
            M = 1e5 * rng.standard_normal(3)
            dD = paper_disturbance(rng.uniform(0, 500))
            got = lumped_disturbance(w, M, I, It, dD)
            want = np.linalg.solve(I, dD / (1 + f) - f / (1 + f) * M)
            assert np.allclose(got, want, rtol=1e-9, atol=1e-15)
    d = paper_observer_delta2(load_vehicle().inertia, 0.0)
    assert d["delta2"] == pytest.approx(np.linalg.norm(np.linalg.solve(I, np.ones(3))) * 1.2 * math.pi)
    d = paper_observer_delta2(load_vehicle().inertia, 0.3, jerk_max=0.1)
    assert d["inertia_part"] == pytest.approx(0.3 / 1.3 * 0.1)
    with pytest.raises(ValueError, match="inertia_error"):
        paper_observer_delta2(load_vehicle().inertia, -1.0)


def test_admissible_region_of_paper_gains_is_empty_and_repair_works():
    d1 = np.linspace(0.0, 0.05, 6)
    d2 = np.linspace(0.0, 0.05, 6)
    reg = lemma2_admissible_region(*PAPER_OBS_K, d1, d2)
    assert not reg["satisfied"].any()
    assert not reg["conditions"]["k4"].any()
    d2p = paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
    fx = lemma2_gain_fixes(*PAPER_OBS_K, 0.0, d2p)
    k4m = fx["k4_min"]
    assert check_lemma2(*PAPER_OBS_K[:3], k4m * (1 + 1e-9), 0.0, d2p).satisfied
    assert not check_lemma2(*PAPER_OBS_K[:3], k4m * (1 - 1e-9), 0.0, d2p).satisfied
    lo, hi = fx["scale_interval"]
    for s, ok in ((lo * 1.001, True), (hi * 0.999, True), (lo * 0.99, False), (hi * 1.01, False)):
        assert check_lemma2(*(s * k for k in PAPER_OBS_K), 0.0, d2p).satisfied == ok
    k2m = fx["k2_max"]
    k1, _, k3, k4 = PAPER_OBS_K
    assert check_lemma2(k1, 0.999 * k2m, k3, k4, 0.0, d2p).satisfied
    assert not check_lemma2(k1, 1.001 * k2m, k3, k4, 0.0, d2p).satisfied
    with pytest.raises(ValueError, match="1-D"):
        lemma2_admissible_region(*PAPER_OBS_K, [[0.0]], [0.0])


@pytest.mark.parametrize("f, jerk", [(0.0, 0.0), (0.3, math.radians(1.0)), (0.3, math.radians(5.0)),
                                     (-0.3, math.radians(5.0))])
def test_suggested_gains_satisfy_lemma2(f, jerk):
    d2 = paper_observer_delta2(load_vehicle().inertia, f, jerk)["delta2"]
    fx = lemma2_gain_fixes(*PAPER_OBS_K, 0.0, d2)
    assert not check_lemma2(*PAPER_OBS_K, 0.0, d2).satisfied
    assert check_lemma2(*fx["suggested"], 0.0, d2).satisfied
    assert fx["suggested"][1] == PAPER_OBS_K[1]
    if d2 > PAPER_OBS_K[0] ** 2 / 2:               # k1 > sqrt(2 delta2) fails: k1 raised
        assert fx["suggested"][0] > PAPER_OBS_K[0] and fx["scale_interval"] is None


def test_repaired_region_contains_paper_point():
    d2p = paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
    k4 = 1.1 * lemma2_gain_fixes(*PAPER_OBS_K, 0.0, d2p)["k4_min"]
    reg = lemma2_admissible_region(*PAPER_OBS_K[:3], k4, [0.0], [0.0, d2p])
    assert reg["satisfied"].all()


@pytest.mark.parametrize("which, i, j", [("Omega", 0, 0), ("Omega", 0, 2), ("Omega", 1, 1),
                                         ("Psi", 0, 0), ("Psi", 1, 1)])
def test_each_disturbance_term_of_omega_psi_is_needed(rng, which, i, j):
    """Mutation test: halving one delta-term of Omega or Psi gives a wrong bound that
    sampled worst-case V_dot beats (the 9/16-type Psi13, Psi23 terms are conservative
    and are not in this list, see errata)."""
    g, d = (1.0, 1.0, 2.0, 4.0), (0.3, 0.8)
    x1, x2 = sample_states(rng, 50_000, log10_range=(-4.0, 3.0))
    w, _, _ = lemma2_Vdot_worst(x1, x2, *g, *d)
    _, Om0, Ps0 = lemma2_matrices(*g)
    _, Om, Ps = lemma2_matrices(*g, *d)
    E = np.zeros((3, 3))
    D = (Om - Om0) if which == "Omega" else (Ps - Ps0)
    assert D[i, j] != 0.0
    E[i, j] = E[j, i] = 0.5 * D[i, j]
    Om2, Ps2 = (Om - E, Ps) if which == "Omega" else (Om, Ps - E)
    r = np.linalg.norm(x1, axis=1)
    zeta = np.stack([np.sqrt(r), r, np.linalg.norm(x2, axis=1)], axis=1)

    def bound(O, P):
        return -np.einsum("ni,ij,nj->n", zeta, O, zeta) / np.sqrt(r) - np.einsum("ni,ij,nj->n", zeta, P, zeta)

    right, wrong = bound(Om, Ps), bound(Om2, Ps2)
    np.testing.assert_allclose(right, lemma2_Vdot_bound(x1, x2, *g, *d), rtol=1e-12)
    assert np.all(w <= right + 1e-9 * np.abs(right))
    assert np.sum(w > wrong + 1e-9 * np.abs(wrong)) > 100
