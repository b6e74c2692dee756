"""Euler's equations (18): matrix form, casadi agreement and bad input."""

import casadi as ca
import numpy as np
import pytest

from rlv_igc.errors import DimensionError, NonFiniteError
from rlv_igc.dynamics import euler_rhs, skew
from rlv_igc.vehicle import inertia_matrix

PAPER_I = inertia_matrix(434270.0, 961200.0, 1131541.0, 17880.0)  # paper Sect. 4


def test_euler_rhs_equals_newton_euler_definition(rng):
    for _ in range(50):
        w, m = rng.normal(size=3), rng.normal(size=3) * 1e4
        ref = np.linalg.solve(PAPER_I, m - np.cross(w, PAPER_I @ w))
        np.testing.assert_allclose(euler_rhs(w, m, PAPER_I), ref, rtol=1e-12, atol=1e-15)


def test_numpy_and_casadi_agree(rng):
    ws, ms = ca.SX.sym("w", 3), ca.SX.sym("m", 3)
    f = ca.Function("f", [ws, ms], [euler_rhs(ws, ms, PAPER_I)])
    w, m = rng.normal(size=3), rng.normal(size=3) * 1e3
    np.testing.assert_allclose(np.array(f(w, m)).ravel(), euler_rhs(w, m, PAPER_I), rtol=1e-12)


def test_skew_is_the_cross_product(rng):
    a, b = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))


def test_inverse_cache_follows_the_inertia_value():
    w, m = np.zeros(3), np.ones(3)
    a = euler_rhs(w, m, PAPER_I)
    b = euler_rhs(w, m, 1.3 * PAPER_I)  # the 30 % inertia error of Sect. 4
    np.testing.assert_allclose(a, 1.3 * b)


def test_bad_input_is_named():
    with pytest.raises(DimensionError, match=r"omega must have shape \(3,\); found \(2,\)"):
        euler_rhs([0.0, 1.0], [0.0, 0.0, 0.0], PAPER_I)
    with pytest.raises(DimensionError, match="inertia must have shape"):
        euler_rhs([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], np.eye(2))
    with pytest.raises(NonFiniteError, match="finite"):
        inertia_matrix(np.nan, 1.0, 1.0)
    with pytest.raises(ValueError, match="positive definite"):
        inertia_matrix(1.0, 1.0, 1.0, Ixz=2.0)
    with pytest.raises(DimensionError, match="w must have shape"):
        skew([1.0, 2.0])
    with pytest.raises(NonFiniteError, match=r"omega must be finite; found \[0.0, nan, 0.0\]"):
        euler_rhs([0.0, np.nan, 0.0], [0.0, 0.0, 0.0], PAPER_I)
    with pytest.raises(NonFiniteError, match="moment must be finite; found"):
        euler_rhs([0.0, 0.0, 0.0], [0.0, 0.0, np.inf], PAPER_I)
    bad_I = PAPER_I.copy()
    bad_I[1, 1] = np.nan
    with pytest.raises(NonFiniteError, match="inertia must be finite"):
        euler_rhs([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], bad_I)
