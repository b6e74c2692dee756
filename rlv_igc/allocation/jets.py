"""Reaction-control jets as extra effector columns of the allocation (34), beyond the paper.

With jets (:class:`rlv_igc.vehicle.ReactionControl`) the effectors are
the eight surfaces (rad) and three throttles (one per body axis, in
[-1, 1]); problem (34) is unchanged, over the augmented vector
``v = [delta; u]``:

.. math::

    [\\Lambda B \\;|\\; \\mathrm{diag}(T)]\\, v = M - \\Lambda C_B, \\quad
    W = \\mathrm{blockdiag}(W_\\delta, \\mathrm{diag}(w)),

with the throttle box ``[-1, 1]`` of an axis below its hand-over and
``[0, 0]`` above it. Stage 1 of (34) lets the jets take whatever moment
the surfaces cannot reach (their position and rate box); stage 2 prefers
the surfaces through the large weight ``w`` (the jets spend propellant).
Both solvers of :mod:`rlv_igc.allocation.two_stage` take the augmented
problem as it is; the jets have no rate limit (``inf``, valves open
within a sample: a *surrogate*).

Examples
--------
>>> import numpy as np
>>> from rlv_igc.allocation import allocate_active_set
>>> B = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])            # 2 surfaces, no yaw authority
>>> Ba, lo, hi, W = augment_with_jets(B, -np.ones(2), np.ones(2), None,
...                                   np.diag([2.0, 2.0, 2.0]), -np.ones(3), np.ones(3),
...                                   np.full(3, 100.0))
>>> res = allocate_active_set(Ba, np.array([0.5, 0.0, 1.0]), lo, hi, W)
>>> np.round(res.delta, 4).tolist()    # yaw from the jet alone; roll mostly from the surface
[0.4808, 0.0, 0.0096, 0.0, 0.5]

The roll jet's share is ``(T^2/w) / (b^2 + T^2/w) = 0.04 / 1.04`` of the roll moment.
"""

import numpy as np

from rlv_igc.allocation.two_stage import _as_float, _weight
from rlv_igc.errors import DimensionError

__all__ = ["augment_with_jets", "jet_rates"]


def augment_with_jets(B, lower, upper, W_delta, B_jets, lower_jets, upper_jets, weight_jets):
    """The allocation problem (34) with jet columns: effectiveness, box and weight.

    Parameters
    ----------
    B : array_like, shape (3, k)
        Surfaces' effectiveness ``Lambda B`` (33), ft*lbf/rad.
    lower, upper : array_like, shape (k,)
        The surfaces' box (limits (31), or the rate-limited box), rad.
    W_delta : None or array_like, shape (k,) or (k, k)
        The surfaces' weight of (34) (None: ``I_k``, Sect. 4).
    B_jets : array_like, shape (3, j)
        The jets' columns, ft*lbf per unit throttle
        (:meth:`rlv_igc.vehicle.ReactionControl.columns`).
    lower_jets, upper_jets : array_like, shape (j,)
        Their throttle box (``0, 0`` above the hand-over).
    weight_jets : array_like, shape (j,)
        Their stage-2 weights (> 0), per unit throttle squared.

    Returns
    -------
    B_aug : ndarray, shape (3, k + j)
    lower_aug, upper_aug : ndarray, shape (k + j,)
    W_aug : ndarray, shape (k + j, k + j)
        ``blockdiag(W_delta, diag(weight_jets))``.

    Raises
    ------
    DimensionError
        Shapes that do not match.
    """
    B = _as_float("B", B)
    Bj = _as_float("B_jets", B_jets)
    if B.ndim != 2 or Bj.ndim != 2 or Bj.shape[0] != B.shape[0]:
        raise DimensionError(f"B and B_jets must be 2-D with the same number of rows; found "
                             f"{B.shape} and {Bj.shape}")
    k, j = B.shape[1], Bj.shape[1]
    arrays = {}
    for name, a, n in (("lower", lower, k), ("upper", upper, k), ("lower_jets", lower_jets, j),
                       ("upper_jets", upper_jets, j), ("weight_jets", weight_jets, j)):
        arrays[name] = _as_float(name, a)
        if arrays[name].shape != (n,):
            raise DimensionError(f"{name} must have shape ({n},); found {arrays[name].shape}")
    Wd, _ = _weight("W_delta", W_delta, k)
    Wj, _ = _weight("weight_jets", arrays["weight_jets"], j)
    W = np.zeros((k + j, k + j))
    W[:k, :k] = Wd
    W[k:, k:] = Wj
    return (np.hstack([B, Bj]), np.concatenate([arrays["lower"], arrays["lower_jets"]]),
            np.concatenate([arrays["upper"], arrays["upper_jets"]]), W)


def jet_rates(rate_limit, n_jets):
    """The augmented rate limits: the surfaces' and ``inf`` for each jet (rad/s, 1/s).

    Examples
    --------
    >>> jet_rates([0.35, 0.35], 3).tolist()
    [0.35, 0.35, inf, inf, inf]
    """
    return np.concatenate([np.asarray(rate_limit, dtype=float), np.full(int(n_jets), np.inf)])
