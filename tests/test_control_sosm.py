"""Power terms and the model systems (14), (16) behind the controller."""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from rlv_igc.errors import DimensionError, NonFiniteError
from rlv_igc.control import ObserverGains
from rlv_igc.control import ControllerGains
from rlv_igc.control import lemma2_rhs, pow_vec, theorem1_rhs

EXPONENTS = [0.0, 0.5, 0.8, 0.6]   # x/||x||, x/||x||^(1/2), p, 2p-1 (p = 0.8)


@pytest.mark.parametrize("a", EXPONENTS)
def test_pow_vec_zero_and_tiny(a):
    z = pow_vec(np.zeros(3), a)
    assert np.array_equal(z, np.zeros(3))
    for tiny in (1e-300, 5e-324):
        y = pow_vec(np.array([tiny, -tiny, 0.0]), a)
        assert np.all(np.isfinite(y))
        # direction kept, magnitude ||x||^a
        n = math.sqrt(2.0) * tiny
        assert y[0] == pytest.approx(-y[1]) and y[2] == 0.0
        if a == 0.0:
            assert np.linalg.norm(y) == pytest.approx(1.0)
        elif tiny == 1e-300:
            assert np.linalg.norm(y) == pytest.approx(n ** a, rel=1e-12)


vec = st.lists(st.floats(-1e6, 1e6, allow_subnormal=True), min_size=3, max_size=3)


@settings(deadline=None, max_examples=200)
@given(x=vec, a=st.sampled_from(EXPONENTS))
@example(x=[1e-300, 0.0, 0.0], a=0.5)
@example(x=[0.0, 0.0, 0.0], a=0.0)
def test_pow_vec_norm_and_direction(x, a):
    x = np.array(x)
    y = pow_vec(x, a)
    assert np.all(np.isfinite(y))
    n = np.linalg.norm(x)
    if n == 0.0 or not np.isfinite(n) or n < 1e-150:
        return
    assert np.linalg.norm(y) == pytest.approx(n ** a, rel=1e-9)
    assert float(y @ x) == pytest.approx(np.linalg.norm(y) * n, rel=1e-9)


def test_pow_vec_bad_input():
    with pytest.raises(NonFiniteError, match="x must be finite"):
        pow_vec([np.inf, 0.0], 0.5)
    with pytest.raises(DimensionError, match="1-D vector"):
        pow_vec(np.zeros((2, 2)), 0.5)
    with pytest.raises(ValueError, match="exponent a must be >= 0"):
        pow_vec([1.0], -0.2)


def _integrate(rhs, x1, x2, dt, n):
    out = []
    for _ in range(n):
        # Heun (RK2) on the continuous-time system
        a1, a2 = rhs(x1, x2)
        b1, b2 = rhs(x1 + dt * a1, x2 + dt * a2)
        x1, x2 = x1 + 0.5 * dt * (a1 + b1), x2 + 0.5 * dt * (a2 + b2)
        out.append((x1, x2))
    return out


def test_theorem1_lyapunov_decreases_and_converges():
    """System (16), Delta = 0: V of (39) decreases; x1, x2 -> 0 (finite-time)."""
    g = ControllerGains()
    k1, k2, p = g.K1i, g.K2i, g.p
    rhs = lambda a, b: theorem1_rhs(a, b, k1, k2, p)

    def V(x1, x2):                     # eq. (39) with z1 = ||x1||^(p-1) x1 (36)
        z1 = pow_vec(x1, p)
        return (k2 + 0.5 * k1 ** 2) * z1 @ z1 + x2 @ x2 - k1 * z1 @ x2

    traj = _integrate(rhs, np.array([0.05, -0.03, 0.02]), np.zeros(3), 0.01, 12000)
    Vs = np.array([V(a, b) for a, b in traj])
    assert np.all(np.diff(Vs) <= 1e-15)              # non-increasing (up to rounding)
    assert Vs[-1] < 1e-10 * Vs[0]
    # finite time: ||x1|| falls from 6e-2 to round-off (< 1e-12) within 40 s,
    # while the linear rate k1 = 0.2 /s alone would need ln(6e10)/0.2 = 124 s
    n1 = np.array([np.linalg.norm(a) for a, _ in traj])
    assert n1[4000] < 1e-12


def test_theorem1_rejects_bad_p():
    with pytest.raises(ValueError, match="0.5 < p < 1"):
        theorem1_rhs(np.zeros(3), np.zeros(3), 1.0, 1.0, 0.5)


def test_lemma2_observer_error_converges():
    """System (14) with the paper's k's, Delta = 0, fine integration step."""
    g = ObserverGains()
    rhs = lambda a, b: lemma2_rhs(a, b, g.k1, g.k2, g.k3, g.k4)
    traj = _integrate(rhs, np.zeros(3), np.array([0.01, -0.02, 0.0]), 1e-4, 100000)
    x1, x2 = traj[-1]
    assert np.linalg.norm(x2) < 1e-3 * 0.0224 and np.linalg.norm(x1) < 1e-8
