"""State layouts of the package and the one mapping between them.

Three layouts, each named once:

* :data:`TRANSLATIONAL_STATE_NAMES` (6): ``[h, lon, lat, V, gamma, chi]``,
  the state of eqs. (1)-(6) (ft, rad, rad, ft/s, rad, rad);
* :data:`GUIDANCE_STATE_NAMES` (8): the translational state plus
  ``[alpha, sigma]``, the augmented state of the reentry OCP (Sect. 3.1),
  whose controls are ``[alpha_dot, sigma_dot]``;
* :data:`TRUTH_STATE_NAMES` (12): the translational state plus
  ``Theta = [alpha, beta, sigma]`` and ``omega = [p, q, r]``, the 6-DOF
  state of eqs. (1)-(12).

:func:`guidance_state` maps a truth state to the guidance state (it drops
``beta`` and the body rates), :func:`truth_state` builds a truth state
from a guidance state, ``beta`` and the body rates.

Examples
--------
>>> import numpy as np
>>> x12 = np.arange(12.0)
>>> guidance_state(x12).tolist()
[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0]
>>> truth_state(guidance_state(x12), beta=7.0, omega=x12[9:]).tolist() == x12.tolist()
True
"""

import numpy as np

from rlv_igc.errors import DimensionError

__all__ = [
    "TRANSLATIONAL_STATE_NAMES", "GUIDANCE_STATE_NAMES", "GUIDANCE_CONTROL_NAMES", "TRUTH_STATE_NAMES",
    "TRUTH_INDEX", "GUIDANCE_INDEX", "guidance_state", "truth_state",
]

TRANSLATIONAL_STATE_NAMES = ("h", "lon", "lat", "V", "gamma", "chi")
GUIDANCE_STATE_NAMES = TRANSLATIONAL_STATE_NAMES + ("alpha", "sigma")
GUIDANCE_CONTROL_NAMES = ("alpha_dot", "sigma_dot")
TRUTH_STATE_NAMES = TRANSLATIONAL_STATE_NAMES + ("alpha", "beta", "sigma", "p", "q", "r")

#: Index of each name in the truth (12) and guidance (8) layouts.
TRUTH_INDEX = {n: i for i, n in enumerate(TRUTH_STATE_NAMES)}
GUIDANCE_INDEX = {n: i for i, n in enumerate(GUIDANCE_STATE_NAMES)}

# positions of the guidance state's entries inside the truth state
_G_IN_T = np.array([TRUTH_INDEX[n] for n in GUIDANCE_STATE_NAMES])


def guidance_state(x12):
    """The guidance state ``[h, lon, lat, V, gamma, chi, alpha, sigma]`` of a truth state.

    Parameters
    ----------
    x12 : array_like, shape (12,) or (N, 12)
        Truth state(s) in the order :data:`TRUTH_STATE_NAMES`.

    Returns
    -------
    ndarray, shape (8,) or (N, 8)
    """
    x = np.asarray(x12, dtype=float)
    if x.shape[-1:] != (12,) or x.ndim > 2:
        raise DimensionError(f"x12 must have shape (12,) or (N, 12); found {x.shape}")
    return x[..., _G_IN_T]


def truth_state(x8, beta=0.0, omega=(0.0, 0.0, 0.0)):
    """A truth state from a guidance state, the sideslip and the body rates.

    Parameters
    ----------
    x8 : array_like, shape (8,)
        Guidance state in the order :data:`GUIDANCE_STATE_NAMES`.
    beta : float, optional
        Sideslip, rad.
    omega : array_like, shape (3,), optional
        Body rates ``[p, q, r]``, rad/s.

    Returns
    -------
    ndarray, shape (12,)
    """
    x8 = np.asarray(x8, dtype=float)
    if x8.shape != (8,):
        raise DimensionError(f"x8 must have shape (8,); found {x8.shape}")
    w = np.asarray(omega, dtype=float)
    if w.shape != (3,):
        raise DimensionError(f"omega must have shape (3,); found {w.shape}")
    x = np.empty(12)
    x[_G_IN_T] = x8
    x[TRUTH_INDEX["beta"]] = float(beta)
    x[9:12] = w
    return x
