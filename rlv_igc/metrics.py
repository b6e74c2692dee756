"""Time-response metrics shared by the theory checks and the simulations.

One definition of the settling time: the first sample time after which
the error magnitude stays at or below a band for good. The attitude
runs (:mod:`rlv_igc.simulation`) apply it to ``||Theta - Theta*||`` with
an absolute band; the Lyapunov simulations (:mod:`rlv_igc.theory.lyapunov`)
apply it to ``V`` with the band ``v_floor * V0``.
"""

import numpy as np

from rlv_igc.errors import DimensionError

__all__ = ["error_norm", "settling_time", "steady_residual", "oscillation"]


def error_norm(t, err):
    """``||err||`` per sample, after checking that ``err`` matches ``t``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    err : array_like, shape (N,) or (N, m)
        Error history (any unit).

    Returns
    -------
    ndarray, shape (N,)
        Euclidean norm of each row (absolute value for 1-D input).

    Examples
    --------
    >>> error_norm([0.0, 1.0], [[3.0, 4.0], [0.0, 0.0]]).tolist()
    [5.0, 0.0]
    """
    e = np.asarray(err, dtype=float)
    t = np.asarray(t, dtype=float)
    if e.ndim not in (1, 2) or t.ndim != 1 or e.shape[0] != t.shape[0]:
        raise DimensionError(f"err must have shape (N,) or (N, m) with N = len(t) = {t.shape}; "
                             f"found {e.shape}")
    return np.linalg.norm(e, axis=1) if e.ndim == 2 else np.abs(e)


def settling_time(t, err, tol):
    """First time after which ``||err|| <= tol`` holds for good (inf if never).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    err : array_like, shape (N,) or (N, m)
        Error history; a 2-D error is measured by its row norm.
    tol : float
        Band, same unit as ``err``, > 0.

    Returns
    -------
    t_s : float
        Settling time, s: ``t[0]`` if the error is inside the band
        throughout, ``inf`` if it is outside at the last sample.

    Examples
    --------
    >>> settling_time(np.arange(4.0), np.array([3.0, 0.5, 2.0, 0.1]), 1.0)
    3.0
    >>> settling_time(np.arange(3.0), np.array([3.0, 2.0, 1.5]), 1.0)
    inf
    """
    if not (np.isfinite(tol) and tol > 0.0):
        raise ValueError(f"tol must be finite and > 0; found {tol}")
    mag = error_norm(t, err)
    outside = np.flatnonzero(mag > tol)
    if outside.size == 0:
        return float(np.asarray(t)[0])
    if outside[-1] == mag.size - 1:
        return float("inf")
    return float(np.asarray(t)[outside[-1] + 1])


def steady_residual(t, err, t_from):
    """Max ``||err||`` over ``t >= t_from``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s.
    err : array_like, shape (N,) or (N, m)
        Error history.
    t_from : float
        Start of the window, s (at least one sample must lie in it).

    Returns
    -------
    residual : float
        Same unit as ``err``.

    Examples
    --------
    >>> steady_residual(np.arange(4.0), np.array([3.0, 0.5, 2.0, 0.1]), 2.0)
    2.0
    """
    mag = error_norm(t, err)
    window = np.asarray(t) >= t_from
    if not window.any():
        raise ValueError(f"t_from must be <= the last time {float(np.asarray(t)[-1])}; found {t_from}")
    return float(mag[window].max())


def oscillation(t, x, window):
    """Dominant frequency and standard deviation of a signal over a time window.

    The peak of the amplitude spectrum of ``x - mean(x)`` (the zero frequency
    left out) over the uniformly sampled window; its resolution is
    ``1 / (window length)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s, uniformly spaced.
    x : array_like, shape (N,)
        The signal (any unit).
    window : (float, float)
        ``t0 <= t < t1``, s.

    Returns
    -------
    frequency : float
        Hz.
    std : float
        Standard deviation of ``x`` in the window, unit of ``x``.

    Examples
    --------
    >>> t = np.arange(0.0, 10.0, 0.005)
    >>> f, s = oscillation(t, 3.0 + np.sin(2 * np.pi * 1.5 * t), (0.0, 10.0))
    >>> round(f, 2), round(s, 3)
    (1.5, 0.707)
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.ndim != 1 or x.shape != t.shape:
        raise DimensionError(f"t and x must be 1-D of one length; found {t.shape}, {x.shape}")
    k = (t >= window[0]) & (t < window[1])
    if k.sum() < 4:
        raise ValueError(f"fewer than 4 samples in the window {window}")
    y = x[k] - x[k].mean()
    dt = float(np.mean(np.diff(t[k])))
    amp = np.abs(np.fft.rfft(y))
    f = np.fft.rfftfreq(y.size, dt)
    return float(f[1 + np.argmax(amp[1:])]), float(y.std())
