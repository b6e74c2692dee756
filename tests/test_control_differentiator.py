"""Levant's robust exact differentiator on known signals, with and without noise."""

import numpy as np
import pytest

from rlv_igc.control import LEVANT_LAMBDAS, LevantDifferentiator
from rlv_igc.errors import DimensionError, NonFiniteError

DT = 0.005   # the controller's sampling period (Sect. 4)


def _run(diff, f, t):
    out = np.empty((len(t), diff.m))
    diff.reset(f(t[0]))
    for k, tk in enumerate(t):
        out[k] = diff.update(f(tk))
    return out


@pytest.mark.parametrize("order, tol", [(1, 2 * 1.1 * 1.0 * DT), (2, 8 * 1.0 * DT**2)])  # measured 8.5e-3, 9.7e-5
def test_ramp_without_noise(order, tol):
    """Ramp (f'' = 0 <= L): exact in continuous time; sampled, the sign term
    leaves the known O(L dt) chatter for order 1 (bound 2 lam0 L dt) and
    O(L dt^2) for order 2 (Levant 2003: z_i error ~ L dt^(n+1-i))."""
    t = DT * np.arange(4000)
    slope = np.array([0.3, -0.1, 0.0])
    d = LevantDifferentiator(L=1.0, dt=DT, order=order)
    est = _run(d, lambda s: 1.0 + slope * s, t)
    assert np.max(np.abs(est[-1000:] - slope)) < tol


@pytest.mark.parametrize("order, tol", [(1, 0.02), (2, 0.01)])
def test_sine_without_noise(order, tol):
    """f = sin(t): f'' and f''' are bounded by 1, so L = 1 is admissible."""
    t = DT * np.arange(6000)
    d = LevantDifferentiator(L=1.5, dt=DT, order=order, n_channels=1)
    est = _run(d, lambda s: np.array([np.sin(s)]), t)[:, 0]
    err = np.abs(est - np.cos(t))[t > 10.0]
    assert err.max() < tol


@pytest.mark.parametrize("order, tol", [(1, 2.0 * np.sqrt(1.5 * 1e-3)),          # measured 0.057
                                        (2, 3.0 * np.cbrt(1.5) * 1e-3 ** (2 / 3))])  # measured 0.023
def test_sine_with_noise_beats_raw_difference(order, tol, rng):
    """Uniform noise eps = 1e-3: Levant error ~ L^(1/(n+1)) eps^(n/(n+1)) (order n)
    << raw difference's 2 eps/dt."""
    eps = 1e-3
    t = DT * np.arange(6000)
    noise = rng.uniform(-eps, eps, size=len(t))
    samples = np.sin(t) + noise
    d = LevantDifferentiator(L=1.5, dt=DT, order=order, n_channels=1)
    d.reset([samples[0]])
    est = np.array([d.update([s])[0] for s in samples])
    err = np.abs(est - np.cos(t))[t > 10.0]
    raw = np.abs(np.diff(samples) / DT - np.cos(t[1:]))[t[1:] > 10.0]
    assert err.max() < tol                        # O(L^(1/(n+1)) eps^(n/(n+1))) accuracy
    assert raw.max() > 5 * err.max()              # raw difference: ~ 2 eps/dt = 0.4


def test_second_derivative_estimate():
    t = DT * np.arange(8000)
    d = LevantDifferentiator(L=1.5, dt=DT, order=2, n_channels=1)
    d.reset([0.0])
    for tk in t:
        d.update([np.sin(tk)])
    assert d.second_derivative[0] == pytest.approx(-np.sin(t[-1]), abs=0.05)
    with pytest.raises(ValueError, match="order=2"):
        LevantDifferentiator(L=1.0, dt=DT, order=1).second_derivative


def test_bad_inputs():
    assert LEVANT_LAMBDAS == (1.1, 1.5, 2.0)
    with pytest.raises(ValueError, match="order must be 1 or 2"):
        LevantDifferentiator(L=1.0, dt=DT, order=3)
    with pytest.raises(ValueError, match="L must be finite and > 0"):
        LevantDifferentiator(L=-1.0, dt=DT)
    with pytest.raises(ValueError, match="dt must be finite and > 0"):
        LevantDifferentiator(L=1.0, dt=0.0)
    d = LevantDifferentiator(L=1.0, dt=DT)
    with pytest.raises(NonFiniteError, match="differentiator input must be finite"):
        d.update([np.nan, 0.0, 0.0])
    with pytest.raises(DimensionError, match=r"f must have shape \(3,\)"):
        d.update([0.0, 0.0])
    with pytest.raises(DimensionError, match=r"f0 must have shape \(3,\)"):
        d.reset([0.0])


def test_reset_with_derivative():
    d = LevantDifferentiator(L=1.0, dt=DT, n_channels=2)
    d.reset([1.0, 2.0], df0=[0.5, -0.5])
    np.testing.assert_array_equal(d.z[1], [0.5, -0.5])
    with pytest.raises(DimensionError, match=r"df0 must have shape \(2,\); found \(3,\)"):
        d.reset([1.0, 2.0], df0=[0.0, 0.0, 0.0])
