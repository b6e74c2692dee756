"""Inertia tensor of the vehicle and the paper's inertia error (Sect. 4).

:func:`inertia_matrix` builds the tensor of eq. (18) from the moments and
products of inertia of the data file; :func:`perturbed_inertia` gives the
truth inertia ``(1 + fraction) I`` of Sect. 4's ``Delta I = 30 % I``.
"""

import math

import numpy as np

from rlv_igc.errors import DimensionError, NonFiniteError

__all__ = ["inertia_matrix", "perturbed_inertia"]


def inertia_matrix(Ixx, Iyy, Izz, Ixz=0.0, Ixy=0.0, Iyz=0.0):
    """Inertia tensor of eq. (18), with the sign convention of products.

    Parameters
    ----------
    Ixx, Iyy, Izz : float
        Moments of inertia about the body axes, slug*ft^2 (positive).
    Ixz, Ixy, Iyz : float, optional
        Products of inertia, slug*ft^2, defined as e.g. Ixz = int(x z dm),
        so they enter the tensor with a minus sign.

    Returns
    -------
    I : ndarray, shape (3, 3)

    Examples
    --------
    >>> inertia_matrix(434270.0, 961200.0, 1131541.0, 17880.0)[0, 2]
    np.float64(-17880.0)
    """
    vals = np.array([Ixx, Iyy, Izz, Ixz, Ixy, Iyz], dtype=float)
    if not np.all(np.isfinite(vals)):
        raise NonFiniteError(f"inertia entries must be finite; found {vals}")
    I = np.array([[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]], dtype=float)
    eig = np.linalg.eigvalsh(I)
    if eig.min() <= 0.0:
        raise ValueError(f"inertia tensor must be positive definite; eigenvalues {eig}")
    return I


def perturbed_inertia(inertia, fraction):
    """Truth inertia ``(1 + fraction) I`` for the paper's error ``dI = 30% I``.

    Parameters
    ----------
    inertia : array_like, shape (3, 3)
        Nominal tensor, slug*ft^2 (what the controller uses).
    fraction : float
        Relative error, ``-1 < fraction``; Sect. 4 uses +-0.3.

    Returns
    -------
    I_true : ndarray, shape (3, 3)

    Examples
    --------
    >>> perturbed_inertia(np.eye(3), -0.3)[0, 0]
    np.float64(0.7)
    """
    I = np.asarray(inertia, dtype=float)
    if I.shape != (3, 3):
        raise DimensionError(f"inertia must have shape (3, 3); found {I.shape}")
    if not (math.isfinite(fraction) and fraction > -1.0):
        raise ValueError(f"fraction must be finite and > -1; found {fraction}")
    return (1.0 + fraction) * I
