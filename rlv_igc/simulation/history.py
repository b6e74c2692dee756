"""The record of one run: :class:`History`."""

from dataclasses import dataclass, field

import numpy as np

__all__ = ["History", "Recorder"]


class Recorder:
    """Preallocated per-sample channels, every ``every``-th sample kept.

    Parameters
    ----------
    n : int
        Number of samples of the run.
    every : int
        Decimation (1: every sample).
    shapes : dict of str -> tuple
        Channel name -> shape of one sample (``()`` for a scalar).
    """

    def __init__(self, n, every, shapes):
        self.every = int(every)
        m = (n + self.every - 1) // self.every
        self.data = {k: np.full((m,) + tuple(s), np.nan) for k, s in shapes.items()}
        self.t = np.full(m, np.nan)
        self.count = 0

    def record(self, k, t, values):
        """Store the channels of sample ``k`` (if it is kept)."""
        if k % self.every:
            return
        i = self.count
        self.t[i] = t
        for name, v in values.items():
            self.data[name][i] = v
        self.count = i + 1

    def arrays(self):
        """The recorded part: ``(t, {name: array})``."""
        n = self.count
        return self.t[:n].copy(), {k: v[:n].copy() for k, v in self.data.items()}


@dataclass(frozen=True, eq=False)
class History:
    """Sampled histories of one run (rows = recorded samples).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    channels : dict of str -> ndarray
        Per-sample arrays, also reachable as attributes. For the attitude
        plants: ``Theta``, ``Theta_cmd`` (rad), ``omega``, ``omega_star``
        (rad/s), ``omega_star_dot`` (rad/s^2), ``M`` (ft*lbf), ``dF1_hat``,
        ``dF1_true`` (rad/s), ``dF2_hat``, ``dF2_true`` (rad/s^2), all (N, 3).
    case : Case
        What was run.
    stop_reason : str
        ``"t_final"``, or why the run stopped early (``"non_finite_state"``,
        ``"singularity"``).
    message : str
        Details of an early stop ("" otherwise).
    wall_time_s : float
        Wall time of the run, s (never checked by tests).
    """

    t: np.ndarray
    channels: dict
    case: object = None
    stop_reason: str = "t_final"
    message: str = ""
    wall_time_s: float = float("nan")
    meta: dict = field(default_factory=dict)

    def __getattr__(self, name):
        ch = self.__dict__.get("channels", {})
        if name in ch:
            return ch[name]
        raise AttributeError(f"History has no channel or attribute {name!r}; channels: {sorted(ch)}")

    def __getstate__(self):
        return self.__dict__

    def __setstate__(self, state):
        self.__dict__.update(state)

    @property
    def completed(self):
        """True if the run reached its final time."""
        return self.stop_reason == "t_final"

    @property
    def sigma_o(self):
        """Attitude tracking error ``Theta - Theta*``, rad, shape (N, 3)."""
        return self.Theta - self.Theta_cmd

    @property
    def sigma_i(self):
        """Rate tracking error ``omega - omega*``, rad/s, shape (N, 3)."""
        return self.omega - self.omega_star
