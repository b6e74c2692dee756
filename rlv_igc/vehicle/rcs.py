"""Reaction-control jets: a body torque per axis below a hand-over (beyond the paper).

The paper's vehicle has aerodynamic surfaces only. Entry vehicles also
carry reaction-control jets, flown while the dynamic pressure is too low
for the surfaces and handed over axis by axis as it builds up: the Space
Shuttle Orbiter's entry autopilot stops its roll jets at q̄ = 10 psf and
its pitch jets at 40 psf, and keeps its yaw jets to about Mach 1 (the
data file ``rlv_igc/data/rcs/orbiter_aft.toml`` gives every number with
its source). A vehicle's ``rcs`` is ``None`` (no jets: the paper's and the
shipped vehicle) or a :class:`ReactionControl`.

The model is a *surrogate* of on/off jets: a continuous throttle
``u_i in [-1, 1]`` per body axis gives the torque ``T_i u_i`` (ft*lbf),
``T`` the axis' torque limit, held over one 5 ms sample, with no valve
lag and no minimum impulse (a pulse-width modulator of the Orbiter's
jets would realise its mean over a few samples). The jets of axis ``i``
are available while ``qbar < qbar_handover[i]`` and ``Mach >
mach_handover[i]``; above the hand-over their throttle box is ``[0, 0]``.
They enter the allocation (34) as three extra effector columns
``diag(T)`` (:meth:`ReactionControl.columns`) with the stage-2 weight
``weight`` per unit throttle squared, and the truth's rotational
dynamics (7)-(9) as the added moment ``T * u``
(:meth:`ReactionControl.torque`).

Examples
--------
>>> import numpy as np
>>> j = ReactionControl([5e4, 2e5, 1.5e5], [10.0, 40.0, 400.0], [0.0, 0.0, 1.0], [1e4, 1e4, 1e4])
>>> j.available(20.0, 5.0).tolist()        # qbar 20 psf, Mach 5: roll handed over
[False, True, True]
>>> Bj, lo, hi = j.columns(20.0, 5.0)
>>> lo.tolist(), hi.tolist()
([0.0, -1.0, -1.0], [0.0, 1.0, 1.0])
>>> j.torque([0.0, 0.5, -1.0]).tolist()
[0.0, 100000.0, -150000.0]
"""

from dataclasses import dataclass

import numpy as np

from rlv_igc.errors import DimensionError, NonFiniteError
from rlv_igc.vehicle.schema import check_field

__all__ = ["ReactionControl", "N_JETS"]

#: Jet effectors: one throttle per body axis (roll, pitch, yaw).
N_JETS = 3


@dataclass(frozen=True, eq=False)
class ReactionControl:
    """Reaction-control jets as three body-axis torques with a hand-over each.

    Attributes
    ----------
    torque_limit : ndarray, shape (3,)
        ``T``: largest torque about the body x, y, z axes (roll, pitch,
        yaw), ft*lbf, either sign.
    qbar_handover : ndarray, shape (3,)
        The axis' jets are off from this dynamic pressure on, lbf/ft^2.
    mach_handover : ndarray, shape (3,)
        ... and below this Mach number (0: no Mach hand-over).
    weight : ndarray, shape (3,)
        Stage-2 weight of (34) per unit throttle squared (the surfaces'
        is 1 per rad squared, Sect. 4's ``W_delta = I8``).
    """

    torque_limit: np.ndarray
    qbar_handover: np.ndarray
    mach_handover: np.ndarray
    weight: np.ndarray

    def __post_init__(self):
        for name in ("torque_limit", "qbar_handover", "mach_handover", "weight"):
            v = check_field(f"rcs.{name}", getattr(self, name), f"ReactionControl.{name}")
            v = np.array(v, dtype=float)
            v.flags.writeable = False
            object.__setattr__(self, name, v)

    def available(self, qbar, mach):
        """Which axes' jets fly at this flight condition.

        Parameters
        ----------
        qbar : float
            Dynamic pressure, lbf/ft^2.
        mach : float
            Mach number.

        Returns
        -------
        ndarray of bool, shape (3,)
            ``qbar < qbar_handover`` and ``mach > mach_handover``, per axis.
        """
        qbar, mach = float(qbar), float(mach)
        if not (np.isfinite(qbar) and np.isfinite(mach)):
            raise NonFiniteError(f"qbar and mach must be finite; found {qbar} lbf/ft^2, "
                                 f"Mach {mach}")
        return (qbar < self.qbar_handover) & (mach > self.mach_handover)

    def columns(self, qbar, mach):
        """The jets' effector columns and throttle box for the allocator (34).

        Parameters
        ----------
        qbar : float
            Dynamic pressure, lbf/ft^2.
        mach : float
            Mach number.

        Returns
        -------
        B_jets : ndarray, shape (3, 3)
            ``diag(T)``, ft*lbf per unit throttle.
        lower, upper : ndarray, shape (3,)
            ``-1, 1`` for an available axis, ``0, 0`` above its hand-over.
        """
        on = self.available(qbar, mach)
        return np.diag(self.torque_limit), np.where(on, -1.0, 0.0), np.where(on, 1.0, 0.0)

    def torque(self, u):
        """The jets' body torque ``T * u`` of eqs. (7)-(9)'s added moment, ft*lbf.

        Parameters
        ----------
        u : array_like, shape (3,)
            Throttles, each in [-1, 1] (not clipped here: the allocator's box).

        Returns
        -------
        ndarray, shape (3,)
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (N_JETS,):
            raise DimensionError(f"u must have shape ({N_JETS},) (roll, pitch, yaw throttles); "
                                 f"found {u.shape}")
        if not np.all(np.isfinite(u)):
            raise NonFiniteError(f"u must be finite; found {u.tolist()}")
        return self.torque_limit * u
