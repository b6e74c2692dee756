"""The navigated state: what the flight software believes the state is.

``x_nav = x_true + e``, where each of the 12 components of ``e`` is a
first-order Gauss-Markov process of standard deviation ``sigma_i`` and
correlation time ``tau`` (exact discretisation over the sample ``dt``:
``e_k = phi e_(k-1) + sqrt(1 - phi^2) sigma w_k``, ``phi = exp(-dt/tau)``,
started from its stationary law), seeded per flight. It is off by
default (:attr:`rlv_igc.simulation.Case.navigation_error`): then
``x_nav = x_true``.

The sizes of :data:`NAVIGATION_ERROR` are *surrogates* (the paper has no
navigation system): of the order of a GPS-aided navigation-grade INS
(altitude 20 ft, longitude and latitude 1e-6 rad ~ 21 ft, velocity ~0.3 ft/s, attitude ~0.02 deg), with a 100 s
correlation time.

Examples
--------
>>> nav = Navigator(NAVIGATION_ERROR, dt=0.005, seed=1, enabled=False)
>>> x = np.ones((3, 12))
>>> bool(np.array_equal(nav.navigated(x), x))
True
>>> nav = Navigator(NAVIGATION_ERROR, dt=0.005, seed=1)
>>> e = nav.navigated(np.zeros((2000, 12)))
>>> bool(np.all(np.abs(e) <= 5 * np.asarray(NAVIGATION_ERROR.sigma)))
True
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from rlv_igc.errors import DimensionError, DomainError

__all__ = ["NavErrorModel", "NAVIGATION_ERROR", "Navigator", "NAV_STREAM"]

_D = math.pi / 180.0

#: Key of the navigation error's generator: ``default_rng([seed, 18, NAV_STREAM])``.
NAV_STREAM = 2


@dataclass(frozen=True)
class NavErrorModel:
    """Size of the navigation error of the 12 truth-state components.

    Parameters
    ----------
    sigma : tuple of 12 floats
        Standard deviations of ``[h, lon, lat, V, gamma, chi, alpha, beta,
        sigma, p, q, r]`` errors (ft, rad, rad, ft/s, rad x 5, rad/s x 3).
    tau : float
        Correlation time, s (> 0).
    """

    sigma: tuple
    tau: float = 100.0

    def __post_init__(self):
        s = np.asarray(self.sigma, dtype=float)
        if s.shape != (12,) or not np.all(np.isfinite(s)) or np.any(s < 0.0):
            raise DomainError(f"NavErrorModel.sigma must be 12 finite numbers >= 0; found {self.sigma!r}")
        if isinstance(self.tau, bool) or not (isinstance(self.tau, (int, float)) and math.isfinite(self.tau)
                                              and self.tau > 0.0):
            raise DomainError(f"NavErrorModel.tau must be a finite number > 0 s; found {self.tau!r}")
        object.__setattr__(self, "sigma", tuple(float(x) for x in s))
        object.__setattr__(self, "tau", float(self.tau))


#: The default navigation error (*surrogate* sizes, see the module docstring).
NAVIGATION_ERROR = NavErrorModel(
    sigma=(20.0, 1e-6, 1e-6, 0.3, 0.01 * _D, 0.01 * _D,
           0.02 * _D, 0.02 * _D, 0.02 * _D, 1e-4, 1e-4, 1e-4), tau=100.0)


class Navigator:
    """The navigation error of one flight, advanced sample by sample.

    Parameters
    ----------
    model : NavErrorModel
    dt : float
        Sample period, s.
    seed : int
        The flight's seed (generator ``default_rng([seed, 18, NAV_STREAM])``).
    enabled : bool, optional
        False: the navigated state is the truth (default True).
    """

    def __init__(self, model, dt, seed, enabled=True):
        if not isinstance(model, NavErrorModel):
            raise TypeError(f"model must be a NavErrorModel; found {type(model).__name__}")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
            raise DomainError(f"dt must be a finite number > 0 s; found {dt!r}")
        self.model, self.dt, self.enabled = model, float(dt), bool(enabled)
        self._sigma = np.asarray(model.sigma)
        self._phi = math.exp(-self.dt / model.tau)
        self._rng = np.random.default_rng([int(seed), 18, NAV_STREAM])
        self.error = self._sigma * self._rng.standard_normal(12)     # stationary start
        self._ahead = np.zeros((0, 12))     # errors of the next samples, drawn, not yet consumed

    def current(self, x_true):
        """The navigated state at the current sample, shape (12,) (the error is not advanced).

        The current sample is the next one to be flown: its error is the first row of
        :meth:`ahead`, the one the 5 ms loop sees at that sample too.
        """
        x = np.array(x_true, dtype=float)
        if x.shape != (12,):
            raise DimensionError(f"x_true must have shape (12,); found {x.shape}")
        return x + self.ahead(1)[0] if self.enabled else x

    def _ensure(self, n):
        """Draw errors ahead until ``n`` samples are drawn and not yet consumed."""
        m = n - self._ahead.shape[0]
        if m <= 0:
            return
        phi = self._phi
        last = self._ahead[-1] if self._ahead.shape[0] else self.error
        w = math.sqrt(1.0 - phi * phi) * self._sigma * self._rng.standard_normal((m, 12))
        # e_k = phi e_(k-1) + w_k, the first row continuing from the last error drawn
        e, _ = lfilter([1.0], [1.0, -phi], w, axis=0, zi=(phi * last)[None, :])
        self._ahead = np.concatenate([self._ahead, e])

    def ahead(self, n):
        """The errors of the next ``n`` samples, shape (n, 12), without advancing (None when disabled).

        What the 5 ms loop adds to the truth before the attitude controller and the allocator
        see it; :meth:`navigated` then consumes the same rows (the same stream as without the
        look-ahead).

        Examples
        --------
        >>> nav = Navigator(NAVIGATION_ERROR, dt=0.005, seed=1)
        >>> e = nav.ahead(4)
        >>> bool(np.array_equal(nav.navigated(np.zeros((4, 12))), e))
        True
        """
        if not self.enabled:
            return None
        n = int(n)
        if n < 0:
            raise DomainError(f"n must be >= 0 samples; found {n}")
        self._ensure(n)
        return self._ahead[:n].copy()

    def navigated(self, x_true):
        """The navigated states of ``n`` consecutive samples (advances the error by ``n`` samples).

        Parameters
        ----------
        x_true : array_like, shape (n, 12)
            Truth states at consecutive samples.

        Returns
        -------
        ndarray, shape (n, 12)
            ``x_true + e`` (a copy of ``x_true`` when disabled).
        """
        x = np.array(x_true, dtype=float)
        if x.ndim != 2 or x.shape[1] != 12:
            raise DimensionError(f"x_true must have shape (n, 12); found {x.shape}")
        n = x.shape[0]
        if not self.enabled or n == 0:
            return x
        self._ensure(n)
        e, self._ahead = self._ahead[:n], self._ahead[n:]
        self.error = e[-1].copy()
        return x + e
