"""Power terms at x1 -> 0, gradients, implicit-Euler simulation of (14) and (16), Remark 3.

Seeded with tests/conftest.py SEED through the ``rng`` fixture.
"""

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rlv_igc.vehicle import load_vehicle
from rlv_igc.errors import DimensionError, NonFiniteError
from rlv_igc.figures.theory import (
    fig_admissible_region,
    fig_lyapunov_traces,
    fig_remark3,
    fig_settling_vs_bound,
)
from rlv_igc.theory.lyapunov import _lemma2_step, _theorem1_step
from rlv_igc.theory import (
    lemma2_gradient,
    lemma2_time_bound,
    lemma2_V,
    lemma2_Vdot,
    pow_rows,
    remark3_jump,
    remark3_step_jumps,
    sample_states,
    settling_times,
    simulate_lemma2,
    simulate_theorem1,
    theorem1_time_bound,
    theorem1_V,
    theorem1_Vdot,
    verify_lemma2_samples,
    verify_theorem1_samples,
)
from rlv_igc.control import ObserverGains
from rlv_igc.control import lemma2_rhs, pow_vec, theorem1_rhs
from rlv_igc.control import pow_rows as sosm_pow_rows
from rlv_igc.theory import check_lemma2, check_theorem1, paper_observer_delta2

G2, D2 = (2.0, 2.0, 5.0, 30.0), (0.2, 0.5)       # satisfies (15) (see test_theory.py)


# ---------------------------------------------------------------- power terms
@pytest.mark.parametrize("a", [0.0, 0.5, 0.6, 0.8, 1.0])
def test_pow_rows_matches_pow_vec_and_is_zero_at_zero(rng, a):
    x1, _ = sample_states(rng, 200, log10_range=(-300, 300))
    y = pow_rows(x1, a)
    assert np.all(np.isfinite(y))
    for i in range(0, 200, 17):
        assert np.allclose(y[i], pow_vec(x1[i], a), rtol=1e-13, atol=0)
    assert np.all(pow_rows(np.zeros((3, 3)), a) == 0.0)
    assert np.all(pow_vec(np.zeros(3), a) == 0.0)
    with pytest.raises(ValueError, match="exponent"):
        pow_rows(x1, -0.1)
    with pytest.raises(NonFiniteError, match="x must be finite"):
        pow_rows([[1.0, math.inf, 0.0]], a)
    assert pow_rows is sosm_pow_rows          # one implementation, re-exported by lyapunov


@pytest.mark.parametrize("p", [0.55, 0.8, 0.95])
def test_power_terms_limits_and_jacobian_as_x1_to_0(p):
    """||x||^(p-1) x -> 0 like ||x||^p; its Jacobian r^(p-1)(I + (p-1) n n^T) grows like r^(p-1)."""
    n = np.array([1.0, 2.0, -2.0]) / 3.0
    norms_f, norms_J = [], []
    radii = np.logspace(-12, -2, 6)
    for r in radii:
        x = r * n
        f = pow_rows(x, p)
        assert np.linalg.norm(f) == pytest.approx(r**p, rel=1e-12)
        assert np.linalg.norm(pow_rows(x, 2 * p - 1)) == pytest.approx(r ** (2 * p - 1), rel=1e-12)
        J_an = r ** (p - 1) * (np.eye(3) + (p - 1) * np.outer(n, n))
        h = 1e-6 * r
        J_fd = np.column_stack([(pow_rows(x + h * e, p) - pow_rows(x - h * e, p)) / (2 * h)
                                for e in np.eye(3)])
        assert np.allclose(J_fd, J_an, rtol=1e-6)
        norms_f.append(np.linalg.norm(f))
        norms_J.append(np.linalg.norm(J_an, 2))
    assert np.polyfit(np.log(radii), np.log(norms_f), 1)[0] == pytest.approx(p, abs=1e-9)
    assert np.polyfit(np.log(radii), np.log(norms_J), 1)[0] == pytest.approx(p - 1, abs=1e-9)
    # the right-hand sides are finite at and next to x1 = 0 (no division by zero)
    for x1 in (np.zeros(3), np.array([1e-300, 0.0, 0.0]), np.array([5e-324, 0.0, 0.0])):
        f1, f2 = theorem1_rhs(x1, np.ones(3), 1.0, 1.0, p)
        assert np.all(np.isfinite(f1)) and np.all(np.isfinite(f2))
    assert np.all(theorem1_V(np.zeros((1, 3)), np.ones((1, 3)), 1.0, 1.0, p) == 3.0)


def test_input_validation():
    with pytest.raises(DimensionError, match="shape"):
        lemma2_V(np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), *G2)
    with pytest.raises(NonFiniteError):
        theorem1_V([math.nan, 0, 0], [0, 0, 0], 1.0, 1.0, 0.8)
    with pytest.raises(ValueError, match="p must satisfy"):
        simulate_theorem1([[1.0, 0, 0]], [[0, 0, 0]], 1.0, 1.0, 1.0)
    with pytest.raises(DimensionError, match="same shape"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0]], *G2)
    with pytest.raises(ValueError, match="disturbance must be"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0, 0]], *G2, disturbance="nope", t_final=0.01)
    with pytest.raises(ValueError, match=r"h must be finite and > 0 \(s\); found 0.0"):
        simulate_theorem1([[1.0, 0, 0]], [[0, 0, 0]], 1.0, 1.0, 0.8, h=0.0)
    with pytest.raises(ValueError, match="h must be <= t_final"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0, 0]], *G2, h=0.1, t_final=0.01)
    with pytest.raises(ValueError, match="delta2 must be finite and >= 0; found -1"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0, 0]], *G2, 0.0, -1.0, t_final=0.01)
    with pytest.raises(ValueError, match="k3 must be finite and > 0; found 0.0"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0, 0]], 1.0, 1.0, 0.0, 1.0, t_final=0.01)
    with pytest.raises(ValueError, match="k2 must be finite and > 0; found nan"):
        simulate_theorem1([[1.0, 0, 0]], [[0, 0, 0]], 1.0, math.nan, 0.8, t_final=0.01)
    with pytest.raises(ValueError, match="not admissible"):
        simulate_lemma2([[1.0, 0, 0]], [[0, 0, 0]], *G2, *D2,
                        disturbance=lambda t, x1, x2: (0.0, np.full(x2.shape, 10.0)), t_final=0.01)


# ---------------------------------------------------------------- gradients
def test_lemma2_gradient_and_vdot_against_finite_differences(rng):
    x1, x2 = sample_states(rng, 30, log10_range=(-2, 1))
    g1, g2 = lemma2_gradient(x1, x2, *G2)
    for i in range(30):
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-6 * np.linalg.norm(x1[i])
            fd1 = (lemma2_V(x1[i] + e, x2[i], *G2) - lemma2_V(x1[i] - e, x2[i], *G2)) / (2 * e[j])
            fd2 = (lemma2_V(x1[i], x2[i] + e, *G2) - lemma2_V(x1[i], x2[i] - e, *G2)) / (2 * e[j])
            assert fd1[0] == pytest.approx(g1[i, j], rel=1e-5, abs=1e-7)
            assert fd2[0] == pytest.approx(g2[i, j], rel=1e-5, abs=1e-7)
    # V_dot along the independent rhs of rlv_igc.control.sosm
    D2v = 0.3 * np.ones(3)
    vd = lemma2_Vdot(x1, x2, *G2, 0.0, D2v)
    for i in range(30):
        f1, f2 = lemma2_rhs(x1[i], x2[i], *G2, 0.0, D2v)
        assert vd[i] == pytest.approx(g1[i] @ f1 + g2[i] @ f2, rel=1e-12)


def test_theorem1_vdot_against_finite_difference_along_flow(rng):
    x1, x2 = sample_states(rng, 40, log10_range=(-3, 2))
    k1, k2, p = 0.7, 1.3, 0.8
    vd = theorem1_Vdot(x1, x2, k1, k2, p)
    for i in range(40):
        f1, f2 = theorem1_rhs(x1[i], x2[i], k1, k2, p)
        eps = 1e-7 * min(1.0, np.linalg.norm(x1[i]) / max(np.linalg.norm(f1), 1e-300))
        Vp = theorem1_V(x1[i] + eps * f1, x2[i] + eps * f2, k1, k2, p)
        Vm = theorem1_V(x1[i] - eps * f1, x2[i] - eps * f2, k1, k2, p)
        assert (Vp - Vm)[0] / (2 * eps) == pytest.approx(vd[i], rel=1e-4)


# ---------------------------------------------------------------- implicit Euler
def test_implicit_steps_solve_the_backward_euler_equations(rng):
    x1, x2 = sample_states(rng, 50, log10_range=(-2, 1))
    h = 1e-2
    D1 = 0.1 * np.linalg.norm(x1, axis=1, keepdims=True) * np.eye(3)[[0]]
    D2v = 0.2 * np.ones((50, 3)) / math.sqrt(3)
    a1, a2 = _lemma2_step(x1, x2, h, *G2, D1, D2v)
    for p in (0.5, 0.8):
        b1, b2 = _theorem1_step(x1, x2, h, 1.0, 1.0, p)
        for i in range(50):
            if np.linalg.norm(b1[i]) > 0:
                f1, f2 = (theorem1_rhs(b1[i], b2[i], 1.0, 1.0, p) if p > 0.5 else
                          (-pow_vec(b1[i], 0.5) + b2[i], -0.5 * pow_vec(b1[i], 0.0)))
                assert np.allclose(b1[i] - x1[i], h * f1, rtol=1e-9, atol=1e-13)
                assert np.allclose(b2[i] - x2[i], h * f2, rtol=1e-9, atol=1e-13)
    for i in range(50):
        if np.linalg.norm(a1[i]) > 0:
            f1, f2 = lemma2_rhs(a1[i], a2[i], *G2, D1[i], D2v[i])
            assert np.allclose(a1[i] - x1[i], h * f1, rtol=1e-9, atol=1e-13)
            assert np.allclose(a2[i] - x2[i], h * f2, rtol=1e-9, atol=1e-13)


def test_implicit_euler_agrees_with_rk45_away_from_the_origin():
    x10, x20 = np.array([1.0, 0.5, -0.3]), np.array([0.2, -0.4, 0.1])
    k1, k2, p = 1.0, 1.0, 0.8

    def rhs(t, y):
        return np.concatenate(theorem1_rhs(y[:3], y[3:], k1, k2, p))

    sol = solve_ivp(rhs, (0, 2.0), np.concatenate([x10, x20]), rtol=1e-10, atol=1e-12,
                    dense_output=True)
    errs = []
    for h in (1e-3, 2e-4):
        res = simulate_theorem1(x10, x20, k1, k2, p, h=h, t_final=2.0)
        errs.append(np.max(np.abs(res.x1[:, 0, :].T - sol.sol(res.t)[:3])))
    assert errs[1] < 1e-4                               # measured 6.0e-5 at h = 2e-4
    assert errs[0] / errs[1] == pytest.approx(5.0, rel=0.1)   # first order: error ~ h


def test_settling_time_helper():
    t = np.arange(5.0)
    V = np.array([[1.0, 1.0], [0.5, 1.0], [0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    out = settling_times(t, V, 1e-9)
    assert out[0] == 2.0 and math.isinf(out[1])   # never settles: inf (rlv_igc.metrics)


# ---------------------------------------------------------------- simulations (14)
@pytest.mark.parametrize("kind", ["none", "along_x1", "against_x1", "worst_V", "random"])
def test_lemma2_finite_time_under_admissible_disturbances(rng, kind):
    x1, x2 = sample_states(rng, 10, log10_range=(-2, 1))
    if kind == "random":
        def kind(t, a, b, _r=np.random.default_rng(7)):
            u = _r.standard_normal(a.shape)
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            return (D2[0] * np.linalg.norm(a, axis=1, keepdims=True) * u * _r.random((a.shape[0], 1)),
                    D2[1] * u)
    res = simulate_lemma2(x1, x2, *G2, *D2, disturbance=kind, h=1e-3, t_final=4.0)
    T1, T2 = lemma2_time_bound(x1, x2, *G2, *D2)
    assert np.all(np.isfinite(res.t_settle))
    assert np.all(res.t_settle <= T2) and np.all(T2 <= T1)
    assert np.all(res.V[-1] <= 1e-30 * res.V[0])        # reaches the origin (to rounding)
    assert np.all(np.diff(res.V, axis=0) <= 1e-12 * res.V[:-1] + 1e-30 * res.V[0])


def test_paper_observer_gains_converge_in_simulation(rng):
    # uncertified by (15) (k4 too small), yet the observer error (27) converges
    g = ObserverGains()
    d2 = paper_observer_delta2(load_vehicle().inertia, 0.0)["delta2"]
    x1, x2 = sample_states(rng, 6, log10_range=(-3, -1))
    res = simulate_lemma2(x1, x2, g.k1, g.k2, g.k3, g.k4, 0.0, d2, disturbance="worst_V",
                          h=1e-2, t_final=80.0)
    assert np.all(np.isfinite(res.t_settle))
    assert np.all(np.isnan(lemma2_time_bound(x1, x2, g.k1, g.k2, g.k3, g.k4, 0.0, d2)[0]))


# ---------------------------------------------------------------- simulations (16)
@pytest.mark.parametrize("p", [0.6, 0.8])
def test_theorem1_finite_time_below_lemma1_bound(rng, p):
    k1, k2 = 1.0, 1.0
    x1, x2 = sample_states(rng, 10, log10_range=(-2, 1))
    res = simulate_theorem1(x1, x2, k1, k2, p, h=2e-3, t_final=25.0)
    Tb = theorem1_time_bound(x1, x2, k1, k2, p)
    Tbest = theorem1_time_bound(x1, x2, k1, k2, p, best=True)
    assert np.all(np.isfinite(res.t_settle))
    assert np.all(res.t_settle <= Tbest) and np.all(Tbest <= Tb)
    assert np.all(np.diff(res.V, axis=0) <= 0.0)
    # V^(1-a) decreases at least at the rate c (1 - a) of Lemma 1 (discrete, h-accurate)
    c = check_theorem1(k1, k2, p)
    W = res.V ** (1 - c.a)
    drop = (W[0] - W[200]) / (res.t[200] - res.t[0])
    assert np.all(drop >= c.c * (1 - c.a))


# ---------------------------------------------------------------- Remark 3
def test_remark3_jump_of_x2_dot_across_zero():
    assert remark3_jump(0.8, 0.5, 1e-12) == pytest.approx(0.8)       # = k2: discontinuous
    j = [remark3_jump(0.8, 0.8, e) for e in (1e-2, 1e-6, 1e-10)]
    assert j[0] > j[1] > j[2] and j[2] < 1e-5                        # -> 0: continuous
    assert j[1] == pytest.approx(2 * 0.8 * 0.8 * 1e-6 ** 0.6)


def test_remark3_x2_is_c1_in_time_only_for_p_above_half():
    h = [1e-2, 1e-3, 2e-4]
    j05 = remark3_step_jumps(1.0, 1.0, 0.5, h, t_final=2.5)
    j08 = remark3_step_jumps(1.0, 1.0, 0.8, h, t_final=2.5)
    assert np.all(j05 > 0.9)                                         # ~ k2 for every h
    slope = np.polyfit(np.log(h), np.log(j08), 1)[0]
    assert slope == pytest.approx(2 * 0.8 - 1, abs=0.1)              # -> 0 like h^(2p-1)


# ---------------------------------------------------------------- figures
def test_figure_functions_return_their_data(rng):
    d = fig_admissible_region(n=7, draw=True)
    assert not d["paper"]["satisfied"].any() and d["repaired"]["satisfied"].any()
    assert check_lemma2(*d["gains_repaired"], 0.0, d["points"]["dD only"][1]).satisfied
    plt.close(d["figure"])
    d = fig_lyapunov_traces(rng, n_states=2, h=5e-3, draw=True)
    assert np.all(d["lemma2"]["Vdot"] <= 0) and np.all(d["theorem1"]["Vdot"] <= 0)
    plt.close(d["figure"])
    d = fig_settling_vs_bound(rng, n_states=2, h=5e-3, draw=True)
    assert np.all(d["lemma2"]["measured"] <= d["lemma2"]["bound"])
    plt.close(d["figure"])
    d = fig_remark3(h_list=(1e-2, 3e-3), draw=True)
    assert d["slope_p08"] > 0.4 and abs(d["slope_p05"]) < 0.05
    plt.close(d["figure"])


def test_verify_summaries_pass_and_fail(rng):
    ok = verify_lemma2_samples(rng, *G2, *D2, n=20_000)
    assert ok["V_positive"] and ok["worst_below_bound"] and ok["n_worst_positive"] == 0
    bad = verify_lemma2_samples(rng, 1.0, 1.0, 0.2, 4.0, 0.0, 1.0, n=20_000)
    assert bad["n_worst_positive"] > 0
    t = verify_theorem1_samples(rng, 1.0, 1.0, 0.8, n=20_000)
    assert t["below_eq42"] and t["n_violations"] == 0
    assert t["tightness_eq42"] == pytest.approx(1.0, abs=1e-6)
    wrong = verify_theorem1_samples(rng, 1.0, 1.0, 0.8, n=20_000, c=1.05 * t["min_ratio"])
    assert wrong["n_violations"] > 0
